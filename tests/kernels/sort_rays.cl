// Ray reordering before a traversal, a candidate of issue 14 measured by traversal_bench --reorder
// (tests/support/ray_sets.h builds it beside the renderer's program): the queue of a bounce's rays
// is sorted by a ray key, the direction's octant, then a Morton code of the origin in the scene's
// bounds, so the rays of one work-group start close together and point the same way, and walk
// the same nodes while they are in cache (the coherence a wavefront can buy and a megakernel
// cannot; cf. Pharr et al., "Rendering Complex Scenes with Memory-Coherent Ray Tracing",
// SIGGRAPH 1997, and Moon et al., "Cache-Oblivious Ray Reordering", TOG 2010). A counting sort
// over SWELL_SORT_BUCKETS buckets: ray_keys counts each key, scan_buckets turns the counts into
// offsets, scatter_rays writes each slot at its bucket's next offset. The order within a bucket
// is whatever the atomics give, which no image depends on: a path's random numbers and its slot
// are its own, whichever place it has in a queue.
// It did not pay (traversal_bench --reorder, 5 paired rounds, sort included): over the sorted
// queue the traversal ran at 0.48-0.91x of the unsorted one on the bunny, Sponza and the 1M mesh,
// since each work-item then gathers its ray from a scattered slot instead of the queue's nearly
// sequential slots; with the rays gathered into sorted order by the sort (scatter_gather_rays,
// then intersect_sorted / shadow_sorted) 0.60-0.85x on the bunny, 0.89-1.18x on Sponza and the
// mesh (1.17x and 1.18x on their later bounces only). A full-precision sort on the host with the
// rays moved (not counting its cost) had bought 1.04-1.53x, so the coherence is there, but this
// sort does not buy it back. So the renderer does not run it.
#include "common.h"
#include "kernels/probe_args.h"
#include "shared/kernel_args.h"

// Bits of each axis in the origin's Morton code: 8 octants x 2^(3 * 4) cells.
#define SWELL_SORT_BITS_PER_AXIS 4
#define SWELL_SORT_BUCKETS (8 << (3 * SWELL_SORT_BITS_PER_AXIS))

// The low SWELL_SORT_BITS_PER_AXIS bits of v, two zero bits after each.
inline uint sort_spread_bits(uint v) {
  uint r = 0;
  for (int b = 0; b < SWELL_SORT_BITS_PER_AXIS; ++b) r |= ((v >> b) & 1u) << (3 * b);
  return r;
}

// keys[i] = the key of the ray of queue[i]; buckets[key] counts them (zeroed before).
// origin_scale = 2^bits / scene extent per axis, so a cell is (origin - lo) * origin_scale.
__kernel void ray_keys(SWELL_PARAMS(SortRayKeys)) {
  uint i = get_global_id(0);
  if (i >= count) return;
  uint slot = queue[i];
  float3 d = ray_direction[slot].xyz;
  const float top = (float)((1 << SWELL_SORT_BITS_PER_AXIS) - 1);
  float3 cell = clamp((ray_origin[slot].xyz - lo.xyz) * origin_scale.xyz, 0.0f, top);
  uint morton = (sort_spread_bits((uint)cell.x) << 2) | (sort_spread_bits((uint)cell.y) << 1) |
                sort_spread_bits((uint)cell.z);
  uint octant = (d.x < 0.0f ? 4u : 0u) | (d.y < 0.0f ? 2u : 0u) | (d.z < 0.0f ? 1u : 0u);
  uint key = (octant << (3 * SWELL_SORT_BITS_PER_AXIS)) | morton;
  keys[i] = key;
  atomic_inc(&buckets[key]);
}

// Exclusive prefix sum of the bucket counts, in place, by one work-item (a few microseconds for
// 32768 buckets on a CPU; the other work-items of the group return).
__kernel void scan_buckets(SWELL_PARAMS(SortScanBuckets)) {
  if (get_global_id(0) != 0) return;
  uint sum = 0;
  for (uint k = 0; k < SWELL_SORT_BUCKETS; ++k) {
    uint c = buckets[k];
    buckets[k] = sum;
    sum += c;
  }
}

// sorted_queue[next offset of keys[i]'s bucket] = queue[i].
__kernel void scatter_rays(SWELL_PARAMS(SortScatterRays)) {
  uint i = get_global_id(0);
  if (i >= count) return;
  sorted_queue[atomic_inc(&buckets[keys[i]])] = queue[i];
}

// The gathering variant: scatter_rays that also copies each ray into its sorted place, so the
// traversal reads its rays in order (intersect_sorted, shadow_sorted) and only the hit's write
// goes to the path's slot. It moves the scattered reads out of the traversal loop into this
// streaming kernel, where a CPU overlaps their cache misses.
__kernel void scatter_gather_rays(SWELL_PARAMS(SortScatterGatherRays)) {
  uint i = get_global_id(0);
  if (i >= count) return;
  uint slot = queue[i];
  uint at = atomic_inc(&buckets[keys[i]]);
  sorted_queue[at] = slot;
  sorted_origin[at] = ray_origin[slot];
  sorted_direction[at] = ray_direction[slot];
}

// intersect (intersect.cl) over rays already in queue order.
__kernel void intersect_sorted(SWELL_PARAMS(SortIntersectSorted)) {
  uint i = get_global_id(0);
  if (i >= count) return;
  Hit h = intersect_closest(nodes, blocks, sorted_origin[i].xyz, sorted_direction[i].xyz, INFINITY);
  hits[queue[i]] = (float4)(h.t, h.b1, h.b2, as_float(h.prim));
}

// shadow (shadow.cl) over rays already in queue order.
__kernel void shadow_sorted(SWELL_PARAMS(SortShadowSorted)) {
  uint i = get_global_id(0);
  if (i >= count) return;
  uint slot = queue[i];
  float4 d = sorted_direction[i];
  if (!intersect_any(nodes, blocks, sorted_origin[i].xyz, d.xyz, 1.0f, d.w != 0.0f)) {
    radiance[slot] += shadow_contribution[slot];
  }
}

// shadow over the rays of a queue, gathered from their slots, as a renderer whose path state
// stays in fixed slots would trace them (the renderer's shadow reads its rays packed, in queue
// order). The sorted queue without the gather.
__kernel void shadow_queued(SWELL_PARAMS(SortShadowQueued)) {
  uint i = get_global_id(0);
  if (i >= count) return;
  uint slot = queue[i];
  float4 d = shadow_direction[slot];
  if (!intersect_any(nodes, blocks, shadow_origin[slot].xyz, d.xyz, 1.0f, d.w != 0.0f)) {
    radiance[slot] += shadow_contribution[slot];
  }
}
