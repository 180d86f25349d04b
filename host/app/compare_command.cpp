#include <cmath>
#include <cstdio>
#include <fstream>

#include "app/commands.h"
#include "core/error.h"
#include "image/compare.h"
#include "image/image_io.h"

namespace swell {

int run_compare(const CompareOptions& options) {
  Image test = read_image(options.test);
  Image reference = read_image(options.reference);
  ImageComparison c;
  try {
    c = compare_images(test, reference, options.block_size);
  } catch (const Error& e) {
    throw Error(options.test + " vs " + options.reference + ": " + e.what());
  }
  std::fputs(format_comparison(c).c_str(), stdout);
  if (!options.json.empty()) {
    std::ofstream out(options.json);
    nlohmann::json j = comparison_to_json(c);
    j["test"] = options.test;
    j["reference"] = options.reference;
    out << j.dump(2) << "\n";
    if (!out) throw Error("--json " + options.json + ": writing failed");
  }
  // Optional acceptance thresholds, so scripts can use compare as a check. A NaN or infinite
  // value in either image fails every threshold given: the figures it spoils cannot vouch for
  // the image (and NaN compares false with any threshold).
  bool ok = true;
  if (options.max_rel_mean_error > 0.0) {
    for (size_t k = 0; k < c.channels.size(); ++k) {
      const size_t bad = c.non_finite_test[k] + c.non_finite_reference[k];
      if (bad > 0) {
        std::fprintf(stderr,
                     "swell: channel %s: %zu non-finite values (%zu in the test image, %zu in the "
                     "reference) fail --max-rel-mean-error\n",
                     c.channels[k].c_str(), bad, c.non_finite_test[k], c.non_finite_reference[k]);
        ok = false;
      } else if (!(std::fabs(c.rel_mean_error[k]) <= options.max_rel_mean_error)) {
        std::fprintf(stderr, "swell: channel %s: relative mean error %.3f%% exceeds %.3f%%\n",
                     c.channels[k].c_str(), 100.0 * c.rel_mean_error[k],
                     100.0 * options.max_rel_mean_error);
        ok = false;
      }
    }
  }
  if (options.max_block_p95 > 0.0) {
    if (c.non_finite() > 0) {
      std::fprintf(stderr, "swell: %zu non-finite values fail --max-block-p95\n", c.non_finite());
      ok = false;
    } else if (!(c.block_rel_error_p95 <= options.max_block_p95)) {
      std::fprintf(stderr, "swell: block-mean 95th percentile error %.3f%% exceeds %.3f%%\n",
                   100.0 * c.block_rel_error_p95, 100.0 * options.max_block_p95);
      ok = false;
    }
  }
  return ok ? 0 : 2;
}

}  // namespace swell
