// The GGX microfacet distribution and dielectric Fresnel, in the local shading frame (z along the
// shading normal). Used by the glossy and rough-glass lobes (bsdf.h) and tested against their
// pdfs by tests/bsdf_test.cpp (chi-square, reciprocity, albedo).
//
// Written for a lane width (lanes.h); included by shading.h once per width, so no include guard.
// swell: expanded at every include

#if SWELL_LANES == 1
// Below this alpha the distribution is too sharp for float; both lobes clamp to it.
#define SWELL_MIN_ALPHA 1e-3f
#endif

// The GGX (Trowbridge-Reitz) normal distribution D(m) for a microfacet normal m with m.z > 0:
// alpha^2 / (pi (cos^2(theta_m) (alpha^2 - 1) + 1)^2) (Walter, Marschner, Li, Torrance,
// "Microfacet Models for Refraction through Rough Surfaces", EGSR 2007, eq. 33); 0 below.
SWELL_INLINE lane_float ggx_d(lane_vec3 m, lane_float alpha) {
  lane_float a2 = alpha * alpha;
  lane_float t = m.z * m.z * (a2 - 1.0f) + 1.0f;
  return select((lane_float)(0.0f), a2 / (SWELL_PI * t * t), m.z > 0.0f);
}

// Smith's masking term for GGX, G1(w) = 2 / (1 + sqrt(1 + alpha^2 tan^2(theta))) (Walter et al.
// 2007, eq. 34), written with cos^2 so it needs no tangent: 2|z| / (|z| + sqrt(a^2 (1-z^2) + z^2)).
// The separable shadowing-masking of Cycles' GGX is G1(wo) G1(wi).
SWELL_INLINE lane_float ggx_g1(lane_vec3 w, lane_float alpha) {
  lane_float z = fabs(w.z);
  lane_float a2 = alpha * alpha;
  return 2.0f * z / (z + sqrt(fmax(a2 * (1.0f - z * z) + z * z, 0.0f)));
}

// A microfacet normal drawn from the distribution of normals visible from wo (wo.z > 0), with
// density D_wo(m) = G1(wo) max(0, wo.m) D(m) / wo.z (ggx_vndf_pdf). Heitz, "Sampling the GGX
// Distribution of Visible Normals", JCGT 7(4), 2018, listing 1: stretch wo to the hemisphere
// configuration, sample the projected disk of a half-sphere, unstretch.
SWELL_INLINE lane_vec3 ggx_sample_vndf(lane_vec3 wo, lane_float alpha, lane_float u1,
                                       lane_float u2) {
  lane_vec3 vh = v3_normalize(v3(alpha * wo.x, alpha * wo.y, wo.z));
  lane_float lensq = vh.x * vh.x + vh.y * vh.y;
  lane_float inv_len = 1.0f / sqrt(fmax(lensq, 1e-30f));
  lane_vec3 t1 =
      v3_select(v3(1.0f, 0.0f, 0.0f), v3(-vh.y * inv_len, vh.x * inv_len, 0.0f), lensq > 0.0f);
  lane_vec3 t2 = v3_cross(vh, t1);
  lane_float r = sqrt(u1);
  lane_float p1 = r * cospi(2.0f * u2);
  lane_float p2 = r * sinpi(2.0f * u2);
  lane_float s = 0.5f * (1.0f + vh.z);
  p2 = (1.0f - s) * sqrt(fmax(1.0f - p1 * p1, 0.0f)) + s * p2;
  lane_vec3 nh = v3_add(v3_add(v3_scale(t1, p1), v3_scale(t2, p2)),
                        v3_scale(vh, sqrt(fmax(1.0f - p1 * p1 - p2 * p2, 0.0f))));
  return v3_normalize(v3(alpha * nh.x, alpha * nh.y, fmax(nh.z, 0.0f)));
}

// The density of visible normals D_wo(m) (Heitz 2018, eq. 3), per unit solid angle of m.
SWELL_INLINE lane_float ggx_vndf_pdf(lane_vec3 wo, lane_vec3 m, lane_float alpha) {
  lane_float wo_m = v3_dot(wo, m);
  return select((lane_float)(0.0f), ggx_g1(wo, alpha) * wo_m * ggx_d(m, alpha) / wo.z,
                (wo.z > 0.0f) & (wo_m > 0.0f));
}

// Fresnel reflectance of a smooth dielectric interface for unpolarised light arriving at
// cos_i > 0 from the side whose index is 1, where eta is the other side's index over this one's.
// Exact (PBR 3rd ed., eq. 8.4); 1 under total internal reflection. *cos_t gets the cosine of
// the refracted direction (0 under total internal reflection).
SWELL_INLINE lane_float fresnel_dielectric(lane_float cos_i, lane_float eta, lane_float* cos_t) {
  lane_float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
  lane_int total = sin2_t >= 1.0f;
  lane_float ct = sqrt(fmax(1.0f - sin2_t, 0.0f));
  *cos_t = select(ct, (lane_float)(0.0f), total);
  lane_float rs = (cos_i - eta * ct) / (cos_i + eta * ct);
  lane_float rp = (eta * cos_i - ct) / (eta * cos_i + ct);
  return select(0.5f * (rs * rs + rp * rp), (lane_float)(1.0f), total);
}

// wo reflected about the unit normal m.
SWELL_INLINE lane_vec3 reflect_about(lane_vec3 wo, lane_vec3 m) {
  return v3_sub(v3_scale(m, 2.0f * v3_dot(wo, m)), wo);
}

// wo refracted through the unit normal m (dot(wo, m) = cos_i > 0, refracted cosine cos_t) into
// the side of relative index eta (Snell: sin_t = sin_i / eta; PBR 3rd ed., eq. 8.8).
SWELL_INLINE lane_vec3 refract_through(lane_vec3 wo, lane_vec3 m, lane_float eta, lane_float cos_i,
                                       lane_float cos_t) {
  return v3_sub(v3_scale(m, cos_i / eta - cos_t), v3_scale(wo, 1.0f / eta));
}
