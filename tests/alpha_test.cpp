// Cut-outs (glTF alphaMode MASK and BLEND, MTL map_d): the traversal's alpha test for shadow and
// camera rays against analytic answers, the integrators agreeing bit for bit on a scene with
// cut-outs, and the loaders' coverage.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "render/device_scene.h"
#include "render/renderer.h"
#include "support/test_support.h"

namespace swell {
namespace {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kRho = 0.5f;  // the floor's albedo
constexpr int kSize = 48;     // image width and height
// The coverage texture: kCols x kRows texels, 1 (opaque) or 0, read with the NEAREST filter.
constexpr int kCols = 4, kRows = 8;
const int kPattern[kRows][kCols] = {{1, 0, 1, 0}, {0, 1, 1, 0}, {1, 1, 0, 0}, {0, 0, 1, 1},
                                    {1, 0, 0, 1}, {0, 1, 0, 1}, {1, 1, 1, 0}, {0, 0, 0, 1}};

// The diffuse floor (test::floor_scene) of albedo kRho, emitting `floor_emission`.
Scene floor_scene(glm::vec3 floor_emission = glm::vec3(0.0f)) {
  return test::floor_scene(SceneMaterial{"floor", glm::vec3(kRho), floor_emission});
}

// A black quad at height y over x in [-1, 1], z in [-5, 5], facing up, with texture coordinates
// u = (x + 1) / 2, v = (z + 5) / 10 (OBJ's: the image's row t = 1 - v), of a MASK or BLEND
// material: coverage from the kPattern texture (NEAREST) or the factor alone.
void add_cutout_quad(Scene& scene, float y, SceneMaterial::AlphaMode mode, bool textured,
                     float factor) {
  SceneMaterial m{"cutout", glm::vec3(0.0f), glm::vec3(0.0f)};
  m.alpha_mode = mode;
  m.alpha_factor = factor;
  if (textured) {
    TextureImage t;
    t.path = "pattern";
    t.width = kCols;
    t.height = kRows;
    t.rgb.assign(kCols * kRows * 3, 1.0f);
    t.has_alpha_channel = true;
    for (int j = 0; j < kRows; ++j) {
      for (int i = 0; i < kCols; ++i) t.alpha.push_back(static_cast<float>(kPattern[j][i]));
    }
    scene.textures.push_back(t);
    m.alpha_texture.image = static_cast<int>(scene.textures.size() - 1);
    m.alpha_texture.sampler.nearest = true;
  }
  const int material = static_cast<int>(scene.materials.size());
  scene.materials.push_back(m);
  glm::vec3 a(-1, y, -5), b(1, y, -5), c(1, y, 5), d(-1, y, 5);
  auto uv = [](glm::vec3 p) { return glm::vec2((p.x + 1.0f) / 2.0f, (p.z + 5.0f) / 10.0f); };
  for (const auto& tri : {std::array<glm::vec3, 3>{a, d, c}, std::array<glm::vec3, 3>{a, c, b}}) {
    Triangle t{{tri[0], tri[1], tri[2]}, material};
    t.has_uvs = true;
    for (int k = 0; k < 3; ++k) t.uv[k] = uv(tri[k]);
    scene.triangles.push_back(t);
  }
}

// Whether the quad's texel at (x, z) is opaque, and how far (x, z) is from the texel's edges.
bool opaque_at(float x, float z, float* edge_distance) {
  const float s = (x + 1.0f) / 2.0f, t = 1.0f - (z + 5.0f) / 10.0f;
  const float fi = s * kCols, fj = t * kRows;
  const int i = static_cast<int>(std::floor(fi)), j = static_cast<int>(std::floor(fj));
  const float dx = std::min(fi - i, i + 1 - fi) * (2.0f / kCols);
  const float dz = std::min(fj - j, j + 1 - fj) * (10.0f / kRows);
  *edge_distance = std::min({dx, dz, std::abs(std::abs(x) - 1.0f)});
  if (std::abs(x) >= 1.0f) return false;
  return kPattern[j][i] != 0;
}

// The point at height y seen through image position (sx, sy) in [0, 1]^2 (kernels/camera.h).
glm::vec3 plane_point(const FrameConstants& fc, float sx, float sy, float y) {
  glm::vec3 o(fc.camera_origin[0], fc.camera_origin[1], fc.camera_origin[2]);
  glm::vec3 tl(fc.camera_top_left[0], fc.camera_top_left[1], fc.camera_top_left[2]);
  glm::vec3 h(fc.camera_horizontal[0], fc.camera_horizontal[1], fc.camera_horizontal[2]);
  glm::vec3 v(fc.camera_vertical[0], fc.camera_vertical[1], fc.camera_vertical[2]);
  glm::vec3 d = tl + sx * h - sy * v;
  return o + d * ((y - o.y) / d.y);
}

RenderSettings direct_settings(int spp) {
  RenderSettings s;
  s.width = s.height = kSize;
  s.spp = spp;
  s.max_bounces = 0;  // direct light only
  return s;
}

// A pixel's footprint on the floor is 3.46 / 48 = 0.072 wide: a pixel whose centre is farther
// than this from every texel edge lies inside one texel's shadow or light.
constexpr float kMargin = 0.075f;

// A MASK quad between the sun (straight down) and the floor: its shadow is exactly its opaque
// texels. Pixels inside an opaque texel's shadow are black, those inside a transparent one's (or
// beside the quad) see E rho / pi, to float rounding; the two counts are what the pattern says.
TEST(Alpha, MaskShadowIsExactlyTheOpaqueTexels) {
  Scene scene = floor_scene();
  PunctualLight sun;
  sun.type = PunctualLight::Type::directional;
  sun.direction = glm::vec3(0.0f, -1.0f, 0.0f);
  sun.intensity = glm::vec3(1.0f, 2.0f, 3.0f);
  scene.punctual_lights.push_back(sun);
  // Above the camera, so that only shadow rays meet it.
  add_cutout_quad(scene, 30.0f, SceneMaterial::AlphaMode::mask, true, 1.0f);
  RenderSettings s = direct_settings(4);
  for (Integrator integrator : {Integrator::wavefront, Integrator::megakernel}) {
    s.integrator = integrator;
    std::vector<float> image =
        test::render(test::default_device(), scene, s, test::top_camera()).film.mean_rgb();
    FrameConstants fc = make_frame_constants(s, test::top_camera(), SceneConstants{});
    int shaded = 0, lit = 0, lit_through = 0;
    for (int y = 0; y < kSize; ++y) {
      for (int x = 0; x < kSize; ++x) {
        const glm::vec3 p = plane_point(fc, (x + 0.5f) / kSize, (y + 0.5f) / kSize, 0.0f);
        float edge = 0.0f;
        const bool opaque = opaque_at(p.x, p.z, &edge);
        if (edge < kMargin) continue;
        const float* rgb = &image[(static_cast<size_t>(y) * kSize + x) * 3];
        for (int c = 0; c < 3; ++c) {
          if (opaque) {
            ASSERT_EQ(rgb[c], 0.0f) << x << " " << y;
          } else {
            ASSERT_NEAR(rgb[c], sun.intensity[c] * kRho / kPi, 1e-6) << x << " " << y;
          }
        }
        shaded += opaque;
        lit += !opaque;
        lit_through += !opaque && std::abs(p.x) < 1.0f;
      }
    }
    std::printf("%s: %d pixels in the opaque texels' shadow, %d lit (%d through the quad)\n",
                to_string(integrator), shaded, lit, lit_through);
    EXPECT_GT(shaded, 100);
    EXPECT_GT(lit_through, 100);
  }
}

// The fraction of the shaded region's light that arrives through a BLEND quad: its mean over the
// pixels under the quad, relative to E rho / pi.
double blend_transmission(const Scene& scene, const RenderSettings& s, float y_quad,
                          bool camera_sees_floor_emission) {
  std::vector<float> image =
      test::render(test::default_device(), scene, s, test::top_camera()).film.mean_rgb();
  FrameConstants fc = make_frame_constants(s, test::top_camera(), SceneConstants{});
  double sum = 0.0;
  int n = 0;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const glm::vec3 p = plane_point(fc, (x + 0.5f) / kSize, (y + 0.5f) / kSize, y_quad);
      if (std::abs(p.x) > 1.0f - kMargin) continue;
      const float* rgb = &image[(static_cast<size_t>(y) * kSize + x) * 3];
      sum += camera_sees_floor_emission ? rgb[0] : rgb[0] / (kRho / kPi);
      ++n;
    }
  }
  return sum / n;
}

