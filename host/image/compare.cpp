#include "image/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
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

ImageComparison compare_images(const Image& test, const Image& reference, int block_size) {
  if (test.width != reference.width || test.height != reference.height) {
    throw Error("image sizes differ: " + std::to_string(test.width) + "x" +
                std::to_string(test.height) + " vs reference " + std::to_string(reference.width) +
                "x" + std::to_string(reference.height));
  }
  std::vector<int> tc = colour_channels(test), rc = colour_channels(reference);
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
  ImageComparison c;
  c.width = test.width;
  c.height = test.height;
  c.block_size = block_size;
  const size_t n = static_cast<size_t>(test.width) * test.height;
  const int bw = (test.width + block_size - 1) / block_size;
  const int bh = (test.height + block_size - 1) / block_size;
  std::vector<double> all_blocks;
  for (size_t k = 0; k < tc.size(); ++k) {
    c.channels.push_back(channel_name(test, tc[k]));
    double st = 0.0, sr = 0.0, se = 0.0, srel = 0.0;
    std::vector<double> bt(static_cast<size_t>(bw * bh), 0.0), br(bt.size(), 0.0),
        bn(bt.size(), 0.0);
    for (int y = 0; y < test.height; ++y) {
      for (int x = 0; x < test.width; ++x) {
        double t = test.at(x, y, tc[k]), r = reference.at(x, y, rc[k]);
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
    c.rel_mean_error.push_back(sr != 0.0 ? (st - sr) / sr : 0.0);
    c.rmse.push_back(std::sqrt(se / n));
    c.relmse.push_back(srel / n);
    std::vector<double> blocks;
    for (size_t b = 0; b < bt.size(); ++b) {
      double mt = bt[b] / bn[b], mr = br[b] / bn[b];
      blocks.push_back(std::fabs(mt - mr) / (std::fabs(mr) + 1e-3));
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
          {"block_rel_error_p95_per_channel", c.block_rel_error_p95_per_channel}};
}

std::string format_comparison(const ImageComparison& c) {
  std::ostringstream s;
  char line[256];
  std::snprintf(line, sizeof line, "%-8s %14s %12s %12s %16s\n", "channel", "rel mean err", "RMSE",
                "relMSE", "block p95 err");
  s << line;
  for (size_t k = 0; k < c.channels.size(); ++k) {
    std::snprintf(line, sizeof line, "%-8s %+13.3f%% %12.5g %12.5g %15.3f%%\n",
                  c.channels[k].c_str(), 100.0 * c.rel_mean_error[k], c.rmse[k], c.relmse[k],
                  100.0 * c.block_rel_error_p95_per_channel[k]);
    s << line;
  }
  std::snprintf(line, sizeof line,
                "all: relMSE %.5g; 95th percentile of %dx%d block-mean relative error %.3f%%\n",
                c.relmse_mean, c.block_size, c.block_size, 100.0 * c.block_rel_error_p95);
  s << line;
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
