// Stage 3: shade the hits of the paths in a queue, then write the paths that continue, packed, into
// the next bounce's path state and their shadow rays, packed, into the shadow rays' arrays. One
// kernel per kind of material, each over the queue intersect_sorted filled for it, so a work-group
// shades one kind of material (Laine, Karras, Aila, "Megakernels Considered Harmful", HPG 2013: a
// queue and a kernel per material):
//   shade_diffuse  diffuse materials and misses, with shade_vertex (path_vertex.h)
//   shade_glossy   materials with a glossy or mirror lobe, with shade_material_vertex
//   shade_glass    materials with a glass lobe, with shade_material_vertex (material_vertex.h)
//   shade_metallic_roughness  glTF metallic-roughness materials, with shade_material_vertex
//
// The path state is packed: the paths of a bounce are entries 0 .. count of its arrays, and the
// continuing ones are written to entries 0 .. of the other set of arrays in the order the queue
// appends give them, with raygen's new paths after them (path regeneration). So every kernel
// reads and writes its paths' state in runs of consecutive entries, and the paths of neighbouring
// pixels stay neighbours, whatever the mix of bounces in flight (when the state stayed in fixed
// slots, the refilled slots scattered the accesses and made intersect, shade and shadow 1.2-2x
// slower per ray on the Sphere box).
//
// Each work-item shades SWELL_SHADE_LANES consecutive queue entries at once, one per lane
// (lanes.h): 8 on a CPU, where that is what vectorises the shading, and 1 on a GPU.
#include "common.h"
#include "kinds.h"
#include "queue_append.h"
#include "shared/kernel_args.h"
#include "shared/path_state.h"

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
// A tree of adds (mask_any.h): a lane-by-lane sum was a serial chain of compares.
SWELL_INLINE uint lane_count(lane_int m) {
#if SWELL_LANES == 1
  return m != 0 ? 1u : 0u;
#else
  return SWELL_CAT(count_of, SWELL_LANES)(m);
#endif
}

// The entries index, index + 1, ... of the lanes set in the mask, in lane order (where a queue
// append put them), and whatever in the other lanes.
SWELL_INLINE lane_uint packed_entries(uint index, lane_int mask) {
  lane_uint at = (lane_uint)(0u);
// Without a branch per lane: every lane gets the running index, which only the set lanes advance.
#define SWELL_PLACE_LANE(l, k) \
  lane_at(at, l) = index;      \
  index += lane_at(mask, l) != 0 ? 1u : 0u;
  lane_for_each(SWELL_PLACE_LANE);
#undef SWELL_PLACE_LANE
  return at;
}

