#include "render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>

#include "cl/program.h"
#include "core/error.h"

namespace swell {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

size_t ceil_div(size_t n, size_t d) {
  return (n + d - 1) / d;
}

size_t round_up(size_t n, size_t multiple) {
  return ceil_div(n, multiple) * multiple;
}

// One kernel of the pipeline: its name is its row in the throughput table, and its arguments are
// bound all at once, in the order of its .cl signature (bind), right before each launch. So a
// kernel's argument list is written in one place, and adding a kernel adds one Stage.
class Stage {
 public:
  Stage(const cl::Program& program, const char* name) : kernel(program, name), name(name) {}

  template <typename... Args>
  Stage& bind(const Args&... args) {
    cl_uint index = 0;
    (set(index, args), ...);
    return *this;
  }

  cl::Kernel kernel;
  const char* name;

 private:
  template <typename T>
  void set(cl_uint& index, const T& arg) {
    kernel.setArg(index++, arg);
  }
  // The scene's buffers, in the order of SWELL_SCENE_ARGS (kernels/scene_view.h).
  void set(cl_uint& index, const DeviceScene& s) {
    for (const cl::Buffer* b :
         {&s.triangles, &s.materials, &s.emitters, &s.normals, &s.uvs, &s.texels, &s.env_cdf}) {
      kernel.setArg(index++, *b);
    }
  }
};

// Launches stages with per-launch OpenCL profiling: events are kept until the batch has
// finished, then their START..END times are added to the kernel's row, so timing never adds a
// synchronisation.
class Launcher {
 public:
  Launcher(const cl::CommandQueue& queue, size_t local_size, RenderStats& stats)
      : queue_(queue), local_size_(local_size), stats_(stats) {}

  // Runs `stage` over `items` items, `per_work_item` of them per work-item, in work-items padded
  // up to the work-group size (kernels ignore the padding). During warm-up (items == 0 with
  // warm_up) it runs the kernel over one empty work-group and the full wavefront instead, untimed:
  // PoCL compiles a separate work-group function for small and for large grids, so both are built
  // during setup rather than inside the timed loop.
  void launch(const Stage& stage, uint64_t items, size_t per_work_item = 1) {
    if (warm_up_wavefront_ > 0) {
      queue_.enqueueNDRangeKernel(stage.kernel, cl::NullRange, cl::NDRange(local_size_),
                                  cl::NDRange(local_size_));
      queue_.enqueueNDRangeKernel(stage.kernel, cl::NullRange,
                                  cl::NDRange(global_size(warm_up_wavefront_, per_work_item)),
                                  cl::NDRange(local_size_));
      return;
    }
    if (items == 0) return;
    cl::Event event;
    queue_.enqueueNDRangeKernel(stage.kernel, cl::NullRange,
                                cl::NDRange(global_size(static_cast<size_t>(items), per_work_item)),
                                cl::NDRange(local_size_), nullptr, &event);
    size_t row = row_of(stage.name);
    pending_.push_back({row, event});
    KernelStats& k = stats_.kernels[row];
    ++k.launches;
    k.items += items;
  }

  // While > 0, launches are warm-up launches over this wavefront size.
  void set_warm_up(size_t wavefront) { warm_up_wavefront_ = wavefront; }
  bool warming_up() const { return warm_up_wavefront_ > 0; }

  // Call after the queue has finished.
  void collect() {
    for (Pending& p : pending_) {
      cl_ulong start = p.event.getProfilingInfo<CL_PROFILING_COMMAND_START>();
      cl_ulong end = p.event.getProfilingInfo<CL_PROFILING_COMMAND_END>();
      stats_.kernels[p.row].ms += static_cast<double>(end - start) * 1e-6;
    }
    pending_.clear();
  }

  size_t row_of(const std::string& name) {
    for (size_t i = 0; i < stats_.kernels.size(); ++i) {
      if (stats_.kernels[i].name == name) return i;
    }
    stats_.kernel(name);
    return stats_.kernels.size() - 1;
  }

 private:
  // Work-items for `items` items, `per_work_item` each, padded up to whole work-groups.
  size_t global_size(size_t items, size_t per_work_item) const {
    return round_up(ceil_div(items, per_work_item), local_size_);
  }

