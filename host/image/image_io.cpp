#include "image/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "core/error.h"
#include "core/file.h"
#include "core/output_file.h"

namespace swell {
namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// OIIO's error text on one line: its readers report several lines ("Read error ...\nPNG library
// error"), and a warning or an error is one line.
std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (size_t i = text.find('\n'); i != std::string::npos; i = text.find('\n', i)) {
    text.replace(i, 1, "; ");
  }
  return text;
}

std::string gib(double bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f GiB", bytes / static_cast<double>(uint64_t{1} << 30));
  return text;
}

// The one way an image file is opened: check_input_file first (OIIO would block on a FIFO and
// read a device for ever), then the declared size against the caps, before a pixel is read.
std::unique_ptr<OIIO::ImageInput> open_image(const std::filesystem::path& path,
                                             const OIIO::ImageSpec* config) {
  const std::string name = path.string();
  check_input_file(path, "an image");
  auto in = OIIO::ImageInput::open(name, config);
  if (!in) throw Error(name + ": cannot read image: " + one_line(OIIO::geterror()));
  const OIIO::ImageSpec& spec = in->spec();
  // A volume's read_image fills depth planes; swell's buffers hold one.
  if (spec.depth > 1) {
    throw Error(name + ": cannot read image: it is a volume of " + std::to_string(spec.depth) +
                " planes, not a 2D image");
  }
  check_image_size(name, spec.width, spec.height, spec.nchannels);
  return in;
}

}  // namespace

void check_image_size(const std::string& name, int width, int height, int channels) {
  if (width <= 0 || height <= 0 || channels <= 0) {
    throw Error(name + ": cannot read image: it has no pixels");
  }
  const std::string size = std::to_string(width) + "x" + std::to_string(height);
  if (channels > kMaxImageChannels) {
    throw Error(name + ": image declares " + size + " texels of " + std::to_string(channels) +
                " channels, more than the " + std::to_string(kMaxImageChannels) +
                " channels swell reads (a corrupt header?)");
  }
  // Both factors are below 2^31, so texels fits; the bytes are compared by division, as they
  // could pass 2^64 for a header of INT_MAX x INT_MAX.
  const uint64_t texels = static_cast<uint64_t>(width) * static_cast<uint64_t>(height);
  const uint64_t per_texel = static_cast<uint64_t>(std::max(channels, 3)) * sizeof(float);
  if (texels > kMaxImageBytes / per_texel) {
    const double bytes = static_cast<double>(texels) * static_cast<double>(per_texel);
    throw Error(name + ": image declares " + size + " texels of " + std::to_string(channels) +
                " channels, " + gib(bytes) + " as float, more than the " +
                gib(static_cast<double>(kMaxImageBytes)) + " swell reads (a corrupt header?)");
  }
}

bool is_float_format(const std::filesystem::path& path) {
  std::string ext = lower_extension(path);
  return ext == ".exr" || ext == ".hdr" || ext == ".pfm" || ext == ".tif" || ext == ".tiff";
}

