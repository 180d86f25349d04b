// Packet traversal of the 8-wide BVH: 8 rays through one traversal (issue 14's "8-ray packets
// for the coherent primary and shadow sets"), measured candidates: `traversal_bench
// --candidate-options -DSWELL_PACKET_TRAVERSAL` traces every set with it (intersect.cl,
// shadow.cl), and `-DSWELL_PRIMARY_PACKETS=1` only the camera rays (packet_group, below).
//
// Masked packet traversal (Wald, Slusallek, Benthin, Wagner, "Interactive Rendering with Coherent
// Ray Tracing", EG 2001; Embree's rtcIntersect8): the packet walks one stack, each entry with the
// mask of rays that entered it. A node's boxes are tested child by child, one float8 operation
// across the 8 rays, so each child's entry distances come out as one vector, ready for the stack.
// Each ray's box decision is bit for bit the one intersect_node_boxes makes for it alone (the same
// fma of the same quantised bound, near and far picked by the ray's direction signs); the triangles
// of a leaf are tested per ray with intersect_block. The single-ray traversal uses the SIMD lanes
// within a ray already, so a packet does no fewer box tests: what it can save is the per-node
// work shared by its rays (the node fetch, the stack, the loop's branches).
#ifndef SWELL_BVH_PACKET_H
#define SWELL_BVH_PACKET_H

#include "bvh_traverse.h"
#include "shared/path_state.h"

#if SWELL_BVH_WIDTH == 8 && !defined(SWELL_ALPHA_TEST)  // packets have no cut-out test

// The rays' per-ray setup, structure-of-arrays: lane k is ray k.
typedef struct RayPacket {
  float8 inv_x, inv_y, inv_z;
  float8 oinv_x, oinv_y, oinv_z;
  int8 neg_x, neg_y, neg_z;  // -1 in lanes whose direction component is negative
  // Whether every ray has the direction signs of ray 0 (coherent rays mostly do): then the near
  // and far rows of a node are the same for all of them, picked once per node, not per child.
  int same_signs;
  int near_x, near_y, near_z;  // ray 0's near rows (RaySetup)
} RayPacket;

SWELL_INLINE RayPacket packet_of(const RaySetup* r) {
  float inv[3][8], oinv[3][8];
  int neg[3][8];
  for (int k = 0; k < 8; ++k) {
    inv[0][k] = r[k].inv_d.x;
    inv[1][k] = r[k].inv_d.y;
    inv[2][k] = r[k].inv_d.z;
    oinv[0][k] = r[k].o_inv.x;
    oinv[1][k] = r[k].o_inv.y;
    oinv[2][k] = r[k].o_inv.z;
    neg[0][k] = r[k].near_x == 1 ? -1 : 0;
    neg[1][k] = r[k].near_y == 3 ? -1 : 0;
    neg[2][k] = r[k].near_z == 5 ? -1 : 0;
  }
  RayPacket p;
  p.inv_x = vload8(0, inv[0]);
  p.inv_y = vload8(0, inv[1]);
  p.inv_z = vload8(0, inv[2]);
  p.oinv_x = vload8(0, oinv[0]);
  p.oinv_y = vload8(0, oinv[1]);
  p.oinv_z = vload8(0, oinv[2]);
  p.neg_x = vload8(0, neg[0]);
  p.neg_y = vload8(0, neg[1]);
  p.neg_z = vload8(0, neg[2]);
  p.same_signs = all(p.neg_x == (int8)(neg[0][0])) && all(p.neg_y == (int8)(neg[1][0])) &&
                 all(p.neg_z == (int8)(neg[2][0]));
  p.near_x = r[0].near_x;
  p.near_y = r[0].near_y;
  p.near_z = r[0].near_z;
  return p;
}

// Bit k set where lane k of m is set.
SWELL_INLINE uint packet_bits(int8 m) {
  int8 b = m & (int8)(1, 2, 4, 8, 16, 32, 64, 128);
  int4 h = b.lo | b.hi;
  int2 q = h.lo | h.hi;
  return (uint)(q.x | q.y);
}

