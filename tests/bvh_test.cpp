// The BVH and both traversals (closest hit, any hit) against brute force over every triangle:
// on the host, and through the real `intersect` and `shadow` kernels on the OpenCL device.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <set>

#include "bvh/bvh_builder.h"
#include "bvh/ray_queries.h"
#include "cl/program.h"
#include "render/device_scene.h"
#include "render/kernel_args.h"
#include "support/test_support.h"

namespace swell {
namespace {

struct Ray {
  glm::vec3 o, d;
};

// A mix of the rays a renderer traces: from outside and inside the bounds in every direction,
// and "bounce" rays leaving a point on a random triangle.
std::vector<Ray> make_rays(const std::vector<Triangle>& tris, size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  Bounds b;
  for (const Triangle& t : tris) {
    for (const glm::vec3& v : t.v) b.grow(v);
  }
  glm::vec3 c = b.center(), e = b.extent() * 0.75f + 1e-3f;
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), u01(0.0f, 1.0f);
  std::uniform_int_distribution<size_t> pick(0, tris.size() - 1);
  std::vector<Ray> rays;
  for (size_t i = 0; i < n; ++i) {
    Ray r;
    if (i % 2 == 0) {
      r.o = c + glm::vec3(u(rng), u(rng), u(rng)) * e;
    } else {
      const Triangle& t = tris[pick(rng)];
      float s = std::sqrt(u01(rng)), w = u01(rng);
      glm::vec3 p = (1 - s) * t.v[0] + s * (1 - w) * t.v[1] + s * w * t.v[2];
      glm::vec3 n = glm::normalize(glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]));
      r.o = p + n * (1e-4f * glm::length(b.extent()));
    }
    r.d = test::random_direction(rng);
    rays.push_back(r);
  }
  return rays;
}

std::vector<Triangle> random_soup(size_t n, uint32_t seed, float size) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Triangle> tris;
  while (tris.size() < n) {
    glm::vec3 c(u(rng), u(rng), u(rng));
    Triangle t{
        {c + size * glm::vec3(u(rng), u(rng), u(rng)), c + size * glm::vec3(u(rng), u(rng), u(rng)),
         c + size * glm::vec3(u(rng), u(rng), u(rng))},
        0};
    if (t.area() > 0.0f) tris.push_back(t);
  }
  return tris;
}

// Both hit at the same distance; the triangle may differ only on ties (shared edges, duplicated
// faces). The kernel compiler may fuse multiply-adds where the host does not, so distances agree
// to rounding: the tolerance is 1e-5 relative plus 1e-6 of the scene size, since the watertight
// test's rounding error scales with the coordinates, not with t.
void expect_same_hit(const HostHit& expected, const HostHit& got, float scene_size, size_t ray) {
  ASSERT_EQ(expected.prim < 0, got.prim < 0)
      << "ray " << ray << ": expected prim " << expected.prim << " t " << expected.t << ", got "
      << got.prim << " t " << got.t;
  if (expected.prim < 0) return;
  EXPECT_NEAR(expected.t, got.t, 1e-5f * expected.t + 1e-6f * scene_size)
      << "ray " << ray << " prims " << expected.prim << " vs " << got.prim;
}

void check_host_traversal(const std::vector<Triangle>& tris, size_t n_rays,
                          const BvhBuildOptions& options = {}) {
  Bvh bvh = build_bvh(tris, options);
  std::vector<Ray> rays = make_rays(tris, n_rays, 7);
  size_t hits = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const Ray& r = rays[i];
    HostHit bf = closest_hit_brute_force(tris, r.o, r.d, INFINITY);
    HostHit bv = closest_hit_bvh(bvh, r.o, r.d, INFINITY);
    // Same arithmetic on the same machine: exactly the same distance.
    ASSERT_EQ(bf.prim < 0, bv.prim < 0) << "ray " << i;
    if (bf.prim >= 0) {
      ++hits;
      ASSERT_EQ(bf.t, bv.t) << "ray " << i;
      float tmax = (i % 3 == 0) ? bf.t * 0.5f : bf.t * 1.5f;
      ASSERT_EQ(any_hit_brute_force(tris, r.o, r.d, tmax), any_hit_bvh(bvh, r.o, r.d, tmax))
          << "ray " << i;
    } else {
      ASSERT_FALSE(any_hit_bvh(bvh, r.o, r.d, INFINITY));
    }
  }
  // The ray set must exercise both outcomes.
  EXPECT_GT(hits, n_rays / 10);
  EXPECT_LT(hits, n_rays);
}

// Small triangles among long diagonal slivers, whose boxes are hundreds of times theirs: the
// triangles pre-splitting cuts into pieces (bvh_builder.cpp).
BvhBuildOptions with_presplit() {
  BvhBuildOptions options;
  options.presplit = 16.0f;
  return options;
}

// Spatial splits (SBVH, bvh_builder.cpp) at Stich et al.'s threshold.
BvhBuildOptions with_spatial_splits() {
  BvhBuildOptions options;
  options.spatial_alpha = 1e-5f;
  return options;
}

