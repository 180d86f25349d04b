// Textures and the environment light as the host reads them: MTL map_Kd and JSON
// "diffuse_texture" (sRGB decoding of integer images, float images linear, one image per file),
// per-face vt, the scene file's "environment" and the command line's --environment values, and
// the errors and warnings of bad input. The images are written here, with OIIO, into a temporary
// folder; the studio-sunset reference scene of ../shared is loaded where it lives.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "image/image_io.h"
#include "kernels/shared/device_types.h"
#include "render/checkpoint.h"
#include "render/settings.h"
#include "scene/environment.h"
#include "scene/obj_loader.h"
#include "scene/scene_file.h"
#include "scene/texture.h"
#include "support/test_support.h"

namespace swell {
namespace {

// A fresh folder for one test.
std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("swell_texture_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

// Writes `values` (width * height * channels, top row first) in the format of `type`.
template <typename T>
void write_pixels(const std::filesystem::path& path, int width, int height, int channels,
                  OIIO::TypeDesc type, const std::vector<T>& values) {
  std::filesystem::create_directories(path.parent_path());
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out) << path << ": " << OIIO::geterror();
  OIIO::ImageSpec spec(width, height, channels, type);
  if (channels == 2) {
    spec.channelnames = {"Y", "A"};
    spec.alpha_channel = 1;
  }
  ASSERT_TRUE(out->open(path.string(), spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(type, values.data())) << out->geterror();
  ASSERT_TRUE(out->close()) << out->geterror();
}

void write_png8(const std::filesystem::path& path, int width, int height,
                const std::vector<unsigned char>& rgb) {
  write_pixels(path, width, height, 3, OIIO::TypeDesc::UINT8, rgb);
}

void write_exr(const std::filesystem::path& path, int width, int height,
               const std::vector<float>& rgb) {
  write_pixels(path, width, height, 3, OIIO::TypeDesc::FLOAT, rgb);
}

// The exact IEC 61966-2-1 decoding, in double precision, of an 8-bit code.
double decode8(int code) {
  double c = code / 255.0;
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

std::string joined(const Warnings& w) {
  std::string s;
  for (const std::string& m : w.messages) s += m + "\n";
  return s;
}

// `f` must throw a swell::Error whose message contains every fragment.
void expect_error(const std::function<void()>& f, const std::vector<std::string>& fragments,
                  const std::string& what) {
  try {
    f();
    ADD_FAILURE() << what << ": no error";
  } catch (const Error& e) {
    for (const std::string& fragment : fragments) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
          << what << ": no '" << fragment << "' in: " << e.what();
    }
  }
}

const std::string kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n";

// --- Reading images -------------------------------------------------------------------------

TEST(TextureImages, EightBitIsDecodedFromSrgbExactly) {
  auto d = temp_dir("srgb");
  write_png8(d / "t.png", 2, 2, {0, 128, 255, 10, 11, 12, 50, 100, 200, 255, 255, 255});
  TextureImage t = float_texels(read_texture_image(d / "t.png"));
  ASSERT_EQ(t.width, 2);
  ASSERT_EQ(t.height, 2);
  ASSERT_EQ(t.rgb.size(), 12u);
  EXPECT_EQ(t.rgb[0], 0.0f);
  EXPECT_NEAR(t.rgb[1], 0.2158605f, 1e-7f) << "8-bit 128";
  EXPECT_EQ(t.rgb[2], 1.0f);
  // 10 is on the linear segment (10/255 < 0.04045): 10 / 255 / 12.92, not (10/255)^2.2.
  EXPECT_NEAR(t.rgb[3], 10.0 / 255.0 / 12.92, 1e-9);
  for (int i = 0; i < 12; ++i) {
    const int code[12] = {0, 128, 255, 10, 11, 12, 50, 100, 200, 255, 255, 255};
    EXPECT_NEAR(t.rgb[i], decode8(code[i]), 1e-7) << i;
  }
  // Gamma 2.2 would give 0.2176 for 128: the exact function is told apart.
  EXPECT_GT(std::abs(t.rgb[1] - std::pow(128.0f / 255.0f, 2.2f)), 1e-3f);
  EXPECT_FLOAT_EQ(srgb_to_linear(128.0f / 255.0f), 0.2158605f);
}

TEST(TextureImages, SixteenBitIsSrgbToo) {
  auto d = temp_dir("png16");
  write_pixels(d / "t.png", 1, 1, 3, OIIO::TypeDesc::UINT16,
               std::vector<uint16_t>{0, 32768, 65535});
  TextureImage t = float_texels(read_texture_image(d / "t.png"));
  EXPECT_EQ(t.rgb[0], 0.0f);
  EXPECT_NEAR(t.rgb[1], srgb_to_linear(32768.0f / 65535.0f), 1e-7f);
  EXPECT_EQ(t.rgb[2], 1.0f);
}

TEST(TextureImages, FloatFormatsAreLinear) {
  auto d = temp_dir("float");
  const std::vector<float> v = {0.5f, 2.0f, 0.2158605f, 0.0f, 100.0f, 1e-3f};
  write_exr(d / "t.exr", 2, 1, v);
  TextureImage exr = float_texels(read_texture_image(d / "t.exr"));
  ASSERT_EQ(exr.rgb.size(), v.size());
  for (size_t i = 0; i < v.size(); ++i) EXPECT_EQ(exr.rgb[i], v[i]) << i;
  // Radiance HDR (RGBE) keeps 8 bits of mantissa: linear, within its precision.
  write_exr(d / "t.hdr", 2, 1, v);
  TextureImage hdr = float_texels(read_texture_image(d / "t.hdr"));
  // RGBE: one exponent per texel, so each value is within 1/64 of the texel's largest.
  for (size_t i = 0; i < v.size(); ++i) {
    const size_t t = i / 3 * 3;
    const float largest = std::max(v[t], std::max(v[t + 1], v[t + 2]));
    EXPECT_NEAR(hdr.rgb[i], v[i], largest / 64.0f) << i;
  }
  EXPECT_NEAR(hdr.rgb[0], 0.5f, 2.0f / 64.0f) << "not sRGB-decoded (0.21)";
}

TEST(TextureImages, TgaAndJpegAreSrgb) {
  auto d = temp_dir("tga_jpg");
  std::vector<unsigned char> grey(8 * 8 * 3, 128);
  write_png8(d / "t.tga", 8, 8, grey);
  write_png8(d / "t.jpg", 8, 8, grey);
  for (const char* f : {"t.tga", "t.jpg"}) {
    TextureImage t = float_texels(read_texture_image(d / f));
    ASSERT_EQ(t.rgb.size(), grey.size()) << f;
    // A flat JPEG block decodes to its value; allow one code either way.
    EXPECT_NEAR(t.rgb[0], 0.2158605f, 0.004f) << f;
  }
  EXPECT_NEAR(float_texels(read_texture_image(d / "t.tga")).rgb[0], 0.2158605f, 1e-7f);
}

TEST(TextureImages, GreyIsExpandedAndAlphaDroppedWithoutPremultiplying) {
  auto d = temp_dir("grey");
  write_pixels(d / "g.png", 2, 1, 1, OIIO::TypeDesc::UINT8, std::vector<unsigned char>{128, 255});
  TextureImage g = float_texels(read_texture_image(d / "g.png"));
  ASSERT_EQ(g.rgb.size(), 6u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(g.rgb[k], 0.2158605f, 1e-7f);
    EXPECT_EQ(g.rgb[3 + k], 1.0f);
  }
  // Grey + alpha 0: the grey, not grey times alpha.
  write_pixels(d / "ga.png", 1, 1, 2, OIIO::TypeDesc::UINT8, std::vector<unsigned char>{128, 0});
  TextureImage ga = float_texels(read_texture_image(d / "ga.png"));
  ASSERT_EQ(ga.rgb.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(ga.rgb[k], 0.2158605f, 1e-7f);
  // RGBA with alpha 0.
  write_pixels(d / "rgba.png", 1, 1, 4, OIIO::TypeDesc::UINT8,
               std::vector<unsigned char>{255, 128, 0, 0});
  TextureImage rgba = float_texels(read_texture_image(d / "rgba.png"));
  ASSERT_EQ(rgba.rgb.size(), 3u);
  EXPECT_EQ(rgba.rgb[0], 1.0f);
  EXPECT_NEAR(rgba.rgb[1], 0.2158605f, 1e-7f);
  EXPECT_EQ(rgba.rgb[2], 0.0f);
}

// An 8-bit file keeps its codes (issue 36: 8-bit textures stay 8 bits on the device), packed R |
// G << 8 | B << 16 | A << 24, grey copied to RGB and A 255 without alpha; colours are sRGB and
// data linear. Decoded (TextureImage::texel, the kernels' texel_decode table) they are exactly
// read_linear_rgb's floats, alpha included. Files of more bits stay floats.
TEST(TextureImages, EightBitFilesKeepTheirCodes) {
  auto d = temp_dir("codes");
  std::vector<unsigned char> px(16 * 16 * 4);
  for (size_t i = 0; i < px.size(); ++i) px[i] = static_cast<unsigned char>((i * 37 + 11) & 255);
  write_pixels(d / "rgba.png", 16, 16, 4, OIIO::TypeDesc::UINT8, px);
  write_pixels(d / "grey.png", 2, 1, 1, OIIO::TypeDesc::UINT8, std::vector<unsigned char>{7, 200});
  const TextureImage colour = read_texture_image(d / "rgba.png");
  const TextureImage data = read_texture_data(d / "rgba.png");
  ASSERT_TRUE(colour.is_8bit());
  EXPECT_TRUE(colour.rgb.empty());
  EXPECT_TRUE(colour.has_alpha_channel);
  EXPECT_EQ(colour.encoding, TextureImage::Encoding::srgb);
  EXPECT_EQ(data.encoding, TextureImage::Encoding::linear);
  ASSERT_EQ(colour.rgba8.size(), 256u);
  {
    // The file's own codes (OIIO's PNG writer un-premultiplied px by its alpha).
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open((d / "rgba.png").string(), &config);
    ASSERT_TRUE(in);
    std::vector<unsigned char> file(16 * 16 * 4);
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, file.data()));
    for (size_t i = 0; i < 256; ++i) {
      const unsigned char* c = &file[i * 4];
      ASSERT_EQ(colour.rgba8[i],
                uint32_t{c[0]} | uint32_t{c[1]} << 8 | uint32_t{c[2]} << 16 | uint32_t{c[3]} << 24)
          << i;
    }
  }
  // A grey file: one code per texel, four to a word, decoded as R = G = B, alpha 1.
  const TextureImage grey = read_texture_image(d / "grey.png");
  ASSERT_TRUE(grey.is_grey8());
  EXPECT_TRUE(grey.has_texels());
  EXPECT_FALSE(grey.has_alpha_channel);
  ASSERT_EQ(grey.rgba8.size(), 1u);
  EXPECT_EQ(grey.rgba8[0], 7u | 200u << 8);
  EXPECT_EQ(grey.texel(1), glm::vec4(glm::vec3(texel_decode_table()[200]), 1.0f));
  EXPECT_FALSE(grey.has_partial_alpha());
  EXPECT_TRUE(colour.has_partial_alpha());
  for (bool srgb : {true, false}) {
    const Image expected = read_linear_rgb(d / "rgba.png", srgb);
    const TextureImage& t = srgb ? colour : data;
    for (size_t i = 0; i < 256; ++i) {
      const glm::vec4 v = t.texel(i);
      ASSERT_EQ(v.x, expected.pixels[i * 3]) << i << " srgb " << srgb;
      ASSERT_EQ(v.y, expected.pixels[i * 3 + 1]) << i;
      ASSERT_EQ(v.z, expected.pixels[i * 3 + 2]) << i;
      ASSERT_EQ(v.w, expected.alpha[i]) << i;
    }
  }
  // The table itself: sRGB entries within float rounding of IEC 61966-2-1, linear ones c / 255.
  const std::vector<float>& table = texel_decode_table();
  ASSERT_EQ(table.size(), static_cast<size_t>(kTexelDecodeEntries));
  for (int c = 0; c < 256; ++c) {
    EXPECT_NEAR(table[static_cast<size_t>(c)], decode8(c), 1e-7) << c;
    EXPECT_NEAR(table[static_cast<size_t>(SWELL_TEXEL_DECODE_LINEAR + c)], c / 255.0, 1e-7) << c;
  }
  // Grey files of every width pack across rows, four codes to a word, and decode as their float
  // form, as colours and as data; a grey mask's coverage image reads its codes as alpha too.
  for (int w : {1, 3, 5}) {
    std::vector<unsigned char> codes(static_cast<size_t>(w) * 3);
    for (size_t i = 0; i < codes.size(); ++i) codes[i] = static_cast<unsigned char>(i * 53 + 9);
    write_pixels(d / "g.png", w, 3, 1, OIIO::TypeDesc::UINT8, codes);
    for (bool srgb : {true, false}) {
      const TextureImage g =
          srgb ? read_texture_image(d / "g.png") : read_texture_data(d / "g.png");
      ASSERT_TRUE(g.is_grey8()) << w;
      ASSERT_EQ(g.rgba8.size(), (codes.size() + 3) / 4) << w;
      const Image expected = read_linear_rgb(d / "g.png", srgb);
      for (size_t i = 0; i < codes.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
          ASSERT_EQ(g.texel(i)[c], expected.pixels[i * 3 + static_cast<size_t>(c)])
              << "width " << w << " texel " << i << " srgb " << srgb;
        }
        ASSERT_EQ(g.texel(i).w, 1.0f);
      }
      Scene scene;
      scene.textures.push_back(g);
      const int mask = add_coverage_texture(scene, 0);
      const TextureImage& coverage = scene.textures[static_cast<size_t>(mask)];
      ASSERT_EQ(coverage.layout, TextureImage::Layout8::grey_coverage);
      EXPECT_TRUE(coverage.has_partial_alpha());
      for (size_t i = 0; i < codes.size(); ++i) {
        ASSERT_EQ(coverage.texel(i).w, texel_decode_table()[SWELL_TEXEL_DECODE_LINEAR + codes[i]]);
        ASSERT_EQ(glm::vec3(coverage.texel(i)), glm::vec3(g.texel(i)));
      }
    }
  }
  write_pixels(d / "t16.png", 1, 1, 3, OIIO::TypeDesc::UINT16, std::vector<uint16_t>{0, 1, 2});
  EXPECT_FALSE(read_texture_image(d / "t16.png").is_8bit());
}

// pack_texels8 moves every 8-bit image into one page-aligned block in scene order, each at the
// sum of the sizes before it, with its words unchanged; the images' own blocks are freed, and
// float images are left as they are.
TEST(TextureImages, PackingPutsEveryEightBitImageInOneBlock) {
  Scene scene;
  std::vector<std::weak_ptr<const uint32_t>> own;
  std::vector<std::vector<uint32_t>> words;
  for (int i = 0; i < 3; ++i) {
    std::vector<uint32_t> w(static_cast<size_t>(5 + 7 * i));
    for (size_t k = 0; k < w.size(); ++k) w[k] = static_cast<uint32_t>(k * 2654435761u + i);
    TextureImage t;
    t.width = static_cast<int>(w.size());
    t.height = 1;
    t.rgba8 = TexelWords(w);
    own.push_back(t.rgba8.block());
    words.push_back(w);
    scene.textures.push_back(std::move(t));
    if (i == 0) {
      TextureImage f;  // a float image between them
      f.width = f.height = 1;
      f.rgb = {0.5f, 0.25f, 1.0f};
      scene.textures.push_back(f);
    }
  }
  pack_texels8(scene);
  const std::shared_ptr<const uint32_t>& block = scene.textures[0].rgba8.block();
  ASSERT_TRUE(block);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(block.get()) % 4096, 0u);
  EXPECT_TRUE(scene.textures[1].rgba8.empty());
  EXPECT_EQ(scene.textures[1].rgb, (std::vector<float>{0.5f, 0.25f, 1.0f}));
  size_t offset = 0;
  for (size_t i = 0, image = 0; i < scene.textures.size(); ++i) {
    const TexelWords& t = scene.textures[i].rgba8;
    if (t.empty()) continue;
    EXPECT_EQ(t.block(), block) << i;
    EXPECT_EQ(t.offset(), offset) << i;
    EXPECT_TRUE(std::equal(t.begin(), t.end(), words[image].begin(), words[image].end())) << i;
    EXPECT_TRUE(own[image].expired()) << "image " << image << "'s own block is still held";
    offset += t.size();
    ++image;
  }
}

