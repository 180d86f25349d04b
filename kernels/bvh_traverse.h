// Ray traversal of the wide BVH (SWELL_BVH_WIDTH children per node): closest hit and any hit.
//
// On a CPU OpenCL device (PoCL) a traversal loop is not vectorised across work-items, because
// its trip count differs between rays; each work-item runs it as scalar code. So the SIMD width
// is used *within* a ray instead: one float8 (float4 for SWELL_BVH_WIDTH 4) operation tests the
// ray against all child boxes of a node, and one block_float operation against the triangles of
// a leaf block. On a GPU the same vector code simply runs as scalar operations per thread.
#ifndef SWELL_BVH_TRAVERSE_H
#define SWELL_BVH_TRAVERSE_H

#include "force_inline.h"
#include "macros.h"
#include "mask_any.h"
#include "scene_view.h"
#include "shared/device_types.h"

// Result of a closest-hit query: prim < 0 means the ray escaped.
typedef struct Hit {
  float t;
  float b1, b2;  // barycentric coordinates of vertices 1 and 2
  int prim;
} Hit;

#if SWELL_BVH_WIDTH != 4 && SWELL_BVH_WIDTH != 8
#error "SWELL_BVH_WIDTH must be 4 or 8"
#endif
#if SWELL_BLOCK_SIZE != 4 && SWELL_BLOCK_SIZE != 8
#error "SWELL_BLOCK_SIZE must be 4 or 8"
#endif

// The node's SIMD types: one lane per child (float8 for SWELL_BVH_WIDTH 8, and so on).
typedef SWELL_CAT(float, SWELL_BVH_WIDTH) node_float;
typedef SWELL_CAT(int, SWELL_BVH_WIDTH) node_int;
#define SWELL_FOR_EACH_LANE(X) SWELL_CAT(SWELL_LANES_, SWELL_BVH_WIDTH)(X)

// A triangle block's SIMD types: one lane per triangle.
typedef SWELL_CAT(float, SWELL_BLOCK_SIZE) block_float;
typedef SWELL_CAT(int, SWELL_BLOCK_SIZE) block_int;
#define SWELL_BLOCK_LOAD(p) SWELL_CAT(vload, SWELL_BLOCK_SIZE)(0, (p))
#define SWELL_BLOCK_STORE(v, p) SWELL_CAT(vstore, SWELL_BLOCK_SIZE)((v), 0, (p))
#define SWELL_FOR_EACH_BLOCK_LANE(X) SWELL_CAT(SWELL_LANES_, SWELL_BLOCK_SIZE)(X)

// Per-ray values computed once and reused at every node and triangle.
typedef struct RaySetup {
  float3 inv_d;  // 1 / direction (tiny components clamped so no lane becomes 0 * inf = NaN)
  float3 o_inv;  // origin / direction, so a slab distance is one fma: bound * inv_d - o_inv
  int near_x, near_y, near_z;  // index of the near bound row of each axis (by direction sign)
  int octant;                  // x < 0 | (y < 0) << 1 | (z < 0) << 2 (BvhNode::octant_order)
  // Watertight triangle test (Woop, Benthin, Wald, "Watertight Ray/Triangle Intersection",
  // JCGT 2013): the axis kz where the direction is largest becomes "z"; a shear maps the ray to
  // the +z axis, and the hit test becomes 2D edge functions that are exact in sign at shared
  // edges, so no ray leaks between adjacent triangles.
  int kx, ky, kz;
  float sx, sy, sz;
  float okx, oky, okz;  // origin, permuted
} RaySetup;

inline float safe_inverse(float d) {
  const float tiny = 1e-20f;
  return 1.0f / (fabs(d) > tiny ? d : copysign(tiny, d));
}

