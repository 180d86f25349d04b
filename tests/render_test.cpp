// Whole renders: the white furnace, determinism, and integrators and sampling strategies agreeing
// within noise.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "scene/obj_loader.h"
#include "scene/scene_file.h"
#include "support/generated_scene.h"
#include "support/image_stats.h"
#include "support/test_support.h"

namespace swell {
namespace {

// Agreement "within noise": |z| < 5 for the whole image and for every 8x8 block and channel
// (compare_within_noise). A correct renderer exceeds 5 sigma with probability 5.7e-7 per test,
// so over the ~200 tests of one comparison a false failure has odds below 1e-4; a bias of a few
// percent in any block fails it at these sample counts.
constexpr double kNoiseZ = 5.0;

// Two 64x64 renders of one image agree within their noise: the whole image and every 8x8 block.
void expect_agree_within_noise(const RenderResult& a, const RenderResult& b,
                               const std::string& what = "") {
  test::NoiseAgreement n =
      test::compare_within_noise(a.film.mean_rgb(), b.film.mean_rgb(), 64, 64, 8);
  EXPECT_LT(n.whole_image_z, kNoiseZ) << what;
  EXPECT_LT(n.worst_block_z, kNoiseZ) << what;
}

// ---------------------------------------------------------------------------------------------
// White furnace: inside a closed surface whose walls all have albedo a and emit Le, radiance is
// Le (1 + a + a^2 + ...) = Le / (1 - a) everywhere, whatever the geometry.
constexpr float kAlbedo = 0.5f;
constexpr float kLe = 1.0f;
constexpr float kFurnaceRadiance = kLe / (1.0f - kAlbedo);

Camera inside_camera() {
  Camera c;
  c.position = glm::vec3(0.1f, -0.2f, 0.3f);
  c.look_at = glm::vec3(0.6f, 0.1f, -1.0f);
  c.fov_degrees = 90.0f;
  return c;
}

struct FurnaceResult {
  double worst_pixel_error = 0.0;  // max over pixels and channels of |L / expected - 1|
  double image_mean_error = 0.0;
};

FurnaceResult render_furnace(const Scene& scene, Sampling sampling, LightStrategy lights,
                             Sampler sampler = Sampler::independent) {
  RenderSettings s;
  s.width = s.height = 8;
  // Russian roulette makes the per-sample standard deviation about 30% of the answer with cosine
  // sampling, so 16384 samples give a pixel sigma of ~0.23% and the 1% bound is over four sigma.
  // Uniform sampling's bounce weight 2 rho cos(theta) varies too: its pixel sigma was measured at
  // 0.42% with 16384 samples, so it gets four times as many (sigma ~0.21%).
  s.spp = sampling == Sampling::uniform ? 65536 : 16384;
  s.max_bounces = 200;  // truncation error a^201, far below float precision
  s.sampling = sampling;
  s.lights = lights;
  s.sampler = sampler;
  s.seed = 7;
  RenderResult r = test::render(test::default_device(), scene, s, inside_camera());
  FurnaceResult f;
  std::vector<float> rgb = r.film.mean_rgb();
  double sum = 0.0;
  for (float v : rgb) {
    f.worst_pixel_error = std::max(f.worst_pixel_error, std::fabs(v / kFurnaceRadiance - 1.0));
    sum += v;
  }
  f.image_mean_error = std::fabs(sum / rgb.size() / kFurnaceRadiance - 1.0);
  return f;
}

struct Strategy {
  Sampling sampling;
  LightStrategy lights;
};

// gtest prints parameters in test listings (and so in ctest's output): print a readable name
// rather than the raw bytes.
void PrintTo(const Strategy& s, std::ostream* os) {
  *os << "--sampling " << to_string(s.sampling) << " --lights " << to_string(s.lights);
}

std::string name_of(const ::testing::TestParamInfo<Strategy>& info) {
  return std::string(to_string(info.param.sampling)) + "_" + to_string(info.param.lights);
}

class FurnaceAll : public ::testing::TestWithParam<Strategy> {};
class FurnaceBoxBsdfMis : public ::testing::TestWithParam<Strategy> {};

// A sphere: cos(theta_x) cos(theta_y) / d^2 is the same for every pair of points on a sphere, so
// light sampling has almost no geometric variance and every strategy converges per pixel.
TEST_P(FurnaceAll, SphereEveryPixelWithinOnePercent) {
  Scene sphere = test::closed_sphere(2, glm::vec3(kAlbedo), glm::vec3(kLe));
  FurnaceResult f = render_furnace(sphere, GetParam().sampling, GetParam().lights);
  EXPECT_LT(f.worst_pixel_error, 0.01);
}

INSTANTIATE_TEST_SUITE_P(Strategies, FurnaceAll,
                         ::testing::Values(Strategy{Sampling::uniform, LightStrategy::bsdf},
                                           Strategy{Sampling::uniform, LightStrategy::nee},
                                           Strategy{Sampling::uniform, LightStrategy::mis},
                                           Strategy{Sampling::cosine, LightStrategy::bsdf},
                                           Strategy{Sampling::cosine, LightStrategy::nee},
                                           Strategy{Sampling::cosine, LightStrategy::mis}),
                         name_of);

// The closed box, with BSDF sampling and with MIS: every pixel within 1%.
TEST_P(FurnaceBoxBsdfMis, BoxEveryPixelWithinOnePercent) {
  Scene box = test::closed_box(glm::vec3(kAlbedo), glm::vec3(kLe));
  FurnaceResult f = render_furnace(box, GetParam().sampling, GetParam().lights);
  EXPECT_LT(f.worst_pixel_error, 0.01);
}

INSTANTIATE_TEST_SUITE_P(Strategies, FurnaceBoxBsdfMis,
                         ::testing::Values(Strategy{Sampling::uniform, LightStrategy::bsdf},
                                           Strategy{Sampling::uniform, LightStrategy::mis},
                                           Strategy{Sampling::cosine, LightStrategy::bsdf},
                                           Strategy{Sampling::cosine, LightStrategy::mis}),
                         name_of);

// The quasi-Monte Carlo samplers are unbiased too: the box with MIS and with BSDF sampling, every
// pixel within 1% (the same bound; their error is below independent sampling's).
TEST(FurnaceBoxSamplers, BoxEveryPixelWithinOnePercent) {
  Scene box = test::closed_box(glm::vec3(kAlbedo), glm::vec3(kLe));
  for (Sampler sampler : {Sampler::sobol, Sampler::zsobol}) {
    for (LightStrategy l : {LightStrategy::bsdf, LightStrategy::mis}) {
      FurnaceResult f = render_furnace(box, Sampling::cosine, l, sampler);
      EXPECT_LT(f.worst_pixel_error, 0.01) << to_string(sampler) << ", " << to_string(l);
    }
  }
}

// Light sampling alone in the box converges, but not per pixel at any test budget: for a vertex
// at distance a from an edge, area sampling the adjacent wall gives contributions ~ a b / d^4
// (b the sample's distance from the edge, d^2 = a^2 + b^2), whose second moment grows as 1/a^3;
// integrated over vertex positions near edges, the variance is infinite, so rare fireflies keep
// single pixels off. The image mean is checked instead.
TEST(FurnaceBoxNee, ImageMeanWithinOnePercent) {
  Scene box = test::closed_box(glm::vec3(kAlbedo), glm::vec3(kLe));
  for (Sampling s : {Sampling::uniform, Sampling::cosine}) {
    FurnaceResult f = render_furnace(box, s, LightStrategy::nee);
    EXPECT_LT(f.image_mean_error, 0.01) << to_string(s);
  }
}

// ---------------------------------------------------------------------------------------------
// Determinism and agreement between settings, on the project's Cornell box.

struct CornellRender {
  test::ProjectScene cornell = test::cornell_box();
  RenderResult render(RenderSettings s) const {
    return test::render(test::default_device(), cornell.scene, s, cornell.camera);
  }
};

RenderSettings small_settings() {
  RenderSettings s;
  s.width = s.height = 64;
  s.spp = 32;
  s.max_bounces = 8;
  return s;
}

TEST(Determinism, SameSeedIsBitIdentical) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  RenderResult a = cornell.render(small_settings());
  RenderResult b = cornell.render(small_settings());
  EXPECT_TRUE(test::films_bit_identical(a.film, b.film));
  EXPECT_EQ(a.film.total_samples(), 64u * 64u * 32u);
}

TEST(Determinism, SeedChangesTheNoiseNotTheImage) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  RenderSettings s = small_settings();
  RenderResult a = cornell.render(s);
  s.seed = 12345;
  RenderResult b = cornell.render(s);
  EXPECT_FALSE(test::films_bit_identical(a.film, b.film));
  expect_agree_within_noise(a, b);
}

