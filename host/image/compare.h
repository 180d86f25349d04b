// Comparing a rendered image with a reference: bias, RMSE, relMSE and block-mean errors.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "image/image_io.h"

namespace swell {

struct ImageComparison {
  int width = 0, height = 0;
  std::vector<std::string> channels;  // the colour channels compared (alpha is not radiance)
  // Per channel: (mean(test) - mean(ref)) / mean(ref): the bias of the whole image.
  std::vector<double> rel_mean_error;
  std::vector<double> rmse;    // sqrt(mean((t - r)^2))
  std::vector<double> relmse;  // mean((t - r)^2 / (r^2 + 0.01)), as in Rousselle et al.
  double relmse_mean = 0.0;    // over channels
  int block_size = 16;
  // 95th percentile over blocks and channels of |mean_t - mean_r| / (mean_r + 1e-3), the means
  // taken over block_size x block_size pixels (partial blocks at the edges included). Averaging a
  // block divides per-pixel noise by block_size, so this separates bias from noise.
  double block_rel_error_p95 = 0.0;
  std::vector<double> block_rel_error_p95_per_channel;
  // Per channel: the NaN and infinite values of each image. The figures above include them (so a
  // NaN pixel makes its channel's figures NaN) and a block holding one counts as infinitely wrong;
  // run_compare fails every threshold when there is one.
  std::vector<size_t> non_finite_test, non_finite_reference;
  size_t non_finite() const;  // in both images, over every channel
};

// Throws swell::Error when the sizes or the colour channels of the images differ.
ImageComparison compare_images(const Image& test, const Image& reference, int block_size = 16);

nlohmann::json comparison_to_json(const ImageComparison& c);
std::string format_comparison(const ImageComparison& c);

// Average of 2x2, 3x3, ... pixel squares: a render with a one-pixel box filter at n times the
// resolution, downsampled by n, is a one-pixel box-filtered render at the lower resolution.
Image downsample(const Image& image, int factor);

}  // namespace swell
