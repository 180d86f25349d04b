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

// Per-launch OpenCL profiling: events are kept until the batch has finished, then their
// START..END times are added to the kernel's row, so timing never adds a synchronisation.
class Launcher {
 public:
  Launcher(const cl::CommandQueue& queue, size_t local_size, RenderStats& stats)
      : queue_(queue), local_size_(local_size), stats_(stats) {}

  // Runs `kernel` over `items` items, `per_work_item` of them per work-item, in work-items padded
  // up to the work-group size (kernels ignore the padding).
  void launch(const cl::Kernel& kernel, size_t stats_index, uint64_t items,
              size_t per_work_item = 1) {
    if (items == 0) return;
    cl::Event event;
    queue_.enqueueNDRangeKernel(kernel, cl::NullRange,
                                cl::NDRange(global_size(static_cast<size_t>(items), per_work_item)),
                                cl::NDRange(local_size_), nullptr, &event);
    pending_.push_back({stats_index, event});
    KernelStats& k = stats_.kernels[stats_index];
    ++k.launches;
    k.items += items;
  }

  // Launches that do nothing (every kernel ignores items beyond its count), not timed: one
  // work-group, and the full wavefront. PoCL compiles a separate work-group function for small
  // and for large grids, so both are built here rather than inside the timed loop.
  void warm_up(const cl::Kernel& kernel, size_t wavefront, size_t per_work_item = 1) {
    queue_.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(local_size_),
                                cl::NDRange(local_size_));
    queue_.enqueueNDRangeKernel(kernel, cl::NullRange,
                                cl::NDRange(global_size(wavefront, per_work_item)),
                                cl::NDRange(local_size_));
  }

  // Call after the queue has finished.
  void collect() {
    for (Pending& p : pending_) {
      cl_ulong start = p.event.getProfilingInfo<CL_PROFILING_COMMAND_START>();
      cl_ulong end = p.event.getProfilingInfo<CL_PROFILING_COMMAND_END>();
      stats_.kernels[p.stats_index].ms += static_cast<double>(end - start) * 1e-6;
    }
    pending_.clear();
  }

 private:
  // Work-items for `items` items, `per_work_item` each, padded up to whole work-groups.
  size_t global_size(size_t items, size_t per_work_item) const {
    return round_up(ceil_div(items, per_work_item), local_size_);
  }

  struct Pending {
    size_t stats_index;
    cl::Event event;
  };
  const cl::CommandQueue& queue_;
  size_t local_size_;
  RenderStats& stats_;
  std::vector<Pending> pending_;
};

// Paths per work-item of the `shade` kernel (kernels/lanes.h): on a CPU, 8 lanes of one AVX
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
// - SWELL_SHADE_LANES, the paths per work-item of `shade`: `shade_lanes`, which the host launches
//   by (defined_value of `extra`, else default_shade_lanes);
// - SWELL_GROUP_APPEND_SERIAL: on a CPU, the shade kernel's queue appends add up each
//   work-group's pushes in a loop rather than with local atomics (kernels/shade.cl).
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

// Rows of the throughput table, in pipeline order.
enum KernelRow : size_t { kRaygen, kIntersect, kShade, kShadow, kAccumulate, kMegakernel };
const char* const kKernelNames[] = {"raygen", "intersect",  "shade",
                                    "shadow", "accumulate", "megakernel"};

bool is_allocation_error(cl_int code) {
  return code == CL_MEM_OBJECT_ALLOCATION_FAILURE || code == CL_OUT_OF_RESOURCES ||
         code == CL_OUT_OF_HOST_MEMORY || code == CL_INVALID_BUFFER_SIZE;
}

// The path state, structure of arrays: one slot per path in flight. Megakernel paths keep only
// their radiance; wavefront paths also keep their ray, hit, throughput, random-number key, a place
// in the two path queues and in the shadow queue, and a pending shadow ray.
struct PathBuffers {
  cl::Buffer radiance, ray_origin, ray_direction, hits, throughput, path_key, queues[2],
      shadow_queue, shadow_origin, shadow_direction, shadow_contribution, queue_counts;