// The wavefront size changes which paths share a batch, not the image: random numbers are keyed
// by (seed, pixel, sample, bounce, dimension), and accumulate adds each pixel's samples in sample
// order whatever the batch boundaries, so the film is bit-identical (stronger than agreeing
// within noise). 777 paths is not a divisor of the 4096 pixels, so batches straddle passes.
TEST(Determinism, WavefrontSizeDoesNotChangeTheImage) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  RenderSettings s = small_settings();
  RenderResult a = cornell.render(s);
  for (size_t paths : {size_t{777}, size_t{4096}, size_t{1} << 20}) {
    s.paths = paths;
    RenderResult b = cornell.render(s);
    EXPECT_TRUE(test::films_bit_identical(a.film, b.film)) << "--paths " << paths;
    test::NoiseAgreement n =
        test::compare_within_noise(a.film.mean_rgb(), b.film.mean_rgb(), 64, 64, 8);
    EXPECT_LT(n.worst_block_z, kNoiseZ);
  }
  // Nor does path regeneration (--samples-per-slot, 4 by default above): batches of 777 samples
  // without it, 777 x 5 with more of it.
  s.paths = 777;
  for (int k : {1, 5}) {
    s.samples_per_slot = k;
    RenderResult c = cornell.render(s);
    EXPECT_TRUE(test::films_bit_identical(a.film, c.film)) << "--samples-per-slot " << k;
    EXPECT_EQ(a.stats.total_rays, c.stats.total_rays);
  }
}

