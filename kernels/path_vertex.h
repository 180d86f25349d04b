// What happens at one path vertex: emission, light sampling, the diffuse bounce, Russian roulette.
//
// shade_vertex() is the one implementation of the light transport; the wavefront `shade` kernel
// (shade.cl) loads a path from its slot, calls it and stores the path back, and the megakernel
// (megakernel.cl) calls it in a loop. So both integrators compute the same estimator.
//
// The estimator (Veach 1997; Pharr, Jakob, Humphreys, PBR 3rd ed., ch. 14): at each vertex x with
// Lambertian BRDF f = rho / pi,
//   - emission Le seen along the path is added, weighted by throughput and, after a BSDF-sampled
//     bounce, by the MIS weight of BSDF sampling against light sampling;
//   - light sampling picks an emitter (probability proportional to power) and a uniform point y on
//     it; the contribution throughput * f * Le * cos_x * w_light / p_light, with the solid-angle
//     density p_light = P(emitter) / area * |x - y|^2 / cos_y, goes into a shadow ray that adds it
//     if x and y see each other;
//   - the bounce direction is drawn with p = cos/pi (then f cos / p = rho) or p = 1/(2 pi) (then
//     f cos / p = 2 rho cos), and throughput is multiplied by that weight.
#ifndef SWELL_PATH_VERTEX_H
#define SWELL_PATH_VERTEX_H

#include "bvh_traverse.h"
#include "geometry.h"
#include "rng.h"
#include "sampling.h"
#include "shared/device_types.h"

// The scene as the kernels see it.
typedef struct SceneView {
  __global const ShadingTriangle* triangles;
  __global const Material* materials;
  __global const Emitter* emitters;
} SceneView;

// The state a path carries from one vertex to the next.
typedef struct PathState {
  float3 origin;     // ray leaving the current vertex
  float3 direction;  // unit length
  float3 throughput;
  float3 radiance;  // radiance gathered so far
  float bsdf_pdf;   // solid-angle pdf of the bounce that made this ray; 0 for a camera ray
  float rays;       // rays this path has traced (closest and shadow), for the throughput report
  uint key;         // random-number key of this pixel sample
} PathState;

// A shadow ray from a vertex to a point on a light, with what it adds if nothing blocks it.
typedef struct ShadowRay {
  float3 origin;
  float3 direction;  // not normalised: origin + direction is the (offset) point on the light
  float3 contribution;
} ShadowRay;

