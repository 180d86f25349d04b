// The wavefront's pipeline on one device: the kernels as stages with their launches, the path
// state's buffers, and one batch of paths through raygen, intersect, shade, shadow and accumulate.
#pragma once

#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "render/kernel_args.h"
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

// One kernel of the pipeline: its name is its row in the throughput table.
class Stage {
 public:
  Stage(const cl::Program& program, const char* name) : kernel(program, name), name(name) {}

  cl::Kernel kernel;
  const char* name;
};

// A stage whose kernel takes the arguments of `Args` (host/render/kernel_args.h), bound all at
// once by name right before each launch: the argument lists are written once, in
// kernels/shared/kernel_args.h, and adding a kernel adds one entry there.
template <typename Args>
class StageOf : public Stage {
 public:
  using Stage::Stage;
  StageOf& bind(const Args& args) {
    args.set(kernel);
    return *this;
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
int default_shade_lanes(const DeviceInfo& device);
std::optional<int> defined_value(const std::string& options, const std::string& name);
std::string build_options_for(const DeviceInfo& device, const std::string& extra, int shade_lanes);
bool is_allocation_error(cl_int code);

// Queue sizes the device counts per bounce of the wavefront, in queue_counts: the paths that go on
// to the next bounce and the shadow rays (the shade kernels push), then one queue per material
// kind (intersect_sorted pushes). queue_counts is a ring of kCountRing bounces' counts, zeroed as
// a whole each time it wraps (the host has read the older ones by then).
constexpr int kNextCount = 0, kShadowCount = 1, kKindCount = 2;
constexpr int kCountsPerBounce = kKindCount + SWELL_NUM_KINDS;
constexpr int kCountRing = 64;

// The path state, structure of arrays: one slot per path in flight, the buffers of
// SWELL_PATH_BUFFERS (kernels/shared/kernel_args.h). Megakernel paths keep only their radiance.
// Wavefront paths keep their ray and throughput in two sets of arrays, this bounce's and the
// next's (shade.cl writes them packed), with the path's sample entry in the batch and its bounce
// in the w of the ray's origin and direction (kernels/shared/path_state.h); a hit, a place in a
// material-kind queue, and a pending shadow ray. What stays with a sample, its radiance and its
// sampler key (pixel, sample index), has one entry per sample of a batch: samples_per_slot per
// slot in the wavefront (RenderSettings::samples_per_slot).
struct PathBuffers {
#define SWELL_PATH_MEMBER_(type, name, ...) cl::Buffer name;
  struct State {
    SWELL_PATH_RAYS(SWELL_PATH_MEMBER_)
  };
  SWELL_PATH_BUFFERS(SWELL_PATH_MEMBER_)
#undef SWELL_PATH_MEMBER_
  // identity: the queue of `intersect` and shade_diffuse over the packed state (0, 1, 2, ...)
  // when the scene sorts no materials; else kind_queues, those of intersect_sorted.
  KindQueues kind_queues;
  cl::Buffer queue_counts;
  State state[2];

  // Each per-slot buffer with the bytes it holds per slot: the one list both the allocation and
  // the memory budget read. Kind queues only when the scene has a material that is not diffuse.
  std::vector<std::pair<cl::Buffer*, size_t>> per_slot(bool wavefront, bool sorted,
                                                       size_t samples_per_slot) {
    const size_t per_sample = wavefront ? samples_per_slot : 1, per_slot = 1;
    const bool all = true, unsorted = wavefront && !sorted;
    std::vector<std::pair<cl::Buffer*, size_t>> buffers;
#define SWELL_PATH_SLOT_(type, name, entries, when) \
  if (when) buffers.push_back({&name, sizeof(SWELL_HOST_VALUE_##type) * entries});
    SWELL_PATH_BUFFERS(SWELL_PATH_SLOT_)
#define SWELL_PATH_RAY_SLOT_(type, name) \
  buffers.push_back({&s.name, sizeof(SWELL_HOST_VALUE_##type)});
    for (State& s : state) {
      if (!wavefront) break;
      SWELL_PATH_RAYS(SWELL_PATH_RAY_SLOT_)
    }
#undef SWELL_PATH_SLOT_
#undef SWELL_PATH_RAY_SLOT_
    if (wavefront && sorted) {
      for (cl::Buffer& q : kind_queues) buffers.push_back({&q, sizeof(cl_uint)});
    }
    return buffers;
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
  Impl(const DeviceContext& device, DeviceScene&& scene, const std::string& extra_options);

  DeviceScene scene;
  int shade_lanes;            // SWELL_SHADE_LANES: each shade work-item shades this many paths
  std::string build_options;  // what the program was built with (in the stats)
  cl::Program program;
  // A stage per kernel of SWELL_KERNELS (kernels/shared/kernel_args.h), of the same name: raygen,
  // intersect, intersect_sorted, shade_diffuse, ..., finish_paths.
#define SWELL_STAGE_(name, Signature) StageOf<Signature##Args> name{program, #name};
  SWELL_KERNELS(SWELL_STAGE_)
#undef SWELL_STAGE_

  // The shading stage of each material kind, SWELL_KIND_* order (the escaped kind's takes other
  // arguments: Batch::wavefront launches it itself).
  StageOf<ShadeArgs>* shade_kind(int kind) {
#define SWELL_SHADE_STAGE_(A, NAME, name, vertex) &shade_##name,
    StageOf<ShadeArgs>* stages[SWELL_KIND_ESCAPED] = {SWELL_MATERIAL_KINDS(SWELL_SHADE_STAGE_, ~)};
#undef SWELL_SHADE_STAGE_
    return stages[kind];
  }

  // The rows of the throughput table, in pipeline order; a scene of diffuse materials only runs
  // intersect instead of intersect_sorted and skips the other shading kernels, and shade_escaped
  // runs only with an environment.
  // With AOVs (--aov) the aov kernel runs after accumulate, under either integrator.
  std::vector<const Stage*> rows(bool wavefront, bool sorted, bool has_environment, bool aovs) {
    std::vector<const Stage*> r;
    if (!wavefront) {
      r = {&megakernel, &accumulate};
    } else if (!sorted) {
      r = {&raygen, &intersect, &shade_diffuse, &shadow, &finish_paths, &accumulate};
    } else {
      r = {&raygen, &intersect_sorted};
      for (int kind = 0; kind < SWELL_KIND_ESCAPED; ++kind) r.push_back(shade_kind(kind));
      if (has_environment) r.push_back(&shade_escaped);
      const Stage* shadows =
          scene.has_cutouts ? static_cast<const Stage*>(&shadow_cutouts) : &shadow;
      r.insert(r.end(), {shadows, &finish_paths, &accumulate});
    }
    if (aovs) r.push_back(&aov);
    return r;
  }

  // The largest work-group size every kernel accepts on this device.
  size_t max_local_size(const cl::Device& device) const {
    size_t m = device.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
#define SWELL_STAGE_POINTER_(name, Signature) static_cast<const Stage*>(&name),
    for (const Stage* k : {SWELL_KERNELS(SWELL_STAGE_POINTER_)}) {
      m = std::min(m, k->kernel.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(device));
    }
#undef SWELL_STAGE_POINTER_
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
  // The AOV film (two float4 per pixel, kernels/aov.cl) of a render with AOVs, else null: then
  // the aov kernel is never launched, and a render without AOVs runs exactly as before.
  const cl::Buffer* aov_film;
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
  void shade(StageOf<ShadeArgs>& stage, int iteration, const cl::Buffer& queue_in, cl_uint count,
             const PathBuffers::State& from, const PathBuffers::State& to) {
    stage.bind({.fc = constants,
                .scene = k.scene,
                .queue = queue_in,
                .count = count,
                .hits = pb.hits,
                .ray_origin = from.origin,
                .ray_direction = from.direction,
                .throughput = from.throughput,
                .next_origin = to.origin,
                .next_direction = to.direction,
                .next_throughput = to.throughput,
                .path_keys = pb.path_keys,
                .radiance = pb.radiance,
                .shadow_origin = pb.shadow_origin,
                .shadow_direction = pb.shadow_direction,
                .shadow_contribution = pb.shadow_contribution,
                .shadow_entry = pb.shadow_entry,
                .queue_counts = pb.queue_counts,
                .count_index = counts_at(iteration, kNextCount),
                .group_scratch = group_scratch()});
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
    launcher.launch(k.raygen.bind({.fc = constants,
                                   .first_sample = first,
                                   .first_entry = entry,
                                   .count = n,
                                   .ray_origin = to.origin,
                                   .ray_direction = to.direction,
                                   .throughput = to.throughput,
                                   .path_keys = pb.path_keys,
                                   .radiance = pb.radiance,
                                   .first_slot = at}),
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
    // shadow ray's direction carries ShadowRay::far_first, which the set keeps too
    // (kernels/shared/path_state.h).
    for (cl_float4& o : rays.origin) o = path_without_entry(o);
    (*record)(rays);
  }

  // intersect: the closest hits of the state `now`'s rays in `queue_in`, for shade_diffuse.
  void closest(const cl::Buffer& queue_in, cl_uint count, const PathBuffers::State& now) {
    const DeviceScene& sc = k.scene;
    launcher.launch(k.intersect.bind({.nodes = sc.nodes,
                                      .blocks = sc.blocks,
                                      .queue = queue_in,
                                      .count = count,
                                      .ray_origin = now.origin,
                                      .ray_direction = now.direction,
                                      .hits = pb.hits}),
                    count);
  }

  // intersect_sorted, then each kind's shading over its queue: the state `now`'s paths at bounce
  // `it` shaded into the state `next`.
  void sort_by_kind(int it, cl_uint count, const PathBuffers::State& now,
                    const PathBuffers::State& next) {
    const DeviceScene& sc = k.scene;
    launcher.launch(k.intersect_sorted.bind({.fc = constants,
                                             .nodes = sc.nodes,
                                             .blocks = sc.blocks,
                                             .scene = sc,
                                             .count = count,
                                             .ray_origin = now.origin,
                                             .ray_direction = now.direction,
                                             .hits = pb.hits,
                                             .queues = pb.kind_queues,
                                             .queue_counts = pb.queue_counts,
                                             .count_index = counts_at(it, kKindCount),
                                             .radiance = pb.radiance,
                                             .group_scratch = group_scratch()}),
                    count);
    // The kind queues' sizes decide the shading launches.
    read_counts(it, kKindCount, SWELL_NUM_KINDS);
    for (int kind = 0; kind < SWELL_KIND_ESCAPED; ++kind) {
      shade(*k.shade_kind(kind), it, pb.kind_queues[kind], counts[kKindCount + kind], now, next);
    }
    if (sc.constants.env_kind == SWELL_ENV_NONE) return;
    const cl_uint escaped = counts[kKindCount + SWELL_KIND_ESCAPED];
    launcher.launch(k.shade_escaped.bind({.fc = constants,
                                          .scene = sc,
                                          .queue = pb.kind_queues[SWELL_KIND_ESCAPED],
                                          .count = escaped,
                                          .ray_origin = now.origin,
                                          .ray_direction = now.direction,
                                          .throughput = now.throughput,
                                          .radiance = pb.radiance}),
                    escaped);
  }

  // shadow: the `shadows` shadow rays the shading queued.
  void trace_shadows(cl_uint shadows) {
    const DeviceScene& sc = k.scene;
    if (sc.has_cutouts) {
      launcher.launch(k.shadow_cutouts.bind({.nodes = sc.nodes,
                                             .blocks = sc.blocks,
                                             .scene = sc,
                                             .entries = pb.shadow_entry,
                                             .count = shadows,
                                             .shadow_origin = pb.shadow_origin,
                                             .shadow_direction = pb.shadow_direction,
                                             .shadow_contribution = pb.shadow_contribution,
                                             .radiance = pb.radiance}),
                      shadows);
      return;
    }
    launcher.launch(k.shadow.bind({.nodes = sc.nodes,
                                   .blocks = sc.blocks,
                                   .entries = pb.shadow_entry,
                                   .count = shadows,
                                   .shadow_origin = pb.shadow_origin,
                                   .shadow_direction = pb.shadow_direction,
                                   .shadow_contribution = pb.shadow_contribution,
                                   .radiance = pb.radiance}),
                    shadows);
  }

  // finish_paths: the state `now`'s `count` paths run to their end.
  void finish(cl_uint count, const PathBuffers::State& now) {
    const DeviceScene& sc = k.scene;
    launcher.launch(k.finish_paths.bind({.fc = constants,
                                         .nodes = sc.nodes,
                                         .blocks = sc.blocks,
                                         .scene = sc,
                                         .count = count,
                                         .ray_origin = now.origin,
                                         .ray_direction = now.direction,
                                         .throughput = now.throughput,
                                         .path_keys = pb.path_keys,
                                         .radiance = pb.radiance,
                                         .counters = counters}),
                    count);
  }

  // The wavefront over the batch's `n` samples from global sample index `first`, in path_slots
  // paths at a time: raygen fills the state, then per bounce { intersect or intersect_sorted ->
  // shade_* -> shadow -> raygen after the paths that go on, while the batch has samples left ->
  // swap the two states }, and finish_paths runs the last few paths to their end.
  void wavefront(cl_ulong first, cl_uint n) {
    const bool warm_up = launcher.warming_up();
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
        finish(count, now);
        if (!warm_up) break;
      }
      record_rays(TracedRays::Kind::closest, it, count, now.origin, now.direction);
      if (!sorted) {
        closest(pb.identity, count, now);
        shade(k.shade_diffuse, it, pb.identity, count, now, next);
      } else {
        sort_by_kind(it, count, now, next);
      }
      // The next bounce's and the shadow rays' counts decide the next launches.
      read_counts(it, kNextCount, 2);
      cl_uint shadows = counts[kShadowCount];
      if (shadows > 0 || warm_up) {
        record_rays(TracedRays::Kind::shadow, it, shadows, pb.shadow_origin, pb.shadow_direction);
        trace_shadows(shadows);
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
    launcher.launch(k.megakernel.bind({.fc = constants,
                                       .nodes = sc.nodes,
                                       .blocks = sc.blocks,
                                       .scene = sc,
                                       .first_sample = first,
                                       .count = n,
                                       .radiance = pb.radiance}),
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
    launcher.launch(k.accumulate.bind({.first_sample = first,
                                       .count = n,
                                       .num_pixels = static_cast<cl_uint>(num_pixels),
                                       .radiance = pb.radiance,
                                       .film_sum = film_sum,
                                       .film_count = film_count,
                                       .counters = counters}),
                    accumulate_items);
    if (aov_film) {
      const DeviceScene& sc = k.scene;
      launcher.launch(k.aov.bind({.fc = constants,
                                  .nodes = sc.nodes,
                                  .blocks = sc.blocks,
                                  .scene = sc,
                                  .first_sample = first,
                                  .count = n,
                                  .num_pixels = static_cast<cl_uint>(num_pixels),
                                  .aov_film = *aov_film}),
                      accumulate_items);
    }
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