std::vector<Triangle> sliver_soup(size_t n, uint32_t seed) {
  std::vector<Triangle> tris = random_soup(n, seed, 0.05f);
  std::mt19937 rng(seed + 1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (size_t i = 0; i < n / 20; ++i) {
    glm::vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    glm::vec3 side = 0.01f * glm::normalize(glm::cross(b - a, glm::vec3(u(rng), u(rng), u(rng))));
    tris.push_back(Triangle{{a, b, a + side}, 0});
  }
  return tris;
}

TEST(BvhHost, RandomSoupsMatchBruteForce) {
  for (size_t n : {1, 3, 17, 200, 5000}) {
    SCOPED_TRACE("soup of " + std::to_string(n));
    check_host_traversal(random_soup(n, static_cast<uint32_t>(n), 0.2f), 2000);
  }
}

TEST(BvhHost, PresplitSliversMatchBruteForce) {
  std::vector<Triangle> tris = sliver_soup(4000, 21);
  Bvh bvh = build_bvh(tris, with_presplit());
  ASSERT_GT(bvh.stats.references, tris.size() + 10) << "the slivers must be cut";
  EXPECT_EQ(build_bvh(tris).stats.references, tris.size()) << "off by default";
  check_host_traversal(tris, 3000, with_presplit());
}

TEST(BvhHost, SpatialSplitSliversMatchBruteForce) {
  std::vector<Triangle> tris = sliver_soup(4000, 21);
  Bvh bvh = build_bvh(tris, with_spatial_splits());
  ASSERT_GT(bvh.stats.references, tris.size() + 10) << "the slivers must be cut";
  check_host_traversal(tris, 3000, with_spatial_splits());
}

TEST(BvhHost, BunnyMatchesBruteForce) {
  SWELL_REQUIRE_SHARED("scenes/stanford-bunny/stanford-bunny.obj");
  check_host_traversal(test::load_shared_obj("stanford-bunny/stanford-bunny.obj").triangles, 1500);
}

TEST(BvhHost, TeapotMatchesBruteForce) {
  SWELL_REQUIRE_SHARED("scenes/utah-teapot/teapot.obj");
  check_host_traversal(test::load_shared_obj("utah-teapot/teapot.obj").triangles, 3000);
}

// Found by the fuzzer: a ray with a zero direction component whose origin lies exactly on a
// triangle edge that is also a box face. The watertight test counts the edge as hit; the box test
// must not cull it (boxes are one ulp wider than their triangles for this).
TEST(BvhHost, AxisAlignedRayAlongATriangleEdgeOnABoxFace) {
  std::vector<Triangle> tris = {
      Triangle{{glm::vec3(0.5643f, 0.6459f, -0.5076f), glm::vec3(0.5643f, 0.6405f, -0.5657f),
                glm::vec3(0.5433f, 0.6405f, -0.5617f)},
               0}};
  glm::vec3 o(0.5643f, 2.0f, -0.53565f), d(0.0f, -1.0f, 0.0f);
  HostHit bf = closest_hit_brute_force(tris, o, d, INFINITY);
  ASSERT_GE(bf.prim, 0) << "the edge hit this test is about";
  Bvh bvh = build_bvh(tris);
  EXPECT_EQ(closest_hit_bvh(bvh, o, d, INFINITY).t, bf.t);
  EXPECT_TRUE(any_hit_bvh(bvh, o, d, INFINITY));
}

// Triangles 1e-4 wide, each in a plane across one axis (so its box is flat there), near the
// coordinate origin of a scene 200 wide (two large triangles at its corners), and rays from
// across the scene aimed at them: their nodes have the finest grid steps (bvh_builder.cpp,
// quantise), far finer than the rays' rounding, about 1e-5 from 100 away. These checks pass
// without the boxes' slack as well: a ray aimed at a corner misses it by about as much, the
// rounding of its direction, and so seldom grazes one within the boxes' own rounding.
std::vector<Triangle> tiny_flat_triangles_in_a_large_scene() {
  std::vector<Triangle> tris = {
      Triangle{
          {glm::vec3(-100, -100, -100), glm::vec3(-99, -100, -100), glm::vec3(-100, -99, -100)}, 0},
      Triangle{{glm::vec3(100, 100, 100), glm::vec3(99, 100, 100), glm::vec3(100, 99, 100)}, 0}};
  for (int i = 0; i < 27; ++i) {
    glm::vec3 p = glm::vec3(1e-3f, 2e-3f, 5e-4f) + 1e-3f * glm::vec3(static_cast<float>(i % 3),
                                                                     static_cast<float>(i / 3 % 3),
                                                                     static_cast<float>(i / 9));
    int across = i % 3;
    glm::vec3 e1(0.0f), e2(0.0f);
    e1[(across + 1) % 3] = 1e-4f;
    e2[(across + 2) % 3] = 1e-4f;
    tris.push_back(Triangle{{p, p + e1, p + e2 + 0.3f * e1}, 0});
  }
  return tris;
}

// Rays from random points of the scene to each small triangle's centroid, or with at_corner to
// its vertex v[0], a corner of its box in all three axes.
std::vector<Ray> rays_from_across_the_scene(const std::vector<Triangle>& tris, size_t n,
                                            bool at_corner = false) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> u(-100.0f, 100.0f);
  std::vector<Ray> rays;
  for (size_t i = 0; i < n; ++i) {
    const Triangle& t = tris[2 + i % (tris.size() - 2)];
    glm::vec3 target = at_corner ? t.v[0] : (t.v[0] + t.v[1] + t.v[2]) / 3.0f;
    Ray r;
    r.o = glm::vec3(u(rng), u(rng), u(rng));
    r.d = glm::normalize(target - r.o);
    rays.push_back(r);
  }
  return rays;
}

