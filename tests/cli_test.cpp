// The command line, run as a user runs it: build/swell in a shell.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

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
  for (const char* k : {"raygen", "intersect", "shade_diffuse", "shadow", "accumulate"}) {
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
  // Every setting as asked for, by its row's name (render/settings_table.h).
  EXPECT_EQ(j["settings"]["spp"], 2);
  EXPECT_EQ(j["settings"]["height"], 32);
  EXPECT_EQ(j["settings"]["sampler"], "sobol");
  EXPECT_EQ(j["settings"]["two_sided_lights"], false);
  for (const char* k : {"raygen", "intersect", "shade_diffuse", "shadow", "accumulate"}) {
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
      {"render " + kScene + " --environment -0.5", "--environment -0.5: the radiance must be"},
      {"render " + kScene + " --environment 1,2,3,4", "give one number (a grey radiance) or three"},
      {"render " + kScene + " --environment /nonexistent/sky.hdr",
       "--environment: /nonexistent/sky.hdr: file not found"},
      {"render " + kScene + " --environment-strength -3", "--environment-strength -3"},
      {"render " + kScene + " --environment-strength inf", "--environment-strength inf"},
      {"render " + kScene + " --environment-strength bright", "--environment-strength"},
      {"render " + kScene + " --environment-sampling mis", "importance or uniform"},
  };
  for (const Case& c : cases) {
    CommandResult r = swell(c.args);
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
  }
}

// Class 9 of issue 39: a command line CLI11 cannot parse is bad input, exit 1 as the README
// says (not CLI11's own codes, 104 to 114), with a message naming what was wrong; --help is 0.
TEST(Cli, ParseErrorsExitOneNamingTheOption) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"render " + kScene + " --no-such-option", "--no-such-option"},
      {"render " + kScene + " --spp", "--spp"},
      {"render " + kScene + " --spp abc", "--spp abc: not an integer"},
      {"render " + kScene + " --fov abc", "--fov"},
      {"render " + kScene + " --camera-pos 1,2", "--camera-pos"},
      {"render " + kScene + " --spp 1 --spp 2", "--spp"},
      {"render", "scene"},
      {"", "subcommand"},
      {"no-such-command", "no-such-command"},
  };
  for (const Case& c : cases) {
    CommandResult r = swell(c.args + " -q");
    EXPECT_EQ(r.exit_code, 1) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find("swell: error: "), std::string::npos) << c.args << "\n" << r.output;
  }
  for (const char* help : {"--help", "render --help", "compare --help"}) {
    EXPECT_EQ(swell(help).exit_code, 0) << help;
  }
}

// --environment replaces the scene file's environment, strength included; --environment-strength
// alone changes only the strength. The scene summary says what the render got.
TEST(Cli, EnvironmentOptionsOverrideTheSceneFile) {
  auto d = temp_dir("environment");
  std::filesystem::copy_file(std::string(SWELL_SOURCE_DIR) + "/tests/corpus/no_emitters.obj",
                             d / "a.obj");
  std::ofstream(d / "s.json") << R"({"objs": [{"path": "a.obj"}],
      "environment": {"radiance": [0.5, 0.25, 1], "strength": 3},
      "environment_sampling": "uniform"})";
  auto summary = [&](const std::string& args) {
    CommandResult r =
        swell("render " + (d / "s.json").string() + " --spp 1 --width 8 --height 8 -o " +
              (d / "x.exr").string() + " " + args);
    EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.output;
    EXPECT_EQ(r.output.find("warning"), std::string::npos) << args << "\n" << r.output;
    return r.output;
  };
  EXPECT_NE(summary("").find("environment constant (0.5, 0.25, 1), strength 3"), std::string::npos);
  EXPECT_NE(summary("--environment-strength 0.5").find("constant (0.5, 0.25, 1), strength 0.5"),
            std::string::npos);
  EXPECT_NE(summary("--environment 2").find("constant (2, 2, 2), strength 1"), std::string::npos);
  EXPECT_NE(summary("--environment 0.1,0.2,0.3 --environment-strength 4 "
                    "--environment-sampling importance")
                .find("constant (0.1, 0.2, 0.3), strength 4"),
            std::string::npos);
  // A map given on the command line, relative to the working folder.
  {
    auto out = OIIO::ImageOutput::create((d / "sky.exr").string());
    ASSERT_TRUE(out);
    OIIO::ImageSpec spec(4, 2, 3, OIIO::TypeDesc::FLOAT);
    std::vector<float> texels(4 * 2 * 3, 0.75f);
    ASSERT_TRUE(out->open((d / "sky.exr").string(), spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, texels.data()));
    ASSERT_TRUE(out->close());
  }
  EXPECT_NE(summary("--environment " + (d / "sky.exr").string())
                .find("environment map sky.exr (4x2), strength 1"),
            std::string::npos);
  // Without the scene file's environment and without emitters: the white sky, scaled.
  CommandResult r =
      swell("render " + (d / "a.obj").string() +
            " --spp 1 --width 8 --height 8 --environment-strength 2 -o " + (d / "y.exr").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("constant white sky"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("environment constant (1, 1, 1), strength 2"), std::string::npos)
      << r.output;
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

// --spatial-splits builds another BVH (the summary says so) of the same triangles, so the same
// hits: the image may differ only where a ray meets two triangles at exactly the same distance (a
// shared edge) and the other one's shading sends the path elsewhere. Sponza at 512x512, 16 spp
// had no pixel different; more than 0.5% of the pixels different means rays missing triangles.
TEST(Cli, SpatialSplitsRenderTheSameImage) {
  SWELL_REQUIRE_SHARED("scenes/stanford-bunny/stanford-bunny.obj");
  auto d = temp_dir("spatial");
  const std::string args = "render " + std::string(SWELL_SOURCE_DIR) +
                           "/scenes/bench/bunny-in-box.json --spp 4 --width 48 --height 48 -o ";
  CommandResult plain = swell(args + (d / "plain.exr").string());
  CommandResult spatial = swell(args + (d / "spatial.exr").string() + " --spatial-splits");
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  ASSERT_EQ(spatial.exit_code, 0) << spatial.output;
  auto bvh_line = [](const std::string& out) {
    size_t at = out.find("BVH: ");
    return at == std::string::npos ? std::string() : out.substr(at, out.find(" nodes", at) - at);
  };
  ASSERT_FALSE(bvh_line(plain.output).empty()) << plain.output;
  EXPECT_NE(bvh_line(plain.output), bvh_line(spatial.output)) << "the BVH did not change";
  swell::Image a = swell::read_image(d / "plain.exr"), b = swell::read_image(d / "spatial.exr");
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  size_t differing = 0;
  const size_t pixels = a.pixels.size() / static_cast<size_t>(a.channels);
  for (size_t i = 0; i < pixels; ++i) {
    for (int c = 0; c < a.channels; ++c) {
      if (a.pixels[i * a.channels + c] != b.pixels[i * b.channels + c]) {
        ++differing;
        break;
      }
    }
  }
  EXPECT_LE(differing, pixels / 200) << differing << " of " << pixels << " pixels differ";
}

}  // namespace
