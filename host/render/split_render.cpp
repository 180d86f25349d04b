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
      : source_(source), stop_(stop), devices_(devices) {}

  // Blocks until every device has set up (or failed to); the last to arrive calls `on_started`.
  void arrive(const std::function<void()>& on_started) {
    std::unique_lock lock(mutex_);
    if (++arrived_ == devices_ && on_started) on_started();
    work_.notify_all();
    work_.wait(lock, [&] { return arrived_ == devices_; });
  }

  // Polled by the workers after every batch (and only then, as the batch loop of one device
  // polls it): a stop it reports holds for every worker from then on.
  bool stop_requested() {
    if (stopped()) return true;
    if (stop_ && stop_()) stop_flag_ = true;
    return stop_flag_;
  }
  bool stopped() const { return fatal_flag_ || stop_flag_; }

  // The next chunk, or nothing when there is none and none in flight could come back (or when
  // the render stops). A source with nothing now while chunks are in flight elsewhere is asked
  // again when one of them is finished or given back. Exceptions of the source propagate.
  // With wait false, nothing now means nothing (before the set-up barrier, where waiting for
  // the chunks of devices held at the barrier would never end).
  std::optional<SampleChunk> take(bool wait = true) {
    std::unique_lock lock(mutex_);
    for (;;) {
      if (stopped()) return std::nullopt;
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
    work_.notify_all();
  }

  // The first exception of the source, the sink or the caller: every device stops.
  void fail(std::exception_ptr error) {
    std::lock_guard lock(mutex_);
    if (!fatal_) fatal_ = error;
    fatal_flag_ = true;
    work_.notify_all();
  }

  std::exception_ptr fatal() const { return fatal_; }

 private:
  std::mutex mutex_;
  std::condition_variable work_;
  ChunkSource& source_;
  const std::function<bool()>& stop_;
  const size_t devices_;
  size_t arrived_ = 0;    // at the set-up barrier
  size_t in_flight_ = 0;  // chunks taken and not yet released
  std::exception_ptr fatal_;
  std::atomic<bool> fatal_flag_ = false;
  std::atomic<bool> stop_flag_ = false;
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

namespace {

// What one worker did: its chunks and kernel rows, when it started its first chunk and finished
// its last (not when it stopped waiting for the others' last chunks), and how it failed.
struct WorkerRun {
  std::optional<Clock::time_point> started;
  Clock::time_point finished;
  std::exception_ptr error;
};

// Renders the chunk with the worker's session, then hands it to the sink. False when the worker
// must stop: the render stopped mid-chunk, or the device failed (both give the chunk back; a
// failure is in share.error and run.error).
bool render_chunk(const Worker& worker, const SampleChunk& chunk, ChunkSink& sink,
                  const std::function<bool()>& poll, DeviceShare& share, WorkerRun& run,
                  Coordinator& coordinator) {
  Renderer::Session& session = *worker.session;
  std::optional<Film> film;
  bool finished = false;
  try {
    if (sink.in_place()) {
      finished = session.accumulate_range(chunk.first, chunk.count, poll);
    } else {
      film = session.render_range(chunk.first, chunk.count, poll);
      finished = film.has_value();
    }
  } catch (const std::exception& e) {
    share.error = describe(e);
    run.error = std::current_exception();
  }
  if (!finished) {  // stopped mid-chunk, or failed: the chunk is unfinished
    coordinator.release(chunk, true);
    run.finished = Clock::now();
    return false;
  }
  try {
    if (sink.in_place()) {
      sink.add_in_place(chunk, [&] { return session.read_film(); });
    } else {
      sink.add(chunk, *film);
    }
  } catch (...) {
    coordinator.fail(std::current_exception());
    coordinator.release(chunk, true);
    return false;
  }
  ++share.chunks;
  coordinator.release(chunk, false);
  run.finished = Clock::now();
  return true;
}

// One worker's thread: its first chunk before the set-up barrier, then chunks until none is left.
void work(const Worker& worker, ChunkSink& sink, const SplitControl& control,
          Coordinator& coordinator, DeviceShare& share, WorkerRun& run) {
  share.index = worker.info->index;
  share.device = worker.info->name;
  share.stats.device = worker.info->name;
  share.error = worker.setup_error;
  // Each worker takes its first chunk before the barrier, so every device gets one even when
  // another could render them all before this one's thread wakes up.
  std::optional<SampleChunk> first;
  bool take_more = worker.session != nullptr;
  if (take_more) {
    try {
      first = coordinator.take(false);  // nothing: ask again after the barrier, waiting
    } catch (...) {
      coordinator.fail(std::current_exception());
      take_more = false;
    }
  }
  coordinator.arrive(control.on_started);
  const bool inject =
      control.inject_failure && control.inject_failure->device_index == worker.info->index;
  auto poll = [&] {
    if (inject && share.chunks == control.inject_failure->after_chunks) {
      throw cl::Error(CL_OUT_OF_RESOURCES, "SWELL_TEST_FAIL_DEVICE (test hook)");
    }
    return coordinator.stop_requested();
  };
  while (take_more) {
    std::optional<SampleChunk> chunk;
    try {
      chunk = first ? std::exchange(first, std::nullopt) : coordinator.take();
    } catch (...) {
      coordinator.fail(std::current_exception());
      break;
    }
    if (!chunk) break;
    if (!run.started) run.started = Clock::now();
    take_more = render_chunk(worker, *chunk, sink, poll, share, run, coordinator);
  }
  if (worker.session) share.stats = worker.session->stats();
  share.stats.wall_s =
      run.started ? std::chrono::duration<double>(run.finished - *run.started).count() : 0.0;
}

// The workers' shares, warnings and span into one result; throws when every worker failed.
SplitResult gather(const std::vector<Worker>& workers, std::vector<DeviceShare>& shares,
                   const std::vector<WorkerRun>& runs, bool in_place) {
  SplitResult result;
  std::optional<Clock::time_point> first_start, last_finish;
  std::string errors;
  size_t failed = 0;
  for (size_t i = 0; i < workers.size(); ++i) {
    const DeviceShare& d = shares[i];
    if (workers[i].session) {
      for (const std::string& w : workers[i].session->warnings()) result.warnings.push_back(w);
    }
    result.chunks += d.chunks;
    result.samples += d.stats.samples;
    if (runs[i].started) {
      if (!first_start || *runs[i].started < *first_start) first_start = runs[i].started;
      if (!last_finish || runs[i].finished > *last_finish) last_finish = runs[i].finished;
    }
    if (d.error.empty()) continue;
    ++failed;
    const std::string name = "device " + std::to_string(d.index) + " (" + d.device + ")";
    errors += (errors.empty() ? "" : "; ") + name + ": " + d.error;
    result.warnings.push_back(
        !workers[i].session ? name + " could not set up the render and took no part: " + d.error
                            : name + " failed after " + std::to_string(d.chunks) + " chunks: " +
                                  d.error + "; its chunk in flight went back to the other devices");
  }
  if (failed == workers.size()) {
    // The one device of Renderer::render fails as itself, with the error it raised.
    if (in_place && runs[0].error) std::rethrow_exception(runs[0].error);
    throw Error("every device failed: " + errors);
  }
  if (first_start) {
    result.wall_s = std::chrono::duration<double>(*last_finish - *first_start).count();
  }
  result.devices = std::move(shares);
  return result;
}

}  // namespace

SplitResult run_workers(const std::vector<Worker>& workers, ChunkSource& source, ChunkSink& sink,
                        const SplitControl& control) {
  if (sink.in_place() && workers.size() != 1) {
    throw Error("a film kept on the device takes exactly one worker");
  }
  std::vector<DeviceShare> shares(workers.size());
  std::vector<WorkerRun> runs(workers.size());
  Coordinator coordinator(source, control.stop_requested, workers.size());
  if (workers.size() == 1) {  // one device: its loop on this thread
    work(workers[0], sink, control, coordinator, shares[0], runs[0]);
  } else {
    std::vector<std::thread> threads;
    threads.reserve(workers.size());
    for (size_t i = 0; i < workers.size(); ++i) {
      threads.emplace_back(
          [&, i] { work(workers[i], sink, control, coordinator, shares[i], runs[i]); });
    }
    for (std::thread& t : threads) t.join();
  }
  if (coordinator.fatal()) std::rethrow_exception(coordinator.fatal());
  return gather(workers, shares, runs, sink.in_place());
}

SplitResult render_split(const std::vector<Renderer*>& renderers, const RenderSettings& settings,
                         const Camera& camera, ChunkSource& source, ChunkSink& sink,
                         const SplitControl& control) {
  RenderSettings sized = settings;
  if (control.max_chunk_samples > 0) {
    sized.paths = static_cast<size_t>(std::min<uint64_t>(sized.paths, control.max_chunk_samples));
  }
  RenderControl memory;
  memory.device_memory_limit = control.device_memory_limit;
  memory.host_bytes = control.host_bytes;
  // Each device sets up its session on a thread of its own: each set-up is mostly the driver
  // compiling work-group functions on one core.
  std::vector<std::optional<Renderer::Session>> sessions(renderers.size());
  std::vector<Worker> workers(renderers.size());
  {
    std::vector<std::thread> setups;
    for (size_t i = 0; i < renderers.size(); ++i) {
      workers[i].info = &renderers[i]->device().info;
      setups.emplace_back([&, i] {
        try {
          sessions[i].emplace(renderers[i]->begin(sized, camera, memory));
          workers[i].session = &*sessions[i];
        } catch (const std::exception& e) {
          workers[i].setup_error = describe(e);
        }
      });
    }
    for (std::thread& t : setups) t.join();
  }
  return run_workers(workers, source, sink, control);
}

}  // namespace swell