  struct Pending {
    size_t row;
    cl::Event event;
  };
  const cl::CommandQueue& queue_;
  size_t local_size_;
  RenderStats& stats_;
  std::vector<Pending> pending_;
  size_t warm_up_wavefront_ = 0;
};

// Paths per work-item of the shade kernels (kernels/lanes.h): on a CPU, 8 lanes of one AVX
// register shade 8 paths at once; a GPU shades one path per work-item.
int default_shade_lanes(const DeviceContext& device) {
  return device.info.is_cpu ? 8 : 1;
}

// The value of `-Dname=value` in `options`, if it is there. The host sizes launches by
// SWELL_SHADE_LANES, so any other spelling of it (`-D name`, no value) is refused rather than
// letting the kernel and the host disagree.
std::optional<int> defined_value(const std::string& options, const std::string& name) {
  size_t at = options.find("-D" + name + "=");
  if (at == std::string::npos) {
    if (options.find(name) != std::string::npos) {
      throw Error("--cl-options: write " + name + " as -D" + name + "=<value>");
    }
    return std::nullopt;
  }
  const char* value = options.c_str() + at + name.size() + 3;
  char* end = nullptr;
  long v = std::strtol(value, &end, 10);
  if (end == value || (*end != '\0' && *end != ' ')) {
    throw Error("--cl-options: " + name + " needs an integer value");
  }
  return static_cast<int>(v);
}

// The program's build options for this device, then `extra` (which may choose either macro
// itself, as the tests of the GPU variants do):
// - SWELL_SHADE_LANES, the paths per work-item of the shade kernels: `shade_lanes`, which the host
//   launches by (defined_value of `extra`, else default_shade_lanes);
// - SWELL_GROUP_APPEND_SERIAL: on a CPU, the queue appends add up each work-group's pushes in a
//   loop rather than with local atomics (kernels/queue_append.h).
std::string build_options_for(const DeviceContext& device, const std::string& extra,
                              int shade_lanes) {
  std::string options = default_build_options();
  if (extra.find("SWELL_GROUP_APPEND_SERIAL") == std::string::npos) {
    options +=
        device.info.is_cpu ? " -DSWELL_GROUP_APPEND_SERIAL=1" : " -DSWELL_GROUP_APPEND_SERIAL=0";
  }
  if (extra.find("SWELL_SHADE_LANES") == std::string::npos) {
    options += " -DSWELL_SHADE_LANES=" + std::to_string(shade_lanes);
  }
  return extra.empty() ? options : options + " " + extra;
}

bool is_allocation_error(cl_int code) {
  return code == CL_MEM_OBJECT_ALLOCATION_FAILURE || code == CL_OUT_OF_RESOURCES ||
         code == CL_OUT_OF_HOST_MEMORY || code == CL_INVALID_BUFFER_SIZE;
}

// Queue sizes the device counts per bounce of the wavefront, in queue_counts: the paths that go on
// to the next bounce and the shadow rays (the shade kernels push), then one queue per material
// kind (intersect_sorted pushes). queue_counts is a ring of kCountRing bounces' counts, zeroed as
// a whole each time it wraps (the host has read the older ones by then).
constexpr int kNextCount = 0, kShadowCount = 1, kKindCount = 2;
constexpr int kCountsPerBounce = kKindCount + SWELL_NUM_KINDS;
constexpr int kCountRing = 64;

// The path state, structure of arrays: one slot per path in flight. Megakernel paths keep only
// their radiance. Wavefront paths keep their ray and throughput in two sets of arrays, this
// bounce's and the next's (shade.cl writes them packed), with the path's sample entry in the
// batch and its bounce in the w of the ray's origin and direction; a hit, a place in a
// material-kind queue, and a pending shadow ray. What stays with a sample, its radiance and its
// sampler key (pixel, sample index), has one entry per sample of a batch: samples_per_slot per
// slot in the wavefront (RenderSettings::samples_per_slot).
struct PathBuffers {
  struct State {
    cl::Buffer origin, direction, throughput;
  };
  cl::Buffer radiance, path_keys, hits, identity, kind_queues[SWELL_NUM_KINDS], shadow_origin,
      shadow_direction, shadow_contribution, shadow_entry, queue_counts;
  State state[2];

  // Each per-slot buffer with the bytes it holds per slot: the one list both the allocation and
  // the memory budget read. Kind queues only when the scene has a material that is not diffuse.
  std::vector<std::pair<cl::Buffer*, size_t>> per_slot(bool wavefront, bool sorted,
                                                       size_t samples_per_slot) {
    const size_t f4 = 4 * sizeof(cl_float), u = sizeof(cl_uint);
    const size_t entries = wavefront ? samples_per_slot : 1;
    std::vector<std::pair<cl::Buffer*, size_t>> all = {{&radiance, f4 * entries}};
    if (wavefront) {
      all.push_back({&path_keys, 2 * u * entries});  // (pixel, sample): uint2
      for (State& s : state) {
        all.insert(all.end(), {{&s.origin, f4}, {&s.direction, f4}, {&s.throughput, f4}});
      }
      all.insert(all.end(), {{&hits, f4},
                             {&shadow_origin, f4},
                             {&shadow_direction, f4},
                             {&shadow_contribution, f4},
                             {&shadow_entry, u}});
      if (sorted) {
        for (cl::Buffer& q : kind_queues) all.push_back({&q, u});
      } else {
        all.push_back({&identity, u});  // intersect's and shade_diffuse's queue
      }
    }
    return all;
  }

  PathBuffers() = default;
  PathBuffers(const cl::Context& context, const cl::CommandQueue& queue, size_t paths,
              bool wavefront, bool sorted, size_t samples_per_slot) {
    if (wavefront) {
      queue_counts =
          cl::Buffer(context, CL_MEM_READ_WRITE, kCountsPerBounce * kCountRing * sizeof(cl_uint));
    }
    for (auto& [buffer, element] : per_slot(wavefront, sorted, samples_per_slot)) {
      *buffer = cl::Buffer(context, CL_MEM_READ_WRITE, paths * element);
      // Touch it, so a device that allocates lazily fails here rather than mid-render.
      queue.enqueueFillBuffer(*buffer, cl_uint(0), 0, paths * element);
    }
    if (wavefront && !sorted) {  // the queue of `intersect` over the packed state: 0, 1, 2, ...
      std::vector<cl_uint> entries(paths);
      for (size_t i = 0; i < paths; ++i) entries[i] = static_cast<cl_uint>(i);
      queue.enqueueWriteBuffer(identity, CL_TRUE, 0, paths * sizeof(cl_uint), entries.data());
    }
    queue.finish();
  }
};

// The wavefront's tail is finished by finish_paths at this many paths or fewer: 1/8 of the
// wavefront (at least 4 work-groups). Measured on the Sphere box, 256x256, 64 spp, alternating
// runs: 2.50-2.68 M paths/s at 1/8, 2.45-2.48 at 1/32, 2.35-2.44 at 1/128; flat on the studio
// scene from 1/2 to 1/32. Below it a bounce costs more in launches and synchronisations than
// the megakernel-style loop loses by shading one path at a time.
cl_uint finish_threshold(size_t paths, size_t local_size) {
  return static_cast<cl_uint>(std::max(paths / 8, 4 * local_size));
}

// The batch's radiance entries per path slot: its largest buffer, which must fit one allocation.
size_t radiance_entries_per_slot(const RenderSettings& s) {
  return s.integrator == Integrator::wavefront ? static_cast<size_t>(s.samples_per_slot) : 1;
}

size_t bytes_per_path_slot(const RenderSettings& s, bool sorted) {
  size_t bytes = 0;
  for (const auto& field : PathBuffers().per_slot(s.integrator == Integrator::wavefront, sorted,
                                                  radiance_entries_per_slot(s))) {
    bytes += field.second;
  }
  return bytes;
}

}  // namespace