  // Each per-slot buffer with the bytes it holds per slot: the one list both the allocation and
  // the memory budget read.
  std::vector<std::pair<cl::Buffer*, size_t>> per_slot(bool wavefront) {
    const size_t f4 = 4 * sizeof(cl_float), u = sizeof(cl_uint);
    std::vector<std::pair<cl::Buffer*, size_t>> all = {{&radiance, f4}};
    if (wavefront) {
      all.insert(all.end(), {{&ray_origin, f4},
                             {&ray_direction, f4},
                             {&hits, f4},
                             {&throughput, f4},
                             {&path_key, u},
                             {&queues[0], u},
                             {&queues[1], u},
                             {&shadow_queue, u},
                             {&shadow_origin, f4},
                             {&shadow_direction, f4},
                             {&shadow_contribution, f4}});
    }
    return all;
  }

  PathBuffers() = default;
  PathBuffers(const cl::Context& context, const cl::CommandQueue& queue, size_t paths,
              bool wavefront, int max_iterations) {
    if (wavefront) {
      // Per bounce: [next queue size, shadow queue size].
      queue_counts = cl::Buffer(context, CL_MEM_READ_WRITE, 2 * max_iterations * sizeof(cl_uint));
    }
    for (auto& [buffer, element] : per_slot(wavefront)) {
      *buffer = cl::Buffer(context, CL_MEM_READ_WRITE, paths * element);
      // Touch it, so a device that allocates lazily fails here rather than mid-render.
      queue.enqueueFillBuffer(*buffer, cl_uint(0), 0, paths * element);
    }
    queue.finish();
  }
};

size_t bytes_per_path_slot(Integrator integrator) {
  size_t bytes = 0;
  for (const auto& field : PathBuffers().per_slot(integrator == Integrator::wavefront)) {
    bytes += field.second;
  }
  return bytes;
}

}  // namespace

FrameConstants make_frame_constants(const RenderSettings& s, const Camera& camera,
                                    int num_emitters) {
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
  fc.num_emitters = num_emitters;
  fc.roulette_start = s.roulette_start;
  fc.two_sided_lights = s.two_sided_lights ? 1 : 0;
  fc.seed = s.seed;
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
        shade(program, "shade"),
        shadow(program, "shadow"),
        accumulate(program, "accumulate"),
        megakernel(program, "megakernel") {}

  DeviceScene scene;
  int shade_lanes;  // SWELL_SHADE_LANES: each shade work-item shades this many paths
  cl::Program program;
  cl::Kernel raygen, intersect, shade, shadow, accumulate, megakernel;

  // The largest work-group size every kernel accepts on this device.
  size_t max_local_size(const cl::Device& device) const {
    size_t m = device.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
    for (const cl::Kernel* k : {&raygen, &intersect, &shade, &shadow, &accumulate, &megakernel}) {
      m = std::min(m, k->getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(device));
    }
    return m;
  }
};

Renderer::Renderer(const DeviceContext& device, const Scene& scene, const Bvh& bvh,
                   const std::string& extra_build_options)
    : device_(device) {
  auto start = Clock::now();
  impl_ = std::make_unique<Impl>(device, scene, bvh, extra_build_options);
  setup_s_ = seconds_since(start);
}

Renderer::~Renderer() = default;

