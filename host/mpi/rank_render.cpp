#include "mpi/rank_render.h"

#include <algorithm>

namespace swell::mpi {

void add_stats(RenderStats& sum, const RenderStats& part) {
  if (sum.device.empty()) {
    sum.device = part.device;
    sum.integrator = part.integrator;
    sum.width = part.width;
    sum.height = part.height;
    sum.spp = part.spp;
    sum.setup_s = part.setup_s;
  }
  sum.paths = part.paths;
  sum.local_size = part.local_size;
  sum.bytes_per_path = part.bytes_per_path;
  sum.device_bytes = std::max(sum.device_bytes, part.device_bytes);
  sum.wall_s += part.wall_s;
  sum.samples += part.samples;
  sum.total_rays += part.total_rays;
  sum.closest_rays += part.closest_rays;
  sum.shadow_rays += part.shadow_rays;
  sum.finish_rays += part.finish_rays;
  sum.nonfinite_samples += part.nonfinite_samples;
  for (const KernelStats& k : part.kernels) {
    KernelStats& row = sum.kernel(k.name);
    row.launches += k.launches;
    row.items += k.items;
    row.ms += k.ms;
  }
}

RankWork render_chunks(Renderer& renderer, const RenderSettings& settings, const Camera& camera,
                       ChunkSource& source, ChunkSink& sink, const std::function<bool()>& stop,
                       uint64_t device_memory_limit) {
  RankWork work;
  const Film empty(settings.width, settings.height);
  while (!stop()) {
    std::optional<SampleChunk> chunk = source.next();
    if (!chunk) break;
    // The renderer continues a render from a film and a sample index: from an empty film at the
    // chunk's first sample it renders that chunk's samples alone. A snapshot at the chunk's end
    // makes the last batch end there, and the stop hook ends the render at it.
    const uint64_t end = chunk->first + chunk->count;
    uint64_t done = chunk->first;
    RenderControl control;
    control.resume_film = &empty;
    control.resume_samples = chunk->first;
    control.snapshot_at = {end};
    control.on_progress = [&done](uint64_t d, uint64_t, double) { done = d; };
    control.stop_requested = [&] { return done >= end || stop(); };
    control.device_memory_limit = device_memory_limit;
    RenderResult r = renderer.render(settings, camera, control);
    for (const std::string& w : r.warnings) {
      if (std::find(work.warnings.begin(), work.warnings.end(), w) == work.warnings.end()) {
        work.warnings.push_back(w);
      }
    }
    add_stats(work.stats, r.stats);
    if (done < end) break;  // stopped inside the chunk
    sink.add(*chunk, r.film);
    ++work.chunks;
  }
  return work;
}

}  // namespace swell::mpi
