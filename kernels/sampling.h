// Sampling routines and their densities. Each has a chi-square test against its pdf in
// tests/sampling_test.cpp, run through tests/kernels/sampling_probe.cl on the OpenCL device.
#ifndef SWELL_SAMPLING_H
#define SWELL_SAMPLING_H

#include "shared/device_types.h"

#define SWELL_PI 3.14159265358979323846f
#define SWELL_INV_PI 0.31830988618379067154f
#define SWELL_INV_2PI 0.15915494309189533577f

// Cosine-weighted direction on the hemisphere around +z, p(w) = cos(theta) / pi
// (Malley's method: a uniform point on the unit disk, r = sqrt(u1), projected up).
// The angle phi = 2 pi u2 is evaluated with sinpi/cospi(2 u2): their argument reduction is exact
// and cheap, where sin/cos of a radian argument go through a general reduction.
inline float3 sample_cosine_hemisphere(float u1, float u2) {
  float r = sqrt(u1);
  return (float3)(r * cospi(2.0f * u2), r * sinpi(2.0f * u2), sqrt(fmax(0.0f, 1.0f - u1)));
}
inline float cosine_hemisphere_pdf(float cos_theta) {
  return fmax(cos_theta, 0.0f) * SWELL_INV_PI;
}

// Uniform direction on the hemisphere around +z, p(w) = 1 / (2 pi): cos(theta) = u1 is uniform
// because the solid angle of a band is proportional to its height (Archimedes).
inline float3 sample_uniform_hemisphere(float u1, float u2) {
  float z = u1;
  float r = sqrt(fmax(0.0f, 1.0f - z * z));
  return (float3)(r * cospi(2.0f * u2), r * sinpi(2.0f * u2), z);
}
inline float uniform_hemisphere_pdf(void) {
  return SWELL_INV_2PI;
}

// Uniform point on a triangle as the barycentrics (b1, b2) of v1 and v2, p = 1 / area
// (Pharr, Jakob, Humphreys, PBR 3rd ed., 13.6.5: b0 = 1 - sqrt(u1), b1 = u2 sqrt(u1)).
inline float2 sample_uniform_triangle(float u1, float u2) {
  float su = sqrt(u1);
  return (float2)(u2 * su, su - u2 * su);
}

// Orthonormal basis (t, b) around a unit normal n, without branches on the normal's direction
// other than its sign (Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 2017).
inline void orthonormal_basis(float3 n, float3* t, float3* b) {
  float s = n.z >= 0.0f ? 1.0f : -1.0f;
  float a = -1.0f / (s + n.z);
  float c = n.x * n.y * a;
  *t = (float3)(1.0f + s * n.x * n.x * a, s * c, -s * n.x);
  *b = (float3)(c, s + n.y * n.y * a, -n.y);
}

// Pick one of n entries of a cumulative distribution (cdf[n - 1] == 1) by binary search for the
// first entry whose cdf exceeds u.
inline int sample_emitter_index(__global const Emitter* emitters, int n, float u) {
  int lo = 0, hi = n - 1;
  while (lo < hi) {
    int mid = (lo + hi) >> 1;
    if (emitters[mid].cdf > u) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  return lo;
}

// Veach's power heuristic with beta = 2 (Veach and Guibas, SIGGRAPH 1995): the weight of the
// strategy with density pa when the other strategy has density pb.
inline float power_heuristic(float pa, float pb) {
  float a = pa * pa, b = pb * pb;
  return a + b > 0.0f ? a / (a + b) : 0.0f;
}

#endif  // SWELL_SAMPLING_H
