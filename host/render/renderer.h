// The host side of rendering: builds the program for a device, uploads the scene, and runs the
// wavefront (or the megakernel) batch by batch into a film.
//
// One batch of the wavefront (render_batch_wavefront in renderer.cpp):
//   raygen -> { intersect -> shade -> shadow -> swap queues } per bounce -> accumulate
// Batches run in global sample order until every pixel has its samples.
#pragma once

#include <functional>
#include <memory>
#include <optional>

#include "bvh/bvh_builder.h"
#include "cl/device.h"
#include "render/device_scene.h"
#include "render/film.h"
#include "render/render_stats.h"
#include "render/settings.h"
#include "scene/scene.h"

namespace swell {

// The per-frame constants for these settings and camera.
FrameConstants make_frame_constants(const RenderSettings& settings, const Camera& camera,
                                    int num_emitters);

// Hooks the caller gives a render: progress, cancellation, time budget.
struct RenderControl {
  // Called after every batch with the samples done so far, the total, and seconds elapsed.
  std::function<void(uint64_t done, uint64_t total, double elapsed_s)> on_progress;
  // Polled after every batch; true stops the render after the batch in flight.
  std::function<bool()> stop_requested;
  double time_limit_s = 0.0;  // > 0: stop after the batch that crosses this many seconds
  // Total sample counts (ascending) at which a batch must end and on_snapshot receive the film:
  // with N pixels, count k * N is exactly k samples per pixel.
  std::vector<uint64_t> snapshot_at;
  std::function<void(const Film& film, uint64_t done, double elapsed_s)> on_snapshot;
};

struct RenderResult {
  Film film;
  RenderStats stats;
  bool complete = false;  // false when stopped early (every pixel still has >= samples/pixel - 1)
};

class Renderer {
 public:
  // Builds the OpenCL program for the device and uploads the scene and its BVH.
  Renderer(const DeviceContext& device, const Scene& scene, const Bvh& bvh);
  ~Renderer();

  RenderResult render(const RenderSettings& settings, const Camera& camera,
                      const RenderControl& control = {});

  const DeviceContext& device() const { return device_; }
  double setup_seconds() const { return setup_s_; }

 private:
  struct Impl;
  const DeviceContext& device_;
  std::unique_ptr<Impl> impl_;
  double setup_s_ = 0.0;
};

}  // namespace swell
