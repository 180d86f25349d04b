// Traversal against the native anchor (issue 14, section 2): swell's `intersect` and `shadow`
// kernels on PoCL against Embree 3, the CPU ray tracer Blender Cycles uses, on the ray sets swell
// really traces.
//
// For each scene (the bunny in the box, the Sponza atrium, a generated ~1M-triangle displaced
// sphere in a box) one batch of swell's own wavefront is recorded (tests/support/ray_sets.h: the
// renderer's record hook reads back every queue right before it is traced): primary rays, the
// first bounce, the later bounces and every shadow ray. Each set is then traced
//   - by swell's kernel on each OpenCL device of --devices (default SWELL_BENCH_DEVICE, else the
//     default device; scripts/bench_embree.py names every installed implementation, PoCL and
//     Intel's CPU runtime, issue 37), timed by profiling events, as kernel_bench does; the sets
//     are recorded once, on the first device, so every implementation traces the same rays;
//   - by Embree's rtcIntersect1 / rtcOccluded1 on as many std::threads as the device has compute
//     units (2 here), each taking chunks of the set from a shared counter, timed by the wall clock;
//   - by rtcIntersect8 / rtcOccluded8 over packets of 8 consecutive rays of the queue, with the
//     coherent-context flag for the coherent sets (primary, shadow). Mitsuba 3's LLVM variants
//     trace every ray with these calls on an AVX2 CPU (8-wide packets of its megakernel's lanes;
//     its scene_embree.inl), so the bounce sets are measured this way too.
// Embree gets the same triangles (swell's scene arrays, RTC_GEOMETRY_TYPE_TRIANGLE), the same
// rays and the same interval (tnear 0, tfar infinite or 1 for shadow rays), in two builds, both
// RTC_BUILD_QUALITY_MEDIUM (--embree-quality high adds spatial splits):
//   - the bar, "embree": Embree's default scene flags (RTC_SCENE_FLAG_NONE), its fastest mode;
//   - "embree_cycles": the flags Cycles 3.x builds static geometry with
//     (intern/cycles/bvh/embree.cpp), RTC_SCENE_FLAG_COMPACT | RTC_SCENE_FLAG_ROBUST: indexed
//     triangles and the robust (watertight) test, which swell's test is too. Single rays only.
//
// Rounds are interleaved: every set by every tracer once per round (the order flipped every other
// round), so a slow spell on a shared machine hits each tracer alike; the report gives medians over
// rounds, the median of the per-round ratios swell / Embree and their range.
//
// Both must find the same hits: the same primitive, or t within 1e-4 relative (ties at shared
// edges, coplanar overlaps); occlusion answers equal. The bench exits 1 when the mismatching rays
// of any set exceed --max-mismatch-fraction (default 1e-4): two watertight intersectors may still
// split a ray that grazes an edge differently (Embree's robust mode is not the Woop, Benthin, Wald
// test swell runs), but never more than a few rays in ten thousand.
//
//   build/tests/benchmarks/traversal_bench [--rounds 5] [--scenes bunny-in-box,sponza,mesh1m]
//       [--devices pocl,intel]
//       [--json out/bench/embree.json] [--embree-quality medium|high] [--cl-options "..."]
//       [--max-mismatch-fraction 1e-4] [--reorder] [--candidate-options "..."]
//       [--candidate-bvh block_cost=2,bins=32,...]
// --reorder and --candidate-options measure candidates of issue 14 paired with swell's kernels as
// they are, in the same rounds: the queue sorted by ray key first (tests/kernels/sort_rays.cl),
// or the kernels built with extra options (a PoCL option, a kernel macro), over a BVH built with
// other options.
#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "render/settings.h"
#include "scene/scene_file.h"
#include "support/generated_scene.h"
#include "support/ray_sets.h"

namespace swell {
namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  int rounds = 5;
  std::vector<std::string> scenes = {"bunny-in-box", "sponza", "mesh1m"};
  std::string json_path;
  std::string devices;  // a --device list (select_devices); empty: SWELL_BENCH_DEVICE or default
  std::string embree_quality = "medium";
  std::string cl_options;
  double max_mismatch_fraction = 1e-4;
  bool reorder = false;
  std::string candidate_options;  // a second build of swell's kernels, measured in the same rounds
  // A second BVH for the candidate, built with these options (key=value,...: bins, node_cost,
  // block_cost, max_leaf_blocks, presplit, spatial_alpha, spatial_budget, free_slot_cut).
  BvhBuildOptions candidate_bvh;
  bool has_candidate_bvh = false;
  std::string candidate_bvh_text;
};