TEST(TextureImages, RowZeroIsTheTopRowOfTheFile) {
  auto d = temp_dir("rows");
  write_png8(d / "t.png", 1, 2, {255, 0, 0, 0, 0, 255});  // red above blue
  TextureImage t = float_texels(read_texture_image(d / "t.png"));
  EXPECT_EQ(t.rgb[0], 1.0f);
  EXPECT_EQ(t.rgb[5], 1.0f);
}

TEST(TextureImages, UnreadableFilesFailNamingThem) {
  auto d = temp_dir("unreadable");
  expect_error([&] { read_texture_image(d / "missing.png"); }, {"missing.png", "file not found"},
               "missing");
  expect_error([&] { read_texture_image(d); }, {"is a folder"}, "folder");
  expect_error([&] { read_texture_image("/dev/null"); },
               {"/dev/null: is a character device, not an image"}, "device");
  write_text(d / "garbage.png", "this is not a PNG file at all");
  expect_error([&] { read_texture_image(d / "garbage.png"); }, {"garbage.png", "cannot read"},
               "garbage");
  // A PNG cut short after its header.
  std::vector<unsigned char> big(64 * 64 * 3);
  for (size_t i = 0; i < big.size(); ++i) big[i] = static_cast<unsigned char>(i * 7919);
  write_png8(d / "full.png", 64, 64, big);
  std::filesystem::copy_file(d / "full.png", d / "cut.png");
  std::filesystem::resize_file(d / "cut.png", std::filesystem::file_size(d / "full.png") / 2);
  expect_error([&] { read_texture_image(d / "cut.png"); }, {"cut.png", "cannot read"}, "cut");
}

