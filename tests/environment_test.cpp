// Environment light (kernels/environment.h): the lat-long convention of its lookups, importance
// sampling against its own pdf (chi-square, on a map with a small, very bright sun), the pdf
// integrating to one over the sphere, and the host's distribution.
//
// Significance: each chi-square test rejects at alpha = 1e-3, with fixed seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "render/device_scene.h"
#include "render/renderer.h"
#include "support/chi_square.h"
#include "support/probe.h"
#include "support/test_support.h"

namespace swell {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr uint32_t kSeed = 20261216;

using test::Probe;

// A sky that brightens towards the zenith, black below the horizon's last rows, with a sun of
// three texels 20000 times brighter than the sky.
TextureImage sunset_map(int w = 64, int h = 32) {
  TextureImage map;
  map.width = w;
  map.height = h;
  map.rgb.resize(static_cast<size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      float* t = &map.rgb[(static_cast<size_t>(y) * w + x) * 3];
      float sky = y >= h - 4 ? 0.0f : 0.2f + 0.3f * (1.0f - static_cast<float>(y) / h);
      t[0] = sky * 1.2f;
      t[1] = sky;
      t[2] = sky * (0.5f + 0.5f * static_cast<float>(x) / w);
    }
  }
  for (int x = 40; x < 43; ++x) {
    float* t = &map.rgb[(static_cast<size_t>(9) * w + x) * 3];
    t[0] = 8000.0f;
    t[1] = 6000.0f;
    t[2] = 3000.0f;
  }
  return map;
}

// The map on the device as the renderer uploads it, with its frame constants.
struct DeviceEnvironment {
  Probe probe{"", "kernels/environment_probe.cl"};
  cl::Buffer constants, texels, cdf;
  int width, height;

  DeviceEnvironment(const TextureImage& map, EnvironmentSampling sampling) {
    width = map.width;
    height = map.height;
    EnvironmentDistribution d = build_environment_distribution(map);
    std::vector<cl_float4> t;
    for (size_t i = 0; i < d.pdf_uv.size(); ++i) {
      t.push_back({{map.rgb[3 * i], map.rgb[3 * i + 1], map.rgb[3 * i + 2], d.pdf_uv[i]}});
    }
    SceneConstants lights;
    lights.env_kind = SWELL_ENV_MAP;
    lights.env_width = map.width;
    lights.env_height = map.height;
    lights.env_radiance = glm::vec3(1.0f);
    lights.env_select = 1.0f;
    RenderSettings settings;
    settings.environment_sampling = sampling;
    std::vector<FrameConstants> fc = {make_frame_constants(settings, Camera{}, lights)};
    constants = probe.upload(fc);
    texels = probe.upload(t);
    cdf = probe.upload(d.cdf);
  }

  std::vector<cl_float4> sample(size_t n) {
    return probe.run<cl_float4>("probe_environment_sample", n,
                                [&](cl::Kernel& k, const cl::Buffer& out) {
                                  test::ProbeEnvironmentSampleArgs{.fc = constants,
                                                                   .texels = texels,
                                                                   .env_cdf = cdf,
                                                                   .seed = cl_uint(kSeed),
                                                                   .n = static_cast<cl_uint>(n),
                                                                   .out = out}
                                      .set(k);
                                });
  }

  // (radiance, pdf) at each direction.
  std::vector<cl_float4> eval(const std::vector<cl_float4>& directions) {
    cl::Buffer d = probe.upload(directions);
    return probe.run<cl_float4>(
        "probe_environment_eval", directions.size(), [&](cl::Kernel& k, const cl::Buffer& out) {
          test::ProbeEnvironmentEvalArgs{.fc = constants,
                                         .texels = texels,
                                         .env_cdf = cdf,
                                         .n = static_cast<cl_uint>(directions.size()),
                                         .directions = d,
                                         .out = out}
              .set(k);
        });
  }
};

// The convention of docs/scene-format.md ("Environment light"): d = (sin theta sin phi, cos theta,
// -sin theta cos phi) with theta = pi v, phi = 2 pi (u - 0.5).
cl_float4 direction_at(double u, double v) {
  double theta = kPi * v, phi = 2.0 * kPi * (u - 0.5);
  return {{static_cast<float>(std::sin(theta) * std::sin(phi)), static_cast<float>(std::cos(theta)),
           static_cast<float>(-std::sin(theta) * std::cos(phi)), 0.0f}};
}

