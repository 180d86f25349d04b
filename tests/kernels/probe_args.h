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
  K(probe_environment_eval, ProbeEnvironmentEval, "kernels/environment_probe.cl")     \
  K(probe_texture, ProbeTexture, "kernels/texture_probe.cl")                          \
  K(probe_sampler, ProbeSampler, "kernels/sampler_probe.cl")                          \
  K(probe_sampler_pair, ProbeSamplerPair, "kernels/sampler_probe.cl")                 \
  K(probe_sobol_second, ProbeSobolSecond, "kernels/sampler_probe.cl")                 \
  K(probe_hemisphere, ProbeHemisphere, "kernels/sampling_probe.cl")                   \
  K(probe_hemisphere_pdf, ProbeHemispherePdf, "kernels/sampling_probe.cl")            \
  K(probe_triangle, ProbeTriangle, "kernels/sampling_probe.cl")                       \
  K(probe_emitter, ProbeEmitter, "kernels/sampling_probe.cl")                         \
  K(probe_emitter_remainder, ProbeEmitterRemainder, "kernels/sampling_probe.cl")      \
  K(probe_basis, ProbeBasis, "kernels/sampling_probe.cl")                             \
  K(probe_spherical_triangle, ProbeSphericalTriangle, "kernels/sampling_probe.cl")    \
  K(probe_emission_box, ProbeEmissionBox, "kernels/sampling_probe.cl")                \
  K(ray_keys, SortRayKeys, "kernels/sort_rays.cl")                                    \
  K(scan_buckets, SortScanBuckets, "kernels/sort_rays.cl")                            \
  K(scatter_rays, SortScatterRays, "kernels/sort_rays.cl")                            \
  K(scatter_gather_rays, SortScatterGatherRays, "kernels/sort_rays.cl")               \
  K(intersect_sorted, SortIntersectSorted, "kernels/sort_rays.cl")                    \
  K(shadow_sorted, SortShadowSorted, "kernels/sort_rays.cl")                          \
  K(shadow_queued, SortShadowQueued, "kernels/sort_rays.cl")
// The probes that exist only with the 8-lane shade kernel's options (-DSWELL_SHADE_LANES=8),
// as SWELL_PROBE_KERNELS.
#define SWELL_PROBE_LANE_KERNELS(K)                                     \
  K(probe_sampler_lanes, ProbeSamplerLanes, "kernels/sampler_probe.cl") \
  K(probe_lanes_match, ProbeLanesMatch, "kernels/sampling_probe.cl")    \
  K(probe_spherical_lanes_match, ProbeSphericalLanesMatch, "kernels/sampling_probe.cl")
// clang-format off
#define SWELL_PROBE_SIGNATURES(S)                                                  \
  S(ProbeBsdfSample) S(ProbeBsdfEval) S(ProbeGgx)                                  \
  S(ProbeEnvironmentSample) S(ProbeEnvironmentEval) S(ProbeTexture)                \
  S(ProbeSampler) S(ProbeSamplerPair) S(ProbeSobolSecond) S(ProbeSamplerLanes)     \
  S(ProbeHemisphere) S(ProbeHemispherePdf) S(ProbeTriangle) S(ProbeEmitter)        \
  S(ProbeEmitterRemainder) S(ProbeBasis) S(ProbeLanesMatch)                        \
  S(ProbeSphericalTriangle) S(ProbeSphericalLanesMatch) S(ProbeEmissionBox)       \
  S(SortRayKeys) S(SortScanBuckets) S(SortScatterRays) S(SortScatterGatherRays)    \
  S(SortIntersectSorted) S(SortShadowSorted) S(SortShadowQueued)
// clang-format on

// bsdf_probe.cl. `out` is every probe's result, one per work-item.
#define SWELL_ARGS_ProbeBsdfSample(X)                                                         \
  X(value, uint, seed)                                                                        \
  X(value, uint, n)                                                                           \
  X(in, Material, material) X(value, int, front) X(value, float4, wo) X(value, int, sampling) \
      X(out, float8, out)
#define SWELL_ARGS_ProbeBsdfEval(X)                                                           \
  X(value, uint, n)                                                                           \
  X(in, Material, material)                                                                   \
  X(value, int, front) X(value, float4, wo) X(value, int, sampling) X(in, float4, directions) \
      X(out, float4, out)
#define SWELL_ARGS_ProbeGgx(X) \
  X(value, uint, n) X(value, float4, wo) X(in, float4, normals) X(out, float2, out)

// environment_probe.cl.
#define SWELL_ARGS_ProbeEnvironmentSample(X) \
  X(constant, FrameConstants, fc)            \
  X(in, float4, texels)                      \
  X(in, float, env_cdf) X(value, uint, seed) X(value, uint, n) X(out, float4, out)
#define SWELL_ARGS_ProbeEnvironmentEval(X) \
  X(constant, FrameConstants, fc)          \
  X(in, float4, texels)                    \
  X(in, float, env_cdf) X(value, uint, n) X(in, float4, directions) X(out, float4, out)

// texture_probe.cl.
#define SWELL_ARGS_ProbeTexture(X)                                                       \
  X(in, TextureDesc, textures)                                                           \
  X(in, float4, texels)                                                                  \
  X(in, uint, texels8)                                                                   \
  X(in, float, texel_decode)                                                             \
  X(in, TriangleUVs, uvs) X(value, int, texture) X(value, uint, n) X(in, float4, points) \
      X(out, float4, out)

