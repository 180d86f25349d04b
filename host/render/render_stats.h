// Per-kernel throughput of a render, from OpenCL profiling events.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace swell {

struct KernelStats {
  std::string name;
  uint64_t launches = 0;
  uint64_t items = 0;  // work-items that did work (rays, paths or samples), not padding
  double ms = 0.0;     // sum of START..END of every launch
  double items_per_s() const { return ms > 0.0 ? static_cast<double>(items) / (ms * 1e-3) : 0.0; }
};

struct RenderStats {
  std::string device;
  std::string platform;       // the OpenCL implementation: its platform name and version
  std::string opencl_c;       // the device's OpenCL C version
  std::string build_options;  // the kernel program's build options
  std::string integrator;
  int width = 0;
  int height = 0;
  int spp = 0;
  size_t paths = 0;           // wavefront size
  int samples_per_slot = 1;   // a wavefront batch's samples per path in flight
  size_t local_size = 0;      // work-group size
  double setup_s = 0.0;       // program build, BVH upload, buffer allocation
  double wall_s = 0.0;        // the sample loop, first launch to film read back
  uint64_t samples = 0;       // pixel samples (paths) completed
  uint64_t total_rays = 0;    // closest plus shadow rays traced (counted by the paths)
  uint64_t closest_rays = 0;  // closest-hit and shadow rays, counted by launches (wavefront)
  uint64_t shadow_rays = 0;
  uint64_t finish_rays = 0;          // both kinds, traced by finish_paths for the wavefront's tail
  uint64_t nonfinite_samples = 0;    // NaN or infinite samples dropped
  size_t bytes_per_path = 0;         // device memory per path slot
  size_t device_bytes = 0;           // all device memory of the render (scene, paths, film)
  std::vector<KernelStats> kernels;  // in pipeline order

  KernelStats& kernel(const std::string& name);
  double kernel_ms() const;
  double paths_per_s() const { return wall_s > 0.0 ? static_cast<double>(samples) / wall_s : 0.0; }
  double rays_per_s() const {
    return wall_s > 0.0 ? static_cast<double>(total_rays) / wall_s : 0.0;
  }
};

// What one device did in a render split across devices (render/split_render.h).
struct DeviceShare {
  int index = 0;        // the device's index in `swell devices`
  std::string device;   // its name
  RenderStats stats;    // its kernel rows; samples: those of the chunks it finished
  uint64_t chunks = 0;  // chunks it finished
  std::string error;    // why it stopped early (an OpenCL error), empty when it did not fail
};

// One row per kernel (launches, total ms, items, M items/s, share of kernel time), then totals.
std::string format_stats_table(const RenderStats& stats);

// Adds part's work to total: samples, rays, NaN samples and the kernel rows (summed by name).
void add_work(RenderStats& total, const RenderStats& part);

// The stats of several devices added up: kernel rows summed by name, samples and rays summed,
// the device names joined with " + ". wall_s is left to the caller (the devices overlap).
RenderStats sum_device_stats(const std::vector<DeviceShare>& devices);

// Per device: a line with its chunks and share of the samples, and its kernel table; then the
// table of `total` (every device together).
std::string format_split_stats_table(const RenderStats& total,
                                     const std::vector<DeviceShare>& devices);

// {"device", "width", "height", "spp", "wall_s", "paths_per_s", "rays_per_s",
//  "kernels": {"<name>": {"launches", "ms", "items", "items_per_s"}}, ...}
nlohmann::json stats_to_json(const RenderStats& stats);

// stats_to_json(total) with "devices": [{"index", "device", "chunks", "samples", "share",
// "error" (when it failed), "stats": stats_to_json of the device}], one per device.
nlohmann::json split_stats_to_json(const RenderStats& total,
                                   const std::vector<DeviceShare>& devices);

}  // namespace swell