void direction_to_uv(const cl_float4& d, double& u, double& v) {
  u = 0.5 + std::atan2(d.s[0], -d.s[2]) / (2.0 * kPi);
  v = std::acos(std::clamp(static_cast<double>(d.s[1]), -1.0, 1.0)) / kPi;
}

TEST(Environment, LookupFollowsTheLatLongConvention) {
  // Texel (x, y) holds (x, y, 1): every lookup says where it landed.
  const int w = 16, h = 8;
  TextureImage map;
  map.width = w;
  map.height = h;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) map.rgb.insert(map.rgb.end(), {float(x), float(y), 1.0f});
  }
  DeviceEnvironment env(map, EnvironmentSampling::importance);
  std::vector<cl_float4> dirs = {
      {{0.0f, 0.0f, -1.0f,
        0.0f}},  // the camera's default view: the map's centre (u, v) = (0.5, 0.5)
      {{1.0f, 0.0f, 0.0f, 0.0f}},         // +x: u = 0.75
      {{-1.0f, 0.0f, 0.0f, 0.0f}},        // -x: u = 0.25
      {{0.0f, 0.999f, -0.0447f, 0.0f}},   // near the zenith: the top row
      {{0.0f, -0.999f, -0.0447f, 0.0f}},  // near the nadir: the bottom row
  };
  // Texel centres, where bilinear filtering returns the texel itself.
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) dirs.push_back(direction_at((x + 0.5) / w, (y + 0.5) / h));
  }
  std::vector<cl_float4> r = env.eval(dirs);
  // (s, t) = (u w, v h) in texel units; bilinear weights put (s - 0.5, t - 0.5) in the result.
  EXPECT_NEAR(r[0].s[0], 0.5 * w - 0.5, 1e-3);
  EXPECT_NEAR(r[0].s[1], 0.5 * h - 0.5, 1e-3);
  EXPECT_NEAR(r[1].s[0], 0.75 * w - 0.5, 1e-3);
  EXPECT_NEAR(r[2].s[0], 0.25 * w - 0.5, 1e-3);
  EXPECT_NEAR(r[3].s[1], 0.0, 1e-3);  // clamped at the top row
  EXPECT_NEAR(r[4].s[1], h - 1.0, 1e-3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const cl_float4& c = r[5 + static_cast<size_t>(y) * w + x];
      EXPECT_NEAR(c.s[0], x, 1e-3) << "texel " << x << ", " << y;
      EXPECT_NEAR(c.s[1], y, 1e-3) << "texel " << x << ", " << y;
      EXPECT_FLOAT_EQ(c.s[2], 1.0f);
    }
  }
}

// The integral of the device pdf over each (u, v) bin of bu x bv texels, in solid angle: the
// midpoint rule on `sub` x `sub` points per texel, each weighted by its cell's exact solid angle
// dphi (cos theta0 - cos theta1).
std::vector<double> integrate_pdf(DeviceEnvironment& env, int bu, int bv, int sub,
                                  double* total = nullptr) {
  const int nu = env.width * sub, nv = env.height * sub;
  std::vector<cl_float4> dirs;
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) dirs.push_back(direction_at((i + 0.5) / nu, (j + 0.5) / nv));
  }
  std::vector<cl_float4> r = env.eval(dirs);
  const int bins_u = env.width / bu;
  std::vector<double> integral(static_cast<size_t>(bins_u * (env.height / bv)), 0.0);
  double sum = 0.0;
  for (int j = 0; j < nv; ++j) {
    double cell = 2.0 * kPi / nu * (std::cos(kPi * j / nv) - std::cos(kPi * (j + 1) / nv));
    for (int i = 0; i < nu; ++i) {
      double p = r[static_cast<size_t>(j) * nu + i].s[3] * cell;
      integral[static_cast<size_t>(j / sub / bv) * bins_u + i / sub / bu] += p;
      sum += p;
    }
  }
  if (total) *total = sum;
  return integral;
}

