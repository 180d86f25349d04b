// Stage 2: closest hit for the rays of the paths in the queue. The renderer's path state is packed
// (shade.cl), and it passes the identity queue; the ray-set benchmarks also trace reordered
// queues through it (tests/support/ray_sets.cpp).
#include "common.h"
#include "shared/kernel_args.h"
#include "shared/path_state.h"

// hits[slot] = (t, b1, b2, as_float(prim)), prim < 0 for a miss.
__kernel void intersect(SWELL_PARAMS(Intersect)) {
  uint i = get_global_id(0);
#if SWELL_PACKETS_ENABLED
  // Eight rays at once where they are coherent (bvh_packet.h: packet_group).
  if (packet_group(queue, count, ray_direction, i)) {
    if (i % 8 == 0)
      trace_closest_packet(nodes, blocks, queue, count, ray_origin, ray_direction, hits, i);
    return;
  }
#endif
  if (i >= count) return;
  uint slot = queue[i];
#ifdef SWELL_ALPHA_TEST
  // A scene with cut-outs always runs intersect_sorted (Session: its alpha test needs the scene,
  // which this kernel does not take); this one is never launched there.
  Hit h;
  h.t = NAN;
  h.b1 = h.b2 = 0.0f;
  h.prim = -1;
#else
  Hit h = intersect_closest(nodes, blocks, ray_origin[slot].xyz, ray_direction[slot].xyz, INFINITY);
#endif
  hits[slot] = path_hit(h.t, h.b1, h.b2, h.prim);
}
