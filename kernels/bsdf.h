// A material's BSDF as the sum of its lobes (shared/device_types.h, Material), in the local
// shading frame (z along the shading normal, wo.z > 0 on the side the path arrived from). The one
// implementation of the lobes: material_vertex.h calls it for the glossy and glass kernels and the
// megakernel, and tests/kernels/bsdf_probe.cl for the tests.
//
//   diffuse  rho / pi
//   glossy   colour D(h) G1(wo) G1(wi) / (4 cos_o cos_i), GGX, h the half vector, no Fresnel
//            (Cycles 3.4's Glossy BSDF, GGX); sampled by visible normals (Heitz 2018)
//   mirror   colour times a delta in the reflected direction
//   glass    smooth: delta reflection with probability F and refraction with 1 - F, both scaled
//            by the colour (Cycles' sharp Glass BSDF); rough: Walter et al. 2007's GGX dielectric
//
// A metallic-roughness material (SWELL_KIND_METALLIC_ROUGHNESS) has none of these lobes: its lanes
// evaluate and sample the glTF BSDF of metallic_roughness.h instead, with its own strategies.
//
// Sampling picks one lobe with the probabilities of Material::lobe_cdf, then a direction from
// it. For a non-delta lobe the estimate is f(wo, wi) cos / pdf(wi) with f the sum of the non-delta
// lobes and pdf their one-sample mixture sum_j P_j pdf_j(wi) (the balance heuristic over lobes,
// Veach 1997, 9.2.4); for a delta lobe it is colour / P_lobe and the pdf is reported as 0.
//
// Radiance is not scaled by 1/eta^2 across a refraction, as in Cycles; a path that enters and
// leaves a dielectric gets the same throughput either way, and the throughput of a clear smooth
// dielectric is exactly 1 (energy is conserved).
//
// Written for a lane width (lanes.h): each lane is one path, and each lane picks its own lobe, so
// a lobe's direction is computed where any lane needs it and selected per lane. Included by
// shading.h once per width, so no include guard.
// swell: expanded at every include

// The lobes of one material per lane, at one vertex.
typedef struct Lobes {
  lane_vec3 diffuse, glossy, mirror, glass;
  lane_float alpha;        // glossy GGX alpha, clamped to SWELL_MIN_ALPHA
  lane_float glass_alpha;  // rough glass GGX alpha (clamped), or 0 for smooth glass
  lane_float eta;          // index of the side away from wo over the index of wo's side
  // Material::lobe_cdf: BSDF sampling picks the first lobe whose cdf exceeds u (the last is 1).
  lane_float cdf0, cdf1, cdf2;
  // The selection probability of each lobe.
  lane_float p_diffuse, p_glossy, p_mirror, p_glass;
  // Mask: the lane's material is a metallic-roughness one, whose parameters are `mr`.
  lane_int metallic_roughness;
  MetallicRoughness mr;
} Lobes;