void check_environment_sampler(EnvironmentSampling sampling) {
  DeviceEnvironment env(sunset_map(), sampling);
  const int bu = 2, bv = 2;  // bins of 2 x 2 texels
  double total = 0.0;
  std::vector<double> expected = integrate_pdf(env, bu, bv, 4, &total);
  EXPECT_NEAR(total, 1.0, 2e-3) << "the pdf integrates to 1 over the sphere";

  const size_t n = 1 << 20;
  std::vector<cl_float4> samples = env.sample(n);
  std::vector<double> observed(expected.size(), 0.0);
  std::vector<cl_float4> dirs;
  size_t rejected = 0;
  for (const cl_float4& s : samples) {
    if (!(s.s[3] > 0.0f)) {
      ++rejected;
      continue;
    }
    double u, v;
    direction_to_uv(s, u, v);
    int i = std::min(env.width - 1, static_cast<int>(u * env.width));
    int j = std::min(env.height - 1, static_cast<int>(v * env.height));
    observed[static_cast<size_t>(j / bv) * (env.width / bu) + i / bu] += 1.0;
    if (dirs.size() < 4096) dirs.push_back(s);
  }
  EXPECT_EQ(rejected, 0u);
  for (double& e : expected) e *= static_cast<double>(n);
  test::ChiSquareResult chi = test::chi_square_test(observed, expected);
  EXPECT_GT(chi.p_value, 1e-3) << "chi2 " << chi.statistic << ", dof " << chi.degrees_of_freedom;

  // The density a sample reports is the one the pdf gives for its direction (MIS needs both).
  std::vector<cl_float4> r = env.eval(dirs);
  size_t mismatched = 0;
  for (size_t k = 0; k < dirs.size(); ++k) {
    if (std::abs(r[k].s[3] - dirs[k].s[3]) > 1e-3f * dirs[k].s[3]) ++mismatched;
  }
  // A sample within rounding of a texel edge may be looked up in its neighbour.
  EXPECT_LE(mismatched, dirs.size() / 200);
}

TEST(Environment, ImportanceSamplingMatchesItsPdf) {
  check_environment_sampler(EnvironmentSampling::importance);
}

TEST(Environment, UniformSamplingMatchesItsPdf) {
  check_environment_sampler(EnvironmentSampling::uniform);
}

TEST(Environment, ImportanceSamplingFindsTheSun) {
  // The sun's three texels hold almost all of the map's power, so almost every sample goes
  // there; uniform sampling would send 3 / (64 * 32) of them.
  DeviceEnvironment env(sunset_map(), EnvironmentSampling::importance);
  std::vector<cl_float4> samples = env.sample(1 << 16);
  size_t sun = 0;
  for (const cl_float4& s : samples) {
    double u, v;
    direction_to_uv(s, u, v);
    int i = static_cast<int>(u * env.width), j = static_cast<int>(v * env.height);
    // The sun and its bilinear footprint, one texel around it.
    if (j >= 8 && j <= 10 && i >= 39 && i <= 43) ++sun;
  }
  EXPECT_GT(static_cast<double>(sun) / samples.size(), 0.95);
}

TEST(Environment, DistributionIsNormalisedAndCoversTheFilteredMap) {
  TextureImage map = sunset_map();
  EnvironmentDistribution d = build_environment_distribution(map);
  double mean = 0.0;
  for (float p : d.pdf_uv) mean += p;
  mean /= static_cast<double>(d.pdf_uv.size());
  EXPECT_NEAR(mean, 1.0, 1e-5) << "p_uv integrates to 1 over [0,1]^2";
  const int w = map.width, h = map.height;
  EXPECT_EQ(d.cdf[h - 1], 1.0f);
  for (int y = 0; y < h; ++y) EXPECT_EQ(d.cdf[h + static_cast<size_t>(y) * w + w - 1], 1.0f);
  // The black rows next to the lit ones still get density (bilinear filtering bleeds into them);
  // the rows beyond that do not.
  EXPECT_GT(d.pdf_uv[static_cast<size_t>(h - 4) * w], 0.0f);
  EXPECT_EQ(d.pdf_uv[static_cast<size_t>(h - 2) * w], 0.0f);
  // The integral of the luminance over the sphere, texel by texel with each texel's exact solid
  // angle dphi (cos theta0 - cos theta1).
  double integral = 0.0;
  for (int y = 0; y < h; ++y) {
    double solid_angle = 2.0 * kPi / w * (std::cos(kPi * y / h) - std::cos(kPi * (y + 1) / h));
    for (int x = 0; x < w; ++x) {
      const float* t = &map.rgb[(static_cast<size_t>(y) * w + x) * 3];
      integral += (0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2]) * solid_angle;
    }
  }
  EXPECT_NEAR(d.integral, integral, 1e-3 * integral);
}

