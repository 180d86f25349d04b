#include "render/film.h"

#include <string>

#include "core/memory.h"

namespace swell {

namespace {

std::string size_text(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

}  // namespace

Film::Film(int w, int h) : width(w), height(h) {
  allocating("the film of a " + size_text(w, h) + " image", pixels() * kFilmBytesPerPixel, [&] {
    sum.assign(4 * pixels(), 0.0f);
    count.assign(pixels(), 0);
  });
}

std::vector<float> Film::mean_rgb() const {
  std::vector<float> rgb = allocating("the " + size_text(width, height) + " image of the outputs",
                                      3 * sizeof(float) * pixels(),
                                      [&] { return std::vector<float>(3 * pixels(), 0.0f); });
  for (size_t p = 0; p < pixels(); ++p) {
    if (count[p] == 0) continue;
    float inv = 1.0f / static_cast<float>(count[p]);
    for (int c = 0; c < 3; ++c) rgb[3 * p + c] = sum[4 * p + c] * inv;
  }
  return rgb;
}

uint64_t Film::total_samples() const {
  uint64_t n = 0;
  for (uint32_t c : count) n += c;
  return n;
}

uint64_t host_bytes_per_pixel(size_t devices, bool policies_read_film, bool checkpoint) {
  // The film read back, the mean RGB image of the outputs and its 8-bit bytes for a PNG.
  uint64_t bytes = kFilmBytesPerPixel + 3 * sizeof(float) + 3;
  if (policies_read_film) bytes += kFilmBytesPerPixel;  // the copy a policy keeps of the film
  if (checkpoint) bytes += kFilmBytesPerPixel;          // the checkpoint's bytes, written whole
  if (devices > 1) {
    // The FilmAssembler's double sums and counts, and the chunk films in flight and waiting.
    bytes += 4 * sizeof(double) + sizeof(uint32_t) + (devices + 1) * kFilmBytesPerPixel;
    if (checkpoint) bytes += 4 * sizeof(double);  // the double sums in the checkpoint
  }
  return bytes;
}

double Film::total_rays() const {
  double n = 0.0;
  for (size_t p = 0; p < pixels(); ++p) n += sum[4 * p + 3];
  return n;
}

}  // namespace swell