// The lobes of `material` in each lane; `front`: the path arrived at the front face (from outside
// a closed dielectric).
SWELL_INLINE Lobes load_lobes(const SceneView* scene, lane_int material, lane_int front) {
#define SWELL_MAT_DIFFUSE(i) scene->materials[i].diffuse
#define SWELL_MAT_GLOSSY(i) scene->materials[i].glossy
#define SWELL_MAT_MIRROR(i) scene->materials[i].mirror
#define SWELL_MAT_GLASS(i) scene->materials[i].glass
#define SWELL_MAT_ALPHA(i) scene->materials[i].alpha
#define SWELL_MAT_GLASS_ALPHA(i) scene->materials[i].glass_alpha
#define SWELL_MAT_IOR(i) scene->materials[i].ior
#define SWELL_MAT_CDF0(i) scene->materials[i].lobe_cdf[0]
#define SWELL_MAT_CDF1(i) scene->materials[i].lobe_cdf[1]
#define SWELL_MAT_CDF2(i) scene->materials[i].lobe_cdf[2]
#define SWELL_MAT_CDF3(i) scene->materials[i].lobe_cdf[3]
  Lobes l;
  l.diffuse = lane_gather_vec3(SWELL_MAT_DIFFUSE, material);
  l.glossy = lane_gather_vec3(SWELL_MAT_GLOSSY, material);
  l.mirror = lane_gather_vec3(SWELL_MAT_MIRROR, material);
  l.glass = lane_gather_vec3(SWELL_MAT_GLASS, material);
  l.alpha = fmax(lane_gather_float(SWELL_MAT_ALPHA, material), SWELL_MIN_ALPHA);
  lane_float glass_alpha = lane_gather_float(SWELL_MAT_GLASS_ALPHA, material);
  l.glass_alpha =
      select((lane_float)(0.0f), fmax(glass_alpha, SWELL_MIN_ALPHA), glass_alpha > 0.0f);
  lane_float ior = lane_gather_float(SWELL_MAT_IOR, material);
  l.eta = select(1.0f / ior, ior, front);
  l.cdf0 = lane_gather_float(SWELL_MAT_CDF0, material);
  l.cdf1 = lane_gather_float(SWELL_MAT_CDF1, material);
  l.cdf2 = lane_gather_float(SWELL_MAT_CDF2, material);
  l.p_diffuse = l.cdf0;
  l.p_glossy = l.cdf1 - l.cdf0;
  l.p_mirror = l.cdf2 - l.cdf1;
  l.p_glass = lane_gather_float(SWELL_MAT_CDF3, material) - l.cdf2;
#define SWELL_MAT_KIND(i) scene->materials[i].kind
  l.metallic_roughness = lane_gather_int(SWELL_MAT_KIND, material) == SWELL_KIND_METALLIC_ROUGHNESS;
  l.mr.base = l.diffuse;
  l.mr.alpha = l.alpha;
  // Symmetric in ior and 1 / ior: a thin wall is the same from either side.
  lane_float r = (1.0f - ior) / (1.0f + ior);
  l.mr.f0 = r * r;
  l.mr.metallic = 0.0f;
  l.mr.transmission = 0.0f;
  l.mr.volume = (lane_int)(0);
  l.mr.eta = l.eta;
  if (lane_any(l.metallic_roughness)) {
#define SWELL_MAT_METALLIC(i) scene->materials[i].metallic
#define SWELL_MAT_TRANSMISSION(i) scene->materials[i].transmission
    l.mr.metallic = lane_gather_float(SWELL_MAT_METALLIC, material);
    l.mr.transmission = lane_gather_float(SWELL_MAT_TRANSMISSION, material);
#define SWELL_MAT_VOLUME(i) scene->materials[i].volume
    l.mr.volume = l.metallic_roughness & (lane_gather_int(SWELL_MAT_VOLUME, material) != 0);
#undef SWELL_MAT_VOLUME
#undef SWELL_MAT_METALLIC
#undef SWELL_MAT_TRANSMISSION
  }
#undef SWELL_MAT_KIND
#undef SWELL_MAT_DIFFUSE
#undef SWELL_MAT_GLOSSY
#undef SWELL_MAT_MIRROR
#undef SWELL_MAT_GLASS
#undef SWELL_MAT_ALPHA
#undef SWELL_MAT_GLASS_ALPHA
#undef SWELL_MAT_IOR
#undef SWELL_MAT_CDF0
#undef SWELL_MAT_CDF1
#undef SWELL_MAT_CDF2
#undef SWELL_MAT_CDF3
  return l;
}

// The lanes whose material has a lobe light sampling can reach (not a delta).
SWELL_INLINE lane_int has_smooth_lobe(const Lobes* l) {
  return (l->p_diffuse > 0.0f) | (l->p_glossy > 0.0f) |
         ((l->p_glass > 0.0f) & (l->glass_alpha > 0.0f)) | l->metallic_roughness;
}

// The GGX reflection lobe without its colour: D(h) G1(wo) G1(wi) / (4 cos_o cos_i), and in
// *pdf the density of sampling wi by visible normals, D_wo(h) / (4 wo.h) (the Jacobian of
// reflection, Walter et al. 2007, eq. 14).
SWELL_INLINE lane_float ggx_reflection(lane_vec3 wo, lane_vec3 wi, lane_float alpha,
                                       lane_float* pdf) {
  lane_vec3 h = v3_normalize(v3_add(wo, wi));
  lane_float wo_h = v3_dot(wo, h);
  lane_int ok = (wo.z > 0.0f) & (wi.z > 0.0f) & (wo_h > 0.0f);
  *pdf = select((lane_float)(0.0f), ggx_vndf_pdf(wo, h, alpha) / (4.0f * wo_h), ok);
  return select((lane_float)(0.0f),
                ggx_d(h, alpha) * ggx_g1(wo, alpha) * ggx_g1(wi, alpha) / (4.0f * wo.z * wi.z), ok);
}