// -1 in the lanes whose bit is set in `bits`.
SWELL_INLINE int8 packet_lanes(uint bits) {
  return -(((int8)((int)bits) >> (int8)(0, 1, 2, 3, 4, 5, 6, 7)) & (int8)(1));
}

// The lowest set bit's index (OpenCL C 1.2 has clz but no ctz).
SWELL_INLINE int lowest_bit(uint m) {
  return 31 - (int)clz(m & (0u - m));
}

// For every child c of the node: enter[c] gets the rays of `active` that enter its box within
// [0, tmax] (bit k for ray k), tn[c] their entry distances.
SWELL_INLINE void packet_node_boxes(__global const BvhNode* node, const RayPacket* p, float8 tmax,
                                    uint active, uint* enter, float8* tn) {
  float8 ax = node->scale[0] * p->inv_x, bx = fma((float8)(node->origin[0]), p->inv_x, -p->oinv_x);
  float8 ay = node->scale[1] * p->inv_y, by = fma((float8)(node->origin[1]), p->inv_y, -p->oinv_y);
  float8 az = node->scale[2] * p->inv_z, bz = fma((float8)(node->origin[2]), p->inv_z, -p->oinv_z);
  int8 lanes = packet_lanes(active);
  if (p->same_signs) {
    float8 qnx = SWELL_NODE_Q_LOAD(node, p->near_x), qfx = SWELL_NODE_Q_LOAD(node, p->near_x ^ 1);
    float8 qny = SWELL_NODE_Q_LOAD(node, p->near_y), qfy = SWELL_NODE_Q_LOAD(node, p->near_y ^ 1);
    float8 qnz = SWELL_NODE_Q_LOAD(node, p->near_z), qfz = SWELL_NODE_Q_LOAD(node, p->near_z ^ 1);
    // Unused slots (lower 255 > upper 0) fail for every ray, as in intersect_node_boxes; skipping
    // them here only saves the work. The rows are near/far here, so test the child slot itself.
#define SWELL_PACKET_CHILD(l, c)                                                        \
  enter[c] = 0;                                                                         \
  if (node->child[c] != 0) {                                                            \
    float8 tnear = max(max(fma((float8)(qnx.l), ax, bx), fma((float8)(qny.l), ay, by)), \
                       max(fma((float8)(qnz.l), az, bz), (float8)(0.0f)));              \
    float8 tfar = min(min(fma((float8)(qfx.l), ax, bx), fma((float8)(qfy.l), ay, by)),  \
                      min(fma((float8)(qfz.l), az, bz), tmax)) *                        \
                  1.00000036f;                                                          \
    enter[c] = packet_bits(islessequal(tnear, tfar) & lanes);                           \
    tn[c] = tnear;                                                                      \
  }
    SWELL_LANES_8(SWELL_PACKET_CHILD)
#undef SWELL_PACKET_CHILD
    return;
  }
  float8 qlx = SWELL_NODE_Q_LOAD(node, 0), qhx = SWELL_NODE_Q_LOAD(node, 1);
  float8 qly = SWELL_NODE_Q_LOAD(node, 2), qhy = SWELL_NODE_Q_LOAD(node, 3);
  float8 qlz = SWELL_NODE_Q_LOAD(node, 4), qhz = SWELL_NODE_Q_LOAD(node, 5);
#define SWELL_PACKET_CHILD(l, c)                                                  \
  enter[c] = 0;                                                                   \
  if (qlx.l <= qhx.l) {                                                           \
    float8 tnx = fma(select((float8)(qlx.l), (float8)(qhx.l), p->neg_x), ax, bx); \
    float8 tfx = fma(select((float8)(qhx.l), (float8)(qlx.l), p->neg_x), ax, bx); \
    float8 tny = fma(select((float8)(qly.l), (float8)(qhy.l), p->neg_y), ay, by); \
    float8 tfy = fma(select((float8)(qhy.l), (float8)(qly.l), p->neg_y), ay, by); \
    float8 tnz = fma(select((float8)(qlz.l), (float8)(qhz.l), p->neg_z), az, bz); \
    float8 tfz = fma(select((float8)(qhz.l), (float8)(qlz.l), p->neg_z), az, bz); \
    float8 tnear = max(max(tnx, tny), max(tnz, (float8)(0.0f)));                  \
    float8 tfar = min(min(tfx, tfy), min(tfz, tmax)) * 1.00000036f;               \
    enter[c] = packet_bits(islessequal(tnear, tfar) & lanes);                     \
    tn[c] = tnear;                                                                \
  }
  SWELL_LANES_8(SWELL_PACKET_CHILD)
#undef SWELL_PACKET_CHILD
}

