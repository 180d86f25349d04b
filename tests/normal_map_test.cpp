// Normal and bump maps (kernels/path_vertex.h, shading_normal_from_textures) and vertex tangents
// (host/render/tangents.h): renders of a floor under a directional light against their analytic
// direct light, a flat map bit for bit against none, no light from below the geometric surface,
// the integrators agreeing bit for bit, and the generated tangents against a file's TANGENT.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "render/renderer.h"
#include "render/tangents.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"

namespace swell {
namespace {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kRho = 0.5f;
constexpr int kSize = 48;

// A constant w x 1 image of texel `rgb`, or a ramp: `ramp` true makes R = G = B = (i + 0.5) / w
// in column i (a height rising linearly with s, one unit across the image).
int add_image(Scene& scene, glm::vec3 rgb, int w = 4, bool ramp = false) {
  TextureImage t;
  t.width = w;
  t.height = 1;
  for (int i = 0; i < w; ++i) {
    const glm::vec3 c = ramp ? glm::vec3((i + 0.5f) / static_cast<float>(w)) : rgb;
    t.rgb.insert(t.rgb.end(), {c.x, c.y, c.z});
  }
  scene.textures.push_back(t);
  return static_cast<int>(scene.textures.size() - 1);
}

SceneMaterial diffuse() {
  return SceneMaterial{"floor", glm::vec3(kRho), glm::vec3(0.0f)};
}

SceneMaterial metallic_roughness() {
  SceneMaterial m = diffuse();
  m.metallic_roughness = true;
  m.metallic = 0.0f;
  m.roughness = 0.5f;
  return m;
}

void add_sun(Scene& scene, glm::vec3 direction) {
  test::add_sun(scene, direction, glm::vec3(1.0f, 2.0f, 3.0f));
}

RenderSettings settings(int spp, int bounces) {
  RenderSettings s;
  s.width = s.height = kSize;
  s.spp = spp;
  s.max_bounces = bounces;
  return s;
}

RenderResult render(const Scene& scene, const RenderSettings& s) {
  return test::render(test::default_device(), scene, s, test::top_camera());
}

// The sun of floor tests: from the upper left, wi = (-0.6, 0.8, 0).
const glm::vec3 kSunDirection(0.6f, -0.8f, 0.0f);

// A normal map of (0.5, 0.5, 1) (x = y = 0: no tilt) gives the film of no normal map, bit for
// bit, for the diffuse and the metallic-roughness material, with bounces and an environment.
TEST(NormalMaps, FlatNormalMapIsBitIdenticalToNone) {
  for (const SceneMaterial& m : {diffuse(), metallic_roughness()}) {
    Scene plain = test::floor_scene(m);
    add_sun(plain, kSunDirection);
    plain.environment.kind = Environment::Kind::constant;
    plain.environment.radiance = glm::vec3(0.2f);
    Scene mapped = plain;
    mapped.materials[0].normal_texture.image = add_image(mapped, glm::vec3(0.5f, 0.5f, 1.0f));
    mapped.materials[0].normal_scale = 0.7f;
    const RenderSettings s = settings(8, 3);
    EXPECT_TRUE(test::films_bit_identical(render(plain, s).film, render(mapped, s).film))
        << m.metallic_roughness;
  }
}

// A constant height map (no gradient) likewise.
TEST(NormalMaps, ConstantBumpMapIsBitIdenticalToNone) {
  for (const SceneMaterial& m : {diffuse(), metallic_roughness()}) {
    Scene plain = test::floor_scene(m);
    add_sun(plain, kSunDirection);
    Scene bumped = plain;
    bumped.materials[0].bump_texture.image = add_image(bumped, glm::vec3(0.5f));
    bumped.materials[0].bump_scale = 3.0f;
    const RenderSettings s = settings(4, 2);
    EXPECT_TRUE(test::films_bit_identical(render(plain, s).film, render(bumped, s).film))
        << m.metallic_roughness;
  }
}

// Every pixel of a direct-light render whose floor point has |x| < x_limit (all: 2) is
// E rho / pi cos(n, wi) for the unit normal n, within float rounding. Returns how many it checked.
int expect_lit_by(const std::vector<float>& image, const RenderSettings& s, glm::vec3 n,
                  float relative) {
  const glm::vec3 wi = -glm::normalize(kSunDirection);
  const glm::vec3 expected =
      glm::vec3(1.0f, 2.0f, 3.0f) * std::max(0.0f, glm::dot(n, wi)) * kRho / kPi;
  int checked = 0;
  for (int i = 0; i < s.width * s.height; ++i) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(image[static_cast<size_t>(i) * 3 + c], expected[c], relative * expected[c])
          << "pixel " << i;
    }
    ++checked;
  }
  return checked;
}