// Every traced ray is counted twice, independently: by the launch sizes and by the paths.
TEST(Determinism, RayCountsAgree) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  RenderResult r = cornell.render(small_settings());
  EXPECT_EQ(r.stats.total_rays, r.stats.closest_rays + r.stats.shadow_rays + r.stats.finish_rays);
  EXPECT_EQ(r.stats.kernel("raygen").items, 64u * 64u * 32u);
  EXPECT_EQ(r.stats.kernel("accumulate").items, 64u * 64u * 32u);
  EXPECT_EQ(r.stats.nonfinite_samples, 0u);
}

// The megakernel runs the same device functions on the same random numbers, and accumulate adds
// in the same order: with the same seed the two integrators give the same film, bit for bit; with
// another seed they agree within noise.
TEST(Integrators, MegakernelMatchesWavefront) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  RenderSettings s = small_settings();
  s.spp = 64;
  RenderResult a = cornell.render(s);
  s.integrator = Integrator::megakernel;
  RenderResult same = cornell.render(s);
  EXPECT_TRUE(test::films_bit_identical(a.film, same.film));
  EXPECT_EQ(same.stats.total_rays, a.stats.total_rays);
  s.seed = 99;
  RenderResult b = cornell.render(s);
  expect_agree_within_noise(a, b);
}

// Every sampler's numbers depend only on (seed, pixel, sample, bounce, dimension)
// (kernels/sampler.h), so with sobol and zsobol as with independent numbers the film is the same
// bit for bit with the megakernel, at shade lane widths 1 and 8, and at any wavefront size.
TEST(Samplers, IntegratorsLaneWidthsAndBatchSizesGiveTheSameFilm) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  Bvh bvh = build_bvh(cornell.cornell.scene.triangles);
  Renderer one_lane(test::default_device(), cornell.cornell.scene, bvh, "-DSWELL_SHADE_LANES=1");
  Renderer eight_lanes(test::default_device(), cornell.cornell.scene, bvh, "-DSWELL_SHADE_LANES=8");
  for (Sampler sampler : {Sampler::sobol, Sampler::zsobol}) {
    RenderSettings s = small_settings();
    s.width = 40;  // not a power of two: zsobol pads the Morton square
    s.height = 24;
    s.spp = 12;  // nor is this: zsobol's index space per pixel is 16
    s.sampler = sampler;
    RenderResult a = eight_lanes.render(s, cornell.cornell.camera);
    EXPECT_GT(a.stats.total_rays, 0u);
    RenderResult narrow = one_lane.render(s, cornell.cornell.camera);
    EXPECT_TRUE(test::films_bit_identical(a.film, narrow.film)) << to_string(sampler);
    s.paths = 777;
    RenderResult batches = eight_lanes.render(s, cornell.cornell.camera);
    EXPECT_TRUE(test::films_bit_identical(a.film, batches.film)) << to_string(sampler);
    s.integrator = Integrator::megakernel;
    RenderResult mega = eight_lanes.render(s, cornell.cornell.camera);
    EXPECT_TRUE(test::films_bit_identical(a.film, mega.film)) << to_string(sampler);
    EXPECT_EQ(a.stats.total_rays, mega.stats.total_rays) << to_string(sampler);
  }
}

// The samplers estimate the same image: sobol and zsobol agree with independent sampling within
// noise (the noise estimate treats a pixel's samples as independent, which overstates the
// quasi-Monte Carlo error, so this is a test for bias, not for the error's size).
TEST(Samplers, ConvergeToTheIndependentImage) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  RenderSettings s = small_settings();
  s.sampler = Sampler::independent;
  RenderResult independent = cornell.render(s);
  for (Sampler sampler : {Sampler::sobol, Sampler::zsobol}) {
    s.sampler = sampler;
    RenderResult r = cornell.render(s);
    EXPECT_FALSE(test::films_bit_identical(independent.film, r.film));
    expect_agree_within_noise(independent, r, to_string(sampler));
  }
}

// The shade kernel's queue appends have two implementations (kernels/shade.cl): a serial sum per
// work-group, which CPU devices get, and local atomics, which GPUs get. The queues' order differs
// but random numbers are keyed by pixel, sample and bounce, so the film must be the same, bit for
// bit; this runs the GPU variant on the CPU device.
TEST(Integrators, BothQueueAppendVariantsGiveTheSameFilm) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  RenderSettings s = small_settings();
  Bvh bvh = build_bvh(cornell.cornell.scene.triangles);
  Renderer serial(test::default_device(), cornell.cornell.scene, bvh,
                  "-DSWELL_GROUP_APPEND_SERIAL=1");
  Renderer atomics(test::default_device(), cornell.cornell.scene, bvh,
                   "-DSWELL_GROUP_APPEND_SERIAL=0");
  RenderResult a = serial.render(s, cornell.cornell.camera);
  RenderResult b = atomics.render(s, cornell.cornell.camera);
  EXPECT_TRUE(test::films_bit_identical(a.film, b.film));
  EXPECT_EQ(a.stats.total_rays, b.stats.total_rays);
  EXPECT_GT(a.stats.total_rays, 0u);
}

