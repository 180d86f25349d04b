#include "render/pipeline.h"

#include <cstdlib>

#include "cl/program.h"
#include "core/error.h"

namespace swell {

// Paths per work-item of the shade kernels (kernels/lanes.h): on a CPU, 8 lanes of one AVX
// register shade 8 paths at once; a GPU shades one path per work-item.
int default_shade_lanes(const DeviceInfo& device) {
  return device.is_cpu ? 8 : 1;
}

// The value of `-Dname=value` in `options`, if it is there. The host sizes launches by
// SWELL_SHADE_LANES, so any other spelling of it (`-D name`, no value) is refused rather than
// letting the kernel and the host disagree.
std::optional<int> defined_value(const std::string& options, const std::string& name) {
  size_t at = options.find("-D" + name + "=");
  if (at == std::string::npos) {
    if (options.find(name) != std::string::npos) {
      throw Error("--cl-options: write " + name + " as -D" + name + "=<value>");
    }
    return std::nullopt;
  }
  const char* value = options.c_str() + at + name.size() + 3;
  char* end = nullptr;
  long v = std::strtol(value, &end, 10);
  if (end == value || (*end != '\0' && *end != ' ')) {
    throw Error("--cl-options: " + name + " needs an integer value");
  }
  return static_cast<int>(v);
}

// The program's build options for this device, then `extra` (which may choose either macro
// itself, as the tests of the GPU variants do):
// - SWELL_SHADE_LANES, the paths per work-item of the shade kernels: `shade_lanes`, which the host
//   launches by (defined_value of `extra`, else default_shade_lanes);
// - SWELL_GROUP_APPEND_SERIAL: on a CPU, the queue appends add up each work-group's pushes in a
//   loop rather than with local atomics (kernels/queue_append.h).
std::string build_options_for(const DeviceInfo& device, const std::string& extra, int shade_lanes) {
  std::string options = default_build_options();
  if (extra.find("SWELL_GROUP_APPEND_SERIAL") == std::string::npos) {
    options += device.is_cpu ? " -DSWELL_GROUP_APPEND_SERIAL=1" : " -DSWELL_GROUP_APPEND_SERIAL=0";
  }
  if (extra.find("SWELL_SHADE_LANES") == std::string::npos) {
    options += " -DSWELL_SHADE_LANES=" + std::to_string(shade_lanes);
  }
  return extra.empty() ? options : options + " " + extra;
}

bool is_allocation_error(cl_int code) {
  return code == CL_MEM_OBJECT_ALLOCATION_FAILURE || code == CL_OUT_OF_RESOURCES ||
         code == CL_OUT_OF_HOST_MEMORY || code == CL_INVALID_BUFFER_SIZE;
}

Renderer::Impl::Impl(const DeviceContext& device, DeviceScene&& scene,
                     const std::string& extra_options)
    : scene(std::move(scene)),
      shade_lanes(defined_value(extra_options, "SWELL_SHADE_LANES")
                      .value_or(default_shade_lanes(device.info))),
      // Only a scene with cut-outs compiles the traversal's alpha test (kernels/alpha.h), so the
      // opaque scenes run the opaque traversal, unchanged.
      build_options(build_options_for(device.info, extra_options, shade_lanes) +
                    (this->scene.has_cutouts ? " -DSWELL_ALPHA_TEST=1" : "")),
      program(build_program(device, embedded_kernel_files(), "swell.cl", build_options)) {}

}  // namespace swell