// The rough dielectric without its colour (Walter et al. 2007, eqs. 20 and 21 with the
// generalised half vector h = +-normalize(wo + eta wi) for refraction), and in *pdf the density
// of sampling wi: visible normals, then reflection with probability F(wo.h), with the Jacobians
// 1 / (4 wo.h) and eta^2 |wi.h| / (wo.h + eta wi.h)^2 (eq. 17). Without Walter's 1/eta^2
// radiance factor, as the smooth lobe (see the top of this file).
SWELL_INLINE lane_float rough_dielectric(lane_vec3 wo, lane_vec3 wi, lane_float alpha,
                                         lane_float eta, lane_float* pdf) {
  lane_int reflects = wi.z > 0.0f;
  lane_vec3 h_t = v3_normalize(v3_add(wo, v3_scale(wi, eta)));
  h_t = v3_select(h_t, v3_neg(h_t), h_t.z < 0.0f);
  lane_vec3 h = v3_select(h_t, v3_normalize(v3_add(wo, wi)), reflects);
  lane_float wo_h = v3_dot(wo, h), wi_h = v3_dot(wi, h);
  // A refraction must go through h: wi on the far side of the microfacet.
  lane_int ok = (wo.z > 0.0f) & (wi.z != 0.0f) & (wo_h > 0.0f) & (reflects | (wi_h < 0.0f));
  lane_float cos_t;
  lane_float f = fresnel_dielectric(wo_h, eta, &cos_t);
  lane_float d_g = ggx_d(h, alpha) * ggx_g1(wo, alpha) * ggx_g1(wi, alpha);
  lane_float vndf = ggx_vndf_pdf(wo, h, alpha);
  lane_float denom = wo_h + eta * wi_h;
  lane_float jacobian = eta * eta * -wi_h / (denom * denom);
  *pdf = select((lane_float)(0.0f),
                select((1.0f - f) * vndf * jacobian, f * vndf / (4.0f * wo_h), reflects), ok);
  return select((lane_float)(0.0f),
                select((1.0f - f) * d_g * wo_h * jacobian / (wo.z * -wi.z),
                       f * d_g / (4.0f * wo.z * wi.z), reflects),
                ok);
}

// f(wo, wi) of the non-delta lobes, and in *pdf the density with which bsdf_sample draws wi
// through them (each lobe's pdf times its selection probability).
SWELL_INLINE lane_vec3 bsdf_eval(const Lobes* l, lane_vec3 wo, lane_vec3 wi, int sampling,
                                 lane_float* pdf) {
  lane_float zero = 0.0f;
  lane_int diffuse = (l->p_diffuse > 0.0f) & (wi.z > 0.0f);
  lane_vec3 f = v3_scale(l->diffuse, select(zero, (lane_float)(SWELL_INV_PI), diffuse));
  lane_float total = select(zero, l->p_diffuse * hemisphere_pdf(sampling, wi), diffuse);
  lane_int glossy = l->p_glossy > 0.0f;
  if (lane_any(glossy)) {
    lane_float vndf_pdf;
    lane_float g = select(zero, ggx_reflection(wo, wi, l->alpha, &vndf_pdf), glossy);
    f = v3_add(f, v3_scale(l->glossy, g));
    lane_float p = sampling == SWELL_SAMPLING_BSDF ? vndf_pdf : hemisphere_pdf(sampling, wi);
    total += select(zero, l->p_glossy * p, glossy);
  }
  lane_int rough = (l->p_glass > 0.0f) & (l->glass_alpha > 0.0f);
  if (lane_any(rough)) {
    lane_float glass_pdf;
    lane_float g =
        select(zero, rough_dielectric(wo, wi, l->glass_alpha, l->eta, &glass_pdf), rough);
    f = v3_add(f, v3_scale(l->glass, g));
    total += select(zero, l->p_glass * glass_pdf, rough);
  }
  if (lane_any(l->metallic_roughness)) {
    lane_float mr_pdf;
    lane_vec3 mr_f = mr_eval(&l->mr, wo, wi, sampling, &mr_pdf);
    f = v3_select(f, mr_f, l->metallic_roughness);
    total = select(total, mr_pdf, l->metallic_roughness);
  }
  *pdf = total;
  return f;
}