// The host traversal's triangle test is the brute force's, bit for bit, so even rays aimed at a
// box corner, where rounding decides the hit, must get the same answer. (The device rounds
// differently: BvhKernels' version aims at the centroids only.)
TEST(BvhHost, TinyTrianglesSeenFromAcrossTheSceneMatchBruteForce) {
  std::vector<Triangle> tris = tiny_flat_triangles_in_a_large_scene();
  Bvh bvh = build_bvh(tris);
  for (bool at_corner : {false, true}) {
    SCOPED_TRACE(at_corner ? "rays at a corner" : "rays at the centroids");
    std::vector<Ray> rays = rays_from_across_the_scene(tris, 20000, at_corner);
    size_t hits = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
      HostHit bf = closest_hit_brute_force(tris, rays[i].o, rays[i].d, INFINITY);
      HostHit bv = closest_hit_bvh(bvh, rays[i].o, rays[i].d, INFINITY);
      ASSERT_EQ(bf.prim < 0, bv.prim < 0) << "ray " << i;
      if (bf.prim < 0) continue;
      ++hits;
      ASSERT_EQ(bf.t, bv.t) << "ray " << i;
      ASSERT_TRUE(any_hit_bvh(bvh, rays[i].o, rays[i].d, INFINITY)) << "ray " << i;
    }
    // Rays at the centroids miss only where a corner triangle or another one hides theirs; rays
    // at a corner also where the rounding of their direction passes them beside it.
    EXPECT_GT(hits, rays.size() / (at_corner ? 10 : 1) * 9 / 10);
  }
}

// Walks the tree and calls leaf(first_block, block_count, boxes) for every leaf, with the boxes on
// the way to it as the traversal tests them (quantised, then turned back into floats).
template <typename Leaf>
void for_each_leaf(const Bvh& bvh, Leaf leaf) {
  std::vector<std::pair<int, std::vector<ChildBox>>> stack = {{0, {}}};
  while (!stack.empty()) {
    auto [index, path] = stack.back();
    stack.pop_back();
    const BvhNode& n = bvh.nodes[static_cast<size_t>(index)];
    for (int c = 0; c < SWELL_BVH_WIDTH; ++c) {
      ChildBox box = child_box(n, c);
      if (box.lo.x > box.hi.x) continue;  // unused slot
      std::vector<ChildBox> boxes = path;
      boxes.push_back(box);
      if (n.child[c] >= 0) {
        stack.push_back({n.child[c], boxes});
      } else {
        leaf(SWELL_LEAF_FIRST(n.child[c]), SWELL_LEAF_COUNT(n.child[c]), boxes);
      }
    }
  }
}

// Without pre-splitting (the default): every triangle is in one lane of one leaf, whole inside
// its boxes.
TEST(BvhBuilder, EveryTriangleInExactlyOneLaneAndInsideItsBoxes) {
  std::vector<Triangle> tris = random_soup(3000, 11, 0.3f);
  Bvh bvh = build_bvh(tris);
  std::multiset<int> seen;
  // Each leaf's triangles lie inside every box on the way to it.
  for_each_leaf(bvh, [&](int first, int count, const std::vector<ChildBox>& boxes) {
    ASSERT_LE(first + count, static_cast<int>(bvh.blocks.size()));
    for (int b = first; b < first + count; ++b) {
      for (int lane = 0; lane < SWELL_BLOCK_SIZE; ++lane) {
        int prim = bvh.blocks[static_cast<size_t>(b)].prim[lane];
        if (prim < 0) continue;
        seen.insert(prim);
        for (const glm::vec3& v : tris[static_cast<size_t>(prim)].v) {
          for (const ChildBox& on_the_way : boxes) {
            for (int a = 0; a < 3; ++a) {
              EXPECT_GE(v[a], on_the_way.lo[a]);
              EXPECT_LE(v[a], on_the_way.hi[a]);
            }
          }
        }
      }
    }
  });
  ASSERT_EQ(seen.size(), tris.size());
  for (size_t i = 0; i < tris.size(); ++i) EXPECT_EQ(seen.count(static_cast<int>(i)), 1u);
  EXPECT_LE(bvh.stats.depth, SWELL_MAX_TREE_DEPTH);
  EXPECT_GT(bvh.stats.lane_fill, 0.7);  // the SAH leaf cost counts blocks, so leaves fill them
}

