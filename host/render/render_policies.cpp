#include "render/render_policies.h"

#include <chrono>

namespace swell {

PolicyRunner::PolicyRunner(const RenderPolicies& policies, uint64_t first, uint64_t total)
    : policies_(policies), total_(total), done_(first) {
  // Snapshots the resumed samples already passed are not written again.
  while (next_snapshot_ < policies_.snapshot_at.size() &&
         policies_.snapshot_at[next_snapshot_] <= first) {
    ++next_snapshot_;
  }
}

namespace {

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

void PolicyRunner::start() {
  start_ns_ = now_ns();
}

double PolicyRunner::elapsed_s() const {
  const int64_t start = start_ns_.load();
  return start < 0 ? 0.0 : 1e-9 * static_cast<double>(now_ns() - start);
}

bool PolicyRunner::stop_due() const {
  if (policies_.stop_requested && policies_.stop_requested()) return true;
  return policies_.time_limit_s > 0.0 && elapsed_s() >= policies_.time_limit_s;
}

void PolicyRunner::advance(uint64_t done, const std::function<FilmPrefix()>& prefix) {
  const double elapsed = elapsed_s();
  std::lock_guard lock(mutex_);
  if (done <= done_) return;
  done_ = done;
  std::optional<FilmPrefix> film;
  auto read = [&]() -> const FilmPrefix& {
    if (!film) film = prefix();
    return *film;
  };
  const std::vector<uint64_t>& snapshots = policies_.snapshot_at;
  while (next_snapshot_ < snapshots.size() && snapshots[next_snapshot_] < done) ++next_snapshot_;
  if (next_snapshot_ < snapshots.size() && snapshots[next_snapshot_] == done) {
    ++next_snapshot_;
    if (policies_.on_snapshot) policies_.on_snapshot(read().film, done, elapsed);
  }
  if (policies_.on_progress) policies_.on_progress(done, total_, elapsed);
  if (policies_.checkpoint_interval_s > 0.0 && policies_.on_checkpoint && done < total_ &&
      elapsed - last_checkpoint_s_ >= policies_.checkpoint_interval_s) {
    policies_.on_checkpoint(read());
    last_checkpoint_s_ = elapsed;
  }
}

void PolicyRunner::checkpoint(const FilmPrefix& prefix) {
  std::lock_guard lock(mutex_);
  if (policies_.on_checkpoint) policies_.on_checkpoint(prefix);
}

uint64_t PolicyRunner::samples_done() const {
  std::lock_guard lock(mutex_);
  return done_;
}

}  // namespace swell
