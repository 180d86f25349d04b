// Vertex colours (glTF COLOR_0; kernels/textures.h vertex_color): renders of a floor under a
// directional light against their analytic direct light E rho c cos / pi, all-1 colours bit for
// bit against none, a linear ramp against its barycentric interpolation, COLOR_0's alpha in a MASK
// material's coverage, the integrators agreeing bit for bit, the albedo AOV, and a glTF file's
// colours reaching the render.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "render/device_scene.h"
#include "render/renderer.h"
#include "scene/gltf_loader.h"
#include "support/test_support.h"

namespace swell {
namespace {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kRho = 0.5f;
constexpr int kSize = 48;
const glm::vec3 kIrradiance(1.0f, 2.0f, 3.0f);
// The sun: from the upper left, wi = (-0.6, 0.8, 0), so cos = 0.8 on the floor.
const glm::vec3 kSunDirection(0.6f, -0.8f, 0.0f);

// Sets COLOR_0 of triangle i to color(vertex position).
template <class F>
void color_triangle(Scene& scene, size_t i, F color) {
  Triangle& t = scene.triangles[i];
  t.has_colors = true;
  for (int k = 0; k < 3; ++k) t.color[k] = color(t.v[k]);
}

SceneMaterial diffuse() {
  return SceneMaterial{"floor", glm::vec3(kRho), glm::vec3(0.0f)};
}

SceneMaterial metallic_roughness() {
  SceneMaterial m = diffuse();
  m.metallic_roughness = true;
  m.metallic = 0.3f;
  m.roughness = 0.5f;
  return m;
}

void add_sun(Scene& scene, glm::vec3 direction) {
  test::add_sun(scene, direction, kIrradiance);
}

// A constant w x 1 image of texel `rgb`.
int add_image(Scene& scene, glm::vec3 rgb, int w = 4) {
  TextureImage t;
  t.width = w;
  t.height = 1;
  for (int i = 0; i < w; ++i) t.rgb.insert(t.rgb.end(), {rgb.x, rgb.y, rgb.z});
  scene.textures.push_back(t);
  return static_cast<int>(scene.textures.size() - 1);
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

// The point at height y that the ray through pixel (x, y)'s centre meets (kernels/camera.h).
glm::vec3 pixel_point(int px, int py, float height) {
  const FrameConstants fc =
      make_frame_constants(settings(1, 0), test::top_camera(), SceneConstants{});
  const float sx = (px + 0.5f) / kSize, sy = (py + 0.5f) / kSize;
  glm::vec3 o(fc.camera_origin[0], fc.camera_origin[1], fc.camera_origin[2]);
  glm::vec3 tl(fc.camera_top_left[0], fc.camera_top_left[1], fc.camera_top_left[2]);
  glm::vec3 h(fc.camera_horizontal[0], fc.camera_horizontal[1], fc.camera_horizontal[2]);
  glm::vec3 v(fc.camera_vertical[0], fc.camera_vertical[1], fc.camera_vertical[2]);
  glm::vec3 d = tl + sx * h - sy * v;
  return o + d * ((height - o.y) / d.y);
}

// A pixel's footprint on the floor: 2 * 3 tan(30) / 48 = 0.072 wide.
const float kFootprint = 6.0f * std::tan(30.0f * kPi / 180.0f) / kSize;

// The direct light E rho c cos / pi of the diffuse floor with colour c.
glm::vec3 lit(glm::vec3 c) {
  const float cos = glm::dot(glm::vec3(0, 1, 0), -glm::normalize(kSunDirection));
  return kIrradiance * cos * kRho * c / kPi;
}

const float* pixel(const std::vector<float>& image, int x, int y) {
  return &image[(static_cast<size_t>(y) * kSize + x) * 3];
}

// (a) A constant COLOR_0 c on triangle (a, d, c) and all 1 on (a, c, b): the first's pixels are
// E rho c cos / pi per channel within float rounding (the interpolation b0 c + b1 c + b2 c and
// the products: 1e-5 relative), in both integrators; the second's are bit for bit those of the
// floor without colours. The albedo AOV is rho c there, rho here.
TEST(VertexColors, ConstantColorMultipliesTheDiffuseColour) {
  const glm::vec4 c(0.8f, 0.5f, 0.25f, 1.0f);
  Scene plain = test::floor_scene(diffuse());
  add_sun(plain, kSunDirection);
  Scene colored = plain;
  color_triangle(colored, 0, [&](glm::vec3) { return c; });
  color_triangle(colored, 1, [](glm::vec3) { return glm::vec4(1.0f); });
  RenderSettings s = settings(4, 0);
  s.aovs = AovSet{7};
  const std::vector<float> reference = render(plain, s).film.mean_rgb();
  for (Integrator integrator : {Integrator::wavefront, Integrator::megakernel}) {
    s.integrator = integrator;
    const RenderResult r = render(colored, s);
    const std::vector<float> image = r.film.mean_rgb();
    const AovImages aov = r.film.aov_images(AovSet{7});
    const glm::vec3 expected = lit(glm::vec3(c));
    int colored_pixels = 0, white_pixels = 0;
    for (int y = 0; y < kSize; ++y) {
      for (int x = 0; x < kSize; ++x) {
        const glm::vec3 p = pixel_point(x, y, 0.0f);
        // Pixels whose footprint lies inside one triangle: |x - z| / sqrt 2 > the footprint.
        if (std::abs(p.x - p.z) < 2.0f * kFootprint) continue;
        const size_t i = static_cast<size_t>(y) * kSize + x;
        if (p.x < p.z) {
          for (int ch = 0; ch < 3; ++ch) {
            EXPECT_NEAR(pixel(image, x, y)[ch], expected[ch], 1e-5f * expected[ch])
                << x << " " << y;
            EXPECT_NEAR(aov.albedo[3 * i + ch], kRho * c[ch], 1e-6f) << x << " " << y;
          }
          ++colored_pixels;
        } else {
          for (int ch = 0; ch < 3; ++ch) {
            EXPECT_EQ(pixel(image, x, y)[ch], pixel(reference, x, y)[ch]) << x << " " << y;
            EXPECT_EQ(aov.albedo[3 * i + ch], kRho) << x << " " << y;
          }
          ++white_pixels;
        }
      }
    }
    EXPECT_GT(colored_pixels, 800);
    EXPECT_GT(white_pixels, 800);
  }
}

// (a) for the metallic-roughness material: COLOR_0 c multiplies its base colour, so the film is
// that of baseColorFactor rho c without colours, to float rounding (direct light only, so no
// sampling decision depends on the colour).
TEST(VertexColors, ConstantColorMultipliesTheMetallicRoughnessBaseColour) {
  const glm::vec4 c(0.8f, 0.5f, 0.25f, 1.0f);
  Scene colored = test::floor_scene(metallic_roughness());
  add_sun(colored, kSunDirection);
  for (size_t i = 0; i < 2; ++i) color_triangle(colored, i, [&](glm::vec3) { return c; });
  Scene factor = colored;
  for (Triangle& t : factor.triangles) t.has_colors = false;
  factor.materials[0].diffuse = kRho * glm::vec3(c);
  const RenderSettings s = settings(4, 0);
  const std::vector<float> a = render(colored, s).film.mean_rgb();
  const std::vector<float> b = render(factor, s).film.mean_rgb();
  ASSERT_EQ(a.size(), b.size());
  float worst = 0.0f;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_GT(b[i], 0.0f);
    worst = std::max(worst, std::abs(a[i] - b[i]) / b[i]);
  }
  std::printf("metallic-roughness: COLOR_0 against the factor, worst relative difference %g\n",
              static_cast<double>(worst));
  EXPECT_LT(worst, 1e-5f);
}

// (b) COLOR_0 of all (1, 1, 1, 1) gives the film of no COLOR_0, bit for bit, for the diffuse and
// the metallic-roughness material, textured, with bounces and an environment.
TEST(VertexColors, AllOneColorsAreBitIdenticalToNone) {
  for (const SceneMaterial& m : {diffuse(), metallic_roughness()}) {
    Scene plain = test::floor_scene(m);
    plain.materials[0].diffuse_texture.image = add_image(plain, glm::vec3(0.9f, 0.7f, 0.6f));
    add_sun(plain, kSunDirection);
    plain.environment.kind = Environment::Kind::constant;
    plain.environment.radiance = glm::vec3(0.2f);
    Scene colored = plain;
    for (size_t i = 0; i < 2; ++i) {
      color_triangle(colored, i, [](glm::vec3) { return glm::vec4(1.0f); });
    }
    const RenderSettings s = settings(8, 3);
    EXPECT_TRUE(test::films_bit_identical(render(plain, s).film, render(colored, s).film))
        << m.metallic_roughness;
  }
}

// (c) Colours that are a linear function of the position on both triangles: barycentric
// interpolation gives the function itself at every point, so each pixel is E rho c(p) cos / pi
// for the point p its samples hit. The samples spread over the pixel's footprint, where a channel
// of c varies by up to 0.0625 x 0.072 = 0.0045; their mean is c at the pixel's centre up to the
// mean sample offset: measured 0.0084 of that variation at 16 spp (the worst pixel). The bound,
// 0.05 of it, is a thousand times below what exchanging two corners' weights gives (measured 49).
TEST(VertexColors, RampIsInterpolatedBarycentrically) {
  auto ramp = [](glm::vec3 p) {
    return glm::vec4(0.5f + 0.0625f * p.x, 0.5f - 0.0625f * p.z, 0.25f + 0.03125f * (p.x + p.z),
                     1.0f);
  };
  Scene scene = test::floor_scene(diffuse());
  add_sun(scene, kSunDirection);
  for (size_t i = 0; i < 2; ++i) color_triangle(scene, i, ramp);
  const RenderSettings s = settings(16, 0);
  const std::vector<float> image = render(scene, s).film.mean_rgb();
  const float slope = 0.0625f * kFootprint;  // a channel's variation across a footprint
  float worst = 0.0f;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const glm::vec3 expected = lit(glm::vec3(ramp(pixel_point(x, y, 0.0f))));
      for (int ch = 0; ch < 3; ++ch) {
        const float scale = lit(glm::vec3(1.0f))[ch];
        const float off = std::abs(pixel(image, x, y)[ch] - expected[ch]) / scale;
        worst = std::max(worst, off / slope);
        EXPECT_NEAR(pixel(image, x, y)[ch], expected[ch], 0.05f * slope * scale) << x << " " << y;
      }
    }
  }
  std::printf("ramp: worst pixel off by %.4f of the colour's variation over a footprint\n",
              static_cast<double>(worst));
}

