#include "render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "core/error.h"
#include "render/render_loop.h"
#include "render/session.h"
#include "render/split_render.h"

namespace swell {

Renderer::Renderer(const DeviceContext& device, const Scene& scene, const Bvh& bvh,
                   const std::string& extra_build_options)
    : Renderer(device, DeviceScene(device, scene, bvh), extra_build_options) {}

Renderer::Renderer(const DeviceContext& device, DeviceScene scene,
                   const std::string& extra_build_options)
    : device_(device) {
  auto start = Clock::now();
  const double upload_s = scene.upload_s;
  impl_ = std::make_unique<Impl>(device, std::move(scene), extra_build_options);
  setup_s_ = upload_s + seconds_since(start);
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
  const uint64_t first = control.resume_film ? control.resume_samples : 0;
  if (control.resume_film) session.upload_film(*control.resume_film);

  // One worker whose chunks are its batches, cut at the snapshots, so that the loop's policies
  // see the film after every batch, as a batch loop of its own would.
  ChunkPlan plan{first, total_samples, session.batch_samples(), control.snapshot_at};
  ChunkQueue queue(plan);
  PolicyRunner policies(control, first, total_samples);
  DeviceFilm film(policies);
  SplitControl loop;
  loop.stop_requested = [&] { return policies.stop_due(); };
  policies.start();
  run_workers({Worker{&device_.info, &session, ""}}, queue, film, loop);

  RenderResult result;
  result.warnings = session.warnings();
  result.film = film.film([&] { return session.read_film(); });
  const uint64_t done = result.film.total_samples();
  RenderStats& stats = result.stats;
  stats = session.final_stats();
  stats.wall_s = policies.elapsed_s();
  stats.samples = done - first;
  double resumed_rays = control.resume_film ? control.resume_film->total_rays() : 0.0;
  stats.total_rays = static_cast<uint64_t>(std::llround(result.film.total_rays() - resumed_rays));
  result.complete = done == total_samples;
  return result;
}

}  // namespace swell
