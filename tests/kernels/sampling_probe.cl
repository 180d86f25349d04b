// Exposes the device sampling routines to tests/sampling_test.cpp: each probe draws its random
// numbers exactly as the renderer does (the key of pixel i, sample 0, at bounce 0).
#include "shading.h"
#include "shared/device_types.h"

// Direction (xyz, in the local frame, z along the normal) and its pdf (w).
__kernel void probe_hemisphere(uint seed, int cosine, uint n, __global float4* out) {
  uint i = get_global_id(0);
  if (i >= n) return;
  uint key = path_key(seed, i, 0);
  float u1 = rng_uniform(key, rng_counter(0, SWELL_RNG_BSDF_U));
  float u2 = rng_uniform(key, rng_counter(0, SWELL_RNG_BSDF_V));
  float3 w = cosine ? sample_cosine_hemisphere(u1, u2) : sample_uniform_hemisphere(u1, u2);
  float pdf = cosine ? cosine_hemisphere_pdf(w.z) : uniform_hemisphere_pdf();
  out[i] = (float4)(w, pdf);
}

// The pdfs at given directions (for integrating them over bins).
__kernel void probe_hemisphere_pdf(int cosine, uint n, __global const float4* directions,
                                   __global float* pdf) {
  uint i = get_global_id(0);
  if (i >= n) return;
  pdf[i] = cosine ? cosine_hemisphere_pdf(directions[i].z) : uniform_hemisphere_pdf();
}

// Barycentrics (b1, b2) of uniform points on a triangle.
__kernel void probe_triangle(uint seed, uint n, __global float2* out) {
  uint i = get_global_id(0);
  if (i >= n) return;
  uint key = path_key(seed, i, 0);
  float b1, b2;
  sample_uniform_triangle(rng_uniform(key, rng_counter(0, SWELL_RNG_LIGHT_U)),
                          rng_uniform(key, rng_counter(0, SWELL_RNG_LIGHT_V)), &b1, &b2);
  out[i] = (float2)(b1, b2);
}

// Emitter indices chosen from the light-sampling table.
__kernel void probe_emitter(uint seed, uint n, __global const Emitter* emitters, int n_emitters,
                            __global int* out) {
  uint i = get_global_id(0);
  if (i >= n) return;
  uint key = path_key(seed, i, 0);
  out[i] = sample_emitter_index(emitters, n_emitters,
                                rng_uniform(key, rng_counter(0, SWELL_RNG_LIGHT_SELECT)));
}

// The orthonormal basis around given normals: t (xyz) and b (xyz).
__kernel void probe_basis(uint n, __global const float4* normals, __global float4* t_out,
                          __global float4* b_out) {
  uint i = get_global_id(0);
  if (i >= n) return;
  float3 t, b;
  orthonormal_basis(normals[i].xyz, &t, &b);
  t_out[i] = (float4)(t, 0.0f);
  b_out[i] = (float4)(b, 0.0f);
}
