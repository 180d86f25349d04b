#include "render/film.h"

namespace swell {

Film::Film(int w, int h) : width(w), height(h), sum(4 * pixels(), 0.0f), count(pixels(), 0) {}

std::vector<float> Film::mean_rgb() const {
  std::vector<float> rgb(3 * pixels(), 0.0f);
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

double Film::total_rays() const {
  double n = 0.0;
  for (size_t p = 0; p < pixels(); ++p) n += sum[4 * p + 3];
  return n;
}

}  // namespace swell
