#include <cmath>
#include <cstdio>
#include <fstream>

#include "app/commands.h"
#include "core/error.h"
#include "core/output_file.h"
#include "image/compare.h"
#include "image/image_io.h"

namespace swell {

int run_compare(const CompareOptions& options) {
  if (!options.json.empty()) {
    // Before the images are read: a --json that cannot be written, or that is one of the images,
    // fails without destroying anything.
    check_output_file("--json", options.json);
    FileRoles roles;
    roles.input("the test image", options.test);
    roles.input("the reference image", options.reference);
    roles.output("--json", options.json);
  }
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
    nlohmann::json j = comparison_to_json(c);
    j["test"] = options.test;
    j["reference"] = options.reference;
    // Whole or not at all: a full disk leaves no empty or truncated file (issue 39, class 5).
    write_file_atomically(options.json, j.dump(2) + "\n");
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
