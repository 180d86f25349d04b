// Microbenchmarks (Google Benchmark) of the parts issue 5 sets targets for, each isolated from
// the rest of the pipeline:
//   - the `intersect` and `shadow` kernels on fixed ray sets of the bunny in the Cornell box:
//     primary rays, and incoherent diffuse bounce rays (cosine-distributed around the normal at
//     the primary hits), timed by OpenCL profiling events (kernel execution only);
//   - the BVH build, for the bunny and for a generated 1M-triangle mesh.
// Rates are reported as counters (rays/s, triangles/s). Run through scripts/bench.sh, which adds
// the results to out/bench/bench.json; or directly:
//   build/tests/benchmarks/kernel_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "bvh/bvh_builder.h"
#include "bvh/ray_queries.h"
#include "cl/program.h"
#include "render/kernel_args.h"
#include "scene/obj_loader.h"
#include "scene/scene_file.h"
#include "support/test_support.h"

namespace swell {
namespace {

struct RaySet {
  std::vector<cl_float4> origin, direction;
};

// The benchmark scene and its ray sets, built once.
struct Fixture {
  DeviceContext device;
  Scene scene;
  Bvh bvh;
  cl::Program program;
  cl::Buffer nodes, blocks;
  RaySet primary, bounce, shadow;
  size_t local_size;

  explicit Fixture(size_t n_rays)
      : device(select_device(std::getenv("SWELL_BENCH_DEVICE") ? std::getenv("SWELL_BENCH_DEVICE")
                                                               : "")) {
    Warnings w;
    SceneFile f =
        read_scene_file(std::filesystem::path(SWELL_SOURCE_DIR) / "scenes/bench/bunny-in-box.json");
    scene = load_scene(f, w);
    BvhBuildOptions options;
    // Experiments with the SAH constants (not used by the renderer unless adopted there).
    if (const char* c = std::getenv("SWELL_BENCH_BLOCK_COST")) options.block_cost = std::stof(c);
    if (const char* c = std::getenv("SWELL_BENCH_BINS")) options.bins = std::stoi(c);
    bvh = build_bvh(scene.triangles, options);
    std::fprintf(stderr, "BVH: %zu nodes, %zu blocks, depth %d, SAH %.2f\n", bvh.nodes.size(),
                 bvh.blocks.size(), bvh.stats.depth, bvh.stats.sah_cost);
    program = build_program(device, embedded_kernel_files(), "swell.cl", default_build_options());
    nodes = cl::Buffer(device.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                       bvh.nodes.size() * sizeof(BvhNode), bvh.nodes.data());
    blocks = cl::Buffer(device.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                        bvh.blocks.size() * sizeof(TriangleBlock), bvh.blocks.data());
    local_size = device.info.is_cpu ? 64 : 128;
    make_rays(*f.camera, n_rays);
  }

  // Camera rays through a 1024 x (n / 1024) image; bounce rays leave the primary hits in
  // cosine-distributed directions; shadow rays go from those hits to random points on the light.
  void make_rays(const Camera& cam, size_t n) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    int width = 1024, height = static_cast<int>(n / 1024);
    glm::vec3 fwd = glm::normalize(cam.look_at - cam.position);
    glm::vec3 right = glm::normalize(glm::cross(fwd, cam.up)), up = glm::cross(right, fwd);
    float h = std::tan(glm::radians(cam.fov_degrees) / 2), wr = h * width / height;
    std::vector<const Triangle*> lights;
    for (const Triangle& t : scene.triangles) {
      if (scene.materials[t.material].is_emissive()) lights.push_back(&t);
    }
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        float sx = (2.0f * (x + u(rng)) / width - 1.0f) * wr,
              sy = (1.0f - 2.0f * (y + u(rng)) / height) * h;
        glm::vec3 d = glm::normalize(fwd + sx * right + sy * up);
        primary.origin.push_back({{cam.position.x, cam.position.y, cam.position.z, 0}});
        primary.direction.push_back({{d.x, d.y, d.z, 0}});
        HostHit hit = closest_hit_bvh(bvh, cam.position, d, INFINITY);
        if (hit.prim < 0) continue;
        const Triangle& t = scene.triangles[hit.prim];
        glm::vec3 n = glm::normalize(glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]));
        if (glm::dot(n, d) > 0) n = -n;
        glm::vec3 p = cam.position + hit.t * d + 1e-4f * n;
        // Cosine-weighted direction (Malley) in a frame around n.
        float r = std::sqrt(u(rng)), phi = 2.0f * 3.14159265f * u(rng);
        glm::vec3 a = std::fabs(n.x) > 0.5f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
        glm::vec3 tu = glm::normalize(glm::cross(a, n)), tv = glm::cross(n, tu);
        glm::vec3 b = r * std::cos(phi) * tu + r * std::sin(phi) * tv +
                      std::sqrt(std::max(0.0f, 1 - r * r)) * n;
        bounce.origin.push_back({{p.x, p.y, p.z, 0}});
        bounce.direction.push_back({{b.x, b.y, b.z, 0}});
        const Triangle& l = *lights[static_cast<size_t>(u(rng) * lights.size()) % lights.size()];
        float s = std::sqrt(u(rng)), v = u(rng);
        glm::vec3 q =
            (1 - s) * l.v[0] + s * (1 - v) * l.v[1] + s * v * l.v[2] - glm::vec3(0, 1e-4f, 0);
        glm::vec3 to = q - p;  // reaches the light at t = 1
        shadow.origin.push_back({{p.x, p.y, p.z, 0}});
        shadow.direction.push_back({{to.x, to.y, to.z, 0}});
      }
    }
  }
};