SWELL_INLINE RaySetup setup_ray(float3 o, float3 d) {
  RaySetup r;
  r.inv_d = (float3)(safe_inverse(d.x), safe_inverse(d.y), safe_inverse(d.z));
  r.o_inv = o * r.inv_d;
  r.near_x = r.inv_d.x < 0.0f ? 1 : 0;
  r.near_y = r.inv_d.y < 0.0f ? 3 : 2;
  r.near_z = r.inv_d.z < 0.0f ? 5 : 4;
  r.octant = r.near_x | (r.near_y - 2) << 1 | (r.near_z - 4) << 2;
  float3 ad = fabs(d);
  int kz = ad.x > ad.y ? (ad.x > ad.z ? 0 : 2) : (ad.y > ad.z ? 1 : 2);
  int kx = kz == 2 ? 0 : kz + 1;
  int ky = kx == 2 ? 0 : kx + 1;
  float dk[3] = {d.x, d.y, d.z};
  float ok[3] = {o.x, o.y, o.z};
  // Keep the winding: swap x and y when the ray points down the chosen axis.
  if (dk[kz] < 0.0f) {
    int tmp = kx;
    kx = ky;
    ky = tmp;
  }
  r.kx = kx;
  r.ky = ky;
  r.kz = kz;
  r.sx = dk[kx] / dk[kz];
  r.sy = dk[ky] / dk[kz];
  r.sz = 1.0f / dk[kz];
  r.okx = ok[kx];
  r.oky = ok[ky];
  r.okz = ok[kz];
  return r;
}

// Cut-outs (alpha.h): with SWELL_ALPHA_TEST, which the host defines only for a scene with a MASK
// or BLEND material, a candidate hit on a triangle whose TriangleBlock::prim has
// SWELL_PRIM_CUTOUT set is kept only where cutout_present (alpha.h, after the texture lookups it
// uses) says the surface is there. Every traversal then takes the scene (SWELL_SCENE_PARAM, passed
// with SWELL_WITH_SCENE); without it the traversal is the opaque one, unchanged.
#ifdef SWELL_ALPHA_TEST
#define SWELL_SCENE_PARAM , const SceneView* scene
#define SWELL_WITH_SCENE(s) , (s)
bool cutout_present(const SceneView* scene, int prim, float b1, float b2, const RaySetup* r);
#else
#define SWELL_SCENE_PARAM
#define SWELL_WITH_SCENE(s)
#endif

// One row of a node's quantised child bounds (device_types.h) as slab distances along the ray:
// bound = origin + q * scale, so (bound - o) / d = q * (scale / d) + (origin / d - o / d), one fma
// per child with a and b computed once per node and axis.
// A row is read as whole 32-bit words and reinterpreted as bytes, which on a little-endian device
// (every OpenCL CPU and GPU swell targets; the host uploads the bytes in its own, little-endian,
// order) puts child c in lane c. Read through a uchar pointer, PoCL assembled the 8 bytes from
// four overlapping loads and three shuffles; the word load is one instruction, and made the
// bunny's bounce rays 10% and its shadow rays 16% faster (kernel_bench, medians of 10 paired
// rounds).
#if SWELL_BVH_WIDTH == 8
#define SWELL_NODE_Q_LOAD(node, row) convert_float8(as_uchar8(vload2(0, (node)->q[row])))
#else
#define SWELL_NODE_Q_LOAD(node, row) convert_float4(as_uchar4((node)->q[row][0]))
#endif