// Closest hits of the rays r[k] in `valid` (bit k), each hit[k] starting at its tmax. Children
// are pushed farthest first in the octant order of the packet's first active ray; an entry is
// popped for the rays that entered it and whose best hit is still farther than its box.
SWELL_INLINE void intersect_closest_packet(__global const BvhNode* nodes,
                                           __global const TriangleBlock* blocks, const RaySetup* r,
                                           uint valid, Hit* hit) {
  RayPacket p = packet_of(r);
  float best[8];
  for (int k = 0; k < 8; ++k) best[k] = hit[k].t;
  float8 hit_t = vload8(0, best);
  int stack_entry[SWELL_STACK_SIZE + 1];
  uint stack_mask[SWELL_STACK_SIZE + 1];
  float8 stack_t[SWELL_STACK_SIZE + 1];
  int sp = 0;
  int entry = 0;
  uint mask = valid;
  for (;;) {
    if (entry >= 0) {
      __global const BvhNode* node = &nodes[entry];
      uint enter[8];
      float8 tn[8];
      packet_node_boxes(node, &p, hit_t, mask, enter, tn);
      for (uint order = octant_order(node, r[lowest_bit(mask)].octant ^ 7), n = 0; n < 8;
           ++n, order >>= 3) {
        uint c = order & 7u;
        if (enter[c] != 0) {
          stack_entry[sp] = node->child[c];
          stack_mask[sp] = enter[c];
          stack_t[sp] = tn[c];
          ++sp;
        }
      }
    } else {
      for (uint m = mask; m != 0; m &= m - 1) {
        int k = lowest_bit(m);
        intersect_leaf_closest(blocks, entry, &r[k], &hit[k]);
        best[k] = hit[k].t;
      }
      hit_t = vload8(0, best);
    }
    for (;;) {
      if (sp == 0) return;
      --sp;
      mask = stack_mask[sp] & packet_bits(isless(stack_t[sp], hit_t));
      if (mask != 0) break;
    }
    entry = stack_entry[sp];
  }
}

// The rays of `valid` (bit k for r[k]) that hit something along o + t d for t in (0, tmax):
// children in the builder's slot order; a ray leaves the packet at its first hit.
SWELL_INLINE uint intersect_any_packet(__global const BvhNode* nodes,
                                       __global const TriangleBlock* blocks, const RaySetup* r,
                                       uint valid, float tmax) {
  RayPacket p = packet_of(r);
  int stack_entry[SWELL_STACK_SIZE + 1];
  uint stack_mask[SWELL_STACK_SIZE + 1];
  int sp = 0;
  int entry = 0;
  uint mask = valid, occluded = 0;
  for (;;) {
    if (entry >= 0) {
      __global const BvhNode* node = &nodes[entry];
      uint enter[8];
      float8 tn[8];
      packet_node_boxes(node, &p, (float8)(tmax), mask, enter, tn);
      for (int c = 7; c >= 0; --c) {  // pushed last to first, so slot 0 is popped first
        if (enter[c] != 0) {
          stack_entry[sp] = node->child[c];
          stack_mask[sp] = enter[c];
          ++sp;
        }
      }
    } else {
      int first = SWELL_LEAF_FIRST(entry);
      int count = SWELL_LEAF_COUNT(entry);
      for (uint m = mask; m != 0; m &= m - 1) {
        int k = lowest_bit(m);
        for (int b = first; b < first + count; ++b) {
          block_float t, b1, b2;
          if (any(intersect_block(&blocks[b], &r[k], tmax, &t, &b1, &b2))) {
            occluded |= 1u << k;
            break;
          }
        }
      }
      if (occluded == valid) return occluded;
    }
    for (;;) {
      if (sp == 0) return occluded;
      --sp;
      mask = stack_mask[sp] & ~occluded;
      if (mask != 0) break;
    }
    entry = stack_entry[sp];
  }
}