// The body of the kernels, for paths whose material is of `kind` (a constant at each call, so only
// its vertex function is compiled). Its arguments are the kernels' (SWELL_ARGS_Shade,
// kernels/shared/kernel_args.h): the paths queue[0 .. count) of this bounce's state. Forced inline:
// it has barriers.
SWELL_INLINE void shade_queue(SWELL_PARAMS(Shade), __local uint* group_base, int kind) {
  // No early return: every work-item must reach the barriers of queue_append.
  lane_uint entry = (lane_uint)(get_global_id(0) * SWELL_LANES) + lane_index;
  lane_int active = entry < count;
#define SWELL_QUEUE(i) queue[i]
  // Where each path's state is in this bounce's arrays.
  lane_uint slot = lane_gather_uint(SWELL_QUEUE, select((lane_uint)(0), entry, active));
#undef SWELL_QUEUE

  // Load the paths. Inactive lanes read queue[0] (the queues are allocated for every path slot
  // and zero-filled, so it holds a valid entry even when count is 0), load that entry's state and
  // store nothing.
#define SWELL_HIT_T(i) hits[i].x
#define SWELL_HIT_B1(i) hits[i].y
#define SWELL_HIT_B2(i) hits[i].z
#define SWELL_HIT_PRIM(i) path_hit_prim(hits[i])
#define SWELL_DIRECTION(i) ray_direction[i]
#define SWELL_THROUGHPUT(i) throughput[i]
#define SWELL_BSDF_PDF(i) path_bsdf_pdf(throughput[i])
#define SWELL_RADIANCE(i) radiance[i]
#define SWELL_RAYS(i) radiance[i].w
#define SWELL_PIXEL(i) path_keys[i].x
#define SWELL_SAMPLE(i) path_keys[i].y
#define SWELL_ENTRY(i) path_entry(ray_origin[i])
#define SWELL_BOUNCE(i) path_bounce(ray_direction[i])
  // Each path's sample entry in the batch and its bounce (path regeneration mixes bounces in one
  // queue), in the w of its ray (shared/path_state.h).
  lane_uint radiance_entry = lane_gather_uint(SWELL_ENTRY, slot);
  lane_int bounce = lane_gather_int(SWELL_BOUNCE, slot);
  Hit hit;
  hit.t = lane_gather_float(SWELL_HIT_T, slot);
  hit.b1 = lane_gather_float(SWELL_HIT_B1, slot);
  hit.b2 = lane_gather_float(SWELL_HIT_B2, slot);
  hit.prim = lane_gather_int(SWELL_HIT_PRIM, slot);
  PathState p;
  p.escape_only = (lane_int)(0);
  // p.origin is not read: shade_vertex sets the new origin from the hit point.
  p.direction = lane_gather_xyz(SWELL_DIRECTION, slot);
  p.throughput = lane_gather_xyz(SWELL_THROUGHPUT, slot);
  p.bsdf_pdf = lane_gather_float(SWELL_BSDF_PDF, slot);
  p.radiance = lane_gather_xyz(SWELL_RADIANCE, radiance_entry);
  p.rays = lane_gather_float(SWELL_RAYS, radiance_entry);
  p.pixel_id = lane_gather_uint(SWELL_PIXEL, radiance_entry);
  p.sample = lane_gather_uint(SWELL_SAMPLE, radiance_entry);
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
#undef SWELL_ENTRY
#undef SWELL_BOUNCE

  SceneView scene = SWELL_SCENE_VIEW;
  ShadowRay sr;
  lane_int has_shadow;
  lane_int continues = SWELL_SHADE_BY_KIND((fc, &scene, bounce, active, hit, &p, &sr, &has_shadow));

  // Reserve the continuing paths' entries in the next bounce's state and the shadow rays'
  // entries, in lane order, then store the paths there.
  uint pushes[2] = {lane_count(continues), lane_count(has_shadow)}, index[2];
  queue_append(2, pushes, &queue_counts[count_index], group_scratch, group_base, index);
  scatter_float4(radiance, active, radiance_entry, p.radiance.x, p.radiance.y, p.radiance.z,
                 p.rays);
  if (lane_any(continues)) {
    lane_uint at = packed_entries(index[0], continues);
    scatter_float4(next_origin, continues, at, p.origin.x, p.origin.y, p.origin.z,
                   lane_path_entry_w(radiance_entry));
    // An escape_only ray is marked in its bounce's w (bounce + 1 is at least 1), for
    // intersect_sorted.
    scatter_float4(next_direction, continues, at, p.direction.x, p.direction.y, p.direction.z,
                   lane_path_bounce_w(bounce + 1, p.escape_only));
    scatter_float4(next_throughput, continues, at, p.throughput.x, p.throughput.y, p.throughput.z,
                   p.bsdf_pdf);
  }
  if (lane_any(has_shadow)) {
    lane_uint at = packed_entries(index[1], has_shadow);
    lane_float zero = 0.0f;
    scatter_float4(shadow_origin, has_shadow, at, sr.origin.x, sr.origin.y, sr.origin.z, zero);
    scatter_float4(shadow_direction, has_shadow, at, sr.direction.x, sr.direction.y, sr.direction.z,
                   sr.far_first);
    scatter_float4(shadow_contribution, has_shadow, at, sr.contribution.x, sr.contribution.y,
                   sr.contribution.z, zero);
#define SWELL_STORE_ENTRY(l, k) \
  if (lane_at(has_shadow, l)) shadow_entry[lane_at(at, l)] = lane_at(radiance_entry, l);
    lane_for_each(SWELL_STORE_ENTRY);
#undef SWELL_STORE_ENTRY
  }
}

// One kernel per material kind, shade_<name> (SWELL_MATERIAL_KINDS, shared/device_types.h).
// (__local variables may only be declared in a kernel, so each declares its group_base.)
#define SWELL_SHADE_KERNEL_(A, NAME, name, vertex)                 \
  __kernel void shade_##name(SWELL_PARAMS(Shade)) {                \
    __local uint group_base[SWELL_MAX_QUEUES];                     \
    shade_queue(SWELL_PASS(Shade), group_base, SWELL_KIND_##NAME); \
  }
SWELL_MATERIAL_KINDS(SWELL_SHADE_KERNEL_, ~)
#undef SWELL_SHADE_KERNEL_

#include "lane_names_off.h"
