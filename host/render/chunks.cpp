#include "render/chunks.h"

#include <algorithm>
#include <string>

#include "core/error.h"

namespace swell {

namespace {

uint64_t chunks_in(uint64_t samples, uint64_t chunk_samples) {
  return (samples + chunk_samples - 1) / chunk_samples;
}

}  // namespace

// The plan is a run of segments, [first, cut 1), [cut 1, cut 2), ... [last cut, total), each cut
// into whole chunks from its start; cuts outside (first, total) end no segment.
uint64_t ChunkPlan::chunks() const {
  if (total <= first || chunk_samples == 0) return 0;
  uint64_t n = 0, start = first;
  for (uint64_t cut : cuts) {
    if (cut <= start || cut >= total) continue;
    n += chunks_in(cut - start, chunk_samples);
    start = cut;
  }
  return n + chunks_in(total - start, chunk_samples);
}

SampleChunk ChunkPlan::chunk(uint64_t index) const {
  SampleChunk c;
  c.index = index;
  uint64_t start = first, skip = index;
  for (uint64_t cut : cuts) {
    if (cut <= start || cut >= total) continue;
    const uint64_t in_segment = chunks_in(cut - start, chunk_samples);
    if (skip < in_segment) {
      c.first = start + skip * chunk_samples;
      c.count = std::min(chunk_samples, cut - c.first);
      return c;
    }
    skip -= in_segment;
    start = cut;
  }
  c.first = start + skip * chunk_samples;
  c.count = std::min(chunk_samples, total - c.first);
  return c;
}

ChunkQueue::ChunkQueue(const ChunkPlan& plan) : plan_(plan) {}

std::optional<SampleChunk> ChunkQueue::next() {
  std::lock_guard lock(mutex_);
  if (stopped_) return std::nullopt;
  if (!returned_.empty()) {
    SampleChunk c = returned_.front();
    returned_.pop_front();
    return c;
  }
  if (next_index_ >= plan_.chunks()) return std::nullopt;
  return plan_.chunk(next_index_++);
}

void ChunkQueue::give_back(const SampleChunk& chunk) {
  std::lock_guard lock(mutex_);
  returned_.push_back(chunk);
}

void ChunkQueue::stop() {
  std::lock_guard lock(mutex_);
  stopped_ = true;
}

FilmAssembler::FilmAssembler(const ChunkPlan& plan, const Film& start)
    : plan_(plan),
      width_(start.width),
      height_(start.height),
      aovs_(start.has_aovs()),
      sum_(start.sum.begin(), start.sum.end()),
      count_(start.count) {
  sum_.insert(sum_.end(), start.aov.begin(), start.aov.end());
}

FilmAssembler::FilmAssembler(const ChunkPlan& plan, int width, int height, std::vector<double> sums,
                             std::vector<uint32_t> counts)
    : plan_(plan),
      width_(width),
      height_(height),
      sum_(std::move(sums)),
      count_(std::move(counts)) {
  const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
  aovs_ = sum_.size() == (4 + kAovFloatsPerPixel) * pixels;
  if ((sum_.size() != 4 * pixels && !aovs_) || count_.size() != pixels) {
    throw Error("the sums to assemble from do not match a " + std::to_string(width) + "x" +
                std::to_string(height) + " film");
  }
}

void FilmAssembler::add(const SampleChunk& chunk, const Film& film) {
  std::lock_guard lock(mutex_);
  if (film.width != width_ || film.height != height_) {
    throw Error("the film of chunk " + std::to_string(chunk.index) + " is " +
                std::to_string(film.width) + "x" + std::to_string(film.height) + ", not " +
                std::to_string(width_) + "x" + std::to_string(height_));
  }
  if (chunk.index >= plan_.chunks() || chunk.index < next_index_ || waiting_.count(chunk.index)) {
    throw Error("chunk " + std::to_string(chunk.index) + " was added twice or is not in the plan");
  }
  if (film.has_aovs() != aovs_) {
    throw Error("the film of chunk " + std::to_string(chunk.index) +
                (aovs_ ? " has no AOVs, where the render's has"
                       : " has AOVs, where the render's has none"));
  }
  if (chunk.index != next_index_) {
    waiting_.emplace(chunk.index, film);
    return;
  }
  add_in_order(film);
  // The chunks that were waiting for this one.
  for (auto it = waiting_.begin(); it != waiting_.end() && it->first == next_index_;
       it = waiting_.erase(it)) {
    add_in_order(it->second);
  }
  progress_.notify_all();
}

void FilmAssembler::add_in_order(const Film& film) {
  // The film's sums, then its AOV sums, as sum_ holds them.
  const size_t n = film.sum.size();
  for (size_t i = 0; i < n; ++i) sum_[i] += static_cast<double>(film.sum[i]);
  for (size_t i = 0; i < film.aov.size(); ++i) sum_[n + i] += static_cast<double>(film.aov[i]);
  for (size_t p = 0; p < count_.size(); ++p) count_[p] += film.count[p];
  ++next_index_;
}

uint64_t FilmAssembler::done_locked() const {
  return next_index_ >= plan_.chunks() ? std::max(plan_.first, plan_.total)
                                       : plan_.chunk(next_index_).first;
}

uint64_t FilmAssembler::samples_done() const {
  std::lock_guard lock(mutex_);
  return done_locked();
}

bool FilmAssembler::complete() const {
  std::lock_guard lock(mutex_);
  return next_index_ >= plan_.chunks();
}

Film FilmAssembler::film_locked() const {
  Film f(width_, height_, aovs_);
  const size_t n = f.sum.size();
  for (size_t i = 0; i < n; ++i) f.sum[i] = static_cast<float>(sum_[i]);
  for (size_t i = 0; i < f.aov.size(); ++i) f.aov[i] = static_cast<float>(sum_[n + i]);
  f.count = count_;
  return f;
}

Film FilmAssembler::film() const {
  std::lock_guard lock(mutex_);
  return film_locked();
}

FilmAssembler::Prefix FilmAssembler::prefix() const {
  std::lock_guard lock(mutex_);
  return Prefix{done_locked(), film_locked(), sum_};
}

std::vector<double> FilmAssembler::sums() const {
  std::lock_guard lock(mutex_);
  return sum_;
}

uint64_t FilmAssembler::wait_for_progress(uint64_t seen) const {
  std::unique_lock lock(mutex_);
  progress_.wait(lock, [&] { return done_locked() != seen || next_index_ >= plan_.chunks(); });
  return done_locked();
}

}  // namespace swell
