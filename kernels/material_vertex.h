// The path vertex of a material with a glossy, mirror or glass lobe (SWELL_KIND_GLOSSY and
// SWELL_KIND_GLASS) or of a metallic-roughness one (SWELL_KIND_METALLIC_ROUGHNESS): the
// `shade_glossy`, `shade_glass` and `shade_metallic_roughness` kernels (shade.cl) and the
// megakernel call it. Emission, light sampling, roulette and the surface point are
// path_vertex.h's, so every material shares them; the lobes are bsdf.h's.
//
// Light sampling runs where the material has a lobe it can reach (diffuse, glossy, rough glass);
// its contribution is throughput * f(wo, wi) |cos_i| Le w / p_light with f the sum of those lobes
// and w the power heuristic against their one-sample mixture pdf. A delta bounce (mirror, smooth
// glass) stores bsdf_pdf = 0, so the emission its ray finds counts in full (add_emission).
//
// Written for a lane width (lanes.h), as shade_vertex; included by shading.h once per width, so
// no include guard.
// swell: expanded at every include

// A world direction in the frame (t, b, ns), and back.
SWELL_INLINE lane_vec3 to_local(lane_vec3 v, lane_vec3 t, lane_vec3 b, lane_vec3 ns) {
  return v3(v3_dot(v, t), v3_dot(v, b), v3_dot(v, ns));
}
SWELL_INLINE lane_vec3 to_world(lane_vec3 l, lane_vec3 t, lane_vec3 b, lane_vec3 ns) {
  return v3_add(v3_add(v3_scale(t, l.x), v3_scale(b, l.y)), v3_scale(ns, l.z));
}

// A direction is used only where the geometric normal n and the shading frame agree on its side
// (both above, or both below for a refraction), so a shading normal never leaks light.
SWELL_INLINE lane_int same_side(lane_vec3 w, lane_vec3 n, lane_float local_z) {
  lane_float g = v3_dot(w, n);
  return ((g > 0.0f) & (local_z > 0.0f)) | ((g < 0.0f) & (local_z < 0.0f));
}

// exp(x) for x <= 0 (Beer-Lambert's transmittance) from arithmetic only, as env_atan2
// (environment.h): PoCL's 8-wide exp does not round as its scalar one does, and the 8-lane shade
// kernels must give the megakernel's film bit for bit. x log2(e) = k + f with k an integer and
// |f| <= 1/2; 2^f by its Taylor series to degree 7 (relative error below 1e-8, under float's
// rounding); 2^k built in the exponent bits, at least 2^-125.
SWELL_INLINE lane_float transmittance_exp(lane_float x) {
  lane_float y = fmax(x * 1.44269504088896341f, -125.0f);  // 2^-125 is as good as 0 here
  lane_float k = floor(y + 0.5f);
  lane_float g = (y - k) * 0.69314718055994531f;  // f ln 2
  lane_float p = 1.0f / 5040.0f;
  p = p * g + 1.0f / 720.0f;
  p = p * g + 1.0f / 120.0f;
  p = p * g + 1.0f / 24.0f;
  p = p * g + 1.0f / 6.0f;
  p = p * g + 0.5f;
  p = p * g + 1.0f;
  p = p * g + 1.0f;
  return p * lane_as_float((lane_convert_int(k) + 127) << 23);
}

// A metallic-roughness material's texture (Material::mr_texture) at the hit point, in the lanes
// whose material has one and whose triangle has vt: its B multiplies the metallic factor and its G
// the roughness, so G^2 multiplies alpha (glTF 2.0, 5.22, metallicRoughnessTexture).
SWELL_INLINE void mr_textures(const SceneView* scene, lane_int material, lane_int prim,
                              lane_float b1, lane_float b2, lane_int alive, MetallicRoughness* mr) {
#define SWELL_MAT_MR_TEXTURE(i) scene->materials[i].mr_texture
#define SWELL_TRI_UVS(i) scene->triangles[i].uvs
#define SWELL_MAT_ALPHA(i) scene->materials[i].alpha
  lane_int textured;
  lane_vec3 texel = material_texel(scene, lane_gather_int(SWELL_MAT_MR_TEXTURE, material),
                                   lane_gather_int(SWELL_TRI_UVS, prim), b1, b2, alive, &textured);
  if (!lane_any(textured)) return;
  lane_float alpha = lane_gather_float(SWELL_MAT_ALPHA, select((lane_int)(0), material, textured));
#undef SWELL_MAT_MR_TEXTURE
#undef SWELL_TRI_UVS
#undef SWELL_MAT_ALPHA
  mr->metallic = select(mr->metallic, mr->metallic * texel.z, textured);
  mr->alpha = select(mr->alpha, fmax(alpha * texel.y * texel.y, SWELL_MIN_ALPHA), textured);
}

