// The AOVs (--aov; kernels/aov.cl, docs/aovs.md): the albedo, normal and depth of analytic
// scenes, both integrators bit for bit, resume, and the files the command line writes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "bvh/ray_queries.h"
#include "image/image_io.h"
#include "render/aov_output.h"
#include "support/test_support.h"

namespace swell {
namespace {

constexpr AovSet kAll{7};

bool aovs_bit_identical(const Film& a, const Film& b) {
  return a.aov.size() == b.aov.size() && !a.aov.empty() &&
         std::memcmp(a.aov.data(), b.aov.data(), a.aov.size() * sizeof(float)) == 0;
}

// The host's camera ray through image position (sx, sy) in [0, 1]^2, as camera_ray_at has it.
struct HostCamera {
  FrameConstants fc;
  HostCamera(const RenderSettings& s, const Camera& c) : fc(make_frame_constants(s, c, {})) {}
  glm::vec3 origin() const {
    return {fc.camera_origin[0], fc.camera_origin[1], fc.camera_origin[2]};
  }
  glm::vec3 direction(float sx, float sy) const {
    glm::vec3 d;
    for (int a = 0; a < 3; ++a) {
      d[a] = fc.camera_top_left[a] + sx * fc.camera_horizontal[a] - sy * fc.camera_vertical[a];
    }
    return glm::normalize(d);
  }
};

// Two triangles: the square of side 2 * half around `centre` spanned by the unit vectors u, v
// (its front face, by winding, along cross(u, v)).
void add_square(Scene& scene, glm::vec3 centre, glm::vec3 u, glm::vec3 v, float half,
                int material) {
  const glm::vec3 a = centre - half * u - half * v, b = centre + half * u - half * v,
                  c = centre + half * u + half * v, d = centre - half * u + half * v;
  scene.triangles.push_back({{a, b, c}, material});
  scene.triangles.push_back({{a, c, d}, material});
}

int add_material(Scene& scene, const std::string& name, glm::vec3 diffuse) {
  SceneMaterial m;
  m.name = name;
  m.diffuse = diffuse;
  scene.materials.push_back(m);
  return static_cast<int>(scene.materials.size()) - 1;
}

// The albedo of the diffuse Cornell box is each surface's Kd, exactly, in every pixel whose
// camera rays all meet one material (host rays on a 9 x 9 grid over it hit the same one): at 1
// sample per pixel the mean is the sample; at 16 the sum of 16 equal floats may round, by at most
// 16 half-ulps, so within 1e-6 relative.
TEST(Aov, AlbedoOfTheDiffuseCornellBoxIsEachWallsKd) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  test::ProjectScene c = test::cornell_box();
  for (const SceneMaterial& m : c.scene.materials) {
    ASSERT_FALSE(is_nonzero(m.glossy) || is_nonzero(m.mirror) || is_nonzero(m.glass)) << m.name;
  }
  for (int spp : {1, 16}) {
    RenderSettings s;
    s.width = s.height = 32;
    s.spp = spp;
    s.aovs = kAll;
    RenderResult r = test::render(test::default_device(), c.scene, s, c.camera);
    const AovImages aov = r.film.aov_images(kAll);
    HostCamera cam(s, c.camera);
    int checked = 0;
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        int material = -2;
        bool one = true;
        // A 9 x 9 grid over the pixel, its edges included.
        for (int a = 0; a <= 8; ++a) {
          for (int b = 0; b <= 8; ++b) {
            HostHit h = closest_hit_brute_force(
                c.scene.triangles, cam.origin(),
                cam.direction((x + a / 8.0f) / s.width, (y + b / 8.0f) / s.height), INFINITY);
            const int m = h.prim < 0 ? -1 : c.scene.triangles[h.prim].material;
            one = one && (material == -2 || material == m);
            material = m;
          }
        }
        if (!one || material < 0) continue;
        ++checked;
        const size_t i = static_cast<size_t>(y) * s.width + x;
        for (int ch = 0; ch < 3; ++ch) {
          const float kd = c.scene.materials[material].diffuse[ch];
          if (spp == 1) {
            ASSERT_EQ(aov.albedo[3 * i + ch], kd) << "pixel " << x << "," << y;
          } else {
            ASSERT_NEAR(aov.albedo[3 * i + ch], kd, 1e-6f * kd) << "pixel " << x << "," << y;
          }
        }
        // A mean of unit normals: at most 1 long (shorter where a box's faces meet in the pixel,
        // or the walls' slightly uneven faces), never 0 on a surface.
        const glm::vec3 n(aov.normal[3 * i], aov.normal[3 * i + 1], aov.normal[3 * i + 2]);
        EXPECT_LE(glm::length(n), 1.0f + 1e-5f) << "pixel " << x << "," << y;
        EXPECT_GT(glm::length(n), 0.5f) << "pixel " << x << "," << y;
      }
    }
    // Most of the image is walls, floor, ceiling and the two boxes.
    EXPECT_GT(checked, 32 * 32 / 2) << spp << " spp";
  }
}

