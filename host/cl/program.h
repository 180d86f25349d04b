// Building the OpenCL program from the embedded kernel sources.
#pragma once

#include <string>
#include <string_view>

#include "cl/device.h"
#include "cl/kernel_sources.h"

namespace swell {

// The build options every swell program uses: OpenCL C 1.2, no vendor extensions, no fast-math
// (isfinite() must keep working to drop NaN samples), and the host's BVH layout constants.
std::string default_build_options();

// Builds `root` (a file of `files`, with its includes expanded) for the context's device. Throws
// swell::Error with the compiler's build log when the build fails.
cl::Program build_program(const DeviceContext& device, const SourceFiles& files,
                          std::string_view root, const std::string& options);

}  // namespace swell
