// Texture images of the scene: read through OpenImageIO once per file, texels checked.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include "core/error.h"
#include "scene/scene.h"

namespace swell {

// Reads an image file as a TextureImage: an 8-bit file as its sRGB codes (TextureImage::rgba8),
// others in linear RGB (image_io.h, read_linear_rgb: integer formats are sRGB and decoded, float
// formats are linear). Throws swell::Error naming the file.
TextureImage read_texture_image(const std::filesystem::path& path);

// The TextureImage of a decoded image (image_io.h): its 8-bit codes (RGB sRGB-encoded if `srgb`,
// else data), or its RGB and its alpha channel where it has one that is not all 1.
struct Image;
TextureImage texture_image_from(Image&& image, const std::filesystem::path& path, bool srgb = true);

// The image at scene.textures[image] with its coverage taken from its alpha channel where it has
// one, else from its R (a grey mask: MTL map_d), added to scene.textures once per image; returns
// its index, or -1 for -1. (docs/materials-and-textures.md, "Alpha".)
int add_coverage_texture(Scene& scene, int image);
// The same for a texture of data, not colours (MTL map_Pr, map_Pm): integer codes are linear
// (8-bit ones kept as codes, TextureImage::Encoding::linear), float formats as they are.
TextureImage read_texture_data(const std::filesystem::path& path);

// Moves the words of every 8-bit texture image of `scene` into one page-aligned block, in the
// order of scene.textures, each image's own block freed as soon as it is copied, so that the
// largest part of a textured scene is in memory once: a CPU device reads the block in place
// (device_scene.cpp) where it would otherwise hold a copy of every image.
void pack_texels8(Scene& scene);

// How the loaders read image files (textures and environment maps): read_texture_image, unless a
// caller passes another (the fuzzers, which must not read files a random input names). It throws
// swell::Error naming the file when it cannot.
using ImageReader = std::function<TextureImage(const std::filesystem::path&)>;

// What check_texels finds in an image's values. Texels are named "texel (x, y) channel G is -0.5",
// x from the left, y from the top row, both from 0.
struct TexelReport {
  std::string non_finite;     // the first NaN or infinite value, or ""
  size_t negative = 0;        // how many values are negative
  std::string most_negative;  // the most negative value, or ""
  double negative_sum = 0.0;  // of the negative values' magnitudes
  double positive_sum = 0.0;
  // Whether the negative values are negligible: together at most 1e-3 of the positive ones. Real
  // HDR files have a few tiny negatives from their filtering (../shared/envmaps/sunset.exr has 5,
  // down to -3.4e-4 in a map of mean 0.46), which are clamped to 0; a map with substantial
  // negative values (signed data, a wrong format) is refused.
  bool negatives_negligible() const { return negative_sum <= 1e-3 * positive_sum; }
};
TexelReport check_texels(const TextureImage& image);

// Sets every negative value to 0.
void clamp_negative_texels(TextureImage& image);

// The index in scene.textures of the image at `path`, read with `read` the first time a material
// names that file (by any spelling of its path), so materials that share a file share one image.
// When it cannot be read, has a non-finite texel or substantial negative ones (TexelReport),
// warns "`where`: what is wrong; `without`" and returns -1 (`without` says what the material does
// without it: "the material uses its diffuse colour alone", "the material is opaque", ...)
// (TextureSlot::image's "none"); negligible negative values are clamped to 0, with a
// warning that counts them.
int add_texture(Scene& scene, const std::filesystem::path& path, const std::string& where,
                Warnings& warnings, const ImageReader& read,
                const std::string& without = "the material uses its diffuse colour alone");
// The same for a texture of data, not colours (MTL map_Pr, map_Pm, norm, map_bump, map_d; a
// scene file's alpha_texture), read by `read_data` (read_texture_data: integer codes scaled to
// [0, 1] without the sRGB decoding). The same file read as colours is another texture, so this
// one is named `path#linear`.
int add_data_texture(Scene& scene, const std::filesystem::path& path, const std::string& where,
                     Warnings& warnings, const ImageReader& read_data, const std::string& without);

}  // namespace swell
