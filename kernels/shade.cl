// Stage 3: shade the hits of the paths in a queue, then push the paths that continue into the next
// queue and their shadow rays into the shadow queue. One kernel per kind of material, each over
// the queue intersect_sorted filled for it, so a work-group shades one kind of material (Laine,
// Karras, Aila, "Megakernels Considered Harmful", HPG 2013: a queue and a kernel per material):
//   shade_diffuse  diffuse materials and misses, with shade_vertex (path_vertex.h)
//   shade_glossy   materials with a glossy or mirror lobe, with shade_material_vertex
//   shade_glass    materials with a glass lobe, with shade_material_vertex (material_vertex.h)
//
// Each work-item shades SWELL_SHADE_LANES consecutive queue entries at once, one per lane
// (lanes.h): 8 on a CPU, where that is what vectorises the shading, and 1 on a GPU.
#include "common.h"
#include "queue_append.h"
#include "shade_args.h"

// The rest of this file is written at the kernel's lane width, with the shading code's _lanes names
// when that width is above 1 (shading.h instantiated them).
#include "lane_names_on.h"

// Per-lane writes: buffer[slot] = (x, y, z, w) in the lanes where mask is set. Each lane is
// taken out of the vectors by a constant component (lane_for_each), so nothing goes through
// private memory.
SWELL_INLINE void scatter_float4(__global float4* buffer, lane_int mask, lane_uint slot,
                                 lane_float x, lane_float y, lane_float z, lane_float w) {
#define SWELL_STORE_LANE(l, k)                                                \
  if (lane_at(mask, l)) {                                                     \
    buffer[lane_at(slot, l)] =                                                \
        (float4)(lane_at(x, l), lane_at(y, l), lane_at(z, l), lane_at(w, l)); \
  }
  lane_for_each(SWELL_STORE_LANE);
#undef SWELL_STORE_LANE
}

// The number of lanes set in the mask m.
SWELL_INLINE uint lane_count(lane_int m) {
  uint n = 0;
#define SWELL_COUNT_LANE(l, k) n += lane_at(m, l) ? 1 : 0;
  lane_for_each(SWELL_COUNT_LANE);
#undef SWELL_COUNT_LANE
  return n;
}

// queue[index], queue[index + 1], ... = the slots of the lanes set in the mask, in lane order.
SWELL_INLINE void push_lanes(__global uint* queue, uint index, lane_int mask, lane_uint slot) {
#define SWELL_PUSH_LANE(l, k) \
  if (lane_at(mask, l)) queue[index++] = lane_at(slot, l);
  lane_for_each(SWELL_PUSH_LANE);
#undef SWELL_PUSH_LANE
}