// The caps on a declared size (image_io.h): exact at the boundary, and no overflow for any int
// header. The files that declare such sizes are read through the CLI, under ulimit, in
// bad_input_test.cpp.
TEST(TextureImages, DeclaredSizesAreCheckedAgainstTheCaps) {
  EXPECT_NO_THROW(check_image_size("a.exr", 16384, 16384, 4));  // exactly 4 GiB of float
  EXPECT_NO_THROW(check_image_size("a.exr", 16384, 16384, 1));  // an RGB copy of 3 GiB
  EXPECT_NO_THROW(check_image_size("a.exr", 1, 1, kMaxImageChannels));
  expect_error([] { check_image_size("a.exr", 16384, 16385, 4); },
               {"a.exr: image declares 16384x16385 texels of 4 channels, 4.0 GiB as float",
                "more than the 4.0 GiB swell reads"},
               "one row over");
  expect_error([] { check_image_size("a.tif", 16384, 16384, 16); }, {"a.tif", "16.0 GiB as float"},
               "16 channels");
  expect_error([] { check_image_size("a.tif", 1, 1, kMaxImageChannels + 1); },
               {"a.tif", "1x1 texels of 65 channels", "more than the 64 channels swell reads"},
               "channels");
  expect_error([] { check_image_size("a.tif", INT_MAX, INT_MAX, kMaxImageChannels); },
               {"a.tif", "2147483647x2147483647 texels"}, "INT_MAX");
  expect_error([] { check_image_size("a.tif", 0, 16, 3); }, {"a.tif", "no pixels"}, "empty");
  expect_error([] { check_image_size("a.tif", 16, -1, 3); }, {"a.tif", "no pixels"}, "negative");
}

// --- MTL map_Kd -----------------------------------------------------------------------------

TEST(TexturesMtl, MapKdIsReadRelativeToTheMtlFolder) {
  auto d = temp_dir("map_kd");
  write_png8(d / "obj/mats/tex/c.png", 1, 1, {128, 128, 128});
  write_text(d / "obj/mats/a.mtl", "newmtl painted\nKd 0.5 0.25 1\nmap_Kd tex/c.png\n");
  write_text(d / "obj/a.obj",
             "mtllib mats/a.mtl\n" + kTriangle + "usemtl painted\nf 1/1 2/2 3/3\n");
  Scene scene;
  Warnings w;
  load_obj(d / "obj/a.obj", glm::mat4(1.0f), scene, w);
  EXPECT_TRUE(w.messages.empty()) << joined(w);
  ASSERT_EQ(scene.textures.size(), 1u);
  EXPECT_EQ(scene.textures[0].width, 1);
  EXPECT_NEAR(scene.textures[0].texel(0).x, 0.2158605f, 1e-7f);
  ASSERT_EQ(scene.materials.size(), 1u);
  EXPECT_EQ(scene.materials[0].diffuse_texture.image, 0);
  EXPECT_EQ(scene.materials[0].diffuse, glm::vec3(0.5f, 0.25f, 1.0f)) << "Kd multiplies";
}

TEST(TexturesMtl, MapKdWithoutKdIsTheTextureTimesOne) {
  auto d = temp_dir("no_kd");
  write_png8(d / "c.png", 1, 1, {10, 20, 30});
  write_text(d / "a.mtl", "newmtl t\nmap_Kd c.png\nnewmtl black\nKd 0 0 0\nmap_Kd c.png\n");
  write_text(d / "a.obj",
             "mtllib a.mtl\n" + kTriangle + "usemtl t\nf 1/1 2/2 3/3\nusemtl black\nf 1 3 2\n");
  Scene scene;
  Warnings w;
  load_obj(d / "a.obj", glm::mat4(1.0f), scene, w);
  ASSERT_EQ(scene.materials.size(), 2u);
  EXPECT_EQ(scene.materials[0].diffuse, glm::vec3(1.0f)) << "tinyobjloader's 0.6 is not used";
  EXPECT_EQ(scene.materials[1].diffuse, glm::vec3(0.0f)) << "Kd 0 0 0 given";
  EXPECT_EQ(scene.materials[0].diffuse_texture.image, 0);
  EXPECT_EQ(scene.materials[1].diffuse_texture.image, 0) << "one image for both";
  EXPECT_EQ(scene.textures.size(), 1u);
}