// (d) A black MASK quad at height 1 over x in [-1, 1] whose COLOR_0 alpha rises linearly from 0 at
// x = -1 to 1 at x = 1, with alpha_cutoff 0.5: the quad exists for x >= 0 only, for camera and
// shadow rays. The sun shines straight down. A camera ray meets the quad at 2/3 of its floor
// point's x, so a pixel whose quad point has x in (0, 1) sees the black quad (0), and every other
// pixel the unshadowed floor (E rho / pi): where the quad is absent the camera sees through it,
// and the floor below it (x < 0) is not in its shadow. Both integrators; pixels within a
// footprint of the edges x = 0 and x = 1 are left out.
TEST(VertexColors, ColorAlphaBelowTheCutoffRemovesAMaskSurface) {
  Scene scene = test::floor_scene(diffuse());
  PunctualLight sun;
  sun.type = PunctualLight::Type::directional;
  sun.direction = glm::vec3(0.0f, -1.0f, 0.0f);
  sun.intensity = kIrradiance;
  scene.punctual_lights.push_back(sun);
  SceneMaterial m{"cutout", glm::vec3(0.0f), glm::vec3(0.0f)};
  m.alpha_mode = SceneMaterial::AlphaMode::mask;
  m.alpha_cutoff = 0.5f;
  scene.materials.push_back(m);
  const float h = 1.0f;
  const glm::vec3 a(-1, h, -5), b(1, h, -5), c(1, h, 5), d(-1, h, 5);
  for (const auto& tri : {std::array<glm::vec3, 3>{a, d, c}, std::array<glm::vec3, 3>{a, c, b}}) {
    scene.triangles.push_back(Triangle{{tri[0], tri[1], tri[2]}, 1});
    color_triangle(scene, scene.triangles.size() - 1,
                   [](glm::vec3 p) { return glm::vec4(1.0f, 1.0f, 1.0f, (p.x + 1.0f) / 2.0f); });
  }
  RenderSettings s = settings(4, 0);
  const glm::vec3 expected = kIrradiance * kRho / kPi;
  for (Integrator integrator : {Integrator::wavefront, Integrator::megakernel}) {
    s.integrator = integrator;
    const std::vector<float> image = render(scene, s).film.mean_rgb();
    int dark = 0, bright = 0;
    for (int y = 0; y < kSize; ++y) {
      for (int x = 0; x < kSize; ++x) {
        const float qx = pixel_point(x, y, h).x;
        const float margin = kFootprint;  // the quad's footprint is 2/3 of the floor's
        if (std::abs(qx) < margin || std::abs(qx - 1.0f) < margin) continue;
        const bool on_quad = qx > 0.0f && qx < 1.0f;
        for (int ch = 0; ch < 3; ++ch) {
          if (on_quad) {
            EXPECT_EQ(pixel(image, x, y)[ch], 0.0f) << x << " " << y;
          } else {
            EXPECT_NEAR(pixel(image, x, y)[ch], expected[ch], 1e-5f * expected[ch])
                << x << " " << y;
          }
        }
        ++(on_quad ? dark : bright);
      }
    }
    EXPECT_GT(dark, 300);
    EXPECT_GT(bright, 1000);
  }
}