// The MTL material textures of each lane's material at the hit point, where it has them and the
// triangle has vt: map_Ks's colour (Material::glossy_texture) multiplies the glossy colour;
// map_Pr's R (roughness_texture) the metallic-roughness roughness, so R^2 its alpha, and map_Pm's
// R (metallic_texture) its metallic, as glTF's metallicRoughnessTexture does (mr_textures).
SWELL_INLINE void mtl_textures(const SceneView* scene, lane_int material, lane_int prim,
                               lane_float b1, lane_float b2, lane_int alive, Lobes* lobes) {
#define SWELL_MAT_GLOSSY_TEXTURE(i) scene->materials[i].glossy_texture
#define SWELL_MAT_ROUGHNESS_TEXTURE(i) scene->materials[i].roughness_texture
#define SWELL_MAT_METALLIC_TEXTURE(i) scene->materials[i].metallic_texture
#define SWELL_TRI_UVS(i) scene->triangles[i].uvs
  const lane_int uvs = lane_gather_int(SWELL_TRI_UVS, prim);
  const lane_int mtl_lanes = alive & !lobes->metallic_roughness;
  const lane_int mr_lanes = alive & lobes->metallic_roughness;
  lane_int textured;
  lobes->glossy = v3_mul(
      lobes->glossy, material_texel(scene, lane_gather_int(SWELL_MAT_GLOSSY_TEXTURE, material), uvs,
                                    b1, b2, mtl_lanes, &textured));
  lane_float r = material_texel(scene, lane_gather_int(SWELL_MAT_ROUGHNESS_TEXTURE, material), uvs,
                                b1, b2, mr_lanes, &textured)
                     .x;
  lobes->mr.alpha =
      select(lobes->mr.alpha, fmax(lobes->mr.alpha * r * r, SWELL_MIN_ALPHA), textured);
  lobes->mr.metallic *= material_texel(scene, lane_gather_int(SWELL_MAT_METALLIC_TEXTURE, material),
                                       uvs, b1, b2, mr_lanes, &textured)
                            .x;
#undef SWELL_MAT_GLOSSY_TEXTURE
#undef SWELL_MAT_ROUGHNESS_TEXTURE
#undef SWELL_MAT_METALLIC_TEXTURE
#undef SWELL_TRI_UVS
}

