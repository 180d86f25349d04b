// A chunk's film as bytes, for sending it to rank 0.
//
// A chunk of the sample index space touches only the pixels its indices fall on (pixel = index
// mod pixels): a chunk of fewer samples than pixels touches `count` pixels in a row (wrapping
// round the image's end), a larger one touches all of them. Only that run of pixels travels;
// every other pixel of a chunk's film is zero, and adding zero to a double sum changes nothing,
// so rebuilding the full film on rank 0 gives FilmAssembler exactly the film that was rendered.
//
// Layout (host byte order: every rank of a job runs the same binary on the same kind of CPU):
// 8 uint64 (chunk index, first, count, width, height, first pixel, pixels, magic), then
// pixels * 4 floats of sums, then pixels uint32 sample counts, then with AOVs (--aov) pixels *
// kAovFloatsPerPixel floats of AOV sums.
#pragma once

#include <cstdint>
#include <vector>

#include "render/chunks.h"
#include "render/film.h"

namespace swell::mpi {

// The run of pixels a chunk touches: [first, first + count) modulo the image's pixels.
struct PixelRun {
  uint64_t first = 0;
  uint64_t count = 0;
};
PixelRun pixels_touched(const SampleChunk& chunk, uint64_t pixels);

// The size of the message of a chunk's film (with its AOV sums where `aovs`).
uint64_t chunk_film_bytes(const SampleChunk& chunk, uint64_t pixels, bool aovs = false);

std::vector<unsigned char> pack_chunk_film(const SampleChunk& chunk, const Film& film);

struct ChunkFilm {
  SampleChunk chunk;
  Film film;  // the whole image, zero outside the chunk's pixels
};
// Throws swell::Error when the bytes are not a chunk film of a width x height image, with AOV
// sums where `aovs` and without them where not.
ChunkFilm unpack_chunk_film(const std::vector<unsigned char>& bytes, int width, int height,
                            bool aovs = false);

}  // namespace swell::mpi
