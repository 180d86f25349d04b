// One rank's share of a distributed render: chunks from a ChunkSource (rank 0's queue, directly
// on rank 0, over MPI on the others) rendered on this rank's devices (render_split) into a
// ChunkSink.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "render/chunks.h"
#include "render/renderer.h"
#include "render/split_render.h"

namespace swell::mpi {

struct RankWork {
  SplitResult split;  // per device: kernel rows, chunks, samples; each device's warnings
  RenderStats stats;  // the devices' stats summed; wall_s: the rank's busy time
};

// Renders chunks until the source has none left or stop() returns true (checked after every
// batch); a chunk cut short goes back to the source.
RankWork render_rank(const std::vector<Renderer*>& renderers, const RenderSettings& settings,
                     const Camera& camera, ChunkSource& source, ChunkSink& sink,
                     const std::function<bool()>& stop, uint64_t device_memory_limit,
                     uint64_t chunk_samples);

// The stats of a rank's row in JSON and back (the rows travel to rank 0 as JSON).
nlohmann::json rank_stats_json(const RankWork& work);
RenderStats stats_from_json(const nlohmann::json& j);

// Adds one rank's statistics to the sum of them.
void add_stats(RenderStats& sum, const RenderStats& part);

}  // namespace swell::mpi