[[noreturn]] void usage_error(const std::string& message);

BvhBuildOptions parse_bvh_options(const std::string& text) {
  BvhBuildOptions b;
  std::stringstream ss(text);
  for (std::string kv; std::getline(ss, kv, ',');) {
    size_t eq = kv.find('=');
    if (eq == std::string::npos) usage_error("--candidate-bvh: '" + kv + "' is not key=value");
    std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
    if (k == "bins") {
      b.bins = std::stoi(v);
    } else if (k == "node_cost") {
      b.node_cost = std::stof(v);
    } else if (k == "block_cost") {
      b.block_cost = std::stof(v);
    } else if (k == "max_leaf_blocks") {
      b.max_leaf_blocks = std::stoi(v);
      if (b.max_leaf_blocks < 1 || b.max_leaf_blocks > SWELL_MAX_LEAF_BLOCKS) {
        usage_error("--candidate-bvh: max_leaf_blocks must be 1.." +
                    std::to_string(SWELL_MAX_LEAF_BLOCKS));
      }
    } else if (k == "presplit") {
      b.presplit = std::stof(v);
    } else if (k == "spatial_alpha") {
      b.spatial_alpha = std::stof(v);
    } else if (k == "spatial_budget") {
      b.spatial_budget = std::stof(v);
    } else if (k == "free_slot_cut") {
      b.free_slot_cut = std::stof(v);
    } else {
      usage_error("--candidate-bvh: unknown key '" + k + "'");
    }
  }
  return b;
}

[[noreturn]] void usage_error(const std::string& message) {
  std::fprintf(
      stderr,
      "traversal_bench: %s\nusage: traversal_bench [--rounds N] [--scenes a,b] [--json "
      "FILE] [--devices a,b] [--embree-quality medium|high] [--cl-options S] "
      "[--max-mismatch-fraction F] [--reorder] [--candidate-options S] [--candidate-bvh k=v,...]\n",
      message.c_str());
  std::exit(1);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--rounds") {
        o.rounds = std::stoi(value());
        if (o.rounds < 1) usage_error("--rounds must be at least 1");
      } else if (a == "--scenes") {
        o.scenes.clear();
        std::stringstream ss(value());
        for (std::string s; std::getline(ss, s, ',');) o.scenes.push_back(s);
      } else if (a == "--json") {
        o.json_path = value();
      } else if (a == "--devices") {
        o.devices = value();
      } else if (a == "--embree-quality") {
        o.embree_quality = value();
        if (o.embree_quality != "medium" && o.embree_quality != "high") {
          usage_error("--embree-quality must be medium or high");
        }
      } else if (a == "--candidate-bvh") {
        o.candidate_bvh_text = value();
        o.candidate_bvh = parse_bvh_options(o.candidate_bvh_text);
        o.has_candidate_bvh = true;
      } else if (a == "--candidate-options") {
        o.candidate_options = value();
      } else if (a == "--reorder") {
        o.reorder = true;
      } else if (a == "--cl-options") {
        o.cl_options = value();
      } else if (a == "--max-mismatch-fraction") {
        o.max_mismatch_fraction = std::stod(value());
        if (!(o.max_mismatch_fraction >= 0)) usage_error("--max-mismatch-fraction must be >= 0");
      } else {
        usage_error("unknown argument '" + a + "'");
      }
    } catch (const std::logic_error&) {
      usage_error(a + ": not a number");
    }
  }
  return o;
}

// A scene to benchmark, with the settings of the batch that is recorded.
struct BenchScene {
  std::string name;
  Scene scene;
  Camera camera;
  RenderSettings settings;
};

bool load_bench_scene(const std::string& name, BenchScene& out) {
  out.name = name;
  out.settings.width = 512;
  out.settings.height = 512;
  out.settings.max_bounces = 8;
  if (name == "mesh1m") {
    test::GeneratedScene g = test::displaced_sphere_in_box(1000000);
    out.scene = std::move(g.scene);
    out.camera = g.camera;
  } else {
    std::filesystem::path file =
        std::filesystem::path(SWELL_SOURCE_DIR) / "scenes/bench" / (name + ".json");
    if (!std::filesystem::exists(file)) usage_error("unknown scene '" + name + "'");
    try {
      SceneFile f = read_scene_file(file);
      Warnings w;
      out.scene = load_scene(f, w);
      out.camera = f.camera.value_or(default_camera(out.scene.bounds()));
      overrides_from(f.settings).apply_to(out.settings);
    } catch (const Error& e) {
      std::fprintf(stderr, "traversal_bench: skipping %s: %s\n", name.c_str(), e.what());
      return false;
    }
  }
  // One batch of one sample per pixel: every path of the image in flight at once.
  out.settings.spp = 1;
  out.settings.paths = static_cast<size_t>(out.settings.width) * out.settings.height;
  return true;
}

