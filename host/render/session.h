// The state of one render on one device between batches (Renderer::Session's inside).
#pragma once

#include "core/error.h"
#include "render/pipeline.h"

namespace swell {

// Everything one render keeps on its device between batches (and, in a split render, between
// chunks): the settings, the wavefront sized for this device, the film and the kernels' rows.
struct Renderer::Session::State {
  State(const DeviceContext& device, Renderer::Impl& k, double renderer_setup_s,
        const RenderSettings& settings, const Camera& camera, const RenderControl& control);

  // The render's figures in the throughput report that come from its settings.
  void describe_in_stats(size_t local_size);
  // The device film, zeroed, and the counters the kernels keep over the whole render.
  void allocate_film();
  // Zeroes the device film (a chunk starts from nothing).
  void clear_film() {
    queue.enqueueFillBuffer(film_sum, cl_float(0), 0, num_pixels * f4);
    queue.enqueueFillBuffer(film_count, cl_uint(0), 0, num_pixels * sizeof(cl_uint));
    if (aovs) queue.enqueueFillBuffer(aov_film, cl_float(0), 0, num_pixels * kAovBytesPerPixel);
  }
  // The device film becomes `film` (a render resumed from a checkpoint).
  void upload_film(const Film& film) {
    queue.enqueueWriteBuffer(film_sum, CL_TRUE, 0, num_pixels * f4, film.sum.data());
    queue.enqueueWriteBuffer(film_count, CL_TRUE, 0, num_pixels * sizeof(cl_uint),
                             film.count.data());
    if (aovs) {
      if (!film.has_aovs()) throw Error("the film to continue from has no AOVs (--aov)");
      queue.enqueueWriteBuffer(aov_film, CL_TRUE, 0, num_pixels * kAovBytesPerPixel,
                               film.aov.data());
    }
  }
  void read_film(Film& film) {
    queue.enqueueReadBuffer(film_sum, CL_TRUE, 0, num_pixels * f4, film.sum.data());
    queue.enqueueReadBuffer(film_count, CL_TRUE, 0, num_pixels * sizeof(cl_uint),
                            film.count.data());
    if (aovs) {
      queue.enqueueReadBuffer(aov_film, CL_TRUE, 0, num_pixels * kAovBytesPerPixel,
                              film.aov.data());
    }
  }
  // The counters the device keeps over the whole render (NaN samples dropped) and the ray counts
  // of the launches, into stats.
  void read_counters() {
    std::vector<cl_uint> values(SWELL_NUM_COUNTERS);
    queue.enqueueReadBuffer(counters, CL_TRUE, 0, SWELL_NUM_COUNTERS * sizeof(cl_uint),
                            values.data());
    stats.nonfinite_samples = values[SWELL_COUNTER_NONFINITE];
    if (wavefront) {
      const char* closest = batch->sorted ? k.intersect_sorted.name : k.intersect.name;
      stats.closest_rays = stats.kernels[launcher->row_of(closest)].items;
      const char* shadow = k.scene.has_cutouts ? k.shadow_cutouts.name : k.shadow.name;
      stats.shadow_rays = stats.kernels[launcher->row_of(shadow)].items;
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
  bool aovs = false;  // settings.aovs is not empty: the AOV film is kept and the aov kernel runs
  size_t paths = 0;   // path slots (the wavefront), or the megakernel's batch
  size_t batch_samples = 0;  // samples per batch: paths, times samples_per_slot in the wavefront
  RenderStats stats;
  std::vector<std::string> warnings;
  cl::Buffer constants;
  PathBuffers pb;
  cl::Buffer film_sum, film_count, counters;
  cl::Buffer aov_film;               // with AOVs: kAovFloatsPerPixel floats per pixel
  std::optional<Launcher> launcher;  // both refer to the members above: State never moves
  std::optional<Batch> batch;
  // RenderControl::on_traced_rays, kept here because the caller's control may not outlive begin().
  std::function<void(const TracedRays&)> on_traced_rays;
};

}  // namespace swell