// The shade kernel shades SWELL_SHADE_LANES paths per work-item (kernels/lanes.h): 8 on a CPU,
// 1 on a GPU. Every width runs the same operations in the same order, so for every light
// strategy and sampling method the film must be the same, bit for bit, at widths 1, 4, 8 and 16,
// and with what a GPU runs (width 1 and local-atomic queue appends).
TEST(Integrators, EveryShadeLaneWidthGivesTheSameFilm) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  Bvh bvh = build_bvh(cornell.cornell.scene.triangles);
  const std::vector<std::string> variants = {"-DSWELL_SHADE_LANES=1", "-DSWELL_SHADE_LANES=4",
                                             "-DSWELL_SHADE_LANES=8", "-DSWELL_SHADE_LANES=16",
                                             "-DSWELL_SHADE_LANES=1 -DSWELL_GROUP_APPEND_SERIAL=0"};
  std::vector<std::unique_ptr<Renderer>> renderers;
  for (const std::string& options : variants) {
    renderers.push_back(
        std::make_unique<Renderer>(test::default_device(), cornell.cornell.scene, bvh, options));
  }
  RenderSettings s = small_settings();
  s.width = s.height = 32;
  s.spp = 8;
  for (LightStrategy l : {LightStrategy::bsdf, LightStrategy::nee, LightStrategy::mis}) {
    for (Sampling m : {Sampling::cosine, Sampling::uniform}) {
      s.lights = l;
      s.sampling = m;
      s.two_sided_lights = l == LightStrategy::nee;
      RenderResult first = renderers[0]->render(s, cornell.cornell.camera);
      EXPECT_GT(first.stats.total_rays, 0u);
      for (size_t v = 1; v < variants.size(); ++v) {
        RenderResult r = renderers[v]->render(s, cornell.cornell.camera);
        std::string what = variants[v] + ", " + to_string(l) + ", " + to_string(m);
        EXPECT_TRUE(test::films_bit_identical(first.film, r.film)) << what;
        EXPECT_EQ(first.stats.total_rays, r.stats.total_rays) << what;
      }
    }
  }
}

// Uniform and cosine hemisphere sampling estimate the same integral: the images agree within
// noise (uniform is noisier, which the noise estimate of the difference includes).
TEST(Sampling, UniformAndCosineConvergeToTheSameImage) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  for (LightStrategy l : {LightStrategy::bsdf, LightStrategy::mis}) {
    RenderSettings s = small_settings();
    s.spp = 128;
    s.lights = l;
    s.sampling = Sampling::cosine;
    RenderResult a = cornell.render(s);
    s.sampling = Sampling::uniform;
    s.seed = 3;
    RenderResult b = cornell.render(s);
    expect_agree_within_noise(a, b, to_string(l));
  }
}

// Light sampling, BSDF sampling and MIS estimate the same integral too.
TEST(Sampling, LightStrategiesConvergeToTheSameImage) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  RenderSettings s = small_settings();
  s.spp = 128;
  s.lights = LightStrategy::mis;
  RenderResult mis = cornell.render(s);
  for (LightStrategy l : {LightStrategy::nee, LightStrategy::bsdf}) {
    s.lights = l;
    s.seed = 11;
    RenderResult b = cornell.render(s);
    expect_agree_within_noise(mis, b, to_string(l));
  }
}

// Area lights sampled by area and by solid angle (kernels/triangle_light.h) estimate the same
// image, with light sampling alone (where the density is all there is) and with MIS (where the
// BSDF ray's weight must use the density light sampling had). Two-sided lights, so the ceiling
// 1 cm above the light's back face is where solid-angle sampling is used most.
TEST(Sampling, EmitterSamplingStrategiesConvergeToTheSameImage) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  RenderSettings s = small_settings();
  s.spp = 128;
  s.two_sided_lights = true;
  for (LightStrategy l : {LightStrategy::nee, LightStrategy::mis}) {
    s.lights = l;
    s.emitter_sampling = EmitterSampling::area;
    s.seed = 3;
    RenderResult area = cornell.render(s);
    s.emitter_sampling = EmitterSampling::solid_angle;
    s.seed = 4;
    RenderResult angle = cornell.render(s);
    expect_agree_within_noise(area, angle, to_string(l));
  }
}

// Both Russian roulette rules (--roulette, kernels/path_vertex.h) are unbiased, so they estimate
// the same image; the square root keeps paths alive longer, so with the same seed it traces more
// rays (which also shows the setting reaches the kernels). 16 bounces, so roulette decides most
// path lengths.
TEST(Sampling, RouletteRulesConvergeToTheSameImage) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  RenderSettings s = small_settings();
  s.spp = 128;
  s.max_bounces = 16;
  s.roulette = Roulette::throughput;
  s.seed = 5;
  RenderResult throughput = cornell.render(s);
  s.roulette = Roulette::sqrt;
  s.seed = 6;
  RenderResult square_root = cornell.render(s);
  expect_agree_within_noise(throughput, square_root);
  EXPECT_GT(square_root.stats.total_rays, throughput.stats.total_rays);
}