// Embree's scene of swell's triangles: one triangle mesh, vertices unshared (3 per triangle, in
// the order of Scene::triangles), so primID is swell's primitive index.
struct EmbreeScene {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  EmbreeScene(const std::vector<Triangle>& triangles, int threads, const std::string& quality,
              bool cycles_flags) {
    std::string config = "threads=" + std::to_string(threads);
    device = rtcNewDevice(config.c_str());
    if (!device) throw Error("Embree: rtcNewDevice failed");
    scene = rtcNewScene(device);
    rtcSetSceneFlags(
        scene, cycles_flags ? RTC_SCENE_FLAG_COMPACT | RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
    rtcSetSceneBuildQuality(scene,
                            quality == "high" ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_MEDIUM);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * triangles.size()));
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), triangles.size()));
    for (size_t t = 0; t < triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k) {
        for (int a = 0; a < 3; ++a) v[9 * t + 3 * k + a] = triangles[t].v[k][a];
        idx[3 * t + k] = static_cast<unsigned>(3 * t + k);
      }
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE) throw Error("Embree: scene build failed");
  }
  ~EmbreeScene() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;
};

// Traces rays [begin, end) of `set` one at a time.
void embree_single(RTCScene scene, const test::RaySet& set, size_t begin, size_t end,
                   test::TraceResult* out) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  for (size_t i = begin; i < end; ++i) {
    const cl_float4 &o = set.origin[i], &d = set.direction[i];
    RTCRayHit rh;
    rh.ray.org_x = o.s[0];
    rh.ray.org_y = o.s[1];
    rh.ray.org_z = o.s[2];
    rh.ray.tnear = 0.0f;
    rh.ray.dir_x = d.s[0];
    rh.ray.dir_y = d.s[1];
    rh.ray.dir_z = d.s[2];
    rh.ray.time = 0.0f;
    rh.ray.tfar = set.tmax;
    rh.ray.mask = ~0u;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    if (set.any_hit) {
      rtcOccluded1(scene, &ctx, &rh.ray);
      if (out) out->occluded[i] = rh.ray.tfar == -INFINITY;
    } else {
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &ctx, &rh);
      if (out) {
        const bool hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        out->prim[i] = hit ? static_cast<int>(rh.hit.primID) : -1;
        out->t[i] = hit ? rh.ray.tfar : INFINITY;
      }
    }
  }
}

// The coherent sets, whose packets Embree traces with the coherent-context flag.
bool coherent(const std::string& kind) {
  return kind == "primary" || kind == "shadow";
}

// Traces rays [begin, end) of `set` as packets of 8 consecutive rays (begin a multiple of 8).
void embree_packets(RTCScene scene, const test::RaySet& set, size_t begin, size_t end,
                    test::TraceResult* out) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);  // incoherent, Embree's default
  if (coherent(set.kind)) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  for (size_t first = begin; first < end; first += 8) {
    alignas(32) int valid[8];
    alignas(32) RTCRayHit8 rh;
    for (int l = 0; l < 8; ++l) {
      const size_t i = std::min(first + l, end - 1);
      valid[l] = first + l < end ? -1 : 0;
      const cl_float4 &o = set.origin[i], &d = set.direction[i];
      rh.ray.org_x[l] = o.s[0];
      rh.ray.org_y[l] = o.s[1];
      rh.ray.org_z[l] = o.s[2];
      rh.ray.tnear[l] = 0.0f;
      rh.ray.dir_x[l] = d.s[0];
      rh.ray.dir_y[l] = d.s[1];
      rh.ray.dir_z[l] = d.s[2];
      rh.ray.time[l] = 0.0f;
      rh.ray.tfar[l] = set.tmax;
      rh.ray.mask[l] = ~0u;
      rh.ray.id[l] = 0;
      rh.ray.flags[l] = 0;
      rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.primID[l] = RTC_INVALID_GEOMETRY_ID;
    }
    if (set.any_hit) {
      rtcOccluded8(valid, scene, &ctx, &rh.ray);
    } else {
      rtcIntersect8(valid, scene, &ctx, &rh);
    }
    if (!out) continue;
    for (int l = 0; l < 8 && first + l < end; ++l) {
      const size_t i = first + l;
      if (set.any_hit) {
        out->occluded[i] = rh.ray.tfar[l] == -INFINITY;
      } else {
        const bool hit = rh.hit.geomID[l] != RTC_INVALID_GEOMETRY_ID;
        out->prim[i] = hit ? static_cast<int>(rh.hit.primID[l]) : -1;
        out->t[i] = hit ? rh.ray.tfar[l] : INFINITY;
      }
    }
  }
}

