// The render loop: one host thread per device pulls chunks of the sample index space from a
// ChunkSource, renders each with its own Renderer::Session (its own wavefront, sized for its
// memory), and hands each chunk's film to a ChunkSink. One device is the case of one worker
// (Renderer::render); where the chunks come from and where the films go is the driver's: a local
// ChunkQueue and FilmAssembler for the devices of one process, rank 0 over MPI, or the one
// device's own film (render_loop.h).
//
// A device whose OpenCL work throws loses only its chunk in flight: that chunk goes back to the
// source for the other devices, the device stops, and the result carries a warning naming it.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "render/chunks.h"
#include "render/render_stats.h"
#include "render/renderer.h"

namespace swell {

// The test hook SWELL_TEST_FAIL_DEVICE=<index>:<chunks>: the device of that index (as `swell
// devices` lists it) throws an OpenCL error (CL_OUT_OF_RESOURCES) after the first batch of the
// chunk that follows its first <chunks> chunks, as a device that fails mid-render would.
struct InjectedFailure {
  int device_index = 0;
  uint64_t after_chunks = 0;
};
// Reads SWELL_TEST_FAIL_DEVICE (the one place that does); nothing when it is unset. Throws
// swell::Error naming the variable when it is not <index>:<chunks>.
std::optional<InjectedFailure> injected_failure_from_environment();

struct SplitControl {
  // Polled after every batch of every device: true stops each device after its batch in flight;
  // the chunks in flight then go back to the source unfinished.
  std::function<bool()> stop_requested;
  // Called once every device has set up and taken its first chunk, right before they render
  // (on one of the device threads): where the render's clock starts, as after one device's
  // warm-up.
  std::function<void()> on_started;
  // Device memory each device may use (0: 90% of its global memory); see RenderControl.
  uint64_t device_memory_limit = 0;
  uint64_t host_bytes = 0;  // see RenderControl
  // The largest chunk the source hands out (0: unknown). Each device's wavefront is at most this
  // big: slots beyond a chunk would never fill, and finish_paths, which takes over at 1/8 of the
  // wavefront, would run every bounce of a chunk smaller than that.
  uint64_t max_chunk_samples = 0;
  std::optional<InjectedFailure> inject_failure;
};

struct SplitResult {
  std::vector<DeviceShare> devices;   // in the order of the renderers
  std::vector<std::string> warnings;  // each device's set-up warnings, and each device that failed
  uint64_t chunks = 0;                // chunks finished, by every device together
  uint64_t samples = 0;               // their samples
  // From the first chunk started to the last one finished (set-up excluded). Each device's
  // stats.wall_s is the same span for its own chunks.
  double wall_s = 0.0;
};

// One worker of the render loop: a device's render session, or the error that kept it from
// setting one up (it then takes no part).
struct Worker {
  const DeviceInfo* info = nullptr;
  Renderer::Session* session = nullptr;
  std::string setup_error;
};

// The render loop, the only one: every worker pulls chunks from `source`, renders each with its
// session and hands it to `sink`, until the source has none left (and no worker has one in flight
// that could come back), or stop is requested. Every worker takes its first chunk before any
// renders, so a device slow to set up still gets its share. A sink that keeps its film on the
// device (ChunkSink::in_place) takes exactly one worker, whose chunks then add up in its device
// film. Throws swell::Error when every worker failed (naming each error; with one worker, its own
// exception), and rethrows an exception of `source` or `sink` after stopping the workers.
SplitResult run_workers(const std::vector<Worker>& workers, ChunkSource& source, ChunkSink& sink,
                        const SplitControl& control = {});

// run_workers over one session per renderer, set up side by side (Renderer::begin, each device's
// wavefront sized for its memory and at most max_chunk_samples). Set settings.paths no larger
// than a chunk, or give max_chunk_samples.
SplitResult render_split(const std::vector<Renderer*>& renderers, const RenderSettings& settings,
                         const Camera& camera, ChunkSource& source, ChunkSink& sink,
                         const SplitControl& control = {});

}  // namespace swell
