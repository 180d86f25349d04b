#include "render/aov_output.h"

#include <algorithm>
#include <cctype>

#include "core/error.h"
#include "render/settings.h"

namespace swell {
namespace {

// The layer of each AOV in the multi-channel EXR, and its channels.
struct AovLayout {
  Aov aov;
  std::vector<std::string> layer_channels;  // in the multi-channel EXR
  std::vector<std::string> file_channels;   // in its own file
};

const std::vector<AovLayout>& layouts() {
  static const std::vector<AovLayout> all = {
      {Aov::albedo, {"albedo.R", "albedo.G", "albedo.B"}, {"R", "G", "B"}},
      {Aov::normal, {"N.X", "N.Y", "N.Z"}, {"X", "Y", "Z"}},
      {Aov::depth, {"Z"}, {"Z"}},
  };
  return all;
}

const std::vector<float>& pixels_of(const AovImages& images, Aov aov) {
  switch (aov) {
    case Aov::albedo:
      return images.albedo;
    case Aov::normal:
      return images.normal;
    case Aov::depth:
      break;
  }
  return images.depth;
}

}  // namespace

bool takes_aov_layers(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".exr";
}

Image image_with_aov_layers(const Film& film, AovSet aovs) {
  const std::vector<float> rgb = film.mean_rgb();
  const AovImages images = film.aov_images(aovs);
  Image image;
  image.width = film.width;
  image.height = film.height;
  image.channel_names = {"R", "G", "B"};
  std::vector<const AovLayout*> present;
  for (const AovLayout& l : layouts()) {
    if (!aovs.has(l.aov)) continue;
    present.push_back(&l);
    image.channel_names.insert(image.channel_names.end(), l.layer_channels.begin(),
                               l.layer_channels.end());
  }
  image.channels = static_cast<int>(image.channel_names.size());
  const size_t n = film.pixels();
  image.pixels.resize(n * image.channels);
  for (size_t p = 0; p < n; ++p) {
    float* out = &image.pixels[p * image.channels];
    for (int c = 0; c < 3; ++c) *out++ = rgb[3 * p + c];
    for (const AovLayout* l : present) {
      const size_t k = l->layer_channels.size();
      const std::vector<float>& from = pixels_of(images, l->aov);
      for (size_t c = 0; c < k; ++c) *out++ = from[k * p + c];
    }
  }
  return image;
}

std::vector<AovFile> aov_files_for(const std::filesystem::path& output, AovSet aovs) {
  std::vector<AovFile> files;
  for (const NamedValue<Aov>& n : EnumNames<Aov>::names) {
    if (!aovs.has(n.value)) continue;
    std::filesystem::path path = output;
    path.replace_extension(std::string(".") + n.name + ".exr");
    files.push_back({path, n.value});
  }
  return files;
}

Image aov_image(const AovImages& images, Aov aov) {
  for (const AovLayout& l : layouts()) {
    if (l.aov != aov) continue;
    const std::vector<float>& pixels = pixels_of(images, aov);
    if (pixels.empty()) throw Error("the render has no " + std::string(to_string(aov)) + " AOV");
    Image image;
    image.width = images.width;
    image.height = images.height;
    image.channels = static_cast<int>(l.file_channels.size());
    image.channel_names = l.file_channels;
    image.pixels = pixels;
    return image;
  }
  throw Error("no such AOV");
}

}  // namespace swell
