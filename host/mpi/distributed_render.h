// A render split across the ranks of an MPI job (job.h).
//
// Rank 0 cuts the sample index space into chunks (ChunkPlan) and hands them out from one
// ChunkQueue: to its own device directly, and to the other ranks on request, from a thread of
// its own (the coordinator), so a fast rank asks more often and does more. Every rank renders
// its chunks on its own device and sends each chunk's film (only the pixels it touches, see
// film_message.h) to rank 0, where FilmAssembler sums the chunk films in double precision in
// chunk order, whatever rank rendered them and whenever they arrive: the image is the same bit
// for bit from run to run and for any number of ranks (of one kind of device). Rank 0 alone
// prints progress, writes checkpoints (FilmAssembler's in-order prefix is exactly what a
// checkpoint holds) and, once every rank has finished, the outputs.
//
// Stopping: a SIGINT or SIGTERM to mpirun reaches every rank as SIGTERM (after mpirun's
// odls_base_sigkill_timeout). Each rank stops after its batch in flight; rank 0 writes its
// checkpoint at once (so a rank that never answers again, a dead one, loses nothing already
// reduced), waits for the others to say they have stopped, then writes the outputs.
#pragma once

#include <nlohmann/json.hpp>

#include "mpi/job.h"
#include "render/checkpoint.h"
#include "render/chunks.h"
#include "render/renderer.h"

namespace swell::mpi {

struct DistributedControl {
  // The policies of the render loop (render_loop.h): progress, checkpoints and the time limit on
  // rank 0, which applies them to the samples reduced in order; stop_requested (every rank: its
  // own signal) and device_memory_limit (every rank).
  RenderControl render;
  // Rank 0: continue this checkpoint (from its double sums when it has them, so that the result
  // is bit-identical to a render run straight through).
  const Checkpoint* resume = nullptr;
  int chunk_spp = 1;  // samples per pixel per chunk (each chunk is chunk_spp passes over the image)
};

struct DistributedResult {
  bool root = false;         // rank 0: result, sums and report are the whole job's
  RenderResult result;       // rank 0: the film of every sample reduced, in order; stats summed
  std::vector<double> sums;  // rank 0: that film's double sums (for the final checkpoint)
  nlohmann::json report;  // rank 0: per-rank rows, chunk requests, film transfers (the "mpi" key)
};

DistributedResult render_distributed(Job& job, const std::vector<Renderer*>& renderers,
                                     const RenderSettings& settings, const Camera& camera,
                                     const DistributedControl& control);

}  // namespace swell::mpi