// A wide node's unused child slots take cuts of its leaves where the SAH, with no node cost, says
// the halves cost less (bvh_builder.cpp, fill_free_slots). The Cornell box is one node whose
// binary tree gives it 5 blocks in 2 leaves; the cuts fill its 8 slots. In a soup most nodes are
// full, and the few cuts must still lower the SAH cost without adding a node. Either way every
// triangle stays in one lane (the brute-force tests above check the hits with the cuts, which
// are on by default).
TEST(BvhBuilder, FreeChildSlotsTakeLeafCutsThatLowerTheSahCost) {
  SWELL_REQUIRE_SHARED("scenes/cornell-box/CornellBox-Original.obj");
  std::vector<Triangle> box =
      test::load_shared_obj("cornell-box/CornellBox-Original.obj").triangles;
  BvhBuildOptions uncut;
  uncut.free_slot_cut = 0.0f;
  for (const auto& [name, tris] :
       {std::pair{"Cornell box", box}, std::pair{"soup", random_soup(3000, 11, 0.3f)}}) {
    SCOPED_TRACE(name);
    Bvh before = build_bvh(tris, uncut);
    Bvh after = build_bvh(tris);
    EXPECT_EQ(after.stats.nodes, before.stats.nodes);
    EXPECT_GT(after.stats.leaves, before.stats.leaves);
    EXPECT_LT(after.stats.sah_cost, before.stats.sah_cost);
    std::multiset<int> seen;
    for_each_leaf(after, [&](int first, int count, const std::vector<ChildBox>&) {
      for (int b = first; b < first + count; ++b) {
        for (int prim : after.blocks[static_cast<size_t>(b)].prim) {
          if (prim >= 0) seen.insert(prim);
        }
      }
    });
    ASSERT_EQ(seen.size(), tris.size());
    for (size_t i = 0; i < tris.size(); ++i) EXPECT_EQ(seen.count(static_cast<int>(i)), 1u);
  }
  Bvh cut = build_bvh(box);
  ASSERT_EQ(cut.stats.nodes, 1u);
  for (int c = 0; c < SWELL_BVH_WIDTH; ++c) {
    ChildBox b = child_box(cut.nodes[0], c);
    EXPECT_LE(b.lo.x, b.hi.x) << "slot " << c << " unused";
  }
}

// The exact bounds of the triangles under a node entry.
Bounds bounds_under(const Bvh& bvh, const std::vector<Triangle>& tris, int entry) {
  Bounds box;
  if (entry < 0) {
    for (int b = SWELL_LEAF_FIRST(entry); b < SWELL_LEAF_FIRST(entry) + SWELL_LEAF_COUNT(entry);
         ++b) {
      for (int prim : bvh.blocks[static_cast<size_t>(b)].prim) {
        if (prim < 0) continue;
        for (const glm::vec3& v : tris[static_cast<size_t>(prim)].v) box.grow(v);
      }
    }
    return box;
  }
  const BvhNode& n = bvh.nodes[static_cast<size_t>(entry)];
  for (int c = 0; c < SWELL_BVH_WIDTH; ++c) {
    if (node_q(n, 0, c) > node_q(n, 1, c)) continue;  // unused slot
    Bounds child = bounds_under(bvh, tris, n.child[c]);
    box.grow(child.lo);
    box.grow(child.hi);
  }
  return box;
}

// A quantised child box contains its triangles and lies within one grid step, plus the
// rounding slack of 2^-19 of the scene's largest coordinate (bvh_builder.cpp, quantise), of
// their exact bounds on every side. A bound that moved out by a whole step more made every ray set
// trace 2-9% slower.
TEST(BvhBuilder, QuantisedBoxesAreWithinOneStepOfTheirTriangles) {
  std::vector<Triangle> tris = random_soup(3000, 11, 0.3f);
  Bvh bvh = build_bvh(tris);
  float magnitude = 0.0f;
  for (const Triangle& t : tris)
    for (const glm::vec3& v : t.v)
      for (int a = 0; a < 3; ++a) magnitude = std::max(magnitude, std::fabs(v[a]));
  const double slack = std::ldexp(static_cast<double>(magnitude), -19);
  double loosest = 0.0;  // the largest gap, in steps beyond the slack
  for (const BvhNode& n : bvh.nodes) {
    for (int c = 0; c < SWELL_BVH_WIDTH; ++c) {
      if (node_q(n, 0, c) > node_q(n, 1, c)) continue;
      ChildBox box = child_box(n, c);
      Bounds exact = bounds_under(bvh, tris, n.child[c]);
      for (int a = 0; a < 3; ++a) {
        ASSERT_LE(box.lo[a], exact.lo[a]);
        ASSERT_GE(box.hi[a], exact.hi[a]);
        double step = n.scale[a];
        loosest = std::max({loosest, (exact.lo[a] - static_cast<double>(box.lo[a]) - slack) / step,
                            (box.hi[a] - static_cast<double>(exact.hi[a]) - slack) / step});
      }
    }
  }
  // 1 + 1e-6: the float nudge of a decoded bound (child_box) is far below a step.
  EXPECT_LE(loosest, 1.0 + 1e-6);
  EXPECT_GT(loosest, 0.5);  // the grid's rounding does move some bounds out by most of a step
}

