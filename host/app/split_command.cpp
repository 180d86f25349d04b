#include "app/split_command.h"

#include <atomic>
#include <chrono>
#include <future>
#include <memory>
#include <optional>

#include "app/signals.h"
#include "core/error.h"
#include "render/chunks.h"
#include "render/split_render.h"

namespace swell {

SplitOutcome render_on_devices(const SplitJob& job) {
  using Clock = std::chrono::steady_clock;
  const RenderSettings& settings = job.settings;
  const RenderOptions& options = job.options;
  const uint64_t pixels = static_cast<uint64_t>(settings.width) * settings.height;
  const uint64_t total = pixels * static_cast<uint64_t>(settings.spp);

  const std::optional<InjectedFailure> inject_failure = injected_failure_from_environment();
  // Each device gets its context and program; the builds run side by side, since each one is
  // mostly the driver compiling on one core.
  std::vector<std::unique_ptr<DeviceContext>> contexts;
  for (const DeviceInfo& info : job.devices)
    contexts.push_back(std::make_unique<DeviceContext>(info));
  std::vector<std::unique_ptr<Renderer>> renderers(contexts.size());
  {
    std::vector<std::future<void>> builds;
    for (size_t i = 0; i < contexts.size(); ++i) {
      builds.push_back(std::async(std::launch::async, [&, i] {
        renderers[i] =
            std::make_unique<Renderer>(*contexts[i], job.scene, job.bvh, options.cl_options);
      }));
    }
    for (std::future<void>& b : builds) b.get();  // the first build error, after all have ended
  }
  std::vector<Renderer*> devices;
  for (const auto& r : renderers) devices.push_back(r.get());
  install_stop_signal_handlers();

  // Chunks of whole samples per pixel from where the checkpoint stopped: every pixel of a chunk
  // gets the same number of samples, so the prefix is always as even as one device's batches.
  const ChunkPlan plan{job.resume ? job.resume->samples_done : 0, total,
                       static_cast<uint64_t>(options.chunk_spp) * pixels};
  std::optional<FilmAssembler> assembler;
  if (!job.resume) {
    assembler.emplace(plan, Film(settings.width, settings.height));
  } else if (job.resume->sums.empty()) {
    assembler.emplace(plan, job.resume->film);
  } else {
    // A split render's checkpoint: its double sums, so the resumed render sums exactly as a
    // straight one.
    assembler.emplace(plan, job.resume->film.width, job.resume->film.height, job.resume->sums,
                      job.resume->film.count);
  }
  ChunkQueue queue(plan);

  // The clock starts when every device has set up, as one device's starts after its warm-up.
  std::atomic<int64_t> start_ns = -1;
  auto now_ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
        .count();
  };
  auto elapsed = [&] {
    const int64_t start = start_ns.load();
    return start < 0 ? 0.0 : 1e-9 * static_cast<double>(now_ns() - start);
  };
  auto save_checkpoint = [&] {
    FilmAssembler::Prefix p = assembler->prefix();
    write_checkpoint(options.checkpoint, job.identity, p.samples_done, p.film, p.sums);
  };
  SplitControl control;
  control.stop_requested = [&] {
    return stop_signal() != 0 || (options.time_limit_s > 0.0 && elapsed() >= options.time_limit_s);
  };
  control.on_started = [&] { start_ns = now_ns(); };
  control.device_memory_limit = options.device_memory_mib << 20;
  control.max_chunk_samples = plan.chunk_samples;
  control.inject_failure = inject_failure;
  uint64_t reported = plan.first, checkpointed = plan.first;
  double last_checkpoint = 0.0;
  control.on_wake = [&] {
    const uint64_t done = assembler->samples_done();
    if (done == reported) return;
    reported = done;
    const double now = elapsed();
    if (job.on_progress) job.on_progress(done, total, now);
    if (!options.checkpoint.empty() && done < total && done != checkpointed &&
        now - last_checkpoint >= options.checkpoint_interval_s) {
      save_checkpoint();
      checkpointed = done;
      last_checkpoint = now;
    }
  };

  SplitResult split = render_split(devices, settings, job.camera, queue, *assembler, control);
  SplitOutcome outcome;
  outcome.result.complete = assembler->complete();
  if (!outcome.result.complete && !control.stop_requested()) {
    throw Error("the devices stopped with " + std::to_string(total - assembler->samples_done()) +
                " samples not rendered");
  }
  outcome.result.film = assembler->film();
  if (!options.checkpoint.empty()) save_checkpoint();
  outcome.result.warnings = split.warnings;
  outcome.devices = split.devices;
  outcome.result.stats = sum_device_stats(split.devices);
  outcome.result.stats.wall_s = split.wall_s;
  return outcome;
}

}  // namespace swell
