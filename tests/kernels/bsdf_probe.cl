// Exposes the material lobes (kernels/bsdf.h) to tests/bsdf_test.cpp: sampling with the
// renderer's own random numbers (the key of pixel i, sample 0, at bounce 0, the dimensions
// material_vertex.h uses), and evaluation at given directions. Directions are in the local
// shading frame; `front` says whether wo is on the front face (glass enters).
#include "kernels/probe_args.h"
#include "shading.h"
#include "shared/device_types.h"
#include "shared/kernel_args.h"

// Per sample: (wi.xyz, pdf) and (weight.xyz, 1 if bsdf_sample gave a direction else 0).
__kernel void probe_bsdf_sample(SWELL_PARAMS(ProbeBsdfSample)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  uint key = path_key(seed, i, 0);
  SceneView scene = {.materials = material};
  Lobes l = load_lobes(&scene, 0, front);
  float3 wi = (float3)(0.0f), weight = (float3)(0.0f);
  float pdf = 0.0f;
  int ok = bsdf_sample(&l, wo.xyz, sampling, rng_uniform(key, rng_counter(0, SWELL_RNG_LOBE)),
                       rng_uniform(key, rng_counter(0, SWELL_RNG_BSDF_U)),
                       rng_uniform(key, rng_counter(0, SWELL_RNG_BSDF_V)),
                       rng_uniform(key, rng_counter(0, SWELL_RNG_FRESNEL)), &wi, &weight, &pdf);
  out[i] = (float8)(wi, pdf, weight, ok ? 1.0f : 0.0f);
}

// f(wo, wi).xyz and the sampling pdf (w) of the non-delta lobes at each direction wi.
__kernel void probe_bsdf_eval(SWELL_PARAMS(ProbeBsdfEval)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  SceneView scene = {.materials = material};
  Lobes l = load_lobes(&scene, 0, front);
  float pdf;
  float3 f = bsdf_eval(&l, wo.xyz, directions[i].xyz, sampling, &pdf);
  out[i] = (float4)(f, pdf);
}

// The GGX visible-normal density D_wo(m) and D(m) at each m, for directions[i].w = alpha.
__kernel void probe_ggx(SWELL_PARAMS(ProbeGgx)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  float alpha = normals[i].w;
  out[i] = (float2)(ggx_vndf_pdf(wo.xyz, normals[i].xyz, alpha), ggx_d(normals[i].xyz, alpha));
}