float srgb_to_linear(float v) {
  const double c = std::clamp(static_cast<double>(v), 0.0, 1.0);
  return static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

float linear_to_srgb(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

void check_output_path(const std::string& option, const std::filesystem::path& path) {
  // What the path is comes before what its name says: "-o /dev/full" is refused as a device, not
  // for its missing extension.
  check_output_file(option, path);
  const std::string name = path.string();
  if (path.extension().empty()) {
    throw Error(name + ": output has no file extension; use e.g. .png or .exr");
  }
  auto out = OIIO::ImageOutput::create(name);
  if (!out || !out->supports("ioproxy")) {
    OIIO::geterror();  // clear OIIO's pending error
    throw Error(name + ": OpenImageIO cannot write '" + path.extension().string() +
                "' files; use e.g. .png, .exr, .hdr, .tif or .jpg");
  }
}

namespace {

// The file's bytes, encoded in memory: whatever fails in the encoder (libjpeg on a full disk
// would end the process) fails before a byte is written.
std::string encode_image(const std::filesystem::path& path, const Image& image) {
  const std::string name = path.string();
  auto out = OIIO::ImageOutput::create(name);
  if (!out) throw Error(name + ": cannot write: " + OIIO::geterror());
  std::vector<unsigned char> buffer;
  OIIO::Filesystem::IOVecOutput proxy(buffer);
  if (!out->set_ioproxy(&proxy)) throw Error(name + ": cannot write: " + out->geterror());
  const size_t n = static_cast<size_t>(image.width) * image.height * image.channels;
  bool ok;
  if (is_float_format(path)) {
    OIIO::ImageSpec spec(image.width, image.height, image.channels, OIIO::TypeDesc::FLOAT);
    // The channels' names where the image gives them (AOV layers: render/aov_output.h).
    if (!image.channel_names.empty()) spec.channelnames = image.channel_names;
    spec.attribute("oiio:ColorSpace", "Linear");
    ok = out->open(name, spec) && out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
  } else {
    std::vector<unsigned char> bytes(n);
    for (size_t i = 0; i < n; ++i) {
      bytes[i] = static_cast<unsigned char>(std::lround(255.0f * linear_to_srgb(image.pixels[i])));
    }
    OIIO::ImageSpec spec(image.width, image.height, image.channels, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    ok = out->open(name, spec) && out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
  }
  if (!ok || !out->close()) throw Error(name + ": writing failed: " + out->geterror());
  out->geterror();  // a warning of the encoder's (libtiff's Exif directory) is not a failure
  return std::string(buffer.begin(), buffer.end());
}

}  // namespace

void write_image(const std::filesystem::path& path, const Image& image) {
  write_file_atomically(path, encode_image(path, image));
}

Image read_image(const std::filesystem::path& path) {
  const std::string name = path.string();
  auto in = open_image(path, nullptr);
  const OIIO::ImageSpec& spec = in->spec();
  Image image;
  image.width = spec.width;
  image.height = spec.height;
  image.channels = spec.nchannels;
  image.channel_names = spec.channelnames;
  image.alpha_channel = spec.alpha_channel;
  image.pixels.resize(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data())) {
    throw Error(name + ": cannot read image: " + one_line(in->geterror()));
  }
  in->close();
  return image;
}

}  // namespace swell

namespace swell {
namespace {

// srgb_to_linear of every 16-bit code: integer images are read as 16 bits (an 8-bit code c becomes
// 257 c, so c / 255 exactly), and one table lookup per texel decodes them.
const std::vector<float>& srgb_decode_table() {
  static const std::vector<float> table = [] {
    std::vector<float> t(65536);
    for (size_t i = 0; i < t.size(); ++i) t[i] = srgb_to_linear(static_cast<float>(i / 65535.0));
    return t;
  }();
  return table;
}

}  // namespace

namespace {

// An 8-bit image's codes as Image::rgba8 words: `colour` the channels of R, G and B, `alpha` that
// of alpha or -1.
Image rgba8_from(OIIO::ImageInput& in, const std::string& name, const std::vector<int>& colour,
                 int alpha) {
  const OIIO::ImageSpec spec = in.spec();
  const int nch = spec.nchannels;
  const size_t texels = static_cast<size_t>(spec.width) * static_cast<size_t>(spec.height);
  std::vector<uint8_t> codes(texels * static_cast<size_t>(nch));
  if (!in.read_image(0, 0, 0, nch, OIIO::TypeDesc::UINT8, codes.data())) {
    throw Error(name + ": cannot read image (truncated or corrupt?): " + one_line(in.geterror()));
  }
  in.close();
  Image image;
  image.width = spec.width;
  image.height = spec.height;
  if (nch == 1) {  // grey: a quarter of the words (bump and height maps, masks, roughness)
    image.channels = 1;
    image.channel_names = {"Y"};
    image.grey8 = true;
    image.rgba8.assign((texels + 3) / 4, 0u);
    for (size_t t = 0; t < texels; ++t) image.rgba8[t / 4] |= uint32_t{codes[t]} << (t % 4 * 8);
    return image;
  }
  image.channels = 4;
  image.channel_names = {"R", "G", "B", "A"};
  image.rgba8.resize(texels);
  for (size_t t = 0; t < texels; ++t) {
    const uint8_t* c = &codes[t * static_cast<size_t>(nch)];
    const uint32_t a = alpha >= 0 ? c[alpha] : 255u;
    image.rgba8[t] = uint32_t{c[colour[0]]} | uint32_t{c[colour[1]]} << 8 |
                     uint32_t{c[colour[2]]} << 16 | a << 24;
  }
  if (alpha >= 0) image.alpha_channel = 3;
  return image;
}

// The decoding of read_linear_rgb and decode_linear_rgb (and read_texels, decode_texels with
// `keep_8bit`), from an opened image.
Image linear_rgb_from(OIIO::ImageInput& in, const std::string& name, bool srgb = true,
                      bool keep_8bit = false) {
  const OIIO::ImageSpec spec = in.spec();
  const int nch = spec.nchannels;
  const uint64_t texels = static_cast<uint64_t>(spec.width) * static_cast<uint64_t>(spec.height);
  // The first three channels that are not alpha are R, G and B; with only one (grey, grey +
  // alpha) it is copied to all three.
  std::vector<int> colour;
  for (int c = 0; c < nch && colour.size() < 3; ++c) {
    if (c != spec.alpha_channel) colour.push_back(c);
  }
  if (colour.empty()) throw Error(name + ": cannot read image: it has only an alpha channel");
  if (colour.size() < 3) colour.assign(3, colour[0]);
  const bool has_alpha = spec.alpha_channel >= 0 && spec.alpha_channel < nch;
  if (keep_8bit && spec.format == OIIO::TypeDesc::UINT8 && spec.channelformats.empty()) {
    return rgba8_from(in, name, colour, has_alpha ? spec.alpha_channel : -1);
  }

  const bool linear = spec.format.is_floating_point();
  const size_t n = static_cast<size_t>(texels) * static_cast<size_t>(nch);
  std::vector<float> values(linear ? n : 0);
  std::vector<uint16_t> codes(linear ? 0 : n);
  const bool ok = linear ? in.read_image(0, 0, 0, nch, OIIO::TypeDesc::FLOAT, values.data())
                         : in.read_image(0, 0, 0, nch, OIIO::TypeDesc::UINT16, codes.data());
  if (!ok) {
    throw Error(name + ": cannot read image (truncated or corrupt?): " + one_line(in.geterror()));
  }
  in.close();

  Image image;
  image.width = spec.width;
  image.height = spec.height;
  image.channels = 3;
  image.channel_names = {"R", "G", "B"};
  image.pixels.resize(static_cast<size_t>(texels) * 3);
  const std::vector<float>& decode = srgb_decode_table();
  for (size_t t = 0; t < texels; ++t) {
    for (size_t k = 0; k < 3; ++k) {
      const size_t src = t * static_cast<size_t>(nch) + static_cast<size_t>(colour[k]);
      image.pixels[t * 3 + k] = linear ? values[src]
                                : srgb ? decode[codes[src]]
                                       : static_cast<float>(codes[src]) / 65535.0f;
    }
  }
  if (has_alpha) {
    image.alpha.resize(static_cast<size_t>(texels));
    for (size_t t = 0; t < texels; ++t) {
      const size_t src = t * static_cast<size_t>(nch) + static_cast<size_t>(spec.alpha_channel);
      image.alpha[t] = linear ? values[src] : static_cast<float>(codes[src]) / 65535.0f;
    }
  }
  return image;
}

}  // namespace

namespace {

Image read_rgb(const std::filesystem::path& path, bool srgb, bool keep_8bit) {
  // Colours as the file stores them: OIIO would otherwise multiply a PNG's or TGA's colours by
  // their alpha, which swell drops.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = open_image(path, &config);
  return linear_rgb_from(*in, path.string(), srgb, keep_8bit);
}

Image decode_rgb(const std::string& name, const unsigned char* bytes, size_t size, bool srgb,
                 bool keep_8bit) {
  // The format from the file's signature, as glTF asks (its mimeType is optional for a uri): PNG
  // (ISO/IEC 15948, 5.2) or JPEG (ITU T.81, the SOI marker FF D8 and a marker's FF).
  const char* format = nullptr;
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (size >= 8 && std::equal(bytes, bytes + 8, kPng)) format = "png";
  if (size >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) format = "jpg";
  if (!format) throw Error(name + ": cannot read image: it is neither a PNG nor a JPEG file");
  OIIO::Filesystem::IOMemReader proxy(bytes, size);
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  // The extension picks OIIO's reader; the bytes come from the proxy, set before it opens.
  const std::string fake = std::string("memory.") + format;
  auto in = OIIO::ImageInput::create(format);
  if (!in) throw Error(name + ": cannot read image: " + one_line(OIIO::geterror()));
  OIIO::ImageSpec opened;
  if (!in->set_ioproxy(&proxy) || !in->open(fake, opened, config)) {
    throw Error(name + ": cannot read image: " + one_line(in->geterror()));
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.depth > 1) throw Error(name + ": cannot read image: it is a volume, not a 2D image");
  check_image_size(name, spec.width, spec.height, spec.nchannels);
  return linear_rgb_from(*in, name, srgb, keep_8bit);
}

}  // namespace

Image read_linear_rgb(const std::filesystem::path& path, bool srgb) {
  return read_rgb(path, srgb, false);
}

Image decode_linear_rgb(const std::string& name, const unsigned char* bytes, size_t size,
                        bool srgb) {
  return decode_rgb(name, bytes, size, srgb, false);
}

Image read_texels(const std::filesystem::path& path, bool srgb) {
  return read_rgb(path, srgb, true);
}

Image decode_texels(const std::string& name, const unsigned char* bytes, size_t size, bool srgb) {
  return decode_rgb(name, bytes, size, srgb, true);
}

const std::vector<float>& texel_decode_table() {
  static const std::vector<float> table = [] {
    // An 8-bit code c read as 16 bits is 257 c (c / 255 exactly); the entries are what
    // linear_rgb_from makes of that.
    const std::vector<float>& srgb = srgb_decode_table();
    std::vector<float> t(kTexelDecodeEntries);
    for (int c = 0; c < 256; ++c) {
      t[static_cast<size_t>(c)] = srgb[static_cast<size_t>(257 * c)];
      t[static_cast<size_t>(256 + c)] = static_cast<float>(257 * c) / 65535.0f;
    }
    return t;
  }();
  return table;
}

}  // namespace swell