FrameConstants make_frame_constants(const RenderSettings& s, const Camera& camera,
                                    const SceneConstants& scene) {
  FrameConstants fc{};
  glm::vec3 forward = glm::normalize(camera.look_at - camera.position);
  glm::vec3 right = glm::normalize(glm::cross(forward, camera.up));
  glm::vec3 up = glm::cross(right, forward);
  float half_height = std::tan(glm::radians(camera.fov_degrees) * 0.5f);
  float half_width = half_height * static_cast<float>(s.width) / static_cast<float>(s.height);
  glm::vec3 horizontal = 2.0f * half_width * right;
  glm::vec3 vertical = 2.0f * half_height * up;
  glm::vec3 top_left = forward - 0.5f * horizontal + 0.5f * vertical;
  for (int a = 0; a < 3; ++a) {
    fc.camera_origin[a] = camera.position[a];
    fc.camera_top_left[a] = top_left[a];
    fc.camera_horizontal[a] = horizontal[a];
    fc.camera_vertical[a] = vertical[a];
  }
  fc.width = s.width;
  fc.height = s.height;
  fc.max_bounces = s.max_bounces;
  fc.sampling = static_cast<int>(s.sampling);
  fc.lights = static_cast<int>(s.lights);
  fc.num_emitters = scene.num_emitters;
  fc.env_kind = scene.env_kind;
  fc.env_width = scene.env_width;
  fc.env_height = scene.env_height;
  fc.env_offset = scene.env_offset;
  for (int a = 0; a < 3; ++a) fc.env_radiance[a] = scene.env_radiance[a];
  fc.env_select = scene.env_select;
  fc.env_shadow_length = scene.env_shadow_length;
  fc.env_sampling = static_cast<int>(s.environment_sampling);
  fc.emitter_sampling = static_cast<int>(s.emitter_sampling);
  fc.roulette_rule = static_cast<int>(s.roulette);
  fc.has_textures = scene.has_textures ? 1 : 0;
  fc.roulette_start = s.roulette_start;
  fc.two_sided_lights = s.two_sided_lights ? 1 : 0;
  fc.seed = s.seed;
  fc.sampler = static_cast<int>(s.sampler);
  fc.log2_spp = log2_spp_ceil(s.spp);
  fc.has_emission = scene.emission.empty() ? 0 : 1;
  for (int a = 0; a < 3; ++a) {
    fc.emission_lo[a] = fc.has_emission ? scene.emission.lo[a] : 0.0f;
    fc.emission_hi[a] = fc.has_emission ? scene.emission.hi[a] : 0.0f;
  }
  return fc;
}

struct Renderer::Impl {
  Impl(const DeviceContext& device, const Scene& scene, const Bvh& bvh,
       const std::string& extra_options)
      : scene(device, scene, bvh),
        shade_lanes(defined_value(extra_options, "SWELL_SHADE_LANES")
                        .value_or(default_shade_lanes(device))),
        program(build_program(device, embedded_kernel_files(), "swell.cl",
                              build_options_for(device, extra_options, shade_lanes))),
        raygen(program, "raygen"),
        intersect(program, "intersect"),
        intersect_sorted(program, "intersect_sorted"),
        shade_diffuse(program, "shade_diffuse"),
        shade_glossy(program, "shade_glossy"),
        shade_glass(program, "shade_glass"),
        shade_escaped(program, "shade_escaped"),
        shadow(program, "shadow"),
        accumulate(program, "accumulate"),
        megakernel(program, "megakernel"),
        finish_paths(program, "finish_paths") {}

  DeviceScene scene;
  int shade_lanes;  // SWELL_SHADE_LANES: each shade work-item shades this many paths
  cl::Program program;
  Stage raygen, intersect, intersect_sorted, shade_diffuse, shade_glossy, shade_glass,
      shade_escaped, shadow, accumulate, megakernel, finish_paths;

  // The shading stage of each material kind, SWELL_KIND_* order (the escaped kind's takes other
  // arguments: Batch::wavefront launches it itself).
  Stage* shade_kind(int kind) {
    Stage* stages[SWELL_KIND_ESCAPED] = {&shade_diffuse, &shade_glossy, &shade_glass};
    return stages[kind];
  }

  // The largest work-group size every kernel accepts on this device.
  size_t max_local_size(const cl::Device& device) const {
    size_t m = device.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
    for (const Stage* k :
         {&raygen, &intersect, &intersect_sorted, &shade_diffuse, &shade_glossy, &shade_glass,
          &shade_escaped, &shadow, &accumulate, &megakernel, &finish_paths}) {
      m = std::min(m, k->kernel.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(device));
    }
    return m;
  }
};

