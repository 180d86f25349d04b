// Exposes environment lookups and sampling (kernels/environment.h) to
// tests/environment_test.cpp, with the renderer's own random numbers (the key of sample i, at
// bounce 0, the light-sampling dimensions path_vertex.h uses).
#include "kernels/probe_args.h"
#include "shading.h"
#include "shared/device_types.h"
#include "shared/kernel_args.h"

// Per sample: (wi.xyz, solid-angle pdf).
__kernel void probe_environment_sample(SWELL_PARAMS(ProbeEnvironmentSample)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  SceneView scene = {.texels = texels, .env_cdf = env_cdf};
  uint key = path_key(seed, i, 0);
  float3 wi;
  float pdf = environment_sample(fc, &scene, rng_uniform(key, rng_counter(0, SWELL_RNG_LIGHT_U)),
                                 rng_uniform(key, rng_counter(0, SWELL_RNG_LIGHT_V)), &wi);
  out[i] = (float4)(wi, pdf);
}

// Per direction: (radiance.xyz, the solid-angle pdf of sampling it).
__kernel void probe_environment_eval(SWELL_PARAMS(ProbeEnvironmentEval)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  SceneView scene = {.texels = texels, .env_cdf = env_cdf};
  float3 d = directions[i].xyz;
  out[i] = (float4)(environment_radiance(fc, &scene, d), environment_pdf(fc, &scene, d));
}
