#include "render/render_loop.h"

#include "core/error.h"
#include "core/memory.h"
#include "render/split_render.h"

namespace swell {

void DeviceFilm::add(const SampleChunk&, const Film&) {
  throw Error("the film of one device takes its chunks in place");
}

void DeviceFilm::add_in_place(const SampleChunk& chunk, const std::function<Film()>& read_film) {
  done_ = chunk.first + chunk.count;
  policies_.advance(done_, [&] {
    last_read_ = FilmPrefix{done_, read_film(), {}};
    return *last_read_;
  });
}

Film DeviceFilm::film(const std::function<Film()>& read_film) {
  if (last_read_ && last_read_->samples_done == done_) return last_read_->film;
  return read_film();
}

void AssembledFilm::add(const SampleChunk& chunk, const Film& film) {
  assembler_.add(chunk, film);
  policies_.advance(assembler_.samples_done(), [&] { return assembler_.prefix(); });
}

FilmAssembler assembler_from(const ChunkPlan& plan, int width, int height, bool aovs,
                             const Checkpoint* resume) {
  if (!resume) return FilmAssembler(plan, Film(width, height, aovs));
  if (resume->sums.empty()) return FilmAssembler(plan, resume->film);
  // A checkpoint of chunks summed on the host: its double sums, so the resumed render sums
  // exactly as a straight one.
  return FilmAssembler(plan, resume->film.width, resume->film.height, resume->sums,
                       resume->film.count);
}

namespace {

// Several devices: chunks from one queue, their films summed on the host in chunk order.
LocalRender render_split_locally(const std::vector<Renderer*>& renderers,
                                 const RenderSettings& settings, const Camera& camera,
                                 const RenderControl& control, const Checkpoint* resume,
                                 uint64_t chunk_samples) {
  const uint64_t total = static_cast<uint64_t>(settings.width) * settings.height * settings.spp;
  const ChunkPlan plan{resume ? resume->samples_done : 0, total, chunk_samples};
  const uint64_t pixels = static_cast<uint64_t>(settings.width) * settings.height;
  FilmAssembler assembler = allocating(
      "the double sums of the film of several devices",
      pixels * ((4 + (settings.aovs.any() ? kAovFloatsPerPixel : 0)) * sizeof(double) + 4), [&] {
        return assembler_from(plan, settings.width, settings.height, settings.aovs.any(), resume);
      });
  ChunkQueue queue(plan);
  PolicyRunner policies(control, plan.first, total);
  AssembledFilm sink(assembler, policies);
  SplitControl split;
  split.stop_requested = [&] { return policies.stop_due(); };
  split.on_started = [&] { policies.start(); };
  split.device_memory_limit = control.device_memory_limit;
  split.host_bytes = control.host_bytes;
  split.max_chunk_samples = plan.chunk_samples;
  split.inject_failure = injected_failure_from_environment();
  SplitResult done = render_split(renderers, settings, camera, queue, sink, split);

  LocalRender out;
  out.result.complete = assembler.complete();
  if (!out.result.complete && !policies.stop_due()) {
    throw Error("the devices stopped with " + std::to_string(total - assembler.samples_done()) +
                " samples not rendered");
  }
  FilmPrefix prefix = assembler.prefix();
  out.result.film = std::move(prefix.film);
  out.sums = std::move(prefix.sums);
  out.result.warnings = done.warnings;
  out.shares = done.devices;
  out.result.stats = sum_device_stats(done.devices);
  out.result.stats.wall_s = done.wall_s;
  return out;
}

}  // namespace

LocalRender render_local(const std::vector<Renderer*>& renderers, const RenderSettings& settings,
                         const Camera& camera, const RenderControl& control,
                         const Checkpoint* resume, uint64_t chunk_samples) {
  if (renderers.size() > 1) {
    return render_split_locally(renderers, settings, camera, control, resume, chunk_samples);
  }
  RenderControl one = control;
  if (resume) {
    one.resume_film = &resume->film;
    one.resume_samples = resume->samples_done;
  }
  LocalRender out;
  out.result = renderers.front()->render(settings, camera, one);
  return out;
}

}  // namespace swell