namespace {

// Everything one batch of paths needs, for either integrator: the device buffers of the render,
// and the kernels with the arguments that do not change during it.
struct Batch {
  Renderer::Impl& k;
  const cl::CommandQueue& queue;
  Launcher& launcher;
  const cl::Buffer& constants;
  PathBuffers& pb;
  cl::Buffer &film_sum, &film_count, &counters;
  size_t local_size;
  uint64_t num_pixels;
  cl_uint path_slots;  // the wavefront: paths in flight
  // The scene has materials that are not diffuse (or an environment): intersect_sorted, not
  // intersect, runs every bounce.
  bool sorted;
  // From the second bounce on, a queue of at most this many paths is finished by finish_paths.
  cl_uint finish_below;
  std::vector<cl_uint> counts = std::vector<cl_uint>(kCountsPerBounce);
  uint64_t finish_rays = 0;  // traced by finish_paths, summed over the batches
  // RenderControl::on_traced_rays, or null.
  const std::function<void(const TracedRays&)>* record = nullptr;

  // One uint per queue per work-item: the queue appends' scratch (kernels/queue_append.h).
  cl::LocalSpaceArg group_scratch() const {
    return cl::Local(local_size * SWELL_MAX_QUEUES * sizeof(cl_uint));
  }

  // Where the counts of a bounce of the batch (`iteration`) are in queue_counts.
  static cl_int counts_at(int iteration, int first) {
    return static_cast<cl_int>(kCountsPerBounce * (iteration % kCountRing) + first);
  }

  // Shades the `count` paths listed in `queue` (entries of this bounce's state, `from`) with one
  // shading stage, writing the paths that continue to the next bounce's state (`to`) and their
  // shadow rays to the shadow arrays. Each work-item shades k.shade_lanes paths.
  void shade(Stage& stage, int iteration, const cl::Buffer& queue_in, cl_uint count,
             const PathBuffers::State& from, const PathBuffers::State& to) {
    const DeviceScene& sc = k.scene;
    stage.bind(constants, sc, queue_in, count, pb.hits, from.origin, from.direction,
               from.throughput, to.origin, to.direction, to.throughput, pb.path_keys, pb.radiance,
               pb.shadow_origin, pb.shadow_direction, pb.shadow_contribution, pb.shadow_entry,
               pb.queue_counts, counts_at(iteration, kNextCount), group_scratch());
    launcher.launch(stage, count, static_cast<size_t>(k.shade_lanes));
  }

  // Reads `n` of this bounce's queue sizes, from `first`: a synchronisation.
  void read_counts(int iteration, int first, int n) {
    queue.enqueueReadBuffer(pb.queue_counts, CL_TRUE, counts_at(iteration, first) * sizeof(cl_uint),
                            n * sizeof(cl_uint), &counts[first]);
  }

  // raygen: camera paths for the batch's entries [entry, entry + n), into the state `to` from
  // its entry `at`.
  void start_paths(cl_ulong first, cl_uint entry, cl_uint n, const PathBuffers::State& to,
                   cl_uint at) {
    // Each raygen work-item makes k.shade_lanes camera rays, as shade does (kernels/raygen.cl).
    launcher.launch(k.raygen.bind(constants, first, entry, n, to.origin, to.direction,
                                  to.throughput, pb.path_keys, pb.radiance, at),
                    n, static_cast<size_t>(k.shade_lanes));
  }

  // Hands the first `count` rays of `origin` and `direction` to the record hook
  // (RenderControl::on_traced_rays).
  void record_rays(TracedRays::Kind kind, int bounce, cl_uint count, const cl::Buffer& origin,
                   const cl::Buffer& direction) {
    if (record == nullptr || !*record || launcher.warming_up() || count == 0) return;
    const size_t f4 = sizeof(cl_float4);
    TracedRays rays;
    rays.kind = kind;
    rays.bounce = bounce;
    rays.tmax = kind == TracedRays::Kind::closest ? INFINITY : 1.0f;
    rays.origin.resize(count);
    rays.direction.resize(count);
    queue.enqueueReadBuffer(origin, CL_TRUE, 0, count * f4, rays.origin.data());
    queue.enqueueReadBuffer(direction, CL_TRUE, 0, count * f4, rays.direction.data());
    // A path's ray carries its sample entry in the origin's w, which means nothing outside the
    // render, and its bounce in the direction's w, which the recorded set keeps (the
    // primary-ray packets candidate picks camera rays, bounce 0, by it: bvh_packet.h); a
    // shadow ray's direction carries ShadowRay::far_first, which the set keeps too.
    for (cl_float4& o : rays.origin) o.s[3] = 0.0f;
    (*record)(rays);
  }