// Slab test of one ray against the child boxes of a node. Returns the entry distances;
// *mask is -1 in lanes whose box the ray enters within [0, tmax].
SWELL_INLINE node_float intersect_node_boxes(__global const BvhNode* node, const RaySetup* r,
                                             float tmax, node_int* mask) {
  float ax = node->scale[0] * r->inv_d.x, bx = fma(node->origin[0], r->inv_d.x, -r->o_inv.x);
  float ay = node->scale[1] * r->inv_d.y, by = fma(node->origin[1], r->inv_d.y, -r->o_inv.y);
  float az = node->scale[2] * r->inv_d.z, bz = fma(node->origin[2], r->inv_d.z, -r->o_inv.z);
  node_float tnx = fma(SWELL_NODE_Q_LOAD(node, r->near_x), ax, bx);
  node_float tfx = fma(SWELL_NODE_Q_LOAD(node, r->near_x ^ 1), ax, bx);
  node_float tny = fma(SWELL_NODE_Q_LOAD(node, r->near_y), ay, by);
  node_float tfy = fma(SWELL_NODE_Q_LOAD(node, r->near_y ^ 1), ay, by);
  node_float tnz = fma(SWELL_NODE_Q_LOAD(node, r->near_z), az, bz);
  node_float tfz = fma(SWELL_NODE_Q_LOAD(node, r->near_z ^ 1), az, bz);
  // max/min rather than fmax/fmin: no slab distance is NaN (the inverse direction is finite and
  // non-zero), so the NaN handling fmax requires would only cost instructions.
  node_float tnear = max(max(tnx, tny), max(tnz, (node_float)(0.0f)));
  // Robust BVH traversal (Ize, "Robust BVH Ray Traversal", JCGT 2013): enlarge the exit distance
  // by 2 gamma(3) so rounding in the slab distances can never cull a box the ray does enter.
  // (The rest of the rounding, a few ulps of the coordinates, is covered by the quantised
  // boxes' margin: quantise in bvh_builder.cpp.)
  node_float tfar = min(min(tfx, tfy), min(tfz, (node_float)(tmax))) * 1.00000036f;
  *mask = islessequal(tnear, tfar);
  return tnear;
}

// Whether any lane of a block's mask is set (mask_any.h: OpenCL's any() branches per lane pair).
#define block_any(m) SWELL_CAT(any_of, SWELL_BLOCK_SIZE)(m)

// Watertight test of one ray against the SWELL_BLOCK_SIZE triangles of a block. Returns a lane mask
// of hits closer than tmax (and farther than 0), with their distances and barycentrics.
SWELL_INLINE block_int intersect_block(__global const TriangleBlock* block, const RaySetup* r,
                                       float tmax, block_float* t_out, block_float* b1_out,
                                       block_float* b2_out) {
  // The test is watertight only if each edge function is computed exactly as the negation of
  // its neighbour's: a fused multiply-add (a * b - c * d with one product unrounded) breaks that,
  // and would even make a * b - b * a non-zero. So no contraction here.
#pragma OPENCL FP_CONTRACT OFF
  // Vertices relative to the ray origin, in the permuted axes.
  block_float akx = SWELL_BLOCK_LOAD(block->v[0][r->kx]) - r->okx;
  block_float aky = SWELL_BLOCK_LOAD(block->v[0][r->ky]) - r->oky;
  block_float akz = SWELL_BLOCK_LOAD(block->v[0][r->kz]) - r->okz;
  block_float bkx = SWELL_BLOCK_LOAD(block->v[1][r->kx]) - r->okx;
  block_float bky = SWELL_BLOCK_LOAD(block->v[1][r->ky]) - r->oky;
  block_float bkz = SWELL_BLOCK_LOAD(block->v[1][r->kz]) - r->okz;
  block_float ckx = SWELL_BLOCK_LOAD(block->v[2][r->kx]) - r->okx;
  block_float cky = SWELL_BLOCK_LOAD(block->v[2][r->ky]) - r->oky;
  block_float ckz = SWELL_BLOCK_LOAD(block->v[2][r->kz]) - r->okz;
  // Shear so the ray runs along +z.
  block_float ax = akx - r->sx * akz, ay = aky - r->sy * akz;
  block_float bx = bkx - r->sx * bkz, by = bky - r->sy * bkz;
  block_float cx = ckx - r->sx * ckz, cy = cky - r->sy * ckz;
  // Scaled barycentrics: 2D edge functions (the weights of a, b and c).
  block_float u = cx * by - cy * bx;
  block_float v = ax * cy - ay * cx;
  block_float w = bx * ay - by * ax;
  block_int any_negative = (u < 0.0f) | (v < 0.0f) | (w < 0.0f);
  block_int any_positive = (u > 0.0f) | (v > 0.0f) | (w > 0.0f);
  block_float det = u + v + w;
  // Scaled distance: the hit distance is t_scaled / det. Compare before dividing (Woop et al.):
  // 0 < t < tmax is 0 < t_scaled * sign(det) < tmax * |det|.
  block_float t_scaled = r->sz * (u * akz + v * bkz + w * ckz);
  block_float sign = copysign((block_float)(1.0f), det);
  block_float ts = t_scaled * sign;
  block_int used = SWELL_BLOCK_LOAD(block->prim) >= 0;  // empty lanes of a partly filled block
  // det == 0 (a ray parallel to the triangle) fails the last test: tmax * |det| is 0, or NaN
  // for an infinite tmax.
  block_int hit = used & ~(any_negative & any_positive) & (ts > 0.0f) & (ts < tmax * fabs(det));
  if (block_any(hit)) {
    block_float inv_det = 1.0f / det;
    *t_out = t_scaled * inv_det;
    *b1_out = v * inv_det;
    *b2_out = w * inv_det;
  }
  return hit;
}