#if SWELL_BVH_WIDTH == 8
// Each node's octant orders (BvhNode::octant_order) are permutations of its child slots, the
// used slots first, sorted by the box centre's position along the octant's diagonal.
TEST(BvhBuilder, OctantOrdersSortTheChildrenAlongEachDiagonal) {
  std::vector<Triangle> tris = random_soup(3000, 17, 0.3f);
  Bvh bvh = build_bvh(tris);
  ASSERT_GT(bvh.nodes.size(), 10u);
  for (const BvhNode& node : bvh.nodes) {
    int used = 0;
    while (used < SWELL_BVH_WIDTH && child_box(node, used).lo[0] <= child_box(node, used).hi[0])
      ++used;
    for (int octant = 0; octant < 8; ++octant) {
      glm::vec3 diagonal(octant & 1 ? -1.0f : 1.0f, octant & 2 ? -1.0f : 1.0f,
                         octant & 4 ? -1.0f : 1.0f);
      int seen = 0;
      float previous = -INFINITY;
      for (int i = 0; i < SWELL_BVH_WIDTH; ++i) {
        int bit = 24 * octant + 3 * i;
        uint64_t words = node.octant_order[bit / 32] |
                         (bit / 32 + 1 < 6 ? uint64_t{node.octant_order[bit / 32 + 1]} << 32 : 0);
        int slot = static_cast<int>((words >> (bit % 32)) & 7);
        EXPECT_EQ(seen & (1 << slot), 0) << "slot " << slot << " twice";
        seen |= 1 << slot;
        if (i < used) {
          ASSERT_LT(slot, used);
          ChildBox box = child_box(node, slot);
          float key = 0.0f;
          for (int a = 0; a < 3; ++a) key += diagonal[a] * (box.lo[a] + box.hi[a]);
          // The quantised boxes can reorder centres closer than two grid steps.
          float step = node.scale[0] + node.scale[1] + node.scale[2];
          EXPECT_GE(key, previous - 4.0f * step) << "octant " << octant << " position " << i;
          previous = key;
        }
      }
      EXPECT_EQ(seen, 255);
    }
  }
}
#endif

// With pre-splitting a triangle may sit in several leaves, each reached through boxes that hold
// only its piece. What the traversal needs: every point of a triangle lies inside all the boxes
// on the way to some leaf holding it, and no leaf holds a triangle twice.
// Every point of every triangle lies in the boxes on the way to a leaf that holds it, when the
// triangles are cut into pieces (pre-splitting, spatial splits).
void expect_reachable_at_every_point(const std::vector<Triangle>& tris,
                                     const BvhBuildOptions& options) {
  Bvh bvh = build_bvh(tris, options);
  ASSERT_GT(bvh.stats.references, tris.size()) << "the slivers must be cut";
  // For each triangle, the box paths to the leaves that hold it.
  std::vector<std::vector<std::vector<ChildBox>>> paths(tris.size());
  size_t in_several = 0;
  for_each_leaf(bvh, [&](int first, int count, const std::vector<ChildBox>& boxes) {
    std::set<int> in_leaf;
    for (int b = first; b < first + count; ++b) {
      for (int lane = 0; lane < SWELL_BLOCK_SIZE; ++lane) {
        int prim = bvh.blocks[static_cast<size_t>(b)].prim[lane];
        if (prim < 0) continue;
        EXPECT_TRUE(in_leaf.insert(prim).second) << "triangle " << prim << " twice in a leaf";
        if (!paths[static_cast<size_t>(prim)].empty()) ++in_several;
        paths[static_cast<size_t>(prim)].push_back(boxes);
      }
    }
  });
  EXPECT_GT(in_several, 0u) << "no triangle was split across leaves";
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  for (size_t i = 0; i < tris.size(); ++i) {
    ASSERT_FALSE(paths[i].empty()) << "triangle " << i << " is in no leaf";
    const Triangle& t = tris[i];
    for (int k = 0; k < 64; ++k) {
      // The vertices, then uniform points over the triangle.
      float s = std::sqrt(u01(rng)), w = u01(rng);
      glm::vec3 p = k < 3 ? t.v[k] : (1 - s) * t.v[0] + s * (1 - w) * t.v[1] + s * w * t.v[2];
      bool reached = std::any_of(paths[i].begin(), paths[i].end(), [&](const auto& boxes) {
        return std::all_of(boxes.begin(), boxes.end(), [&](const ChildBox& b) {
          return glm::all(glm::greaterThanEqual(p, b.lo)) && glm::all(glm::lessThanEqual(p, b.hi));
        });
      });
      ASSERT_TRUE(reached) << "triangle " << i << " point " << k << " is in none of its leaves";
    }
  }
}

