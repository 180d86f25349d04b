// Stage 4: any-hit test of the shadow rays; an unblocked ray adds its contribution to the radiance
// entry of its path, entries[i] (shade.cl writes the shadow rays packed, entries 0 .. count). A
// path has at most one shadow ray per bounce, so the add needs no atomics.
#include "common.h"

__kernel void shadow(__global const BvhNode* nodes, __global const TriangleBlock* blocks,
                     __global const uint* entries, uint count, __global const float4* shadow_origin,
                     __global const float4* shadow_direction,
                     __global const float4* shadow_contribution, __global float4* radiance) {
  uint i = get_global_id(0);
  if (i >= count) return;
  // The direction reaches the light point at t = 1; w is ShadowRay::far_first.
  float4 d = shadow_direction[i];
  if (!intersect_any(nodes, blocks, shadow_origin[i].xyz, d.xyz, 1.0f, d.w != 0.0f)) {
    radiance[entries[i]] += shadow_contribution[i];
  }
}
