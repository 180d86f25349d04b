#include "render/session.h"

#include <algorithm>

#include "core/error.h"
#include "core/memory.h"

namespace swell {
namespace {

// The paths in flight that fit the device memory budget (with a warning in `warnings` when
// fewer than asked); throws when not even the film and the scene fit, saying which limit they
// exceed: the budget, the largest single allocation, or (a CPU device, whose memory is the
// host's) the address space the process may still map.
// On a CPU device, the bytes the process may still map for the wavefront once the film and the
// host's films and outputs are in (ulimit -v); throws when not even 1024 paths fit. The scene is
// uploaded already, so it is in what the process maps. A tenth of what is left stays for the
// driver's own work.
uint64_t address_space_for_paths(const std::string& image, uint64_t film_bytes, uint64_t host_bytes,
                                 size_t bytes_per_path) {
  const uint64_t space = address_space_left() / 10 * 9;
  const uint64_t to_map = film_bytes + host_bytes + 1024 * bytes_per_path;
  if (to_map > space) {
    throw Error("a " + image + " image needs " + mib_text(to_map) +
                " of host memory for the CPU device's film (" + mib_text(film_bytes) +
                "), the host's films and outputs (" + mib_text(host_bytes) +
                ") and at least 1024 paths in flight (" + mib_text(1024 * bytes_per_path) +
                "), more than the " + mib_text(space) +
                " this process may still map (90% of what its limit, ulimit -v, leaves); render "
                "a smaller image");
  }
  return space - film_bytes - host_bytes;
}

size_t fit_wavefront(const DeviceContext& device, const RenderSettings& settings,
                     const RenderControl& control, const DeviceScene& scene, uint64_t film_bytes,
                     size_t bytes_per_path, size_t paths, std::vector<std::string>& warnings) {
  const size_t f4 = 4 * sizeof(cl_float);
  const uint64_t num_pixels = static_cast<uint64_t>(settings.width) * settings.height;
  const std::string image = std::to_string(settings.width) + "x" + std::to_string(settings.height);
  const bool given = control.device_memory_limit > 0;
  const uint64_t budget = given ? control.device_memory_limit : device.info.global_memory / 10 * 9;
  const std::string allowed = "the " + mib_text(budget) + " allowed on '" + device.info.name +
                              "' (" + (given ? "--device-memory" : "90% of its memory") + ")";
  // The largest buffer is the film's sums, unless the radiance of the smallest wavefront is.
  const uint64_t film_sum_bytes = num_pixels * f4;
  if (film_sum_bytes > device.info.max_allocation) {
    throw Error("a " + image + " image needs one allocation of " + mib_text(film_sum_bytes) +
                " for the film's sums, more than the largest single allocation of " +
                mib_text(device.info.max_allocation) + " that '" + device.info.name +
                "' allows (CL_DEVICE_MAX_MEM_ALLOC_SIZE); render a smaller image");
  }
  // A CPU device's buffers are host memory, beside the host's own films and outputs.
  const uint64_t host_bytes =
      device.info.is_cpu ? std::max<uint64_t>(control.host_bytes, film_bytes) : 0;
  const uint64_t fixed_bytes = scene.bytes + film_bytes + host_bytes;
  const std::string needs =
      "a " + image + " image needs " + mib_text(fixed_bytes) + " of device memory for the film (" +
      mib_text(film_bytes) + ")" +
      (host_bytes ? ", the host's films and outputs (" + mib_text(host_bytes) + ", host memory " +
                        "being the CPU device's)"
                  : std::string()) +
      " and the scene (" + mib_text(scene.bytes) + ", of which textures " +
      mib_text(scene.texture_bytes) + " and environment " + mib_text(scene.environment_bytes) + ")";
  if (fixed_bytes >= budget) {
    throw Error(needs + ", more than " + allowed +
                "; render a smaller image, or use smaller textures or map");
  }
  uint64_t left = budget - fixed_bytes;
  if (device.info.is_cpu) {
    left = std::min(left, address_space_for_paths(image, film_bytes, host_bytes, bytes_per_path));
  }
  uint64_t fit =
      std::min<uint64_t>(left / bytes_per_path,
                         device.info.max_allocation / (f4 * radiance_entries_per_slot(settings)));
  if (paths > fit) {
    size_t smaller = 1;
    while (smaller * 2 <= fit) smaller *= 2;
    warnings.push_back("--paths " + std::to_string(paths) + " needs " +
                       mib_text(paths * bytes_per_path) + " of device memory, more than the " +
                       mib_text(left) + " left on '" + device.info.name + "'; using " +
                       std::to_string(smaller) + " paths in flight instead");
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

// One work-group size for every kernel: each distinct size costs PoCL a compile. An explicit size
// above what a kernel allows is refused, not clamped: a driver need not check it (PoCL does not,
// and crashes), and a silent change would make --local-size mean nothing.
size_t work_group_size(const DeviceContext& device, const Renderer::Impl& k, size_t asked) {
  const size_t kernel_limit = k.max_local_size(device.info.device);
  if (asked > kernel_limit) {
    throw Error("--local-size " + std::to_string(asked) + ": more than the " +
                std::to_string(kernel_limit) +
                " work-items a work-group of every kernel may have on '" + device.info.name +
                "' (CL_KERNEL_WORK_GROUP_SIZE); give at most " + std::to_string(kernel_limit) +
                ", or 0 to let swell pick");
  }
  return asked != 0 ? asked : std::min<size_t>(device.info.is_cpu ? 64 : 128, kernel_limit);
}

}  // namespace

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
  aovs = settings.aovs.any();
  // Sorted by kind when there is more than one kind of hit to shade.
  const bool has_environment = k.scene.constants.env_kind != SWELL_ENV_NONE;
  // With cut-outs too: only intersect_sorted takes the scene that the alpha test reads.
  const bool sorted = wavefront && (!k.scene.all_diffuse || has_environment || k.scene.has_cutouts);
  const size_t bytes_per_path = bytes_per_path_slot(settings, sorted);
  // Sums and sample counts, and the AOV sums.
  const uint64_t film_bytes = num_pixels * (f4 + sizeof(cl_uint) + (aovs ? kAovBytesPerPixel : 0));
  paths = fit_wavefront(device, settings, control, k.scene, film_bytes, bytes_per_path,
                        static_cast<size_t>(std::min<uint64_t>(settings.paths, total_samples)),
                        warnings);

  const size_t local_size = work_group_size(device, k, settings.local_size);
  describe_in_stats(local_size);
  // The rows of the throughput table, in pipeline order.
  for (const Stage* row : k.rows(wavefront, sorted, has_environment, aovs)) stats.kernel(row->name);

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
  allocate_film();
  stats.bytes_per_path = bytes_per_path;
  stats.device_bytes = k.scene.bytes + paths * bytes_per_path + film_bytes;

  launcher.emplace(queue, local_size, stats);
  batch.emplace(Batch{k, queue, *launcher, constants, pb, film_sum, film_count, counters,
                      aovs ? &aov_film : nullptr, local_size, num_pixels,
                      static_cast<cl_uint>(paths), sorted, finish_threshold(paths, local_size)});
  on_traced_rays = control.on_traced_rays;
  batch->record = &on_traced_rays;
  // Every kernel once over empty work-groups, so PoCL compiles its work-group functions during
  // setup rather than inside the timed loop. They add nothing to the film.
  launcher->set_warm_up(paths);
  batch->run(wavefront, 0, 0);
  launcher->set_warm_up(0);
  stats.setup_s = renderer_setup_s + seconds_since(setup_start);
}

void Renderer::Session::State::describe_in_stats(size_t local_size) {
  stats.device = device.info.name;
  stats.platform = device.info.platform_name + " (" + device.info.platform_version + ")";
  stats.opencl_c = device.info.opencl_c_version;
  stats.build_options = k.build_options;
  stats.integrator = to_string(settings.integrator);
  stats.width = settings.width;
  stats.height = settings.height;
  stats.spp = settings.spp;
  stats.local_size = local_size;
}

void Renderer::Session::State::allocate_film() {
  const cl::Context& context = device.context;
  film_sum = cl::Buffer(context, CL_MEM_READ_WRITE, num_pixels * f4);
  film_count = cl::Buffer(context, CL_MEM_READ_WRITE, num_pixels * sizeof(cl_uint));
  counters = cl::Buffer(context, CL_MEM_READ_WRITE, SWELL_NUM_COUNTERS * sizeof(cl_uint));
  if (aovs) aov_film = cl::Buffer(context, CL_MEM_READ_WRITE, num_pixels * kAovBytesPerPixel);
  clear_film();
  queue.enqueueFillBuffer(counters, cl_uint(0), 0, SWELL_NUM_COUNTERS * sizeof(cl_uint));
}

Renderer::Session::Session(std::unique_ptr<State> state) : state_(std::move(state)) {}
Renderer::Session::Session(Session&&) noexcept = default;
Renderer::Session& Renderer::Session::operator=(Session&&) noexcept = default;
Renderer::Session::~Session() = default;

bool Renderer::Session::accumulate_range(uint64_t first, uint64_t count,
                                         const std::function<bool()>& stop_requested) {
  State& st = *state_;
  const uint64_t end = first + count;
  if (end > st.total_samples) {
    throw Error("samples " + std::to_string(first) + ".." + std::to_string(end) +
                " are beyond this render's " + std::to_string(st.total_samples));
  }
  bool stopped = false;
  // Polled after every batch, the last one included (a failure that the test hook injects there
  // still hits a chunk of one batch); a stop after the last batch keeps the finished range.
  st.run(first, end, [&](uint64_t done) {
    if (stop_requested && stop_requested()) {
      stopped = done < end;
      return false;
    }
    return true;
  });
  return !stopped;
}

std::optional<Film> Renderer::Session::render_range(uint64_t first, uint64_t count,
                                                    const std::function<bool()>& stop_requested) {
  State& st = *state_;
  st.clear_film();
  if (!accumulate_range(first, count, stop_requested)) return std::nullopt;
  Film film = read_film();
  st.read_counters();
  st.stats.samples += count;
  st.stats.total_rays += static_cast<uint64_t>(std::llround(film.total_rays()));
  return film;
}

Film Renderer::Session::read_film() {
  Film film(state_->settings.width, state_->settings.height, state_->aovs);
  state_->read_film(film);
  return film;
}

void Renderer::Session::upload_film(const Film& film) {
  state_->upload_film(film);
}

const RenderStats& Renderer::Session::final_stats() {
  state_->read_counters();
  return state_->stats;
}

size_t Renderer::Session::batch_samples() const {
  return state_->batch_samples;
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

}  // namespace swell
