#include "scene/texture.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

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

TextureImage texture_image_of(const std::filesystem::path& path, Image image) {
  TextureImage t;
  t.path = path;
  t.width = image.width;
  t.height = image.height;
  t.rgb = std::move(image.pixels);
  return t;
}

}  // namespace

TextureImage read_texture_image(const std::filesystem::path& path) {
  return texture_image_of(path, read_linear_rgb(path));
}

TextureImage read_data_texture_image(const std::filesystem::path& path) {
  return texture_image_of(path, read_linear_rgb(path, false));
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
                Warnings& warnings, const ImageReader& read) {
  const std::filesystem::path id = identity_of(path);
  for (size_t i = 0; i < scene.textures.size(); ++i) {
    if (identity_of(scene.textures[i].path) == id) return static_cast<int>(i);
  }
  const std::string fallback = "; the material uses its diffuse colour alone";
  TextureImage image;
  try {
    image = read(path);
  } catch (const Error& e) {
    warnings.add(where + ": " + e.what() + fallback);
    return -1;
  }
  // read_texture_image gives width * height texels; this guards against other readers.
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<size_t>(image.width) * image.height * 3) {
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

}  // namespace swell
