// Checkpoints: the film of a render in progress, saved so the render can continue later.
//
// File layout: the 8 bytes "SWELLCK1", a little-endian uint32 n, n bytes of JSON (the header),
// then the film: width * height * 4 floats of sums, width * height uint32 sample counts.
// Because random numbers are keyed by sample index and batches run in sample order, a render
// resumed from a checkpoint is bit-identical to one run straight through.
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
};

// The settings, camera and scene a render's samples depend on. The sample count and the
// wavefront size are not part of it: a render may be resumed to more samples, with other --paths.
nlohmann::json render_identity(const RenderSettings& settings, const Camera& camera,
                               const Scene& scene);

// Writes to a temporary file next to `path`, then renames it over `path`, so a crash while
// writing never leaves a half-written checkpoint. Throws swell::Error naming the path.
void write_checkpoint(const std::filesystem::path& path, const Checkpoint& checkpoint);
// The same from the parts, without copying the film into a Checkpoint.
void write_checkpoint(const std::filesystem::path& path, const nlohmann::json& identity,
                      uint64_t samples_done, const Film& film);

// Throws swell::Error naming the file when it is missing, truncated or not a checkpoint.
Checkpoint read_checkpoint(const std::filesystem::path& path);

// Throws swell::Error naming the first setting that differs between the checkpoint and this
// render.
void check_resumable(const Checkpoint& checkpoint, const nlohmann::json& identity,
                     const std::filesystem::path& path);

}  // namespace swell
