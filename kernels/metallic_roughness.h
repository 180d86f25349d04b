// The glTF 2.0 metallic-roughness BSDF (SWELL_KIND_METALLIC_ROUGHNESS), in the local shading frame
// (z along the shading normal, wo.z > 0): exactly the specification's BRDF, glTF 2.0 Appendix B
// ("BRDF Implementation", B.3), with KHR_materials_ior and the thin-walled case of
// KHR_materials_transmission:
//
//   material   = mix(dielectric, metal, metallic)
//   metal      = conductor_fresnel(f0 = base, specular_brdf(alpha))
//   dielectric = fresnel_mix(ior, mix(diffuse_brdf(base), base specular_btdf(alpha), transmission),
//                            specular_brdf(alpha))
//   specular_brdf = V D: GGX D (B.3.2) and the height-correlated Smith visibility
//     V = chi(H.L) chi(H.V) / (2 (|N.L| sqrt(a^2 + (1 - a^2)(N.V)^2)
//                                 + |N.V| sqrt(a^2 + (1 - a^2)(N.L)^2)))   (= G2 / (4 |N.L| |N.V|))
//   diffuse_brdf = base / pi
//   Fresnel: Schlick's in V.H, F = f0 + (1 - f0)(1 - |V.H|)^5 (B.3.4); the dielectric's
//     f0 = ((1 - ior) / (1 + ior))^2 (0.04 at ior 1.5), the metal's f0 = base.
//   specular_btdf (thin-walled, KHR_materials_transmission "Implementation notes"): V D of the
//     light direction mirrored through the surface, so a thin wall transmits without bending.
//
// So f = (1 - m) [(1 - F_d) ((1 - t) base / pi [wi above] + t base V D' [wi below]) + F_d V D
// [above]] + m F_m V D [above], which is reciprocal (V.H = L.H).
//
// KHR_materials_volume (Material::volume, thickness > 0): the mesh is a closed volume of index
// ior, and the transmission refracts instead: specular_btdf is the GGX transmission of Walter,
// Marschner, Li and Torrance ("Microfacet Models for Refraction through Rough Surfaces", EGSR
// 2007, eq. 21) with the same alpha and the height-correlated G2 = 4 |N.L| |N.V| V, about the
// generalised half vector h = +-normalize(wo + eta wi) (eta: the index of wi's side over wo's):
//   btdf = D G2 |wi.h| (wo.h) eta^2 / (|N.L| |N.V| (wo.h + eta wi.h)^2),
// without Walter's 1 / eta^2 radiance factor, as swell's glass (bsdf.h): f(wo, wi) =
// eta^2 f(wi, wo), and every sampled weight is at most one from either side. Schlick's F is
// evaluated at the cosine on the outer side of the interface (Snell's from wo.h when wo is inside,
// so 1 under total internal reflection), which makes F the same for a refraction and its reverse.
// An index within SWELL_MR_MATCHED of 1 refracts nothing: the transmission is then the delta
// wi = -wo (pdf 0, weight (1 - m)(1 - F_d(N.V)) t base / P(transmission)). Beer-Lambert
// attenuation inside is applied by the path (material_vertex.h), not here.
//
// Sampling: a strategy is chosen by the Fresnel-weighted albedo estimated at wo (Schlick at N.V in
// place of V.H): specular (1 - m) F_d + m F_m, diffuse (1 - m)(1 - F_d)(1 - t) mean(base),
// transmission (1 - m)(1 - F_d) t mean(base); diffuse by the cosine, specular by GGX visible
// normals (Heitz 2018), transmission as specular mirrored below. The estimate is f cos / pdf with
// pdf the one-sample mixture of the three (the balance heuristic, Veach 1997, 9.2.4), as the other
// lobes (bsdf.h).
//
// Written for a lane width (lanes.h); included by shading.h once per width, so no include guard.
// swell: expanded at every include

// One material's parameters per lane, after its textures.
typedef struct MetallicRoughness {
  lane_vec3 base;           // base colour: baseColorFactor x baseColorTexture
  lane_float metallic;      // metallicFactor x B
  lane_float transmission;  // transmissionFactor
  lane_float f0;            // the dielectric's normal reflectance, ((1 - ior) / (1 + ior))^2
  lane_float alpha;         // roughness^2, clamped to SWELL_MIN_ALPHA
  lane_int volume;          // mask: a closed volume (KHR_materials_volume); else thin-walled
  lane_float eta;           // of a volume: the index of the side away from wo over wo's side's
} MetallicRoughness;

#if SWELL_LANES == 1
// |eta - 1| below this: an index-matched volume, whose transmission goes straight through.
#define SWELL_MR_MATCHED 1e-3f
#endif

// Schlick's weight (1 - c)^5 for c = |V.H| (or N.V for the estimate), clamped to [0, 1].
SWELL_INLINE lane_float schlick_weight(lane_float c) {
  lane_float m = clamp(1.0f - c, 0.0f, 1.0f);
  lane_float m2 = m * m;
  return m2 * m2 * m;
}