TEST(BvhBuilder, PresplitTrianglesAreReachableAtEveryPoint) {
  expect_reachable_at_every_point(sliver_soup(3000, 13), with_presplit());
}

TEST(BvhBuilder, SpatialSplitTrianglesAreReachableAtEveryPoint) {
  expect_reachable_at_every_point(sliver_soup(3000, 13), with_spatial_splits());
}

// When the SAH tree is deeper than allowed (the traversal stack holds (4 - 1) * depth + 1
// entries), the builder must fall back to median splits and still produce a correct tree.
TEST(BvhBuilder, TooDeepSahTreeFallsBackToMedianSplits) {
  // Clusters at exponentially spread positions: SAH isolates them one by one and builds a tree
  // deeper than an object-median split would.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Triangle> tris;
  for (int i = 0; i < 5000; ++i) {
    glm::vec3 c(std::exp(8.0f * u(rng)), std::exp(8.0f * u(rng)), std::exp(8.0f * u(rng)));
    float s = 0.01f * c.x;
    tris.push_back(Triangle{{c, c + glm::vec3(s, 0, 0), c + glm::vec3(0, s, s)}, 0});
  }
  Bvh sah = build_bvh(tris);
  BvhBuildOptions median;
  median.median_split_depth = 0;
  ASSERT_GT(sah.stats.depth, build_bvh(tris, median).stats.depth)
      << "the test needs a deep SAH tree";
  EXPECT_EQ(sah.stats.median_split_depth, -1);
  BvhBuildOptions options;
  options.max_depth = sah.stats.depth - 1;
  Bvh bvh = build_bvh(tris, options);
  EXPECT_GE(bvh.stats.median_split_depth, 0);
  EXPECT_LE(bvh.stats.depth, options.max_depth);
  std::vector<Ray> rays = make_rays(tris, 2000, 5);
  size_t skipped = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    HostHit a = closest_hit_brute_force(tris, rays[i].o, rays[i].d, INFINITY);
    if (a.prim >= 0) {
      // Rays from thousands of units away to triangles a hundredth of a unit wide: single
      // precision cannot place such a hit, and brute force may report a point off the triangle,
      // which a (correctly) tight box then culls. Only well-placed hits are compared.
      glm::vec3 p = rays[i].o + a.t * rays[i].d;
      Bounds box;
      for (const glm::vec3& v : tris[static_cast<size_t>(a.prim)].v) box.grow(v);
      glm::vec3 slack = glm::vec3(1e-5f * glm::length(p));
      if (glm::any(glm::lessThan(p, box.lo - slack)) ||
          glm::any(glm::greaterThan(p, box.hi + slack))) {
        ++skipped;
        continue;
      }
    }
    HostHit b = closest_hit_bvh(bvh, rays[i].o, rays[i].d, INFINITY);
    ASSERT_EQ(a.prim, b.prim) << "ray " << i;
    ASSERT_EQ(a.t, b.t) << "ray " << i;
  }
  EXPECT_LT(skipped, rays.size() / 20);
}

// Runs the device kernels on ray batches.
class KernelQueries {
 public:
  explicit KernelQueries(const std::vector<Triangle>& tris, const BvhBuildOptions& options = {},
                         const std::string& kernel_options = "")
      : device_(test::default_device()),
        bvh_(build_bvh(tris, options)),
        program_(build_program(device_, embedded_kernel_files(), "swell.cl",
                               default_build_options() + " " + kernel_options)) {
    nodes_ = cl::Buffer(device_.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                        bvh_.nodes.size() * sizeof(BvhNode), bvh_.nodes.data());
    blocks_ = cl::Buffer(device_.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                         bvh_.blocks.size() * sizeof(TriangleBlock), bvh_.blocks.data());
  }

  // bounce_w: the w of each ray's direction, where the renderer keeps its bounce (0: a camera
  // ray); every ray is a camera ray when it is empty.
  std::vector<HostHit> closest(const std::vector<Ray>& rays,
                               const std::vector<float>& bounce_w = {}) {
    size_t n = rays.size();
    cl::Buffer origin = upload_rays(rays, false), direction = upload_rays(rays, true, bounce_w);
    cl::Buffer queue = identity(n);
    cl::Buffer hits(device_.context, CL_MEM_READ_WRITE, n * sizeof(cl_float4));
    cl::Kernel k(program_, "intersect");
    IntersectArgs{.nodes = nodes_,
                  .blocks = blocks_,
                  .queue = queue,
                  .count = static_cast<cl_uint>(n),
                  .ray_origin = origin,
                  .ray_direction = direction,
                  .hits = hits}
        .set(k);
    launch(k, n);
    std::vector<cl_float4> out(n);
    device_.queue.enqueueReadBuffer(hits, CL_TRUE, 0, n * sizeof(cl_float4), out.data());
    std::vector<HostHit> result(n);
    for (size_t i = 0; i < n; ++i) {
      int prim;
      std::memcpy(&prim, &out[i].s[3], sizeof prim);
      result[i].prim = prim;
      if (prim >= 0) {
        result[i].t = out[i].s[0];
        result[i].b1 = out[i].s[1];
        result[i].b2 = out[i].s[2];
      }
    }
    return result;
  }