// A square of side 40 at distance 3 in front of the camera fills the view: its normal is the AOV
// normal in every pixel (to float rounding), and the depth is the distance along each camera ray,
// 3 / cos(angle off the axis): the mean over the pixel's samples lies between the least and the
// largest of that over the pixel. Tilted by 30 degrees about x, the normal is the tilted one.
// Pixels that see nothing have normal 0 and depth +infinity.
TEST(Aov, NormalOfAPlaneIsItsNormalAndDepthItsDistance) {
  Scene scene;
  const int grey = add_material(scene, "grey", glm::vec3(0.5f));
  Camera camera;
  camera.position = glm::vec3(0.0f, 0.0f, 3.0f);
  camera.look_at = glm::vec3(0.0f);
  camera.fov_degrees = 30.0f;
  RenderSettings s;
  s.width = s.height = 16;
  s.spp = 8;
  s.aovs = kAll;
  // Facing the camera.
  add_square(scene, glm::vec3(0.0f), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), 20.0f, grey);
  {
    RenderResult r = test::render(test::default_device(), scene, s, camera);
    const AovImages aov = r.film.aov_images(kAll);
    HostCamera cam(s, camera);
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        const size_t i = static_cast<size_t>(y) * s.width + x;
        EXPECT_NEAR(aov.normal[3 * i + 0], 0.0f, 1e-6f);
        EXPECT_NEAR(aov.normal[3 * i + 1], 0.0f, 1e-6f);
        EXPECT_NEAR(aov.normal[3 * i + 2], 1.0f, 1e-6f);
        EXPECT_FLOAT_EQ(aov.albedo[3 * i], 0.5f);
        float lo = INFINITY, hi = 0.0f;
        for (int a = 0; a <= 8; ++a) {
          for (int b = 0; b <= 8; ++b) {
            const glm::vec3 d = cam.direction((x + a / 8.0f) / s.width, (y + b / 8.0f) / s.height);
            const float t = 3.0f / -d.z;
            lo = std::min(lo, t);
            hi = std::max(hi, t);
          }
        }
        EXPECT_GE(aov.depth[i], lo * (1.0f - 1e-6f)) << "pixel " << x << "," << y;
        EXPECT_LE(aov.depth[i], hi * (1.0f + 1e-6f)) << "pixel " << x << "," << y;
      }
    }
    // The four centre pixels look almost straight at it.
    EXPECT_NEAR(aov.depth[8 * 16 + 8], 3.0f, 3.0f * 2e-3f);
  }
  // Tilted by 30 degrees about x, and smaller: the image's corners see nothing.
  scene.triangles.clear();
  const float a = glm::radians(30.0f);
  const glm::vec3 v(0.0f, std::cos(a), std::sin(a)), n(0.0f, -std::sin(a), std::cos(a));
  add_square(scene, glm::vec3(0.0f), glm::vec3(1, 0, 0), v, 0.4f, grey);
  {
    RenderResult r = test::render(test::default_device(), scene, s, camera);
    const AovImages aov = r.film.aov_images(kAll);
    const size_t centre = 8 * 16 + 8, corner = 0;
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(aov.normal[3 * centre + ch], n[ch], 1e-6f);
    for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(aov.normal[3 * corner + ch], 0.0f);
    for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(aov.albedo[3 * corner + ch], 0.0f);
    EXPECT_EQ(aov.depth[corner], std::numeric_limits<float>::infinity());
  }
}