TEST(TexturesMtl, ASharedFileIsReadOnce) {
  auto d = temp_dir("shared");
  write_png8(d / "t/c.png", 1, 1, {1, 2, 3});
  write_text(d / "a.mtl",
             "newmtl a\nKd 1 1 1\nmap_Kd t/c.png\nnewmtl b\nKd 1 1 1\nmap_Kd ./t/../t/c.png\n");
  write_text(d / "a.obj",
             "mtllib a.mtl\n" + kTriangle + "usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 1 3 2\n");
  write_text(d / "b.obj", "mtllib a.mtl\n" + kTriangle + "usemtl a\nf 1/1 2/2 3/3\n");
  write_text(d / "scene.json",
             R"({"objs": [{"path": "a.obj"}, {"path": "b.obj"},
                          {"path": "b.obj", "material": "j"}],
                 "materials": {"j": {"diffuse_texture": "t/c.png"}}})");
  Warnings w;
  Scene scene = load_scene(read_scene_file(d / "scene.json"), w);
  EXPECT_TRUE(w.messages.empty()) << joined(w);
  ASSERT_EQ(scene.textures.size(), 1u);
  // Every material a face uses has the one image (b.obj's own "b" is used by none, and not read).
  std::set<int> used;
  for (const Triangle& t : scene.triangles) used.insert(t.material);
  int textured = 0;
  for (int m : used) {
    EXPECT_EQ(scene.materials[static_cast<size_t>(m)].diffuse_texture.image, 0) << m;
    textured += scene.materials[static_cast<size_t>(m)].diffuse_texture.image == 0;
  }
  EXPECT_EQ(textured, 4) << "a and b of a.obj, a of b.obj, j";
}

TEST(TexturesMtl, MissingTextureWarnsNamingTheMtlFileAndLine) {
  auto d = temp_dir("missing");
  write_text(d / "a.mtl",
             "# materials\nnewmtl plain\nKd 1 1 1\n\nnewmtl lost\nKd 0.5 0.5 0.5\n"
             "map_Kd -s 2 2 1 gone.png\n");
  // A second library: its lines are counted from its own start.
  write_text(d / "b.mtl", "newmtl other\r\nmap_Kd nothing.png\r\n");
  write_text(d / "a.obj", "mtllib a.mtl\nmtllib b.mtl\n" + kTriangle +
                              "usemtl lost\nf 1/1 2/2 3/3\nusemtl other\nf 1 3 2\n");
  Scene scene;
  Warnings w;
  load_obj(d / "a.obj", glm::mat4(1.0f), scene, w);
  const std::string all = joined(w);
  const std::string a = (d / "a.mtl").string(), b = (d / "b.mtl").string();
  EXPECT_NE(all.find(a + ":7: map_Kd 'gone.png' of material 'lost': " + (d / "gone.png").string() +
                     ": file not found; the material uses its diffuse colour alone"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find(a + ":7: map_Kd 'gone.png' of material 'lost': options -s"), std::string::npos)
      << all;
  EXPECT_NE(all.find(b + ":2: map_Kd 'nothing.png' of material 'other'"), std::string::npos) << all;
  EXPECT_TRUE(scene.textures.empty());
  for (const SceneMaterial& m : scene.materials) EXPECT_EQ(m.diffuse_texture.image, -1) << m.name;
  EXPECT_EQ(scene.materials[static_cast<size_t>(scene.find_or_add_material("lost"))].diffuse,
            glm::vec3(0.5f))
      << "its colour alone";
}

// A grey mask's coverage is its codes scaled to [0, 1] (data, as an alpha channel is), whatever
// its depth: 0.2 and 0.6 from an 8-bit and a 16-bit map_d and a scene file's alpha_texture alike,
// where an sRGB decoding would make them 0.033 and 0.32 (and the 0.5 cut would drop the 0.6).
TEST(TexturesMtl, GreyMasksAreLinearCoverageAtEveryDepth) {
  auto d = temp_dir("mask_depths");
  write_pixels(d / "m8.png", 2, 1, 1, OIIO::TypeDesc::UINT8, std::vector<unsigned char>{51, 153});
  write_pixels(d / "m16.png", 2, 1, 1, OIIO::TypeDesc::UINT16,
               std::vector<uint16_t>{13107, 39321});
  write_text(d / "a.mtl", "newmtl a\nKd 1 1 1\nmap_d m8.png\nnewmtl b\nKd 1 1 1\nmap_d m16.png\n");
  write_text(d / "a.obj",
             "mtllib a.mtl\n" + kTriangle + "usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 1/1 2/2 3/3\n");
  write_text(d / "s.json",
             R"({"objs": [{"path": "a.obj", "material": "c"}],
                 "materials": {"c": {"diffuse": [1, 1, 1], "alpha_texture": "m16.png"}}})");
  Warnings w;
  const Scene obj = load_scene(read_scene_file(d / "a.obj"), w);
  const Scene file = load_scene(read_scene_file(d / "s.json"), w);
  ASSERT_TRUE(w.messages.empty()) << joined(w);
  auto expect_coverage = [](const Scene& scene, size_t material, const std::string& what) {
    const SceneMaterial& m = scene.materials.at(material);
    ASSERT_EQ(m.alpha_mode, SceneMaterial::AlphaMode::mask) << what;
    ASSERT_TRUE(m.alpha_texture.present()) << what;
    const TextureImage& t = scene.textures.at(static_cast<size_t>(m.alpha_texture.image));
    EXPECT_NEAR(t.texel(0).w, 0.2f, 1e-6f) << what;
    EXPECT_NEAR(t.texel(1).w, 0.6f, 1e-6f) << what;
  };
  expect_coverage(obj, 0, "8-bit map_d");
  expect_coverage(obj, 1, "16-bit map_d");
  expect_coverage(file, 0, "16-bit alpha_texture");
}

// Each texture key says what its material does without an unreadable file, not "its diffuse
// colour alone" for all of them.
TEST(TexturesMtl, AMissingTextureSaysWhatTheMaterialDoesWithoutIt) {
  auto d = temp_dir("missing_roles");
  write_text(d / "a.mtl",
             "newmtl a\nKd 1 1 1\nd 0.5\nmap_d gone_d.png\nnorm gone_n.png\n"
             "newmtl b\nKd 1 1 1\nmap_bump -bm 2 gone_b.png\nKe 1 1 1\nmap_Ke gone_e.png\n"
             "newmtl c\nKd 1 1 1\nPr 0.5\nPm 0.5\nmap_Pr gone_r.png\nmap_Pm gone_m.png\n"
             "newmtl e\nKd 0.2 0.2 0.2\nKs 0.5 0.5 0.5\nNs 20\nmap_Ks gone_s.png\n");
  write_text(d / "a.obj", "mtllib a.mtl\n" + kTriangle +
                              "usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 1/1 2/2 3/3\n"
                              "usemtl c\nf 1/1 2/2 3/3\nusemtl e\nf 1/1 2/2 3/3\n");
  Scene scene;
  Warnings w;
  load_obj(d / "a.obj", glm::mat4(1.0f), scene, w);
  const std::string all = joined(w);
  for (const auto& [file, consequence] : std::vector<std::pair<std::string, std::string>>{
           {"gone_d.png", "its coverage is its d alone"},
           {"gone_n.png", "the material keeps its smooth normals"},
           {"gone_b.png", "the material keeps its smooth normals"},
           {"gone_e.png", "the material emits its Ke alone"},
           {"gone_r.png", "the material uses its Pr alone"},
           {"gone_m.png", "the material uses its Pm alone"},
           {"gone_s.png", "the material uses its Ks alone"}}) {
    EXPECT_NE(all.find((d / file).string() + ": file not found; " + consequence), std::string::npos)
        << file << "\n"
        << all;
  }
  EXPECT_EQ(all.find("diffuse colour alone"), std::string::npos) << all;
}

