#include "mpi/rank_render.h"

#include <algorithm>

namespace swell::mpi {

void add_stats(RenderStats& sum, const RenderStats& part) {
  if (sum.device.empty()) {
    sum.integrator = part.integrator;
    sum.width = part.width;
    sum.height = part.height;
    sum.spp = part.spp;
    sum.setup_s = part.setup_s;
  }
  if (!part.device.empty()) sum.device += (sum.device.empty() ? "" : " + ") + part.device;
  sum.paths = std::max(sum.paths, part.paths);
  sum.local_size = std::max(sum.local_size, part.local_size);
  sum.bytes_per_path = std::max(sum.bytes_per_path, part.bytes_per_path);
  sum.device_bytes = std::max(sum.device_bytes, part.device_bytes);
  sum.wall_s += part.wall_s;
  add_work(sum, part);
}

RankWork render_rank(const std::vector<Renderer*>& renderers, const RenderSettings& settings,
                     const Camera& camera, ChunkSource& source, ChunkSink& sink,
                     const std::function<bool()>& stop, uint64_t device_memory_limit,
                     uint64_t chunk_samples) {
  SplitControl control;
  control.stop_requested = stop;
  control.device_memory_limit = device_memory_limit;
  control.max_chunk_samples = chunk_samples;
  control.inject_failure = injected_failure_from_environment();
  RankWork work;
  work.split = render_split(renderers, settings, camera, source, sink, control);
  work.stats = sum_device_stats(work.split.devices);
  work.stats.wall_s = work.split.wall_s;
  return work;
}

nlohmann::json rank_stats_json(const RankWork& work) {
  return split_stats_to_json(work.stats, work.split.devices);
}

RenderStats stats_from_json(const nlohmann::json& j) {
  RenderStats s;
  s.device = j.at("device").get<std::string>();
  s.platform = j.at("platform").get<std::string>();
  s.opencl_c = j.at("opencl_c").get<std::string>();
  s.build_options = j.at("build_options").get<std::string>();
  s.integrator = j.at("integrator").get<std::string>();
  s.width = j.at("width");
  s.height = j.at("height");
  s.spp = j.at("spp");
  s.paths = j.at("paths");
  s.local_size = j.at("local_size");
  s.setup_s = j.at("setup_s");
  s.wall_s = j.at("wall_s");
  s.samples = j.at("samples");
  s.total_rays = j.at("rays");
  s.closest_rays = j.at("closest_rays");
  s.shadow_rays = j.at("shadow_rays");
  s.finish_rays = j.at("finish_rays");
  s.nonfinite_samples = j.at("nonfinite_samples");
  s.bytes_per_path = j.at("bytes_per_path");
  s.device_bytes = j.at("device_bytes");
  for (auto it = j.at("kernels").begin(); it != j.at("kernels").end(); ++it) {
    KernelStats& k = s.kernel(it.key());
    k.launches = it.value().at("launches");
    k.items = it.value().at("items");
    k.ms = it.value().at("ms");
  }
  return s;
}

}  // namespace swell::mpi