// A white mirror at 45 degrees in front of the camera shows a coloured ceiling: the albedo is the
// ceiling's Kd (times the mirror's colour, 1), the normal the ceiling's, and the depth the
// distance to the mirror, not to what it shows. Behind clear glass, the albedo is the wall's Kd
// where the path refracts and 0 where it reflects back out of the scene: its mean over the pixel
// is (1 - F) Kd, F the Fresnel reflectance (0.04 at normal incidence for ior 1.5).
TEST(Aov, MirrorAndGlassShowTheAlbedoOfWhatIsBehindThem) {
  Camera camera;
  camera.position = glm::vec3(0.0f);
  camera.look_at = glm::vec3(0.0f, 0.0f, -1.0f);
  camera.fov_degrees = 10.0f;
  RenderSettings s;
  s.width = s.height = 8;
  s.spp = 16;
  s.aovs = kAll;
  const glm::vec3 kd(0.2f, 0.5f, 0.7f);
  {
    Scene scene;
    SceneMaterial mirror;
    mirror.name = "mirror";
    mirror.diffuse = glm::vec3(0.0f);
    mirror.mirror = glm::vec3(1.0f);
    scene.materials.push_back(mirror);
    const int ceiling = add_material(scene, "ceiling", kd);
    // The mirror through (0, 0, -2), facing (0, 1, 1) / sqrt 2: the view ray (0, 0, -1) reflects
    // to (0, 1, 0), up to the ceiling at y = 2, facing down.
    const glm::vec3 n = glm::normalize(glm::vec3(0, 1, 1));
    add_square(scene, glm::vec3(0, 0, -2), glm::vec3(1, 0, 0), glm::cross(n, glm::vec3(1, 0, 0)),
               3.0f, 0);
    add_square(scene, glm::vec3(0, 2, -2), glm::vec3(1, 0, 0), glm::vec3(0, 0, -1), 20.0f, ceiling);
    RenderResult r = test::render(test::default_device(), scene, s, camera);
    const AovImages aov = r.film.aov_images(kAll);
    for (size_t i = 0; i < 64; ++i) {
      for (int ch = 0; ch < 3; ++ch) {
        ASSERT_NEAR(aov.albedo[3 * i + ch], kd[ch], 1e-6f) << "pixel " << i;
        ASSERT_NEAR(aov.normal[3 * i + ch], glm::vec3(0, -1, 0)[ch], 1e-6f) << "pixel " << i;
      }
      // The plane of the mirror, about 2 away: never the 4 of the path to the ceiling.
      EXPECT_NEAR(aov.depth[i], 2.0f, 0.2f) << "pixel " << i;
    }
  }
  {
    Scene scene;
    SceneMaterial glass;
    glass.name = "glass";
    glass.diffuse = glm::vec3(0.0f);
    glass.glass = glm::vec3(1.0f);
    glass.ior = 1.5f;
    scene.materials.push_back(glass);
    const int wall = add_material(scene, "wall", kd);
    add_square(scene, glm::vec3(0, 0, -1), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), 5.0f, 0);
    add_square(scene, glm::vec3(0, 0, -3), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), 20.0f, wall);
    s.spp = 1024;
    RenderResult r = test::render(test::default_device(), scene, s, camera);
    const AovImages aov = r.film.aov_images(kAll);
    double mean = 0.0;
    for (size_t i = 0; i < 64; ++i) mean += aov.albedo[3 * i + 2] / kd[2] / 64.0;
    // 65536 samples of a Bernoulli(0.96) choice: sigma 0.0008.
    EXPECT_NEAR(mean, 0.96, 0.005);
    EXPECT_NEAR(aov.depth[27], 1.0f, 0.01f);  // the glass, not the wall
  }
}