// The furnace (a scene inside a constant environment of radiance L).

constexpr float kSky = 0.75f;

Camera furnace_camera() {
  Camera c;
  c.position = {0.0f, 0.0f, 4.0f};
  c.look_at = {0.0f, 0.0f, 0.0f};
  c.fov_degrees = 40.0f;
  return c;
}

RenderSettings furnace_settings(int spp) {
  RenderSettings s;
  s.width = s.height = 48;
  s.spp = spp;
  s.max_bounces = 64;
  s.paths = 1 << 14;
  return s;
}

// A unit sphere (outward normals) of one material inside a constant sky of radiance kSky.
Scene sphere_in_sky(const SceneMaterial& material) {
  Scene scene = test::closed_sphere(3, glm::vec3(0.0f), glm::vec3(0.0f));
  for (Triangle& t : scene.triangles) std::swap(t.v[1], t.v[2]);  // outwards
  scene.materials = {material};
  scene.environment.kind = Environment::Kind::constant;
  scene.environment.radiance = glm::vec3(kSky);
  return scene;
}

TEST(EnvironmentFurnace, RaysThatMissEverythingSeeTheSkyExactly) {
  // "Empty": the one triangle (a BVH needs one) is behind the camera.
  Scene scene;
  scene.materials = {SceneMaterial{}};
  scene.triangles.push_back(
      Triangle{{glm::vec3(0, 0, 9), glm::vec3(1, 0, 9), glm::vec3(0, 1, 9)}, 0});
  scene.environment.kind = Environment::Kind::constant;
  scene.environment.radiance = glm::vec3(kSky);
  for (Integrator integrator : {Integrator::wavefront, Integrator::megakernel}) {
    RenderSettings s = furnace_settings(4);
    s.integrator = integrator;
    Film film = test::render(test::default_device(), scene, s, furnace_camera()).film;
    std::vector<float> rgb = film.mean_rgb();
    for (float v : rgb) ASSERT_EQ(v, kSky);
  }
}

TEST(EnvironmentFurnace, SmoothClearGlassConservesEnergy) {
  // A smooth dielectric reflects F and transmits 1 - F with weight 1 each: every path carries
  // throughput 1 until it leaves for the sky, so every pixel is L, up to float rounding and the
  // paths still inside the sphere when the bounce limit ends them. A faceted sphere traps a few
  // by total internal reflection between facets (as a cut gem does): at 64 bounces they darken
  // about 3% of the pixels here, at 1024 almost none.
  SceneMaterial glass;
  glass.diffuse = glm::vec3(0.0f);
  glass.glass = glm::vec3(1.0f);
  glass.ior = 1.5f;
  RenderSettings s = furnace_settings(16);
  s.max_bounces = 1024;
  Film film = test::render(test::default_device(), sphere_in_sky(glass), s, furnace_camera()).film;
  std::vector<float> rgb = film.mean_rgb();
  size_t off = 0;
  double sum = 0.0;
  for (float v : rgb) {
    sum += v;
    if (std::abs(v - kSky) > 1e-4f * kSky) ++off;
  }
  EXPECT_NEAR(sum / rgb.size(), kSky, 1e-4 * kSky);
  EXPECT_LE(off, rgb.size() / 500) << "values off by more than 1e-4";
}

// The mean over the pixels that see the sphere (a disk of radius 1 / (4 tan 20deg) in image
// units, less one pixel for the edge) and over the others.
void sphere_and_background_means(const Film& film, double& sphere, double& background,
                                 double& background_min, double& background_max) {
  std::vector<float> rgb = film.mean_rgb();
  const int w = film.width, h = film.height;
  // The silhouette of a unit sphere seen from distance 4: half-angle asin(1/4).
  double radius = std::tan(std::asin(0.25)) / std::tan(kPi * 20.0 / 180.0) * 0.5 * h;
  double sum_in = 0.0, sum_out = 0.0;
  size_t n_in = 0, n_out = 0;
  background_min = 1e30;
  background_max = -1e30;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      double r = std::hypot(x + 0.5 - 0.5 * w, y + 0.5 - 0.5 * h);
      for (int c = 0; c < 3; ++c) {
        double v = rgb[(static_cast<size_t>(y) * w + x) * 3 + c];
        if (r < radius - 1.5) {
          sum_in += v;
          ++n_in;
        } else if (r > radius + 1.5) {
          sum_out += v;
          ++n_out;
          background_min = std::min(background_min, v);
          background_max = std::max(background_max, v);
        }
      }
    }
  }
  sphere = sum_in / n_in;
  background = sum_out / n_out;
}