#ifdef SWELL_ALPHA_TEST
// The hit lanes `m` of a block less those on cut-out triangles where the surface is absent.
// Only blocks with a flagged triangle among their hits pay for more than one test.
SWELL_INLINE block_int cutout_filter(const SceneView* scene, __global const TriangleBlock* block,
                                     const RaySetup* r, block_int m, block_float b1,
                                     block_float b2) {
  block_int prim = SWELL_BLOCK_LOAD(block->prim);
  if (!block_any(m & ((prim & SWELL_PRIM_CUTOUT) != 0))) return m;
  int ms[SWELL_BLOCK_SIZE], ps[SWELL_BLOCK_SIZE];
  float b1s[SWELL_BLOCK_SIZE], b2s[SWELL_BLOCK_SIZE];
  SWELL_BLOCK_STORE(m, ms);
  SWELL_BLOCK_STORE(prim, ps);
  SWELL_BLOCK_STORE(b1, b1s);
  SWELL_BLOCK_STORE(b2, b2s);
  for (int l = 0; l < SWELL_BLOCK_SIZE; ++l) {
    if (ms[l] && (ps[l] & SWELL_PRIM_CUTOUT) &&
        !cutout_present(scene, ps[l] & ~SWELL_PRIM_CUTOUT, b1s[l], b2s[l], r)) {
      ms[l] = 0;
    }
  }
  return SWELL_BLOCK_LOAD(ms);
}
#endif

// Closest hit of the leaf's blocks, updating *hit when a closer triangle is found.
SWELL_INLINE void intersect_leaf_closest(__global const TriangleBlock* blocks, int entry,
                                         const RaySetup* r, Hit* hit SWELL_SCENE_PARAM) {
  int first = SWELL_LEAF_FIRST(entry);
  int count = SWELL_LEAF_COUNT(entry);
  for (int b = first; b < first + count; ++b) {
    block_float t, b1, b2;
    block_int m = intersect_block(&blocks[b], r, hit->t, &t, &b1, &b2);
    if (!block_any(m)) continue;
#ifdef SWELL_ALPHA_TEST
    m = cutout_filter(scene, &blocks[b], r, m, b1, b2);
    if (!block_any(m)) continue;
#endif
    // Nearest hit lane (lanes that missed compare as +inf).
    block_float tm = select((block_float)(INFINITY), t, m);
    int lane = 0;
    float best = INFINITY;
#define SWELL_NEAREST_LANE(l, index) \
  if (tm.l < best) {                 \
    best = tm.l;                     \
    lane = index;                    \
  }
    SWELL_FOR_EACH_BLOCK_LANE(SWELL_NEAREST_LANE)
#undef SWELL_NEAREST_LANE
    float b1s[SWELL_BLOCK_SIZE], b2s[SWELL_BLOCK_SIZE];
    SWELL_BLOCK_STORE(b1, b1s);
    SWELL_BLOCK_STORE(b2, b2s);
    hit->t = best;
    hit->b1 = b1s[lane];
    hit->b2 = b2s[lane];
#ifdef SWELL_ALPHA_TEST
    hit->prim = blocks[b].prim[lane] & ~SWELL_PRIM_CUTOUT;
#else
    hit->prim = blocks[b].prim[lane];
#endif
  }
}