// The height-correlated Smith visibility V = G2 / (4 cos_o cos_i) of GGX (glTF 2.0 Appendix B.3.2;
// Heitz, "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs", JCGT 3(2), 2014,
// eq. 99), for cos_o, cos_i > 0.
SWELL_INLINE lane_float ggx_visibility(lane_float cos_o, lane_float cos_i, lane_float alpha) {
  lane_float a2 = alpha * alpha;
  lane_float o = cos_i * sqrt(a2 + (1.0f - a2) * cos_o * cos_o);
  lane_float i = cos_o * sqrt(a2 + (1.0f - a2) * cos_i * cos_i);
  return 0.5f / (o + i);
}

// The cosine at which a volume's Fresnel is evaluated, for wo.h = v_h on wo's side and eta the
// far side's index over wo's: v_h itself from outside (eta >= 1), and from inside the refracted
// cosine (Snell), 0 under total internal reflection, so that F is 1 there.
SWELL_INLINE lane_float mr_outside_cos(lane_float v_h, lane_float eta) {
  lane_float sin2 = (1.0f - v_h * v_h) / (eta * eta);
  return select(v_h, sqrt(fmax(1.0f - sin2, 0.0f)), eta < 1.0f);
}

// The probabilities of the diffuse and the transmission strategy at wo (cos_o = wo.z); specular
// has the rest. Specular keeps at least 1e-3 of the weight, so that every direction where the
// specular term is non-zero has density even where the estimate is zero (ior 1 at normal view).
SWELL_INLINE void mr_strategies(const MetallicRoughness* m, lane_float cos_o, lane_float* p_diffuse,
                                lane_float* p_transmit) {
  lane_float s = schlick_weight(cos_o);
  lane_float fd = m->f0 + (1.0f - m->f0) * s;
  lane_float b = (m->base.x + m->base.y + m->base.z) * (1.0f / 3.0f);
  lane_float fm = b + (1.0f - b) * s;
  lane_float specular = fmax((1.0f - m->metallic) * fd + m->metallic * fm, 1e-3f);
  lane_float under = (1.0f - m->metallic) * (1.0f - fd) * b;
  lane_float diffuse = under * (1.0f - m->transmission);
  lane_float transmit = under * m->transmission;
  lane_float inv = 1.0f / (specular + diffuse + transmit);
  *p_diffuse = diffuse * inv;
  *p_transmit = transmit * inv;
}

// f(wo, wi), and in *pdf the density with which mr_sample draws wi (wi below the surface: the
// thin-walled transmission).
SWELL_INLINE lane_vec3 mr_eval(const MetallicRoughness* m, lane_vec3 wo, lane_vec3 wi, int sampling,
                               lane_float* pdf) {
  const lane_float zero = 0.0f;
  lane_int above = wi.z > 0.0f;
  // The transmission is evaluated as the reflection of wi mirrored to wo's side.
  lane_vec3 wr = v3(wi.x, wi.y, fabs(wi.z));
  lane_vec3 h = v3_normalize(v3_add(wo, wr));
  lane_float v_h = v3_dot(wo, h);  // = wr.h: chi+(H.V) chi+(H.L)
  lane_int ok = (wo.z > 0.0f) & (wr.z > 0.0f) & (v_h > 0.0f);
  lane_float s = schlick_weight(v_h);
  lane_vec3 fm = v3_add(m->base, v3_scale(v3_sub(v3(1.0f, 1.0f, 1.0f), m->base), s));
  if (lane_any(m->volume)) s = select(s, schlick_weight(mr_outside_cos(v_h, m->eta)), m->volume);
  lane_float fd = m->f0 + (1.0f - m->f0) * s;
  lane_float vd = select(zero, ggx_d(h, m->alpha) * ggx_visibility(wo.z, wr.z, m->alpha), ok);
  lane_float dielectric = 1.0f - m->metallic;
  // Below: the transmitted base; above: the diffuse base, the dielectric's and the metal's
  // specular layers.
  lane_float base_weight =
      dielectric * (1.0f - fd) *
      select(m->transmission * vd, (1.0f - m->transmission) * (lane_float)(SWELL_INV_PI), above);
  lane_vec3 f = v3_scale(m->base, select(zero, base_weight, ok));
  lane_vec3 specular =
      v3_add(v3(dielectric * fd, dielectric * fd, dielectric * fd), v3_scale(fm, m->metallic));
  f = v3_add(f, v3_scale(specular, select(zero, vd, above)));

  lane_float p_diffuse, p_transmit;
  mr_strategies(m, wo.z, &p_diffuse, &p_transmit);
  lane_float p_specular = 1.0f - p_diffuse - p_transmit;
  lane_float by_normal = sampling == SWELL_SAMPLING_BSDF
                             ? ggx_vndf_pdf(wo, h, m->alpha) / (4.0f * v_h)
                             : hemisphere_pdf(sampling, wr);
  by_normal = select(zero, by_normal, ok);
  *pdf = select(p_transmit * by_normal,
                p_diffuse * hemisphere_pdf(sampling, wi) + p_specular * by_normal, above);

  // A volume's transmission refracts through the generalised half vector (see the top).
  lane_int refracts = m->volume & !above;
  if (lane_any(refracts)) {
    lane_vec3 ht = v3_normalize(v3_add(wo, v3_scale(wi, m->eta)));
    ht = v3_select(ht, v3_neg(ht), ht.z < 0.0f);
    lane_float wo_h = v3_dot(wo, ht), wi_h = v3_dot(wi, ht);
    lane_int matched = fabs(m->eta - 1.0f) < SWELL_MR_MATCHED;
    lane_int valid =
        refracts & !matched & (wo.z > 0.0f) & (wi.z < 0.0f) & (wo_h > 0.0f) & (wi_h < 0.0f);
    lane_float ft = m->f0 + (1.0f - m->f0) * schlick_weight(mr_outside_cos(wo_h, m->eta));
    lane_float denom = wo_h + m->eta * wi_h;
    lane_float jacobian = m->eta * m->eta * -wi_h / (denom * denom);  // dh / dwi (eq. 17)
    lane_float btdf =
        4.0f * ggx_d(ht, m->alpha) * ggx_visibility(wo.z, -wi.z, m->alpha) * wo_h * jacobian;
    lane_float tw = dielectric * (1.0f - ft) * m->transmission * btdf;
    f = v3_select(f, v3_scale(m->base, select(zero, tw, valid)), refracts);
    lane_float by_half = sampling == SWELL_SAMPLING_BSDF ? ggx_vndf_pdf(wo, ht, m->alpha) * jacobian
                                                         : hemisphere_pdf(sampling, wr);
    *pdf = select(*pdf, select(zero, p_transmit * by_half, valid), refracts);
  }
  return f;
}