// BLEND at alpha 0.5: each shadow ray passes with probability 1/2, so the shadow is half as dark
// in the mean. Over the ~1300 pixels x 16 samples under the quad the binomial standard error of
// the mean is 0.5 / sqrt(21000) = 0.0035; 0.02 is more than 5 of it.
TEST(Alpha, BlendAtOneHalfGivesHalfTheShadow) {
  Scene scene = floor_scene();
  PunctualLight sun;
  sun.type = PunctualLight::Type::directional;
  sun.direction = glm::vec3(0.0f, -1.0f, 0.0f);
  sun.intensity = glm::vec3(1.0f);
  scene.punctual_lights.push_back(sun);
  add_cutout_quad(scene, 30.0f, SceneMaterial::AlphaMode::blend, false, 0.5f);
  RenderSettings s = direct_settings(16);
  const double through = blend_transmission(scene, s, 0.0f, false);
  std::printf("BLEND 0.5: %.4f of the light passes\n", through);
  EXPECT_NEAR(through, 0.5, 0.02);
}

// Camera rays see through a cut-out: a black MASK quad over an emissive floor shows the floor's
// emission exactly through its transparent texels and black on its opaque ones; a BLEND quad of
// alpha 0.5 shows half of it in the mean.
TEST(Alpha, CameraRaysSeeThroughMaskAndBlend) {
  Scene scene = floor_scene(glm::vec3(1.0f));
  scene.materials[0].diffuse = glm::vec3(0.0f);
  add_cutout_quad(scene, 1.5f, SceneMaterial::AlphaMode::mask, true, 1.0f);
  RenderSettings s = direct_settings(4);
  std::vector<float> image =
      test::render(test::default_device(), scene, s, test::top_camera()).film.mean_rgb();
  FrameConstants fc = make_frame_constants(s, test::top_camera(), SceneConstants{});
  int seen = 0, hidden = 0;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const glm::vec3 p = plane_point(fc, (x + 0.5f) / kSize, (y + 0.5f) / kSize, 1.5f);
      float edge = 0.0f;
      // The quad's footprint per pixel is half the floor's: the floor's margin covers it.
      const bool opaque = opaque_at(p.x, p.z, &edge);
      if (edge < kMargin) continue;
      const float r = image[(static_cast<size_t>(y) * kSize + x) * 3];
      ASSERT_EQ(r, opaque ? 0.0f : 1.0f) << x << " " << y;
      seen += !opaque;
      hidden += opaque;
    }
  }
  EXPECT_GT(seen, 100);
  EXPECT_GT(hidden, 100);
  Scene blend = floor_scene(glm::vec3(1.0f));
  blend.materials[0].diffuse = glm::vec3(0.0f);
  add_cutout_quad(blend, 1.5f, SceneMaterial::AlphaMode::blend, false, 0.5f);
  s.spp = 16;
  const double through = blend_transmission(blend, s, 1.5f, true);
  std::printf("camera through BLEND 0.5: %.4f\n", through);
  EXPECT_NEAR(through, 0.5, 0.02);
}