  // Any hit for t in (0, tmax[i]), through the shadow kernel: its direction reaches the end at
  // t = 1, and it adds the contribution (1) to radiance only when nothing is in the way. With
  // far_first the directions' w asks for the farthest-first order (ShadowRay::far_first).
  std::vector<bool> occluded(const std::vector<Ray>& rays, const std::vector<float>& tmax,
                             bool far_first) {
    size_t n = rays.size();
    std::vector<Ray> scaled = rays;
    for (size_t i = 0; i < n; ++i) scaled[i].d *= tmax[i];
    cl::Buffer origin = upload_rays(scaled, false);
    cl::Buffer direction =
        upload_rays(scaled, true, std::vector<float>(n, far_first ? 1.0f : 0.0f));
    cl::Buffer queue = identity(n);
    std::vector<cl_float4> ones(n, cl_float4{{1.0f, 1.0f, 1.0f, 0.0f}});
    std::vector<cl_float4> zeros(n, cl_float4{{0.0f, 0.0f, 0.0f, 0.0f}});
    cl::Buffer contribution(device_.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                            n * sizeof(cl_float4), ones.data());
    cl::Buffer radiance(device_.context, CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR,
                        n * sizeof(cl_float4), zeros.data());
    cl::Kernel k(program_, "shadow");
    ShadowArgs{.nodes = nodes_,
               .blocks = blocks_,
               .entries = queue,
               .count = static_cast<cl_uint>(n),
               .shadow_origin = origin,
               .shadow_direction = direction,
               .shadow_contribution = contribution,
               .radiance = radiance}
        .set(k);
    launch(k, n);
    device_.queue.enqueueReadBuffer(radiance, CL_TRUE, 0, n * sizeof(cl_float4), zeros.data());
    std::vector<bool> result(n);
    for (size_t i = 0; i < n; ++i) result[i] = zeros[i].s[0] == 0.0f;
    return result;
  }

 private:
  // The rays' origins or directions as float4s whose w is w[i] (0 when w is empty).
  cl::Buffer upload_rays(const std::vector<Ray>& rays, bool direction,
                         const std::vector<float>& w = {}) {
    std::vector<cl_float4> v(rays.size());
    for (size_t i = 0; i < rays.size(); ++i) {
      const glm::vec3& x = direction ? rays[i].d : rays[i].o;
      v[i] = cl_float4{{x.x, x.y, x.z, w.empty() ? 0.0f : w[i]}};
    }
    return cl::Buffer(device_.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                      v.size() * sizeof(cl_float4), v.data());
  }
  cl::Buffer identity(size_t n) {
    std::vector<cl_uint> q(n);
    for (size_t i = 0; i < n; ++i) q[i] = static_cast<cl_uint>(i);
    return cl::Buffer(device_.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * sizeof(cl_uint),
                      q.data());
  }
  void launch(const cl::Kernel& k, size_t n) {
    const size_t local = 64;
    device_.queue.enqueueNDRangeKernel(
        k, cl::NullRange, cl::NDRange((n + local - 1) / local * local), cl::NDRange(local));
    device_.queue.finish();
  }

  const DeviceContext& device_;
  Bvh bvh_;
  cl::Program program_;
  cl::Buffer nodes_, blocks_;
};

// bounce_w: as KernelQueries::closest.
void check_kernels(const std::vector<Triangle>& tris, size_t n_rays,
                   const BvhBuildOptions& options = {}, const std::string& kernel_options = "",
                   bool coherent = false, const std::vector<float>& bounce_w = {}) {
  std::vector<Ray> rays = make_rays(tris, n_rays, 99);
  if (coherent) {
    // Runs of rays with the same direction signs, as packets of primary rays mostly are.
    auto octant = [](const Ray& r) { return (r.d.x < 0) | (r.d.y < 0) << 1 | (r.d.z < 0) << 2; };
    std::stable_sort(rays.begin(), rays.end(),
                     [&](const Ray& a, const Ray& b) { return octant(a) < octant(b); });
  }
  Bounds bounds;
  for (const Triangle& t : tris) {
    for (const glm::vec3& v : t.v) bounds.grow(v);
  }
  const float scene_size = glm::length(bounds.extent());
  KernelQueries kernels(tris, options, kernel_options);
  std::vector<HostHit> got = kernels.closest(rays, bounce_w);
  std::vector<HostHit> expected(rays.size());
  std::vector<float> tmax(rays.size());
  for (size_t i = 0; i < rays.size(); ++i) {
    expected[i] = closest_hit_brute_force(tris, rays[i].o, rays[i].d, INFINITY);
    expect_same_hit(expected[i], got[i], scene_size, i);
    // Shadow rays that stop short of the closest hit, or reach past it.
    tmax[i] = expected[i].prim < 0 ? 1e3f : expected[i].t * ((i % 2) ? 0.9f : 1.1f);
  }
  // Both child orders of any-hit traversal: the builder's slots and farthest first.
  for (bool far_first : {false, true}) {
    std::vector<bool> blocked = kernels.occluded(rays, tmax, far_first);
    for (size_t i = 0; i < rays.size(); ++i) {
      EXPECT_EQ(any_hit_brute_force(tris, rays[i].o, rays[i].d, tmax[i]), blocked[i])
          << "ray " << i << " tmax " << tmax[i] << " closest " << expected[i].t << " far first "
          << far_first;
    }
  }
}