// Draws wi for wo: the strategy by u_lobe, the direction by (u1, u2). Sets *weight = f cos / pdf
// and *pdf; returns the mask of the lanes where the draw gave a direction (a visible normal can
// reflect under the horizon).
SWELL_INLINE lane_int mr_sample(const MetallicRoughness* m, lane_vec3 wo, int sampling,
                                lane_float u_lobe, lane_float u1, lane_float u2, lane_vec3* wi,
                                lane_vec3* weight, lane_float* pdf) {
  lane_float p_diffuse, p_transmit;
  mr_strategies(m, wo.z, &p_diffuse, &p_transmit);
  lane_int diffuse = u_lobe < p_diffuse;
  lane_int transmit = !diffuse & (u_lobe < p_diffuse + p_transmit);
  // The diffuse strategy, and every strategy by a hemisphere one (--sampling uniform or cosine).
  lane_vec3 dir = sample_hemisphere(sampling, u1, u2);
  // A volume's transmission refracts wo through the visible normal (no direction under total
  // internal reflection), kept mirrored above until the flip below.
  // (A scalar condition picks a mask, rather than & with it: a vector mask's true is -1.)
  lane_int refracts = sampling == SWELL_SAMPLING_BSDF ? transmit & m->volume : (lane_int)(0);
  lane_int lost = (lane_int)(0);
  if (sampling == SWELL_SAMPLING_BSDF && lane_any(!diffuse)) {
    lane_vec3 normal = ggx_sample_vndf(wo, m->alpha, u1, u2);
    lane_vec3 through = reflect_about(wo, normal);
    if (lane_any(refracts)) {
      lane_float wo_n = v3_dot(wo, normal);
      lane_float sin2 = (1.0f - wo_n * wo_n) / (m->eta * m->eta);
      lane_vec3 t = refract_through(wo, normal, m->eta, wo_n, sqrt(fmax(1.0f - sin2, 0.0f)));
      through = v3_select(through, v3(t.x, t.y, -t.z), refracts);
      lost = refracts & (sin2 >= 1.0f);
    }
    dir = v3_select(through, dir, diffuse);
  }
  lane_int ok = (wo.z > 0.0f) & (dir.z > 0.0f) & !lost;
  dir.z = select(dir.z, -dir.z, transmit);
  lane_float p;
  lane_vec3 f = mr_eval(m, wo, dir, sampling, &p);
  ok &= p > 0.0f;
  *wi = dir;
  *pdf = select((lane_float)(0.0f), p, ok);
  *weight = v3_scale(f, select((lane_float)(0.0f), fabs(dir.z) / p, ok));
  // An index-matched volume's transmission: straight through, a delta (see the top).
  lane_int matched = transmit & m->volume & (fabs(m->eta - 1.0f) < SWELL_MR_MATCHED);
  if (lane_any(matched)) {
    lane_float fd = m->f0 + (1.0f - m->f0) * schlick_weight(wo.z);
    lane_float w = (1.0f - m->metallic) * (1.0f - fd) * m->transmission / p_transmit;
    *wi = v3_select(*wi, v3_neg(wo), matched);
    *weight = v3_select(*weight, v3_scale(m->base, w), matched);
    *pdf = select(*pdf, (lane_float)(0.0f), matched);
    ok = select(ok, wo.z > 0.0f, matched);
  }
  return ok;
}
