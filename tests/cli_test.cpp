// The command line, run as a user runs it: build/swell in a shell.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "image/image_io.h"
#include "support/test_support.h"

namespace {

using swell::test::CommandResult;

CommandResult swell(const std::string& args) {
  return swell::test::run_command(std::string(SWELL_BINARY) + " " + args);
}

std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("swell_cli_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

const std::string kScene = std::string(SWELL_SOURCE_DIR) + "/scenes/cornell-box/cornell-box.json";

TEST(Cli, DevicesListsAtLeastOneCpu) {
  CommandResult r = swell("devices");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("CPU"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("OpenCL C"), std::string::npos) << r.output;
}

TEST(Cli, RenderWritesImagesAndStats) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  auto d = temp_dir("render");
  CommandResult r = swell("render " + kScene + " --spp 2 --width 48 --height 32 --output " +
                          (d / "a.png").string() + " -o " + (d / "a.exr").string() +
                          " --stats-json " + (d / "s.json").string() + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  swell::Image png = swell::read_image(d / "a.png");
  swell::Image exr = swell::read_image(d / "a.exr");
  EXPECT_EQ(png.width, 48);
  EXPECT_EQ(png.height, 32);
  EXPECT_EQ(exr.width, 48);
  EXPECT_EQ(exr.channels, 3);
  // The table has one row per kernel.
  for (const char* k : {"raygen", "intersect", "shade", "shadow", "accumulate"}) {
    EXPECT_NE(r.output.find(k), std::string::npos) << k;
  }
  std::ifstream in(d / "s.json");
  nlohmann::json j = nlohmann::json::parse(in);
  for (const char* key :
       {"device", "width", "height", "spp", "wall_s", "paths_per_s", "rays_per_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["width"], 48);
  EXPECT_EQ(j["spp"], 2);
  for (const char* k : {"raygen", "intersect", "shade", "shadow", "accumulate"}) {
    ASSERT_TRUE(j["kernels"].contains(k)) << k;
    for (const char* f : {"launches", "ms", "items", "items_per_s"}) {
      EXPECT_TRUE(j["kernels"][k].contains(f)) << k << "." << f;
    }
  }
  EXPECT_EQ(j["kernels"]["raygen"]["items"], 48 * 32 * 2);
  // The PNG is the EXR tonemapped: clamped, sRGB-encoded, 8 bits.
  for (int i = 0; i < 48 * 32 * 3; i += 97) {
    float expected = std::round(255.0f * swell::linear_to_srgb(exr.pixels[i])) / 255.0f;
    EXPECT_NEAR(png.pixels[i], expected, 0.5f / 255.0f);
  }
}

TEST(Cli, RendersABareObjWithCameraOptionsFromAnyFolder) {
  auto d = temp_dir("obj");
  SWELL_REQUIRE_DEFAULT_SCENE();
  std::string obj =
      (swell::test::shared_dir() / "scenes/cornell-box/CornellBox-Original.obj").string();
  CommandResult r =
      swell("render " + obj + " --spp 1 --width 16 --height 16 --camera-pos 0,1,3.9 " +
            "--look-at 0,1,0 --fov 40 --max-bounces 2 --lights nee --sampling uniform " +
            "--seed 3 --paths 100 -q -o " + (d / "x.exr").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(swell::read_image(d / "x.exr").width, 16);
}

TEST(Cli, BadOptionsFailWithAMessage) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"render " + kScene + " --spp 0", "--spp"},
      {"render " + kScene + " --width -4", "--width"},
      {"render " + kScene + " --sampling stratified", "uniform, cosine or bsdf"},
      {"render " + kScene + " --lights all", "bsdf, nee or mis"},
      {"render " + kScene + " --device nothing-like-this", "no OpenCL device matches"},
      {"render " + kScene + " --output /tmp/x.unknownext", "cannot write"},
      {"render " + kScene + " --output /nonexistent-folder/x.png", "does not exist"},
      {"render /nonexistent.obj", "file not found"},
  };
  for (const Case& c : cases) {
    CommandResult r = swell(c.args);
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
  }
}

}  // namespace

namespace {

// The kernel binary cache (forced on: PoCL has its own): a second start-up loads the cached
// binary and renders the same image; a corrupt cache file is rebuilt, not fatal.
TEST(Cli, KernelBinaryCacheRoundTripAndCorruption) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  auto d = temp_dir("cache");
  std::string env = "SWELL_KERNEL_CACHE=1 SWELL_CACHE_DIR=" + (d / "cache").string() + " ";
  std::string args = "render " + kScene + " --spp 1 --width 16 --height 16 -q -o ";
  auto run_env = [&](const std::string& out) {
    return system((env + SWELL_BINARY + " " + args + out + " > /dev/null 2>&1").c_str());
  };
  ASSERT_EQ(run_env((d / "a.exr").string()), 0);
  ASSERT_EQ(std::distance(std::filesystem::directory_iterator(d / "cache"), {}), 1);
  ASSERT_EQ(run_env((d / "b.exr").string()), 0);
  EXPECT_EQ(swell::read_image(d / "a.exr").pixels, swell::read_image(d / "b.exr").pixels);
  for (auto& f : std::filesystem::directory_iterator(d / "cache")) {
    std::ofstream(f.path(), std::ios::binary | std::ios::trunc) << "garbage";
  }
  ASSERT_EQ(run_env((d / "c.exr").string()), 0);
  EXPECT_EQ(swell::read_image(d / "a.exr").pixels, swell::read_image(d / "c.exr").pixels);
}

}  // namespace
