// The render loop's drivers on this process (split_render.h has the loop itself): the sinks where
// the chunks' films are summed, with the policies run as the prefix grows, and render_local, the
// render of one device or several.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include "render/checkpoint.h"
#include "render/chunks.h"
#include "render/render_policies.h"
#include "render/renderer.h"

namespace swell {

// The film of one device, summed on the device as its chunks come in one after another (each
// renders on top of the ones before, so the film is the float sum of one straight run): the
// sink of Renderer::render. The policies run after every chunk, on the device's thread, which is
// the one time its film can be read between batches.
class DeviceFilm : public ChunkSink {
 public:
  explicit DeviceFilm(PolicyRunner& policies) : policies_(policies) {}
  bool in_place() const override { return true; }
  void add(const SampleChunk& chunk, const Film& film) override;
  void add_in_place(const SampleChunk& chunk, const std::function<Film()>& read_film) override;
  // The film after the last chunk, read now unless a policy already read it there.
  Film film(const std::function<Film()>& read_film);

 private:
  PolicyRunner& policies_;
  uint64_t done_ = 0;
  std::optional<FilmPrefix> last_read_;
};

// Chunk films summed on the host in chunk order (FilmAssembler), with the policies run each time
// the prefix grows: the sink of a render split across devices, and rank 0's in an MPI job.
class AssembledFilm : public ChunkSink {
 public:
  AssembledFilm(FilmAssembler& assembler, PolicyRunner& policies)
      : assembler_(assembler), policies_(policies) {}
  void add(const SampleChunk& chunk, const Film& film) override;

 private:
  FilmAssembler& assembler_;
  PolicyRunner& policies_;
};

// The sum of a plan's chunk films, starting from the checkpoint it resumes (its double sums where
// it has them), or from nothing (a film with AOV sums where `aovs`).
FilmAssembler assembler_from(const ChunkPlan& plan, int width, int height, bool aovs,
                             const Checkpoint* resume);

// A render on the devices of this process, from `resume` (or from nothing). One device is the
// render loop's one worker with its film on the device (Renderer::render); several pull chunks of
// `chunk_samples` from one queue and sum their films on the host, in chunk order.
struct LocalRender {
  RenderResult result;              // the film of the samples summed in order, the stats summed
  std::vector<double> sums;         // several devices: that film's double sums (checkpoints)
  std::vector<DeviceShare> shares;  // several devices: each one's part
};
LocalRender render_local(const std::vector<Renderer*>& renderers, const RenderSettings& settings,
                         const Camera& camera, const RenderControl& control,
                         const Checkpoint* resume, uint64_t chunk_samples);

}  // namespace swell