// Draws wi for wo: a lobe by u_lobe, a direction by (u1, u2), and for glass reflection or
// refraction by u_fresnel. Sets *weight = f cos / pdf (or colour / P for a delta lobe) and *pdf
// (0 for a delta lobe); returns the mask of the lanes where the draw gave a direction (not a
// black material, a direction under the horizon or a pdf of zero).
SWELL_INLINE lane_int bsdf_sample(const Lobes* l, lane_vec3 wo, int sampling, lane_float u_lobe,
                                  lane_float u1, lane_float u2, lane_float u_fresnel, lane_vec3* wi,
                                  lane_vec3* weight, lane_float* pdf) {
  lane_float zero = 0.0f;
  lane_int is_diffuse = u_lobe < l->cdf0;
  lane_int is_glossy = !is_diffuse & (u_lobe < l->cdf1);
  lane_int is_mirror = !is_diffuse & !is_glossy & (u_lobe < l->cdf2);
  lane_int is_glass = !is_diffuse & !is_glossy & !is_mirror;
  lane_float p_lobe =
      select(select(select(l->p_glass, l->p_mirror, is_mirror), l->p_glossy, is_glossy),
             l->p_diffuse, is_diffuse);
  lane_int ok = p_lobe > 0.0f;  // 0 in every lobe: a black material
  lane_int smooth_glass = is_glass & (l->glass_alpha == 0.0f);
  lane_int rough_glass = is_glass & (l->glass_alpha > 0.0f);
  lane_int delta = is_mirror | smooth_glass;

  // Mirror, and smooth glass: reflect with probability F and refract with 1 - F, so the Fresnel
  // factor cancels in the weight.
  lane_vec3 mirrored = v3(-wo.x, -wo.y, wo.z);
  lane_vec3 dir = mirrored;
  if (lane_any(smooth_glass)) {
    lane_float cos_t;
    lane_float f = fresnel_dielectric(wo.z, l->eta, &cos_t);
    lane_vec3 refracted = v3(-wo.x / l->eta, -wo.y / l->eta, -cos_t);
    dir = v3_select(dir, v3_select(refracted, mirrored, u_fresnel < f), smooth_glass);
  }
  // Diffuse, and glossy by a hemisphere strategy.
  lane_int hemisphere = is_diffuse | (sampling != SWELL_SAMPLING_BSDF ? is_glossy : (lane_int)(0));
  if (lane_any(hemisphere)) {
    dir = v3_select(dir, sample_hemisphere(sampling, u1, u2), hemisphere);
  }
  // Glossy by GGX visible normals, and rough glass: a visible normal, then reflection or
  // refraction through it. A steep microfacet can send either to the wrong side: no direction
  // then (bsdf_eval would read it as the other event).
  lane_int by_normal = rough_glass | (sampling == SWELL_SAMPLING_BSDF ? is_glossy : (lane_int)(0));
  if (lane_any(by_normal)) {
    lane_vec3 m = ggx_sample_vndf(wo, select(l->alpha, l->glass_alpha, rough_glass), u1, u2);
    lane_float wo_m = v3_dot(wo, m), cos_t;
    lane_float f = fresnel_dielectric(wo_m, l->eta, &cos_t);
    lane_int reflects = !rough_glass | (u_fresnel < f);
    lane_vec3 through =
        v3_select(refract_through(wo, m, l->eta, wo_m, cos_t), reflect_about(wo, m), reflects);
    dir = v3_select(dir, through, by_normal);
    ok &= !rough_glass | select(through.z<0.0f, through.z> 0.0f, reflects);
  }
  *wi = dir;
  *weight = v3_scale(v3_select(l->glass, l->mirror, is_mirror), 1.0f / p_lobe);
  *pdf = zero;
  lane_int smooth = ok & !delta;
  if (lane_any(smooth)) {
    lane_float p;
    lane_vec3 f = bsdf_eval(l, wo, dir, sampling, &p);
    smooth &= p > 0.0f;
    ok &= delta | smooth;
    *weight = v3_select(*weight, v3_scale(f, fabs(dir.z) / p), smooth);
    *pdf = select(zero, p, smooth);
  }
  // Metallic-roughness lanes have no lobe above (so no direction yet): their own draw.
  lane_int mr = l->metallic_roughness;
  if (lane_any(mr)) {
    lane_vec3 mr_wi, mr_weight;
    lane_float mr_pdf;
    lane_int mr_ok = mr_sample(&l->mr, wo, sampling, u_lobe, u1, u2, &mr_wi, &mr_weight, &mr_pdf);
    *wi = v3_select(*wi, mr_wi, mr);
    *weight = v3_select(*weight, mr_weight, mr);
    *pdf = select(*pdf, mr_pdf, mr);
    ok = select(ok, mr_ok, mr);
  }
  return ok;
}
