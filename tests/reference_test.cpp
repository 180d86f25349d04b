// Agreement with an independent renderer: Blender Cycles' render of CornellBox-Original
// (../shared/reference/cbox-original, settings in its README and spec.json).
#include <gtest/gtest.h>

#include "image/compare.h"
#include "image/image_io.h"
#include "scene/obj_loader.h"
#include "scene/scene_file.h"
#include "support/test_support.h"

namespace swell {
namespace {

const char* kReferenceDir = "reference/cbox-original";

Camera reference_camera() {  // spec.json: pinhole at (0, 1, 3.9) looking at (0, 1, 0), fov 40
  Camera c;
  c.position = glm::vec3(0.0f, 1.0f, 3.9f);
  c.look_at = glm::vec3(0.0f, 1.0f, 0.0f);
  c.fov_degrees = 40.0f;
  return c;
}

// The reference's settings at half its resolution: 128 x 128 against the 256 x 256 Cycles image
// averaged over 2 x 2 pixels. A one-pixel box filter at 256 x 256 averaged that way *is* a
// one-pixel box filter at 128 x 128, so the comparison is exact, at a quarter of the cost.
ImageComparison render_and_compare(int spp, bool two_sided,
                                   Sampler sampler = Sampler::independent) {
  Scene scene;
  Warnings w;
  load_obj(test::shared_dir() / kReferenceDir / "CornellBox-Original-nodup.obj", glm::mat4(1.0f),
           scene, w);
  RenderSettings s;
  s.width = s.height = 128;
  s.spp = spp;
  s.max_bounces = 64;             // as the reference
  s.lights = LightStrategy::mis;  // Cycles: next-event estimation with MIS
  s.two_sided_lights = two_sided;
  s.sampler = sampler;
  RenderResult r = test::render(test::default_device(), scene, s, reference_camera());
  Image ours{128, 128, 3, r.film.mean_rgb()};
  Image reference = downsample(read_image(test::shared_dir() / kReferenceDir / "reference.exr"), 2);
  return compare_images(ours, reference, 16);
}

// Cycles' mesh lights emit from both faces. swell's default is one face (pbrt's and Mitsuba's
// convention), so the comparison uses --two-sided-lights; the next test shows why it matters.
//
// Thresholds (issue 3): whole-image relative mean error within 1% per channel, and the 95th
// percentile of 16x16 block-mean relative errors within 3%. At 2048 spp the measured values were
// about 0.1% and 1.5%; the reference's own block noise is about 0.3%.
TEST(Reference, CyclesCornellBoxAgrees) {
  SWELL_REQUIRE_SHARED(std::string(kReferenceDir) + "/reference.exr");
  ImageComparison c = render_and_compare(2048, true);
  for (size_t k = 0; k < c.channels.size(); ++k) {
    EXPECT_LT(std::fabs(c.rel_mean_error[k]), 0.01) << c.channels[k];
  }
  EXPECT_LT(c.block_rel_error_p95, 0.03);
  std::printf("%s", format_comparison(c).c_str());
}

// The quasi-Monte Carlo samplers agree with Cycles as well, at the same limits and half the
// samples (1024 spp; their error is below independent sampling's at 2048).
TEST(Reference, CyclesCornellBoxAgreesWithEverySampler) {
  SWELL_REQUIRE_SHARED(std::string(kReferenceDir) + "/reference.exr");
  for (Sampler sampler : {Sampler::sobol, Sampler::zsobol}) {
    ImageComparison c = render_and_compare(1024, true, sampler);
    for (size_t k = 0; k < c.channels.size(); ++k) {
      EXPECT_LT(std::fabs(c.rel_mean_error[k]), 0.01) << to_string(sampler) << " " << c.channels[k];
    }
    EXPECT_LT(c.block_rel_error_p95, 0.03) << to_string(sampler);
    std::printf("%s:\n%s", to_string(sampler), format_comparison(c).c_str());
  }
}

// The comparison can fail: with one-sided emission the light's back face no longer lights the
// 1 cm gap between it and the ceiling, and the whole image is about 12% darker than Cycles'.
TEST(Reference, OneSidedLightsAreDarkerThanCycles) {
  SWELL_REQUIRE_SHARED(std::string(kReferenceDir) + "/reference.exr");
  ImageComparison c = render_and_compare(128, false);
  for (size_t k = 0; k < c.channels.size(); ++k) EXPECT_LT(c.rel_mean_error[k], -0.08);
}

// The material references (issue 12): Cycles 3.4 renders of scene.json files in swell's format,
// made with exactly swell's lobe model (../shared/reference/<name>/README.md).
struct MaterialReference {
  Scene scene;
  RenderSettings settings;
  Camera camera;
};

MaterialReference load_reference(const std::string& name) {
  std::filesystem::path file = test::shared_dir() / "reference" / name / "scene.json";
  SceneFile sf = read_scene_file(file);
  Warnings w;
  MaterialReference r{load_scene(sf, w), RenderSettings{}, *sf.camera};
  overrides_from(sf.settings).apply_to(r.settings);
  return r;
}

ImageComparison render_reference(const std::string& name, int spp,
                                 Sampler sampler = Sampler::independent) {
  MaterialReference r = load_reference(name);
  r.settings.spp = spp;
  r.settings.sampler = sampler;
  RenderResult out = test::render(test::default_device(), r.scene, r.settings, r.camera);
  Image ours{r.settings.width, r.settings.height, 3, out.film.mean_rgb()};
  ImageComparison c = compare_images(
      ours, read_image(test::shared_dir() / "reference" / name / "reference.exr"), 16);
  std::printf("%s at %d spp:\n%s", name.c_str(), spp, format_comparison(c).c_str());
  return c;
}

// Renders a reference at the spp its README names and checks its limits: per-channel mean error
// within 1%, and the 95th percentile of 16x16 block-mean relative error.
void expect_reference_agrees(const std::string& name, double block_p95_limit, int spp = 512,
                             Sampler sampler = Sampler::independent) {
  ImageComparison c = render_reference(name, spp, sampler);
  for (size_t k = 0; k < c.channels.size(); ++k) {
    EXPECT_LT(std::fabs(c.rel_mean_error[k]), 0.01) << c.channels[k];
  }
  EXPECT_LT(c.block_rel_error_p95, block_p95_limit);
}

// McGuire's Glossy box through the MTL mapping (GGX from Ks and Ns beside Kd). Block limit 4%
// (its README; Cycles itself gives 2.4% with another seed).
TEST(Reference, CyclesGlossyBoxAgrees) {
  SWELL_REQUIRE_SHARED("reference/cbox-glossy/reference.exr");
  expect_reference_agrees("cbox-glossy", 0.04);
}

// The glossy lobes (GGX visible normals, lobe choice) and the glass (Fresnel choice) with the
// quasi-Monte Carlo samplers: the Glossy box with sobol and the Sphere box with zsobol, same
// limits.
TEST(Reference, CyclesMaterialBoxesAgreeWithTheQmcSamplers) {
  SWELL_REQUIRE_SHARED("reference/cbox-glossy/reference.exr");
  SWELL_REQUIRE_SHARED("reference/cbox-sphere/reference.exr");
  expect_reference_agrees("cbox-glossy", 0.04, 512, Sampler::sobol);
  expect_reference_agrees("cbox-sphere", 0.06, 512, Sampler::zsobol);
}

// The Sphere box: a mirror sphere from the MTL (illum 5) and clear glass, ior 1.5, from the
// scene file's materials table. Block limit 6% (its README: the caustic and the light seen
// through the spheres converge slowly).
TEST(Reference, CyclesMirrorAndGlassBoxAgrees) {
  SWELL_REQUIRE_SHARED("reference/cbox-sphere/reference.exr");
  expect_reference_agrees("cbox-sphere", 0.06);
}

// The studio lit only by the sunset sky: a textured ground (8-bit sRGB checker, decoded then
// filtered), a gold GGX sphere, clear glass and the bunny in a JSON material. Limits from its
// README at 256 spp: 1% mean per channel, 1.5% block p95 (Cycles itself, another seed: 0.42%).
// Measured: mean errors within 0.01%, block p95 0.55%.
TEST(Reference, CyclesStudioUnderSunsetSkyAgrees) {
  SWELL_REQUIRE_SHARED("reference/studio-sunset/reference.exr");
  expect_reference_agrees("studio-sunset", 0.015, 256);
}

// The per-material wavefront (intersect_sorted, then one shading kernel per kind, escaped paths to
// shade_escaped, the tail in finish_paths) and the megakernel (one path per work-item,
// dispatching on the same kind) give the same film, bit for bit, on the material references and
// the studio, for each light strategy.
TEST(Integrators, MegakernelMatchesWavefrontOnMaterialScenes) {
  SWELL_REQUIRE_SHARED("reference/cbox-sphere/scene.json");
  SWELL_REQUIRE_SHARED("reference/studio-sunset/scene.json");
  for (const char* name : {"cbox-glossy", "cbox-sphere", "studio-sunset"}) {
    MaterialReference r = load_reference(name);
    r.settings.width = r.settings.height = 64;
    r.settings.spp = 8;
    for (LightStrategy l : {LightStrategy::bsdf, LightStrategy::nee, LightStrategy::mis}) {
      r.settings.lights = l;
      r.settings.integrator = Integrator::wavefront;
      RenderResult a = test::render(test::default_device(), r.scene, r.settings, r.camera);
      r.settings.integrator = Integrator::megakernel;
      RenderResult b = test::render(test::default_device(), r.scene, r.settings, r.camera);
      EXPECT_TRUE(test::films_bit_identical(a.film, b.film)) << name << " " << to_string(l);
      EXPECT_GT(a.film.total_rays(), 0.0);
    }
  }
}

// Path regeneration (RenderSettings::samples_per_slot): new camera paths take the places of the
// ended ones in the packed path state, so one queue mixes paths at different bounces. Each path
// still draws its numbers by its own bounce and adds to its own sample's entry, so the film is the
// same bit for bit as without it, on the material references and the studio (whose escaped
// paths end in shade_escaped). 1000 paths in flight: batches of 3000 and 16000 samples that do
// not divide the 4096 pixels, many refills each.
TEST(Integrators, PathRegenerationGivesTheSameFilm) {
  SWELL_REQUIRE_SHARED("reference/cbox-sphere/scene.json");
  SWELL_REQUIRE_SHARED("reference/studio-sunset/scene.json");
  for (const char* name : {"cbox-glossy", "cbox-sphere", "studio-sunset"}) {
    MaterialReference r = load_reference(name);
    r.settings.width = r.settings.height = 64;
    r.settings.spp = 8;
    r.settings.paths = 1000;
    r.settings.samples_per_slot = 1;  // no regeneration: batches of 1000 samples
    RenderResult plain = test::render(test::default_device(), r.scene, r.settings, r.camera);
    for (int k : {3, 16}) {
      r.settings.samples_per_slot = k;
      RenderResult regenerated =
          test::render(test::default_device(), r.scene, r.settings, r.camera);
      EXPECT_TRUE(test::films_bit_identical(plain.film, regenerated.film)) << name << " " << k;
      EXPECT_EQ(plain.stats.total_rays, regenerated.stats.total_rays) << name << " " << k;
      // It did regenerate: more raygen launches than batches, and fewer rays left to the tail.
      const KernelStats* raygen = nullptr;
      for (const KernelStats& ks : regenerated.stats.kernels) {
        if (ks.name == "raygen") raygen = &ks;
      }
      ASSERT_NE(raygen, nullptr);
      const uint64_t batches = (64u * 64u * 8u + 1000u * k - 1) / (1000u * k);
      EXPECT_GT(raygen->launches, 2 * batches) << name << " " << k;
      EXPECT_LT(regenerated.stats.finish_rays, plain.stats.finish_rays) << name << " " << k;
    }
  }
}

// The glossy and glass lobes are written for a lane width too (kernels/bsdf.h): at widths 1, 4, 8
// and 16 of the shade kernels, and with what a GPU runs (width 1, local-atomic queue appends),
// the material references give the same film bit for bit, for every sampling method.
TEST(Integrators, EveryShadeLaneWidthGivesTheSameFilmOnMaterialScenes) {
  SWELL_REQUIRE_SHARED("reference/cbox-sphere/scene.json");
  SWELL_REQUIRE_SHARED("reference/studio-sunset/scene.json");
  const std::vector<std::string> variants = {"-DSWELL_SHADE_LANES=1", "-DSWELL_SHADE_LANES=4",
                                             "-DSWELL_SHADE_LANES=8", "-DSWELL_SHADE_LANES=16",
                                             "-DSWELL_SHADE_LANES=1 -DSWELL_GROUP_APPEND_SERIAL=0"};
  for (const char* name : {"cbox-glossy", "cbox-sphere", "studio-sunset"}) {
    MaterialReference r = load_reference(name);
    r.settings.width = r.settings.height = 32;
    r.settings.spp = 8;
    Bvh bvh = build_bvh(r.scene.triangles);
    std::vector<std::unique_ptr<Renderer>> renderers;
    for (const std::string& options : variants) {
      renderers.push_back(
          std::make_unique<Renderer>(test::default_device(), r.scene, bvh, options));
    }
    for (Sampling m : {Sampling::bsdf, Sampling::cosine, Sampling::uniform}) {
      r.settings.sampling = m;
      RenderResult first = renderers[0]->render(r.settings, r.camera);
      for (size_t v = 1; v < variants.size(); ++v) {
        RenderResult other = renderers[v]->render(r.settings, r.camera);
        EXPECT_TRUE(test::films_bit_identical(first.film, other.film))
            << name << ", " << variants[v] << ", " << to_string(m);
      }
    }
  }
}

}  // namespace
}  // namespace swell
