// Stage 3b: shade the hits of the paths whose material has a glossy or mirror lobe
// (shade_glossy) or a glass lobe (shade_glass), one path per work-item, with
// shade_material_vertex (material_vertex.h); then push the paths that continue into the next
// queue and their shadow rays into the shadow queue, as shade_diffuse does. Each kernel reads its
// own queue, which sort_hits filled, so a work-group shades one kind of material (Laine, Karras,
// Aila, "Megakernels Considered Harmful", HPG 2013: a queue and a kernel per material).
#include "common.h"
#include "queue_append.h"
#include "shade_args.h"

// The body of both kernels: the same code on a different queue of paths.
SWELL_INLINE void shade_material_queue(SWELL_SHADE_ARGS, __local uint* group_base) {
  // No early return: every work-item must reach the barriers of queue_append.
  uint i = get_global_id(0);
  int active = i < count;
  uint slot = queue[active ? i : 0];
  int continues = 0, has_shadow = 0;
  PathState p;
  ShadowRay sr;
  if (active) {
    float4 h = hits[slot];
    Hit hit = {h.x, h.y, h.z, as_int(h.w)};
    float4 tp = throughput[slot];
    float4 rad = radiance[slot];
    p.direction = ray_direction[slot].xyz;
    p.throughput = tp.xyz;
    p.bsdf_pdf = tp.w;
    p.radiance = rad.xyz;
    p.rays = rad.w;
    p.key = path_keys[slot];
    SceneView scene = {triangles, materials, emitters, normals};
    continues = shade_material_vertex(fc, &scene, bounce, hit, &p, &sr, &has_shadow);
    radiance[slot] = (float4)(p.radiance, p.rays);
    if (continues) {
      ray_origin[slot] = (float4)(p.origin, 0.0f);
      ray_direction[slot] = (float4)(p.direction, 0.0f);
      throughput[slot] = (float4)(p.throughput, p.bsdf_pdf);
    }
    if (has_shadow) {
      shadow_origin[slot] = (float4)(sr.origin, 0.0f);
      shadow_direction[slot] = (float4)(sr.direction, 0.0f);
      shadow_contribution[slot] = (float4)(sr.contribution, 0.0f);
    }
  }
  uint pushes[2] = {continues ? 1u : 0u, has_shadow ? 1u : 0u}, index[2];
  queue_append(2, pushes, &queue_counts[count_index], group_scratch, group_base, index);
  if (continues) next_queue[index[0]] = slot;
  if (has_shadow) shadow_queue[index[1]] = slot;
}

// The kernels pass their arguments on as they came.
#define SWELL_SHADE_PASS                                                                       \
  fc, triangles, materials, emitters, normals, bounce, queue, count, hits, ray_origin,         \
      ray_direction, throughput, radiance, path_keys, next_queue, shadow_queue, shadow_origin, \
      shadow_direction, shadow_contribution, queue_counts, count_index, group_scratch, group_base

// (__local variables may only be declared in a kernel, so each declares its group_base.)
__kernel void shade_glossy(SWELL_SHADE_ARGS) {
  __local uint group_base[SWELL_MAX_QUEUES];
  shade_material_queue(SWELL_SHADE_PASS);
}

__kernel void shade_glass(SWELL_SHADE_ARGS) {
  __local uint group_base[SWELL_MAX_QUEUES];
  shade_material_queue(SWELL_SHADE_PASS);
}

#undef SWELL_SHADE_PASS