TEST(TexturesMtl, CorruptOrBadTexelsWarn) {
  auto d = temp_dir("corrupt");
  write_text(d / "bad.png", "\x89PNG\r\n\x1a\nnot really");
  write_exr(d / "nan.exr", 2, 1, {0.5f, NAN, 0.5f, 1, 1, 1});
  write_exr(d / "neg.exr", 2, 1, {0.5f, 0.5f, 0.5f, 1, -1, 1});
  write_text(d / "a.mtl",
             "newmtl c\nmap_Kd bad.png\nnewmtl n\nmap_Kd nan.exr\nnewmtl m\nmap_Kd neg.exr\n");
  write_text(d / "a.obj", "mtllib a.mtl\n" + kTriangle +
                              "usemtl c\nf 1/1 2/2 3/3\nusemtl n\nf 1 3 2\nusemtl m\nf 2 1 3\n");
  Scene scene;
  Warnings w;
  load_obj(d / "a.obj", glm::mat4(1.0f), scene, w);
  const std::string all = joined(w), mtl = (d / "a.mtl").string();
  EXPECT_NE(all.find(mtl + ":2: map_Kd 'bad.png'"), std::string::npos) << all;
  EXPECT_NE(all.find("cannot read"), std::string::npos) << all;
  EXPECT_NE(all.find(mtl + ":4: map_Kd 'nan.exr'"), std::string::npos) << all;
  EXPECT_NE(all.find("texel (0, 0) channel G is nan"), std::string::npos) << all;
  EXPECT_NE(all.find(mtl + ":6: map_Kd 'neg.exr'"), std::string::npos) << all;
  EXPECT_NE(all.find("texel (1, 0) channel G is -1"), std::string::npos) << all;
  EXPECT_TRUE(scene.textures.empty());
}

TEST(TexturesMtl, ReplacedMaterialsDoNotReadTheirTextures) {
  auto d = temp_dir("replaced");
  write_text(d / "a.mtl", "newmtl lost\nKd 1 1 1\nmap_Kd gone.png\n");
  write_text(d / "a.obj", "mtllib a.mtl\n" + kTriangle + "usemtl lost\nf 1/1 2/2 3/3\n");
  write_text(d / "s.json",
             R"({"objs": [{"path": "a.obj"}], "materials": {"lost": {"diffuse": [1, 0, 0]}}})");
  write_text(d / "t.json", R"({"objs": [{"path": "a.obj", "material": "red"}],
                               "materials": {"red": {"diffuse": [1, 0, 0]}}})");
  for (const char* f : {"s.json", "t.json"}) {
    Warnings w;
    Scene scene = load_scene(read_scene_file(d / f), w);
    EXPECT_EQ(joined(w).find("gone.png"), std::string::npos) << f << ": " << joined(w);
    EXPECT_TRUE(scene.textures.empty()) << f;
  }
}

// --- JSON diffuse_texture ---------------------------------------------------------------------

TEST(TexturesJson, DiffuseTextureIsRelativeToTheSceneFile) {
  auto d = temp_dir("json");
  write_png8(d / "tex/w.png", 2, 1, {255, 255, 255, 0, 0, 0});
  write_text(d / "objs/a.obj", kTriangle + "f 1/1 2/2 3/3\n");
  write_text(d / "scene.json", R"({"objs": [{"path": "objs/a.obj", "material": "m"}],
      "materials": {"m": {"diffuse_texture": "tex/w.png"},
                    "n": {"diffuse": [0.5, 0.5, 0.5], "diffuse_texture": "tex/w.png"}}})");
  SceneFile f = read_scene_file(d / "scene.json");
  ASSERT_EQ(f.diffuse_textures.size(), 2u);
  EXPECT_EQ(f.diffuse_textures["m"], d / "tex/w.png");
  EXPECT_EQ(f.materials["m"].diffuse, glm::vec3(1.0f)) << "a texture alone is times 1";
  EXPECT_EQ(f.materials["n"].diffuse, glm::vec3(0.5f));
  Warnings w;
  Scene scene = load_scene(f, w);
  ASSERT_EQ(scene.textures.size(), 1u);
  EXPECT_EQ(scene.textures[0].width, 2);
  EXPECT_EQ(scene.materials[static_cast<size_t>(scene.triangles[0].material)].diffuse_texture.image,
            0);
  EXPECT_NE(joined(w).find("\"materials.n\" is unused"), std::string::npos) << joined(w);
}

TEST(TexturesJson, MissingTextureWarnsNamingTheFileAndKey) {
  auto d = temp_dir("json_missing");
  write_text(d / "a.obj", kTriangle + "f 1/1 2/2 3/3\n");
  write_text(d / "scene.json", R"({"objs": [{"path": "a.obj", "material": "m"}],
      "materials": {"m": {"diffuse": [0.3, 0.3, 0.3], "diffuse_texture": "nope.png"}}})");
  Warnings w;
  Scene scene = load_scene(read_scene_file(d / "scene.json"), w);
  EXPECT_NE(joined(w).find((d / "scene.json").string() + ": \"materials.m.diffuse_texture\": " +
                           (d / "nope.png").string() + ": file not found"),
            std::string::npos)
      << joined(w);
  EXPECT_EQ(scene.materials[0].diffuse_texture.image, -1);
  EXPECT_EQ(scene.materials[0].diffuse, glm::vec3(0.3f));
}

TEST(TexturesJson, BadValuesFailNamingTheKey) {
  const std::pair<std::string, std::string> cases[] = {
      {R"("materials": {"m": {"diffuse_texture": 3}})",
       "\"materials.m.diffuse_texture\" must be a string"},
      {R"("materials": {"m": {"diffuse_texture": ""}})",
       "\"materials.m.diffuse_texture\" must not be empty"},
  };
  for (const auto& [json, message] : cases) {
    expect_error(
        [&] { parse_scene_json(R"({"objs": [{"path": "a.obj"}], )" + json + "}", "/s/x.json"); },
        {"/s/x.json: " + message}, json);
  }
}

// --- vt -----------------------------------------------------------------------------------------

TEST(TexturesVt, UvsArePerFaceAsInTheFile) {
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "vt 0 0\nvt 4 0\nvt 4 4\nvt 0.25 0.75\nvn 0 0 1\n"
      "f 1/1 2/2 3/3\n"         // uvs
      "f 1 3 4\n"               // none
      "f 1/1/1 3/3/1 4/-1/1\n"  // with normals, negative index: the last vt
      "f 1//1 2//1 3//1\n"      // normals only
      "f 1/1 2/2 3/3 4/4\n"     // a quad, triangulated
      "f 1/1 2 3/3\n";          // one vertex without vt: no uvs
  Scene scene;
  Warnings w;
  load_obj_text(obj, "", "uv.obj", glm::mat4(1.0f), scene, w);
  ASSERT_EQ(scene.triangles.size(), 7u);
  const Triangle* t = scene.triangles.data();
  ASSERT_TRUE(t[0].has_uvs);
  EXPECT_EQ(t[0].uv[0], glm::vec2(0, 0));
  EXPECT_EQ(t[0].uv[1], glm::vec2(4, 0)) << "outside [0, 1]: kept (the kernel repeats)";
  EXPECT_EQ(t[0].uv[2], glm::vec2(4, 4));
  EXPECT_FALSE(t[1].has_uvs);
  ASSERT_TRUE(t[2].has_uvs);
  EXPECT_TRUE(t[2].has_normals);
  EXPECT_EQ(t[2].uv[2], glm::vec2(0.25f, 0.75f)) << "v as in the file, not flipped";
  EXPECT_FALSE(t[3].has_uvs);
  EXPECT_TRUE(t[3].has_normals);
  ASSERT_TRUE(t[4].has_uvs);
  ASSERT_TRUE(t[5].has_uvs);
  // The quad's two triangles cover its four corners with their own uvs.
  for (int k = 0; k < 3; ++k) {
    for (int i : {4, 5}) {
      const glm::vec3 p = t[i].v[k];
      const glm::vec2 expected = p == glm::vec3(0, 0, 0)   ? glm::vec2(0, 0)
                                 : p == glm::vec3(1, 0, 0) ? glm::vec2(4, 0)
                                 : p == glm::vec3(1, 1, 0) ? glm::vec2(4, 4)
                                                           : glm::vec2(0.25f, 0.75f);
      EXPECT_EQ(t[i].uv[k], expected) << i << " " << k;
    }
  }
  EXPECT_FALSE(t[6].has_uvs);
  for (const glm::vec2& uv : t[6].uv) EXPECT_EQ(uv, glm::vec2(0.0f));
}

