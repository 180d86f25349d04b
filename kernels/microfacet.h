// The GGX microfacet distribution and dielectric Fresnel, in the local shading frame (z along the
// shading normal), one path per work-item. Used by the glossy and rough-glass lobes (bsdf.h) and
// tested against their pdfs by tests/sampling_test.cpp (chi-square, reciprocity, albedo).
#ifndef SWELL_MICROFACET_H
#define SWELL_MICROFACET_H

// Below this alpha the distribution is too sharp for float; both lobes clamp to it.
#define SWELL_MIN_ALPHA 1e-3f

// The GGX (Trowbridge-Reitz) normal distribution D(m) for a microfacet normal m with m.z > 0:
// alpha^2 / (pi (cos^2(theta_m) (alpha^2 - 1) + 1)^2) (Walter, Marschner, Li, Torrance,
// "Microfacet Models for Refraction through Rough Surfaces", EGSR 2007, eq. 33).
inline float ggx_d(float3 m, float alpha) {
  if (m.z <= 0.0f) return 0.0f;
  float a2 = alpha * alpha;
  float t = m.z * m.z * (a2 - 1.0f) + 1.0f;
  return a2 / (SWELL_PI * t * t);
}

// Smith's masking term for GGX, G1(w) = 2 / (1 + sqrt(1 + alpha^2 tan^2(theta))) (Walter et al.
// 2007, eq. 34), written with cos^2 so it needs no tangent: 2|z| / (|z| + sqrt(a^2 (1-z^2) + z^2)).
// The separable shadowing-masking of Cycles' GGX is G1(wo) G1(wi).
inline float ggx_g1(float3 w, float alpha) {
  float z = fabs(w.z);
  float a2 = alpha * alpha;
  return 2.0f * z / (z + sqrt(fmax(a2 * (1.0f - z * z) + z * z, 0.0f)));
}

// A microfacet normal drawn from the distribution of normals visible from wo (wo.z > 0), with
// density D_wo(m) = G1(wo) max(0, wo.m) D(m) / wo.z (ggx_vndf_pdf). Heitz, "Sampling the GGX
// Distribution of Visible Normals", JCGT 7(4), 2018, listing 1: stretch wo to the hemisphere
// configuration, sample the projected disk of a half-sphere, unstretch.
inline float3 ggx_sample_vndf(float3 wo, float alpha, float u1, float u2) {
  float3 vh = normalize((float3)(alpha * wo.x, alpha * wo.y, wo.z));
  float lensq = vh.x * vh.x + vh.y * vh.y;
  float3 t1 =
      lensq > 0.0f ? (float3)(-vh.y, vh.x, 0.0f) * rsqrt(lensq) : (float3)(1.0f, 0.0f, 0.0f);
  float3 t2 = cross(vh, t1);
  float r = sqrt(u1);
  float p1 = r * cospi(2.0f * u2);
  float p2 = r * sinpi(2.0f * u2);
  float s = 0.5f * (1.0f + vh.z);
  p2 = (1.0f - s) * sqrt(fmax(1.0f - p1 * p1, 0.0f)) + s * p2;
  float3 nh = p1 * t1 + p2 * t2 + sqrt(fmax(1.0f - p1 * p1 - p2 * p2, 0.0f)) * vh;
  return normalize((float3)(alpha * nh.x, alpha * nh.y, fmax(nh.z, 0.0f)));
}

// The density of visible normals D_wo(m) (Heitz 2018, eq. 3), per unit solid angle of m.
inline float ggx_vndf_pdf(float3 wo, float3 m, float alpha) {
  float wo_m = dot(wo, m);
  if (wo.z <= 0.0f || wo_m <= 0.0f) return 0.0f;
  return ggx_g1(wo, alpha) * wo_m * ggx_d(m, alpha) / wo.z;
}

// Fresnel reflectance of a smooth dielectric interface for unpolarised light arriving at
// cos_i > 0 from the side whose index is 1, where eta is the other side's index over this one's.
// Exact (PBR 3rd ed., eq. 8.4); 1 under total internal reflection. *cos_t gets the cosine of
// the refracted direction (0 under total internal reflection).
inline float fresnel_dielectric(float cos_i, float eta, float* cos_t) {
  float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1.0f) {
    *cos_t = 0.0f;
    return 1.0f;
  }
  float ct = sqrt(1.0f - sin2_t);
  *cos_t = ct;
  float rs = (cos_i - eta * ct) / (cos_i + eta * ct);
  float rp = (eta * cos_i - ct) / (eta * cos_i + ct);
  return 0.5f * (rs * rs + rp * rp);
}

// wo reflected about the unit normal m.
inline float3 reflect_about(float3 wo, float3 m) {
  return 2.0f * dot(wo, m) * m - wo;
}

// wo refracted through the unit normal m (dot(wo, m) = cos_i > 0, refracted cosine cos_t) into
// the side of relative index eta (Snell: sin_t = sin_i / eta; PBR 3rd ed., eq. 8.8).
inline float3 refract_through(float3 wo, float3 m, float eta, float cos_i, float cos_t) {
  return (cos_i / eta - cos_t) * m - wo / eta;
}

#endif  // SWELL_MICROFACET_H
