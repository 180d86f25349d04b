#include "scene/texture.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/memory.h"
#include "image/image_io.h"

namespace swell {
namespace {

// One spelling for every path to a file ("a/../b.png" and "b.png" are one texture); the path as
// written where the file does not exist, since no texture is read from it anyway.
std::filesystem::path identity_of(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::path p = std::filesystem::weakly_canonical(path, ec);
  return ec ? path.lexically_normal() : p;
}

}  // namespace

TexelWords::TexelWords(std::vector<uint32_t> words) : size_(words.size()) {
  if (words.empty()) return;
  auto own = std::make_shared<const std::vector<uint32_t>>(std::move(words));
  block_ = std::shared_ptr<const uint32_t>(own, own->data());
}

bool TexelWords::operator==(const TexelWords& other) const {
  return std::equal(begin(), end(), other.begin(), other.end());
}

bool TextureImage::has_texels() const {
  const size_t n =
      static_cast<size_t>(std::max(width, 0)) * static_cast<size_t>(std::max(height, 0));
  if (n == 0) return false;
  if (!is_8bit()) return rgb.size() == n * 3;
  return rgba8.size() == (is_grey8() ? (n + 3) / 4 : n) && rgb.empty();
}

glm::vec4 TextureImage::texel(size_t i) const {
  if (is_8bit()) {
    const std::vector<float>& decode = texel_decode_table();
    uint32_t w = rgba8[is_grey8() ? i / 4 : i];
    if (is_grey8()) {  // the word of its RGBA codes, as the kernels make it (textures.h)
      const uint32_t g = w >> (i % 4 * 8) & 255u;
      w = g | g << 8 | g << 16 | (layout == Layout8::grey_coverage ? g : 255u) << 24;
    }
    const size_t base = encoding == Encoding::srgb ? 0 : 256;
    return {decode[base + (w & 255u)], decode[base + (w >> 8 & 255u)],
            decode[base + (w >> 16 & 255u)], decode[256 + (w >> 24)]};
  }
  return {rgb[i * 3], rgb[i * 3 + 1], rgb[i * 3 + 2], i < alpha.size() ? alpha[i] : 1.0f};
}

bool TextureImage::has_partial_alpha() const {
  if (is_8bit() && layout == Layout8::grey) return false;
  if (is_8bit() && layout == Layout8::grey_coverage) {
    const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
    for (size_t i = 0; i < n; ++i) {
      if (texel(i).w < 1.0f) return true;  // texel() unpacks the grey code
    }
    return false;
  }
  if (is_8bit()) {
    return std::any_of(rgba8.begin(), rgba8.end(), [](uint32_t w) { return w >> 24 != 255u; });
  }
  return !alpha.empty();
}

TextureImage float_texels(const TextureImage& image) {
  if (!image.is_8bit()) return image;
  TextureImage t;
  t.path = image.path;
  t.width = image.width;
  t.height = image.height;
  t.has_alpha_channel = image.has_alpha_channel;
  const size_t n = static_cast<size_t>(image.width) * static_cast<size_t>(image.height);
  t.rgb.resize(n * 3);
  bool partial = false;
  for (size_t i = 0; i < n; ++i) {
    const glm::vec4 v = image.texel(i);
    t.rgb[i * 3] = v.x;
    t.rgb[i * 3 + 1] = v.y;
    t.rgb[i * 3 + 2] = v.z;
    partial = partial || v.w != 1.0f;
  }
  if (partial) {
    t.alpha.resize(n);
    for (size_t i = 0; i < n; ++i) t.alpha[i] = image.texel(i).w;
  }
  return t;
}

void pack_texels8(Scene& scene) {
  size_t words = 0;
  for (const TextureImage& t : scene.textures) words += t.rgba8.size();
  if (words == 0) return;
  // Not value-initialised: a page of the block takes memory only once an image is copied into
  // it, and each image's own block is handed back as soon as it is copied, so packing holds
  // about one image more than the images do (not twice them).
  PageAlignedAllocator<uint32_t> allocator;
  uint32_t* words_ptr = allocating("the textures' texels", words * sizeof(uint32_t),
                                   [&] { return allocator.allocate(words); });
  const std::shared_ptr<uint32_t> block(
      words_ptr, [allocator, words](uint32_t* p) mutable { allocator.deallocate(p, words); });
  size_t offset = 0;
  for (TextureImage& t : scene.textures) {
    if (t.rgba8.empty()) continue;
    std::copy(t.rgba8.begin(), t.rgba8.end(), block.get() + offset);
    t.rgba8 = TexelWords(block, offset, t.rgba8.size());
    offset += t.rgba8.size();
    return_free_memory();
  }
}

TextureImage texture_image_from(Image&& image, const std::filesystem::path& path, bool srgb) {
  TextureImage t;
  t.path = path;
  t.width = image.width;
  t.height = image.height;
  if (!image.rgba8.empty()) {
    t.rgba8 = TexelWords(std::move(image.rgba8));
    if (image.grey8) t.layout = TextureImage::Layout8::grey;
    t.encoding = srgb ? TextureImage::Encoding::srgb : TextureImage::Encoding::linear;
    t.has_alpha_channel = image.alpha_channel >= 0;
    return t;
  }
  t.rgb = std::move(image.pixels);
  t.has_alpha_channel = !image.alpha.empty();
  if (std::any_of(image.alpha.begin(), image.alpha.end(), [](float a) { return a != 1.0f; })) {
    t.alpha = std::move(image.alpha);
  }
  return t;
}

TextureImage read_texture_image(const std::filesystem::path& path) {
  return texture_image_from(read_texels(path), path);
}

TextureImage read_texture_data(const std::filesystem::path& path) {
  return texture_image_from(read_texels(path, false), path, false);
}

int add_coverage_texture(Scene& scene, int image) {
  if (image < 0) return -1;
  const TextureImage& source = scene.textures.at(static_cast<size_t>(image));
  if (source.has_alpha_channel) return image;  // its alpha channel is the coverage
  // A grey mask: its R as alpha, in an image of its own (named apart from the colour texture).
  std::filesystem::path path = source.path;
  path += "#coverage";
  for (size_t i = 0; i < scene.textures.size(); ++i) {
    if (scene.textures[i].path == path) return static_cast<int>(i);
  }
  TextureImage t;
  t.path = path;
  t.width = source.width;
  t.height = source.height;
  t.has_alpha_channel = true;
  if (source.is_grey8()) {
    // The same codes, read as coverage too (SWELL_TEXELS_GREY_COVERAGE_*).
    t.rgba8 = TexelWords(std::vector<uint32_t>(source.rgba8.begin(), source.rgba8.end()));
    t.layout = TextureImage::Layout8::grey_coverage;
    t.encoding = source.encoding;
    scene.textures.push_back(std::move(t));
    return static_cast<int>(scene.textures.size() - 1);
  }
  if (source.is_8bit()) {
    // R's code as the alpha code: a mask's grey levels are coverage, as an alpha channel's are
    // (linear; the RGB stays as the file has it).
    std::vector<uint32_t> words(source.rgba8.begin(), source.rgba8.end());
    for (uint32_t& w : words) w = (w & 0x00FFFFFFu) | (w & 255u) << 24;
    t.rgba8 = TexelWords(std::move(words));
    t.encoding = source.encoding;
    scene.textures.push_back(std::move(t));
    return static_cast<int>(scene.textures.size() - 1);
  }
  t.rgb = source.rgb;
  t.alpha.resize(static_cast<size_t>(t.width) * t.height);
  for (size_t p = 0; p < t.alpha.size(); ++p) t.alpha[p] = std::clamp(t.rgb[p * 3], 0.0f, 1.0f);
  scene.textures.push_back(std::move(t));
  return static_cast<int>(scene.textures.size() - 1);
}

namespace {

std::string describe_texel(const TextureImage& image, size_t i) {
  static const char* const kChannel[3] = {"R", "G", "B"};
  const size_t texel = i / 3;
  char value[32];
  std::snprintf(value, sizeof value, "%g", static_cast<double>(image.rgb[i]));
  return "texel (" + std::to_string(texel % static_cast<size_t>(image.width)) + ", " +
         std::to_string(texel / static_cast<size_t>(image.width)) + ") channel " + kChannel[i % 3] +
         " is " + value;
}

}  // namespace

TexelReport check_texels(const TextureImage& image) {
  TexelReport r;
  size_t most_negative = 0;
  for (size_t i = 0; i < image.rgb.size(); ++i) {
    const float v = image.rgb[i];
    if (!std::isfinite(v)) {
      if (r.non_finite.empty()) r.non_finite = describe_texel(image, i);
    } else if (v < 0.0f) {
      if (r.negative == 0 || v < image.rgb[most_negative]) most_negative = i;
      ++r.negative;
      r.negative_sum -= v;
    } else {
      r.positive_sum += v;
    }
  }
  if (r.negative > 0) r.most_negative = describe_texel(image, most_negative);
  return r;
}

void clamp_negative_texels(TextureImage& image) {
  for (float& v : image.rgb) v = std::max(v, 0.0f);
}

int add_texture(Scene& scene, const std::filesystem::path& path, const std::string& where,
                Warnings& warnings, const ImageReader& read, const std::string& without) {
  const std::filesystem::path id = identity_of(path);
  for (size_t i = 0; i < scene.textures.size(); ++i) {
    if (identity_of(scene.textures[i].path) == id) return static_cast<int>(i);
  }
  const std::string fallback = "; " + without;
  TextureImage image;
  try {
    image = read(path);
  } catch (const Error& e) {
    warnings.add(where + ": " + e.what() + fallback);
    return -1;
  }
  // read_texture_image gives width * height texels; this guards against other readers.
  if (!image.has_texels()) {
    warnings.add(where + ": " + path.string() + ": the image has no texels" + fallback);
    return -1;
  }
  const TexelReport texels = check_texels(image);
  if (!texels.non_finite.empty()) {
    warnings.add(where + ": " + path.string() + ": " + texels.non_finite +
                 " (a texture must be finite)" + fallback);
    return -1;
  }
  if (texels.negative > 0) {
    if (!texels.negatives_negligible()) {
      warnings.add(where + ": " + path.string() + ": " + std::to_string(texels.negative) +
                   " negative values, the most negative " + texels.most_negative +
                   " (a texture must be non-negative)" + fallback);
      return -1;
    }
    warnings.add(where + ": " + path.string() + ": " + std::to_string(texels.negative) +
                 " slightly negative values (the most negative " + texels.most_negative +
                 ") are taken as 0");
    clamp_negative_texels(image);
  }
  image.path = path;
  scene.textures.push_back(std::move(image));
  return static_cast<int>(scene.textures.size() - 1);
}

int add_data_texture(Scene& scene, const std::filesystem::path& path, const std::string& where,
                     Warnings& warnings, const ImageReader& read_data, const std::string& without) {
  std::filesystem::path data = path;
  data += "#linear";
  return add_texture(
      scene, data, where, warnings,
      [&](const std::filesystem::path&) {
        TextureImage t = read_data(path);
        t.path = data;
        return t;
      },
      without);
}

}  // namespace swell