Fixture& fixture() {
  // 1024 x 768 primary rays, as in the measurements of shared/notes (SWELL_BENCH_RAYS overrides,
  // e.g. for a run under cachegrind).
  static Fixture f(std::getenv("SWELL_BENCH_RAYS") ? std::stoul(std::getenv("SWELL_BENCH_RAYS"))
                                                   : 786432);
  return f;
}

// Times `kernel` over the ray set (kernel execution only, from profiling events).
void run_rays(benchmark::State& state, const char* kernel_name, const RaySet& rays) {
  Fixture& f = fixture();
  const size_t n = rays.origin.size();
  auto upload = [&](const void* data, size_t bytes) {
    return cl::Buffer(f.device.context, CL_MEM_READ_WRITE | CL_MEM_COPY_HOST_PTR, bytes,
                      const_cast<void*>(data));
  };
  std::vector<cl_uint> identity(n);
  for (size_t i = 0; i < n; ++i) identity[i] = static_cast<cl_uint>(i);
  std::vector<cl_float4> ones(n, cl_float4{{1, 1, 1, 0}});
  cl::Buffer queue = upload(identity.data(), n * 4);
  cl::Buffer origin = upload(rays.origin.data(), n * 16),
             direction = upload(rays.direction.data(), n * 16);
  cl::Buffer out(f.device.context, CL_MEM_READ_WRITE, n * 16);
  cl::Buffer contribution = upload(ones.data(), n * 16);
  cl::Kernel k(f.program, kernel_name);
  const cl_uint count = static_cast<cl_uint>(n);
  if (std::string(kernel_name) == "intersect") {
    IntersectArgs{.nodes = f.nodes,
                  .blocks = f.blocks,
                  .queue = queue,
                  .count = count,
                  .ray_origin = origin,
                  .ray_direction = direction,
                  .hits = out}
        .set(k);
  } else {
    ShadowArgs{.nodes = f.nodes,
               .blocks = f.blocks,
               .entries = queue,
               .count = count,
               .shadow_origin = origin,
               .shadow_direction = direction,
               .shadow_contribution = contribution,
               .radiance = out}
        .set(k);
  }
  size_t global = (n + f.local_size - 1) / f.local_size * f.local_size;
  f.device.queue.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(global),
                                      cl::NDRange(f.local_size));
  f.device.queue.finish();  // warm-up: compiles the work-group function
  for (auto _ : state) {
    cl::Event e;
    f.device.queue.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(global),
                                        cl::NDRange(f.local_size), nullptr, &e);
    e.wait();
    double s = (e.getProfilingInfo<CL_PROFILING_COMMAND_END>() -
                e.getProfilingInfo<CL_PROFILING_COMMAND_START>()) *
               1e-9;
    state.SetIterationTime(s);
  }
  state.counters["rays_per_s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["rays"] = static_cast<double>(n);
}

void BM_IntersectPrimary(benchmark::State& s) {
  run_rays(s, "intersect", fixture().primary);
}
void BM_IntersectBounce(benchmark::State& s) {
  run_rays(s, "intersect", fixture().bounce);
}
void BM_ShadowBounce(benchmark::State& s) {
  run_rays(s, "shadow", fixture().shadow);
}

std::vector<Triangle> generated_mesh(size_t target) {
  // A wavy sphere, (n x n/2) quads: a connected mesh like a scan, at any size.
  size_t n = static_cast<size_t>(std::sqrt(static_cast<double>(target)));
  std::vector<Triangle> tris;
  auto p = [&](size_t i, size_t j) {
    float th = 3.14159265f * j / (n / 2), ph = 2 * 3.14159265f * i / n;
    float r = 1.0f + 0.05f * std::sin(17 * th) * std::cos(13 * ph);
    return glm::vec3(r * std::sin(th) * std::cos(ph), r * std::cos(th),
                     r * std::sin(th) * std::sin(ph));
  };
  for (size_t j = 0; j < n / 2; ++j) {
    for (size_t i = 0; i < n; ++i) {
      glm::vec3 a = p(i, j), b = p(i + 1, j), c = p(i + 1, j + 1), d = p(i, j + 1);
      tris.push_back(Triangle{{a, b, c}, 0});
      tris.push_back(Triangle{{a, c, d}, 0});
    }
  }
  return tris;
}

void run_build(benchmark::State& state, const std::vector<Triangle>& tris) {
  for (auto _ : state) benchmark::DoNotOptimize(build_bvh(tris));
  state.counters["triangles_per_s"] = benchmark::Counter(
      static_cast<double>(tris.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["triangles"] = static_cast<double>(tris.size());
}

void BM_BuildBunny(benchmark::State& s) {
  Scene bunny;
  Warnings w;
  load_obj(test::shared_dir() / "scenes/stanford-bunny/stanford-bunny.obj", glm::mat4(1), bunny, w);
  run_build(s, bunny.triangles);
}

void BM_BuildGenerated1M(benchmark::State& s) {
  static std::vector<Triangle> mesh = generated_mesh(1000000);
  run_build(s, mesh);
}

}  // namespace
}  // namespace swell

BENCHMARK(swell::BM_IntersectPrimary)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(swell::BM_IntersectBounce)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(swell::BM_ShadowBounce)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(swell::BM_BuildBunny)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(swell::BM_BuildGenerated1M)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
