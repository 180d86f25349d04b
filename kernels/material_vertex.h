// The path vertex of a material with a glossy, mirror or glass lobe (SWELL_KIND_GLOSSY and
// SWELL_KIND_GLASS), one path per work-item: the `shade_glossy` and `shade_glass` kernels
// (shade_material.cl) and the megakernel call it. Emission, light sampling, roulette and the
// surface point are path_vertex.h's, so every material shares them; the lobes are bsdf.h's.
//
// Light sampling runs when the material has a lobe it can reach (diffuse, glossy, rough glass);
// its contribution is throughput * f(wo, wi) |cos_i| Le w / p_light with f the sum of those lobes
// and w the power heuristic against their one-sample mixture pdf. A delta bounce (mirror, smooth
// glass) stores bsdf_pdf = 0, so the emission its ray finds counts in full (add_emission).
#ifndef SWELL_MATERIAL_VERTEX_H
#define SWELL_MATERIAL_VERTEX_H

#include "bsdf.h"

// A world direction in the frame (t, b, ns), and back.
inline float3 to_local(float3 v, float3 t, float3 b, float3 ns) {
  return (float3)(dot(v, t), dot(v, b), dot(v, ns));
}
inline float3 to_world(float3 l, float3 t, float3 b, float3 ns) {
  return t * l.x + b * l.y + ns * l.z;
}

// A direction is used only where the geometric normal n and the shading frame agree on its side
// (both above, or both below for a refraction), so a shading normal never leaks light.
inline int same_side(float3 w, float3 n, float local_z) {
  float g = dot(w, n);
  return (g > 0.0f && local_z > 0.0f) || (g < 0.0f && local_z < 0.0f);
}

// As shade_vertex (path_vertex.h), for one path with a glossy or glass material (or any other:
// it implements every lobe, the diffuse one included).
SWELL_INLINE int shade_material_vertex(__constant const FrameConstants* fc, const SceneView* scene,
                                       int bounce, Hit hit, PathState* p, ShadowRay* shadow,
                                       int* has_shadow) {
  *has_shadow = 0;
  p->rays += 1.0f;  // the ray that found this hit
  if (hit.prim < 0) return 0;
  SurfacePoint sp = surface_point(scene, hit.prim, hit.b1, hit.b2, p->direction, 1);
  add_emission(fc, scene, hit, hit.prim, &sp, 1, p);
  if (bounce > fc->max_bounces) return 0;  // Cycles' bounce counting, as in shade_vertex

  Lobes lobes = load_lobes(&scene->materials[sp.material], sp.cos_out > 0.0f);
  float3 t, b;
  orthonormal_basis(sp.ns, &t, &b);
  float3 wo = to_local(-p->direction, t, b, sp.ns);

  if (fc->lights != SWELL_LIGHTS_BSDF && fc->num_emitters > 0 && has_smooth_lobe(&lobes)) {
    LightSample ls;
    if (sample_light(fc, scene, bounce, p->key, sp.x, 1, &ls)) {
      float3 wi = to_local(ls.wi, t, b, sp.ns);
      if (same_side(ls.wi, sp.n, wi.z)) {
        float bsdf_pdf;
        float3 f = bsdf_eval(&lobes, wo, wi, fc->sampling, &bsdf_pdf);
        float weight = fc->lights == SWELL_LIGHTS_MIS ? power_heuristic(ls.pdf, bsdf_pdf) : 1.0f;
        float3 contribution = p->throughput * f * ls.radiance * (fabs(wi.z) * weight / ls.pdf);
        if (v3_max_component(contribution) > 0.0f) {
          float3 side = dot(ls.wi, sp.n) > 0.0f ? sp.n : -sp.n;
          shadow->origin = offset_ray_origin(sp.x, side);
          shadow->direction = ls.target - shadow->origin;
          shadow->contribution = contribution;
          *has_shadow = 1;
          p->rays += 1.0f;
        }
      }
    }
  }

  float u_lobe = rng_uniform(p->key, rng_counter(bounce, SWELL_RNG_LOBE));
  float u1 = rng_uniform(p->key, rng_counter(bounce, SWELL_RNG_BSDF_U));
  float u2 = rng_uniform(p->key, rng_counter(bounce, SWELL_RNG_BSDF_V));
  float u_fresnel = rng_uniform(p->key, rng_counter(bounce, SWELL_RNG_FRESNEL));
  float3 wi, weight;
  float pdf;
  if (!bsdf_sample(&lobes, wo, fc->sampling, u_lobe, u1, u2, u_fresnel, &wi, &weight, &pdf)) {
    return 0;
  }
  // With light sampling only, a last bounce ray after a non-delta lobe could only find emission,
  // which it ignores (as in shade_vertex); after a delta lobe it counts, so it is traced.
  if (fc->lights == SWELL_LIGHTS_NEE && bounce == fc->max_bounces && pdf > 0.0f) return 0;
  float3 direction = normalize(to_world(wi, t, b, sp.ns));
  if (!same_side(direction, sp.n, wi.z)) return 0;
  p->throughput *= weight;
  if (!roulette(fc, bounce, p, 1)) return 0;
  p->origin = offset_ray_origin(sp.x, wi.z > 0.0f ? sp.n : -sp.n);
  p->direction = direction;
  p->bsdf_pdf = pdf;
  return 1;
}

#endif  // SWELL_MATERIAL_VERTEX_H