RenderResult Renderer::render(const RenderSettings& settings, const Camera& camera,
                              const RenderControl& control) {
  validate(settings);
  auto setup_start = Clock::now();
  const cl::Context& context = device_.context;
  const cl::CommandQueue& queue = device_.queue;
  Impl& k = *impl_;

  const uint64_t num_pixels = static_cast<uint64_t>(settings.width) * settings.height;
  const uint64_t total_samples = num_pixels * static_cast<uint64_t>(settings.spp);
  const bool wavefront = settings.integrator == Integrator::wavefront;
  RenderResult result;
  size_t paths = static_cast<size_t>(std::min<uint64_t>(settings.paths, total_samples));
  const size_t f4 = 4 * sizeof(cl_float);
  const size_t bytes_per_path = bytes_per_path_slot(settings.integrator);
  const uint64_t film_bytes = num_pixels * (f4 + sizeof(cl_uint));  // sums and sample counts
  {
    // Fit the wavefront into the device memory budget and the largest single allocation.
    uint64_t budget = control.device_memory_limit > 0 ? control.device_memory_limit
                                                      : device_.info.global_memory / 10 * 9;
    uint64_t fixed = impl_->scene.bytes + film_bytes;
    if (fixed >= budget || num_pixels * f4 > device_.info.max_allocation) {
      throw Error("a " + std::to_string(settings.width) + "x" + std::to_string(settings.height) +
                  " image needs " + std::to_string((fixed >> 20) + 1) + " MiB of device memory " +
                  "for the film and the scene, more than the " + std::to_string(budget >> 20) +
                  " MiB allowed on '" + device_.info.name + "'; render a smaller image");
    }
    uint64_t fit =
        std::min<uint64_t>((budget - fixed) / bytes_per_path, device_.info.max_allocation / f4);
    if (paths > fit) {
      size_t smaller = 1;
      while (smaller * 2 <= fit) smaller *= 2;
      result.warnings.push_back(
          "--paths " + std::to_string(paths) + " needs " +
          std::to_string((paths * bytes_per_path) >> 20) + " MiB of device memory, more than the " +
          std::to_string((budget - fixed) >> 20) + " MiB left on '" + device_.info.name +
          "'; using " + std::to_string(smaller) + " paths in flight instead");
      paths = smaller;
    }
  }

  // One work-group size for every kernel: each distinct size costs PoCL a compile.
  size_t local_size = settings.local_size;
  size_t max_local = k.max_local_size(device_.info.device);
  if (local_size == 0) local_size = device_.info.is_cpu ? 64 : 128;
  local_size = std::min(local_size, max_local);
  // shade's queue appends count a work-group's pushes in 16 bits (kernels/shade.cl).
  while (local_size > 1 && local_size * static_cast<size_t>(k.shade_lanes) > 0xffff) {
    local_size /= 2;
  }

  RenderStats& stats = result.stats;
  stats.device = device_.info.name;
  stats.integrator = to_string(settings.integrator);
  stats.width = settings.width;
  stats.height = settings.height;
  stats.spp = settings.spp;
  stats.local_size = local_size;
  if (wavefront) {
    for (size_t row : {kRaygen, kIntersect, kShade, kShadow, kAccumulate}) {
      stats.kernel(kKernelNames[row]);
    }
  } else {
    for (size_t row : {kMegakernel, kAccumulate}) stats.kernel(kKernelNames[row]);
  }
  // Row indices in stats.kernels.
  auto row_of = [&](size_t row) {
    for (size_t i = 0; i < stats.kernels.size(); ++i) {
      if (stats.kernels[i].name == kKernelNames[row]) return i;
    }
    return size_t{0};
  };

  FrameConstants fc = make_frame_constants(settings, camera, k.scene.num_emitters);
  cl::Buffer constants(context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof fc, &fc);

  // Path state, structure of arrays: one slot per path in flight. If the device refuses the
  // allocation, halve the wavefront and try again.
  const int max_iterations = settings.max_bounces + 2;  // bounce ray of the last vertex included
  PathBuffers pb;
  for (;;) {
    try {
      pb = PathBuffers(context, queue, paths, wavefront, max_iterations);
      break;
    } catch (const cl::Error& e) {
      if (!is_allocation_error(e.err()) || paths <= 1024) {
        throw Error("device '" + device_.info.name + "' could not allocate " +
                    std::to_string((paths * bytes_per_path) >> 20) + " MiB for " +
                    std::to_string(paths) + " paths in flight (" + cl_error_name(e.err()) +
                    "); try a smaller --paths or image");
      }
      result.warnings.push_back("device '" + device_.info.name + "' refused " +
                                std::to_string(paths) + " paths in flight (" +
                                cl_error_name(e.err()) + "); using " + std::to_string(paths / 2) +
                                " instead");
      paths /= 2;
    }
  }
  stats.paths = paths;
  cl::Buffer &radiance = pb.radiance, &ray_origin = pb.ray_origin,
             &ray_direction = pb.ray_direction, &hits = pb.hits, &throughput = pb.throughput,
             &path_key = pb.path_key, &shadow_queue = pb.shadow_queue,
             &shadow_origin = pb.shadow_origin, &shadow_direction = pb.shadow_direction,
             &shadow_contribution = pb.shadow_contribution, &queue_counts = pb.queue_counts;
  cl::Buffer* queues = pb.queues;
  cl::Buffer film_sum(context, CL_MEM_READ_WRITE, num_pixels * f4);
  cl::Buffer film_count(context, CL_MEM_READ_WRITE, num_pixels * sizeof(cl_uint));
  cl::Buffer counters(context, CL_MEM_READ_WRITE, SWELL_NUM_COUNTERS * sizeof(cl_uint));
  queue.enqueueFillBuffer(film_sum, cl_float(0), 0, num_pixels * f4);
  queue.enqueueFillBuffer(film_count, cl_uint(0), 0, num_pixels * sizeof(cl_uint));
  queue.enqueueFillBuffer(counters, cl_uint(0), 0, SWELL_NUM_COUNTERS * sizeof(cl_uint));
  uint64_t done = 0;
  if (control.resume_film) {
    const Film& f = *control.resume_film;
    if (static_cast<uint64_t>(f.width) * f.height != num_pixels ||
        control.resume_samples > total_samples) {
      throw Error("the film to resume does not match this render (size or sample count)");
    }
    queue.enqueueWriteBuffer(film_sum, CL_TRUE, 0, num_pixels * f4, f.sum.data());
    queue.enqueueWriteBuffer(film_count, CL_TRUE, 0, num_pixels * sizeof(cl_uint), f.count.data());
    done = control.resume_samples;
  }
  stats.bytes_per_path = bytes_per_path;
  stats.device_bytes = k.scene.bytes + paths * bytes_per_path + film_bytes;

  // Arguments that stay the same for the whole render.
  const DeviceScene& sc = k.scene;
  if (wavefront) {
    k.raygen.setArg(0, constants);
    k.raygen.setArg(3, ray_origin);
    k.raygen.setArg(4, ray_direction);
    k.raygen.setArg(5, throughput);
    k.raygen.setArg(6, radiance);
    k.raygen.setArg(7, path_key);
    k.raygen.setArg(8, queues[0]);

    k.intersect.setArg(0, sc.nodes);
    k.intersect.setArg(1, sc.blocks);
    k.intersect.setArg(4, ray_origin);
    k.intersect.setArg(5, ray_direction);
    k.intersect.setArg(6, hits);

    k.shade.setArg(0, constants);
    k.shade.setArg(1, sc.triangles);
    k.shade.setArg(2, sc.materials);
    k.shade.setArg(3, sc.emitters);
    k.shade.setArg(7, hits);
    k.shade.setArg(8, ray_origin);
    k.shade.setArg(9, ray_direction);
    k.shade.setArg(10, throughput);
    k.shade.setArg(11, radiance);
    k.shade.setArg(12, path_key);
    k.shade.setArg(14, queue_counts);
    k.shade.setArg(15, shadow_queue);
    k.shade.setArg(16, shadow_origin);
    k.shade.setArg(17, shadow_direction);
    k.shade.setArg(18, shadow_contribution);
    k.shade.setArg(20, cl::Local(local_size * sizeof(cl_uint)));  // one uint per work-item

    k.shadow.setArg(0, sc.nodes);
    k.shadow.setArg(1, sc.blocks);
    k.shadow.setArg(2, shadow_queue);
    k.shadow.setArg(4, shadow_origin);
    k.shadow.setArg(5, shadow_direction);
    k.shadow.setArg(6, shadow_contribution);
    k.shadow.setArg(7, radiance);
  } else {
    k.megakernel.setArg(0, constants);
    k.megakernel.setArg(1, sc.nodes);
    k.megakernel.setArg(2, sc.blocks);
    k.megakernel.setArg(3, sc.triangles);
    k.megakernel.setArg(4, sc.materials);
    k.megakernel.setArg(5, sc.emitters);
    k.megakernel.setArg(8, radiance);
  }
  k.accumulate.setArg(2, static_cast<cl_uint>(num_pixels));
  k.accumulate.setArg(3, radiance);
  k.accumulate.setArg(4, film_sum);
  k.accumulate.setArg(5, film_count);
  k.accumulate.setArg(6, counters);
  Launcher launcher(queue, local_size, stats);
  std::vector<cl_uint> counts(2);
  // One batch: `n` paths from global sample index `first`. With n == 0 every kernel is launched
  // once over one empty work-group instead, so PoCL compiles its work-group functions during
  // setup rather than inside the timed loop.
  auto enqueue_batch = [&](cl_ulong first, cl_uint n) {
    const bool warm_up = n == 0;
    auto run = [&](const cl::Kernel& kernel, KernelRow row, uint64_t items,
                   size_t per_work_item = 1) {
      if (warm_up) {
        launcher.warm_up(kernel, paths, per_work_item);
      } else {
        launcher.launch(kernel, row_of(row), items, per_work_item);
      }
    };
    if (wavefront) {
      k.raygen.setArg(1, first);
      k.raygen.setArg(2, n);
      run(k.raygen, kRaygen, n);
      queue.enqueueFillBuffer(queue_counts, cl_uint(0), 0, 2 * max_iterations * sizeof(cl_uint));
      cl_uint count = n;
      int current = 0;
      for (int bounce = 0; bounce < max_iterations && (count > 0 || warm_up); ++bounce) {
        k.intersect.setArg(2, queues[current]);
        k.intersect.setArg(3, count);
        run(k.intersect, kIntersect, count);
        k.shade.setArg(4, static_cast<cl_int>(bounce));
        k.shade.setArg(5, queues[current]);
        k.shade.setArg(6, count);
        k.shade.setArg(13, queues[1 - current]);
        k.shade.setArg(19, static_cast<cl_int>(2 * bounce));
        run(k.shade, kShade, count, static_cast<size_t>(k.shade_lanes));
        // The queue sizes decide the next launches: the one synchronisation per bounce.
        queue.enqueueReadBuffer(queue_counts, CL_TRUE, 2 * bounce * sizeof(cl_uint),
                                2 * sizeof(cl_uint), counts.data());
        if (counts[1] > 0 || warm_up) {
          k.shadow.setArg(3, counts[1]);
          run(k.shadow, kShadow, counts[1]);
        }
        if (warm_up) break;
        count = counts[0];
        current = 1 - current;
      }
    } else {
      k.megakernel.setArg(6, first);
      k.megakernel.setArg(7, n);
      run(k.megakernel, kMegakernel, n);
    }
    k.accumulate.setArg(0, first);
    k.accumulate.setArg(1, n);
    // One work-item per pixel the batch touches; the items reported are samples.
    uint64_t accumulate_items = std::min<uint64_t>(n, num_pixels);
    run(k.accumulate, kAccumulate, accumulate_items);
    if (!warm_up) stats.kernels[row_of(kAccumulate)].items += n - accumulate_items;
    queue.finish();
  };
  enqueue_batch(0, 0);
  stats.setup_s = setup_s_ + seconds_since(setup_start);

  // Reads the device film into result.film, unless it already holds the film after `done`
  // samples (a batch can end at a snapshot, a checkpoint and the end of the render at once).
  result.film = Film(settings.width, settings.height);
  uint64_t film_read_at = std::numeric_limits<uint64_t>::max();
  auto read_film = [&] {
    if (film_read_at == done) return;
    queue.enqueueReadBuffer(film_sum, CL_TRUE, 0, num_pixels * f4, result.film.sum.data());
    queue.enqueueReadBuffer(film_count, CL_TRUE, 0, num_pixels * sizeof(cl_uint),
                            result.film.count.data());
    film_read_at = done;
  };

  auto start = Clock::now();
  const uint64_t first_sample = done;
  double last_checkpoint = 0.0;
  size_t next_snapshot = 0;
  while (done < total_samples) {
    uint64_t batch_end = std::min<uint64_t>(done + paths, total_samples);
    while (next_snapshot < control.snapshot_at.size() &&
           control.snapshot_at[next_snapshot] <= done) {
      ++next_snapshot;
    }
    if (next_snapshot < control.snapshot_at.size()) {
      batch_end = std::min(batch_end, control.snapshot_at[next_snapshot]);
    }
    const cl_uint n = static_cast<cl_uint>(batch_end - done);
    enqueue_batch(done, n);
    launcher.collect();
    done += n;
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
      if (control.stop_requested && control.stop_requested()) break;
      if (control.time_limit_s > 0.0 && elapsed >= control.time_limit_s) break;
    }
  }

  read_film();
  std::vector<cl_uint> counter_values(SWELL_NUM_COUNTERS);
  queue.enqueueReadBuffer(counters, CL_TRUE, 0, SWELL_NUM_COUNTERS * sizeof(cl_uint),
                          counter_values.data());
  stats.wall_s = seconds_since(start);
  stats.samples = done - first_sample;
  stats.nonfinite_samples = counter_values[SWELL_COUNTER_NONFINITE];
  if (wavefront) {
    stats.closest_rays = stats.kernels[row_of(kIntersect)].items;
    stats.shadow_rays = stats.kernels[row_of(kShadow)].items;
  }
  double resumed_rays = control.resume_film ? control.resume_film->total_rays() : 0.0;
  stats.total_rays = static_cast<uint64_t>(std::llround(result.film.total_rays() - resumed_rays));
  result.complete = done == total_samples;
  return result;
}

}  // namespace swell