  // The wavefront over the batch's `n` samples from global sample index `first`, in path_slots
  // paths at a time: raygen fills the state, then per bounce { intersect or intersect_sorted ->
  // shade_* -> shadow -> raygen after the paths that go on, while the batch has samples left ->
  // swap the two states }, and finish_paths runs the last few paths to their end.
  void wavefront(cl_ulong first, cl_uint n) {
    const bool warm_up = launcher.warming_up();
    const DeviceScene& sc = k.scene;
    cl_uint started = std::min<cl_uint>(n, path_slots);
    start_paths(first, 0, started, pb.state[0], 0);
    auto clear_counts = [&] {
      queue.enqueueFillBuffer(pb.queue_counts, cl_uint(0), 0,
                              kCountsPerBounce * kCountRing * sizeof(cl_uint));
    };
    clear_counts();
    cl_uint count = started;
    int current = 0;
    // A path ends after at most max_bounces + 2 bounces, so this ends once the batch's samples
    // have all been started.
    for (int it = 0; count > 0 || warm_up; ++it) {
      if (it > 0 && it % kCountRing == 0) clear_counts();
      const PathBuffers::State& now = pb.state[current];
      const PathBuffers::State& next = pb.state[1 - current];
      // The tail: once every sample of the batch is started, the last few paths run to their end
      // in one launch (megakernel.cl).
      if ((it > 0 && started == n && count <= finish_below) || warm_up) {
        launcher.launch(
            k.finish_paths.bind(constants, sc.nodes, sc.blocks, sc, count, now.origin,
                                now.direction, now.throughput, pb.path_keys, pb.radiance, counters),
            count);
        if (!warm_up) break;
      }
      record_rays(TracedRays::Kind::closest, it, count, now.origin, now.direction);
      if (!sorted) {
        launcher.launch(k.intersect.bind(sc.nodes, sc.blocks, pb.identity, count, now.origin,
                                         now.direction, pb.hits),
                        count);
        shade(k.shade_diffuse, it, pb.identity, count, now, next);
      } else {
        launcher.launch(
            k.intersect_sorted.bind(constants, sc.nodes, sc.blocks, sc.triangles, sc.materials,
                                    count, now.origin, now.direction, pb.hits, pb.kind_queues[0],
                                    pb.kind_queues[1], pb.kind_queues[2], pb.kind_queues[3],
                                    pb.queue_counts, counts_at(it, kKindCount), pb.radiance,
                                    group_scratch()),
            count);
        // The kind queues' sizes decide the shading launches.
        read_counts(it, kKindCount, SWELL_NUM_KINDS);
        for (int kind = 0; kind < SWELL_KIND_ESCAPED; ++kind) {
          shade(*k.shade_kind(kind), it, pb.kind_queues[kind], counts[kKindCount + kind], now,
                next);
        }
        if (sc.constants.env_kind != SWELL_ENV_NONE) {
          const cl_uint escaped = counts[kKindCount + SWELL_KIND_ESCAPED];
          launcher.launch(
              k.shade_escaped.bind(constants, sc, pb.kind_queues[SWELL_KIND_ESCAPED], escaped,
                                   now.origin, now.direction, now.throughput, pb.radiance),
              escaped);
        }
      }
      // The next bounce's and the shadow rays' counts decide the next launches.
      read_counts(it, kNextCount, 2);
      cl_uint shadows = counts[kShadowCount];
      if (shadows > 0 || warm_up) {
        record_rays(TracedRays::Kind::shadow, it, shadows, pb.shadow_origin, pb.shadow_direction);
        launcher.launch(
            k.shadow.bind(sc.nodes, sc.blocks, pb.shadow_entry, shadows, pb.shadow_origin,
                          pb.shadow_direction, pb.shadow_contribution, pb.radiance),
            shadows);
      }
      if (warm_up) break;
      count = counts[kNextCount];
      // Path regeneration: new camera paths after the ones that go on, up to a full wavefront.
      const cl_uint refill = std::min(path_slots - count, n - started);
      if (refill > 0) {
        start_paths(first, started, refill, next, count);
        started += refill;
        count += refill;
      }
      current = 1 - current;
    }
  }

  void megakernel(cl_ulong first, cl_uint n) {
    const DeviceScene& sc = k.scene;
    launcher.launch(k.megakernel.bind(constants, sc.nodes, sc.blocks, sc, first, n, pb.radiance),
                    n);
  }

