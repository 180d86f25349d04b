// Chunks of the sample index space, for renders split across devices and machines.
//
// A sample's random numbers depend only on its global index (pixel = index mod pixels, sample =
// index / pixels), so any split of [first, total) renders the same samples. A render that is
// split cuts the index space into fixed chunks (ChunkPlan); workers pull chunks as they finish
// (ChunkQueue), so a fast device does more; each chunk's film comes back on its own and
// FilmAssembler adds the chunk films in chunk order, whatever order they arrive in. The image is
// then the same from run to run for any split, and the films summed so far in order are always a
// prefix of the index space: exactly what a checkpoint holds.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <vector>

#include "render/film.h"

namespace swell {

// One chunk: samples [first, first + count) of the global index space, the index-th chunk.
struct SampleChunk {
  uint64_t index = 0;
  uint64_t first = 0;
  uint64_t count = 0;
};

// The fixed cut of [first, total) into chunks of `chunk_samples`. A chunk also ends at each of
// `cuts` (ascending sample counts: a render's snapshots), and the next starts there; the last
// chunk before a cut, and the last of all, may be shorter.
struct ChunkPlan {
  uint64_t first = 0;
  uint64_t total = 0;
  uint64_t chunk_samples = 0;
  std::vector<uint64_t> cuts;

  uint64_t chunks() const;
  SampleChunk chunk(uint64_t index) const;
};

// Where a worker gets its next chunk: a local queue (ChunkQueue), or rank 0 over MPI.
class ChunkSource {
 public:
  virtual ~ChunkSource() = default;
  // The next chunk to render, or nothing when every chunk is handed out.
  virtual std::optional<SampleChunk> next() = 0;
  // A chunk a worker took but could not finish (its device failed): someone else renders it.
  virtual void give_back(const SampleChunk& chunk) = 0;
};

// Where a worker puts a finished chunk's film.
class ChunkSink {
 public:
  virtual ~ChunkSink() = default;
  virtual void add(const SampleChunk& chunk, const Film& film) = 0;
  // True for the film of one device (render_loop.h): its worker renders every chunk on top of the
  // ones before in the device's film, and hands over a way to read that film instead of the
  // chunk's own (add_in_place), so one device adds its samples in float as a single run does.
  virtual bool in_place() const { return false; }
  virtual void add_in_place(const SampleChunk& /*chunk*/,
                            const std::function<Film()>& /*read_film*/) {}
};

// The chunks of a plan, handed out in order to any number of threads; chunks given back are
// handed out again before new ones. stop() makes next() return nothing from then on.
class ChunkQueue : public ChunkSource {
 public:
  explicit ChunkQueue(const ChunkPlan& plan);
  std::optional<SampleChunk> next() override;
  void give_back(const SampleChunk& chunk) override;
  void stop();
  const ChunkPlan& plan() const { return plan_; }

 private:
  std::mutex mutex_;
  ChunkPlan plan_;
  uint64_t next_index_ = 0;
  std::deque<SampleChunk> returned_;
  bool stopped_ = false;
};

// The sum of chunk films in chunk order, in double precision: a film that arrives early waits
// until every chunk before it is in. Thread-safe.
class FilmAssembler : public ChunkSink {
 public:
  // Starts from `start` (a checkpoint's film of the plan's first `plan.first` samples, or an
  // empty film of the image's size).
  FilmAssembler(const ChunkPlan& plan, const Film& start);
  // Starts from the double sums (four per pixel, then kAovFloatsPerPixel per pixel with AOVs) a
  // split render's checkpoint keeps, so that a resumed split render sums exactly as one run
  // straight through.
  FilmAssembler(const ChunkPlan& plan, int width, int height, std::vector<double> sums,
                std::vector<uint32_t> counts);
  // Throws swell::Error when the film has the wrong size or the chunk was already added.
  void add(const SampleChunk& chunk, const Film& film) override;

  // The samples summed in order so far: plan.first plus every chunk before the first missing one.
  uint64_t samples_done() const;
  bool complete() const;
  // The film of samples_done() samples, rounded to float (for outputs and checkpoints).
  Film film() const;
  // The double sums of that film: four per pixel (RGB and rays), then its AOV sums.
  std::vector<double> sums() const;

  // samples_done(), film() and sums() taken together under one lock, so that they agree (for a
  // checkpoint written while chunks keep arriving).
  using Prefix = FilmPrefix;
  Prefix prefix() const;

  // Blocks until samples_done() changes from `seen` or the assembler is complete; returns it.
  uint64_t wait_for_progress(uint64_t seen) const;

 private:
  // The caller holds mutex_.
  void add_in_order(const Film& film);
  uint64_t done_locked() const;
  Film film_locked() const;

  mutable std::mutex mutex_;
  mutable std::condition_variable progress_;
  ChunkPlan plan_;
  int width_ = 0, height_ = 0;
  bool aovs_ = false;
  // The film's sums (4 per pixel), then with AOVs its AOV sums (kAovFloatsPerPixel per pixel).
  std::vector<double> sum_;
  std::vector<uint32_t> count_;
  uint64_t next_index_ = 0;           // the first chunk not yet summed
  std::map<uint64_t, Film> waiting_;  // chunks that came before their turn
};

}  // namespace swell
