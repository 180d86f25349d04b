// Stage 4: any-hit test of the shadow rays; an unblocked ray adds its contribution to its path.
// A path has at most one shadow ray per bounce, so the add needs no atomics.
#include "common.h"

__kernel void shadow(__global const BvhNode* nodes, __global const TriangleBlock* blocks,
                     __global const uint* shadow_queue, uint count,
                     __global const float4* shadow_origin, __global const float4* shadow_direction,
                     __global const float4* shadow_contribution, __global float4* radiance) {
  uint i = get_global_id(0);
  if (i >= count) return;
  uint slot = shadow_queue[i];
  // The direction reaches the light point at t = 1; w is ShadowRay::far_first.
  float4 d = shadow_direction[slot];
  if (!intersect_any(nodes, blocks, shadow_origin[slot].xyz, d.xyz, 1.0f, d.w != 0.0f)) {
    radiance[slot] += shadow_contribution[slot];
  }
}