// Shades the vertex where the path's ray hit `hit` (at path depth `bounce`, 0 for the camera
// ray's hit). Adds emission to p->radiance, fills *shadow and sets *has_shadow when light sampling
// produced a contribution to test, and returns whether the path continues with a new ray.
SWELL_INLINE bool shade_vertex(__constant const FrameConstants* fc, const SceneView* scene,
                               int bounce, Hit hit, PathState* p, ShadowRay* shadow,
                               bool* has_shadow) {
  *has_shadow = false;
  p->rays += 1.0f;                 // the ray that found this hit
  if (hit.prim < 0) return false;  // escaped: the world is black

  __global const ShadingTriangle* tri = &scene->triangles[hit.prim];
  float3 v0 = load_float3(tri->v0);
  float3 v1 = load_float3(tri->v1);
  float3 v2 = load_float3(tri->v2);
  float3 ng = load_float3(tri->normal);
  float cos_out = -dot(ng, p->direction);  // > 0 when the ray hit the front face
  __global const Material* material = &scene->materials[tri->material];

  // Emission along the ray. A camera ray (bsdf_pdf == 0) always counts it fully.
  if (material->emissive && (cos_out > 0.0f || fc->two_sided_lights)) {
    float weight = 1.0f;
    if (p->bsdf_pdf > 0.0f) {
      if (fc->lights == SWELL_LIGHTS_NEE) {
        weight = 0.0f;  // light sampling already counted this light at the previous vertex
      } else if (fc->lights == SWELL_LIGHTS_MIS) {
        float light_pdf = tri->light_pdf_area * hit.t * hit.t / fabs(cos_out);
        weight = power_heuristic(p->bsdf_pdf, light_pdf);
      }
    }
    p->radiance += weight * p->throughput * load_float3(material->emission);
  }
  // Cycles' bounce counting: with max_bounces = N a path scatters at most N + 1 times; the ray
  // leaving the last scattering vertex is traced only to pick up the emission it hits.
  if (bounce > fc->max_bounces) return false;

  float3 albedo = load_float3(material->albedo);
  float3 n = cos_out > 0.0f ? ng : -ng;  // the side the path arrived from
  float b0 = 1.0f - hit.b1 - hit.b2;
  // The hit point from barycentrics is more accurate than origin + t * direction.
  float3 x = b0 * v0 + hit.b1 * v1 + hit.b2 * v2;
  float3 origin = offset_ray_origin(x, n);

  // Light sampling (next-event estimation).
  if (fc->lights != SWELL_LIGHTS_BSDF && fc->num_emitters > 0) {
    float u_select = rng_uniform(p->key, rng_counter(bounce, SWELL_RNG_LIGHT_SELECT));
    float u1 = rng_uniform(p->key, rng_counter(bounce, SWELL_RNG_LIGHT_U));
    float u2 = rng_uniform(p->key, rng_counter(bounce, SWELL_RNG_LIGHT_V));
    Emitter emitter =
        scene->emitters[sample_emitter_index(scene->emitters, fc->num_emitters, u_select)];
    __global const ShadingTriangle* light = &scene->triangles[emitter.triangle];
    float3 l0 = load_float3(light->v0);
    float3 l1 = load_float3(light->v1);
    float3 l2 = load_float3(light->v2);
    float2 bary = sample_uniform_triangle(u1, u2);
    float3 y = (1.0f - bary.x - bary.y) * l0 + bary.x * l1 + bary.y * l2;
    float3 ny = load_float3(light->normal);
    float3 to_light = y - x;
    float dist2 = dot(to_light, to_light);
    float dist = sqrt(dist2);
    float3 wi = to_light / dist;
    float cos_x = dot(n, wi);
    float cos_y = -dot(ny, wi);
    if (fc->two_sided_lights) cos_y = fabs(cos_y);
    if (cos_x > 0.0f && cos_y > 0.0f && dist2 > 0.0f) {
      float light_pdf = emitter.pdf_select / emitter.area * dist2 / cos_y;
      float bsdf_pdf = fc->sampling == SWELL_SAMPLING_COSINE ? cosine_hemisphere_pdf(cos_x)
                                                             : uniform_hemisphere_pdf();
      float weight = fc->lights == SWELL_LIGHTS_MIS ? power_heuristic(light_pdf, bsdf_pdf) : 1.0f;
      float3 le = load_float3(scene->materials[light->material].emission);
      float3 contribution =
          p->throughput * albedo * le * (SWELL_INV_PI * cos_x * weight / light_pdf);
      if (max_component(contribution) > 0.0f) {
        // Offset the light point towards x too, so the light itself never blocks the ray.
        float3 target = offset_ray_origin(y, dot(ny, wi) < 0.0f ? ny : -ny);
        shadow->origin = origin;
        shadow->direction = target - origin;
        shadow->contribution = contribution;
        *has_shadow = true;
        p->rays += 1.0f;
      }
    }
  }

  // With light sampling only, the last bounce ray could only find emission, which it ignores.
  if (fc->lights == SWELL_LIGHTS_NEE && bounce == fc->max_bounces) return false;

  // The diffuse bounce.
  float u3 = rng_uniform(p->key, rng_counter(bounce, SWELL_RNG_BSDF_U));
  float u4 = rng_uniform(p->key, rng_counter(bounce, SWELL_RNG_BSDF_V));
  float3 wl;  // bounce direction in the local frame (z along the normal)
  float pdf;
  float3 weight;
  if (fc->sampling == SWELL_SAMPLING_COSINE) {
    wl = sample_cosine_hemisphere(u3, u4);
    pdf = cosine_hemisphere_pdf(wl.z);
    weight = albedo;  // (rho / pi) cos / (cos / pi)
  } else {
    wl = sample_uniform_hemisphere(u3, u4);
    pdf = uniform_hemisphere_pdf();
    weight = albedo * (2.0f * wl.z);  // (rho / pi) cos * 2 pi
  }
  if (wl.z <= 0.0f) return false;  // on the horizon: zero contribution
  float3 t, b;
  orthonormal_basis(n, &t, &b);
  p->throughput *= weight;

  // Russian roulette (Arvo and Kirk 1990): survive with probability q = min(1, max throughput)
  // and divide by q, so the estimator stays unbiased while dim paths stop early.
  if (bounce >= fc->roulette_start) {
    float q = fmin(max_component(p->throughput), 1.0f);
    if (rng_uniform(p->key, rng_counter(bounce, SWELL_RNG_ROULETTE)) >= q) return false;
    p->throughput /= q;
  }
  p->origin = origin;
  p->direction = normalize(wl.x * t + wl.y * b + wl.z * n);
  p->bsdf_pdf = pdf;
  return true;
}

#endif  // SWELL_PATH_VERTEX_H
