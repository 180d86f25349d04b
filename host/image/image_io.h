// Image files, all through OpenImageIO.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace swell {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<float> pixels;               // row-major, top row first, `channels` floats per pixel
  std::vector<std::string> channel_names;  // as the file names them (R, G, B, A, ...)
  int alpha_channel = -1;                  // index of the alpha channel, -1 if none
  float at(int x, int y, int c) const {
    return pixels[(static_cast<size_t>(y) * width + x) * channels + c];
  }
};

// Whether the extension stores linear float data (.exr, .hdr, .pfm, .tif); other formats get
// 8-bit sRGB.
bool is_float_format(const std::filesystem::path& path);

// Throws swell::Error, naming the path, when OIIO cannot write its format, or when it cannot take
// an output (check_output_file: a folder, a device, a missing or read-only folder). Meant to run
// before a long render.
void check_output_path(const std::string& option, const std::filesystem::path& path);

// Writes linear RGB radiance: float formats as they are, 8-bit formats clamped to [0, 1] and
// encoded with the sRGB transfer function (IEC 61966-2-1), as Cycles' "Standard" view does.
// Encoded in memory, then written whole or not at all (write_file_atomically).
void write_image(const std::filesystem::path& path, const Image& image);

// Reads any image OIIO reads, as float. Throws swell::Error naming the file on failure.
Image read_image(const std::filesystem::path& path);

// Reads an image as linear RGB for a texture or an environment map: `channels` 3, top row first.
// Integer formats (8- or 16-bit PNG, JPEG, TGA, TIFF, ...) hold sRGB-encoded values and are decoded
// per texel with the exact IEC 61966-2-1 function (srgb_to_linear); float formats (EXR, HDR, float
// TIFF) are linear and kept as they are. One colour channel (grey, with or without alpha) is copied
// to R, G and B; alpha and any channel past the third are dropped. Throws swell::Error naming the
// file when it is missing, a folder, not an image OIIO reads, truncated or corrupt, or too large.
Image read_linear_rgb(const std::filesystem::path& path);

// The sRGB transfer function of a linear value in [0, 1].
float linear_to_srgb(float v);

// Its inverse, IEC 61966-2-1's decoding of an encoded value in [0, 1]: v / 12.92 up to 0.04045,
// ((v + 0.055) / 1.055)^2.4 above (not gamma 2.2, which is 30% off near black).
float srgb_to_linear(float v);

}  // namespace swell