  // One batch: `n` paths from global sample index `first`, into the film. During warm-up
  // (launcher.set_warm_up) every kernel runs once over empty work-groups instead.
  void run(bool use_wavefront, cl_ulong first, cl_uint n) {
    if (use_wavefront) {
      wavefront(first, n);
    } else {
      megakernel(first, n);
    }
    // One work-item per pixel the batch touches; the items reported are samples.
    uint64_t accumulate_items = std::min<uint64_t>(n, num_pixels);
    launcher.launch(k.accumulate.bind(first, n, static_cast<cl_uint>(num_pixels), pb.radiance,
                                      film_sum, film_count, counters),
                    accumulate_items);
    queue.finish();
    if (use_wavefront) {  // finish_paths' ray count, reset each batch so it cannot overflow
      const size_t at = SWELL_COUNTER_FINISH_RAYS * sizeof(cl_uint);
      cl_uint rays = 0;
      queue.enqueueReadBuffer(counters, CL_TRUE, at, sizeof rays, &rays);
      queue.enqueueFillBuffer(counters, cl_uint(0), at, sizeof rays);
      finish_rays += launcher.warming_up() ? 0 : rays;
    }
  }
};

// The paths in flight that fit the device memory budget (with a warning in `warnings` when
// fewer than asked); throws when not even the film and the scene fit.
size_t fit_wavefront(const DeviceContext& device, const RenderSettings& settings,
                     const RenderControl& control, const DeviceScene& scene, uint64_t film_bytes,
                     size_t bytes_per_path, size_t paths, std::vector<std::string>& warnings) {
  const uint64_t fixed_bytes = scene.bytes + film_bytes;
  const size_t f4 = 4 * sizeof(cl_float);
  const uint64_t num_pixels = static_cast<uint64_t>(settings.width) * settings.height;
  uint64_t budget = control.device_memory_limit > 0 ? control.device_memory_limit
                                                    : device.info.global_memory / 10 * 9;
  if (fixed_bytes >= budget || num_pixels * f4 > device.info.max_allocation) {
    auto mib = [](uint64_t bytes) { return std::to_string((bytes + (1 << 20) - 1) >> 20); };
    throw Error("a " + std::to_string(settings.width) + "x" + std::to_string(settings.height) +
                " image needs " + mib(fixed_bytes) + " MiB of device memory for the film (" +
                mib(film_bytes) + " MiB) and the scene (" + mib(scene.bytes) +
                " MiB, of which textures " + mib(scene.texture_bytes) + " MiB and environment " +
                mib(scene.environment_bytes) + " MiB), more than the " +
                std::to_string(budget >> 20) + " MiB allowed on '" + device.info.name +
                "'; render a smaller image, or use smaller textures or map");
  }
  uint64_t fit =
      std::min<uint64_t>((budget - fixed_bytes) / bytes_per_path,
                         device.info.max_allocation / (f4 * radiance_entries_per_slot(settings)));
  if (paths > fit) {
    size_t smaller = 1;
    while (smaller * 2 <= fit) smaller *= 2;
    warnings.push_back(
        "--paths " + std::to_string(paths) + " needs " +
        std::to_string((paths * bytes_per_path) >> 20) + " MiB of device memory, more than the " +
        std::to_string((budget - fixed_bytes) >> 20) + " MiB left on '" + device.info.name +
        "'; using " + std::to_string(smaller) + " paths in flight instead");
    paths = smaller;
  }
  return paths;
}

// The path buffers for `paths` slots; when the device refuses the allocation, halves the
// wavefront (with a warning) and tries again.
PathBuffers allocate_paths(const DeviceContext& device, size_t& paths, bool wavefront, bool sorted,
                           size_t samples_per_slot, size_t bytes_per_path,
                           std::vector<std::string>& warnings) {
  for (;;) {
    try {
      return PathBuffers(device.context, device.queue, paths, wavefront, sorted, samples_per_slot);
    } catch (const cl::Error& e) {
      if (!is_allocation_error(e.err()) || paths <= 1024) {
        throw Error("device '" + device.info.name + "' could not allocate " +
                    std::to_string((paths * bytes_per_path) >> 20) + " MiB for " +
                    std::to_string(paths) + " paths in flight (" + cl_error_name(e.err()) +
                    "); try a smaller --paths or image");
      }
      warnings.push_back("device '" + device.info.name + "' refused " + std::to_string(paths) +
                         " paths in flight (" + cl_error_name(e.err()) + "); using " +
                         std::to_string(paths / 2) + " instead");
      paths /= 2;
    }
  }
}

}  // namespace

// Everything one render keeps on its device between batches (and, in a split render, between
// chunks): the settings, the wavefront sized for this device, the film and the kernels' rows.
struct Renderer::Session::State {
  State(const DeviceContext& device, Renderer::Impl& k, double renderer_setup_s,
        const RenderSettings& settings, const Camera& camera, const RenderControl& control);

  // Zeroes the device film (a chunk starts from nothing).
  void clear_film() {
    queue.enqueueFillBuffer(film_sum, cl_float(0), 0, num_pixels * f4);
    queue.enqueueFillBuffer(film_count, cl_uint(0), 0, num_pixels * sizeof(cl_uint));
  }
  // The device film becomes `film` (a render resumed from a checkpoint).
  void upload_film(const Film& film) {
    queue.enqueueWriteBuffer(film_sum, CL_TRUE, 0, num_pixels * f4, film.sum.data());
    queue.enqueueWriteBuffer(film_count, CL_TRUE, 0, num_pixels * sizeof(cl_uint),
                             film.count.data());
  }
  void read_film(Film& film) {
    queue.enqueueReadBuffer(film_sum, CL_TRUE, 0, num_pixels * f4, film.sum.data());
    queue.enqueueReadBuffer(film_count, CL_TRUE, 0, num_pixels * sizeof(cl_uint),
                            film.count.data());
  }
  // The counters the device keeps over the whole render (NaN samples dropped) and the ray counts
  // of the launches, into stats.
  void read_counters() {
    std::vector<cl_uint> values(SWELL_NUM_COUNTERS);
    queue.enqueueReadBuffer(counters, CL_TRUE, 0, SWELL_NUM_COUNTERS * sizeof(cl_uint),
                            values.data());
    stats.nonfinite_samples = values[SWELL_COUNTER_NONFINITE];
    if (wavefront) {
      const Stage& closest = batch->sorted ? k.intersect_sorted : k.intersect;
      stats.closest_rays = stats.kernels[launcher->row_of(closest.name)].items;
      stats.shadow_rays = stats.kernels[launcher->row_of(k.shadow.name)].items;
      stats.finish_rays = batch->finish_rays;
    }
  }

  // The batch loop, the only one: batches of at most `batch_samples` samples over [first, end) in
  // global sample order, each added to the device film. After each batch `after_batch` (if any)
  // gets the samples done so far and returns whether to go on. Returns where it stopped.
  uint64_t run(uint64_t first, uint64_t end, const std::function<bool(uint64_t)>& after_batch) {
    uint64_t done = first;
    while (done < end) {
      const cl_uint n = static_cast<cl_uint>(std::min<uint64_t>(done + batch_samples, end) - done);
      batch->run(wavefront, done, n);
      // accumulate reports samples; its launch counted one work-item per pixel touched.
      stats.kernels[launcher->row_of(k.accumulate.name)].items +=
          n - std::min<uint64_t>(n, num_pixels);
      launcher->collect();
      done += n;
      if (after_batch && !after_batch(done)) break;
    }
    return done;
  }