// The set traced by `threads` threads taking chunks from a shared counter; wall seconds.
double embree_trace(RTCScene scene, const test::RaySet& set, int threads, int packet,
                    test::TraceResult* out) {
  if (out) {
    out->prim.assign(set.any_hit ? 0 : set.size(), -1);
    out->t.assign(set.any_hit ? 0 : set.size(), INFINITY);
    out->occluded.assign(set.any_hit ? set.size() : 0, 0);
  }
  constexpr size_t chunk = 1024;  // a multiple of 8
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (;;) {
      size_t begin = next.fetch_add(chunk);
      if (begin >= set.size()) return;
      size_t end = std::min(begin + chunk, set.size());
      if (packet == 8) {
        embree_packets(scene, set, begin, end, out);
      } else {
        embree_single(scene, set, begin, end, out);
      }
    }
  };
  auto start = Clock::now();
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Issue 37's targets, restated from issue 14's (primary 1.0, shadow 0.8, bounces 0.6): swell at
// or above Embree's single-ray throughput on every kind of set, on the best implementation.
double target(const std::string& /*kind*/) {
  return 1.0;
}

struct Measured {
  std::string scene;
  const test::RaySet* set;
  test::KernelTracer::Prepared prepared;
  RTCScene embree, embree_cycles;
  std::vector<double> embree_cycles_s;
  size_t mismatches_cycles = 0;
  std::vector<double> swell_s, embree_s, embree8_s;
  size_t mismatches = 0, mismatches8 = 0;
  // The same set on the other devices of --devices (the first device's are the fields above), in
  // the same rounds, against the same Embree runs.
  std::vector<test::KernelTracer::Prepared> other_prepared;
  std::vector<std::vector<double>> other_s;
  std::vector<size_t> other_mismatches;
  // --reorder: swell sorting the queue by ray key on the device (kernels/sort_rays.cl) before
  // each traversal, in the same rounds; its time includes the sort's.
  bool sorted = false;
  test::KernelTracer::Prepared sorted_prepared;
  std::vector<double> sorted_s, sort_share;
  // And the gathering variant: the rays copied into sorted order by the sort.
  test::KernelTracer::Prepared gather_prepared;
  std::vector<double> gather_s;
  // --candidate-options: the same set traced by the kernels built with those options.
  bool candidate = false;
  test::KernelTracer::Prepared candidate_prepared;
  std::vector<double> candidate_s;
  size_t candidate_mismatches = 0;
};

