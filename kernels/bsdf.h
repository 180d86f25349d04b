// A material's BSDF as the sum of its lobes (shared/device_types.h, Material), in the local
// shading frame (z along the shading normal, wo.z > 0 on the side the path arrived from), one
// path per work-item. The one implementation of the lobes: material_vertex.h calls it for the
// glossy and glass kernels and the megakernel, and tests/kernels/sampling_probe.cl for the tests.
//
//   diffuse  rho / pi
//   glossy   colour D(h) G1(wo) G1(wi) / (4 cos_o cos_i), GGX, h the half vector, no Fresnel
//            (Cycles 3.4's Glossy BSDF, GGX); sampled by visible normals (Heitz 2018)
//   mirror   colour times a delta in the reflected direction
//   glass    smooth: delta reflection with probability F and refraction with 1 - F, both scaled
//            by the colour (Cycles' sharp Glass BSDF); rough: Walter et al. 2007's GGX dielectric
//
// Sampling picks one lobe with the probabilities of Material::lobe_cdf, then a direction from
// it. For a non-delta lobe the estimate is f(wo, wi) cos / pdf(wi) with f the sum of the non-delta
// lobes and pdf their one-sample mixture sum_j P_j pdf_j(wi) (the balance heuristic over lobes,
// Veach 1997, 9.2.4); for a delta lobe it is colour / P_lobe and the pdf is reported as 0.
//
// Radiance is not scaled by 1/eta^2 across a refraction, as in Cycles; a path that enters and
// leaves a dielectric gets the same throughput either way, and the throughput of a clear smooth
// dielectric is exactly 1 (energy is conserved).
#ifndef SWELL_BSDF_H
#define SWELL_BSDF_H

#include "microfacet.h"

// The lobes of one material at one vertex.
typedef struct Lobes {
  float3 diffuse, glossy, mirror, glass;
  float alpha;        // glossy GGX alpha, clamped to SWELL_MIN_ALPHA
  float glass_alpha;  // rough glass GGX alpha (clamped), or 0 for smooth glass
  float eta;          // index of the side away from wo over the index of wo's side
  float cdf[4];       // Material::lobe_cdf: BSDF sampling picks the first lobe whose cdf exceeds u
  float p[4];         // the selection probability of each lobe, SWELL_LOBE_* order
} Lobes;

// `front`: the path arrived at the front face (from outside a closed dielectric).
inline Lobes load_lobes(__global const Material* m, int front) {
  Lobes l;
  l.diffuse = (float3)(m->diffuse[0], m->diffuse[1], m->diffuse[2]);
  l.glossy = (float3)(m->glossy[0], m->glossy[1], m->glossy[2]);
  l.mirror = (float3)(m->mirror[0], m->mirror[1], m->mirror[2]);
  l.glass = (float3)(m->glass[0], m->glass[1], m->glass[2]);
  l.alpha = fmax(m->alpha, SWELL_MIN_ALPHA);
  l.glass_alpha = m->glass_alpha > 0.0f ? fmax(m->glass_alpha, SWELL_MIN_ALPHA) : 0.0f;
  l.eta = front ? m->ior : 1.0f / m->ior;
  for (int i = 0; i < 4; ++i) {
    l.cdf[i] = m->lobe_cdf[i];
    l.p[i] = m->lobe_cdf[i] - (i > 0 ? m->lobe_cdf[i - 1] : 0.0f);
  }
  return l;
}

// Whether the material has a lobe that light sampling can reach (not a delta).
inline int has_smooth_lobe(const Lobes* l) {
  return l->p[SWELL_LOBE_DIFFUSE] > 0.0f || l->p[SWELL_LOBE_GLOSSY] > 0.0f ||
         (l->p[SWELL_LOBE_GLASS] > 0.0f && l->glass_alpha > 0.0f);
}