// Inserts (child, entry distance) of an entered lane into a list kept sorted by distance.
#define SWELL_INSERT_SORTED(lane, index)   \
  if (mask.lane) {                         \
    float tt = tnear.lane;                 \
    int ee = node->child[index];           \
    int j = n++;                           \
    while (j > 0 && order_t[j - 1] > tt) { \
      order_t[j] = order_t[j - 1];         \
      order_e[j] = order_e[j - 1];         \
      --j;                                 \
    }                                      \
    order_t[j] = tt;                       \
    order_e[j] = ee;                       \
  }
#define SWELL_PUSH_ENTERED(lane, index) \
  if (mask.lane) stack_entry[sp++] = node->child[index];

#if SWELL_BVH_WIDTH == 8
// The node's child slots for the ray's octant, nearest first, 3 bits each (the 24 bits at bit
// 24 * octant of BvhNode::octant_order, which may straddle two words).
SWELL_INLINE uint octant_order(__global const BvhNode* node, int octant) {
  uint bit = 24u * (uint)octant, word = bit >> 5, shift = bit & 31u;
  uint order = node->octant_order[word] >> shift;
  if (shift > 8u) order |= node->octant_order[word + 1] << (32u - shift);
  return order & 0xffffffu;
}
#define SWELL_ENTERED_BIT(lane, index) entered |= (uint)(mask.lane & (1 << index));
#endif

// Closest hit along o + t d for t in (0, tmax). Children are visited nearest first (by the
// octant order with 8-wide nodes, by their entry distances with 4-wide ones) and entries
// farther than the best hit so far are skipped when they are popped.
SWELL_INLINE Hit intersect_closest(__global const BvhNode* nodes,
                                   __global const TriangleBlock* blocks, float3 o, float3 d,
                                   float tmax SWELL_SCENE_PARAM) {
  RaySetup r = setup_ray(o, d);
  Hit hit;
  hit.t = tmax;
  hit.b1 = 0.0f;
  hit.b2 = 0.0f;
  hit.prim = -1;
  int stack_entry[SWELL_STACK_SIZE];
  float stack_t[SWELL_STACK_SIZE];
  int sp = 0;
  int entry = 0;  // the root is always inner node 0
  for (;;) {
    if (entry >= 0) {
      __global const BvhNode* node = &nodes[entry];
      node_int mask;
      node_float tnear = intersect_node_boxes(node, &r, hit.t, &mask);
#if SWELL_BVH_WIDTH == 8 && !defined(SWELL_CLOSEST_SORTED)
      // Nearest first by the builder's order for the ray's octant (BvhNode::octant_order), not
      // by sorting the entry distances: an insertion sort per node cost more than the few
      // extra nodes the approximate order visits (traversal_bench, 3 paired rounds: primary
      // rays 1.18x faster on the bunny in the box, 1.06x on Sponza, bounce rays 0.99-1.05x).
      uint entered = 0;
      SWELL_FOR_EACH_LANE(SWELL_ENTERED_BIT)
      if (entered != 0) {
        float tn[SWELL_BVH_WIDTH];
        vstore8(tnear, 0, tn);
        // Pushed farthest first, so the nearest is on top: the opposite octant's order is this
        // one's reversed (its diagonal is this one's negated).
        for (uint order = octant_order(node, r.octant ^ 7); entered != 0; order >>= 3) {
          uint c = order & 7u;
          if ((entered >> c) & 1u) {
            stack_entry[sp] = node->child[c];
            stack_t[sp] = tn[c];
            ++sp;
            entered &= ~(1u << c);
          }
        }
        entry = stack_entry[--sp];
        continue;
      }
#else
      int n = 0;
      float order_t[SWELL_BVH_WIDTH];
      int order_e[SWELL_BVH_WIDTH];
      SWELL_FOR_EACH_LANE(SWELL_INSERT_SORTED)
      if (n > 0) {
        // Push the farther children, continue with the nearest.
        for (int i = n - 1; i > 0; --i) {
          stack_entry[sp] = order_e[i];
          stack_t[sp] = order_t[i];
          ++sp;
        }
        entry = order_e[0];
        continue;
      }
#endif
    } else {
      intersect_leaf_closest(blocks, entry, &r, &hit SWELL_WITH_SCENE(scene));
    }
    // Pop the next entry that can still hold a closer hit.
    for (;;) {
      if (sp == 0) return hit;
      --sp;
      if (stack_t[sp] < hit.t) break;
    }
    entry = stack_entry[sp];
  }
}

