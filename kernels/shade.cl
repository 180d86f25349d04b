// Stage 3: shade the hit of every path in the queue (path_vertex.h), then push the paths that
// continue into the next queue and their shadow rays into the shadow queue.
#include "common.h"

// Queue appends with work-group aggregation: each work-item gets its position within the group,
// then one work-item per group reserves the group's ranges with a single global atomic per queue.
// This replaces one contended global atomic per item (measured 4.6-35 ms for 786k items on PoCL,
// vs a stable 5 ms: shared/notes/wavefront-on-pocl.md; in swell the shade kernel ran 1.8x slower
// with per-item atomics). Both queues share one set of barriers. Every work-item of the group
// must call it. Returns the positions in *next_index and *shadow_index.
//
// The positions within the group come from local atomics on a GPU, where they are cheap. On a CPU
// (SWELL_GROUP_APPEND_SERIAL, set by the host for CPU devices) a work-group is one thread running
// its work-items in turn, so one of them adds up the group's flags in a plain loop instead: each
// local atomic was a locked instruction there, and the loop made `shade` 10-15% faster (PoCL).
#ifndef SWELL_GROUP_APPEND_SERIAL
#define SWELL_GROUP_APPEND_SERIAL 0
#endif
inline void queue_append2(bool push_next, bool push_shadow, __global uint* next_count,
                          __global uint* shadow_count, __local uint* group_scratch,
                          __local uint* group_base, uint* next_index, uint* shadow_index) {
  uint lid = get_local_id(0);
#if SWELL_GROUP_APPEND_SERIAL
  // group_scratch[i]: work-item i's pushes (next in the low 16 bits, shadow in the high 16),
  // then the pushes of the work-items before it: an exclusive prefix sum.
  group_scratch[lid] = (push_next ? 1u : 0u) | (push_shadow ? 0x10000u : 0u);
  barrier(CLK_LOCAL_MEM_FENCE);
  if (lid == 0) {
    uint sum = 0;
    for (uint k = 0; k < get_local_size(0); ++k) {
      uint pushes = group_scratch[k];
      group_scratch[k] = sum;
      sum += pushes;
    }
    uint n_next = sum & 0xffffu, n_shadow = sum >> 16;
    if (n_next > 0) group_base[0] = atomic_add(next_count, n_next);
    if (n_shadow > 0) group_base[1] = atomic_add(shadow_count, n_shadow);
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  uint local_next = group_scratch[lid] & 0xffffu;
  uint local_shadow = group_scratch[lid] >> 16;
#else
  // group_scratch[0] and [1] count the group's pushes to each queue.
  if (lid == 0) {
    group_scratch[0] = 0;
    group_scratch[1] = 0;
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  uint local_next = push_next ? atomic_inc(&group_scratch[0]) : 0;
  uint local_shadow = push_shadow ? atomic_inc(&group_scratch[1]) : 0;
  barrier(CLK_LOCAL_MEM_FENCE);
  if (lid == 0) {
    if (group_scratch[0] > 0) group_base[0] = atomic_add(next_count, group_scratch[0]);
    if (group_scratch[1] > 0) group_base[1] = atomic_add(shadow_count, group_scratch[1]);
  }
  barrier(CLK_LOCAL_MEM_FENCE);
#endif
  *next_index = group_base[0] + local_next;
  *shadow_index = group_base[1] + local_shadow;
}

__kernel void shade(__constant const FrameConstants* fc, __global const ShadingTriangle* triangles,
                    __global const Material* materials, __global const Emitter* emitters,
                    int bounce, __global const uint* queue, uint count, __global const float4* hits,
                    __global float4* ray_origin, __global float4* ray_direction,
                    __global float4* throughput, __global float4* radiance,
                    __global const uint* path_keys, __global uint* next_queue,
                    __global uint* queue_counts, __global uint* shadow_queue,
                    __global float4* shadow_origin, __global float4* shadow_direction,
                    __global float4* shadow_contribution, int count_index,
                    __local uint* group_scratch) {
  // queue_counts[count_index] sizes the next queue, queue_counts[count_index + 1] the shadow queue.
  __global uint* next_count = &queue_counts[count_index];
  __global uint* shadow_count = &queue_counts[count_index + 1];
  // group_scratch holds one uint per work-item (the host sizes it so); see queue_append2.
  __local uint group_base[2];
  uint i = get_global_id(0);
  // No early return: every work-item must reach the barriers of queue_append.
  bool active = i < count;
  uint slot = active ? queue[i] : 0;
  bool continues = false;
  bool has_shadow = false;
  if (active) {
    float4 h = hits[slot];
    Hit hit = {h.x, h.y, h.z, as_int(h.w)};
    if (hit.prim < 0) {
      // Escaped into the black world: only its ray is counted (as shade_vertex would).
      radiance[slot].w += 1.0f;
    } else {
      SceneView scene = {triangles, materials, emitters};
      float4 tp = throughput[slot];
      float4 l = radiance[slot];
      PathState p;
      // p.origin is not read: shade_vertex sets the new origin from the hit point.
      p.direction = ray_direction[slot].xyz;
      p.throughput = tp.xyz;
      p.bsdf_pdf = tp.w;
      p.radiance = l.xyz;
      p.rays = l.w;
      p.key = path_keys[slot];
      ShadowRay sr;
      continues = shade_vertex(fc, &scene, bounce, hit, &p, &sr, &has_shadow);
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
  }
  uint next_index, shadow_index;
  queue_append2(continues, has_shadow, next_count, shadow_count, group_scratch, group_base,
                &next_index, &shadow_index);
  if (continues) next_queue[next_index] = slot;
  if (has_shadow) shadow_queue[shadow_index] = slot;
}
