#include "mpi/film_message.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "core/error.h"

namespace swell::mpi {
namespace {

constexpr uint64_t kMagic = 0x53574c4c46494c4dull;  // "SWLLFILM"
constexpr size_t kHeaderWords = 8;

// Calls f(offset in the run, first pixel, pixels) for the one or two stretches of contiguous
// pixels the run covers (two when it wraps round the image's end), so that each is one memcpy.
template <typename F>
void for_each_stretch(const PixelRun& run, uint64_t pixels, F&& f) {
  const uint64_t first = pixels ? run.first % pixels : 0;
  const uint64_t head = std::min(run.count, pixels - first);
  if (head > 0) f(0, first, head);
  if (run.count > head) f(head, 0, run.count - head);
}

}  // namespace

PixelRun pixels_touched(const SampleChunk& chunk, uint64_t pixels) {
  if (pixels == 0 || chunk.count >= pixels) return {0, pixels};
  return {chunk.first % pixels, chunk.count};
}

uint64_t chunk_film_bytes(const SampleChunk& chunk, uint64_t pixels, bool aovs) {
  return kHeaderWords * 8 + pixels_touched(chunk, pixels).count *
                                (4 * sizeof(float) + 4 + (aovs ? kAovBytesPerPixel : 0));
}

std::vector<unsigned char> pack_chunk_film(const SampleChunk& chunk, const Film& film) {
  const uint64_t pixels = film.pixels();
  const PixelRun run = pixels_touched(chunk, pixels);
  std::vector<unsigned char> bytes(chunk_film_bytes(chunk, pixels, film.has_aovs()));
  const uint64_t header[kHeaderWords] = {chunk.index,
                                         chunk.first,
                                         chunk.count,
                                         static_cast<uint64_t>(film.width),
                                         static_cast<uint64_t>(film.height),
                                         run.first,
                                         run.count,
                                         kMagic};
  std::memcpy(bytes.data(), header, sizeof header);
  unsigned char* sums = bytes.data() + sizeof header;
  unsigned char* counts = sums + run.count * 4 * sizeof(float);
  unsigned char* aovs = counts + run.count * 4;
  for_each_stretch(run, pixels, [&](uint64_t i, uint64_t p, uint64_t n) {
    std::memcpy(sums + i * 4 * sizeof(float), &film.sum[4 * p], n * 4 * sizeof(float));
    std::memcpy(counts + i * 4, &film.count[p], n * 4);
    if (film.has_aovs()) {
      std::memcpy(aovs + i * kAovBytesPerPixel, &film.aov[kAovFloatsPerPixel * p],
                  n * kAovBytesPerPixel);
    }
  });
  return bytes;
}

ChunkFilm unpack_chunk_film(const std::vector<unsigned char>& bytes, int width, int height,
                            bool aovs) {
  uint64_t header[kHeaderWords] = {};
  if (bytes.size() < sizeof header) throw Error("a chunk film message is truncated");
  std::memcpy(header, bytes.data(), sizeof header);
  const uint64_t pixels = static_cast<uint64_t>(width) * static_cast<uint64_t>(height);
  ChunkFilm out;
  out.chunk = {header[0], header[1], header[2]};
  const PixelRun run{header[5], header[6]};
  const PixelRun expected = pixels_touched(out.chunk, pixels);
  if (header[7] != kMagic || header[3] != static_cast<uint64_t>(width) ||
      header[4] != static_cast<uint64_t>(height) || run.first != expected.first ||
      run.count != expected.count || bytes.size() != chunk_film_bytes(out.chunk, pixels, aovs)) {
    throw Error("a chunk film message for chunk " + std::to_string(out.chunk.index) +
                " does not match a " + std::to_string(width) + "x" + std::to_string(height) +
                " image" + (aovs ? " with AOVs" : "") +
                " (a rank running another build or scene?)");
  }
  out.film = Film(width, height, aovs);
  const unsigned char* sums = bytes.data() + sizeof header;
  const unsigned char* counts = sums + run.count * 4 * sizeof(float);
  const unsigned char* aov_sums = counts + run.count * 4;
  for_each_stretch(run, pixels, [&](uint64_t i, uint64_t p, uint64_t n) {
    std::memcpy(&out.film.sum[4 * p], sums + i * 4 * sizeof(float), n * 4 * sizeof(float));
    std::memcpy(&out.film.count[p], counts + i * 4, n * 4);
    if (aovs) {
      std::memcpy(&out.film.aov[kAovFloatsPerPixel * p], aov_sums + i * kAovBytesPerPixel,
                  n * kAovBytesPerPixel);
    }
  });
  return out;
}

}  // namespace swell::mpi