TEST(BvhKernels, RandomSoupsMatchBruteForce) {
  for (size_t n : {1, 40, 3000}) {
    SCOPED_TRACE("soup of " + std::to_string(n));
    check_kernels(random_soup(n, static_cast<uint32_t>(n + 5), 0.15f), 4000);
  }
}

TEST(BvhKernels, PresplitSliversMatchBruteForce) {
  check_kernels(sliver_soup(3000, 31), 4000, with_presplit());
}

TEST(BvhKernels, SpatialSplitSliversMatchBruteForce) {
  check_kernels(sliver_soup(3000, 31), 4000, with_spatial_splits());
}

TEST(BvhKernels, TinyTrianglesSeenFromAcrossTheSceneMatchBruteForce) {
  std::vector<Triangle> tris = tiny_flat_triangles_in_a_large_scene();
  std::vector<Ray> rays = rays_from_across_the_scene(tris, 4000);
  KernelQueries kernels(tris);
  std::vector<HostHit> got = kernels.closest(rays);
  std::vector<float> tmax(rays.size(), 1e3f);
  std::vector<bool> blocked = kernels.occluded(rays, tmax, false);
  for (size_t i = 0; i < rays.size(); ++i) {
    HostHit expected = closest_hit_brute_force(tris, rays[i].o, rays[i].d, INFINITY);
    expect_same_hit(expected, got[i], 350.0f, i);
    EXPECT_EQ(expected.prim >= 0, blocked[i]) << "ray " << i;
  }
}

TEST(BvhKernels, BunnyMatchesBruteForce) {
  SWELL_REQUIRE_SHARED("scenes/stanford-bunny/stanford-bunny.obj");
  check_kernels(test::load_shared_obj("stanford-bunny/stanford-bunny.obj").triangles, 2000);
}

TEST(BvhKernels, TeapotMatchesBruteForce) {
  SWELL_REQUIRE_SHARED("scenes/utah-teapot/teapot.obj");
  check_kernels(test::load_shared_obj("utah-teapot/teapot.obj").triangles, 4000);
}

// The packet traversal candidate (kernels/bvh_packet.h, 8-wide nodes only): every packet of 8
// consecutive rays, with mixed direction signs (random rays) and with the same signs.
TEST(BvhKernels, PacketTraversalMatchesBruteForce) {
  if (SWELL_BVH_WIDTH != 8) GTEST_SKIP() << "packets are built for 8-wide nodes only";
  for (bool coherent : {false, true}) {
    SCOPED_TRACE(coherent ? "same signs" : "mixed signs");
    check_kernels(random_soup(3000, 11, 0.15f), 4003, {}, "-DSWELL_PACKET_TRAVERSAL", coherent);
    check_kernels(sliver_soup(3000, 31), 4000, with_presplit(), "-DSWELL_PACKET_TRAVERSAL",
                  coherent);
  }
}

// The primary-ray packets candidate (bvh_packet.h: packet_group): groups of 8 camera rays go as
// one packet, a group with one bounce ray in it (w = 1) and the short tail go one ray at a time.
TEST(BvhKernels, PrimaryRayPacketsMatchBruteForce) {
  if (SWELL_BVH_WIDTH != 8) GTEST_SKIP() << "packets are built for 8-wide nodes only";
  const size_t n = 4003;
  std::vector<float> bounce_w(n, 0.0f);
  for (size_t i = 0; i < n; ++i) {
    if ((i / 8) % 3 == 1 && i % 8 == 5) bounce_w[i] = 1.0f;  // every third group mixed
  }
  // Random rays mix direction signs within a packet; the slivers' rays are sorted by sign, as
  // camera rays mostly come.
  check_kernels(random_soup(3000, 11, 0.15f), n, {}, "-DSWELL_PRIMARY_PACKETS=1", false, bounce_w);
  check_kernels(sliver_soup(3000, 31), n, with_presplit(), "-DSWELL_PRIMARY_PACKETS=1", true,
                bounce_w);
}

TEST(BvhKernels, CornellBoxWithDuplicatedFacesMatchesBruteForce) {
  SWELL_REQUIRE_SHARED("scenes/cornell-box/CornellBox-Original.obj");
  check_kernels(test::load_shared_obj("cornell-box/CornellBox-Original.obj").triangles, 4000);
}

}  // namespace
}  // namespace swell
