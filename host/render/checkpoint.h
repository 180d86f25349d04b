// Checkpoints: the film of a render in progress, saved so the render can continue later.
//
// File layout: the 8 bytes "SWELLCK1", a little-endian uint32 n, n bytes of JSON (the header),
// then the film: width * height * 4 floats of sums, width * height uint32 sample counts. When the
// header has "double_sums": true (a render split across devices writes it), width * height * 4
// doubles follow: the same sums before rounding to float. Files without it (every checkpoint of
// one device, and those written before split renders existed) read as before.
// Because random numbers are keyed by sample index and batches run in sample order, a render
// resumed from a checkpoint is bit-identical to one run straight through; a split render needs
// the double sums for that, because it sums its chunks' films in double precision.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

#include "render/film.h"
#include "render/settings.h"
#include "scene/scene.h"

namespace swell {

struct Checkpoint {
  // Everything that decides the value of a sample (see render_identity) and the progress.
  nlohmann::json identity;
  uint64_t samples_done = 0;
  Film film;
  // Empty, or the film's sums in double precision (four per pixel), as a split render keeps them;
  // film.sum is then these rounded to float.
  std::vector<double> sums;
};

// The settings, camera and scene a render's samples depend on. The sample count and the
// wavefront size are not part of it: a render may be resumed to more samples, with other --paths.
nlohmann::json render_identity(const RenderSettings& settings, const Camera& camera,
                               const Scene& scene);

// Writes to a temporary file next to `path`, then renames it over `path`, so a crash while
// writing never leaves a half-written checkpoint. Throws swell::Error naming the path.
void write_checkpoint(const std::filesystem::path& path, const Checkpoint& checkpoint);
// The same from the parts, without copying the film into a Checkpoint; `sums` empty or the double
// sums of the film.
void write_checkpoint(const std::filesystem::path& path, const nlohmann::json& identity,
                      uint64_t samples_done, const Film& film,
                      const std::vector<double>& sums = {});

// Throws swell::Error naming the file when it is missing, truncated or not a checkpoint.
Checkpoint read_checkpoint(const std::filesystem::path& path);

// Throws swell::Error naming the first setting that differs between the checkpoint and this
// render.
void check_resumable(const Checkpoint& checkpoint, const nlohmann::json& identity,
                     const std::filesystem::path& path);

}  // namespace swell
