// Punctual lights (point, spot, directional): renders against their analytic direct light, the
// light-selection table with them in it, and the integrators agreeing bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "render/device_scene.h"
#include "render/renderer.h"
#include "support/image_stats.h"
#include "support/test_support.h"

namespace swell {
namespace {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kRho = 0.5f;  // the floor's albedo
constexpr int kSize = 48;     // image width and height

// The diffuse floor (test::floor_scene) of albedo kRho, seen from above by a camera whose view it
// fills.
Scene floor_scene() {
  return test::floor_scene(SceneMaterial{"floor", glm::vec3(kRho), glm::vec3(0.0f)});
}

RenderSettings direct_settings(int spp) {
  RenderSettings s;
  s.width = s.height = kSize;
  s.spp = spp;
  s.max_bounces = 0;  // direct light only: the analytic answer is the whole image
  return s;
}

// The floor point seen through image position (sx, sy) in [0, 1]^2, by the frame the kernels
// get (make_frame_constants, kernels/camera.h).
glm::vec3 floor_point(const FrameConstants& fc, float sx, float sy) {
  glm::vec3 o(fc.camera_origin[0], fc.camera_origin[1], fc.camera_origin[2]);
  glm::vec3 tl(fc.camera_top_left[0], fc.camera_top_left[1], fc.camera_top_left[2]);
  glm::vec3 h(fc.camera_horizontal[0], fc.camera_horizontal[1], fc.camera_horizontal[2]);
  glm::vec3 v(fc.camera_vertical[0], fc.camera_vertical[1], fc.camera_vertical[2]);
  glm::vec3 d = tl + sx * h - sy * v;
  return o + d * (-o.y / d.y);
}

// Each pixel's expected radiance: `radiance` of the floor point averaged over the pixel (the
// box filter) by an 8x8 midpoint rule.
template <typename F>
std::vector<float> expected_image(const RenderSettings& s, const Camera& camera, F radiance) {
  FrameConstants fc = make_frame_constants(s, camera, SceneConstants{});
  std::vector<float> out(static_cast<size_t>(s.width) * s.height * 3, 0.0f);
  constexpr int n = 8;
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      glm::dvec3 sum(0.0);
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          glm::vec3 p =
              floor_point(fc, (x + (i + 0.5f) / n) / s.width, (y + (j + 0.5f) / n) / s.height);
          sum += glm::dvec3(radiance(p));
        }
      }
      for (int c = 0; c < 3; ++c) {
        out[(static_cast<size_t>(y) * s.width + x) * 3 + c] = static_cast<float>(sum[c] / (n * n));
      }
    }
  }
  return out;
}

// The largest |rendered - expected| over every pixel and channel, relative to the expected
// image's largest value.
double worst_error(const std::vector<float>& image, const std::vector<float>& expected) {
  double peak = 0.0, worst = 0.0;
  for (float e : expected) peak = std::max(peak, static_cast<double>(e));
  for (size_t i = 0; i < image.size(); ++i) {
    worst = std::max(worst, std::abs(static_cast<double>(image[i]) - expected[i]));
  }
  return worst / peak;
}

// A point light's direct light on a Lambertian floor: L = rho / pi * I cos(theta) / r^2. Light
// sampling from a point light has no variance, so what remains is the camera's jitter over each
// pixel (64 Sobol samples) against the 8x8 midpoint rule: both integrate the same smooth function
// over the pixel; 2e-3 of the peak bounds their difference with a wide margin (the measured worst
// is 5.3e-5, near the light, where the function bends most).
TEST(PunctualLights, PointLightMatchesTheAnalyticIrradiance) {
  Scene scene = floor_scene();
  PunctualLight light;
  light.type = PunctualLight::Type::point;
  light.position = glm::vec3(0.3f, 1.0f, -0.2f);
  light.intensity = glm::vec3(1.0f, 2.0f, 3.0f);
  scene.punctual_lights.push_back(light);
  for (LightStrategy strategy : {LightStrategy::nee, LightStrategy::mis}) {
    RenderSettings s = direct_settings(64);
    s.lights = strategy;
    std::vector<float> image =
        test::render(test::default_device(), scene, s, test::top_camera()).film.mean_rgb();
    std::vector<float> expected = expected_image(s, test::top_camera(), [&](glm::vec3 p) {
      glm::vec3 to_light = light.position - p;
      float r2 = glm::dot(to_light, to_light);
      float cos_theta = to_light.y / std::sqrt(r2);
      return kRho / kPi * light.intensity * cos_theta / r2;
    });
    const double worst = worst_error(image, expected);
    std::printf("point light, %s: worst pixel error %.2e of the peak\n", to_string(strategy),
                worst);
    EXPECT_LT(worst, 2e-3) << to_string(strategy);
  }
}

