// Runs the probe kernels of tests/kernels/ (device functions exposed to the tests) on the test
// device, built with the renderer's own options.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "cl/program.h"
#include "kernels/probe_args.h"
#include "render/kernel_args.h"
#include "support/test_support.h"

namespace swell::test {

// ProbeBsdfSampleArgs, ...: the probes' arguments by name (tests/kernels/probe_args.h), as the
// renderer's kernels take theirs (host/render/kernel_args.h).
#define SWELL_PROBE_STRUCT_(Signature) SWELL_HOST_ARGS(Signature##Args, SWELL_ARGS_##Signature)
SWELL_PROBE_SIGNATURES(SWELL_PROBE_STRUCT_)
#undef SWELL_PROBE_STRUCT_

// A program of one probe file (`root`, under tests/kernels/), built for the test device.
class Probe {
 public:
  explicit Probe(const std::string& extra_options = "",
                 const char* root = "kernels/sampling_probe.cl")
      : device_(default_device()),
        program_(build_program(device_, kernel_and_probe_files(), root,
                               default_build_options() + " " + extra_options)) {}

  // Runs `name` over n work-items; `bind` sets its arguments, `out` (the result) among them,
  // by name: bind(k, out) is `ProbeXArgs{..., .out = out}.set(k)`.
  template <typename T>
  std::vector<T> run(const char* name, size_t n,
                     const std::function<void(cl::Kernel&, const cl::Buffer&)>& bind) {
    cl::Kernel k(program_, name);
    cl::Buffer out(device_.context, CL_MEM_WRITE_ONLY, n * sizeof(T));
    bind(k, out);
    const size_t local = 64;
    device_.queue.enqueueNDRangeKernel(
        k, cl::NullRange, cl::NDRange((n + local - 1) / local * local), cl::NDRange(local));
    std::vector<T> result(n);
    device_.queue.enqueueReadBuffer(out, CL_TRUE, 0, n * sizeof(T), result.data());
    return result;
  }

  template <typename T>
  cl::Buffer upload(const std::vector<T>& v) {
    return cl::Buffer(device_.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                      v.size() * sizeof(T), const_cast<T*>(v.data()));
  }

 private:
  const DeviceContext& device_;
  cl::Program program_;
};

}  // namespace swell::test