// Which closest-hit rays `intersect` traces as packets. By default none. With the candidate
// SWELL_PRIMARY_PACKETS=1, each group of 8 consecutive queue entries whose rays are all camera
// rays (bounce 0, in the w of their direction; raygen writes a batch's new paths in pixel order,
// so they come in such runs), the set where whole-set packets paid most; with the candidate
// SWELL_PACKET_TRAVERSAL, every group. Measured with the traversal benchmark (docs/benchmarks.md):
// camera rays in packets were 1.20x as fast on Sponza, but 0.85x on the bunny in the box and 0.95x
// on the 1M mesh, so they are not on. `queue` maps queue entries to path slots, as in `intersect`;
// every work-item of a group decides alike.
SWELL_INLINE bool packet_group(__global const uint* queue, uint count,
                               __global const float4* ray_direction, uint i) {
  uint first = i & ~7u;
#ifdef SWELL_PACKET_TRAVERSAL
  return first < count;
#else
  // The work-item's own ray first: a bounce ray (most rays) decides at once, and alike for the
  // whole group, as one ray that is not a camera ray makes the group single rays.
  if (first + 8 > count || !path_camera_ray(ray_direction[queue[i]])) return false;
  for (uint k = 0; k < 8; ++k) {
    if (!path_camera_ray(ray_direction[queue[first + k]])) return false;
  }
  return true;
#endif
}

// The closest hits of queue entries first .. first + 7 (those below count), traced as one
// packet, into hits[slot] as `intersect` writes them.
SWELL_INLINE void trace_closest_packet(__global const BvhNode* nodes,
                                       __global const TriangleBlock* blocks,
                                       __global const uint* queue, uint count,
                                       __global const float4* ray_origin,
                                       __global const float4* ray_direction, __global float4* hits,
                                       uint first) {
  RaySetup r[8];
  Hit h[8];
  uint slot[8];
  uint valid = 0;
  for (uint k = 0; k < 8; ++k) {
    slot[k] = queue[min(first + k, count - 1)];
    r[k] = setup_ray(ray_origin[slot[k]].xyz, ray_direction[slot[k]].xyz);
    h[k].t = INFINITY;
    h[k].b1 = h[k].b2 = 0.0f;
    h[k].prim = -1;
    if (first + k < count) valid |= 1u << k;
  }
  intersect_closest_packet(nodes, blocks, r, valid, h);
  for (uint k = 0; k < 8; ++k) {
    if ((valid >> k) & 1u) hits[slot[k]] = path_hit(h[k].t, h[k].b1, h[k].b2, h[k].prim);
  }
}

#endif  // SWELL_BVH_WIDTH == 8 && !SWELL_ALPHA_TEST

// Whether intersect.cl asks packet_group at all: one of the two candidates is on, and the nodes
// are 8 wide.
#ifndef SWELL_PRIMARY_PACKETS
#define SWELL_PRIMARY_PACKETS 0
#endif
#if SWELL_BVH_WIDTH == 8 && !defined(SWELL_ALPHA_TEST) && \
    (SWELL_PRIMARY_PACKETS || defined(SWELL_PACKET_TRAVERSAL))
#define SWELL_PACKETS_ENABLED 1
#else
#define SWELL_PACKETS_ENABLED 0
#endif

#endif  // SWELL_BVH_PACKET_H
