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

// Throws swell::Error, naming the path, when OIIO cannot write its format or its folder does not
// exist or is not writable. Meant to run before a long render.
void check_output_path(const std::filesystem::path& path);

// Writes linear RGB radiance: float formats as they are, 8-bit formats clamped to [0, 1] and
// encoded with the sRGB transfer function (IEC 61966-2-1), as Cycles' "Standard" view does.
void write_image(const std::filesystem::path& path, const Image& image);

// Reads any image OIIO reads, as float. Throws swell::Error naming the file on failure.
Image read_image(const std::filesystem::path& path);

// The sRGB transfer function of a linear value in [0, 1].
float linear_to_srgb(float v);

}  // namespace swell