int run(const Options& options) {
  const char* env_device = std::getenv("SWELL_BENCH_DEVICE");
  std::vector<std::unique_ptr<DeviceContext>> devices;
  for (const DeviceInfo& info : select_devices(!options.devices.empty() ? options.devices
                                               : env_device             ? env_device
                                                                        : "")) {
    devices.push_back(std::make_unique<DeviceContext>(info));
  }
  const DeviceContext& device = *devices[0];
  const int threads = static_cast<int>(std::max<uint32_t>(1, device.info.compute_units));
  for (const auto& d : devices) {
    std::fprintf(stderr, "traversal_bench: device '%s' (%s), %d compute units\n",
                 d->info.name.c_str(), d->info.platform_name.c_str(), d->info.compute_units);
  }
  std::fprintf(stderr, "traversal_bench: Embree %s on %d threads\n", RTC_VERSION_STRING, threads);
  // Everything stays alive through the rounds: scenes, BVHs, recorded sets, both tracers.
  std::vector<std::unique_ptr<BenchScene>> scenes;
  std::vector<std::unique_ptr<Bvh>> bvhs;
  std::vector<std::unique_ptr<std::vector<test::RaySet>>> sets;
  std::vector<std::unique_ptr<test::KernelTracer>> tracers, candidates;
  std::vector<std::vector<std::unique_ptr<test::KernelTracer>>> other_tracers;  // [scene][device-1]
  std::vector<std::unique_ptr<EmbreeScene>> embrees;
  std::vector<Measured> all;
  for (const std::string& name : options.scenes) {
    auto bs = std::make_unique<BenchScene>();
    if (!load_bench_scene(name, *bs)) continue;
    auto t0 = Clock::now();
    auto bvh = std::make_unique<Bvh>(build_bvh(bs->scene.triangles));
    auto t1 = Clock::now();
    test::RecordedBatch batch =
        test::record_batch(device, bs->scene, *bvh, bs->settings, bs->camera);
    auto s = std::make_unique<std::vector<test::RaySet>>(test::group_ray_sets(batch.launches));
    batch.launches.clear();
    auto t2 = Clock::now();
    auto embree =
        std::make_unique<EmbreeScene>(bs->scene.triangles, threads, options.embree_quality, false);
    auto embree_cycles =
        std::make_unique<EmbreeScene>(bs->scene.triangles, threads, options.embree_quality, true);
    auto t3 = Clock::now();
    auto tracer = std::make_unique<test::KernelTracer>(device, *bvh, options.cl_options);
    std::vector<std::unique_ptr<test::KernelTracer>> others;
    for (size_t d = 1; d < devices.size(); ++d) {
      others.push_back(std::make_unique<test::KernelTracer>(*devices[d], *bvh, options.cl_options));
    }
    std::unique_ptr<test::KernelTracer> candidate;
    if (!options.candidate_options.empty() || options.has_candidate_bvh) {
      if (options.has_candidate_bvh) {
        bvhs.push_back(
            std::make_unique<Bvh>(build_bvh(bs->scene.triangles, options.candidate_bvh)));
        const BvhStats& c = bvhs.back()->stats;
        std::fprintf(stderr,
                     "traversal_bench: %s: candidate BVH %zu nodes, %zu blocks, %zu references, "
                     "lane fill %.2f, SAH %.2f, built in %.2f s\n",
                     name.c_str(), c.nodes, c.blocks, c.references, c.lane_fill, c.sah_cost,
                     c.build_seconds);
      }
      candidate = std::make_unique<test::KernelTracer>(
          device, options.has_candidate_bvh ? *bvhs.back() : *bvh,
          options.cl_options + " " + options.candidate_options);
    }
    auto secs = [](Clock::time_point a, Clock::time_point b) {
      return std::chrono::duration<double>(b - a).count();
    };
    std::fprintf(stderr,
                 "traversal_bench: %s: swell BVH %zu nodes, %zu blocks, lane fill %.2f, SAH %.2f, "
                 "depth %d\n",
                 name.c_str(), bvh->stats.nodes, bvh->stats.blocks, bvh->stats.lane_fill,
                 bvh->stats.sah_cost, bvh->stats.depth);
    std::fprintf(stderr,
                 "traversal_bench: %s: %zu triangles; swell BVH %.2f s, recording %.2f s, Embree "
                 "build %.2f s;",
                 name.c_str(), bs->scene.triangles.size(), secs(t0, t1), secs(t1, t2),
                 secs(t2, t3));
    for (const test::RaySet& set : *s) {
      std::fprintf(stderr, " %s %zu", set.kind.c_str(), set.size());
      Measured m;
      m.scene = name;
      m.set = &set;
      m.prepared = tracer->prepare(set);
      for (const auto& o : others) m.other_prepared.push_back(o->prepare(set));
      m.other_s.resize(others.size());
      m.other_mismatches.resize(others.size());
      m.embree = embree->scene;
      m.embree_cycles = embree_cycles->scene;
      if (candidate) {
        m.candidate = true;
        m.candidate_prepared = candidate->prepare(set);
      }
      if (options.reorder && set.kind != "primary") {
        const Bounds bounds = bs->scene.bounds();
        m.sorted = true;
        m.sorted_prepared = tracer->prepare(set, &bounds);
        m.gather_prepared = tracer->prepare(set, &bounds, true);
      }
      all.push_back(std::move(m));
    }
    std::fprintf(stderr, "\n");
    scenes.push_back(std::move(bs));
    bvhs.push_back(std::move(bvh));
    sets.push_back(std::move(s));
    tracers.push_back(std::move(tracer));
    other_tracers.push_back(std::move(others));
    candidates.push_back(std::move(candidate));
    embrees.push_back(std::move(embree));
    embrees.push_back(std::move(embree_cycles));
  }
  if (all.empty()) {
    std::fprintf(stderr, "traversal_bench: no scene could be loaded\n");
    return 1;
  }

  // Correctness first, from one trace by each.
  size_t tracer_of = 0;
  for (size_t i = 0; i < all.size(); ++i) {
    Measured& m = all[i];
    if (i > 0 && all[i - 1].scene != m.scene) ++tracer_of;
    test::TraceResult swell_hits = tracers[tracer_of]->trace(m.prepared), e1, e8;
    embree_trace(m.embree_cycles, *m.set, threads, 1, &e1);
    m.mismatches_cycles = test::count_mismatches(*m.set, swell_hits, e1);
    embree_trace(m.embree, *m.set, threads, 1, &e1);
    m.mismatches = test::count_mismatches(*m.set, swell_hits, e1);
    for (size_t d = 0; d < m.other_prepared.size(); ++d) {
      m.other_mismatches[d] = test::count_mismatches(
          *m.set, other_tracers[tracer_of][d]->trace(m.other_prepared[d]), e1);
    }
    if (m.candidate) {
      m.candidate_mismatches = test::count_mismatches(
          *m.set, candidates[tracer_of]->trace(m.candidate_prepared), swell_hits);
    }
    embree_trace(m.embree, *m.set, threads, 8, &e8);
    m.mismatches8 = test::count_mismatches(*m.set, swell_hits, e8);
  }

  tracer_of = 0;
  for (int round = 0; round < options.rounds; ++round) {
    size_t t = 0;
    for (size_t i = 0; i < all.size(); ++i) {
      Measured& m = all[i];
      if (i > 0 && all[i - 1].scene != m.scene) ++t;
      auto swell_once = [&] {
        // The devices in turn, the order reversed every other round, as swell and Embree are.
        const size_t n_dev = m.other_prepared.size() + 1;
        for (size_t k = 0; k < n_dev; ++k) {
          const size_t d = round % 2 == 0 ? k : n_dev - 1 - k;
          if (d == 0) {
            m.swell_s.push_back(tracers[t]->time(m.prepared));
          } else {
            m.other_s[d - 1].push_back(other_tracers[t][d - 1]->time(m.other_prepared[d - 1]));
          }
        }
        if (m.candidate) m.candidate_s.push_back(candidates[t]->time(m.candidate_prepared));
        if (m.sorted) {
          m.sorted_s.push_back(tracers[t]->time(m.sorted_prepared));
          m.sort_share.push_back(m.sorted_prepared.last_sort_s / m.sorted_s.back());
          m.gather_s.push_back(tracers[t]->time(m.gather_prepared));
        }
      };
      auto embree_once = [&] {
        m.embree_s.push_back(embree_trace(m.embree, *m.set, threads, 1, nullptr));
        m.embree_cycles_s.push_back(embree_trace(m.embree_cycles, *m.set, threads, 1, nullptr));
        m.embree8_s.push_back(embree_trace(m.embree, *m.set, threads, 8, nullptr));
      };
      if (round % 2 == 0) {
        swell_once();
        embree_once();
      } else {
        embree_once();
        swell_once();
      }
    }
    std::fprintf(stderr, "traversal_bench: round %d/%d done\n", round + 1, options.rounds);
  }

  nlohmann::json report;
  report["device"] = device.info.name;
  report["platform"] = device.info.platform_name;
  nlohmann::json device_list = nlohmann::json::array();
  for (const auto& d : devices) {
    device_list.push_back({{"device", d->info.name}, {"platform", d->info.platform_name}});
  }
  report["devices"] = device_list;
  report["threads"] = threads;
  report["embree_version"] = RTC_VERSION_STRING;
  report["embree_quality"] = options.embree_quality;
  report["cl_options"] = options.cl_options;
  report["candidate_options"] = options.candidate_options;
  report["candidate_bvh"] = options.candidate_bvh_text;
  report["rounds"] = options.rounds;
  report["max_mismatch_fraction"] = options.max_mismatch_fraction;
  nlohmann::json rows = nlohmann::json::array();
  bool failed = false;
  std::printf("%-13s %-8s %8s %10s %10s %6s %12s %9s %7s %9s %7s %9s\n", "scene", "kind", "rays",
              "swell M/s", "embree M/s", "ratio", "(range)", "cycles M/s", "ratio", "embree8",
              "ratio8", "mismatch");
  for (const Measured& m : all) {
    const double n = static_cast<double>(m.set->size());
    std::vector<double> ratio, ratio8, ratio_cycles, swell_rate, embree_rate, embree8_rate,
        cycles_rate;
    for (int r = 0; r < options.rounds; ++r) {
      swell_rate.push_back(n / m.swell_s[r]);
      embree_rate.push_back(n / m.embree_s[r]);
      ratio.push_back(m.embree_s[r] / m.swell_s[r]);
      cycles_rate.push_back(n / m.embree_cycles_s[r]);
      ratio_cycles.push_back(m.embree_cycles_s[r] / m.swell_s[r]);
      embree8_rate.push_back(n / m.embree8_s[r]);
      ratio8.push_back(m.embree8_s[r] / m.swell_s[r]);
    }
    nlohmann::json row;
    row["scene"] = m.scene;
    row["rays"] = m.set->size();
    row["kind"] = m.set->kind;
    row["swell_rays_per_s"] = median(swell_rate);
    row["embree_rays_per_s"] = median(embree_rate);
    row["ratio"] = median(ratio);
    row["ratio_min"] = *std::min_element(ratio.begin(), ratio.end());
    row["ratio_max"] = *std::max_element(ratio.begin(), ratio.end());
    row["ratio_rounds"] = ratio;
    row["target"] = target(m.set->kind);
    row["meets_target"] = median(ratio) >= target(m.set->kind);
    row["mismatches"] = m.mismatches;
    row["embree_cycles_rays_per_s"] = median(cycles_rate);
    row["ratio_cycles"] = median(ratio_cycles);
    row["ratio_cycles_min"] = *std::min_element(ratio_cycles.begin(), ratio_cycles.end());
    row["ratio_cycles_max"] = *std::max_element(ratio_cycles.begin(), ratio_cycles.end());
    row["mismatches_cycles"] = m.mismatches_cycles;
    row["mismatch_fraction"] = m.mismatches / n;
    row["embree8_rays_per_s"] = median(embree8_rate);
    row["ratio8"] = median(ratio8);
    row["ratio8_min"] = *std::min_element(ratio8.begin(), ratio8.end());
    row["ratio8_max"] = *std::max_element(ratio8.begin(), ratio8.end());
    row["mismatches8"] = m.mismatches8;
    if (!m.candidate_s.empty()) {
      std::vector<double> gain, over_embree;
      for (int r = 0; r < options.rounds; ++r) {
        gain.push_back(m.swell_s[r] / m.candidate_s[r]);
        over_embree.push_back(m.embree_s[r] / m.candidate_s[r]);
      }
      row["candidate_over_swell"] = median(gain);
      // The candidate against the bar, as "ratio" is for the kernels as they are.
      row["candidate_ratio"] = median(over_embree);
      row["candidate_over_swell_min"] = *std::min_element(gain.begin(), gain.end());
      row["candidate_over_swell_max"] = *std::max_element(gain.begin(), gain.end());
      row["candidate_mismatches"] = m.candidate_mismatches;
      row["candidate_rays_per_s"] = n / median(m.candidate_s);
      std::fprintf(stderr,
                   "traversal_bench: %s %s with '%s' '%s': %.2fx (%.2f-%.2f), %zu rays answered "
                   "differently; %.2fx Embree\n",
                   m.scene.c_str(), m.set->kind.c_str(), options.candidate_options.c_str(),
                   options.candidate_bvh_text.c_str(), median(gain),
                   row["candidate_over_swell_min"].get<double>(),
                   row["candidate_over_swell_max"].get<double>(), m.candidate_mismatches,
                   median(over_embree));
    }
    if (!m.sorted_s.empty()) {
      std::vector<double> gain, sorted_rate;
      for (int r = 0; r < options.rounds; ++r) {
        sorted_rate.push_back(n / m.sorted_s[r]);
        gain.push_back(m.swell_s[r] / m.sorted_s[r]);
      }
      row["swell_sorted_rays_per_s"] = median(sorted_rate);
      row["sorted_over_unsorted"] = median(gain);
      row["sorted_over_unsorted_min"] = *std::min_element(gain.begin(), gain.end());
      row["sorted_over_unsorted_max"] = *std::max_element(gain.begin(), gain.end());
      row["sort_share"] = median(m.sort_share);
      std::vector<double> gather_gain;
      for (int r = 0; r < options.rounds; ++r) gather_gain.push_back(m.swell_s[r] / m.gather_s[r]);
      row["sorted_gathered_over_unsorted"] = median(gather_gain);
      std::fprintf(stderr,
                   "traversal_bench: %s %s sorted and gathered on the device, sort included: "
                   "%.2fx (%.2f-%.2f)\n",
                   m.scene.c_str(), m.set->kind.c_str(), median(gather_gain),
                   *std::min_element(gather_gain.begin(), gather_gain.end()),
                   *std::max_element(gather_gain.begin(), gather_gain.end()));
      std::fprintf(stderr,
                   "traversal_bench: %s %s sorted by ray key on the device, sort included: "
                   "%.2fx (%.2f-%.2f), the sort %.0f%% of the time\n",
                   m.scene.c_str(), m.set->kind.c_str(), median(gain),
                   row["sorted_over_unsorted_min"].get<double>(),
                   row["sorted_over_unsorted_max"].get<double>(), 100 * median(m.sort_share));
    }
    // Every device of --devices against the same Embree runs (index 0: the fields above).
    nlohmann::json impls = nlohmann::json::array();
    bool bad_other = false;
    for (size_t d = 0; d < devices.size(); ++d) {
      const std::vector<double>& secs = d == 0 ? m.swell_s : m.other_s[d - 1];
      std::vector<double> rate, r1;
      for (int r = 0; r < options.rounds; ++r) {
        rate.push_back(n / secs[r]);
        r1.push_back(m.embree_s[r] / secs[r]);
      }
      const size_t mism = d == 0 ? m.mismatches : m.other_mismatches[d - 1];
      bad_other = bad_other || mism > options.max_mismatch_fraction * n;
      impls.push_back({{"device", devices[d]->info.name},
                       {"platform", devices[d]->info.platform_name},
                       {"swell_rays_per_s", median(rate)},
                       {"ratio", median(r1)},
                       {"ratio_min", *std::min_element(r1.begin(), r1.end())},
                       {"ratio_max", *std::max_element(r1.begin(), r1.end())},
                       {"ratio_rounds", r1},
                       {"meets_target", median(r1) >= target(m.set->kind)},
                       {"mismatches", mism}});
      if (d > 0) {
        std::fprintf(stderr,
                     "traversal_bench: %s %s on %s: %.3f M rays/s, %.2fx Embree (%.2f-%.2f)\n",
                     m.scene.c_str(), m.set->kind.c_str(), devices[d]->info.platform_name.c_str(),
                     median(rate) / 1e6, median(r1), *std::min_element(r1.begin(), r1.end()),
                     *std::max_element(r1.begin(), r1.end()));
      }
    }
    row["implementations"] = impls;
    const bool bad = bad_other || m.mismatches > options.max_mismatch_fraction * n ||
                     m.mismatches_cycles > options.max_mismatch_fraction * n ||
                     m.mismatches8 > options.max_mismatch_fraction * n;
    failed = failed || bad;
    std::printf(
        "%-13s %-8s %8zu %10.3f %10.3f %6.2f  (%.2f-%.2f) %9.3f %7.2f %9.3f %7.2f %5zu/%zu%s\n",
        m.scene.c_str(), m.set->kind.c_str(), m.set->size(), median(swell_rate) / 1e6,
        median(embree_rate) / 1e6, median(ratio), row["ratio_min"].get<double>(),
        row["ratio_max"].get<double>(), median(cycles_rate) / 1e6, median(ratio_cycles),
        median(embree8_rate) / 1e6, median(ratio8), m.mismatches, m.mismatches_cycles,
        bad ? " TOO MANY" : "");
    rows.push_back(row);
  }
  report["sets"] = rows;
  if (!options.json_path.empty()) {
    std::filesystem::path p(options.json_path);
    if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << report.dump(2) << "\n";
  }
  if (failed) {
    std::fprintf(
        stderr, "traversal_bench: swell and Embree disagree on more than %g of the rays of a set\n",
        options.max_mismatch_fraction);
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace swell

int main(int argc, char** argv) {
  try {
    return swell::run(swell::parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "traversal_bench: %s\n", e.what());
    return 1;
  }
}
