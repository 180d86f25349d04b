#include "render/film.h"

#include <limits>
#include <string>

#include "core/error.h"
#include "core/memory.h"

namespace swell {

namespace {

std::string size_text(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

}  // namespace

Film::Film(int w, int h, bool aovs) : width(w), height(h) {
  const uint64_t per_pixel = kFilmBytesPerPixel + (aovs ? kAovBytesPerPixel : 0);
  allocating("the film of a " + size_text(w, h) + " image", pixels() * per_pixel, [&] {
    sum.assign(4 * pixels(), 0.0f);
    count.assign(pixels(), 0);
    if (aovs) aov.assign(kAovFloatsPerPixel * pixels(), 0.0f);
  });
}

AovImages Film::aov_images(AovSet which) const {
  if (!has_aovs()) throw Error("the render has no AOVs (--aov)");
  AovImages out;
  out.width = width;
  out.height = height;
  const size_t n = pixels();
  allocating("the AOV images of a " + size_text(width, height) + " image", 7 * sizeof(float) * n,
             [&] {
               if (which.has(Aov::albedo)) out.albedo.assign(3 * n, 0.0f);
               if (which.has(Aov::normal)) out.normal.assign(3 * n, 0.0f);
               if (which.has(Aov::depth)) out.depth.assign(n, 0.0f);
             });
  for (size_t p = 0; p < n; ++p) {
    if (count[p] == 0) continue;
    const float* a = &aov[kAovFloatsPerPixel * p];
    const float inv = 1.0f / static_cast<float>(count[p]);
    for (int c = 0; c < 3; ++c) {
      if (!out.albedo.empty()) out.albedo[3 * p + c] = a[c] * inv;
      if (!out.normal.empty()) out.normal[3 * p + c] = a[4 + c] * inv;
    }
    if (!out.depth.empty()) {
      out.depth[p] = a[7] > 0.0f ? a[3] / a[7] : std::numeric_limits<float>::infinity();
    }
  }
  return out;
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

uint64_t host_bytes_per_pixel(size_t devices, bool policies_read_film, bool checkpoint, bool aovs) {
  // A film's bytes, with its AOV sums where the render has AOVs.
  const uint64_t film = kFilmBytesPerPixel + (aovs ? kAovBytesPerPixel : 0);
  // The film read back, the mean RGB image of the outputs and its 8-bit bytes for a PNG; with
  // AOVs their images and the EXR of 10 channels.
  uint64_t bytes = film + 3 * sizeof(float) + 3 + (aovs ? 17 * sizeof(float) : 0);
  if (policies_read_film) bytes += film;  // the copy a policy keeps of the film
  if (checkpoint) bytes += film;          // the checkpoint's bytes, written whole
  if (devices > 1) {
    // The FilmAssembler's double sums and counts, and the chunk films in flight and waiting.
    const uint64_t doubles = (4 + (aovs ? kAovFloatsPerPixel : 0)) * sizeof(double);
    bytes += doubles + sizeof(uint32_t) + (devices + 1) * film;
    if (checkpoint) bytes += doubles;  // the double sums in the checkpoint
  }
  return bytes;
}

double Film::total_rays() const {
  double n = 0.0;
  for (size_t p = 0; p < pixels(); ++p) n += sum[4 * p + 3];
  return n;
}

}  // namespace swell
