// The probe kernels' argument lists (tests/kernels/*_probe.cl), in the form of the renderer's
// kernel interface table (kernels/shared/kernel_args.h): the probes declare their parameters with
// SWELL_PARAMS, the tests bind them by name through the structs of tests/support/probe.h, and
// KernelArgs.ProbeKernelsMatchTheirTable checks them against the compiled probes.
#ifndef SWELL_PROBE_ARGS_H
#define SWELL_PROBE_ARGS_H

// K(kernel, Signature, file): each probe kernel, the argument list SWELL_ARGS_<Signature>, and
// the probe file that defines it.
#define SWELL_PROBE_KERNELS(K)                                                        \
  K(probe_bsdf_sample, ProbeBsdfSample, "kernels/bsdf_probe.cl")                      \
  K(probe_bsdf_eval, ProbeBsdfEval, "kernels/bsdf_probe.cl")                          \
  K(probe_ggx, ProbeGgx, "kernels/bsdf_probe.cl")                                     \
  K(probe_environment_sample, ProbeEnvironmentSample, "kernels/environment_probe.cl") \
  K(probe_environment_eval, ProbeEnvironmentEval, "kernels/environment_probe.cl")
#define SWELL_PROBE_SIGNATURES(S) \
  S(ProbeBsdfSample) S(ProbeBsdfEval) S(ProbeGgx) S(ProbeEnvironmentSample) S(ProbeEnvironmentEval)

// bsdf_probe.cl. `out` is every probe's result, one per work-item.
#define SWELL_ARGS_ProbeBsdfSample(X)                                                   \
  X(value, uint, seed)                                                                  \
  X(value, uint, n) X(in, Material, material) X(value, int, front) X(value, float4, wo) \
      X(value, int, sampling) X(out, float8, out)
#define SWELL_ARGS_ProbeBsdfEval(X)                                                           \
  X(value, uint, n)                                                                           \
  X(in, Material, material) X(value, int, front) X(value, float4, wo) X(value, int, sampling) \
      X(in, float4, directions) X(out, float4, out)
#define SWELL_ARGS_ProbeGgx(X) \
  X(value, uint, n) X(value, float4, wo) X(in, float4, normals) X(out, float2, out)

// environment_probe.cl.
#define SWELL_ARGS_ProbeEnvironmentSample(X)                                         \
  X(constant, FrameConstants, fc)                                                    \
  X(in, float4, texels) X(in, float, env_cdf) X(value, uint, seed) X(value, uint, n) \
      X(out, float4, out)
#define SWELL_ARGS_ProbeEnvironmentEval(X)                                                \
  X(constant, FrameConstants, fc)                                                         \
  X(in, float4, texels) X(in, float, env_cdf) X(value, uint, n) X(in, float4, directions) \
      X(out, float4, out)

#endif  // SWELL_PROBE_ARGS_H
