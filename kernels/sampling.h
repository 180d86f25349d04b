// Sampling routines and their densities. Each has a chi-square test against its pdf in
// tests/sampling_test.cpp, run through tests/kernels/sampling_probe.cl on the OpenCL device.
//
// Written for a lane width (lanes.h); included by shading.h once per width, so no include guard.
// swell: expanded at every include

#if SWELL_LANES == 1
#define SWELL_PI 3.14159265358979323846f
#define SWELL_INV_PI 0.31830988618379067154f
#define SWELL_INV_2PI 0.15915494309189533577f

inline float uniform_hemisphere_pdf(void) {
  return SWELL_INV_2PI;
}
#endif

// Cosine-weighted direction on the hemisphere around +z, p(w) = cos(theta) / pi
// (Malley's method: a uniform point on the unit disk, r = sqrt(u1), projected up).
// The angle phi = 2 pi u2 is evaluated with sinpi/cospi(2 u2): their argument reduction is exact
// and cheap, where sin/cos of a radian argument go through a general reduction.
inline lane_vec3 sample_cosine_hemisphere(lane_float u1, lane_float u2) {
  lane_float r = sqrt(u1);
  return v3(r * cospi(2.0f * u2), r * sinpi(2.0f * u2), sqrt(fmax(1.0f - u1, 0.0f)));
}
inline lane_float cosine_hemisphere_pdf(lane_float cos_theta) {
  return fmax(cos_theta, 0.0f) * SWELL_INV_PI;
}

// Uniform direction on the hemisphere around +z, p(w) = 1 / (2 pi) (uniform_hemisphere_pdf):
// cos(theta) = u1 is uniform because the solid angle of a band is proportional to its height
// (Archimedes).
inline lane_vec3 sample_uniform_hemisphere(lane_float u1, lane_float u2) {
  lane_float z = u1;
  lane_float r = sqrt(fmax(1.0f - z * z, 0.0f));
  return v3(r * cospi(2.0f * u2), r * sinpi(2.0f * u2), z);
}

// A direction from a hemisphere strategy (--sampling uniform, or cosine for the others), and its
// density at wi.
SWELL_INLINE lane_vec3 sample_hemisphere(int sampling, lane_float u1, lane_float u2) {
  return sampling == SWELL_SAMPLING_UNIFORM ? sample_uniform_hemisphere(u1, u2)
                                            : sample_cosine_hemisphere(u1, u2);
}
SWELL_INLINE lane_float hemisphere_pdf(int sampling, lane_vec3 wi) {
  lane_float pdf = sampling == SWELL_SAMPLING_UNIFORM ? (lane_float)(uniform_hemisphere_pdf())
                                                      : cosine_hemisphere_pdf(wi.z);
  return select((lane_float)(0.0f), pdf, wi.z > 0.0f);
}

// Uniform point on a triangle as the barycentrics (b1, b2) of v1 and v2, p = 1 / area
// (Pharr, Jakob, Humphreys, PBR 3rd ed., 13.6.5: b0 = 1 - sqrt(u1), b1 = u2 sqrt(u1)).
inline void sample_uniform_triangle(lane_float u1, lane_float u2, lane_float* b1, lane_float* b2) {
  lane_float su = sqrt(u1);
  *b1 = u2 * su;
  *b2 = su - u2 * su;
}

// Orthonormal basis (t, b) around a unit normal n, without branches on the normal's direction
// other than its sign (Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 2017).
inline void orthonormal_basis(lane_vec3 n, lane_vec3* t, lane_vec3* b) {
  lane_float s = select((lane_float)(-1.0f), (lane_float)(1.0f), n.z >= 0.0f);
  lane_float a = -1.0f / (s + n.z);
  lane_float c = n.x * n.y * a;
  *t = v3(1.0f + s * n.x * n.x * a, s * c, -s * n.x);
  *b = v3(c, s + n.y * n.y * a, -n.y);
}

// Pick one of n entries of a cumulative distribution (cdf[n - 1] == 1) by binary search for the
// first entry whose cdf exceeds u. A lane whose search has ended (lo == hi) waits, masked out, for
// the others, which may need one step more.
inline lane_int sample_emitter_index(__global const Emitter* emitters, int n, lane_float u) {
  lane_int lo = 0, hi = n - 1;
#define SWELL_EMITTER_CDF(i) emitters[i].cdf
  while (lane_any(lo < hi)) {
    lane_int mid = (lo + hi) >> 1;
    lane_int searching = lo < hi;
    lane_int below = lane_gather_float(SWELL_EMITTER_CDF, mid) > u;
    hi = select(hi, mid, searching & below);
    lo = select(lo, mid + 1, searching & !below);
  }
#undef SWELL_EMITTER_CDF
  return lo;
}

// Where u falls within the cdf step [lo, hi) that a search found for it, lo taken as 0 for the
// first step: (u - lo) / (hi - lo), clamped into [0, 1) against rounding. Both the emitter table
// (emitter_remainder) and the environment's row and column cdfs (cdf_remainder) reuse their
// number this way.
inline lane_float step_remainder(lane_float u, lane_float lo, lane_float hi, lane_int first) {
  lo = select(lo, (lane_float)(0.0f), first);
  return clamp((u - lo) / (hi - lo), 0.0f, 0x1.fffffep-1f);
}

// Where u falls within the cdf step of the emitter that sample_emitter_index picked for it:
// (u - cdf[e - 1]) / (cdf[e] - cdf[e - 1]), uniform in [0, 1) again and independent of the
// choice. Light sampling draws the point on the emitter from it and the pair's second number,
// so one 2D pair both picks the emitter and places the point, and the pair's stratification
// carries over to the points on every emitter (Cycles reuses its light number in the same way).
inline lane_float emitter_remainder(__global const Emitter* emitters, lane_int e, lane_float u) {
#define SWELL_EMITTER_CDF(i) emitters[i].cdf
  lane_float hi = lane_gather_float(SWELL_EMITTER_CDF, e);
  lane_float lo = lane_gather_float(SWELL_EMITTER_CDF, max(e - 1, 0));
#undef SWELL_EMITTER_CDF
  return step_remainder(u, lo, hi, e == 0);
}

// Veach's power heuristic with beta = 2 (Veach and Guibas, SIGGRAPH 1995): the weight of the
// strategy with density pa when the other strategy has density pb.
inline lane_float power_heuristic(lane_float pa, lane_float pb) {
  lane_float a = pa * pa, b = pb * pb;
  return select((lane_float)(0.0f), a / (a + b), a + b > 0.0f);
}