// A directional light on a plane: every pixel is E cos(theta) rho / pi, exactly (no jitter
// changes a constant), within float rounding. A blocker far above the floor, outside the light's
// range of any finite shadow ray but for one that goes to infinity, shades a band of the floor.
TEST(PunctualLights, DirectionalLightGivesExactlyERhoOverPi) {
  Scene scene = floor_scene();
  PunctualLight sun;
  sun.type = PunctualLight::Type::directional;
  sun.direction = glm::normalize(glm::vec3(0.6f, -0.8f, 0.0f));
  sun.intensity = glm::vec3(1.0f, 2.0f, 3.0f);
  scene.punctual_lights.push_back(sun);
  RenderSettings s = direct_settings(4);
  std::vector<float> image =
      test::render(test::default_device(), scene, s, test::top_camera()).film.mean_rgb();
  const glm::vec3 expected = sun.intensity * 0.8f * kRho / kPi;
  for (size_t i = 0; i < image.size(); ++i) {
    ASSERT_NEAR(image[i], expected[i % 3], 1e-6 * expected[i % 3]) << "pixel " << i / 3;
  }
  // Straight down, with a strip |x| < 1 at height 30 between it and the floor: the floor under
  // the strip (|x| < 0.9, away from the pixels it only partly covers) is black, the rest lit.
  sun.direction = glm::vec3(0.0f, -1.0f, 0.0f);
  scene.punctual_lights[0] = sun;
  scene.materials.push_back(SceneMaterial{"blocker", glm::vec3(0.0f), glm::vec3(0.0f)});
  glm::vec3 a(-1, 30, -5), b(1, 30, -5), c(1, 30, 5), d(-1, 30, 5);
  scene.triangles.push_back(Triangle{{a, d, c}, 1});
  scene.triangles.push_back(Triangle{{a, c, b}, 1});
  image = test::render(test::default_device(), scene, s, test::top_camera()).film.mean_rgb();
  FrameConstants fc = make_frame_constants(s, test::top_camera(), SceneConstants{});
  int shaded = 0, lit = 0;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const float px = floor_point(fc, (x + 0.5f) / kSize, (y + 0.5f) / kSize).x;
      const float* rgb = &image[(static_cast<size_t>(y) * kSize + x) * 3];
      for (int c = 0; c < 3; ++c) {
        if (std::abs(px) < 0.9f) {
          ASSERT_EQ(rgb[c], 0.0f) << x << " " << y;
        } else if (std::abs(px) > 1.1f) {
          ASSERT_NEAR(rgb[c], sun.intensity[c] * kRho / kPi, 1e-6) << x << " " << y;
        }
      }
      shaded += std::abs(px) < 0.9f;
      lit += std::abs(px) > 1.1f;
    }
  }
  EXPECT_GT(shaded, 100);
  EXPECT_GT(lit, 100);
}

