// The wavefront's pipeline on one device: the kernels as stages with their launches, the path
// state's buffers, and one batch of paths through raygen, intersect, shade, shadow and accumulate.
#pragma once

#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "render/renderer.h"

namespace swell {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

inline size_t ceil_div(size_t n, size_t d) {
  return (n + d - 1) / d;
}

inline size_t round_up(size_t n, size_t multiple) {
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

// The program's build options for this device, then `extra` (see pipeline.cpp).
int default_shade_lanes(const DeviceContext& device);
std::optional<int> defined_value(const std::string& options, const std::string& name);
std::string build_options_for(const DeviceContext& device, const std::string& extra,
                              int shade_lanes);
bool is_allocation_error(cl_int code);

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
inline cl_uint finish_threshold(size_t paths, size_t local_size) {
  return static_cast<cl_uint>(std::max(paths / 8, 4 * local_size));
}

// The batch's radiance entries per path slot: its largest buffer, which must fit one allocation.
inline size_t radiance_entries_per_slot(const RenderSettings& s) {
  return s.integrator == Integrator::wavefront ? static_cast<size_t>(s.samples_per_slot) : 1;
}

inline size_t bytes_per_path_slot(const RenderSettings& s, bool sorted) {
  size_t bytes = 0;
  for (const auto& field : PathBuffers().per_slot(s.integrator == Integrator::wavefront, sorted,
                                                  radiance_entries_per_slot(s))) {
    bytes += field.second;
  }
  return bytes;
}

struct Renderer::Impl {
  Impl(const DeviceContext& device, const Scene& scene, const Bvh& bvh,
       const std::string& extra_options);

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

}  // namespace swell