// (e) The megakernel and the wavefront give the same film bit for bit: a coloured, textured
// diffuse floor, a coloured metallic-roughness quad over it (colours only, no texture
// coordinates) and a coloured BLEND quad, lit by the sun and a sky, with bounces.
TEST(VertexColors, MegakernelAndWavefrontAgreeBitForBit) {
  Scene scene = test::floor_scene(diffuse());
  scene.materials[0].diffuse_texture.image = add_image(scene, glm::vec3(0.9f, 0.8f, 0.7f));
  for (size_t i = 0; i < 2; ++i) {
    color_triangle(scene, i, [](glm::vec3 p) {
      return glm::vec4(0.5f + 0.1f * p.x, 0.6f, 0.5f - 0.1f * p.z, 1.0f);
    });
  }
  scene.materials.push_back(metallic_roughness());
  SceneMaterial blend{"blend", glm::vec3(0.7f), glm::vec3(0.0f)};
  blend.alpha_mode = SceneMaterial::AlphaMode::blend;
  scene.materials.push_back(blend);
  for (int material : {1, 2}) {
    const float y = material == 1 ? 0.3f : 0.8f, o = material == 1 ? -0.6f : 0.4f;
    const glm::vec3 a(o - 0.5f, y, -0.5f), b(o + 0.5f, y, -0.5f), c(o + 0.5f, y, 0.5f),
        d(o - 0.5f, y, 0.5f);
    for (const auto& tri : {std::array<glm::vec3, 3>{a, d, c}, std::array<glm::vec3, 3>{a, c, b}}) {
      scene.triangles.push_back(Triangle{{tri[0], tri[1], tri[2]}, material});
      color_triangle(scene, scene.triangles.size() - 1, [](glm::vec3 p) {
        return glm::vec4(0.9f, 0.4f + 0.3f * p.z, 0.2f, 0.5f + 0.4f * p.x);
      });
    }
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

// The device scene holds a record only for the triangles whose colours are not all 1; a scene
// without such triangles leaves the frame constants' flag off.
TEST(VertexColors, OnlyColoredTrianglesGetARecord) {
  Scene scene = test::floor_scene(diffuse());
  EXPECT_FALSE(DeviceScene(test::default_device(), scene, build_bvh(scene.triangles))
                   .constants.has_vertex_colors);
  color_triangle(scene, 0, [](glm::vec3) { return glm::vec4(1.0f); });
  EXPECT_FALSE(DeviceScene(test::default_device(), scene, build_bvh(scene.triangles))
                   .constants.has_vertex_colors);
  color_triangle(scene, 1, [](glm::vec3) { return glm::vec4(1.0f, 1.0f, 1.0f, 0.5f); });
  const DeviceScene one(test::default_device(), scene, build_bvh(scene.triangles));
  EXPECT_TRUE(one.constants.has_vertex_colors);
  // One record of 48 bytes more than the scene without colours (whose empty buffer holds one).
  color_triangle(scene, 0, [](glm::vec3) { return glm::vec4(0.5f); });
  const DeviceScene two(test::default_device(), scene, build_bvh(scene.triangles));
  EXPECT_EQ(two.bytes - one.bytes, sizeof(VertexColors));
}

// (f) COLOR_0 read from a glTF file reaches the render: a quad whose float VEC3 COLOR_0 is c
// (and a second primitive with normalised unsigned-byte VEC4 colours), given the Lambert floor
// material, renders E rho c cos / pi; the loader warns about nothing.
TEST(VertexColors, GltfColorsReachTheRender) {
  // The floor of floor_scene as one indexed quad (counter-clockwise seen from +y), in two
  // primitives: its left half (x <= 0) with float colours, its right half with bytes.
  const std::vector<float> positions = {-2, 0, -2, -2, 0, 2, 0, 0, 2, 0, 0, -2,
                                        0,  0, -2, 0,  0, 2, 2, 0, 2, 2, 0, -2};
  const std::vector<float> float_colors = {0.8f, 0.5f, 0.25f, 0.8f, 0.5f, 0.25f,
                                           0.8f, 0.5f, 0.25f, 0.8f, 0.5f, 0.25f};
  const std::vector<uint8_t> byte_colors = {51, 102, 204, 255, 51, 102, 204, 255,
                                            51, 102, 204, 255, 51, 102, 204, 255};
  const std::vector<uint16_t> indices = {0, 1, 2, 0, 2, 3};
  std::string bin;
  auto append = [&](const void* data, size_t bytes) {
    const size_t offset = bin.size();
    bin.append(static_cast<const char*>(data), bytes);
    while (bin.size() % 4) bin += '\0';
    return offset;
  };
  const size_t p_off = append(positions.data(), positions.size() * 4);
  const size_t f_off = append(float_colors.data(), float_colors.size() * 4);
  const size_t b_off = append(byte_colors.data(), byte_colors.size());
  const size_t i_off = append(indices.data(), indices.size() * 2);
  using nlohmann::json;
  json views = json::array();
  for (auto [offset, length] : std::vector<std::pair<size_t, size_t>>{
           {p_off, 48}, {p_off + 48, 48}, {f_off, 48}, {b_off, 16}, {i_off, 12}}) {
    views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}});
  }
  json doc = {{"asset", {{"version", "2.0"}}},
              {"scene", 0},
              {"scenes", {{{"nodes", {0}}}}},
              {"nodes", {{{"mesh", 0}}}},
              {"buffers", {{{"uri", "colors.bin"}, {"byteLength", bin.size()}}}},
              {"bufferViews", views},
              {"accessors",
               {{{"bufferView", 0},
                 {"componentType", 5126},
                 {"count", 4},
                 {"type", "VEC3"},
                 {"min", {-2, 0, -2}},
                 {"max", {0, 0, 2}}},
                {{"bufferView", 1},
                 {"componentType", 5126},
                 {"count", 4},
                 {"type", "VEC3"},
                 {"min", {0, 0, -2}},
                 {"max", {2, 0, 2}}},
                {{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
                {{"bufferView", 3},
                 {"componentType", 5121},
                 {"normalized", true},
                 {"count", 4},
                 {"type", "VEC4"}},
                {{"bufferView", 4}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
              {"meshes",
               {{{"primitives",
                  {{{"attributes", {{"POSITION", 0}, {"COLOR_0", 2}}}, {"indices", 4}},
                   {{"attributes", {{"POSITION", 1}, {"COLOR_0", 3}}}, {"indices", 4}}}}}}}};
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "vertex_colors";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "colors.bin", std::ios::binary) << bin;
  std::ofstream(dir / "colors.gltf") << doc.dump();
  Scene scene;
  Warnings w;
  load_gltf(dir / "colors.gltf", glm::mat4(1.0f), scene, w);
  for (const std::string& message : w.messages) ADD_FAILURE() << "warned: " << message;
  ASSERT_EQ(scene.triangles.size(), 4u);
  for (Triangle& t : scene.triangles) {
    ASSERT_TRUE(t.has_colors);
    t.material = 0;
  }
  // The Lambert floor instead of the glTF default material (metallic 1).
  scene.materials.assign(1, diffuse());
  add_sun(scene, kSunDirection);
  const std::vector<float> image = render(scene, settings(4, 0)).film.mean_rgb();
  const glm::vec3 left = lit(glm::vec3(0.8f, 0.5f, 0.25f));
  const glm::vec3 right = lit(glm::vec3(51.0f, 102.0f, 204.0f) / 255.0f);
  int checked = 0;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x < kSize; ++x) {
      const float px = pixel_point(x, y, 0.0f).x;
      if (std::abs(px) < kFootprint) continue;
      const glm::vec3 expected = px < 0.0f ? left : right;
      for (int ch = 0; ch < 3; ++ch) {
        EXPECT_NEAR(pixel(image, x, y)[ch], expected[ch], 1e-5f * expected[ch]) << x << " " << y;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 2000);
}

}  // namespace
}  // namespace swell
