#include "image/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "core/error.h"

namespace swell {
namespace {

std::vector<int> colour_channels(const Image& image) {
  std::vector<int> c;
  for (int i = 0; i < image.channels; ++i) {
    if (i != image.alpha_channel) c.push_back(i);
  }
  return c;
}

std::string channel_name(const Image& image, int c) {
  if (c < static_cast<int>(image.channel_names.size())) return image.channel_names[c];
  if (image.channels <= 4) return std::string(1, "RGBA"[c]);  // OIIO's default names
  return "channel " + std::to_string(c);
}

// NaN breaks std::sort's ordering, so the blocks hold none: compare_images makes a block with a
// NaN in it +inf, the worst error there is.
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  // Linear interpolation between closest ranks.
  double pos = p * (static_cast<double>(v.size()) - 1.0);
  size_t lo = static_cast<size_t>(std::floor(pos));
  size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

}  // namespace

size_t ImageComparison::non_finite() const {
  size_t n = 0;
  for (size_t v : non_finite_test) n += v;
  for (size_t v : non_finite_reference) n += v;
  return n;
}

namespace {

// The two images' colour channels must be the same, by name and in order.
void check_same_channels(const Image& test, const std::vector<int>& tc, const Image& reference,
                         const std::vector<int>& rc) {
  if (tc.size() != rc.size()) {
    throw Error("colour channels differ: " + std::to_string(tc.size()) + " vs reference " +
                std::to_string(rc.size()) + " (alpha is ignored)");
  }
  for (size_t i = 0; i < tc.size(); ++i) {
    std::string a = channel_name(test, tc[i]), b = channel_name(reference, rc[i]);
    if (a != b) {
      throw Error("channels differ: " + a + " vs reference " + b);
    }
  }
}

}  // namespace

ImageComparison compare_images(const Image& test, const Image& reference, int block_size) {
  if (test.width != reference.width || test.height != reference.height) {
    throw Error("image sizes differ: " + std::to_string(test.width) + "x" +
                std::to_string(test.height) + " vs reference " + std::to_string(reference.width) +
                "x" + std::to_string(reference.height));
  }
  std::vector<int> tc = colour_channels(test), rc = colour_channels(reference);
  check_same_channels(test, tc, reference, rc);
  ImageComparison c;
  c.width = test.width;
  c.height = test.height;
  const size_t n = static_cast<size_t>(test.width) * test.height;
  if (block_size < 1) throw Error("the block size must be at least 1");
  c.block_size = block_size;
  // A block larger than the image is the whole image; clamping keeps the block counts in int.
  block_size = std::min(block_size, std::max({1, test.width, test.height}));
  const int bw = (test.width + block_size - 1) / block_size;
  const int bh = (test.height + block_size - 1) / block_size;
  std::vector<double> all_blocks;
  for (size_t k = 0; k < tc.size(); ++k) {
    c.channels.push_back(channel_name(test, tc[k]));
    double st = 0.0, sr = 0.0, se = 0.0, srel = 0.0;
    size_t bad_t = 0, bad_r = 0;
    std::vector<double> bt(static_cast<size_t>(bw * bh), 0.0), br(bt.size(), 0.0),
        bn(bt.size(), 0.0);
    for (int y = 0; y < test.height; ++y) {
      for (int x = 0; x < test.width; ++x) {
        double t = test.at(x, y, tc[k]), r = reference.at(x, y, rc[k]);
        bad_t += std::isfinite(t) ? 0 : 1;
        bad_r += std::isfinite(r) ? 0 : 1;
        st += t;
        sr += r;
        se += (t - r) * (t - r);
        srel += (t - r) * (t - r) / (r * r + 0.01);
        size_t b = static_cast<size_t>((y / block_size) * bw + x / block_size);
        bt[b] += t;
        br[b] += r;
        bn[b] += 1.0;
      }
    }
    c.non_finite_test.push_back(bad_t);
    c.non_finite_reference.push_back(bad_r);
    c.rel_mean_error.push_back(sr != 0.0 ? (st - sr) / sr : 0.0);
    c.rmse.push_back(std::sqrt(se / n));
    c.relmse.push_back(srel / n);
    std::vector<double> blocks;
    for (size_t b = 0; b < bt.size(); ++b) {
      double mt = bt[b] / bn[b], mr = br[b] / bn[b];
      double e = std::fabs(mt - mr) / (std::fabs(mr) + 1e-3);
      blocks.push_back(std::isnan(e) ? std::numeric_limits<double>::infinity() : e);
    }
    c.block_rel_error_p95_per_channel.push_back(percentile(blocks, 0.95));
    all_blocks.insert(all_blocks.end(), blocks.begin(), blocks.end());
  }
  for (double r : c.relmse) c.relmse_mean += r / static_cast<double>(c.relmse.size());
  c.block_rel_error_p95 = percentile(all_blocks, 0.95);
  return c;
}

nlohmann::json comparison_to_json(const ImageComparison& c) {
  return {{"width", c.width},
          {"height", c.height},
          {"channels", c.channels},
          {"rel_mean_error", c.rel_mean_error},
          {"rmse", c.rmse},
          {"relmse", c.relmse},
          {"relmse_mean", c.relmse_mean},
          {"block_size", c.block_size},
          {"block_rel_error_p95", c.block_rel_error_p95},
          {"block_rel_error_p95_per_channel", c.block_rel_error_p95_per_channel},
          {"non_finite_test", c.non_finite_test},
          {"non_finite_reference", c.non_finite_reference}};
}

std::string format_comparison(const ImageComparison& c) {
  std::ostringstream s;
  char line[256];
  std::snprintf(line, sizeof line, "%-8s %14s %12s %12s %16s %20s\n", "channel", "rel mean err",
                "RMSE", "relMSE", "block p95 err", "non-finite test/ref");
  s << line;
  for (size_t k = 0; k < c.channels.size(); ++k) {
    const std::string bad =
        std::to_string(c.non_finite_test[k]) + "/" + std::to_string(c.non_finite_reference[k]);
    std::snprintf(line, sizeof line, "%-8s %+13.3f%% %12.5g %12.5g %15.3f%% %20s\n",
                  c.channels[k].c_str(), 100.0 * c.rel_mean_error[k], c.rmse[k], c.relmse[k],
                  100.0 * c.block_rel_error_p95_per_channel[k], bad.c_str());
    s << line;
  }
  std::snprintf(line, sizeof line,
                "all: relMSE %.5g; 95th percentile of %dx%d block-mean relative error %.3f%%\n",
                c.relmse_mean, c.block_size, c.block_size, 100.0 * c.block_rel_error_p95);
  s << line;
  if (c.non_finite() > 0) {
    size_t t = 0, r = 0;
    for (size_t v : c.non_finite_test) t += v;
    for (size_t v : c.non_finite_reference) r += v;
    s << "non-finite (NaN or infinite) values: " << t << " in the test image, " << r
      << " in the reference\n";
  }
  return s.str();
}

Image downsample(const Image& image, int factor) {
  if (factor <= 1) return image;
  if (image.width % factor != 0 || image.height % factor != 0) {
    throw Error("cannot downsample " + std::to_string(image.width) + "x" +
                std::to_string(image.height) + " by " + std::to_string(factor));
  }
  Image out = image;
  out.width = image.width / factor;
  out.height = image.height / factor;
  out.pixels.assign(static_cast<size_t>(out.width) * out.height * image.channels, 0.0f);
  const float w = 1.0f / static_cast<float>(factor * factor);
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      for (int c = 0; c < image.channels; ++c) {
        out.pixels[(static_cast<size_t>(y / factor) * out.width + x / factor) * image.channels +
                   c] += w * image.at(x, y, c);
      }
    }
  }
  return out;
}

}  // namespace swell
