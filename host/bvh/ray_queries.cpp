#include "bvh/ray_queries.h"

#include <algorithm>
#include <cmath>

namespace swell {
namespace {

struct Setup {
  int kx, ky, kz;
  float sx, sy, sz;
};

Setup make_setup(const glm::vec3& d) {
  glm::vec3 ad = glm::abs(d);
  int kz = ad.x > ad.y ? (ad.x > ad.z ? 0 : 2) : (ad.y > ad.z ? 1 : 2);
  int kx = kz == 2 ? 0 : kz + 1;
  int ky = kx == 2 ? 0 : kx + 1;
  if (d[kz] < 0.0f) std::swap(kx, ky);
  return {kx, ky, kz, d[kx] / d[kz], d[ky] / d[kz], 1.0f / d[kz]};
}

HostHit intersect_with_setup(const Setup& s, const glm::vec3& o, const glm::vec3& v0,
                             const glm::vec3& v1, const glm::vec3& v2, float tmax) {
  glm::vec3 a = v0 - o, b = v1 - o, c = v2 - o;
  float ax = a[s.kx] - s.sx * a[s.kz], ay = a[s.ky] - s.sy * a[s.kz];
  float bx = b[s.kx] - s.sx * b[s.kz], by = b[s.ky] - s.sy * b[s.kz];
  float cx = c[s.kx] - s.sx * c[s.kz], cy = c[s.ky] - s.sy * c[s.kz];
  float u = cx * by - cy * bx;
  float v = ax * cy - ay * cx;
  float w = bx * ay - by * ax;
  HostHit h;
  if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return h;
  float det = u + v + w;
  if (det == 0.0f) return h;
  float t_scaled = s.sz * (u * a[s.kz] + v * b[s.kz] + w * c[s.kz]);
  float t = t_scaled / det;
  if (!(t > 0.0f && t < tmax)) return h;
  h.t = t;
  h.prim = 0;
  h.b1 = v / det;
  h.b2 = w / det;
  return h;
}

glm::vec3 block_vertex(const TriangleBlock& b, int v, int lane) {
  return {b.v[v][0][lane], b.v[v][1][lane], b.v[v][2][lane]};
}

// Slab test of one child box (the same conservative test as the kernel).
bool enters_box(const BvhNode& n, int c, const glm::vec3& o, const glm::vec3& inv, float tmax,
                float& tnear) {
  float t0 = 0.0f, t1 = tmax;
  ChildBox box = child_box(n, c);
  for (int a = 0; a < 3; ++a) {
    // Near and far planes chosen by the direction's sign (not by comparing the distances), so an
    // unused slot's inverted box (lower > upper) is never entered.
    bool near_is_hi = inv[a] < 0.0f;
    float tn = ((near_is_hi ? box.hi[a] : box.lo[a]) - o[a]) * inv[a];
    float tf = ((near_is_hi ? box.lo[a] : box.hi[a]) - o[a]) * inv[a];
    t0 = std::max(t0, tn);
    t1 = std::min(t1, tf);
  }
  tnear = t0;
  return t0 <= t1 * 1.00000036f;
}

glm::vec3 safe_inverse(const glm::vec3& d) {
  glm::vec3 inv;
  for (int a = 0; a < 3; ++a) {
    float x = std::fabs(d[a]) > 1e-20f ? d[a] : std::copysign(1e-20f, d[a]);
    inv[a] = 1.0f / x;
  }
  return inv;
}

// Visits the BVH; `leaf` returns true to stop.
template <typename Leaf>
void traverse(const Bvh& bvh, const glm::vec3& o, const glm::vec3& d, const float& tmax,
              Leaf leaf) {
  glm::vec3 inv = safe_inverse(d);
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    int entry = stack.back();
    stack.pop_back();
    if (entry < 0) {
      if (leaf(SWELL_LEAF_FIRST(entry), SWELL_LEAF_COUNT(entry))) return;
      continue;
    }
    const BvhNode& n = bvh.nodes[static_cast<size_t>(entry)];
    for (int c = 0; c < SWELL_BVH_WIDTH; ++c) {
      float tnear;
      if (enters_box(n, c, o, inv, tmax, tnear)) stack.push_back(n.child[c]);
    }
  }
}

}  // namespace

HostHit intersect_triangle(const glm::vec3& o, const glm::vec3& d, const glm::vec3& v0,
                           const glm::vec3& v1, const glm::vec3& v2, float tmax) {
  return intersect_with_setup(make_setup(d), o, v0, v1, v2, tmax);
}

HostHit closest_hit_brute_force(const std::vector<Triangle>& triangles, const glm::vec3& o,
                                const glm::vec3& d, float tmax) {
  Setup s = make_setup(d);
  HostHit best;
  best.t = tmax;
  for (size_t i = 0; i < triangles.size(); ++i) {
    const Triangle& t = triangles[i];
    HostHit h = intersect_with_setup(s, o, t.v[0], t.v[1], t.v[2], best.t);
    if (h.prim >= 0) {
      best = h;
      best.prim = static_cast<int>(i);
    }
  }
  return best;
}

bool any_hit_brute_force(const std::vector<Triangle>& triangles, const glm::vec3& o,
                         const glm::vec3& d, float tmax) {
  Setup s = make_setup(d);
  for (const Triangle& t : triangles) {
    if (intersect_with_setup(s, o, t.v[0], t.v[1], t.v[2], tmax).prim >= 0) return true;
  }
  return false;
}

HostHit closest_hit_bvh(const Bvh& bvh, const glm::vec3& o, const glm::vec3& d, float tmax) {
  Setup s = make_setup(d);
  HostHit best;
  best.t = tmax;
  traverse(bvh, o, d, best.t, [&](int first, int count) {
    for (int b = first; b < first + count; ++b) {
      const TriangleBlock& block = bvh.blocks[static_cast<size_t>(b)];
      for (int lane = 0; lane < SWELL_BLOCK_SIZE; ++lane) {
        if (block.prim[lane] < 0) continue;
        HostHit h =
            intersect_with_setup(s, o, block_vertex(block, 0, lane), block_vertex(block, 1, lane),
                                 block_vertex(block, 2, lane), best.t);
        if (h.prim >= 0) {
          best = h;
          best.prim = block.prim[lane];
        }
      }
    }
    return false;
  });
  return best;
}

bool any_hit_bvh(const Bvh& bvh, const glm::vec3& o, const glm::vec3& d, float tmax) {
  Setup s = make_setup(d);
  bool hit = false;
  traverse(bvh, o, d, tmax, [&](int first, int count) {
    for (int b = first; b < first + count && !hit; ++b) {
      const TriangleBlock& block = bvh.blocks[static_cast<size_t>(b)];
      for (int lane = 0; lane < SWELL_BLOCK_SIZE && !hit; ++lane) {
        if (block.prim[lane] < 0) continue;
        hit = intersect_with_setup(s, o, block_vertex(block, 0, lane), block_vertex(block, 1, lane),
                                   block_vertex(block, 2, lane), tmax)
                  .prim >= 0;
      }
    }
    return hit;
  });
  return hit;
}

}  // namespace swell