// sampler_probe.cl.
#define SWELL_ARGS_ProbeSampler(X) \
  X(constant, FrameConstants, fc)  \
  X(value, uint, pixel)            \
  X(value, int, bounce)            \
  X(value, int, dimension) X(value, uint, first_sample) X(value, uint, n) X(out, float, out)
#define SWELL_ARGS_ProbeSamplerPair(X) \
  X(constant, FrameConstants, fc)      \
  X(value, uint, pixel)                \
  X(value, int, bounce)                \
  X(value, int, first) X(value, uint, first_sample) X(value, uint, n) X(out, float, out)
#define SWELL_ARGS_ProbeSobolSecond(X) X(value, uint, stride) X(value, uint, n) X(out, uint, out)
#define SWELL_ARGS_ProbeSamplerLanes(X) \
  X(constant, FrameConstants, fc)       \
  X(value, int, bounce) X(value, int, dimension) X(value, uint, n) X(out, int, mismatches)

// sampling_probe.cl.
#define SWELL_ARGS_ProbeHemisphere(X) \
  X(value, uint, seed) X(value, int, cosine) X(value, uint, n) X(out, float4, out)
#define SWELL_ARGS_ProbeHemispherePdf(X) \
  X(value, int, cosine) X(value, uint, n) X(in, float4, directions) X(out, float, pdf)
#define SWELL_ARGS_ProbeTriangle(X) X(value, uint, seed) X(value, uint, n) X(out, float2, out)
#define SWELL_ARGS_ProbeEmitter(X) \
  X(value, uint, seed)             \
  X(value, uint, n) X(in, Emitter, emitters) X(value, int, n_emitters) X(out, int, out)
#define SWELL_ARGS_ProbeEmitterRemainder(X) \
  X(value, uint, seed)                      \
  X(value, uint, n) X(in, Emitter, emitters) X(value, int, n_emitters) X(out, float2, out)
#define SWELL_ARGS_ProbeBasis(X) \
  X(value, uint, n) X(in, float4, normals) X(out, float4, t_out) X(out, float4, b_out)
#define SWELL_ARGS_ProbeLanesMatch(X) \
  X(value, uint, seed)                \
  X(value, uint, n) X(in, Emitter, emitters) X(value, int, n_emitters) X(out, int, mismatches)
#define SWELL_ARGS_ProbeSphericalTriangle(X)                                         \
  X(value, uint, seed)                                                               \
  X(value, uint, n)                                                                  \
  X(value, float4, x) X(value, float4, v0) X(value, float4, v1) X(value, float4, v2) \
      X(out, float4, out)
#define SWELL_ARGS_ProbeSphericalLanesMatch(X) \
  X(value, uint, seed)                         \
  X(value, uint, n)                            \
  X(value, float4, v0) X(value, float4, v1) X(value, float4, v2) X(out, int, mismatches)
#define SWELL_ARGS_ProbeEmissionBox(X) \
  X(constant, FrameConstants, fc)      \
  X(value, uint, n) X(in, float4, origins) X(in, float4, directions) X(out, int, out)

// sort_rays.cl (the ray reordering of tests/support/ray_sets.h; the traversal kernels there are
// the sort's, not swell.cl's).
#define SWELL_ARGS_SortRayKeys(X)                                             \
  X(in, uint, queue)                                                          \
  X(value, uint, count)                                                       \
  X(in, float4, ray_origin) X(in, float4, ray_direction) X(value, float4, lo) \
      X(value, float4, origin_scale) X(out, uint, keys) X(out, uint, buckets)
#define SWELL_ARGS_SortScanBuckets(X) X(out, uint, buckets)
#define SWELL_ARGS_SortScatterRays(X) \
  X(in, uint, queue)                  \
  X(value, uint, count) X(in, uint, keys) X(out, uint, buckets) X(out, uint, sorted_queue)
#define SWELL_ARGS_SortScatterGatherRays(X)                                                    \
  X(in, uint, queue)                                                                           \
  X(value, uint, count)                                                                        \
  X(in, uint, keys) X(out, uint, buckets) X(out, uint, sorted_queue) X(in, float4, ray_origin) \
      X(in, float4, ray_direction) X(out, float4, sorted_origin) X(out, float4, sorted_direction)
#define SWELL_ARGS_SortIntersectSorted(X)                               \
  X(in, BvhNode, nodes)                                                 \
  X(in, TriangleBlock, blocks)                                          \
  X(in, uint, queue) X(value, uint, count) X(in, float4, sorted_origin) \
      X(in, float4, sorted_direction) X(out, float4, hits)
#define SWELL_ARGS_SortShadowSorted(X)                                  \
  X(in, BvhNode, nodes)                                                 \
  X(in, TriangleBlock, blocks)                                          \
  X(in, uint, queue) X(value, uint, count) X(in, float4, sorted_origin) \
      X(in, float4, sorted_direction) X(in, float4, shadow_contribution) X(out, float4, radiance)
#define SWELL_ARGS_SortShadowQueued(X)                                  \
  X(in, BvhNode, nodes)                                                 \
  X(in, TriangleBlock, blocks)                                          \
  X(in, uint, queue) X(value, uint, count) X(in, float4, shadow_origin) \
      X(in, float4, shadow_direction) X(in, float4, shadow_contribution) X(out, float4, radiance)

#endif  // SWELL_PROBE_ARGS_H
