// The image comparison metrics against values computed by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include "core/error.h"
#include "image/compare.h"
#include "image/image_io.h"
#include "support/test_support.h"

namespace swell {
namespace {

Image constant_image(int w, int h, float value, int channels = 3) {
  Image im{w, h, channels, std::vector<float>(static_cast<size_t>(w) * h * channels, value)};
  im.channel_names = channels == 4 ? std::vector<std::string>{"R", "G", "B", "A"}
                                   : std::vector<std::string>{"R", "G", "B"};
  im.alpha_channel = channels == 4 ? 3 : -1;
  return im;
}

TEST(Compare, IdenticalImagesHaveZeroError) {
  Image a = constant_image(32, 32, 0.5f);
  ImageComparison c = compare_images(a, a);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(c.rel_mean_error[k], 0.0);
    EXPECT_EQ(c.rmse[k], 0.0);
    EXPECT_EQ(c.relmse[k], 0.0);
  }
  EXPECT_EQ(c.block_rel_error_p95, 0.0);
}

// test = 1.1 * reference everywhere (reference 0.5): bias +10%, RMSE 0.05,
// relMSE 0.05^2 / (0.25 + 0.01), every block off by 0.05 / (0.5 + 0.001).
TEST(Compare, UniformScaleGivesKnownFigures) {
  Image r = constant_image(40, 24, 0.5f), t = constant_image(40, 24, 0.55f);
  ImageComparison c = compare_images(t, r);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(c.rel_mean_error[k], 0.1, 1e-6);
    EXPECT_NEAR(c.rmse[k], 0.05, 1e-6);
    EXPECT_NEAR(c.relmse[k], 0.0025 / 0.26, 1e-6);
  }
  EXPECT_NEAR(c.block_rel_error_p95, 0.05 / 0.501, 1e-6);
}

// Zero-mean noise: no bias, but RMSE; block means average it out.
TEST(Compare, NoiseWithoutBias) {
  Image r = constant_image(64, 64, 1.0f), t = r;
  for (size_t i = 0; i < t.pixels.size(); ++i) t.pixels[i] += (((i / 3) % 2) ? 0.2f : -0.2f);
  ImageComparison c = compare_images(t, r);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(c.rel_mean_error[k], 0.0, 1e-6);
    EXPECT_NEAR(c.rmse[k], 0.2, 1e-6);
  }
  EXPECT_LT(c.block_rel_error_p95, 1e-6);
}

// 5% of the blocks far off: the 95th percentile sits at the edge of that tail.
TEST(Compare, BlockPercentile) {
  Image r = constant_image(160, 160, 1.0f), t = r;  // 10 x 10 blocks of 16
  // Blocks 0..9 of the first block row are 50% too bright: 10 of 100 blocks.
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 160; ++x) {
      for (int ch = 0; ch < 3; ++ch) t.pixels[(static_cast<size_t>(y) * 160 + x) * 3 + ch] = 1.5f;
    }
  }
  ImageComparison c = compare_images(t, r);
  EXPECT_NEAR(c.block_rel_error_p95, 0.5 / 1.001, 1e-6);  // 10% of blocks > 5% tail
}

TEST(Compare, AlphaIsIgnoredAndMismatchesAreErrors) {
  Image rgb = constant_image(8, 8, 0.3f), rgba = constant_image(8, 8, 0.3f, 4);
  EXPECT_EQ(compare_images(rgb, rgba).channels.size(), 3u);
  EXPECT_THROW(compare_images(rgb, constant_image(8, 9, 0.3f)), Error);
  Image two{8, 8, 2, std::vector<float>(128, 0.3f)};
  EXPECT_THROW(compare_images(rgb, two), Error);
  Image renamed = rgb;
  renamed.channel_names = {"X", "Y", "Z"};
  EXPECT_THROW(compare_images(rgb, renamed), Error);
}

TEST(Compare, DownsampleAveragesSquares) {
  Image a{4, 2, 1, {1, 2, 3, 4, 5, 6, 7, 8}};
  Image d = downsample(a, 2);
  ASSERT_EQ(d.width, 2);
  ASSERT_EQ(d.height, 1);
  EXPECT_FLOAT_EQ(d.pixels[0], (1 + 2 + 5 + 6) / 4.0f);
  EXPECT_FLOAT_EQ(d.pixels[1], (3 + 4 + 7 + 8) / 4.0f);
  EXPECT_THROW(downsample(a, 3), Error);
}

TEST(Compare, CommandLineWritesJsonAndFailsOnMismatch) {
  auto dir = std::filesystem::temp_directory_path() / "swell_compare_test";
  std::filesystem::create_directories(dir);
  write_image(dir / "a.exr", constant_image(16, 16, 0.5f));
  write_image(dir / "b.exr", constant_image(16, 16, 0.55f));
  write_image(dir / "c.exr", constant_image(16, 8, 0.5f));
  auto run = [&](const std::string& args) {
    std::string cmd = std::string(SWELL_BINARY) + " compare " + args + " > /dev/null 2>&1";
    int status = std::system(cmd.c_str());
    return WEXITSTATUS(status);
  };
  std::string a = (dir / "a.exr").string(), b = (dir / "b.exr").string(),
              c = (dir / "c.exr").string();
  EXPECT_EQ(run(b + " " + a + " --json " + (dir / "j.json").string()), 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "j.json"));
  EXPECT_EQ(run(b + " " + a + " --max-rel-mean-error 0.05"), 2);  // 10% bias
  EXPECT_EQ(run(b + " " + a + " --max-rel-mean-error 0.2"), 0);
  EXPECT_NE(run(a + " " + c), 0);  // sizes differ
  EXPECT_NE(run(a + " " + (dir / "missing.exr").string()), 0);
  std::filesystem::remove_all(dir);
}

