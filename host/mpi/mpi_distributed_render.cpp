#include <mpi.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/stop_signal.h"
#include "mpi/distributed_render.h"
#include "mpi/film_message.h"
#include "mpi/rank_render.h"
#include "render/render_loop.h"

namespace swell::mpi {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Message tags. Worker -> rank 0: request, film, give_back, done. Rank 0 -> worker: chunk (the
// answer to a request), stop (stop after the batch in flight), finish (the answer to done).
enum Tag : int {
  kRequest = 1,
  kChunk = 2,
  kFilm = 3,
  kGiveBack = 4,
  kDone = 5,
  kFinish = 6,
  kStop = 7,
};

// Open MPI's blocking receives poll in a loop, which on a node shared with rendering threads
// would take a core from them; waiting is done by probing and sleeping instead. A sleep of
// 200 us adds at most that to a chunk request, against chunks that take seconds.
constexpr auto kPollSleep = std::chrono::microseconds(200);

bool probe(int source, int tag, MPI_Status& status) {
  int flag = 0;
  MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, &status);
  return flag != 0;
}

void send_empty(int to, int tag) {
  MPI_Send(nullptr, 0, MPI_BYTE, to, tag, MPI_COMM_WORLD);
}

void receive_empty(const MPI_Status& st) {
  MPI_Recv(nullptr, 0, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
}

std::vector<unsigned char> receive_bytes(const MPI_Status& st) {
  int n = 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  std::vector<unsigned char> bytes(static_cast<size_t>(n));
  MPI_Recv(bytes.data(), n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return bytes;
}

// A chunk on the wire: {has, index, first, count}.
void send_chunk(int to, int tag, const std::optional<SampleChunk>& c) {
  uint64_t w[4] = {c ? 1u : 0u, c ? c->index : 0, c ? c->first : 0, c ? c->count : 0};
  MPI_Send(w, 4, MPI_UINT64_T, to, tag, MPI_COMM_WORLD);
}

std::optional<SampleChunk> receive_chunk(const MPI_Status& st) {
  uint64_t w[4] = {};
  MPI_Recv(w, 4, MPI_UINT64_T, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  if (!w[0]) return std::nullopt;
  return SampleChunk{w[1], w[2], w[3]};
}

// Timings of one kind of exchange, for the stats JSON.
struct Exchanges {
  uint64_t count = 0;
  uint64_t bytes = 0;
  double seconds = 0.0;
  double max_s = 0.0;
  void add(uint64_t b, double s) {
    ++count;
    bytes += b;
    seconds += s;
    max_s = std::max(max_s, s);
  }
  nlohmann::json json() const {
    return {{"count", count},
            {"bytes", bytes},
            {"seconds", seconds},
            {"mean_ms", count ? 1e3 * seconds / static_cast<double>(count) : 0.0},
            {"max_ms", 1e3 * max_s}};
  }
};

// The row of one rank in the report: its devices' statistics, its chunks and its exchanges.
nlohmann::json rank_row(const Job& job, const RankWork& work, const Exchanges& requests,
                        const Exchanges& films) {
  nlohmann::json row = rank_stats_json(work);
  row["rank"] = job.rank();
  row["host"] = job.host();
  row["chunks"] = work.split.chunks;
  row["busy_s"] = work.stats.wall_s;
  row["chunk_requests"] = requests.json();
  row["films_sent"] = films.json();
  row["warnings"] = work.split.warnings;
  return row;
}

// --- the other ranks -------------------------------------------------------------------------

// A worker's line to rank 0. Every exchange is a request and its answer, so they are made one at
// a time; a stop from rank 0 may come in between and is remembered.
class Link : public ChunkSource, public ChunkSink {
 public:
  // SWELL_TEST_MPI_KILL=RANK:FILMS (a test hook): rank RANK kills itself with SIGKILL after
  // sending FILMS chunk films, as a crashed node would vanish.
  explicit Link(int rank) {
    if (const char* v = std::getenv("SWELL_TEST_MPI_KILL")) {
      int r = -1, n = -1;
      if (std::sscanf(v, "%d:%d", &r, &n) == 2 && r == rank) kill_after_films_ = n;
    }
  }

  std::optional<SampleChunk> next() override {
    std::lock_guard lock(mutex_);
    auto start = Clock::now();
    send_empty(0, kRequest);
    MPI_Status st;
    for (;;) {
      poll_stop();
      if (probe(0, kChunk, st)) break;
      std::this_thread::sleep_for(kPollSleep);
    }
    std::optional<SampleChunk> c = receive_chunk(st);
    requests_.add(4 * sizeof(uint64_t), seconds_since(start));
    return c;
  }

  void give_back(const SampleChunk& chunk) override {
    std::lock_guard lock(mutex_);
    send_chunk(0, kGiveBack, chunk);
  }

  void add(const SampleChunk& chunk, const Film& film) override {
    std::vector<unsigned char> bytes = pack_chunk_film(chunk, film);
    std::lock_guard lock(mutex_);
    auto start = Clock::now();
    MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, 0, kFilm, MPI_COMM_WORLD);
    films_.add(bytes.size(), seconds_since(start));
    if (kill_after_films_ >= 0 && films_.count >= static_cast<uint64_t>(kill_after_films_)) {
      std::raise(SIGKILL);
    }
  }

  bool stopped() {
    std::lock_guard lock(mutex_);
    poll_stop();
    return stop_;
  }

  // Sends this rank's row and waits for rank 0's answer, which comes after any stop it sent, so
  // no message is left unreceived at MPI_Finalize.
  void finish(const nlohmann::json& row) {
    std::lock_guard lock(mutex_);
    std::string text = row.dump();
    MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, 0, kDone, MPI_COMM_WORLD);
    MPI_Status st;
    for (;;) {
      poll_stop();
      if (probe(0, kFinish, st)) break;
      std::this_thread::sleep_for(kPollSleep);
    }
    receive_empty(st);
  }

  const Exchanges& requests() const { return requests_; }
  const Exchanges& films() const { return films_; }

 private:
  void poll_stop() {
    MPI_Status st;
    if (probe(0, kStop, st)) {
      receive_empty(st);
      stop_ = true;
    }
  }

  std::mutex mutex_;
  bool stop_ = false;
  Exchanges requests_, films_;
  int kill_after_films_ = -1;
};

DistributedResult run_worker(Job& job, const std::vector<Renderer*>& renderers,
                             const RenderSettings& settings, const Camera& camera,
                             const DistributedControl& dc) {
  const RenderControl& control = dc.render;
  Link link(job.rank());
  auto stop = [&] {
    return (control.stop_requested && control.stop_requested()) || link.stopped();
  };
  const uint64_t pixels = static_cast<uint64_t>(settings.width) * settings.height;
  // When every device of this rank fails, their chunks in flight are back with rank 0 and the
  // other ranks can finish the image: this rank reports why and leaves, the job goes on.
  RankWork work;
  std::string error;
  try {
    work = render_rank(renderers, settings, camera, link, link, stop, control.device_memory_limit,
                       pixels * dc.chunk_spp);
  } catch (const std::exception& e) {
    error = e.what();
  }
  nlohmann::json row = rank_row(job, work, link.requests(), link.films());
  if (!error.empty()) {
    row["error"] = error;
    row["chunks"] = link.films().count;  // the render's own count went with its exception
  }
  link.finish(row);
  return {};
}

// --- rank 0 ----------------------------------------------------------------------------------

// Rank 0's own chunks go straight into the assembled film; the time of each add is the cost of
// summing one chunk film, which the report gives with the transfers.
class TimedSink : public ChunkSink {
 public:
  explicit TimedSink(ChunkSink& film) : film_(film) {}
  void add(const SampleChunk& chunk, const Film& film) override {
    auto start = Clock::now();
    film_.add(chunk, film);
    std::lock_guard lock(mutex_);
    sums_.add(0, seconds_since(start));
  }
  Exchanges sums() {
    std::lock_guard lock(mutex_);
    return sums_;
  }

 private:
  ChunkSink& film_;
  std::mutex mutex_;
  Exchanges sums_;
};

// Rank 0's thread that serves the other ranks: their chunk requests and films, and the stop. The
// films it sums go into the assembled film, whose policies (progress, checkpoints) run as the
// prefix grows, as they do for rank 0's own chunks.
class Coordinator {
 public:
  Coordinator(Job& job, const DistributedControl& dc, ChunkQueue& queue, FilmAssembler& assembler,
              ChunkSink& film, PolicyRunner& policies, const RenderSettings& settings)
      : job_(job),
        control_(dc.render),
        queue_(queue),
        assembler_(assembler),
        film_(film),
        policies_(policies),
        settings_(settings),
        active_(static_cast<size_t>(job.size()), true),
        rows_(static_cast<size_t>(job.size())) {
    active_[0] = false;
    workers_left_ = job.size() - 1;
  }

  // Run on its own thread until every other rank has finished and local_done is set.
  void serve() {
    try {
      loop();
    } catch (...) {
      error_ = std::current_exception();
      stop_all.store(true);
    }
  }

  std::atomic<bool> stop_all{false};    // the local render polls it after every batch
  std::atomic<bool> local_done{false};  // rank 0's own render has returned
  std::atomic<bool> abandon{false};     // rank 0 failed: leave at once

  std::exception_ptr error() const { return error_; }
  bool stopped() const { return stopping_; }  // read once the thread has ended
  double elapsed_s() const { return policies_.elapsed_s(); }
  const std::vector<nlohmann::json>& rows() const { return rows_; }
  nlohmann::json reduce_json() const {
    return {{"films_received", films_.json()},
            {"films_summed", sums_.json()},
            {"chunk_requests_served", requests_.json()}};
  }

 private:
  void loop() {
    for (;;) {
      if (abandon.load()) return;
      if ((stop_all.load() || policies_.stop_due()) && !stopping_) {
        begin_stop(control_.stop_requested && control_.stop_requested());
      }
      MPI_Status st;
      if (workers_left_ > 0 && probe(MPI_ANY_SOURCE, MPI_ANY_TAG, st)) {
        handle(st);
      } else if (!received_.empty()) {
        sum_one();
      } else if (workers_left_ == 0 && local_done.load()) {
        return;
      } else {
        std::this_thread::sleep_for(kPollSleep * 5);
      }
    }
  }

  // Sums the oldest film received. Films are summed when no message waits, so that a request
  // that arrives behind a film is answered first: a rank waits for its next chunk only as long
  // as its film takes to arrive, not as long as the sum takes.
  void sum_one() {
    auto start = Clock::now();
    ChunkFilm cf = unpack_chunk_film(received_.front(), settings_.width, settings_.height,
                                     settings_.aovs.any());
    received_.pop_front();
    film_.add(cf.chunk, cf.film);
    sums_.add(0, seconds_since(start));
  }

  void begin_stop(bool signalled) {
    stopping_ = true;
    while (!received_.empty()) sum_one();  // every film received goes into the checkpoint
    stop_all.store(true);
    queue_.stop();
    std::string waiting;
    for (int r = 1; r < job_.size(); ++r) {
      if (!active_[static_cast<size_t>(r)]) continue;
      send_empty(r, kStop);
      waiting += (waiting.empty() ? "" : ", ") + std::to_string(r);
    }
    // At once: a rank that never answers again (a dead one: mpirun then SIGKILLs this one too)
    // must not cost the samples already reduced.
    policies_.checkpoint(assembler_.prefix());
    if (signalled) {
      std::fprintf(stderr, "swell: stopping (%s): every rank stops after its batch in flight%s%s\n",
                   stop_signal() == SIGINT ? "SIGINT" : "SIGTERM",
                   waiting.empty() ? "" : "; waiting for rank ", waiting.c_str());
      std::fflush(stderr);
    }
  }

  void handle(const MPI_Status& st) {
    const int from = st.MPI_SOURCE;
    if (from <= 0 || from >= job_.size() || !active_[static_cast<size_t>(from)]) {
      throw Error("rank 0 got a message (tag " + std::to_string(st.MPI_TAG) + ") from rank " +
                  std::to_string(from) + ", which is not rendering");
    }
    switch (st.MPI_TAG) {
      case kRequest: {
        auto start = Clock::now();
        receive_empty(st);
        std::optional<SampleChunk> c = stopping_ ? std::nullopt : queue_.next();
        send_chunk(from, kChunk, c);
        requests_.add(4 * sizeof(uint64_t), seconds_since(start));
        break;
      }
      case kFilm: {
        auto start = Clock::now();
        received_.push_back(receive_bytes(st));
        films_.add(received_.back().size(), seconds_since(start));
        break;
      }
      case kGiveBack: {
        std::optional<SampleChunk> c = receive_chunk(st);
        if (c) queue_.give_back(*c);
        break;
      }
      case kDone: {
        std::vector<unsigned char> text = receive_bytes(st);
        rows_[static_cast<size_t>(from)] =
            nlohmann::json::parse(std::string(text.begin(), text.end()));
        active_[static_cast<size_t>(from)] = false;
        --workers_left_;
        send_empty(from, kFinish);
        break;
      }
      default:
        throw Error("rank 0 got a message with unknown tag " + std::to_string(st.MPI_TAG) +
                    " from rank " + std::to_string(from));
    }
  }

  Job& job_;
  const RenderControl& control_;
  ChunkQueue& queue_;
  FilmAssembler& assembler_;
  ChunkSink& film_;
  PolicyRunner& policies_;
  const RenderSettings& settings_;
  std::vector<bool> active_;
  int workers_left_ = 0;
  bool stopping_ = false;
  std::vector<nlohmann::json> rows_;
  Exchanges requests_, films_, sums_;
  std::deque<std::vector<unsigned char>> received_;  // chunk films not yet summed
  std::exception_ptr error_;
};

// The other ranks' rows (1 ..) into the job's stats, and their warnings and errors, each named
// by its rank and host.
void add_other_ranks(const std::vector<nlohmann::json>& rows, RenderStats& total,
                     std::vector<std::string>& warnings) {
  for (size_t r = 1; r < rows.size(); ++r) {
    add_stats(total, stats_from_json(rows[r]));
    const std::string name =
        "rank " + std::to_string(r) + " (" + rows[r].at("host").get<std::string>() + ")";
    for (const auto& w : rows[r].at("warnings"))
      warnings.push_back(name + ": " + w.get<std::string>());
    if (rows[r].contains("error")) {
      warnings.push_back(name + " stopped rendering after " +
                         std::to_string(rows[r].at("chunks").get<uint64_t>()) +
                         " chunks: " + rows[r].at("error").get<std::string>() +
                         "; the other ranks rendered its chunks");
    }
  }
}

// Rank 0's work on what the other ranks left (`rest`) added to its work beside them.
void add_rest(RankWork& work, const RankWork& rest) {
  const std::string device = work.stats.device.empty() ? rest.stats.device : work.stats.device;
  add_stats(work.stats, rest.stats);
  work.stats.device = device;
  work.split.chunks += rest.split.chunks;
}

// The job's film, stats and report on rank 0, once every rank has finished: rank 0's own work and
// every other rank's row.
DistributedResult job_result(Job& job, const RankWork& work, const Coordinator& coordinator,
                             TimedSink& sink, const FilmAssembler& assembler, const ChunkPlan& plan,
                             uint64_t pixels, const DistributedControl& dc) {
  const Checkpoint* resume = dc.resume;
  DistributedResult out;
  out.root = true;
  const double wall = coordinator.elapsed_s();
  FilmAssembler::Prefix prefix = assembler.prefix();
  out.result.film = std::move(prefix.film);
  out.sums = std::move(prefix.sums);
  out.result.complete = assembler.complete();
  out.result.warnings = work.split.warnings;
  std::vector<nlohmann::json> rows = coordinator.rows();
  rows[0] = rank_row(job, work, Exchanges{}, Exchanges{});
  RenderStats& total = out.result.stats;
  add_stats(total, work.stats);
  add_other_ranks(rows, total, out.result.warnings);
  // The job's figures: the samples reduced in order and the wall time of the whole job, so
  // paths/s is the job's throughput; busy time per rank is in its row.
  total.device = std::to_string(job.size()) + " ranks: " + total.device;
  total.wall_s = wall;
  total.samples = prefix.samples_done - plan.first;
  total.setup_s = work.stats.setup_s;
  const double resumed_rays = resume ? resume->film.total_rays() : 0.0;
  total.total_rays =
      static_cast<uint64_t>(std::llround(out.result.film.total_rays() - resumed_rays));

  nlohmann::json reduce = coordinator.reduce_json();
  reduce["rank0_films_summed"] = sink.sums().json();
  out.report = {{"ranks", rows},
                {"size", job.size()},
                {"chunk_spp", dc.chunk_spp},
                {"chunk_samples", plan.chunk_samples},
                {"chunks", plan.chunks()},
                {"film_bytes_per_full_chunk", chunk_film_bytes(plan.chunk(0), pixels)},
                {"wall_s", wall},
                {"reduce", reduce}};
  return out;
}

DistributedResult run_root(Job& job, const std::vector<Renderer*>& renderers,
                           const RenderSettings& settings, const Camera& camera,
                           const DistributedControl& dc) {
  const RenderControl& control = dc.render;
  const uint64_t pixels = static_cast<uint64_t>(settings.width) * settings.height;
  const Checkpoint* resume = dc.resume;
  const ChunkPlan plan{resume ? resume->samples_done : 0,
                       pixels * static_cast<uint64_t>(settings.spp),
                       pixels * static_cast<uint64_t>(dc.chunk_spp)};
  ChunkQueue queue(plan);
  FilmAssembler assembler =
      assembler_from(plan, settings.width, settings.height, settings.aovs.any(), resume);
  PolicyRunner policies(control, plan.first, plan.total);
  policies.start();
  AssembledFilm film(assembler, policies);
  TimedSink sink(film);
  Coordinator coordinator(job, dc, queue, assembler, film, policies, settings);
  std::thread thread([&] { coordinator.serve(); });
  // The thread must be joined on every way out, an error of the local render included.
  struct Join {
    Coordinator& c;
    std::thread& t;
    bool failed = true;
    ~Join() {
      if (failed) c.abandon.store(true);
      c.local_done.store(true);
      if (t.joinable()) t.join();
    }
  } join{coordinator, thread};
  auto stop = [&] {
    return coordinator.stop_all.load() || (control.stop_requested && control.stop_requested());
  };
  auto render_here = [&] {
    return render_rank(renderers, settings, camera, queue, sink, stop, control.device_memory_limit,
                       plan.chunk_samples);
  };
  // SWELL_TEST_MPI_ROOT_IDLE=1 (a test hook): rank 0 renders nothing, so that the other ranks
  // certainly render, send and are summed, whatever the timing.
  const char* idle = std::getenv("SWELL_TEST_MPI_ROOT_IDLE");
  RankWork work;
  if (idle == nullptr || std::string(idle) != "1") work = render_here();
  join.failed = false;
  coordinator.local_done.store(true);
  thread.join();
  if (coordinator.error()) std::rethrow_exception(coordinator.error());
  // A chunk another rank gave back after rank 0's devices had run out of work (a device of that
  // rank failed mid-chunk when its others had finished) is still in the queue, and every other
  // rank has left: rank 0 renders what is left itself.
  if (!assembler.complete() && !coordinator.stopped() && !stop()) add_rest(work, render_here());

  return job_result(job, work, coordinator, sink, assembler, plan, pixels, dc);
}

}  // namespace

DistributedResult render_distributed(Job& job, const std::vector<Renderer*>& renderers,
                                     const RenderSettings& settings, const Camera& camera,
                                     const DistributedControl& control) {
  if (control.chunk_spp < 1) {
    throw Error("--chunk-spp " + std::to_string(control.chunk_spp) + ": must be at least 1");
  }
  if (job.root()) return run_root(job, renderers, settings, camera, control);
  return run_worker(job, renderers, settings, camera, control);
}

}  // namespace swell::mpi
