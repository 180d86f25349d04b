// Image files, all through OpenImageIO.
#pragma once

#include <cstdint>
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
  // read_linear_rgb, decode_linear_rgb: the file's alpha channel, width * height values in [0, 1]
  // (linear: alpha is coverage, never sRGB-encoded), empty where the file has none.
  std::vector<float> alpha;
  // read_texels, decode_texels of an 8-bit file: its codes instead of `pixels` and `alpha`, one
  // word per texel, R | G << 8 | B << 16 | A << 24 (A 255 where the file has none), RGB still
  // sRGB-encoded when `srgb` was asked (texel_decode_table decodes them). A file of one channel
  // (grey, no alpha) has `grey8` set instead and one code per texel, four to a word: texel t in
  // byte t % 4 of word t / 4, from the low byte.
  std::vector<uint32_t> rgba8;
  bool grey8 = false;
  float at(int x, int y, int c) const {
    return pixels[(static_cast<size_t>(y) * width + x) * channels + c];
  }
};

// Image headers are trusted only this far. A file of a few hundred bytes can declare 16384 x 16384
// texels of 128 channels, and reading it as float would allocate 128 GiB before the pixels turn
// out to be missing; so every image read checks the declared size first (check_image_size) and
// refuses the file, naming it and the size, without reading a pixel.
//
// At most 64 channels: swell's images have at most four (RGBA), and 64 leaves room for EXR files
// with a few AOV layers while keeping a corrupt channel count from sizing anything.
inline constexpr int kMaxImageChannels = 64;
// At most 4 GiB of float pixels, counting at least three channels per texel since textures and
// environment maps keep an RGB float copy of a grey image: 16384 x 16384 RGBA float is exactly
// 4 GiB, so the largest common HDRIs (16K x 8K, with alpha) and any 16384^2 texture still load,
// and the reader's peak (the file's channels plus that RGB copy) is at most 8 GiB.
inline constexpr uint64_t kMaxImageBytes = uint64_t{4} << 30;

// Throws swell::Error "NAME: image declares ..." when an image of this declared size is over
// kMaxImageChannels or kMaxImageBytes (or has no pixels); exact for any int values.
void check_image_size(const std::string& name, int width, int height, int channels);

// Whether the extension stores linear float data (.exr, .hdr, .pfm, .tif); other formats get
// 8-bit sRGB.
bool is_float_format(const std::filesystem::path& path);

// Throws swell::Error, naming the path, when OIIO cannot write its format, or when it cannot take
// an output (check_output_file: a folder, a device, a missing or read-only folder). Meant to run
// before a long render.
void check_output_path(const std::string& option, const std::filesystem::path& path);

// Writes linear RGB radiance: float formats as they are, 8-bit formats clamped to [0, 1] and
// encoded with the sRGB transfer function (IEC 61966-2-1), as Cycles' "Standard" view does. A
// float format's channels are named by image.channel_names where it is not empty (OIIO's
// defaults, R, G, B, A, otherwise).
// Encoded in memory, then written whole or not at all (write_file_atomically).
void write_image(const std::filesystem::path& path, const Image& image);

// Reads any image OIIO reads, as float. Throws swell::Error naming the file on failure: when it is
// missing or not a regular file (core/file.h check_input_file), not an image OIIO reads, or over
// the limits of check_image_size.
Image read_image(const std::filesystem::path& path);

// Reads an image as linear RGB for a texture or an environment map: `channels` 3, top row first.
// Integer formats (8- or 16-bit PNG, JPEG, TGA, TIFF, ...) hold sRGB-encoded values and are decoded
// per texel with the exact IEC 61966-2-1 function (srgb_to_linear); float formats (EXR, HDR, float
// TIFF) are linear and kept as they are. One colour channel (grey, with or without alpha) is copied
// to R, G and B; alpha and any channel past the third are dropped. Throws swell::Error naming the
// file when it is missing, a folder or another non-regular file (a FIFO, a device), not an image
// OIIO reads, truncated or corrupt, or over the limits of check_image_size.
// `srgb` false: integer codes are data (a normal or height map), scaled to [0, 1] without the
// decoding, as decode_linear_rgb's.
Image read_linear_rgb(const std::filesystem::path& path, bool srgb = true);

// The same decoding of an image file held in memory (a glTF data URI or buffer view): a PNG or a
// JPEG, told apart by its signature. `name` names it in messages. `srgb` false: the integer codes
// are data, not colours (glTF's metallic-roughness texture, section 3.9.2, is linear), and are
// scaled to [0, 1] without the sRGB decoding.
Image decode_linear_rgb(const std::string& name, const unsigned char* bytes, size_t size,
                        bool srgb = true);

// The same two, except that an 8-bit file (PNG, JPEG, TGA, BMP of 8 bits per channel) keeps its
// codes, in Image::rgba8, for textures that stay 8 bits on the device (TextureImage::rgba8).
Image read_texels(const std::filesystem::path& path, bool srgb = true);
Image decode_texels(const std::string& name, const unsigned char* bytes, size_t size,
                    bool srgb = true);

// The decoding of an 8-bit texel, the one table that both the host and the kernels read
// (kernels/textures.h; uploaded with the scene): entry c (0-255) is the linear value of sRGB code
// c, entry 256 + c that of linear code c (alpha, data). Each entry is exactly what
// read_linear_rgb gives for that code, so an 8-bit texture filters to the same floats as its
// float form.
inline constexpr int kTexelDecodeEntries = 512;
const std::vector<float>& texel_decode_table();

// The sRGB transfer function of a linear value in [0, 1].
float linear_to_srgb(float v);

// Its inverse, IEC 61966-2-1's decoding of an encoded value in [0, 1]: v / 12.92 up to 0.04045,
// ((v + 0.055) / 1.055)^2.4 above (not gamma 2.2, which is 30% off near black).
float srgb_to_linear(float v);

}  // namespace swell
