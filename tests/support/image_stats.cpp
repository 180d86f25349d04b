#include "support/image_stats.h"

#include <algorithm>
#include <cmath>

namespace swell::test {

glm::dvec3 mean_rgb(const std::vector<float>& rgb) {
  glm::dvec3 sum(0.0);
  size_t n = rgb.size() / 3;
  for (size_t p = 0; p < n; ++p) {
    for (int c = 0; c < 3; ++c) sum[c] += rgb[3 * p + c];
  }
  return sum / static_cast<double>(n);
}

namespace {

// |mean| / standard error of the values of channel c in the pixel rectangle.
double z_score(const std::vector<float>& a, const std::vector<float>& b, int width, int x0, int y0,
               int x1, int y1, int c) {
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      size_t i = 3 * (static_cast<size_t>(y) * width + x) + c;
      double d = static_cast<double>(a[i]) - b[i];
      sum += d;
      sum2 += d * d;
      ++n;
    }
  }
  if (n < 2) return 0.0;
  double mean = sum / n;
  double var = std::max(0.0, (sum2 - n * mean * mean) / (n - 1));
  if (var == 0.0) return mean == 0.0 ? 0.0 : INFINITY;
  return std::fabs(mean) / std::sqrt(var / n);
}

}  // namespace

NoiseAgreement compare_within_noise(const std::vector<float>& a, const std::vector<float>& b,
                                    int width, int height, int block) {
  NoiseAgreement r;
  for (int c = 0; c < 3; ++c) {
    r.whole_image_z = std::max(r.whole_image_z, z_score(a, b, width, 0, 0, width, height, c));
  }
  for (int y = 0; y + block <= height; y += block) {
    for (int x = 0; x + block <= width; x += block) {
      ++r.blocks;
      for (int c = 0; c < 3; ++c) {
        r.worst_block_z =
            std::max(r.worst_block_z, z_score(a, b, width, x, y, x + block, y + block, c));
      }
    }
  }
  return r;
}

}  // namespace swell::test