// A direction from a hemisphere strategy (--sampling uniform, or cosine for the others), and its
// density at wi.
inline float3 sample_hemisphere(int sampling, float u1, float u2) {
  return sampling == SWELL_SAMPLING_UNIFORM ? sample_uniform_hemisphere(u1, u2)
                                            : sample_cosine_hemisphere(u1, u2);
}
inline float hemisphere_pdf(int sampling, float3 wi) {
  if (wi.z <= 0.0f) return 0.0f;
  return sampling == SWELL_SAMPLING_UNIFORM ? uniform_hemisphere_pdf()
                                            : cosine_hemisphere_pdf(wi.z);
}

// The GGX reflection lobe without its colour: D(h) G1(wo) G1(wi) / (4 cos_o cos_i), and in
// *pdf the density of sampling wi by visible normals, D_wo(h) / (4 wo.h) (the Jacobian of
// reflection, Walter et al. 2007, eq. 14).
inline float ggx_reflection(float3 wo, float3 wi, float alpha, float* pdf) {
  *pdf = 0.0f;
  if (wo.z <= 0.0f || wi.z <= 0.0f) return 0.0f;
  float3 h = normalize(wo + wi);
  float wo_h = dot(wo, h);
  if (wo_h <= 0.0f) return 0.0f;
  *pdf = ggx_vndf_pdf(wo, h, alpha) / (4.0f * wo_h);
  return ggx_d(h, alpha) * ggx_g1(wo, alpha) * ggx_g1(wi, alpha) / (4.0f * wo.z * wi.z);
}

// The rough dielectric without its colour (Walter et al. 2007, eqs. 20 and 21 with the
// generalised half vector h = +-normalize(wo + eta wi) for refraction), and in *pdf the density
// of sampling wi: visible normals, then reflection with probability F(wo.h), with the Jacobians
// 1 / (4 wo.h) and eta^2 |wi.h| / (wo.h + eta wi.h)^2 (eq. 17). Without Walter's 1/eta^2
// radiance factor, as the smooth lobe (see the top of this file).
inline float rough_dielectric(float3 wo, float3 wi, float alpha, float eta, float* pdf) {
  *pdf = 0.0f;
  if (wo.z <= 0.0f || wi.z == 0.0f) return 0.0f;
  float cos_t;
  if (wi.z > 0.0f) {
    float3 h = normalize(wo + wi);
    float wo_h = dot(wo, h);
    if (wo_h <= 0.0f) return 0.0f;
    float f = fresnel_dielectric(wo_h, eta, &cos_t);
    *pdf = f * ggx_vndf_pdf(wo, h, alpha) / (4.0f * wo_h);
    return f * ggx_d(h, alpha) * ggx_g1(wo, alpha) * ggx_g1(wi, alpha) / (4.0f * wo.z * wi.z);
  }
  float3 h = normalize(wo + eta * wi);
  if (h.z < 0.0f) h = -h;
  float wo_h = dot(wo, h), wi_h = dot(wi, h);
  if (wo_h <= 0.0f || wi_h >= 0.0f) return 0.0f;  // not a refraction through h
  float f = fresnel_dielectric(wo_h, eta, &cos_t);
  float denom = wo_h + eta * wi_h;
  float jacobian = eta * eta * -wi_h / (denom * denom);
  *pdf = (1.0f - f) * ggx_vndf_pdf(wo, h, alpha) * jacobian;
  return (1.0f - f) * ggx_d(h, alpha) * ggx_g1(wo, alpha) * ggx_g1(wi, alpha) * wo_h * jacobian /
         (wo.z * -wi.z);
}