TEST(EnvironmentFurnace, DiffuseSphereShowsItsAlbedoTimesTheSky) {
  // A convex object sees only the sky, so a Lambertian sphere of albedo a reflects exactly a L
  // (it has no interreflections), whichever way light is found. Tolerance: 1% of the mean, about
  // 6 standard errors at 64 spp over the sphere's ~700 pixels.
  SceneMaterial diffuse;
  diffuse.diffuse = glm::vec3(0.5f);
  Scene scene = sphere_in_sky(diffuse);
  for (LightStrategy lights : {LightStrategy::bsdf, LightStrategy::nee, LightStrategy::mis}) {
    RenderSettings s = furnace_settings(64);
    s.lights = lights;
    Film film = test::render(test::default_device(), scene, s, furnace_camera()).film;
    double sphere, background, lo, hi;
    sphere_and_background_means(film, sphere, background, lo, hi);
    EXPECT_NEAR(sphere, 0.5 * kSky, 0.01 * 0.5 * kSky) << to_string(lights);
    EXPECT_EQ(lo, kSky) << to_string(lights);
    EXPECT_EQ(hi, kSky) << to_string(lights);
  }
}

// A diffuse sphere lit by a map with a sun and by an area light: BSDF sampling alone, light
// sampling alone and MIS must agree (they estimate the same integral), and the megakernel and
// the wavefront must give the same film bit for bit.
Scene sphere_under_map_and_light() {
  SceneMaterial diffuse;
  diffuse.diffuse = glm::vec3(0.6f, 0.5f, 0.4f);
  Scene scene = sphere_in_sky(diffuse);
  scene.environment.kind = Environment::Kind::map;
  scene.environment.image = sunset_map();
  // The sun at a moderate 50x the sky, so BSDF sampling alone converges in a test's time.
  for (float& v : scene.environment.image.rgb) v = std::min(v, 25.0f);
  scene.environment.strength = 1.5f;
  SceneMaterial lamp;
  lamp.diffuse = glm::vec3(0.0f);
  lamp.emission = glm::vec3(4.0f, 4.0f, 3.0f);
  scene.materials.push_back(lamp);
  // A quad above the sphere, facing down.
  glm::vec3 q[4] = {
      {-0.5f, 2.0f, -0.5f}, {0.5f, 2.0f, -0.5f}, {0.5f, 2.0f, 0.5f}, {-0.5f, 2.0f, 0.5f}};
  scene.triangles.push_back(Triangle{{q[0], q[1], q[2]}, 1});
  scene.triangles.push_back(Triangle{{q[0], q[2], q[3]}, 1});
  return scene;
}

TEST(EnvironmentFurnace, LightStrategiesAgreeUnderAMapAndAnAreaLight) {
  Scene scene = sphere_under_map_and_light();
  double mean[3];
  int i = 0;
  for (LightStrategy lights : {LightStrategy::bsdf, LightStrategy::nee, LightStrategy::mis}) {
    RenderSettings s = furnace_settings(256);
    s.lights = lights;
    Film film = test::render(test::default_device(), scene, s, furnace_camera()).film;
    double background, lo, hi;
    sphere_and_background_means(film, mean[i++], background, lo, hi);
  }
  // Tolerance 2%: the BSDF-only estimate's standard error here is about 0.4%.
  EXPECT_NEAR(mean[0], mean[2], 0.02 * mean[2]) << "bsdf against mis";
  EXPECT_NEAR(mean[1], mean[2], 0.02 * mean[2]) << "nee against mis";
}

TEST(EnvironmentFurnace, MegakernelAndWavefrontAgreeBitForBit) {
  Scene scene = sphere_under_map_and_light();
  for (EnvironmentSampling es : {EnvironmentSampling::importance, EnvironmentSampling::uniform}) {
    RenderSettings s = furnace_settings(8);
    s.environment_sampling = es;
    Film wavefront = test::render(test::default_device(), scene, s, furnace_camera()).film;
    s.integrator = Integrator::megakernel;
    Film megakernel = test::render(test::default_device(), scene, s, furnace_camera()).film;
    EXPECT_TRUE(test::films_bit_identical(wavefront, megakernel));
  }
}

}  // namespace
}  // namespace swell