// Whether anything is hit along o + t d for t in (0, tmax): stops at the first hit found.
// The children of a node are visited in the builder's slot order, or with far_first the
// farthest along the ray's octant first (8-wide nodes; BvhNode::octant_order). Far first is for
// rays that leave the scene, towards the environment: what blocks them is rarely near the
// surface they start on and often far from it (a roof, the walls above), and on the Sponza
// atrium's shadow rays it made traversal 1.67x faster (traversal_bench, 3 paired rounds). A ray
// towards an area light ends among the light's surroundings, which never block it; there the
// slot order was the fastest of the three (far first 0.90x, nearest first 0.95x, bunny in the
// box).
SWELL_INLINE bool intersect_any(__global const BvhNode* nodes, __global const TriangleBlock* blocks,
                                float3 o, float3 d, float tmax, bool far_first SWELL_SCENE_PARAM) {
  RaySetup r = setup_ray(o, d);
  int stack_entry[SWELL_STACK_SIZE];
  int sp = 0;
  int entry = 0;
  for (;;) {
    if (entry >= 0) {
      __global const BvhNode* node = &nodes[entry];
      node_int mask;
      intersect_node_boxes(node, &r, tmax, &mask);
#if SWELL_BVH_WIDTH == 8
      if (far_first) {
        // Pushed nearest first, so the farthest is popped first.
        uint entered = 0;
        SWELL_FOR_EACH_LANE(SWELL_ENTERED_BIT)
        for (uint order = octant_order(node, r.octant); entered != 0; order >>= 3) {
          uint c = order & 7u;
          if ((entered >> c) & 1u) {
            stack_entry[sp++] = node->child[c];
            entered &= ~(1u << c);
          }
        }
      } else {
        SWELL_FOR_EACH_LANE(SWELL_PUSH_ENTERED)
      }
#else
      SWELL_FOR_EACH_LANE(SWELL_PUSH_ENTERED)
#endif
    } else {
      int first = SWELL_LEAF_FIRST(entry);
      int count = SWELL_LEAF_COUNT(entry);
      for (int b = first; b < first + count; ++b) {
        block_float t, b1, b2;
        block_int m = intersect_block(&blocks[b], &r, tmax, &t, &b1, &b2);
#ifdef SWELL_ALPHA_TEST
        if (block_any(m)) m = cutout_filter(scene, &blocks[b], &r, m, b1, b2);
#endif
        if (block_any(m)) return true;
      }
    }
    if (sp == 0) return false;
    entry = stack_entry[--sp];
  }
}

#endif  // SWELL_BVH_TRAVERSE_H