// KHR_lights_punctual's spot falloff: full intensity inside the inner cone, none outside the
// outer, s^2 between (s the linear ramp of the cosine between the cones). The same bound as the
// point light's: the measured worst, 6.8e-4 of the peak, is at the kink of the inner cone's edge,
// which the midpoint rule integrates least well.
TEST(PunctualLights, SpotFalloffInsideBetweenAndOutsideTheCones) {
  Scene scene = floor_scene();
  PunctualLight spot;
  spot.type = PunctualLight::Type::spot;
  spot.position = glm::vec3(0.0f, 1.0f, 0.0f);
  spot.direction = glm::vec3(0.0f, -1.0f, 0.0f);
  spot.intensity = glm::vec3(2.0f);
  spot.inner_cone = glm::radians(20.0f);
  spot.outer_cone = glm::radians(40.0f);
  scene.punctual_lights.push_back(spot);
  RenderSettings s = direct_settings(64);
  std::vector<float> image =
      test::render(test::default_device(), scene, s, test::top_camera()).film.mean_rgb();
  const float cos_inner = std::cos(spot.inner_cone), cos_outer = std::cos(spot.outer_cone);
  auto falloff = [&](glm::vec3 p) {
    glm::vec3 wi = glm::normalize(spot.position - p);
    float cd = glm::dot(spot.direction, -wi);
    float t = std::clamp((cd - cos_outer) / (cos_inner - cos_outer), 0.0f, 1.0f);
    return t * t;
  };
  std::vector<float> expected = expected_image(s, test::top_camera(), [&](glm::vec3 p) {
    glm::vec3 to_light = spot.position - p;
    float r2 = glm::dot(to_light, to_light);
    return kRho / kPi * spot.intensity * falloff(p) * (to_light.y / std::sqrt(r2)) / r2;
  });
  const double worst = worst_error(image, expected);
  std::printf("spot light: worst pixel error %.2e of the peak\n", worst);
  EXPECT_LT(worst, 2e-3);
  // Each region is in the image: the inner cone (falloff 1), the ramp and the dark outside.
  FrameConstants fc = make_frame_constants(s, test::top_camera(), SceneConstants{});
  int inner = 0, ramp = 0, outside = 0;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      glm::vec3 p = floor_point(fc, (x + 0.5f) / kSize, (y + 0.5f) / kSize);
      float f = falloff(p);
      const float* rgb = &image[(static_cast<size_t>(y) * kSize + x) * 3];
      if (f == 1.0f) ++inner;
      if (f > 0.1f && f < 0.9f) ++ramp;
      // Outside the outer cone at all four corners of the pixel: exactly dark.
      bool dark = true;
      for (int corner = 0; corner < 4; ++corner) {
        glm::vec3 q =
            floor_point(fc, (x + (corner & 1)) / float(kSize), (y + (corner >> 1)) / float(kSize));
        dark = dark && glm::dot(glm::normalize(q - spot.position), spot.direction) < cos_outer;
      }
      if (dark) {
        ++outside;
        EXPECT_EQ(rgb[0], 0.0f) << x << " " << y;
      }
    }
  }
  EXPECT_GT(inner, 50);
  EXPECT_GT(ramp, 50);
  EXPECT_GT(outside, 50);
}

// Light selection includes the punctual lights by power, after the emissive triangles: the
// probabilities sum to the share given (1 - env_select), the cdf ends at 1, and each entry's
// probability is its power over the total (pi A L for a triangle, 4 pi I for a point light,
// E pi r^2 for a directional light, by luminance).
TEST(PunctualLights, SelectionByPowerSumsToOne) {
  Scene scene = floor_scene();
  scene.materials.push_back(SceneMaterial{"light", glm::vec3(0.0f), glm::vec3(4.0f)});
  scene.triangles.push_back(
      Triangle{{glm::vec3(0, 1, 0), glm::vec3(0, 1, 1), glm::vec3(1, 1, 0)}, 1});
  PunctualLight point, spot, sun;
  point.position = glm::vec3(0, 1, 0);
  point.intensity = glm::vec3(1.0f, 2.0f, 3.0f);
  spot.type = PunctualLight::Type::spot;
  spot.position = glm::vec3(0, 1, 0);
  spot.direction = glm::vec3(0, -1, 0);
  spot.intensity = glm::vec3(5.0f);
  spot.inner_cone = 0.3f;
  spot.outer_cone = 0.6f;
  sun.type = PunctualLight::Type::directional;
  sun.direction = glm::vec3(0, -1, 0);
  sun.intensity = glm::vec3(0.25f);
  scene.punctual_lights = {point, spot, sun};
  std::vector<ShadingTriangle> tris = shading_triangles(scene);
  const float share = 0.75f;
  std::vector<Emitter> table = build_emitter_table(scene, tris, share);
  ASSERT_EQ(table.size(), 4u);
  EXPECT_EQ(table[0].triangle, 2);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(table[1 + i].triangle, SWELL_DELTA_LIGHT_ENTRY(i));
  double sum = 0.0;
  for (const Emitter& e : table) sum += e.pdf_select;
  EXPECT_NEAR(sum, share, 1e-6);
  EXPECT_EQ(table.back().cdf, 1.0f);
  for (size_t i = 1; i < table.size(); ++i) EXPECT_GE(table[i].cdf, table[i - 1].cdf);
  // The powers, written out: luminance (Rec. 709) of each colour.
  auto lum = [](glm::vec3 c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; };
  const double r = 0.5 * glm::length(scene.bounds().extent());
  const double area = 0.5;
  const double ci = std::cos(0.3), co = std::cos(0.6);
  const double power[4] = {kPi * area * 4.0, 4.0 * kPi * lum(point.intensity),
                           2.0 * kPi * 5.0 * ((1.0 - ci) + 0.5 * (ci - co)), kPi * r * r * 0.25};
  const double total = power[0] + power[1] + power[2] + power[3];
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(table[static_cast<size_t>(i)].pdf_select, share * power[i] / total, 1e-6) << i;
  }
  EXPECT_NEAR(tris[2].light_pdf_area, table[0].pdf_select / area, 1e-6);
  // The device's view of them.
  std::vector<DeltaLight> d = delta_lights(scene);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].type, SWELL_DELTA_POINT);
  EXPECT_EQ(d[1].type, SWELL_DELTA_SPOT);
  EXPECT_EQ(d[2].type, SWELL_DELTA_DIRECTIONAL);
  EXPECT_FLOAT_EQ(d[1].angle_scale, static_cast<float>(1.0 / (ci - co)));
  EXPECT_FLOAT_EQ(d[1].angle_offset, static_cast<float>(-co / (ci - co)));
  EXPECT_EQ(d[0].angle_scale, 0.0f);
  EXPECT_EQ(d[0].angle_offset, 1.0f);
}