TEST(TexturesVt, BadVtFailsNamingFileAndLine) {
  const std::pair<std::string, std::vector<std::string>> cases[] = {
      {"vt nan 0\n", {"bad.obj:4:", "texture coordinate 'nan' is not finite"}},
      {"vt 0 1e39\n", {"bad.obj:4:", "'1e39' is not finite"}},
      {"vt 0.5 abc\n", {"bad.obj:4:", "texture coordinate 'abc' is not a number"}},
      {"vt \n", {"bad.obj:4:", "texture coordinate needs u"}},
      {"vt 0 0\nf 1/2 2/1 3/1\n", {"bad.obj:5:", "texture index 2 is out of range"}},
      {"f 1/1 2/1 3/1\nvt 0 0\n", {"bad.obj:4:", "texture index 1 is out of range"}},
      {"vt 0 0\nf 1/0 2/1 3/1\n", {"bad.obj:5:", "texture index 0"}},
      {"vt 0 0\nf 1/-2 2/1 3/1\n", {"bad.obj:5:", "texture index -2 is out of range"}},
      {"vt 0 0\nf 1/x 2/1 3/1\n", {"bad.obj:5:", "not an integer"}},
  };
  for (const auto& [tail, fragments] : cases) {
    expect_error(
        [&] {
          Scene scene;
          Warnings w;
          load_obj_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n" + tail, "", "bad.obj", glm::mat4(1.0f), scene,
                        w);
        },
        fragments, tail);
  }
}

// --- Environment --------------------------------------------------------------------------------

SceneFile parse_with(const std::string& json_tail, const std::filesystem::path& source) {
  return parse_scene_json(R"({"objs": [{"path": "a.obj"}], )" + json_tail + "}", source);
}