// A constant normal map tilting the normal by 30 degrees towards -x (towards the sun) gives
// E rho / pi cos(tilted normal, wi) everywhere: texel (0.25, 0.5, (1 + cos 30) / 2) is
// (-sin 30, 0, cos 30) in the tangent frame (T = +x, B = -z, N = +y). With normal_scale 0.5 the
// tangent-plane part halves: normalize(-0.25, 0, cos 30). Float rounding of the texel's decoding
// and the normalisation: 1e-5.
TEST(NormalMaps, TiltedNormalMapGivesTheCosineOfTheTiltedNormal) {
  const float c30 = std::sqrt(3.0f) / 2.0f;
  for (float scale : {1.0f, 0.5f}) {
    Scene scene = test::floor_scene(diffuse());
    add_sun(scene, kSunDirection);
    scene.materials[0].normal_texture.image =
        add_image(scene, glm::vec3(0.25f, 0.5f, (1.0f + c30) / 2.0f));
    scene.materials[0].normal_scale = scale;
    const RenderSettings s = settings(4, 0);
    const glm::vec3 n = glm::normalize(glm::vec3(-0.5f * scale, c30, 0.0f));
    EXPECT_GT(expect_lit_by(render(scene, s).film.mean_rgb(), s, n, 1e-5f), 0) << scale;
  }
}

// A height map rising linearly along u (h = bump_scale * s, s = u across the image) on a floor
// with |dp/du| = 4: the surface's slope is bump_scale / 4, so the normal tilts by atan(slope)
// away from +x: n = normalize(-slope, 1, 0). Bilinear filtering of a ramp is the ramp, so the
// central differences are exact away from the image's edge, where repeat wraps the ramp round:
// only the pixels whose floor point is more than 3 texels (0.75) from the edge are checked.
TEST(NormalMaps, LinearHeightRampTiltsTheNormalByAtanOfTheSlope) {
  const float bump_scale = 2.0f, slope = bump_scale / 4.0f;
  Scene scene = test::floor_scene(diffuse());
  add_sun(scene, kSunDirection);
  scene.materials[0].bump_texture.image = add_image(scene, glm::vec3(0.0f), 16, true);
  scene.materials[0].bump_scale = bump_scale;
  const RenderSettings s = settings(1, 0);
  const std::vector<float> image = render(scene, s).film.mean_rgb();
  const glm::vec3 n = glm::normalize(glm::vec3(-slope, 1.0f, 0.0f));
  std::printf("ramp: the normal tilts by %.4f degrees\n",
              static_cast<double>(std::acos(n.y) * 180.0f / kPi));
  const glm::vec3 wi = -glm::normalize(kSunDirection);
  const glm::vec3 expected = glm::vec3(1.0f, 2.0f, 3.0f) * glm::dot(n, wi) * kRho / kPi;
  // The camera at height 3 with a 60 degree field of view: pixel column x spans floor
  // x in [(2 x / 48 - 1), (2 (x + 1) / 48 - 1)] * 3 tan 30; the columns within |x| < 1.25 count.
  int checked = 0;
  const float half = 3.0f * std::tan(30.0f * kPi / 180.0f);
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const float fx0 = (2.0f * x / kSize - 1.0f) * half,
                  fx1 = (2.0f * (x + 1) / kSize - 1.0f) * half;
      if (fx0 < -1.25f || fx1 > 1.25f) continue;
      for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(image[(static_cast<size_t>(y) * kSize + x) * 3 + c], expected[c],
                    1e-4f * expected[c])
            << x << " " << y;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
}

// A normal map that tilts the normal 84 degrees towards +x (nearly onto the horizon) with the sun
// below the floor on that side: the shading normal faces the sun (cos 0.85), the geometric normal
// does not, so no light reaches the camera, for either material kind and either integrator.
TEST(NormalMaps, NoLightFromBelowTheGeometricSurface) {
  for (const SceneMaterial& m : {diffuse(), metallic_roughness()}) {
    for (Integrator integrator : {Integrator::wavefront, Integrator::megakernel}) {
      Scene scene = test::floor_scene(m);
      add_sun(scene, glm::vec3(-0.9f, 0.436f, 0.0f));
      const glm::vec3 n = glm::normalize(glm::vec3(0.995f, 0.1f, 0.0f));
      scene.materials[0].normal_texture.image =
          add_image(scene, glm::vec3((n.x + 1.0f) / 2.0f, 0.5f, (n.y + 1.0f) / 2.0f));
      RenderSettings s = settings(4, 2);
      s.integrator = integrator;
      const std::vector<float> image = render(scene, s).film.mean_rgb();
      EXPECT_EQ(*std::max_element(image.begin(), image.end()), 0.0f) << m.metallic_roughness;
    }
  }
}