// A scene with every kind of punctual light (point, spot, directional) over a diffuse floor and a
// glossy quad (then an emitting one): the megakernel and the wavefront give the same film
// bit for bit; several lights at once agree with light sampling alone (no MIS) within noise; and
// with punctual lights only, MIS and NEE give the same radiance bit for bit, since MIS never
// weighs a delta light.
TEST(PunctualLights, IntegratorsAgreeAndMisNeverWeighsDeltaLights) {
  Scene scene = floor_scene();
  scene.materials.push_back(
      SceneMaterial{"glossy", glm::vec3(0.2f), glm::vec3(0.0f), glm::vec3(0.5f), 0.3f});
  scene.materials.push_back(SceneMaterial{"light", glm::vec3(0.0f), glm::vec3(3.0f)});
  glm::vec3 a(-0.5f, 0.3f, -0.5f), b(0.5f, 0.3f, -0.5f), c(0.5f, 0.3f, 0.5f), d(-0.5f, 0.3f, 0.5f);
  scene.triangles.push_back(Triangle{{a, d, c}, 1});
  scene.triangles.push_back(Triangle{{a, c, b}, 1});
  PunctualLight point, spot, sun;
  point.position = glm::vec3(1.0f, 1.0f, 1.0f);
  point.intensity = glm::vec3(1.0f, 0.5f, 0.2f);
  spot.type = PunctualLight::Type::spot;
  spot.position = glm::vec3(-1.0f, 1.5f, 0.0f);
  spot.direction = glm::normalize(glm::vec3(0.5f, -1.0f, 0.0f));
  spot.intensity = glm::vec3(2.0f);
  spot.inner_cone = 0.2f;
  spot.outer_cone = 0.5f;
  sun.type = PunctualLight::Type::directional;
  sun.direction = glm::normalize(glm::vec3(-0.3f, -1.0f, 0.2f));
  sun.intensity = glm::vec3(0.5f);
  scene.punctual_lights = {point, spot, sun};
  RenderSettings s = direct_settings(16);
  s.max_bounces = 4;
  RenderResult wavefront = test::render(test::default_device(), scene, s, test::top_camera());
  s.integrator = Integrator::megakernel;
  RenderResult megakernel = test::render(test::default_device(), scene, s, test::top_camera());
  EXPECT_TRUE(test::films_bit_identical(wavefront.film, megakernel.film));
  EXPECT_EQ(wavefront.stats.nonfinite_samples, 0u);
  // And with the quad light emitting: MIS against NEE alone, within noise.
  scene.triangles[2].material = scene.triangles[3].material = 2;
  s.integrator = Integrator::wavefront;
  s.spp = 64;
  s.lights = LightStrategy::mis;
  std::vector<float> mis =
      test::render(test::default_device(), scene, s, test::top_camera()).film.mean_rgb();
  s.lights = LightStrategy::nee;
  s.seed = 7;
  std::vector<float> nee =
      test::render(test::default_device(), scene, s, test::top_camera()).film.mean_rgb();
  test::NoiseAgreement n = test::compare_within_noise(mis, nee, kSize, kSize, 8);
  EXPECT_LT(n.whole_image_z, 5.0);
  EXPECT_LT(n.worst_block_z, 5.0);
  // Punctual lights alone (the quad black again), direct light only: MIS and NEE alike.
  scene.triangles[2].material = scene.triangles[3].material = 1;
  s.max_bounces = 0;
  s.seed = 0;
  s.lights = LightStrategy::mis;
  RenderResult with_mis = test::render(test::default_device(), scene, s, test::top_camera());
  s.lights = LightStrategy::nee;
  RenderResult nee_only = test::render(test::default_device(), scene, s, test::top_camera());
  EXPECT_TRUE(test::films_radiance_bit_identical(with_mis.film, nee_only.film));
  glm::dvec3 m = test::mean_rgb(with_mis.film.mean_rgb());
  EXPECT_GT(m.x, 0.0);
}

}  // namespace
}  // namespace swell