// Where roulette starts (--roulette-start) changes the noise, not the image: from the first
// vertex on, and never within the 16 bounces, estimate the same image, and the later start traces
// far more rays (2.4x on a 64x64 box; 1.5x shows the setting reaches the kernels).
TEST(Sampling, RouletteStartConvergesToTheSameImage) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  RenderSettings s = small_settings();
  s.spp = 128;
  s.max_bounces = 16;
  s.roulette_start = 0;
  s.seed = 7;
  RenderResult early = cornell.render(s);
  s.roulette_start = 17;
  s.seed = 8;
  RenderResult never = cornell.render(s);
  expect_agree_within_noise(early, never);
  EXPECT_GT(never.stats.total_rays, 1.5 * early.stats.total_rays);
}

// Roulette ends a path after the emission its ray finds, not before (kernels/path_vertex.h,
// roulette; as Cycles). With light found only by BSDF rays (--lights bsdf) and one bounce, every
// contribution is emission that a ray hits, so roulette from the first vertex must give the film
// bit for bit as roulette from the second, where it never plays. Played before the ray is traced
// (as pbrt-v4 and Mitsuba 3 play it) it drops and boosts some of those hits: another film.
TEST(Sampling, RouletteEndsAPathAfterTheLightItsRayFinds) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  RenderSettings s = small_settings();
  s.spp = 16;
  s.max_bounces = 0;
  s.lights = LightStrategy::bsdf;
  s.seed = 9;
  s.roulette_start = 0;
  RenderResult first = cornell.render(s);
  s.roulette_start = 1;
  RenderResult never = cornell.render(s);
  EXPECT_TRUE(test::films_bit_identical(first.film, never.film));
  EXPECT_EQ(first.stats.total_rays, never.stats.total_rays);
}

// A path whose next vertex cannot scatter (roulette will end it there, or the bounce limit) and
// whose ray misses the box around the emitters ends without tracing that ray, or, under an
// environment, has it traced for any hit only and ends unshaded if it is blocked
// (kernels/path_vertex.h, end_dark_last_rays). The ray could only have found emission or the
// sky, so the film's radiance must be the same, bit for bit, as when every such ray is traced
// for its closest hit and shaded (-DSWELL_END_DARK_RAYS=0); for every light strategy, one- and
// two-sided lights, with and without an environment, both integrators, and with the glossy,
// mirror and glass shading kernel (the boxes and the floor made of those). Without an
// environment fewer rays are traced; with one, fewer paths are shaded.
TEST(Sampling, EndingPathsBeforeADarkRayKeepsTheFilm) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  Scene scene = cornell.cornell.scene;
  for (SceneMaterial& m : scene.materials) {
    if (m.name == "tallBox") m.mirror = glm::vec3(0.8f);
    if (m.name == "shortBox") {
      m.diffuse = glm::vec3(0.0f);
      m.glass = glm::vec3(1.0f);
    }
    if (m.name == "floor") {
      m.glossy = glm::vec3(0.3f);
      m.roughness = 0.3f;
    }
  }
  Scene sky = scene;  // the box is open towards the camera
  sky.environment.kind = Environment::Kind::constant;
  sky.environment.radiance = glm::vec3(0.6f, 0.7f, 0.9f);
  RenderSettings s = small_settings();
  s.width = s.height = 32;
  s.spp = 16;
  s.roulette_start = 1;
  auto shaded = [](const RenderResult& r) {
    uint64_t n = 0;
    for (const KernelStats& k : r.stats.kernels) {
      if (k.name.rfind("shade_", 0) == 0) n += k.items;
    }
    return n;
  };
  for (const Scene* sc : {&scene, &sky}) {
    const bool environment = sc == &sky;
    Bvh bvh = build_bvh(sc->triangles);
    Renderer ends(test::default_device(), *sc, bvh, "");
    Renderer traces(test::default_device(), *sc, bvh, "-DSWELL_END_DARK_RAYS=0");
    for (LightStrategy l : {LightStrategy::mis, LightStrategy::nee, LightStrategy::bsdf}) {
      for (bool two_sided : {false, true}) {
        for (Integrator integrator : {Integrator::wavefront, Integrator::megakernel}) {
          s.lights = l;
          s.two_sided_lights = two_sided;
          s.integrator = integrator;
          RenderResult a = ends.render(s, cornell.cornell.camera);
          RenderResult b = traces.render(s, cornell.cornell.camera);
          std::string what = std::string(to_string(l)) + (two_sided ? ", two-sided" : "") + ", " +
                             to_string(integrator) + (environment ? ", environment" : "");
          EXPECT_TRUE(test::films_radiance_bit_identical(a.film, b.film)) << what;
          EXPECT_GT(a.stats.total_rays, 0u) << what;
          if (!environment) {
            EXPECT_LT(a.stats.total_rays, b.stats.total_rays) << what;
          } else if (integrator == Integrator::wavefront) {
            EXPECT_LT(shaded(a), shaded(b)) << what;
          }
        }
      }
    }
  }
}

