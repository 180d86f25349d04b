#include "cl/program.h"

#include "core/error.h"
#include "kernels/shared/device_types.h"

namespace swell {

std::string default_build_options() {
  // The layout constants of kernels/shared/device_types.h as the host was compiled with them,
  // so the kernels read the BVH the host built.
  return "-cl-std=CL1.2 -DSWELL_BVH_WIDTH=" + std::to_string(SWELL_BVH_WIDTH) +
         " -DSWELL_BLOCK_SIZE=" + std::to_string(SWELL_BLOCK_SIZE);
}

cl::Program build_program(const DeviceContext& device, const SourceFiles& files,
                          std::string_view root, const std::string& options) {
  std::string source = expand_includes(files, root);
  cl::Program program(device.context, source);
  try {
    program.build({device.info.device}, options.c_str());
  } catch (const cl::Error& e) {
    std::string log;
    try {
      log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device.info.device);
    } catch (const cl::Error&) {
      log = "(no build log available)";
    }
    throw Error("building kernel program " + std::string(root) + " for device '" +
                device.info.name + "' failed (" + cl_error_name(e.err()) + "); build log:\n" + log);
  }
  return program;
}

}  // namespace swell