// f(wo, wi) of the non-delta lobes, and in *pdf the density with which bsdf_sample draws wi
// through them (each lobe's pdf times its selection probability).
inline float3 bsdf_eval(const Lobes* l, float3 wo, float3 wi, int sampling, float* pdf) {
  float3 f = (float3)(0.0f);
  float total = 0.0f;
  if (l->p[SWELL_LOBE_DIFFUSE] > 0.0f && wi.z > 0.0f) {
    f += l->diffuse * SWELL_INV_PI;
    total += l->p[SWELL_LOBE_DIFFUSE] * hemisphere_pdf(sampling, wi);
  }
  if (l->p[SWELL_LOBE_GLOSSY] > 0.0f) {
    float vndf_pdf;
    float g = ggx_reflection(wo, wi, l->alpha, &vndf_pdf);
    f += l->glossy * g;
    total += l->p[SWELL_LOBE_GLOSSY] *
             (sampling == SWELL_SAMPLING_BSDF ? vndf_pdf : hemisphere_pdf(sampling, wi));
  }
  if (l->p[SWELL_LOBE_GLASS] > 0.0f && l->glass_alpha > 0.0f) {
    float glass_pdf;
    f += l->glass * rough_dielectric(wo, wi, l->glass_alpha, l->eta, &glass_pdf);
    total += l->p[SWELL_LOBE_GLASS] * glass_pdf;
  }
  *pdf = total;
  return f;
}

// Draws wi for wo: a lobe by u_lobe, a direction by (u1, u2), and for glass reflection or
// refraction by u_fresnel. Sets *weight = f cos / pdf (or colour / P for a delta lobe) and *pdf
// (0 for a delta lobe); returns 0 when the draw gives no direction (a black material, a
// direction under the horizon, a pdf of zero).
SWELL_INLINE int bsdf_sample(const Lobes* l, float3 wo, int sampling, float u_lobe, float u1,
                             float u2, float u_fresnel, float3* wi, float3* weight, float* pdf) {
  int lobe = u_lobe < l->cdf[0]   ? SWELL_LOBE_DIFFUSE
             : u_lobe < l->cdf[1] ? SWELL_LOBE_GLOSSY
             : u_lobe < l->cdf[2] ? SWELL_LOBE_MIRROR
                                  : SWELL_LOBE_GLASS;
  if (l->p[lobe] <= 0.0f) return 0;  // a black material (every probability 0)
  *pdf = 0.0f;
  if (lobe == SWELL_LOBE_MIRROR) {
    *wi = (float3)(-wo.x, -wo.y, wo.z);
    *weight = l->mirror / l->p[lobe];
    return 1;
  }
  if (lobe == SWELL_LOBE_GLASS && l->glass_alpha == 0.0f) {
    float cos_t;
    float f = fresnel_dielectric(wo.z, l->eta, &cos_t);
    // Reflect with probability F and refract with 1 - F: the Fresnel factor cancels.
    *wi = u_fresnel < f ? (float3)(-wo.x, -wo.y, wo.z)
                        : (float3)(-wo.x / l->eta, -wo.y / l->eta, -cos_t);
    *weight = l->glass / l->p[lobe];
    return 1;
  }
  if (lobe == SWELL_LOBE_DIFFUSE ||
      (lobe == SWELL_LOBE_GLOSSY && sampling != SWELL_SAMPLING_BSDF)) {
    *wi = sample_hemisphere(sampling, u1, u2);
  } else if (lobe == SWELL_LOBE_GLOSSY) {  // GGX visible normals
    *wi = reflect_about(wo, ggx_sample_vndf(wo, l->alpha, u1, u2));
  } else {  // rough glass: a visible normal, then reflection or refraction through it
    float3 m = ggx_sample_vndf(wo, l->glass_alpha, u1, u2);
    float wo_m = dot(wo, m), cos_t;
    float f = fresnel_dielectric(wo_m, l->eta, &cos_t);
    int reflects = u_fresnel < f;
    *wi = reflects ? reflect_about(wo, m) : refract_through(wo, m, l->eta, wo_m, cos_t);
    // A steep microfacet can send either one to the wrong side: no direction then (bsdf_eval
    // would read it as the other event).
    if (reflects ? wi->z <= 0.0f : wi->z >= 0.0f) return 0;
  }
  float p;
  float3 f = bsdf_eval(l, wo, *wi, sampling, &p);
  if (!(p > 0.0f)) return 0;
  *weight = f * (fabs(wi->z) / p);
  *pdf = p;
  return 1;
}

#endif  // SWELL_BSDF_H