// Direct light only, on a floor 5 cm under a one-sided triangle light facing it: the floor
// beside the light is where solid-angle sampling is used and where its density is far from area
// sampling's. Area-sampled NEE is the reference; solid-angle NEE, and MIS with each, must agree
// with it (MIS with a wrong light density at the BSDF ray's hit would not: it is biased there).
TEST(Sampling, EmitterSamplingAgreesUnderANearLight) {
  Scene scene;
  scene.materials.push_back(SceneMaterial{"floor", glm::vec3(0.5f), glm::vec3(0.0f)});
  scene.materials.push_back(SceneMaterial{"light", glm::vec3(0.0f), glm::vec3(10.0f)});
  glm::vec3 a(-1, 0, -1), b(1, 0, -1), c(1, 0, 1), d(-1, 0, 1);
  scene.triangles.push_back(Triangle{{a, d, c}, 0});
  scene.triangles.push_back(Triangle{{a, c, b}, 0});
  // Wound so that its normal points down, at the floor.
  scene.triangles.push_back(Triangle{
      {glm::vec3(-0.3f, 0.05f, -0.2f), glm::vec3(0.3f, 0.05f, -0.2f), glm::vec3(0.0f, 0.05f, 0.4f)},
      1});
  Camera camera;
  camera.position = glm::vec3(0.0f, 2.0f, 0.0f);
  camera.look_at = glm::vec3(0.0f);
  camera.up = glm::vec3(0.0f, 0.0f, -1.0f);
  camera.fov_degrees = 30.0f;
  RenderSettings s;
  s.width = s.height = 48;
  s.spp = 256;
  s.max_bounces = 0;
  auto render = [&](LightStrategy l, EmitterSampling e, uint32_t seed) {
    s.lights = l;
    s.emitter_sampling = e;
    s.seed = seed;
    return test::render(test::default_device(), scene, s, camera).film.mean_rgb();
  };
  std::vector<float> reference = render(LightStrategy::nee, EmitterSampling::area, 1);
  struct Case {
    LightStrategy lights;
    EmitterSampling sampling;
  };
  for (Case c : {Case{LightStrategy::nee, EmitterSampling::solid_angle},
                 Case{LightStrategy::mis, EmitterSampling::solid_angle},
                 Case{LightStrategy::mis, EmitterSampling::area}}) {
    std::vector<float> image = render(c.lights, c.sampling, 2);
    test::NoiseAgreement n = test::compare_within_noise(reference, image, 48, 48, 8);
    EXPECT_LT(n.whole_image_z, kNoiseZ) << to_string(c.lights) << " " << to_string(c.sampling);
    EXPECT_LT(n.worst_block_z, kNoiseZ) << to_string(c.lights) << " " << to_string(c.sampling);
  }
}

// Cycles' bounce counting: with max_bounces = 0 only direct light reaches the camera, so a
// surface that sees no light directly (the box's back faces) is black except for emission.
TEST(Bounces, ZeroBouncesIsDirectLightingOnly) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  CornellRender cornell;
  RenderSettings s = small_settings();
  s.max_bounces = 0;
  RenderResult direct = cornell.render(s);
  s.max_bounces = 8;
  RenderResult full = cornell.render(s);
  glm::dvec3 d = test::mean_rgb(direct.film.mean_rgb()), f = test::mean_rgb(full.film.mean_rgb());
  for (int c = 0; c < 3; ++c) EXPECT_LT(d[c], f[c]);
  // Each path traces at most the camera ray, one bounce ray and one shadow ray.
  EXPECT_LE(direct.stats.total_rays, 3u * 64u * 64u * 32u);
  // With BSDF sampling alone, direct light still arrives through the one bounce ray.
  s.max_bounces = 0;
  s.lights = LightStrategy::bsdf;
  s.seed = 5;
  RenderResult bsdf = cornell.render(s);
  test::NoiseAgreement n =
      test::compare_within_noise(direct.film.mean_rgb(), bsdf.film.mean_rgb(), 64, 64, 8);
  EXPECT_LT(n.whole_image_z, kNoiseZ);
}

// CornellBox-Original repeats two side faces of its boxes exactly (coplanar twins). With the
// watertight test and the ray offsets, a path leaving one twin never hits the other, so the scene
// renders as the same scene without the duplicates (the reference's -nodup.obj): no stripes.
TEST(Robustness, DuplicatedCoplanarFacesRenderLikeSingleFaces) {
  SWELL_REQUIRE_SHARED("scenes/cornell-box/CornellBox-Original.obj");
  SWELL_REQUIRE_SHARED("reference/cbox-original/CornellBox-Original-nodup.obj");
  Scene dup = test::load_shared_obj("cornell-box/CornellBox-Original.obj");
  Scene nodup;
  Warnings w;
  load_obj(test::shared_dir() / "reference/cbox-original/CornellBox-Original-nodup.obj",
           glm::mat4(1.0f), nodup, w);
  ASSERT_EQ(dup.triangles.size(), nodup.triangles.size() + 4);
  Camera c;
  c.position = glm::vec3(0, 1, 3.9f);
  c.look_at = glm::vec3(0, 1, 0);
  c.fov_degrees = 40;
  RenderSettings s;
  s.width = s.height = 64;
  s.spp = 64;
  RenderResult a = test::render(test::default_device(), dup, s, c);
  s.seed = 8;
  RenderResult b = test::render(test::default_device(), nodup, s, c);
  expect_agree_within_noise(a, b);
}