// One kernel computes the AOVs after either integrator's batch, from the sample's own numbers:
// the megakernel and the wavefront give the same AOV sums bit for bit, at every wavefront size,
// and the image is the same bit for bit with AOVs and without.
TEST(Aov, MegakernelAndWavefrontGiveTheSameAovsBitForBit) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  test::ProjectScene c = test::cornell_box();
  Bvh bvh = build_bvh(c.scene.triangles);
  Renderer renderer(test::default_device(), c.scene, bvh);
  RenderSettings s;
  s.width = s.height = 40;
  s.spp = 8;
  s.aovs = kAll;
  RenderResult wavefront = renderer.render(s, c.camera);
  s.paths = 700;
  RenderResult small_wavefront = renderer.render(s, c.camera);
  s.integrator = Integrator::megakernel;
  RenderResult megakernel = renderer.render(s, c.camera);
  EXPECT_TRUE(aovs_bit_identical(wavefront.film, megakernel.film));
  EXPECT_TRUE(aovs_bit_identical(wavefront.film, small_wavefront.film));
  EXPECT_TRUE(test::films_bit_identical(wavefront.film, megakernel.film));
  s.aovs = AovSet{};
  s.integrator = Integrator::wavefront;
  s.paths = RenderSettings{}.paths;
  RenderResult plain = renderer.render(s, c.camera);
  EXPECT_FALSE(plain.film.has_aovs());
  EXPECT_TRUE(test::films_bit_identical(plain.film, wavefront.film));
  EXPECT_EQ(plain.stats.kernels.size() + 1, wavefront.stats.kernels.size());  // the aov row
}

// A render stopped and resumed from its film keeps its AOV sums bit-identical to a straight one.
TEST(Aov, ResumeKeepsTheAovsBitIdentical) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  test::ProjectScene c = test::cornell_box();
  Bvh bvh = build_bvh(c.scene.triangles);
  Renderer renderer(test::default_device(), c.scene, bvh);
  RenderSettings s;
  s.width = s.height = 48;
  s.spp = 12;
  s.paths = 250;
  s.aovs = kAll;
  RenderResult straight = renderer.render(s, c.camera);
  int batches = 0;
  RenderControl stop_early;
  stop_early.stop_requested = [&] { return ++batches == 7; };
  RenderResult part = renderer.render(s, c.camera, stop_early);
  ASSERT_FALSE(part.complete);
  RenderControl resume;
  resume.resume_film = &part.film;
  resume.resume_samples = part.film.total_samples();
  RenderResult finished = renderer.render(s, c.camera, resume);
  EXPECT_TRUE(aovs_bit_identical(straight.film, finished.film));
  EXPECT_TRUE(test::films_bit_identical(straight.film, finished.film));
}

const std::string kScene = std::string(SWELL_SOURCE_DIR) + "/scenes/cornell-box/cornell-box.json";

std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("swell_aov_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// The channel of an image by name.
std::vector<float> channel(const Image& image, const std::string& name) {
  for (int c = 0; c < image.channels; ++c) {
    if (image.channel_names[c] != name) continue;
    std::vector<float> out;
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) out.push_back(image.at(x, y, c));
    }
    return out;
  }
  ADD_FAILURE() << "no channel " << name;
  return {};
}