TEST(EnvironmentJson, BothFormsParse) {
  SceneFile map =
      parse_with(R"("environment": {"path": "sky/sunset.exr", "strength": 2.5})", "/s/scene.json");
  ASSERT_TRUE(map.environment.has_value());
  EXPECT_EQ(map.environment->kind, Environment::Kind::map);
  EXPECT_EQ(map.environment->path, std::filesystem::path("/s/sky/sunset.exr"));
  EXPECT_EQ(map.environment->strength, 2.5f);
  EXPECT_EQ(map.environment->origin, "/s/scene.json: \"environment.path\"");
  SceneFile absolute = parse_with(R"("environment": {"path": "/maps/x.hdr"})", "/s/scene.json");
  EXPECT_EQ(absolute.environment->path, std::filesystem::path("/maps/x.hdr"));
  EXPECT_EQ(absolute.environment->strength, 1.0f);

  SceneFile constant = parse_with(R"("environment": {"radiance": [0.1, 0.2, 0.3]})", "/s/c.json");
  ASSERT_TRUE(constant.environment.has_value());
  EXPECT_EQ(constant.environment->kind, Environment::Kind::constant);
  EXPECT_EQ(constant.environment->radiance, glm::vec3(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(constant.environment->strength, 1.0f);
  Warnings w;
  Environment env = load_environment(*constant.environment, read_texture_image, w);
  EXPECT_EQ(env.kind, Environment::Kind::constant);
  EXPECT_EQ(env.radiance, glm::vec3(0.1f, 0.2f, 0.3f));
  EXPECT_EQ(parse_with(R"("environment": {"radiance": [1, 1, 1], "strength": 0})", "/s/c.json")
                .environment->strength,
            0.0f);
  EXPECT_FALSE(parse_with(R"("spp": 1)", "/s/c.json").environment.has_value());
}

TEST(EnvironmentJson, BadValuesFailNamingTheKey) {
  const std::pair<std::string, std::string> cases[] = {
      {R"("environment": "sky.exr")", "\"environment\" must be an object"},
      {R"("environment": {"path": "sky.exr", "intensity": 2})",
       "\"environment.intensity\" is not a known key (known: path, radiance, strength)"},
      {R"("environment": {"path": 3})", "\"environment.path\" must be a string"},
      {R"("environment": {"path": ""})", "\"environment.path\" must not be empty"},
      {R"("environment": {"radiance": [1, -1, 1]})",
       "\"environment.radiance\" must be non-negative"},
      {R"("environment": {"radiance": [1, 1]})", "\"environment.radiance\" must be an array"},
      {R"("environment": {"radiance": [1e39, 1, 1]})", "\"environment.radiance\" must be finite"},
      {R"("environment": {"radiance": [1, 1, 1], "strength": -1})",
       "\"environment.strength\" must be non-negative"},
      {R"("environment": {"path": "a.exr", "strength": "bright"})",
       "\"environment.strength\" must be a number"},
      {R"("environment": {"path": "a.exr", "strength": 1e39})",
       "\"environment.strength\" must be finite"},
      {R"("environment": {"path": "a.exr", "radiance": [1, 1, 1]})",
       "\"environment\" gives both \"path\" and \"radiance\""},
      {R"("environment": {"strength": 2})", "\"environment\" needs \"path\""},
      {R"("environment_sampling": 1)", "\"environment_sampling\" must be a string"},
  };
  // The settings' keys are checked when the scene file's settings are resolved (overrides_from).
  for (const auto& [json, message] : cases) {
    expect_error([&] { overrides_from(parse_with(json, "/s/x.json").settings); },
                 {"/s/x.json: " + message}, json);
  }
}

// A scene file with an environment map written beside it, loaded.
Scene load_with_map(const std::filesystem::path& dir, const std::vector<float>& rgb, int width,
                    Warnings& w) {
  write_exr(dir / "maps/sky.exr", width, static_cast<int>(rgb.size() / 3) / width, rgb);
  write_text(dir / "a.obj", kTriangle + "f 1 2 3\n");
  write_text(dir / "scene.json",
             R"({"objs": [{"path": "a.obj"}], "environment": {"path": "maps/sky.exr"}})");
  return load_scene(read_scene_file(dir / "scene.json"), w);
}

TEST(EnvironmentMap, LoadsAsLinearFloat) {
  auto d = temp_dir("env_map");
  Warnings w;
  Scene scene = load_with_map(d, {0.5f, 1.0f, 2.0f, 100.0f, 0.0f, 0.25f}, 2, w);
  EXPECT_TRUE(w.messages.empty()) << joined(w);
  const Environment& env = scene.environment;
  EXPECT_EQ(env.kind, Environment::Kind::map);
  EXPECT_EQ(env.strength, 1.0f);
  EXPECT_EQ(env.image.width, 2);
  EXPECT_EQ(env.image.height, 1);
  EXPECT_EQ(env.image.rgb, (std::vector<float>{0.5f, 1.0f, 2.0f, 100.0f, 0.0f, 0.25f}));
  EXPECT_EQ(env.image.path, d / "maps/sky.exr");
}

TEST(EnvironmentMap, ErrorsNameTheFileKeyAndTexel) {
  auto d = temp_dir("env_errors");
  write_text(d / "a.obj", kTriangle + "f 1 2 3\n");
  const std::string json = (d / "scene.json").string();
  auto load = [&](const std::string& path) {
    write_text(d / "scene.json",
               R"({"objs": [{"path": "a.obj"}], "environment": {"path": ")" + path + R"("}})");
    Warnings w;
    return load_scene(read_scene_file(d / "scene.json"), w);
  };
  expect_error([&] { load("missing.exr"); },
               {json + ": \"environment.path\": " + (d / "missing.exr").string(), "file not found"},
               "missing");
  write_text(d / "corrupt.exr", "v/1\x01 definitely not an OpenEXR file");
  expect_error([&] { load("corrupt.exr"); }, {"\"environment.path\"", "corrupt.exr", "cannot read"},
               "corrupt");
  write_exr(d / "negative.exr", 2, 2, {1, 1, 1, 1, -0.5f, 1, 1, 1, 1, 1, 1, 1});
  expect_error([&] { load("negative.exr"); },
               {"\"environment.path\"", "negative.exr", "texel (1, 0) channel G is -0.5",
                "must be non-negative"},
               "negative");
  write_exr(d / "inf.exr", 2, 2, {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, INFINITY});
  expect_error([&] { load("inf.exr"); }, {"inf.exr", "texel (1, 1) channel B is inf", "finite"},
               "inf");
  write_exr(d / "nan.exr", 1, 1, {NAN, 1, 1});
  expect_error([&] { load("nan.exr"); }, {"nan.exr", "texel (0, 0) channel R is nan"}, "nan");
}

// Real HDR files carry a few tiny negative values from their filtering: clamped, with a warning.
TEST(EnvironmentMap, NegligibleNegativeValuesAreClampedWithAWarning) {
  auto d = temp_dir("env_clamp");
  std::vector<float> rgb(64 * 32 * 3, 0.5f);
  rgb[3 * (64 * 5 + 7) + 2] = -1e-4f;
  Warnings w;
  Scene scene = load_with_map(d, rgb, 64, w);
  EXPECT_NE(joined(w).find("1 slightly negative values (the most negative texel (7, 5) channel B "
                           "is -0.0001) are taken as 0"),
            std::string::npos)
      << joined(w);
  for (float v : scene.environment.image.rgb) ASSERT_GE(v, 0.0f);
  EXPECT_EQ(scene.environment.image.rgb[3 * (64 * 5 + 7) + 2], 0.0f);
}

TEST(EnvironmentOption, ValuesOfTheCommandLine) {
  EnvironmentSpec grey = parse_environment_option("2", "--environment");
  EXPECT_EQ(grey.kind, Environment::Kind::constant);
  EXPECT_EQ(grey.radiance, glm::vec3(2.0f));
  EXPECT_EQ(grey.strength, 1.0f);
  EnvironmentSpec rgb = parse_environment_option("0.1,0.2,3e-1", "--environment");
  EXPECT_EQ(rgb.kind, Environment::Kind::constant);
  EXPECT_EQ(rgb.radiance, glm::vec3(0.1f, 0.2f, 0.3f));
  EnvironmentSpec map = parse_environment_option("maps/sky.exr", "--environment");
  EXPECT_EQ(map.kind, Environment::Kind::map);
  EXPECT_EQ(map.path, std::filesystem::path("maps/sky.exr"));
  EXPECT_EQ(map.origin, "--environment");
  EXPECT_EQ(parse_environment_option("./2", "--environment").kind, Environment::Kind::map);
  EXPECT_EQ(parse_environment_option("1,sky.exr", "--environment").kind, Environment::Kind::map);
  const std::pair<std::string, std::string> bad[] = {
      {"1,2", "--environment 1,2: give one number (a grey radiance) or three (r,g,b), not 2"},
      {"1,2,3,4", "not 4"},
      {"-1", "--environment -1: the radiance must be finite and non-negative"},
      {"1,nan,1", "finite and non-negative"},
      {"inf", "finite and non-negative"},
      {"1e39", "finite and non-negative"},
      {"", "--environment: needs a file, a number or r,g,b"},
  };
  for (const auto& [value, message] : bad) {
    expect_error([&] { parse_environment_option(value, "--environment"); }, {message}, value);
  }
  EXPECT_NO_THROW(check_environment_strength(0.0f, "--environment-strength"));
  EXPECT_NO_THROW(check_environment_strength(3.0f, "--environment-strength"));
  expect_error([&] { check_environment_strength(-1.0f, "--environment-strength"); },
               {"--environment-strength -1: the environment strength must be finite and "
                "non-negative"},
               "-1");
  expect_error([&] { check_environment_strength(NAN, "--environment-strength"); },
               {"--environment-strength nan"}, "nan");
  EnvironmentSpec missing = parse_environment_option("/nonexistent/sky.exr", "--environment");
  Warnings w;
  expect_error([&] { load_environment(missing, read_texture_image, w); },
               {"--environment: /nonexistent/sky.exr: file not found"}, "missing");
}

// --- Settings -------------------------------------------------------------------------------

TEST(EnvironmentSamplingSetting, ParsesAndKeysTheCheckpoint) {
  EXPECT_EQ(parse_enum<EnvironmentSampling>("importance", "x"), EnvironmentSampling::importance);
  EXPECT_EQ(parse_enum<EnvironmentSampling>("uniform", "x"), EnvironmentSampling::uniform);
  EXPECT_STREQ(to_string(EnvironmentSampling::importance), "importance");
  EXPECT_STREQ(to_string(EnvironmentSampling::uniform), "uniform");
  EXPECT_EQ(static_cast<int>(EnvironmentSampling::uniform), SWELL_ENV_SAMPLING_UNIFORM);
  EXPECT_EQ(RenderSettings{}.environment_sampling, EnvironmentSampling::importance);
  expect_error([] { parse_enum<EnvironmentSampling>("cosine", "--environment-sampling"); },
               {"--environment-sampling: unknown environment sampling 'cosine' (expected "
                "importance or uniform)"},
               "cosine");

  SceneFile f = parse_with(R"("environment_sampling": "uniform")", "/s/scene.json");
  EXPECT_EQ(f.settings.values["environment_sampling"], "uniform");
  RenderSettings s;
  overrides_from(f.settings).apply_to(s);
  EXPECT_EQ(s.environment_sampling, EnvironmentSampling::uniform);
  f.settings.values["environment_sampling"] = "stratified";
  expect_error([&] { overrides_from(f.settings); },
               {"/s/scene.json: \"environment_sampling\": unknown environment sampling "
                "'stratified'"},
               "stratified");

  // A checkpoint of one strategy does not resume the other; nor of one sky another.
  Scene scene;
  scene.materials.push_back(SceneMaterial{"m"});
  scene.triangles.push_back(Triangle{{glm::vec3(0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)}, 0});
  Camera camera;
  RenderSettings importance, uniform;
  uniform.environment_sampling = EnvironmentSampling::uniform;
  EXPECT_NE(render_identity(importance, camera, scene), render_identity(uniform, camera, scene));
  EXPECT_EQ(render_identity(importance, camera, scene)["environment_sampling"], "importance");
  Scene sky = scene;
  sky.environment.kind = Environment::Kind::constant;
  EXPECT_NE(render_identity(importance, camera, scene)["environment"],
            render_identity(importance, camera, sky)["environment"]);
  Scene brighter = sky;
  brighter.environment.strength = 2.0f;
  EXPECT_NE(render_identity(importance, camera, sky)["environment"],
            render_identity(importance, camera, brighter)["environment"]);
}

// --- The reference scene ------------------------------------------------------------------------

TEST(StudioSunset, ReferenceSceneLoads) {
  SWELL_REQUIRE_SHARED("reference/studio-sunset/scene.json");
  SWELL_REQUIRE_SHARED("envmaps/sunset.exr");
  SWELL_REQUIRE_SHARED("scenes/studio/checker.png");
  SWELL_REQUIRE_SHARED("scenes/stanford-bunny/stanford-bunny.obj");
  Warnings w;
  SceneFile f = read_scene_file(test::shared_dir() / "reference/studio-sunset/scene.json");
  Scene scene = load_scene(f, w);
  // The only warning: sunset.exr's few tiny negative values, clamped.
  for (const std::string& m : w.messages) {
    EXPECT_NE(m.find("sunset.exr: 5 slightly negative values"), std::string::npos) << m;
  }
  const Environment& env = scene.environment;
  EXPECT_EQ(env.kind, Environment::Kind::map);
  EXPECT_EQ(env.strength, 1.0f);
  EXPECT_EQ(env.image.width, 1024);
  EXPECT_EQ(env.image.height, 512);
  EXPECT_EQ(scene.emissive_triangle_count(), 0u);
  // The ground's checker, decoded: its top-left texel is the blue square (40, 90, 200).
  ASSERT_EQ(scene.textures.size(), 1u);
  const TextureImage& checker = scene.textures[0];
  EXPECT_EQ(checker.path.filename(), "checker.png");
  EXPECT_EQ(checker.width, 256);
  EXPECT_EQ(checker.height, 256);
  EXPECT_NEAR(checker.texel(0).x, decode8(40), 1e-6);
  EXPECT_NEAR(checker.texel(0).y, decode8(90), 1e-6);
  EXPECT_NEAR(checker.texel(0).z, decode8(200), 1e-6);
  const SceneMaterial& ground =
      scene.materials[static_cast<size_t>(scene.find_or_add_material("ground"))];
  EXPECT_EQ(ground.diffuse_texture.image, 0);
  EXPECT_EQ(ground.diffuse, glm::vec3(1.0f));
  const SceneMaterial& bunny =
      scene.materials[static_cast<size_t>(scene.find_or_add_material("bunny"))];
  EXPECT_EQ(bunny.diffuse, glm::vec3(0.8f));
  EXPECT_EQ(bunny.diffuse_texture.image, -1);
  // The ground quad's uvs run 0..4 over its 8 x 8 (v = 0 at z = +4, the near edge); the spheres
  // have uvs; the bunny has none.
  size_t with_uvs = 0, ground_triangles = 0;
  for (const Triangle& t : scene.triangles) {
    with_uvs += t.has_uvs;
    if (scene.materials[static_cast<size_t>(t.material)].name != "ground") continue;
    ++ground_triangles;
    ASSERT_TRUE(t.has_uvs);
    for (int k = 0; k < 3; ++k) {
      EXPECT_FLOAT_EQ(t.uv[k].x, (t.v[k].x + 4.0f) / 2.0f) << k;
      EXPECT_FLOAT_EQ(t.uv[k].y, (4.0f - t.v[k].z) / 2.0f) << k;
    }
  }
  EXPECT_EQ(ground_triangles, 2u);
  EXPECT_GT(with_uvs, 2u) << "the spheres' vt";
  EXPECT_LT(with_uvs, scene.triangles.size()) << "the bunny has no vt";
}

}  // namespace
}  // namespace swell

