// Stage 2: closest hit for the rays of the paths in the queue. The renderer's path state is packed
// (shade.cl), and it passes the identity queue; the ray-set benchmarks also trace reordered
// queues through it (tests/support/ray_sets.cpp).
#include "common.h"

// hits[slot] = (t, b1, b2, as_float(prim)), prim < 0 for a miss.
__kernel void intersect(__global const BvhNode* nodes, __global const TriangleBlock* blocks,
                        __global const uint* queue, uint count, __global const float4* ray_origin,
                        __global const float4* ray_direction, __global float4* hits) {
  uint i = get_global_id(0);
#if defined(SWELL_PACKET_TRAVERSAL) && SWELL_BVH_WIDTH == 8
  // The packet candidate (bvh_packet.h): work-item 8j traces rays 8j .. 8j + 7, the others idle.
  if (i % 8 != 0 || i >= count) return;
  RaySetup r[8];
  Hit h8[8];
  uint valid = 0;
  for (uint k = 0; k < 8; ++k) {
    uint s = queue[min(i + k, count - 1)];
    r[k] = setup_ray(ray_origin[s].xyz, ray_direction[s].xyz);
    h8[k].t = INFINITY;
    h8[k].b1 = h8[k].b2 = 0.0f;
    h8[k].prim = -1;
    if (i + k < count) valid |= 1u << k;
  }
  intersect_closest_packet(nodes, blocks, r, valid, h8);
  for (uint k = 0; k < 8; ++k) {
    if (i + k < count)
      hits[queue[i + k]] = (float4)(h8[k].t, h8[k].b1, h8[k].b2, as_float(h8[k].prim));
  }
  return;
#endif
  if (i >= count) return;
  uint slot = queue[i];
  Hit h = intersect_closest(nodes, blocks, ray_origin[slot].xyz, ray_direction[slot].xyz, INFINITY);
  hits[slot] = (float4)(h.t, h.b1, h.b2, as_float(h.prim));
}