// The command line writes the AOVs as layers of the EXR (R G B albedo.R/G/B N.X/Y/Z Z), and with
// --aov-files a file per AOV; the PNG stays RGB. A checkpoint resumed to more samples gives the
// same EXR, every layer, bit for bit.
TEST(AovCli, ExrLayersSeparateFilesAndCheckpointResume) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  const auto dir = temp_dir("cli");
  const std::string common = std::string(SWELL_BINARY) + " render " + kScene +
                             " --width 24 --height 16 --aov albedo,normal,depth -q";
  auto run = [](const std::string& command) {
    test::CommandResult r = test::run_command(command + " 2>&1");
    EXPECT_EQ(r.exit_code, 0) << command << "\n" << r.output;
  };
  run(common + " --spp 8 -o " + (dir / "a.exr").string() + " -o " + (dir / "a.png").string() +
      " --aov-files");
  const Image exr = read_image(dir / "a.exr");
  ASSERT_EQ(exr.channels, 10);
  for (const char* name :
       {"R", "G", "B", "albedo.R", "albedo.G", "albedo.B", "N.X", "N.Y", "N.Z", "Z"}) {
    EXPECT_EQ(channel(exr, name).size(), 24u * 16u) << name;
  }
  EXPECT_EQ(read_image(dir / "a.png").channels, 3);
  const Image albedo = read_image(dir / "a.albedo.exr");
  const Image normal = read_image(dir / "a.normal.exr");
  const Image depth = read_image(dir / "a.depth.exr");
  EXPECT_EQ(channel(albedo, "R"), channel(exr, "albedo.R"));
  EXPECT_EQ(channel(normal, "Y"), channel(exr, "N.Y"));
  EXPECT_EQ(channel(depth, "Z"), channel(exr, "Z"));
  // The floor faces up, the ceiling down.
  const std::vector<float> ny = channel(exr, "N.Y");
  EXPECT_GT(*std::max_element(ny.begin(), ny.end()), 0.99f);
  EXPECT_LT(*std::min_element(ny.begin(), ny.end()), -0.99f);

  const std::string ck = (dir / "part.ck").string();
  run(common + " --spp 3 --checkpoint " + ck + " -o " + (dir / "part.exr").string());
  run(common + " --spp 8 --resume " + ck + " -o " + (dir / "resumed.exr").string());
  const Image resumed = read_image(dir / "resumed.exr");
  ASSERT_EQ(resumed.channels, exr.channels);
  EXPECT_EQ(std::memcmp(resumed.pixels.data(), exr.pixels.data(), exr.pixels.size() * 4), 0);
  // Without the AOVs of the checkpoint's identity, it does not resume.
  test::CommandResult other = test::run_command(
      std::string(SWELL_BINARY) + " render " + kScene + " --width 24 --height 16 -q --spp 8 " +
      "--resume " + ck + " -o " + (dir / "other.exr").string() + " 2>&1");
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_NE(other.output.find("aovs"), std::string::npos) << other.output;
}

TEST(AovCli, BadAovValuesFailNamingTheOptionOrKey) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  const auto dir = temp_dir("bad");
  struct Case {
    std::string args, message;
  };
  const std::string exr = " -o " + (dir / "x.exr").string();
  const Case cases[] = {
      {"--aov albedo,colour" + exr,
       "--aov: unknown AOV 'colour' (expected albedo, normal or depth)"},
      {"--aov depth,depth" + exr, "--aov: 'depth' is named twice"},
      {"--aov albedo,,normal" + exr, "--aov: an empty AOV name"},
      {"--aov-files" + exr, "--aov-files: no AOVs to write"},
      {"--aov normal -o " + (dir / "x.png").string(), "--aov normal: no output takes the AOVs"},
  };
  for (const Case& c : cases) {
    test::CommandResult r =
        test::run_command(std::string(SWELL_BINARY) + " render " + kScene +
                          " --width 8 --height 8 --spp 1 -q " + c.args + " 2>&1");
    EXPECT_EQ(r.exit_code, 1) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
  }
}

}  // namespace
}  // namespace swell