// As shade_vertex (path_vertex.h), for paths with a glossy or glass material (or any other: it
// implements every lobe, the diffuse one included), with the same contract.
SWELL_INLINE lane_int shade_material_vertex(__constant const FrameConstants* fc,
                                            const SceneView* scene, lane_int bounce,
                                            lane_int active, Hit hit, PathState* p,
                                            ShadowRay* shadow, lane_int* has_shadow) {
  *has_shadow = (lane_int)(0);
  SurfacePoint sp;
  lane_int prim;
  lane_int alive = begin_vertex(fc, scene, bounce, active, hit, p, &sp, &prim);
  if (!lane_any(alive)) return alive;

  Lobes lobes = load_lobes(scene, sp.material, sp.cos_out > 0.0f);
  lobes.diffuse = diffuse_albedo(fc, scene, sp.material, prim, hit.b1, hit.b2, alive);
  lobes.mr.base = lobes.diffuse;
  if (fc->has_textures && lane_any(lobes.metallic_roughness)) {
    mr_textures(scene, sp.material, prim, hit.b1, hit.b2, alive & lobes.metallic_roughness,
                &lobes.mr);
  }
  if (fc->has_textures) mtl_textures(scene, sp.material, prim, hit.b1, hit.b2, alive, &lobes);
  // KHR_materials_volume: a path that hit a volume's back face travelled inside it from its last
  // vertex (closed, non-nested volumes), so it is attenuated by Beer-Lambert, exp(-sigma t), before
  // it scatters or samples a light here. (The back face's own emission, added above, is not.)
  lane_int inside = alive & lobes.mr.volume & (sp.cos_out < 0.0f);
  if (lane_any(inside)) {
#define SWELL_MAT_ATTENUATION(i) scene->materials[i].attenuation
    lane_vec3 sigma = lane_gather_vec3(SWELL_MAT_ATTENUATION, sp.material);
#undef SWELL_MAT_ATTENUATION
    lane_vec3 kept = v3(transmittance_exp(-sigma.x * hit.t), transmittance_exp(-sigma.y * hit.t),
                        transmittance_exp(-sigma.z * hit.t));
    p->throughput = v3_select(p->throughput, v3_mul(p->throughput, kept), inside);
  }
  lane_vec3 t, b;
  orthonormal_basis(sp.ns, &t, &b);
  lane_vec3 wo = to_local(v3_neg(p->direction), t, b, sp.ns);

  lane_int samples_light = alive & has_smooth_lobe(&lobes);
  if (fc->lights != SWELL_LIGHTS_BSDF && SWELL_HAS_LIGHTS(fc) && lane_any(samples_light)) {
    LightSample ls;
    lane_int faces = sample_light(fc, scene, bounce, p, sp.x, samples_light, &ls);
    lane_vec3 wi = to_local(ls.wi, t, b, sp.ns);
    faces &= same_side(ls.wi, sp.n, wi.z);
    if (lane_any(faces)) {
      lane_float bsdf_pdf;
      lane_vec3 f = bsdf_eval(&lobes, wo, wi, fc->sampling, &bsdf_pdf);
      lane_float weight = light_sample_weight(fc, &ls, bsdf_pdf);
      lane_vec3 contribution =
          v3_scale(v3_mul(v3_mul(p->throughput, f), ls.radiance), fabs(wi.z) * weight / ls.pdf);
      lane_int shadowed = faces & (v3_max_component(contribution) > 0.0f);
      lane_vec3 side = v3_select(v3_neg(sp.n), sp.n, v3_dot(ls.wi, sp.n) > 0.0f);
      shadow->origin = offset_ray_origin(sp.x, side);
      shadow->direction = v3_sub(ls.target, shadow->origin);
      shadow->far_first = select((lane_float)(0.0f), (lane_float)(1.0f), ls.environment);
      shadow->contribution = contribution;
      *has_shadow = shadowed;
      p->rays += select((lane_float)(0.0f), (lane_float)(1.0f), shadowed);
    }
  }

  lane_float u_lobe = path_uniform(fc, p, bounce, SWELL_RNG_LOBE);
  lane_float u1, u2;
  path_uniform2(fc, p, bounce, SWELL_RNG_BSDF_U, &u1, &u2);
  lane_float u_fresnel = path_uniform(fc, p, bounce, SWELL_RNG_FRESNEL);
  lane_vec3 wi, weight;
  lane_float pdf;
  alive &= bsdf_sample(&lobes, wo, fc->sampling, u_lobe, u1, u2, u_fresnel, &wi, &weight, &pdf);
  // With light sampling only, a last bounce ray after a non-delta lobe could only find emission,
  // which it ignores (as in shade_vertex); after a delta lobe it counts, so it is traced.
  if (fc->lights == SWELL_LIGHTS_NEE) alive &= (bounce != fc->max_bounces) | !(pdf > 0.0f);
  lane_vec3 direction = v3_normalize(to_world(wi, t, b, sp.ns));
  alive &= same_side(direction, sp.n, wi.z);
  p->throughput = v3_mul(p->throughput, weight);
  p->origin = offset_ray_origin(sp.x, v3_select(v3_neg(sp.n), sp.n, wi.z > 0.0f));
  p->direction = direction;
  p->bsdf_pdf = pdf;
  return end_dark_last_rays(fc, bounce, p, alive);
}