  static constexpr size_t f4 = 4 * sizeof(cl_float);
  const DeviceContext& device;
  const cl::CommandQueue& queue;
  Renderer::Impl& k;
  RenderSettings settings;
  uint64_t num_pixels = 0;
  uint64_t total_samples = 0;
  bool wavefront = true;
  size_t paths = 0;          // path slots (the wavefront), or the megakernel's batch
  size_t batch_samples = 0;  // samples per batch: paths, times samples_per_slot in the wavefront
  RenderStats stats;
  std::vector<std::string> warnings;
  cl::Buffer constants;
  PathBuffers pb;
  cl::Buffer film_sum, film_count, counters;
  std::optional<Launcher> launcher;  // both refer to the members above: State never moves
  std::optional<Batch> batch;
  // RenderControl::on_traced_rays, kept here because the caller's control may not outlive begin().
  std::function<void(const TracedRays&)> on_traced_rays;
};

Renderer::Session::State::State(const DeviceContext& device_context, Renderer::Impl& impl,
                                double renderer_setup_s, const RenderSettings& s,
                                const Camera& camera, const RenderControl& control)
    : device(device_context), queue(device_context.queue), k(impl), settings(s) {
  validate(settings);
  auto setup_start = Clock::now();
  const cl::Context& context = device.context;

  num_pixels = static_cast<uint64_t>(settings.width) * settings.height;
  total_samples = num_pixels * static_cast<uint64_t>(settings.spp);
  wavefront = settings.integrator == Integrator::wavefront;
  // Sorted by kind when there is more than one kind of hit to shade.
  const bool has_environment = k.scene.constants.env_kind != SWELL_ENV_NONE;
  const bool sorted = wavefront && (!k.scene.all_diffuse || has_environment);
  const size_t bytes_per_path = bytes_per_path_slot(settings, sorted);
  const uint64_t film_bytes = num_pixels * (f4 + sizeof(cl_uint));  // sums and sample counts
  paths = fit_wavefront(device, settings, control, k.scene, film_bytes, bytes_per_path,
                        static_cast<size_t>(std::min<uint64_t>(settings.paths, total_samples)),
                        warnings);

  // One work-group size for every kernel: each distinct size costs PoCL a compile.
  size_t local_size = settings.local_size;
  if (local_size == 0) local_size = device.info.is_cpu ? 64 : 128;
  local_size = std::min(local_size, k.max_local_size(device.info.device));

  stats.device = device.info.name;
  stats.integrator = to_string(settings.integrator);
  stats.width = settings.width;
  stats.height = settings.height;
  stats.spp = settings.spp;
  stats.local_size = local_size;
  // The rows of the throughput table, in pipeline order; a scene of diffuse materials only
  // runs intersect instead of intersect_sorted and skips the other shading kernels.
  std::vector<const Stage*> rows = {&k.megakernel, &k.accumulate};
  if (wavefront) {
    rows = {&k.raygen, &k.intersect, &k.shade_diffuse, &k.shadow, &k.finish_paths, &k.accumulate};
    if (sorted) {
      rows = {&k.raygen,      &k.intersect_sorted, &k.shade_diffuse, &k.shade_glossy,
              &k.shade_glass, &k.shadow,           &k.finish_paths,  &k.accumulate};
      if (has_environment) rows.insert(rows.begin() + 5, &k.shade_escaped);
    }
  }
  for (const Stage* row : rows) stats.kernel(row->name);

  FrameConstants fc = make_frame_constants(settings, camera, k.scene.constants);
  constants = cl::Buffer(context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof fc, &fc);

  pb = allocate_paths(device, paths, wavefront, sorted,
                      static_cast<size_t>(settings.samples_per_slot), bytes_per_path, warnings);
  // A wavefront path carries its sample's entry in the batch as a float (kernels/raygen.cl),
  // exact below 2^24.
  batch_samples =
      wavefront ? std::min(paths * static_cast<size_t>(settings.samples_per_slot), size_t{1} << 24)
                : paths;
  stats.paths = paths;
  stats.samples_per_slot = wavefront ? settings.samples_per_slot : 1;
  film_sum = cl::Buffer(context, CL_MEM_READ_WRITE, num_pixels * f4);
  film_count = cl::Buffer(context, CL_MEM_READ_WRITE, num_pixels * sizeof(cl_uint));
  counters = cl::Buffer(context, CL_MEM_READ_WRITE, SWELL_NUM_COUNTERS * sizeof(cl_uint));
  clear_film();
  queue.enqueueFillBuffer(counters, cl_uint(0), 0, SWELL_NUM_COUNTERS * sizeof(cl_uint));
  stats.bytes_per_path = bytes_per_path;
  stats.device_bytes = k.scene.bytes + paths * bytes_per_path + film_bytes;

  launcher.emplace(queue, local_size, stats);
  batch.emplace(Batch{k, queue, *launcher, constants, pb, film_sum, film_count, counters,
                      local_size, num_pixels, static_cast<cl_uint>(paths), sorted,
                      finish_threshold(paths, local_size)});
  on_traced_rays = control.on_traced_rays;
  batch->record = &on_traced_rays;
  // Every kernel once over empty work-groups, so PoCL compiles its work-group functions during
  // setup rather than inside the timed loop. They add nothing to the film.
  launcher->set_warm_up(paths);
  batch->run(wavefront, 0, 0);
  launcher->set_warm_up(0);
  stats.setup_s = renderer_setup_s + seconds_since(setup_start);
}

