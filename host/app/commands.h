// The subcommands of build/swell. app/cli.h parses the command line into these option structs.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "render/settings.h"
#include "scene/environment.h"
#include "scene/scene.h"

namespace swell {

struct RenderOptions {
  std::string scene;
  std::string device;  // one device, or a comma-separated list (or "all") to split across
  // Samples per pixel of each chunk of a render split across devices (render/split_render.h).
  int chunk_spp = 4;
  SettingsOverrides settings;  // from the command line; override the scene file's
  std::optional<glm::vec3> camera_pos, look_at, up;
  std::optional<float> fov;
  // --environment (a map, or a constant radiance) replaces the scene file's environment, strength
  // included; --environment-strength alone changes only the strength of the environment there is
  // (the scene file's, or the white sky a scene without lights gets).
  std::optional<EnvironmentSpec> environment;
  std::optional<float> environment_strength;
  std::vector<std::string> outputs;
  // With --aov: also write each AOV to its own EXR beside each output (render/aov_output.h).
  bool aov_files = false;
  std::string stats_json;
  double time_limit_s = 0.0;
  bool quiet = false;
  // Images of the render in progress at these samples per pixel, written to snapshot_pattern
  // with "{spp}" replaced.
  std::vector<int> snapshot_spp;
  std::string snapshot_pattern;
  std::string checkpoint;  // save the film here periodically, on stop and at the end
  double checkpoint_interval_s = 60.0;
  std::string resume;      // continue from this checkpoint
  std::string cl_options;  // extra OpenCL build options
  // Spatial splits in the BVH (SBVH; BvhBuildOptions::spatial_alpha): faster traversal of scenes
  // with long or large triangles for a slower build, so off by default, as in Blender Cycles.
  bool spatial_splits = false;
  uint64_t device_memory_mib = 0;  // device memory budget (0: 90% of the device's)
};

struct CompareOptions {
  std::string test, reference, json;
  int block_size = 16;
  double max_rel_mean_error = 0.0;  // > 0: exit 2 when a channel's bias exceeds it
  double max_block_p95 = 0.0;       // > 0: exit 2 when the block-mean p95 error exceeds it
};

// `swell compare TEST REFERENCE`: prints (and optionally writes) the comparison.
int run_compare(const CompareOptions& options);

// `swell devices`: prints every platform and device.
int run_devices();

// `swell render SCENE ...`. Returns the process exit code. `read_options` converts and checks
// the command line's values (CommandLine::finish); under mpirun it runs inside the job, so that
// a value it refuses is reported once, by rank 0, as every other mistake in the request is.
int run_render(const std::function<const RenderOptions&()>& read_options);

}  // namespace swell
