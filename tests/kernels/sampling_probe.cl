// Exposes the device sampling routines to tests/sampling_test.cpp: each probe draws its random
// numbers exactly as the renderer does (the key of pixel i, sample 0, at bounce 0).
#include "kernels/probe_args.h"
#include "shading.h"
#include "shared/device_types.h"
#include "shared/kernel_args.h"

// Direction (xyz, in the local frame, z along the normal) and its pdf (w).
__kernel void probe_hemisphere(SWELL_PARAMS(ProbeHemisphere)) {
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
__kernel void probe_hemisphere_pdf(SWELL_PARAMS(ProbeHemispherePdf)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  pdf[i] = cosine ? cosine_hemisphere_pdf(directions[i].z) : uniform_hemisphere_pdf();
}

// Barycentrics (b1, b2) of uniform points on a triangle.
__kernel void probe_triangle(SWELL_PARAMS(ProbeTriangle)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  uint key = path_key(seed, i, 0);
  float b1, b2;
  sample_uniform_triangle(rng_uniform(key, rng_counter(0, SWELL_RNG_LIGHT_U)),
                          rng_uniform(key, rng_counter(0, SWELL_RNG_LIGHT_V)), &b1, &b2);
  out[i] = (float2)(b1, b2);
}

// Emitter indices chosen from the light-sampling table.
__kernel void probe_emitter(SWELL_PARAMS(ProbeEmitter)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  uint key = path_key(seed, i, 0);
  out[i] = sample_emitter_index(emitters, n_emitters,
                                rng_uniform(key, rng_counter(0, SWELL_RNG_LIGHT_U)));
}

// The emitter chosen for each number, and what remains of the number within its cdf step
// (emitter_remainder): (emitter, remainder).
__kernel void probe_emitter_remainder(SWELL_PARAMS(ProbeEmitterRemainder)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  float u = rng_uniform(path_key(seed, i, 0), rng_counter(0, SWELL_RNG_LIGHT_U));
  int e = sample_emitter_index(emitters, n_emitters, u);
  out[i] = (float2)((float)e, emitter_remainder(emitters, e, u));
}

// The orthonormal basis around given normals: t (xyz) and b (xyz).
__kernel void probe_basis(SWELL_PARAMS(ProbeBasis)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  float3 t, b;
  orthonormal_basis(normals[i].xyz, &t, &b);
  t_out[i] = (float4)(t, 0.0f);
  b_out[i] = (float4)(b, 0.0f);
}

#if SWELL_SHADE_LANES == 8
// The 8-lane sampling routines (the CPU `shade` kernel's, shading.h) against the one-path ones:
// work-item i draws the inputs of samples 8i .. 8i + 7 in its lanes and counts the lanes where a
// wide result differs in any bit from the scalar result for the same inputs.
__kernel void probe_lanes_match(SWELL_PARAMS(ProbeLanesMatch)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  uint keys[8];
  for (int l = 0; l < 8; ++l) keys[l] = path_key(seed, 8 * i + l, 0);
  uint8 key = vload8(0, keys);
  uint c1 = rng_counter(0, SWELL_RNG_BSDF_U), c2 = rng_counter(0, SWELL_RNG_BSDF_V);
  uint c3 = rng_counter(0, SWELL_RNG_ROULETTE);
  float8 u1 = rng_uniform_lanes(key, c1), u2 = rng_uniform_lanes(key, c2);
  float8 u3 = rng_uniform_lanes(key, c3);
  Vec3_lanes cosine = sample_cosine_hemisphere_lanes(u1, u2);
  Vec3_lanes uniform = sample_uniform_hemisphere_lanes(u1, u2);
  float8 pdf = cosine_hemisphere_pdf_lanes(cosine.z);
  float8 b1, b2;
  sample_uniform_triangle_lanes(u1, u2, &b1, &b2);
  int8 emitter = sample_emitter_index_lanes(emitters, n_emitters, u3);
  float8 remainder = emitter_remainder_lanes(emitters, emitter, u3);
  Vec3_lanes t, b;
  orthonormal_basis_lanes(cosine, &t, &b);
  // Points from near the origin (the absolute offset) to far from it (the ULP offset).
  Vec3_lanes x = v3_lanes(u1 * 10.0f - 5.0f, u2 * 1e-3f, u3 * 1e4f);
  Vec3_lanes moved = offset_ray_origin_lanes(x, uniform);
  float8 weight = power_heuristic_lanes(u1, u3);
  float8 wide[21] = {u1,        u2,        u3,  cosine.x, cosine.y, cosine.z, uniform.x,
                     uniform.y, uniform.z, pdf, b1,       b2,       t.x,      t.y,
                     t.z,       b.x,       b.y, b.z,      moved.x,  moved.y,  moved.z};
  float lanes[21][8];
  for (int f = 0; f < 21; ++f) vstore8(wide[f], 0, lanes[f]);
  int emitters_wide[8];
  vstore8(emitter, 0, emitters_wide);
  float weights[8], remainders[8];
  vstore8(weight, 0, weights);
  vstore8(remainder, 0, remainders);
  int bad = 0;
  for (int l = 0; l < 8; ++l) {
    float s1 = rng_uniform(keys[l], c1), s2 = rng_uniform(keys[l], c2);
    float s3 = rng_uniform(keys[l], c3);
    float3 sc = sample_cosine_hemisphere(s1, s2);
    float3 su = sample_uniform_hemisphere(s1, s2);
    float sb1, sb2;
    sample_uniform_triangle(s1, s2, &sb1, &sb2);
    float3 st, sb;
    orthonormal_basis(sc, &st, &sb);
    float3 smoved = offset_ray_origin((float3)(s1 * 10.0f - 5.0f, s2 * 1e-3f, s3 * 1e4f), su);
    float scalar[21] = {
        s1,      s2,  s3,   sc.x, sc.y, sc.z, su.x, su.y, su.z,     cosine_hemisphere_pdf(sc.z),
        sb1,     sb2, st.x, st.y, st.z, sb.x, sb.y, sb.z, smoved.x, smoved.y,
        smoved.z};
    int se = sample_emitter_index(emitters, n_emitters, s3);
    bool same = se == emitters_wide[l] &&
                as_uint(emitter_remainder(emitters, se, s3)) == as_uint(remainders[l]) &&
                as_uint(power_heuristic(s1, s3)) == as_uint(weights[l]);
    for (int f = 0; f < 21; ++f) same = same && as_uint(scalar[f]) == as_uint(lanes[f][l]);
    if (!same) ++bad;
  }
  mismatches[i] = bad;
}
#endif

// Directions uniform over the spherical triangle v0 v1 v2 seen from x (triangle_light.h), with
// the triangle's solid angle in w.
__kernel void probe_spherical_triangle(SWELL_PARAMS(ProbeSphericalTriangle)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  uint key = path_key(seed, i, 0);
  SphericalTriangle st = spherical_triangle(x.xyz, v0.xyz, v1.xyz, v2.xyz);
  float3 w = sample_spherical_triangle(&st, rng_uniform(key, rng_counter(0, SWELL_RNG_LIGHT_U)),
                                       rng_uniform(key, rng_counter(0, SWELL_RNG_LIGHT_V)));
  out[i] = (float4)(w, st.solid_angle);
}

#if SWELL_SHADE_LANES == 8
// The 8-lane spherical triangle routines against the one-path ones, as probe_lanes_match: lane l
// of work-item i looks from a point of its own at the triangle and draws sample 8i + l.
__kernel void probe_spherical_lanes_match(SWELL_PARAMS(ProbeSphericalLanesMatch)) {
  uint i = get_global_id(0);
  if (i >= n) return;
  uint keys[8];
  for (int l = 0; l < 8; ++l) keys[l] = path_key(seed, 8 * i + l, 0);
  uint8 key = vload8(0, keys);
  uint c1 = rng_counter(0, SWELL_RNG_LIGHT_U), c2 = rng_counter(0, SWELL_RNG_LIGHT_V);
  uint c3 = rng_counter(0, SWELL_RNG_BSDF_U);
  float8 u1 = rng_uniform_lanes(key, c1), u2 = rng_uniform_lanes(key, c2);
  float8 u3 = rng_uniform_lanes(key, c3);
  Vec3_lanes x = v3_lanes(u3 - 0.5f, u1 * u2 - 0.5f, 0.3f * u3 - 0.1f);
  SphericalTriangle_lanes st = spherical_triangle_lanes(
      x, v3_lanes(v0.x, v0.y, v0.z), v3_lanes(v1.x, v1.y, v1.z), v3_lanes(v2.x, v2.y, v2.z));
  Vec3_lanes w = sample_spherical_triangle_lanes(&st, u1, u2);
  float lanes[4][8];
  vstore8(w.x, 0, lanes[0]);
  vstore8(w.y, 0, lanes[1]);
  vstore8(w.z, 0, lanes[2]);
  vstore8(st.solid_angle, 0, lanes[3]);
  int bad = 0;
  for (int l = 0; l < 8; ++l) {
    float s1 = rng_uniform(keys[l], c1), s2 = rng_uniform(keys[l], c2);
    float s3 = rng_uniform(keys[l], c3);
    float3 sx = (float3)(s3 - 0.5f, s1 * s2 - 0.5f, 0.3f * s3 - 0.1f);
    SphericalTriangle sst = spherical_triangle(sx, v0.xyz, v1.xyz, v2.xyz);
    float3 sw = sample_spherical_triangle(&sst, s1, s2);
    float scalar[4] = {sw.x, sw.y, sw.z, sst.solid_angle};
    bool same = true;
    for (int f = 0; f < 4; ++f) same = same && as_uint(scalar[f]) == as_uint(lanes[f][l]);
    if (!same) ++bad;
  }
  mismatches[i] = bad;
}
#endif

// Whether ray i may meet an emissive triangle (ray_may_find_emission, path_vertex.h): bit 0 at
// width 1 and, where the program has the 8-lane code, bit 1 at width 8, work-item i testing
// rays 8i .. 8i + 7 (n a multiple of 8). Without the 8-lane code bit 1 repeats bit 0.
__kernel void probe_emission_box(SWELL_PARAMS(ProbeEmissionBox)) {
  uint i = get_global_id(0);
  if (8 * i + 8 > n) return;
  int one[8], wide[8];
  for (int l = 0; l < 8; ++l) {
    one[l] = ray_may_find_emission(fc, origins[8 * i + l].xyz, directions[8 * i + l].xyz) ? 1 : 0;
    wide[l] = one[l];
  }
#if SWELL_SHADE_LANES == 8
  float c[6][8];
  for (int l = 0; l < 8; ++l) {
    float4 o = origins[8 * i + l], d = directions[8 * i + l];
    c[0][l] = o.x;
    c[1][l] = o.y;
    c[2][l] = o.z;
    c[3][l] = d.x;
    c[4][l] = d.y;
    c[5][l] = d.z;
  }
  Vec3_lanes o = v3_lanes(vload8(0, c[0]), vload8(0, c[1]), vload8(0, c[2]));
  Vec3_lanes d = v3_lanes(vload8(0, c[3]), vload8(0, c[4]), vload8(0, c[5]));
  vstore8(ray_may_find_emission_lanes(fc, o, d) != 0, 0, wide);
#endif
  for (int l = 0; l < 8; ++l) out[8 * i + l] = one[l] | (wide[l] != 0 ? 2 : 0);
}