// A NaN pixel spoils its channel's figures: it is counted, and its block sorts as the worst one
// (NaN in std::sort is undefined behaviour) rather than vanishing from the percentile.
TEST(Compare, NonFiniteValuesAreCountedPerChannel) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Image r = constant_image(64, 64, 0.5f), t = r;
  t.pixels[0] = nan;                                               // R of pixel (0, 0)
  r.pixels[3 * 100 + 2] = std::numeric_limits<float>::infinity();  // B of pixel (36, 1)
  ImageComparison c = compare_images(t, r);
  EXPECT_EQ(c.non_finite_test, (std::vector<size_t>{1, 0, 0}));
  EXPECT_EQ(c.non_finite_reference, (std::vector<size_t>{0, 0, 1}));
  EXPECT_EQ(c.non_finite(), 2u);
  EXPECT_TRUE(std::isnan(c.rel_mean_error[0]));
  EXPECT_EQ(c.rel_mean_error[1], 0.0);
  EXPECT_FALSE(std::isnan(c.block_rel_error_p95));  // 2 of 48 blocks bad: p95 is finite
  nlohmann::json j = comparison_to_json(c);
  EXPECT_EQ(j["non_finite_test"], nlohmann::json({1, 0, 0}));
  EXPECT_EQ(j["non_finite_reference"], nlohmann::json({0, 0, 1}));
  const std::string table = format_comparison(c);
  EXPECT_NE(table.find("1 in the test image, 1 in the reference"), std::string::npos) << table;
  EXPECT_NE(table.find("1/0"), std::string::npos) << table;
}

// One NaN pixel, an all-NaN image and a NaN in the reference each fail both thresholds (exit 2),
// however loose, and the count is printed.
TEST(Compare, NanFailsEveryThreshold) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  auto dir = std::filesystem::temp_directory_path() / "swell_compare_nan";
  std::filesystem::create_directories(dir);
  Image good = constant_image(32, 32, 0.5f), one_nan = good;
  one_nan.pixels[3 * 40 + 1] = nan;  // G of one pixel
  write_image(dir / "good.exr", good);
  write_image(dir / "one_nan.exr", one_nan);
  write_image(dir / "all_nan.exr", constant_image(32, 32, nan));
  const std::string g = (dir / "good.exr").string(), one = (dir / "one_nan.exr").string(),
                    all = (dir / "all_nan.exr").string();
  struct Case {
    std::string test, reference, count;
  };
  const Case cases[] = {{one, g, "1 in the test image, 0 in the reference"},
                        {all, g, "3072 in the test image, 0 in the reference"},
                        {g, one, "0 in the test image, 1 in the reference"}};
  for (const Case& c : cases) {
    for (const std::string& threshold : {"--max-rel-mean-error 0.5", "--max-block-p95 10"}) {
      test::CommandResult r = test::run_command(std::string(SWELL_BINARY) + " compare " + c.test +
                                                " " + c.reference + " " + threshold + " 2>&1");
      EXPECT_EQ(r.exit_code, 2) << c.test << " " << c.reference << " " << threshold << "\n"
                                << r.output;
      EXPECT_NE(r.output.find(c.count), std::string::npos) << r.output;
      EXPECT_NE(r.output.find("non-finite values"), std::string::npos) << r.output;
    }
  }
  // Without a threshold the figures are still reported, and the exit is 0.
  test::CommandResult r = test::run_command(std::string(SWELL_BINARY) + " compare " + one + " " +
                                            g + " --json " + (dir / "j.json").string() + " 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "j.json"));
  EXPECT_EQ(j["non_finite_test"], nlohmann::json({0, 1, 0}));
  std::filesystem::remove_all(dir);
}

// A threshold must be a finite number (NaN compares false with everything, so it would pass any
// image), and the block size at least 1, each said in a short line naming the option (CLI's own
// range check prints 1.79769e+308 in 309 digits).
TEST(Compare, ThresholdsAndBlockSizeAreChecked) {
  const std::string images = " a.exr b.exr ";
  for (const std::string& args :
       {"--max-rel-mean-error nan", "--max-rel-mean-error inf", "--max-block-p95 nan",
        "--max-block-p95 -0.1", "--block 0", "--block -3"}) {
    test::CommandResult r =
        test::run_command(std::string(SWELL_BINARY) + " compare" + images + args + " 2>&1");
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_NE(r.exit_code, 2) << args;  // 2 says the images differ
    const std::string option = args.substr(0, args.find(' '));
    EXPECT_NE(r.output.find(option + ": must be"), std::string::npos) << r.output;
    EXPECT_LT(r.output.size(), 200u) << r.output;
  }
}

}  // namespace
}  // namespace swell
