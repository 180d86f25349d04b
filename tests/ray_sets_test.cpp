// The recorded ray sets of the traversal benchmark (tests/support/ray_sets.h): that they are what
// the renderer traces, and that swell's kernels answer them as the host's brute force does.
// No Embree here: the benchmark alone compares against it.
#include <cmath>

#include "bvh/ray_queries.h"
#include "scene/scene_file.h"
#include "support/generated_scene.h"
#include "support/ray_sets.h"
#include "support/test_support.h"

namespace swell {
namespace {

RenderSettings one_batch(int width, int height) {
  RenderSettings s;
  s.width = width;
  s.height = height;
  s.spp = 1;
  s.max_bounces = 8;
  s.paths = static_cast<size_t>(width) * height;
  return s;
}

uint64_t rays_of(const std::vector<TracedRays>& launches, TracedRays::Kind kind) {
  uint64_t n = 0;
  for (const TracedRays& r : launches) n += r.kind == kind ? r.origin.size() : 0;
  return n;
}

uint64_t launches_of(const RenderStats& stats, const std::string& name) {
  for (const KernelStats& k : stats.kernels) {
    if (k.name == name) return k.launches;
  }
  return 0;
}

// The recorded launches add up to the render's own counts: the launches' items, and the rays the
// paths count on the device (closest + shadow + finish_paths' tail). The camera rays are one per
// path, from the camera; and recording changes nothing in the film.
void expect_recording_matches_render(const Scene& scene, const Camera& camera,
                                     const RenderSettings& settings) {
  Bvh bvh = build_bvh(scene.triangles);
  test::RecordedBatch batch =
      test::record_batch(test::default_device(), scene, bvh, settings, camera);
  const RenderStats& st = batch.stats;
  ASSERT_FALSE(batch.launches.empty());
  EXPECT_EQ(rays_of(batch.launches, TracedRays::Kind::closest), st.closest_rays);
  EXPECT_EQ(rays_of(batch.launches, TracedRays::Kind::shadow), st.shadow_rays);
  EXPECT_EQ(rays_of(batch.launches, TracedRays::Kind::closest) +
                rays_of(batch.launches, TracedRays::Kind::shadow) + st.finish_rays,
            st.total_rays);
  uint64_t closest_launches = 0, shadow_launches = 0;
  for (const TracedRays& r : batch.launches) {
    (r.kind == TracedRays::Kind::closest ? closest_launches : shadow_launches) += 1;
  }
  // Closest hits come from intersect, or from intersect_sorted in a scene it sorts.
  EXPECT_EQ(closest_launches, launches_of(st, "intersect") + launches_of(st, "intersect_sorted"));
  EXPECT_EQ(shadow_launches, launches_of(st, "shadow"));

  const TracedRays& first = batch.launches.front();
  ASSERT_EQ(first.kind, TracedRays::Kind::closest);
  EXPECT_EQ(first.bounce, 0);
  ASSERT_EQ(first.origin.size(), settings.paths);
  for (size_t i = 0; i < first.origin.size(); ++i) {
    for (int a = 0; a < 3; ++a) ASSERT_EQ(first.origin[i].s[a], camera.position[a]) << i;
    const cl_float4& d = first.direction[i];
    ASSERT_NEAR(std::sqrt(d.s[0] * d.s[0] + d.s[1] * d.s[1] + d.s[2] * d.s[2]), 1.0f, 1e-5f);
  }
  for (const TracedRays& r : batch.launches) {
    EXPECT_EQ(r.tmax, r.kind == TracedRays::Kind::shadow ? 1.0f : INFINITY);
  }

  Renderer renderer(test::default_device(), scene, bvh);
  RenderResult plain = renderer.render(settings, camera);
  RenderControl control;
  size_t seen = 0;
  control.on_traced_rays = [&](const TracedRays&) { ++seen; };
  RenderResult recorded = renderer.render(settings, camera, control);
  EXPECT_EQ(seen, batch.launches.size());
  EXPECT_TRUE(test::films_bit_identical(plain.film, recorded.film));
}

TEST(RaySets, RecordedSetsAreWhatTheRendererTracesInTheGeneratedScene) {
  test::GeneratedScene g = test::displaced_sphere_in_box(20000);
  expect_recording_matches_render(g.scene, g.camera, one_batch(96, 64));
}

// Sponza: materials are sorted by kind and paths escape to the sky, so the queues are the sorted
// wavefront's.
TEST(RaySets, RecordedSetsAreWhatTheRendererTracesInSponza) {
  SWELL_REQUIRE_SHARED("scenes/sponza-dabrovic-geometry-only/sponza.obj");
  SWELL_REQUIRE_SHARED("envmaps/courtyard.exr");
  Warnings w;
  SceneFile f =
      read_scene_file(std::filesystem::path(SWELL_SOURCE_DIR) / "scenes/bench/sponza.json");
  Scene scene = load_scene(f, w);
  expect_recording_matches_render(scene, *f.camera, one_batch(64, 48));
}

TEST(RaySets, GroupsLaunchesByKindInOrder) {
  auto launch = [](TracedRays::Kind kind, int bounce, float x) {
    TracedRays r;
    r.kind = kind;
    r.bounce = bounce;
    r.tmax = kind == TracedRays::Kind::shadow ? 1.0f : INFINITY;
    r.origin = {cl_float4{{x, 0, 0, 0}}};
    r.direction = {cl_float4{{0, 0, 1, 0}}};
    return r;
  };
  using K = TracedRays::Kind;
  std::vector<test::RaySet> sets = test::group_ray_sets(
      {launch(K::closest, 0, 0), launch(K::shadow, 0, 1), launch(K::closest, 1, 2),
       launch(K::shadow, 1, 3), launch(K::closest, 2, 4), launch(K::closest, 3, 5)});
  ASSERT_EQ(sets.size(), 4u);
  EXPECT_EQ(sets[0].kind, "primary");
  EXPECT_EQ(sets[1].kind, "bounce1");
  EXPECT_EQ(sets[2].kind, "later");
  ASSERT_EQ(sets[2].size(), 2u);
  EXPECT_EQ(sets[2].origin[0].s[0], 4.0f);
  EXPECT_EQ(sets[2].origin[1].s[0], 5.0f);
  EXPECT_EQ(sets[3].kind, "shadow");
  EXPECT_TRUE(sets[3].any_hit);
  EXPECT_EQ(sets[3].size(), 2u);
}

TEST(RaySets, MismatchesCountDifferentHitsButNotTies) {
  test::RaySet closest;
  closest.origin.resize(4);
  closest.direction.resize(4);
  test::TraceResult a{{1, 2, 3, -1}, {1.0f, 2.0f, 3.0f, INFINITY}, {}};
  // Same prim; a tie (another prim, t within 1e-4 relative); another prim farther; a hit for a
  // miss.
  test::TraceResult b{{1, 7, 4, 5}, {1.5f, 2.0001f, 3.01f, 4.0f}, {}};
  EXPECT_EQ(test::count_mismatches(closest, a, b), 2u);
  test::RaySet shadow = closest;
  shadow.any_hit = true;
  test::TraceResult c{{}, {}, {1, 0, 1, 0}}, d{{}, {}, {1, 1, 1, 0}};
  EXPECT_EQ(test::count_mismatches(shadow, c, d), 1u);
}

// swell's kernels on every recorded set of the generated scene answer as the host does: the
// brute force over every triangle for a sample of each set, and the host traversal of the same
// BVH for all of it.
TEST(RaySets, KernelHitsOnRecordedSetsEqualTheHostAnswers) {
  test::GeneratedScene g = test::displaced_sphere_in_box(20000);
  Bvh bvh = build_bvh(g.scene.triangles);
  test::RecordedBatch batch =
      test::record_batch(test::default_device(), g.scene, bvh, one_batch(96, 64), g.camera);
  std::vector<test::RaySet> sets = test::group_ray_sets(batch.launches);
  ASSERT_EQ(sets.size(), 4u);
  test::KernelTracer tracer(test::default_device(), bvh);
  for (const test::RaySet& set : sets) {
    SCOPED_TRACE(set.kind);
    test::KernelTracer::Prepared p = tracer.prepare(set);
    test::TraceResult kernel = tracer.trace(p);
    test::TraceResult host, brute;
    const size_t stride = std::max<size_t>(1, set.size() / 300);
    test::RaySet sample = set;
    sample.origin.clear();
    sample.direction.clear();
    test::TraceResult kernel_sample;
    size_t hits = 0;
    for (size_t i = 0; i < set.size(); ++i) {
      glm::vec3 o(set.origin[i].s[0], set.origin[i].s[1], set.origin[i].s[2]);
      glm::vec3 d(set.direction[i].s[0], set.direction[i].s[1], set.direction[i].s[2]);
      const bool sampled = i % stride == 0;
      if (sampled) {
        sample.origin.push_back(set.origin[i]);
        sample.direction.push_back(set.direction[i]);
      }
      if (set.any_hit) {
        host.occluded.push_back(any_hit_bvh(bvh, o, d, set.tmax));
        hits += kernel.occluded[i];
        if (sampled) {
          brute.occluded.push_back(any_hit_brute_force(g.scene.triangles, o, d, set.tmax));
          kernel_sample.occluded.push_back(kernel.occluded[i]);
        }
      } else {
        HostHit h = closest_hit_bvh(bvh, o, d, set.tmax);
        host.prim.push_back(h.prim);
        host.t.push_back(h.t);
        hits += kernel.prim[i] >= 0;
        if (sampled) {
          HostHit b = closest_hit_brute_force(g.scene.triangles, o, d, set.tmax);
          brute.prim.push_back(b.prim);
          brute.t.push_back(b.t);
          kernel_sample.prim.push_back(kernel.prim[i]);
          kernel_sample.t.push_back(kernel.t[i]);
        }
      }
    }
    EXPECT_EQ(test::count_mismatches(set, kernel, host), 0u);
    EXPECT_EQ(test::count_mismatches(sample, kernel_sample, brute), 0u);
    // Not a degenerate set: in a closed box nearly every closest ray hits, and the shadow rays
    // are neither all blocked nor all free.
    if (set.any_hit) {
      EXPECT_GT(hits, 0u);
      EXPECT_LT(hits, set.size());
    } else {
      EXPECT_GT(hits, set.size() / 2);
    }
  }
}

// Ray reordering (tests/kernels/sort_rays.cl): the sorted queue is a permutation of the queue in
// non-decreasing key order, and the traversal over it finds the same hits.
TEST(RaySets, ReorderedQueuesAreSortedPermutationsWithTheSameHits) {
  test::GeneratedScene g = test::displaced_sphere_in_box(20000);
  Bvh bvh = build_bvh(g.scene.triangles);
  test::RecordedBatch batch =
      test::record_batch(test::default_device(), g.scene, bvh, one_batch(96, 64), g.camera);
  std::vector<test::RaySet> sets = test::group_ray_sets(batch.launches);
  test::KernelTracer tracer(test::default_device(), bvh);
  const Bounds bounds = g.scene.bounds();
  for (const test::RaySet& set : sets) {
    SCOPED_TRACE(set.kind);
    test::KernelTracer::Prepared plain = tracer.prepare(set);
    test::KernelTracer::Prepared sorted = tracer.prepare(set, &bounds);
    test::KernelTracer::Prepared gathered = tracer.prepare(set, &bounds, true);
    test::TraceResult a = tracer.trace(plain), b = tracer.trace(sorted), c = tracer.trace(gathered);
    EXPECT_EQ(a.prim, b.prim);
    EXPECT_EQ(a.t, b.t);
    EXPECT_EQ(a.occluded, b.occluded);
    EXPECT_EQ(a.prim, c.prim);
    EXPECT_EQ(a.t, c.t);
    EXPECT_EQ(a.occluded, c.occluded);
    const size_t n = set.size();
    std::vector<cl_uint> order(n), keys(n);
    const cl::CommandQueue& q = test::default_device().queue;
    q.enqueueReadBuffer(sorted.sorted_queue, CL_TRUE, 0, n * sizeof(cl_uint), order.data());
    q.enqueueReadBuffer(sorted.keys, CL_TRUE, 0, n * sizeof(cl_uint), keys.data());
    std::vector<char> seen(n, 0);
    size_t distinct_keys = 1;
    for (size_t j = 0; j < n; ++j) {
      ASSERT_LT(order[j], n);
      ASSERT_FALSE(seen[order[j]]) << "slot " << order[j] << " twice";
      seen[order[j]] = 1;
      if (j > 0) {
        ASSERT_LE(keys[order[j - 1]], keys[order[j]]) << j;
        distinct_keys += keys[order[j - 1]] != keys[order[j]];
      }
      // The key is the direction's octant above the origin's cell.
      const cl_float4& d = set.direction[order[j]];
      const cl_uint octant =
          (d.s[0] < 0 ? 4u : 0u) | (d.s[1] < 0 ? 2u : 0u) | (d.s[2] < 0 ? 1u : 0u);
      ASSERT_EQ(keys[order[j]] >> 12, octant);
    }
    // Past the camera rays (one origin), the origins spread over many cells.
    if (set.kind != "primary") EXPECT_GT(distinct_keys, 8u);
  }
}

}  // namespace
}  // namespace swell