// The metallic-roughness material renders, in both integrators: the generated box with a rough gold
// sphere, rough white dielectric walls and a red wall that transmits half its base (thin-walled),
// under the ceiling light. No sample is NaN or infinite; the megakernel's film is the wavefront's
// bit for bit (the same device code on the same numbers); and BSDF sampling alone agrees with MIS
// within noise, so the pdf light sampling weighs against is the density of the BSDF's own draws.
TEST(MetallicRoughness, RendersAlikeInBothIntegrators) {
  test::GeneratedScene g = test::displaced_sphere_in_box(4000);
  for (SceneMaterial& m : g.scene.materials) {
    if (m.name == "light") continue;
    m.metallic_roughness = true;
    m.metallic = 0.0f;
    m.roughness = 0.6f;
    if (m.name == "sphere") {
      m.diffuse = glm::vec3(1.0f, 0.78f, 0.34f);
      m.metallic = 1.0f;
      m.roughness = 0.35f;
    }
    if (m.name == "red") m.transmission = 0.5f;
  }
  RenderSettings s = small_settings();
  s.spp = 64;
  RenderResult a = test::render(test::default_device(), g.scene, s, g.camera);
  EXPECT_EQ(a.stats.nonfinite_samples, 0u);
  EXPECT_GT(a.stats.kernel("shade_metallic_roughness").items, 0u);
  double sum = 0.0;
  for (float v : a.film.mean_rgb()) sum += v;
  EXPECT_GT(sum, 0.0);
  s.integrator = Integrator::megakernel;
  RenderResult mega = test::render(test::default_device(), g.scene, s, g.camera);
  EXPECT_TRUE(test::films_bit_identical(a.film, mega.film));
  EXPECT_EQ(a.stats.total_rays, mega.stats.total_rays);
  s.integrator = Integrator::wavefront;
  s.lights = LightStrategy::bsdf;
  s.spp = 256;
  s.seed = 5;
  RenderResult bsdf = test::render(test::default_device(), g.scene, s, g.camera);
  s.lights = LightStrategy::mis;
  s.seed = 6;
  RenderResult mis = test::render(test::default_device(), g.scene, s, g.camera);
  expect_agree_within_noise(bsdf, mis);
}

// The metallic-roughness texture (Material::mr_texture_*, which a glTF loader fills): its B
// multiplies the metallic factor and its G the roughness. A sphere of factors metallic 1 and
// roughness 0.8 under a texture of B 0 and G 0.5 renders as factors 0 and 0.4 without one (within
// noise), and not as its factors alone.
TEST(MetallicRoughness, TextureScalesMetallicAndRoughness) {
  auto scene_with = [](float metallic, float roughness, bool textured) {
    test::GeneratedScene g = test::displaced_sphere_in_box(4000);
    Scene& s = g.scene;
    for (size_t i = 0; i < s.materials.size(); ++i) {
      SceneMaterial& m = s.materials[i];
      if (m.name != "sphere") continue;
      m.metallic_roughness = true;
      m.diffuse = glm::vec3(0.9f, 0.6f, 0.3f);
      m.metallic = metallic;
      m.roughness = roughness;
      if (!textured) continue;
      TextureImage t;
      t.width = t.height = 2;
      for (int texel = 0; texel < 4; ++texel) t.rgb.insert(t.rgb.end(), {0.25f, 0.5f, 0.0f});
      s.textures.push_back(t);
      m.metallic_roughness_texture.image = static_cast<int>(s.textures.size() - 1);
      for (Triangle& tri : s.triangles) {
        if (tri.material != static_cast<int>(i)) continue;
        tri.has_uvs = true;
        for (int v = 0; v < 3; ++v) tri.uv[v] = glm::vec2(tri.v[v].x, tri.v[v].y);
      }
    }
    return g;
  };
  RenderSettings s = small_settings();
  s.spp = 128;
  test::GeneratedScene textured = scene_with(1.0f, 0.8f, true);
  RenderResult a = test::render(test::default_device(), textured.scene, s, textured.camera);
  EXPECT_EQ(a.stats.nonfinite_samples, 0u);
  s.seed = 4;
  test::GeneratedScene factors = scene_with(0.0f, 0.4f, false);
  RenderResult b = test::render(test::default_device(), factors.scene, s, factors.camera);
  expect_agree_within_noise(a, b);
  test::GeneratedScene untextured = scene_with(1.0f, 0.8f, false);
  RenderResult c = test::render(test::default_device(), untextured.scene, s, untextured.camera);
  test::NoiseAgreement n =
      test::compare_within_noise(a.film.mean_rgb(), c.film.mean_rgb(), 64, 64, 8);
  EXPECT_GT(n.worst_block_z, 10.0);
}

// KHR_materials_volume in whole renders. A slab [-2, 2]^2 x [-d/2, d/2] of a volume material
// (white base, metallic 0, roughness 0, transmission 1, outward-wound), seen along -z through a
// 1 degree field of view inside a constant environment of radiance 1.
Scene volume_slab(float ior, glm::vec3 colour, float distance, float d) {
  Scene scene;
  SceneMaterial m{"slab", glm::vec3(1.0f)};
  m.metallic_roughness = true;
  m.metallic = 0.0f;
  m.roughness = 0.0f;
  m.ior = ior;
  m.transmission = 1.0f;
  m.thickness = d;
  m.attenuation_color = colour;
  m.attenuation_distance = distance;
  scene.materials.push_back(m);
  append_inward_box(scene, 0);
  for (Triangle& t : scene.triangles) {
    for (glm::vec3& v : t.v) v *= glm::vec3(2.0f, 2.0f, 0.5f * d);
    std::swap(t.v[1], t.v[2]);  // outward
  }
  scene.environment.kind = Environment::Kind::constant;
  scene.environment.radiance = glm::vec3(1.0f);
  return scene;
}

