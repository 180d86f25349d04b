#include "render/split_render.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>

#include "core/error.h"

namespace swell {
namespace {

using Clock = std::chrono::steady_clock;

// "clEnqueueNDRangeKernel: CL_OUT_OF_RESOURCES" for an OpenCL error, the message otherwise.
std::string describe(const std::exception& e) {
  if (const auto* cl_error = dynamic_cast<const cl::Error*>(&e)) {
    return std::string(cl_error->what()) + ": " + cl_error_name(cl_error->err());
  }
  return e.what();
}

// What the device threads share: the source (one request at a time, so that a chunk given back
// by a failing device is never missed by a device about to give up), the chunks in flight, the
// set-up barrier and the first error of the source, the sink or the caller.
class Coordinator {
 public:
  Coordinator(ChunkSource& source, const std::function<bool()>& stop, size_t devices)
      : source_(source), stop_(stop), devices_(devices), alive_(devices) {}

  // Blocks until every device has set up (or failed to); the last to arrive calls `on_started`.
  void arrive(const std::function<void()>& on_started) {
    std::unique_lock lock(mutex_);
    if (++arrived_ == devices_ && on_started) on_started();
    work_.notify_all();
    work_.wait(lock, [&] { return arrived_ == devices_; });
  }

  bool stop_requested() {
    if (fatal_flag_) return true;
    return stop_ && stop_();
  }

  // The next chunk, or nothing when there is none and none in flight could come back (or when
  // the render stops). A source with nothing now while chunks are in flight elsewhere is asked
  // again when one of them is finished or given back. Exceptions of the source propagate.
  // With wait false, nothing now means nothing (before the set-up barrier, where waiting for
  // the chunks of devices held at the barrier would never end).
  std::optional<SampleChunk> take(bool wait = true) {
    std::unique_lock lock(mutex_);
    for (;;) {
      if (stop_requested()) return std::nullopt;
      std::optional<SampleChunk> chunk = source_.next();
      if (chunk) {
        ++in_flight_;
        return chunk;
      }
      if (in_flight_ == 0 || !wait) return std::nullopt;
      work_.wait(lock);
    }
  }

  // A chunk taken is done with: finished, or (give_back) unfinished and back in the source.
  void release(const SampleChunk& chunk, bool give_back) {
    std::lock_guard lock(mutex_);
    if (give_back) source_.give_back(chunk);
    --in_flight_;
    ++events_;
    work_.notify_all();
    monitor_.notify_all();
  }

  // The first exception of the source, the sink or the caller: every device stops.
  void fail(std::exception_ptr error) {
    std::lock_guard lock(mutex_);
    if (!fatal_) fatal_ = error;
    fatal_flag_ = true;
    work_.notify_all();
  }

  void exit() {
    std::lock_guard lock(mutex_);
    --alive_;
    ++events_;
    work_.notify_all();
    monitor_.notify_all();
  }

  // On the calling thread until every device is done: `on_wake` after every chunk released and
  // at least every `interval` seconds.
  void monitor(const std::function<void()>& on_wake, double interval) {
    std::unique_lock lock(mutex_);
    while (alive_ > 0) {
      const uint64_t seen = events_;
      monitor_.wait_for(lock, std::chrono::duration<double>(interval),
                        [&] { return events_ != seen || alive_ == 0; });
      if (!on_wake) continue;
      lock.unlock();
      try {
        on_wake();
      } catch (...) {
        fail(std::current_exception());
      }
      lock.lock();
    }
  }

  std::exception_ptr fatal() const { return fatal_; }

