// Material textures other than the diffuse colour (issue 36): emission textures (MTL map_Ke, glTF
// emissiveTexture) seen directly, by light sampling and in light selection's power; MTL map_Ks
// (glossy colour), map_Pr and map_Pm (roughness and metallic of the metallic-roughness material,
// linear texels).
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "render/device_scene.h"
#include "render/settings.h"
#include "scene/obj_loader.h"
#include "scene/scene_file.h"
#include "scene/texture.h"
#include "support/test_support.h"

namespace swell {
namespace {

std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("swell_mtex_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// An 8-bit RGB PNG, rows top first.
void write_png8(const std::filesystem::path& path, int width, int height,
                const std::vector<unsigned char>& rgb) {
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out) << path;
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
  ASSERT_TRUE(out->open(path.string(), spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, rgb.data())) << out->geterror();
  ASSERT_TRUE(out->close()) << out->geterror();
}

// The exact IEC 61966-2-1 decoding of an 8-bit code.
double decode8(int code) {
  double c = code / 255.0;
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

std::string joined(const Warnings& w) {
  std::string s;
  for (const std::string& m : w.messages) s += m + "\n";
  return s;
}

// The quad [-1, 1]^2 in z = 0 facing +z, vt (0, 0) to (1, 1), of material `mtl`.
std::string quad_obj(const std::string& material) {
  return "mtllib quad.mtl\nusemtl " + material +
         "\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
         "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";
}

Scene load(const std::filesystem::path& obj, Warnings& warnings) {
  return load_scene(read_scene_file(obj), warnings);
}

Camera front_camera() {
  Camera c;
  c.position = {0.0f, 0.0f, 3.0f};
  c.look_at = {0.0f, 0.0f, 0.0f};
  c.fov_degrees = 45.0f;
  return c;
}

// The keys are read (no "ignored" warning); map_Pr and map_Pm as data: code 102 is 0.4, not
// its sRGB decoding 0.133; map_Ke and map_Ks as colours.
TEST(MaterialTexturesMtl, MapKeKsPrPmAreReadWithoutWarnings) {
  auto d = temp_dir("keys");
  write_png8(d / "grey.png", 1, 1, {102, 102, 102});
  write_text(d / "quad.mtl",
             "newmtl glow\nKd 0 0 0\nKs 1 1 1\nNs 10\nKe 2 2 2\nmap_Ke grey.png\nmap_Ks grey.png\n"
             "newmtl pbr\nKd 1 1 1\nPr 1\nPm 1\nmap_Pr grey.png\nmap_Pm grey.png\n"
             "newmtl bare\nKd 1 1 1\nmap_Ke grey.png\n");
  write_text(d / "quad.obj",
             quad_obj("glow") + "usemtl pbr\nf 1/1 2/2 3/3\nusemtl bare\nf 1/1 2/2 3/3\n");
  Warnings w;
  Scene scene = load(d / "quad.obj", w);
  EXPECT_EQ(joined(w).find("ignored"), std::string::npos) << joined(w);
  ASSERT_EQ(scene.materials.size(), 3u);
  const SceneMaterial& glow = scene.materials[0];
  const SceneMaterial& pbr = scene.materials[1];
  const SceneMaterial& bare = scene.materials[2];
  ASSERT_TRUE(glow.emission_texture.present());
  ASSERT_TRUE(glow.glossy_texture.present());
  EXPECT_EQ(glow.emission_texture.image, glow.glossy_texture.image) << "one colour image";
  ASSERT_TRUE(pbr.metallic_roughness);
  ASSERT_TRUE(pbr.roughness_texture.present());
  ASSERT_TRUE(pbr.metallic_texture.present());
  EXPECT_EQ(pbr.roughness_texture.image, pbr.metallic_texture.image) << "one data image";
  EXPECT_NE(pbr.roughness_texture.image, glow.emission_texture.image) << "data is not colour";
  EXPECT_NEAR(scene.textures[static_cast<size_t>(glow.emission_texture.image)].texel(0).x,
              decode8(102), 1e-6);
  EXPECT_FLOAT_EQ(scene.textures[static_cast<size_t>(pbr.roughness_texture.image)].texel(0).x,
                  0.4f);
  // map_Ke without Ke: the texture times 1.
  EXPECT_EQ(bare.emission, glm::vec3(1.0f));
  EXPECT_TRUE(bare.emission_texture.present());
}

// A texture whose lobe is absent is not read, and says so.
TEST(MaterialTexturesMtl, ATextureWithNothingToMultiplyWarns) {
  auto d = temp_dir("nothing");
  write_png8(d / "grey.png", 1, 1, {102, 102, 102});
  write_text(d / "quad.mtl", "newmtl m\nKd 1 1 1\nmap_Ks grey.png\nmap_Pr grey.png\n");
  write_text(d / "quad.obj", quad_obj("m"));
  Warnings w;
  Scene scene = load(d / "quad.obj", w);
  const std::string all = joined(w);
  EXPECT_NE(all.find("quad.mtl:3: map_Ks 'grey.png' of material 'm': the material has nothing"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("quad.mtl:4: map_Pr"), std::string::npos) << all;
  EXPECT_FALSE(scene.materials[0].glossy_texture.present());
  EXPECT_FALSE(scene.materials[0].roughness_texture.present());
}

// A quad emitting Ke times a 2x1 texture (left texel red 255, right green 128), seen from the
// front with nothing else in the scene: each pixel is Le x texel where its ray lands. Checked at
// the texel centres (x = -0.5 and 0.5), where the bilinear filter returns the texel, and the
// mean of each half against the halves of the exactly filtered texture (within 2%: the pixels
// next to the seam straddle it).
TEST(MaterialTexturesRender, AnEmitterSeenDirectlyIsLeTimesTheTexel) {
  auto d = temp_dir("direct");
  write_png8(d / "two.png", 2, 1, {255, 0, 0, 0, 128, 0});
  write_text(d / "quad.mtl", "newmtl glow\nKd 0 0 0\nKe 2 3 4\nmap_Ke two.png\n");
  write_text(d / "quad.obj", quad_obj("glow"));
  Warnings w;
  Scene scene = load(d / "quad.obj", w);
  ASSERT_TRUE(scene.materials[0].emission_texture.present()) << joined(w);
  RenderSettings s;
  s.width = s.height = 64;
  s.spp = 2;
  s.lights = LightStrategy::mis;
  Film film = test::render(test::default_device(), scene, s, front_camera()).film;
  std::vector<float> image = film.mean_rgb();
  const double half = 3.0 * std::tan(22.5 * 3.14159265358979 / 180.0);
  auto pixel_at = [&](double x, double y, int c) {
    int px = static_cast<int>((0.5 + x / (2.0 * half)) * s.width);
    int py = static_cast<int>((0.5 - y / (2.0 * half)) * s.height);
    return image[(static_cast<size_t>(py) * s.width + px) * 3 + static_cast<size_t>(c)];
  };
  const double green = decode8(128);
  // Within 3% of Le: the nearest pixel's centre lies up to 0.02 texels from the texel's, and its
  // footprint reaches 0.02 texels further, into the other texel's share of the filter.
  EXPECT_NEAR(pixel_at(-0.5, 0.0, 0), 2.0, 0.06);
  EXPECT_NEAR(pixel_at(-0.5, 0.0, 1), 0.0, 0.03 * 3.0 * green);
  EXPECT_NEAR(pixel_at(0.5, 0.0, 0), 0.0, 0.06);
  EXPECT_NEAR(pixel_at(0.5, 0.0, 1), 3.0 * green, 0.03 * 3.0 * green);
  EXPECT_EQ(pixel_at(0.5, 0.0, 2), 0.0f) << "the texture's blue is 0";
  // Half means over the quad (|x| < 0.95, |y| < 0.9, away from the seam at x = 0): the bilinear
  // filter with repeat blends the two texels half and half at x = -1, 0 and 1 and returns each
  // at its centre, so across a half the texel's weight ramps 0.5 -> 1 -> 0.5, mean 0.75; the
  // cut edges raise it a little. Without the texture the halves would be Ke itself.
  double left_red = 0.0, right_green = 0.0;
  int left = 0, right = 0;
  for (int py = 0; py < s.height; ++py) {
    for (int px = 0; px < s.width; ++px) {
      double x = ((px + 0.5) / s.width - 0.5) * 2.0 * half;
      double y = (0.5 - (py + 0.5) / s.height) * 2.0 * half;
      if (std::abs(y) > 0.9 || std::abs(x) > 0.95) continue;
      const float* p = &image[(static_cast<size_t>(py) * s.width + px) * 3];
      if (x < -0.05) {
        left_red += p[0];
        ++left;
      } else if (x > 0.05) {
        right_green += p[1];
        ++right;
      }
    }
  }
  left_red /= left;
  right_green /= right;
  EXPECT_GT(left_red, 0.75 * 2.0);
  EXPECT_LT(left_red, 2.0);
  EXPECT_GT(right_green, 0.75 * 3.0 * green);
  EXPECT_LT(right_green, 3.0 * green);
}

// A diffuse floor lit by a textured emitter above it (its one half white, the other black):
// light sampling alone, BSDF sampling alone and MIS must agree on the mean of the image, within
// 3% (measured at 32 x 32 x 64 spp: NEE / BSDF = 1.0008). Light sampling that ignored the
// texture would be twice as bright as BSDF sampling, and a texture ignored by the hit, half.
TEST(MaterialTexturesRender, LightSamplingAgreesWithBsdfSamplingOnATexturedEmitter) {
  auto d = temp_dir("nee");
  write_png8(d / "half.png", 2, 1, {255, 255, 255, 0, 0, 0});
  write_text(d / "scene.mtl",
             "newmtl glow\nKd 0 0 0\nKe 4 4 4\nmap_Ke half.png\nnewmtl floor\nKd 0.8 0.8 0.8\n");
  // The emitter: the quad [-0.5, 0.5]^2 at z = 1, facing down (-z); the floor [-3, 3]^2 at z = 0.
  write_text(d / "scene.obj",
             "mtllib scene.mtl\nv -0.5 -0.5 1\nv 0.5 -0.5 1\nv 0.5 0.5 1\nv -0.5 0.5 1\n"
             "v -3 -3 0\nv 3 -3 0\nv 3 3 0\nv -3 3 0\n"
             "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
             "usemtl glow\nf 1/1 3/3 2/2\nf 1/1 4/4 3/3\nusemtl floor\nf 5 6 7\nf 5 7 8\n");
  Warnings w;
  Scene scene = load(d / "scene.obj", w);
  ASSERT_TRUE(scene.materials[0].emission_texture.present()) << joined(w);
  Camera camera;
  camera.position = {0.0f, -4.0f, 2.0f};
  camera.look_at = {0.0f, 0.0f, 0.0f};
  camera.up = {0.0f, 0.0f, 1.0f};
  camera.fov_degrees = 50.0f;
  auto mean_of = [&](LightStrategy lights) {
    RenderSettings s;
    s.width = s.height = 32;
    s.spp = 64;
    s.max_bounces = 1;
    s.lights = lights;
    std::vector<float> image =
        test::render(test::default_device(), scene, s, camera).film.mean_rgb();
    double sum = 0.0;
    for (float v : image) sum += v;
    return sum / static_cast<double>(image.size());
  };
  const double nee = mean_of(LightStrategy::nee);
  const double bsdf = mean_of(LightStrategy::bsdf);
  const double mis = mean_of(LightStrategy::mis);
  EXPECT_NEAR(nee / bsdf, 1.0, 0.03) << nee << " " << bsdf;
  EXPECT_NEAR(mis / bsdf, 1.0, 0.03) << mis << " " << bsdf;
}

// Light selection weighs a textured emitter by the mean of its texture: two equal quads of equal
// Ke, one textured by an image of mean 0.25 (one white texel of four), are picked 1 : 4.
TEST(MaterialTexturesRender, EmitterPowerIsTheMeanOfTheTexture) {
  Scene scene;
  scene.materials.resize(2);
  for (SceneMaterial& m : scene.materials) m.emission = glm::vec3(1.0f);
  TextureImage image;
  image.width = 4;
  image.height = 1;
  image.rgb = {1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  scene.textures.push_back(image);
  scene.materials[1].emission_texture.image = 0;
  for (int m = 0; m < 2; ++m) {
    for (int t = 0; t < 2; ++t) {
      Triangle tri;
      const float x = 3.0f * static_cast<float>(m);
      tri.v[0] = {x, 0, 0};
      tri.v[1] = t == 0 ? glm::vec3(x + 1, 0, 0) : glm::vec3(x + 1, 1, 0);
      tri.v[2] = t == 0 ? glm::vec3(x + 1, 1, 0) : glm::vec3(x, 1, 0);
      tri.material = m;
      tri.has_uvs = true;
      scene.triangles.push_back(tri);
    }
  }
  std::vector<ShadingTriangle> tris(scene.triangles.size());
  std::vector<Emitter> table = build_emitter_table(scene, tris, 1.0f);
  ASSERT_EQ(table.size(), 4u);
  EXPECT_NEAR(table[0].pdf_select, 0.4, 1e-6);  // plain: 1 / (1 + 1 + 0.25 + 0.25) per triangle
  EXPECT_NEAR(table[2].pdf_select, 0.1, 1e-6);  // textured
}

// map_Pr's and map_Pm's R multiply the factors: Pr 1 with a map_Pr of 0.4 (code 102) renders
// bit-identically to roughness 0.4 without it, and so for Pm; map_Ks of 0.4 with Ks 1 to Ks 0.4
// (a glossy-only material, whose lobe choice does not depend on Ks). The untextured factors are
// set to the texel's float itself (tinyobjloader's number parser need not round "0.4" to the
// nearest float). Lit by a white sky.
TEST(MaterialTexturesRender, TexturedFactorsMatchTheFactorsMultiplied) {
  auto d = temp_dir("factors");
  std::vector<unsigned char> grey(4 * 4 * 3, 102);
  write_png8(d / "grey.png", 4, 4, grey);
  const float data = float_texels(read_texture_data(d / "grey.png")).rgb[0];
  const float colour = float_texels(read_texture_image(d / "grey.png")).rgb[0];
  ASSERT_EQ(data, 0.4f);
  RenderSettings s;
  s.width = s.height = 32;
  s.spp = 4;
  s.lights = LightStrategy::mis;
  auto render_with = [&](const std::string& mtl, const std::function<void(SceneMaterial&)>& edit) {
    write_text(d / "quad.mtl", "newmtl m\n" + mtl);
    write_text(d / "quad.obj", quad_obj("m"));
    Warnings w;
    Scene scene = load(d / "quad.obj", w);
    // Nearest: the bilinear blend of equal texels, c (1 - w) + c w, need not round to c.
    for (TextureSlot* slot :
         {&scene.materials[0].roughness_texture, &scene.materials[0].metallic_texture,
          &scene.materials[0].glossy_texture})
      slot->sampler.nearest = true;
    if (edit) edit(scene.materials[0]);
    scene.environment.kind = Environment::Kind::constant;
    scene.environment.radiance = glm::vec3(1.0f);
    Camera camera = front_camera();
    camera.position = {0.5f, 1.0f, 3.0f};
    return test::render(test::default_device(), scene, s, camera).film;
  };
  EXPECT_TRUE(test::films_bit_identical(
      render_with("Kd 0.9 0.6 0.3\nPr 1\nPm 0.5\nmap_Pr grey.png\n", nullptr),
      render_with("Kd 0.9 0.6 0.3\nPr 1\nPm 0.5\n", [&](SceneMaterial& m) { m.roughness = data; })))
      << "map_Pr";
  EXPECT_TRUE(test::films_bit_identical(
      render_with("Kd 0.9 0.6 0.3\nPr 0.3\nPm 1\nmap_Pm grey.png\n", nullptr),
      render_with("Kd 0.9 0.6 0.3\nPr 0.3\nPm 1\n", [&](SceneMaterial& m) { m.metallic = data; })))
      << "map_Pm";
  EXPECT_TRUE(test::films_bit_identical(
      render_with("Kd 0 0 0\nKs 1 1 1\nNs 30\nmap_Ks grey.png\n", nullptr),
      render_with("Kd 0 0 0\nKs 1 1 1\nNs 30\n",
                  [&](SceneMaterial& m) { m.glossy = glm::vec3(colour); })))
      << "map_Ks";
}

// 8-bit textures stay 8 bits on the device (TextureImage::rgba8, SWELL_TEXELS_SRGB8 and _LINEAR8)
// and decode through the texel_decode table to exactly the floats of their float form, so a
// scene renders bit-identically either way: colour (map_Kd, sRGB, with a partial alpha channel
// that cuts the quad), coverage from a grey mask (map_d), data (map_Pr, linear) and a normal
// map, in both integrators. One texture is kept as floats in the mixed render, so that a shading
// work-item's lanes read both buffers at once; and the 8-bit images are read in place from the
// scene's packed block (DeviceScene::read_in_place) or copied from blocks apart, alike.
TEST(MaterialTexturesRender, EightBitTexturesRenderAsTheirFloatForm) {
  auto d = temp_dir("eight_bit");
  uint32_t state = 12345u;
  auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return static_cast<unsigned char>(state >> 24);
  };
  std::vector<unsigned char> rgba(8 * 8 * 4), grey(8 * 8 * 3), normal(8 * 8 * 3), mask(8 * 8),
      rough(8 * 8);
  for (unsigned char& c : rgba) c = next();
  for (unsigned char& c : grey) c = next();
  for (unsigned char& c : mask) c = next();
  for (unsigned char& c : rough) c = next();
  for (size_t i = 0; i < normal.size(); i += 3) {
    normal[i] = static_cast<unsigned char>(96 + next() / 4);
    normal[i + 1] = static_cast<unsigned char>(96 + next() / 4);
    normal[i + 2] = 255;
  }
  auto write = [&](const std::string& name, int channels, const std::vector<unsigned char>& px) {
    auto out = OIIO::ImageOutput::create(name);
    OIIO::ImageSpec spec(8, 8, channels, OIIO::TypeDesc::UINT8);
    ASSERT_TRUE(out->open((d / name).string(), spec)) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px.data())) << out->geterror();
    ASSERT_TRUE(out->close());
  };
  write("colour.png", 4, rgba);
  write("grey.png", 3, grey);
  write("normal.png", 3, normal);
  write("mask.png", 1, mask);
  write("rough.png", 1, rough);
  write_text(d / "quad.mtl",
             "newmtl m\nKd 1 1 1\nPr 0.8\nPm 0.3\nmap_Kd colour.png\nmap_Pr rough.png\n"
             "norm normal.png\nnewmtl n\nKd 0.7 0.7 0.7\nmap_Kd grey.png\nmap_d mask.png\n"
             "newmtl o\nKd 0.7 0.7 0.7\nmap_Kd mask.png\nmap_d grey.png\n");
  write_text(d / "quad.obj",
             "mtllib quad.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nv -1 -1 0.3\nv 1 -1 0.3\n"
             "v 1 1 0.3\nv -1 1 0.3\nv -1 -1 0.6\nv 1 -1 0.6\nv 1 1 0.6\nv -1 1 0.6\nvt 0 0\n"
             "vt 1 0\nvt 1 1\nvt 0 1\nusemtl m\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\nusemtl n\n"
             "f 5/1 6/2 7/3\nf 5/1 7/3 8/4\nusemtl o\nf 9/1 10/2 11/3\nf 9/1 11/3 12/4\n");
  Warnings w;
  Scene eight = load(d / "quad.obj", w);
  // Every layout: RGBA words (colour.png, normal.png, grey.png and its coverage) and grey codes
  // (rough.png as data, mask.png as a colour and as a grey mask's coverage).
  std::set<TextureImage::Layout8> layouts;
  for (const TextureImage& t : eight.textures) {
    ASSERT_TRUE(t.is_8bit()) << t.path;
    layouts.insert(t.layout);
  }
  ASSERT_EQ(layouts.size(), 3u) << joined(w);
  ASSERT_EQ(eight.materials[1].alpha_mode, SceneMaterial::AlphaMode::mask);
  // load_scene packed them into one block (pack_texels8), which a CPU device reads in place;
  // `apart` gives each image a block of its own again, which the device copies instead.
  for (const TextureImage& t : eight.textures) {
    ASSERT_EQ(t.rgba8.block(), eight.textures[0].rgba8.block()) << t.path;
  }
  Scene floats = eight, mixed = eight, apart = eight;
  for (TextureImage& t : floats.textures) t = float_texels(t);
  mixed.textures[0] = float_texels(mixed.textures[0]);
  for (TextureImage& t : apart.textures) {
    t.rgba8 = TexelWords(std::vector<uint32_t>(t.rgba8.begin(), t.rgba8.end()));
  }
  eight.environment.kind = floats.environment.kind = mixed.environment.kind =
      apart.environment.kind = Environment::Kind::constant;
  RenderSettings s;
  s.width = s.height = 32;
  s.spp = 4;
  Camera camera = front_camera();
  camera.position = {0.5f, 1.0f, 3.0f};
  for (Integrator integrator : {Integrator::wavefront, Integrator::megakernel}) {
    s.integrator = integrator;
    const Film reference = test::render(test::default_device(), floats, s, camera).film;
    EXPECT_TRUE(test::films_bit_identical(
        test::render(test::default_device(), eight, s, camera).film, reference))
        << "8-bit, integrator " << static_cast<int>(integrator);
    EXPECT_TRUE(test::films_bit_identical(
        test::render(test::default_device(), mixed, s, camera).film, reference))
        << "mixed, integrator " << static_cast<int>(integrator);
    EXPECT_TRUE(test::films_bit_identical(
        test::render(test::default_device(), apart, s, camera).film, reference))
        << "8-bit in blocks apart, integrator " << static_cast<int>(integrator);
  }
}

}  // namespace
}  // namespace swell
