// What a render does as its samples come in, whatever renders them: progress, snapshots,
// periodic checkpoints, the time limit and the stop request. Every driver (one device, several
// devices, the ranks of an MPI job) runs the same workers over the same chunks (split_render.h);
// the film of the samples summed in sample order so far (its prefix) grows chunk by chunk, and
// PolicyRunner applies these policies to it, in one place.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <vector>

#include "render/film.h"

namespace swell {

struct RenderPolicies {
  // After every step of the prefix: the samples done, the total, seconds since the render started
  // (after the devices' set-up).
  std::function<void(uint64_t done, uint64_t total, double elapsed_s)> on_progress;
  // Polled after every batch of every device; true stops each after its batch in flight.
  std::function<bool()> stop_requested;
  double time_limit_s = 0.0;  // > 0: stop after the batch that crosses this many seconds
  // Total sample counts (ascending) at which the chunks end and on_snapshot receives the film:
  // with N pixels, count k * N is exactly k samples per pixel.
  std::vector<uint64_t> snapshot_at;
  std::function<void(const Film& film, uint64_t done, double elapsed_s)> on_snapshot;
  // > 0: the first time the prefix grows after each such interval, on_checkpoint receives it.
  double checkpoint_interval_s = 0.0;
  std::function<void(const FilmPrefix& prefix)> on_checkpoint;
};

// The policies over one render's prefix. Thread-safe: several device threads may report at once.
class PolicyRunner {
 public:
  // A render of samples [first, total): the prefix starts at `first` (a resumed checkpoint's).
  PolicyRunner(const RenderPolicies& policies, uint64_t first, uint64_t total);

  // The render's clock starts (every device has set up).
  void start();
  double elapsed_s() const;

  // Whether the workers should stop after their batch in flight: a stop request, or the time
  // limit crossed.
  bool stop_due() const;

  // The prefix now holds `done` samples; `prefix` reads its film (called at most once, and only
  // when a snapshot or a checkpoint needs it). Runs the snapshot that ends there, progress, and a
  // checkpoint when one is due.
  void advance(uint64_t done, const std::function<FilmPrefix()>& prefix);

  // A checkpoint now (a stop), when the policies write them.
  void checkpoint(const FilmPrefix& prefix);

  uint64_t samples_done() const;

 private:
  const RenderPolicies& policies_;
  const uint64_t total_;
  // When start() was called, in steady-clock nanoseconds (-1: not yet); atomic, so that the stop
  // polls after every batch never wait for a policy in progress.
  std::atomic<int64_t> start_ns_{-1};
  mutable std::mutex mutex_;
  uint64_t done_ = 0;
  size_t next_snapshot_ = 0;
  double last_checkpoint_s_ = 0.0;
};

}  // namespace swell