namespace swell {
namespace {

// --- Rendering a texture --------------------------------------------------------------------

// A quad in z = 0 spanning [-1, 1]^2, vt from (0, 0) to (2, 2), so a 2x2 texture repeats twice
// across it: four cells of 0.5 x 0.5 per axis. Lit by a constant white sky and found by BSDF
// sampling only, a Lambertian plane of albedo a sends exactly a back along every path (the sky
// fills its hemisphere), so each pixel is the texture's value where its rays land. Checked at
// the pixel nearest each cell's centre, where bilinear filtering returns the texel:
//   - a v flip swaps the top and bottom rows (vt's v = 0 is the image's bottom row);
//   - a missing sRGB decode gives 128 / 255 = 0.502 instead of 0.2159;
//   - clamping instead of repeating gives the right half the texture's right column only.
TEST(TexturesRender, CatchesAFlipAMissingDecodeAndTheWrongWrap) {
  auto d = temp_dir("render");
  // Image rows, top first: A B / C D.
  const unsigned char A[3] = {128, 0, 0}, B[3] = {0, 128, 0}, C[3] = {0, 0, 128},
                      D[3] = {128, 128, 128};
  std::vector<unsigned char> rgb;
  for (const unsigned char* t : {A, B, C, D}) rgb.insert(rgb.end(), t, t + 3);
  write_png8(d / "tex.png", 2, 2, rgb);
  write_text(d / "quad.mtl", "newmtl tex\nKd 1 1 1\nmap_Kd tex.png\n");
  write_text(d / "quad.obj",
             "mtllib quad.mtl\nusemtl tex\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
             "vt 0 0\nvt 2 0\nvt 2 2\nvt 0 2\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n");
  Warnings warnings;
  Scene scene = load_scene(read_scene_file(d / "quad.obj"), warnings);
  ASSERT_EQ(scene.textures.size(), 1u) << joined(warnings);
  scene.environment.kind = Environment::Kind::constant;
  scene.environment.radiance = glm::vec3(1.0f);
  Camera camera;
  camera.position = {0.0f, 0.0f, 3.0f};
  camera.look_at = {0.0f, 0.0f, 0.0f};
  camera.fov_degrees = 45.0f;
  RenderSettings s;
  s.width = s.height = 128;
  s.spp = 4;
  s.lights = LightStrategy::bsdf;
  Film film = test::render(test::default_device(), scene, s, camera).film;
  std::vector<float> image = film.mean_rgb();
  const double half = 3.0 * std::tan(22.5 * 3.14159265358979 / 180.0);  // half the view at z = 0
  auto pixel_at = [&](double x, double y) {
    int px = static_cast<int>((0.5 + x / (2.0 * half)) * s.width);
    int py = static_cast<int>((0.5 - y / (2.0 * half)) * s.height);
    const float* p = &image[(static_cast<size_t>(py) * s.width + px) * 3];
    return std::array<double, 3>{p[0], p[1], p[2]};
  };
  const double lit = decode8(128);
  const double centres[4] = {-0.75, -0.25, 0.25, 0.75};
  for (int j = 0; j < 4; ++j) {    // quad rows, bottom (y = -0.75) first
    for (int i = 0; i < 4; ++i) {  // quad columns, left first
      // u = x + 1 and v = y + 1: column i % 2 of the image; v's cell j is image row 1 - j % 2.
      const unsigned char* texel = (j % 2 == 0) ? (i % 2 == 0 ? C : D) : (i % 2 == 0 ? A : B);
      std::array<double, 3> got = pixel_at(centres[i], centres[j]);
      for (int c = 0; c < 3; ++c) {
        // Within 0.02: a pixel's footprint reaches 0.04 texels from the centre, into the
        // neighbours' share of the bilinear filter.
        EXPECT_NEAR(got[c], texel[c] ? lit : 0.0, 0.02)
            << "cell (" << i << ", " << j << "), channel " << c;
      }
    }
  }
}

}  // namespace
}  // namespace swell