// The megakernel and the wavefront give the same film bit for bit with a normal-mapped diffuse
// floor and a bump-mapped metallic-roughness quad over it, lit by the sun and a sky.
TEST(NormalMaps, MegakernelAndWavefrontAgreeBitForBit) {
  Scene scene = test::floor_scene(diffuse());
  scene.materials[0].normal_texture.image = add_image(scene, glm::vec3(0.3f, 0.6f, 0.9f));
  SceneMaterial mr = metallic_roughness();
  mr.bump_texture.image = add_image(scene, glm::vec3(0.0f), 16, true);
  mr.bump_scale = 0.5f;
  scene.materials.push_back(mr);
  const glm::vec3 a(-0.5f, 0.3f, -0.5f), b(0.5f, 0.3f, -0.5f), c(0.5f, 0.3f, 0.5f),
      d(-0.5f, 0.3f, 0.5f);
  for (const auto& tri : {std::array<glm::vec3, 3>{a, d, c}, std::array<glm::vec3, 3>{a, c, b}}) {
    Triangle t{{tri[0], tri[1], tri[2]}, 1};
    t.has_uvs = true;
    for (int k = 0; k < 3; ++k) t.uv[k] = glm::vec2(tri[k].x + 0.5f, 0.5f - tri[k].z);
    scene.triangles.push_back(t);
  }
  add_sun(scene, glm::vec3(-0.3f, -1.0f, 0.2f));
  scene.environment.kind = Environment::Kind::constant;
  scene.environment.radiance = glm::vec3(0.3f);
  RenderSettings s = settings(8, 4);
  RenderResult wavefront = render(scene, s);
  s.integrator = Integrator::megakernel;
  RenderResult megakernel = render(scene, s);
  EXPECT_TRUE(test::films_bit_identical(wavefront.film, megakernel.film));
  EXPECT_EQ(wavefront.stats.nonfinite_samples, 0u);
}

// The generated tangents (Lengyel's dp/du, angle-weighted as MikkTSpace) against the TANGENT of
// NormalTangentMirrorTest (exported with MikkTSpace tangents), with the file's normals and uvs:
// the angle between them and the agreement of the bitangent signs. Measured: 15720 corners, mean
// 0.017, median 0.000, 99th percentile 0.194, max 0.196 degrees, every sign agreeing; the bounds
// sit above that.
TEST(NormalMaps, GeneratedTangentsAreCloseToMikkTSpaceOnNormalTangentMirrorTest) {
  const std::filesystem::path file =
      test::shared_dir() /
      "scenes/gltf-samples/NormalTangentMirrorTest/NormalTangentMirrorTest.gltf";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " missing";
  Scene scene;
  Warnings w;
  load_gltf(file, glm::mat4(1.0f), scene, w);
  const std::vector<glm::vec4> generated = generated_tangents(scene.triangles);
  std::vector<double> angles;
  size_t same_sign = 0;
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const Triangle& t = scene.triangles[i];
    if (!t.has_tangents || !t.has_uvs) continue;
    for (int k = 0; k < 3; ++k) {
      const glm::vec4 g = generated[i * 3 + static_cast<size_t>(k)];
      const glm::vec3 f = glm::normalize(glm::vec3(t.tangent[k]));
      const double c = std::clamp(static_cast<double>(glm::dot(glm::vec3(g), f)), -1.0, 1.0);
      angles.push_back(std::acos(c) * 180.0 / kPi);
      same_sign += (g.w < 0.0f) == (t.tangent[k].w < 0.0f);
    }
  }
  ASSERT_GT(angles.size(), 100u);
  std::sort(angles.begin(), angles.end());
  double mean = 0.0;
  for (double a : angles) mean += a / static_cast<double>(angles.size());
  const double median = angles[angles.size() / 2], p99 = angles[angles.size() * 99 / 100];
  const double signs = static_cast<double>(same_sign) / static_cast<double>(angles.size());
  std::printf(
      "tangents vs the file's (MikkTSpace), %zu corners: mean %.3f, median %.3f, 99th "
      "percentile %.3f, max %.3f degrees; bitangent sign agrees at %.4f\n",
      angles.size(), mean, median, p99, angles.back(), signs);
  EXPECT_LT(median, 0.1);
  EXPECT_LT(angles.back(), 1.0);
  EXPECT_GT(signs, 0.999);
}

}  // namespace
}  // namespace swell