Renderer::Session::Session(std::unique_ptr<State> state) : state_(std::move(state)) {}
Renderer::Session::Session(Session&&) noexcept = default;
Renderer::Session& Renderer::Session::operator=(Session&&) noexcept = default;
Renderer::Session::~Session() = default;

std::optional<Film> Renderer::Session::render_range(uint64_t first, uint64_t count,
                                                    const std::function<bool()>& stop_requested) {
  State& st = *state_;
  const uint64_t end = first + count;
  if (end > st.total_samples) {
    throw Error("samples " + std::to_string(first) + ".." + std::to_string(end) +
                " are beyond this render's " + std::to_string(st.total_samples));
  }
  st.clear_film();
  bool stopped = false;
  // Polled after every batch, the last one included (a failure that the test hook injects there
  // still hits a chunk of one batch); a stop after the last batch keeps the finished film.
  st.run(first, end, [&](uint64_t done) {
    if (stop_requested && stop_requested()) {
      stopped = done < end;
      return false;
    }
    return true;
  });
  if (stopped) return std::nullopt;
  Film film(st.settings.width, st.settings.height);
  st.read_film(film);
  st.read_counters();
  st.stats.samples += count;
  st.stats.total_rays += static_cast<uint64_t>(std::llround(film.total_rays()));
  return film;
}

const RenderStats& Renderer::Session::stats() const {
  return state_->stats;
}

const std::vector<std::string>& Renderer::Session::warnings() const {
  return state_->warnings;
}

size_t Renderer::Session::paths() const {
  return state_->paths;
}

Renderer::Renderer(const DeviceContext& device, const Scene& scene, const Bvh& bvh,
                   const std::string& extra_build_options)
    : device_(device) {
  auto start = Clock::now();
  impl_ = std::make_unique<Impl>(device, scene, bvh, extra_build_options);
  setup_s_ = seconds_since(start);
}

Renderer::~Renderer() = default;

Renderer::Session Renderer::begin(const RenderSettings& settings, const Camera& camera,
                                  const RenderControl& control) {
  return Session(
      std::make_unique<Session::State>(device_, *impl_, setup_s_, settings, camera, control));
}

RenderResult Renderer::render(const RenderSettings& settings, const Camera& camera,
                              const RenderControl& control) {
  validate(settings);
  const uint64_t num_pixels = static_cast<uint64_t>(settings.width) * settings.height;
  const uint64_t total_samples = num_pixels * static_cast<uint64_t>(settings.spp);
  if (control.resume_film) {
    const Film& f = *control.resume_film;
    if (static_cast<uint64_t>(f.width) * f.height != num_pixels ||
        control.resume_samples > total_samples) {
      throw Error("the film to resume does not match this render (size or sample count)");
    }
  }
  Session session = begin(settings, camera, control);
  Session::State& st = *session.state_;
  RenderResult result;
  result.warnings = st.warnings;
  uint64_t done = 0;
  if (control.resume_film) {
    st.upload_film(*control.resume_film);
    done = control.resume_samples;
  }

  // Reads the device film into result.film, unless it already holds the film after `done`
  // samples (a batch can end at a snapshot, a checkpoint and the end of the render at once).
  result.film = Film(settings.width, settings.height);
  uint64_t film_read_at = std::numeric_limits<uint64_t>::max();
  auto read_film = [&] {
    if (film_read_at == done) return;
    st.read_film(result.film);
    film_read_at = done;
  };

  auto start = Clock::now();
  const uint64_t first_sample = done;
  double last_checkpoint = 0.0;
  size_t next_snapshot = 0;
  bool stopped = false;
  // After every batch: the snapshot it ends at, progress, a checkpoint when one is due, then
  // whether to stop.
  auto after_batch = [&](uint64_t batch_end) {
    done = batch_end;
    double elapsed = seconds_since(start);
    if (next_snapshot < control.snapshot_at.size() && done == control.snapshot_at[next_snapshot]) {
      ++next_snapshot;
      if (control.on_snapshot) {
        read_film();
        control.on_snapshot(result.film, done, elapsed);
      }
    }
    if (control.on_progress) control.on_progress(done, total_samples, elapsed);
    if (control.checkpoint_interval_s > 0.0 && control.on_checkpoint && done < total_samples &&
        elapsed - last_checkpoint >= control.checkpoint_interval_s) {
      read_film();
      control.on_checkpoint(result.film, done);
      last_checkpoint = elapsed;
    }
    if (done < total_samples) {
      if ((control.stop_requested && control.stop_requested()) ||
          (control.time_limit_s > 0.0 && elapsed >= control.time_limit_s)) {
        stopped = true;
      }
    }
    return !stopped;
  };
  // Batches end at every snapshot's sample count, so the loop runs up to one snapshot at a time.
  while (done < total_samples && !stopped) {
    while (next_snapshot < control.snapshot_at.size() &&
           control.snapshot_at[next_snapshot] <= done) {
      ++next_snapshot;
    }
    uint64_t end = total_samples;
    if (next_snapshot < control.snapshot_at.size()) {
      end = std::min(end, control.snapshot_at[next_snapshot]);
    }
    done = st.run(done, end, after_batch);
  }

  read_film();
  st.read_counters();
  RenderStats& stats = result.stats;
  stats = st.stats;
  stats.wall_s = seconds_since(start);
  stats.samples = done - first_sample;
  double resumed_rays = control.resume_film ? control.resume_film->total_rays() : 0.0;
  stats.total_rays = static_cast<uint64_t>(std::llround(result.film.total_rays() - resumed_rays));
  result.complete = done == total_samples;
  return result;
}

}  // namespace swell
