#include "image/image_io.h"

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"

namespace swell {
namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

bool is_float_format(const std::filesystem::path& path) {
  std::string ext = lower_extension(path);
  return ext == ".exr" || ext == ".hdr" || ext == ".pfm" || ext == ".tif" || ext == ".tiff";
}

float linear_to_srgb(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

void check_output_path(const std::filesystem::path& path) {
  const std::string name = path.string();
  if (path.extension().empty()) {
    throw Error(name + ": output has no file extension; use e.g. .png or .exr");
  }
  auto out = OIIO::ImageOutput::create(name);
  if (!out) {
    OIIO::geterror();  // clear OIIO's pending error
    throw Error(name + ": OpenImageIO cannot write '" + path.extension().string() +
                "' files; use e.g. .png, .exr, .hdr, .tif or .jpg");
  }
  std::filesystem::path folder = path.parent_path();
  if (folder.empty()) folder = ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) {
    throw Error(name + ": output folder '" + folder.string() +
                "' does not exist; create it first (mkdir -p " + folder.string() + ")");
  }
  if (::access(folder.c_str(), W_OK) != 0) {
    throw Error(name + ": output folder '" + folder.string() + "' is not writable");
  }
}

void write_image(const std::filesystem::path& path, const Image& image) {
  const std::string name = path.string();
  auto out = OIIO::ImageOutput::create(name);
  if (!out) throw Error(name + ": cannot write: " + OIIO::geterror());
  const size_t n = static_cast<size_t>(image.width) * image.height * image.channels;
  bool ok;
  if (is_float_format(path)) {
    OIIO::ImageSpec spec(image.width, image.height, image.channels, OIIO::TypeDesc::FLOAT);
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
  if (!ok) throw Error(name + ": writing failed: " + out->geterror());
  if (!out->close()) throw Error(name + ": writing failed: " + out->geterror());
}

Image read_image(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(name + ": file not found");
  auto in = OIIO::ImageInput::open(name);
  if (!in) throw Error(name + ": cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  Image image;
  image.width = spec.width;
  image.height = spec.height;
  image.channels = spec.nchannels;
  image.channel_names = spec.channelnames;
  image.alpha_channel = spec.alpha_channel;
  image.pixels.resize(static_cast<size_t>(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data())) {
    throw Error(name + ": cannot read image: " + in->geterror());
  }
  in->close();
  return image;
}

}  // namespace swell
