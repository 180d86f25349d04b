// One rank's share of a distributed render: chunks from a ChunkSource (rank 0's queue, directly
// on rank 0, over MPI on the others) rendered on this rank's device into a ChunkSink.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "render/chunks.h"
#include "render/renderer.h"

namespace swell::mpi {

struct RankWork {
  RenderStats stats;  // summed over the chunks: kernel rows, samples, rays, busy seconds (wall_s)
  uint64_t chunks = 0;
  std::vector<std::string> warnings;  // each distinct warning once
};

// Renders chunks until the source has none left or stop() returns true (checked after every
// batch); a chunk cut short by stop() is dropped, since its samples are not a whole chunk.
RankWork render_chunks(Renderer& renderer, const RenderSettings& settings, const Camera& camera,
                       ChunkSource& source, ChunkSink& sink, const std::function<bool()>& stop,
                       uint64_t device_memory_limit);

// Adds one render's statistics to a sum of them.
void add_stats(RenderStats& sum, const RenderStats& part);

}  // namespace swell::mpi
