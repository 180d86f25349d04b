#include "render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "core/error.h"
#include "render/session.h"

namespace swell {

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