// The wavefront (intersect_sorted, shadow_cutouts) and the megakernel make the same decisions for
// every ray, so a scene with MASK and BLEND cut-outs, bounces and an area light gives the same
// film bit for bit; and a scene without cut-outs compiles no alpha test.
TEST(Alpha, MegakernelMatchesWavefrontWithCutouts) {
  Scene scene = floor_scene();
  // An emissive quad above everything, facing down.
  const int light = static_cast<int>(scene.materials.size());
  scene.materials.push_back(SceneMaterial{"light", glm::vec3(0.0f), glm::vec3(4.0f)});
  glm::vec3 a(-1, 4, -1), b(1, 4, -1), c(1, 4, 1), d(-1, 4, 1);
  scene.triangles.push_back(Triangle{{a, b, c}, light});
  scene.triangles.push_back(Triangle{{a, c, d}, light});
  add_cutout_quad(scene, 1.5f, SceneMaterial::AlphaMode::mask, true, 1.0f);
  add_cutout_quad(scene, 0.8f, SceneMaterial::AlphaMode::blend, false, 0.4f);
  RenderSettings s;
  s.width = s.height = 32;
  s.spp = 8;
  s.max_bounces = 4;
  Camera camera;
  camera.position = glm::vec3(0.5f, 3.0f, 2.5f);
  camera.look_at = glm::vec3(0.0f);
  camera.fov_degrees = 60.0f;
  RenderResult wavefront = test::render(test::default_device(), scene, s, camera);
  s.integrator = Integrator::megakernel;
  RenderResult mega = test::render(test::default_device(), scene, s, camera);
  EXPECT_TRUE(test::films_bit_identical(wavefront.film, mega.film));
  EXPECT_EQ(wavefront.stats.total_rays, mega.stats.total_rays);
  EXPECT_NE(wavefront.stats.build_options.find("SWELL_ALPHA_TEST"), std::string::npos);
  Scene opaque = floor_scene();
  opaque.materials.push_back(SceneMaterial{"light", glm::vec3(0.0f), glm::vec3(4.0f)});
  opaque.triangles.push_back(Triangle{{a, b, c}, 1});
  RenderResult plain = test::render(test::default_device(), opaque, s, camera);
  EXPECT_EQ(plain.stats.build_options.find("SWELL_ALPHA_TEST"), std::string::npos);
}

}  // namespace
}  // namespace swell