std::vector<double> slab_channel_means(const Scene& scene, Integrator integrator, Film* film) {
  RenderSettings s;
  s.width = s.height = 8;
  s.spp = 4096;
  s.max_bounces = 64;
  s.integrator = integrator;
  Camera c;
  c.position = glm::vec3(0.0f, 0.0f, 5.0f);
  c.look_at = glm::vec3(0.0f);
  c.fov_degrees = 1.0f;
  RenderResult r = test::render(test::default_device(), scene, s, c);
  EXPECT_EQ(r.stats.nonfinite_samples, 0u);
  std::vector<float> rgb = r.film.mean_rgb();
  std::vector<double> mean(3, 0.0);
  for (size_t i = 0; i < rgb.size(); ++i) mean[i % 3] += rgb[i] / (rgb.size() / 3);
  if (film) *film = r.film;
  return mean;
}

// Beer-Lambert, analytically. Index-matched (ior 1: no refraction, f0 0, so nothing reflects at
// normal incidence): the slab transmits exactly exp(-sigma d) with sigma = -ln(colour) / distance.
// At ior 1.5 the two interfaces reflect F = f0 = 0.04 each at normal incidence (Schlick), and with
// a = exp(-sigma d) the slab's reflection and transmission, summed over the light's internal
// round trips, see the environment: F + (1 - F)^2 F a^2 / (1 - F^2 a^2) + (1 - F)^2 a /
// (1 - F^2 a^2). Within 0.5% (the estimate's noise is below 0.1% here). The megakernel gives the
// same film bit for bit.
TEST(MetallicRoughness, VolumeAttenuatesByBeerLambert) {
  const glm::vec3 colour(0.5f, 0.7f, 0.9f);
  const float distance = 0.5f, d = 0.6f;
  for (float ior : {1.0f, 1.5f}) {
    Scene scene = volume_slab(ior, colour, distance, d);
    Film wavefront, megakernel;
    std::vector<double> mean = slab_channel_means(scene, Integrator::wavefront, &wavefront);
    slab_channel_means(scene, Integrator::megakernel, &megakernel);
    EXPECT_TRUE(test::films_bit_identical(wavefront, megakernel)) << "ior " << ior;
    for (int c = 0; c < 3; ++c) {
      const double a = std::exp(std::log(double(colour[c])) / distance * d);
      const double f = ior == 1.0f ? 0.0 : 0.04;
      const double expected =
          f + ((1 - f) * (1 - f) * f * a * a + (1 - f) * (1 - f) * a) / (1 - f * f * a * a);
      EXPECT_NEAR(mean[c], expected, 5e-3 * expected) << "ior " << ior << ", channel " << c;
    }
  }
  // Without an attenuation distance nothing is absorbed.
  std::vector<double> clear =
      slab_channel_means(volume_slab(1.0f, colour, 0.0f, d), Integrator::wavefront, nullptr);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(clear[c], 1.0, 5e-3) << "channel " << c;
}

// A rough, absorbing volume sphere (the generated box's sphere, closed) in the metallic-roughness
// box: no NaN, the megakernel's film is the wavefront's bit for bit, and BSDF sampling alone
// agrees with MIS within noise (the refraction's pdf is its sampling density).
TEST(MetallicRoughness, VolumeRendersAlikeInBothIntegrators) {
  test::GeneratedScene g = test::displaced_sphere_in_box(4000);
  for (SceneMaterial& m : g.scene.materials) {
    if (m.name == "light") continue;
    m.metallic_roughness = true;
    m.metallic = 0.0f;
    m.roughness = 0.6f;
    if (m.name == "sphere") {
      m.diffuse = glm::vec3(0.95f, 0.9f, 0.8f);
      m.roughness = 0.25f;
      m.transmission = 1.0f;
      m.thickness = 1.0f;
      m.attenuation_color = glm::vec3(0.4f, 0.6f, 0.9f);
      m.attenuation_distance = 0.3f;
    }
  }
  RenderSettings s = small_settings();
  s.spp = 64;
  RenderResult a = test::render(test::default_device(), g.scene, s, g.camera);
  EXPECT_EQ(a.stats.nonfinite_samples, 0u);
  s.integrator = Integrator::megakernel;
  RenderResult mega = test::render(test::default_device(), g.scene, s, g.camera);
  EXPECT_TRUE(test::films_bit_identical(a.film, mega.film));
  EXPECT_EQ(a.stats.total_rays, mega.stats.total_rays);
  s.integrator = Integrator::wavefront;
  s.lights = LightStrategy::bsdf;
  s.spp = 256;
  s.seed = 5;
  RenderResult bsdf = test::render(test::default_device(), g.scene, s, g.camera);
  s.lights = LightStrategy::mis;
  s.seed = 6;
  RenderResult mis = test::render(test::default_device(), g.scene, s, g.camera);
  expect_agree_within_noise(bsdf, mis);
}

}  // namespace
}  // namespace swell
