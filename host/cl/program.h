// Building the OpenCL program from the embedded kernel sources.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "cl/device.h"
#include "cl/kernel_sources.h"

namespace swell {

// The build options every swell program uses: OpenCL C 1.2, no vendor extensions, no fast-math
// (isfinite() must keep working to drop NaN samples), and the host's BVH layout constants.
std::string default_build_options();

// swell's cache folder: $SWELL_CACHE_DIR, else $XDG_CACHE_HOME/swell, else ~/.cache/swell; empty
// when none is known. It holds compiled kernels and the --device auto choice.
std::filesystem::path user_cache_dir();

// Builds `root` (a file of `files`, with its includes expanded) for the context's device. Throws
// swell::Error with the compiler's build log when the build fails.
//
// Compiled programs are cached (CL_PROGRAM_BINARIES) in $SWELL_CACHE_DIR, $XDG_CACHE_HOME/swell
// or ~/.cache/swell, keyed by source, options, device and driver, so a start-up does not
// recompile; SWELL_KERNEL_CACHE=0 turns the cache off. A binary that fails to load is rebuilt.
cl::Program build_program(const DeviceContext& device, const SourceFiles& files,
                          std::string_view root, const std::string& options);

}  // namespace swell
