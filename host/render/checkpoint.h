// Checkpoints: the film of a render in progress, saved so the render can continue later.
//
// File layout (format 3, "SWELLCK3"; little-endian, as every host swell runs on):
//   8 bytes     "SWELLCK3"
//   uint32 n    the length of the header
//   n bytes     the header, JSON: {"identity": {...}, "samples_done": S, "width": W,
//               "height": H}, "aovs": true when the AOV sums are present and "double_sums": true
//               when the doubles below are
//   W*H*4 float the film's sums (RGB radiance and, fourth, the rays traced)
//   W*H uint32  the samples per pixel
//   W*H*8 float (only with "aovs") the AOV sums (render/film.h, kernels/aov.cl): albedo RGB,
//               depth, normal XYZ, hits
//   W*H*4 double (only with "double_sums") the same sums before rounding to float: a render split
//               across devices or ranks sums its chunks' films in double precision; with "aovs"
//               W*H*8 doubles of the AOV sums follow
//   uint64      FNV-1a (core/hash.h) of every byte before it
// The size of the file is exactly what the header declares: the reader checks it against the
// size on disk before it allocates the film, refuses trailing bytes, checks the checksum before
// it trusts a value, then checks every value against what a render writes (finite sums, never
// negative; floor or ceil of S / (W*H) samples in every pixel, summing to S; AOV sums within
// what S samples can sum to). A file that fails is an error naming it and what is wrong; nothing
// of it reaches a render.
// Format 1 ("SWELLCK1", without the checksum, with an identity that missed most of the scene) is
// refused with a message to render again: its identity cannot tell whether it belongs to the
// scene, so resuming it could silently mix two scenes' samples. Format 2 ("SWELLCK2", before the
// AOVs) is refused the same way: its identity lacks the "aovs" setting, so no render resumes it.
//
// Because random numbers are keyed by sample index and batches run in sample order, a render
// resumed from a checkpoint is bit-identical to one run straight through; a split render needs
// the double sums for that, because it sums its chunks' films in double precision.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "render/film.h"
#include "render/settings.h"
#include "scene/scene.h"

namespace swell {

struct Checkpoint {
  // Everything that decides the value of a sample (see render_identity) and the progress.
  nlohmann::json identity;
  uint64_t samples_done = 0;
  Film film;
  // Empty, or the film's sums in double precision (four per pixel, then the AOV sums), as a split
  // render keeps them; film.sum and film.aov are then these rounded to float.
  std::vector<double> sums;
};

// The settings, camera and scene a render's samples depend on: the identity settings
// (settings_table.h), the version of the sample numbers, the camera, and the scene: every
// material's parameters (by name, in plain values), the triangles (positions, shading normals,
// uvs and material indices, hashed), every texture's size and texels (hashed), and the
// environment (kind, radiance, strength, the map's texels). The sample count and the wavefront
// size are not part of it: a render may be resumed to more samples, with other --paths.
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
// The bytes write_checkpoint writes.
std::string checkpoint_bytes(const nlohmann::json& identity, uint64_t samples_done,
                             const Film& film, const std::vector<double>& sums = {});

// Throws swell::Error naming the file when it is missing, not a regular file, of another format,
// truncated, longer than its header declares, damaged (checksum), or holds values no render
// writes.
Checkpoint read_checkpoint(const std::filesystem::path& path);
// The same checks on bytes in memory (the fuzzer's entry point); `name` names them in errors.
Checkpoint parse_checkpoint(std::string_view bytes, const std::string& name);

// Throws swell::Error naming the first part of the identity that differs between the checkpoint
// and this render ("max_bounces", "materials.shiny.roughness", "textures[0].texels").
void check_resumable(const Checkpoint& checkpoint, const nlohmann::json& identity,
                     const std::filesystem::path& path);

}  // namespace swell
