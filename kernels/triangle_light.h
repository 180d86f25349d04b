// Sampling a direction towards an emitting triangle: by area, or by the solid angle it covers.
//
// Area sampling picks a uniform point y on the triangle; its solid-angle density seen from x is
// dist^2 / (area cos_y), which grows without bound as x approaches the light. A point 1 cm from
// a light (the ceiling above the Cornell box's two-sided light) then gets rare, huge samples.
// Solid-angle sampling (Arvo, "Stratified Sampling of Spherical Triangles", SIGGRAPH 1995) draws
// the direction uniformly over the spherical triangle the light covers, density 1 / Omega, which
// stays bounded. It costs inverse trigonometry, so as in Cycles it is used only where it pays:
// where x is close to the light's plane compared with the light's size; farther away the two
// densities are nearly the same.
//
// acos comes from env_atan2 and sin/cos from sinpi/cospi, not the radian built-ins, which PoCL
// rounds differently at width 8 and width 1 (environment.h); the films of the two integrators
// stay bit-identical.
// swell: expanded at every include

// Solid-angle sampling is used where x is closer to the light's plane than the light's longest
// edge over SWELL_SOLID_ANGLE_NEAR. Cycles divides by 1; at 4 the two-sided Cornell reference
// (256x256, 256 spp, 64 bounces) has the same relMSE (0.01237 and 0.01227, seeds 1 and 2, as at
// 1) and the one-sided box renders a few percent faster, because fewer vertices pay for the
// inverse trigonometry where the two densities are nearly equal anyway. An OpenCL build option
// (--cl-options -DSWELL_SOLID_ANGLE_NEAR=...) for experiments.
#ifndef SWELL_SOLID_ANGLE_NEAR
#define SWELL_SOLID_ANGLE_NEAR 4.0f
#endif

// acos(x) = atan2(sqrt(1 - x^2), x), for x in [-1, 1] (clamped first, against rounding).
SWELL_INLINE lane_float arith_acos(lane_float x) {
  x = fmin(fmax(x, -1.0f), 1.0f);
  return env_atan2(sqrt(fmax((1.0f - x) * (1.0f + x), 0.0f)), x);
}

// Whether light sampling draws the direction towards the triangle v0 v1 v2 (unit normal ng) from
// x by solid angle: fc->emitter_sampling asks for it and x is close to the triangle's plane
// (SWELL_SOLID_ANGLE_NEAR). The same test decides the density that MIS uses for a
// BSDF ray that hits the light, so both agree on which density the light sample had.
// A one-sided light sends nothing to a point behind its plane, by either strategy, so there the
// cheaper area sample is drawn and found not to face x: the same image, without the spherical
// triangle's trigonometry on the ceiling around the Cornell box's light.
SWELL_INLINE lane_int use_solid_angle(__constant const FrameConstants* fc, lane_vec3 x,
                                      lane_vec3 v0, lane_vec3 v1, lane_vec3 v2, lane_vec3 ng) {
  if (fc->emitter_sampling != SWELL_EMITTER_SAMPLING_SOLID_ANGLE) return (lane_int)(0);
  lane_vec3 e0 = v3_sub(v1, v0), e1 = v3_sub(v2, v0), e2 = v3_sub(v2, v1);
  lane_float longest2 = fmax(v3_dot(e0, e0), fmax(v3_dot(e1, e1), v3_dot(e2, e2)));
  lane_float plane = v3_dot(ng, v3_sub(v0, x));  // < 0 in front of the emitting face
  lane_int near = longest2 > SWELL_SOLID_ANGLE_NEAR * SWELL_SOLID_ANGLE_NEAR * plane * plane;
  return fc->two_sided_lights ? near : near & (plane < 0.0f);
}

// The triangle v0 v1 v2 projected onto the unit sphere around x: the unit directions a, b, c
// to its vertices, the interior angle alpha at a and its area Omega = alpha + beta + gamma - pi
// (Girard's theorem). The interior angle at a vertex is the angle between the planes through x
// and its two edges, so it comes from the planes' normals.
typedef struct SphericalTriangle {
  lane_vec3 a, b, c;
  lane_float alpha, cos_alpha, sin_alpha;
  lane_float solid_angle;
} SphericalTriangle;

SWELL_INLINE SphericalTriangle spherical_triangle(lane_vec3 x, lane_vec3 v0, lane_vec3 v1,
                                                  lane_vec3 v2) {
  SphericalTriangle st;
  st.a = v3_normalize(v3_sub(v0, x));
  st.b = v3_normalize(v3_sub(v1, x));
  st.c = v3_normalize(v3_sub(v2, x));
  lane_vec3 n_ab = v3_normalize(v3_cross(st.a, st.b));
  lane_vec3 n_ac = v3_normalize(v3_cross(st.a, st.c));
  lane_vec3 n_bc = v3_normalize(v3_cross(st.b, st.c));
  st.cos_alpha = fmin(fmax(v3_dot(n_ab, n_ac), -1.0f), 1.0f);
  st.sin_alpha = sqrt(fmax((1.0f - st.cos_alpha) * (1.0f + st.cos_alpha), 0.0f));
  st.alpha = arith_acos(st.cos_alpha);
  lane_float beta = arith_acos(-v3_dot(n_ab, n_bc));
  lane_float gamma = arith_acos(v3_dot(n_ac, n_bc));
  st.solid_angle = fmax(st.alpha + beta + gamma - SWELL_PI, 0.0f);
  return st;
}

// A direction uniform over the spherical triangle for (u1, u2) in [0, 1)^2, by Arvo's inversion:
// u1 picks the sub-triangle a b c' of area u1 * Omega (c' on the arc from a to c), then u2 a
// point on the arc from b to c' with cos(angle to b) uniform, which makes the density uniform.
SWELL_INLINE lane_vec3 sample_spherical_triangle(const SphericalTriangle* st, lane_float u1,
                                                 lane_float u2) {
  // The sub-triangle's area minus alpha, as a fraction of pi for sinpi/cospi.
  lane_float phi = (u1 * st->solid_angle - st->alpha) * SWELL_INV_PI;
  lane_float s = sinpi(phi), t = cospi(phi);
  lane_float u = t - st->cos_alpha;
  lane_float v = s + st->sin_alpha * v3_dot(st->a, st->b);
  // cos of the arc from a to c' (Arvo's q).
  lane_float det = (v * s + u * t) * st->sin_alpha;
  lane_float q =
      select((lane_float)(1.0f), ((v * t - u * s) * st->cos_alpha - v) / det, det != 0.0f);
  q = fmin(fmax(q, -1.0f), 1.0f);
  lane_vec3 c_perp = v3_normalize(v3_sub(st->c, v3_scale(st->a, v3_dot(st->c, st->a))));
  lane_vec3 c1 = v3_add(v3_scale(st->a, q), v3_scale(c_perp, sqrt(fmax(1.0f - q * q, 0.0f))));
  lane_float z = 1.0f - u2 * (1.0f - v3_dot(c1, st->b));
  lane_vec3 c1_perp = v3_normalize(v3_sub(c1, v3_scale(st->b, v3_dot(c1, st->b))));
  return v3_add(v3_scale(st->b, z), v3_scale(c1_perp, sqrt(fmax(1.0f - z * z, 0.0f))));
}