 private:
  std::mutex mutex_;
  std::condition_variable work_, monitor_;
  ChunkSource& source_;
  const std::function<bool()>& stop_;
  const size_t devices_;
  size_t alive_;          // device threads not yet done
  size_t arrived_ = 0;    // at the set-up barrier
  size_t in_flight_ = 0;  // chunks taken and not yet released
  uint64_t events_ = 0;   // chunks released and devices done, for the monitor
  std::exception_ptr fatal_;
  std::atomic<bool> fatal_flag_ = false;
};

}  // namespace

std::optional<InjectedFailure> injected_failure_from_environment() {
  const char* value = std::getenv("SWELL_TEST_FAIL_DEVICE");
  if (value == nullptr || *value == '\0') return std::nullopt;
  const std::string text = value;
  const size_t colon = text.find(':');
  auto all_digits = [](const std::string& s) {
    return !s.empty() &&
           std::all_of(s.begin(), s.end(), [](unsigned char c) { return c >= '0' && c <= '9'; });
  };
  if (colon == std::string::npos || !all_digits(text.substr(0, colon)) ||
      !all_digits(text.substr(colon + 1)) || colon > 6 || text.size() - colon > 12) {
    throw Error("SWELL_TEST_FAIL_DEVICE=" + text +
                ": expected <device index>:<chunks> (a test hook that makes a device fail)");
  }
  InjectedFailure failure;
  failure.device_index = std::stoi(text.substr(0, colon));
  failure.after_chunks = std::stoull(text.substr(colon + 1));
  return failure;
}

SplitResult render_split(const std::vector<Renderer*>& renderers, const RenderSettings& settings,
                         const Camera& camera, ChunkSource& source, ChunkSink& sink,
                         const SplitControl& control) {
  SplitResult result;
  result.devices.resize(renderers.size());
  std::vector<std::vector<std::string>> setup_warnings(renderers.size());
  std::vector<std::optional<Clock::time_point>> started(renderers.size());
  // When each device started its first chunk and finished its last (not when it stopped waiting
  // for the others' last chunks).
  std::vector<Clock::time_point> finished(renderers.size());
  std::vector<char> session_ok(renderers.size(), 0);  // char: each thread writes its own
  Coordinator coordinator(source, control.stop_requested, renderers.size());
  RenderSettings sized = settings;
  if (control.max_chunk_samples > 0) {
    sized.paths = static_cast<size_t>(std::min<uint64_t>(sized.paths, control.max_chunk_samples));
  }

  auto work = [&](size_t i) {
    const DeviceInfo& info = renderers[i]->device().info;
    DeviceShare& share = result.devices[i];
    share.index = info.index;
    share.device = info.name;
    share.stats.device = info.name;
    std::optional<Renderer::Session> session;
    try {
      RenderControl memory;
      memory.device_memory_limit = control.device_memory_limit;
      session.emplace(renderers[i]->begin(sized, camera, memory));
      setup_warnings[i] = session->warnings();
      session_ok[i] = true;
    } catch (const std::exception& e) {
      share.error = describe(e);
    }
    // Each device takes its first chunk before the barrier, so every device gets one even when
    // another could render them all before this one's thread wakes up.
    std::optional<SampleChunk> first;
    bool take_more = session.has_value();
    if (session) {
      try {
        first = coordinator.take(false);  // nothing: ask again after the barrier, waiting
      } catch (...) {
        coordinator.fail(std::current_exception());
        take_more = false;
      }
    }
    coordinator.arrive(control.on_started);
    const bool inject =
        control.inject_failure && control.inject_failure->device_index == info.index;
    while (take_more) {
      std::optional<SampleChunk> chunk;
      try {
        chunk = first ? std::exchange(first, std::nullopt) : coordinator.take();
      } catch (...) {
        coordinator.fail(std::current_exception());
        break;
      }
      if (!chunk) break;
      if (!started[i]) started[i] = Clock::now();
      std::optional<Film> film;
      try {
        film = session->render_range(chunk->first, chunk->count, [&] {
          if (inject && share.chunks == control.inject_failure->after_chunks) {
            throw cl::Error(CL_OUT_OF_RESOURCES, "SWELL_TEST_FAIL_DEVICE (test hook)");
          }
          return coordinator.stop_requested();
        });
      } catch (const std::exception& e) {
        share.error = describe(e);
        coordinator.release(*chunk, true);
        finished[i] = Clock::now();
        break;
      }
      if (!film) {  // stopped mid-chunk: the chunk is unfinished
        coordinator.release(*chunk, true);
        finished[i] = Clock::now();
        break;
      }
      try {
        sink.add(*chunk, *film);
      } catch (...) {
        coordinator.fail(std::current_exception());
        coordinator.release(*chunk, true);
        break;
      }
      ++share.chunks;
      coordinator.release(*chunk, false);
      finished[i] = Clock::now();
    }
    if (session) share.stats = session->stats();
    share.stats.wall_s =
        started[i] ? std::chrono::duration<double>(finished[i] - *started[i]).count() : 0.0;
    coordinator.exit();
  };

  std::vector<std::thread> threads;
  threads.reserve(renderers.size());
  for (size_t i = 0; i < renderers.size(); ++i) threads.emplace_back(work, i);
  coordinator.monitor(control.on_wake, control.wake_interval_s);
  for (std::thread& t : threads) t.join();
  if (coordinator.fatal()) std::rethrow_exception(coordinator.fatal());

  std::optional<Clock::time_point> first_start, last_finish;
  std::string errors;
  size_t failed = 0;
  for (size_t i = 0; i < renderers.size(); ++i) {
    const DeviceShare& d = result.devices[i];
    for (const std::string& w : setup_warnings[i]) result.warnings.push_back(w);
    result.chunks += d.chunks;
    result.samples += d.stats.samples;
    if (started[i]) {
      if (!first_start || *started[i] < *first_start) first_start = started[i];
      if (!last_finish || finished[i] > *last_finish) last_finish = finished[i];
    }
    if (d.error.empty()) continue;
    ++failed;
    const std::string name = "device " + std::to_string(d.index) + " (" + d.device + ")";
    errors += (errors.empty() ? "" : "; ") + name + ": " + d.error;
    result.warnings.push_back(
        !session_ok[i] ? name + " could not set up the render and took no part: " + d.error
                       : name + " failed after " + std::to_string(d.chunks) + " chunks: " +
                             d.error + "; its chunk in flight went back to the other devices");
  }
  if (failed == renderers.size()) throw Error("every device failed: " + errors);
  if (first_start) {
    result.wall_s = std::chrono::duration<double>(*last_finish - *first_start).count();
  }
  return result;
}

}  // namespace swell