// The body of the three kernels, for paths whose material is of `kind` (a constant at each call,
// so the other vertex function is compiled out). Forced inline: it has barriers.
SWELL_INLINE void shade_queue(SWELL_SHADE_ARGS, __local uint* group_base, int kind) {
  // No early return: every work-item must reach the barriers of queue_append.
  lane_uint entry = (lane_uint)(get_global_id(0) * SWELL_LANES) + lane_index;
  lane_int active = entry < count;
#define SWELL_QUEUE(i) queue[i]
  lane_uint slot = lane_gather_uint(SWELL_QUEUE, select((lane_uint)(0), entry, active));
#undef SWELL_QUEUE

  // Load the paths. Inactive lanes read queue[0] (the queues are allocated for every path slot
  // and zero-filled, so it holds a valid slot even when count is 0), load that slot's state and
  // store nothing.
#define SWELL_HIT_T(i) hits[i].x
#define SWELL_HIT_B1(i) hits[i].y
#define SWELL_HIT_B2(i) hits[i].z
#define SWELL_HIT_PRIM(i) as_int(hits[i].w)
#define SWELL_DIRECTION(i) ray_direction[i]
#define SWELL_THROUGHPUT(i) throughput[i]
#define SWELL_BSDF_PDF(i) throughput[i].w
#define SWELL_RADIANCE(i) radiance[i]
#define SWELL_RAYS(i) radiance[i].w
#define SWELL_PIXEL(i) path_keys[i].x
#define SWELL_SAMPLE(i) path_keys[i].y
  Hit hit;
  hit.t = lane_gather_float(SWELL_HIT_T, slot);
  hit.b1 = lane_gather_float(SWELL_HIT_B1, slot);
  hit.b2 = lane_gather_float(SWELL_HIT_B2, slot);
  hit.prim = lane_gather_int(SWELL_HIT_PRIM, slot);
  PathState p;
  // p.origin is not read: shade_vertex sets the new origin from the hit point.
  p.direction = lane_gather_xyz(SWELL_DIRECTION, slot);
  p.throughput = lane_gather_xyz(SWELL_THROUGHPUT, slot);
  p.bsdf_pdf = lane_gather_float(SWELL_BSDF_PDF, slot);
  p.radiance = lane_gather_xyz(SWELL_RADIANCE, slot);
  p.rays = lane_gather_float(SWELL_RAYS, slot);
  p.pixel_id = lane_gather_uint(SWELL_PIXEL, slot);
  p.sample = lane_gather_uint(SWELL_SAMPLE, slot);
#undef SWELL_HIT_T
#undef SWELL_HIT_B1
#undef SWELL_HIT_B2
#undef SWELL_HIT_PRIM
#undef SWELL_DIRECTION
#undef SWELL_THROUGHPUT
#undef SWELL_BSDF_PDF
#undef SWELL_RADIANCE
#undef SWELL_RAYS
#undef SWELL_PIXEL
#undef SWELL_SAMPLE

  SceneView scene = SWELL_SCENE_VIEW;
  ShadowRay sr;
  lane_int has_shadow;
  lane_int continues =
      kind == SWELL_KIND_DIFFUSE
          ? shade_vertex(fc, &scene, bounce, active, hit, &p, &sr, &has_shadow)
          : shade_material_vertex(fc, &scene, bounce, active, hit, &p, &sr, &has_shadow);

  // Store them back.
  scatter_float4(radiance, active, slot, p.radiance.x, p.radiance.y, p.radiance.z, p.rays);
  if (lane_any(continues)) {
    lane_float zero = 0.0f;
    scatter_float4(ray_origin, continues, slot, p.origin.x, p.origin.y, p.origin.z, zero);
    scatter_float4(ray_direction, continues, slot, p.direction.x, p.direction.y, p.direction.z,
                   zero);
    scatter_float4(throughput, continues, slot, p.throughput.x, p.throughput.y, p.throughput.z,
                   p.bsdf_pdf);
  }
  if (lane_any(has_shadow)) {
    lane_float zero = 0.0f;
    scatter_float4(shadow_origin, has_shadow, slot, sr.origin.x, sr.origin.y, sr.origin.z, zero);
    scatter_float4(shadow_direction, has_shadow, slot, sr.direction.x, sr.direction.y,
                   sr.direction.z, sr.far_first);
    scatter_float4(shadow_contribution, has_shadow, slot, sr.contribution.x, sr.contribution.y,
                   sr.contribution.z, zero);
  }

  // Queue the continuing paths and the shadow rays, in lane order.
  uint pushes[2] = {lane_count(continues), lane_count(has_shadow)}, index[2];
  queue_append(2, pushes, &queue_counts[count_index], group_scratch, group_base, index);
  push_lanes(next_queue, index[0], continues, slot);
  push_lanes(shadow_queue, index[1], has_shadow, slot);
}

#define SWELL_SHADE_PASS                                                                   \
  fc, SWELL_SCENE_PASS, bounce, queue, count, hits, ray_origin, ray_direction, throughput, \
      radiance, path_keys, next_queue, shadow_queue, shadow_origin, shadow_direction,      \
      shadow_contribution, queue_counts, count_index, group_scratch, group_base

// (__local variables may only be declared in a kernel, so each declares its group_base.)
__kernel void shade_diffuse(SWELL_SHADE_ARGS) {
  __local uint group_base[SWELL_MAX_QUEUES];
  shade_queue(SWELL_SHADE_PASS, SWELL_KIND_DIFFUSE);
}

__kernel void shade_glossy(SWELL_SHADE_ARGS) {
  __local uint group_base[SWELL_MAX_QUEUES];
  shade_queue(SWELL_SHADE_PASS, SWELL_KIND_GLOSSY);
}

__kernel void shade_glass(SWELL_SHADE_ARGS) {
  __local uint group_base[SWELL_MAX_QUEUES];
  shade_queue(SWELL_SHADE_PASS, SWELL_KIND_GLASS);
}

#undef SWELL_SHADE_PASS

#include "lane_names_off.h"
