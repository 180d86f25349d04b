// `swell render --device a,b,...`: one render split across several OpenCL devices of this
// process. The devices pull chunks of --chunk-spp samples per pixel from a shared queue
// (render/split_render.h); the host sums the chunk films in chunk order (FilmAssembler), and
// progress, checkpoints, --time-limit and signals follow that sum's prefix.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "app/commands.h"
#include "bvh/bvh_builder.h"
#include "cl/device.h"
#include "render/checkpoint.h"
#include "render/render_stats.h"
#include "render/renderer.h"

namespace swell {

struct SplitJob {
  const std::vector<DeviceInfo>& devices;
  const Scene& scene;
  const Bvh& bvh;
  const RenderSettings& settings;
  const Camera& camera;
  const RenderOptions& options;
  const nlohmann::json& identity;  // what the checkpoints are keyed by
  const Checkpoint* resume;        // the checkpoint to continue, or nullptr
  // Called when the samples summed in order grow: done, total, seconds since the devices started.
  std::function<void(uint64_t done, uint64_t total, double elapsed_s)> on_progress;
};

struct SplitOutcome {
  // The film of the samples summed in order, every device's stats added up (wall_s: the whole
  // split), whether every sample is in, and the warnings (a device that failed, a wavefront made
  // smaller).
  RenderResult result;
  std::vector<DeviceShare> devices;
};

// Builds the program on every device (side by side), renders, and writes --checkpoint every
// --checkpoint-interval seconds and at the end. Installs the stop-signal handlers once the
// programs are built, as the one-device path does.
SplitOutcome render_on_devices(const SplitJob& job);

}  // namespace swell
