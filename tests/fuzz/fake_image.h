// Texture and environment images as the fuzzers see them: none is read from the disk (an input
// could name any file); a name decides what comes back: an error, a bad texel or a small image.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>

#include "core/error.h"
#include "scene/scene.h"

namespace swell::fuzz {

inline TextureImage fake_image(const std::filesystem::path& path) {
  const std::string name = path.filename().string();
  if (name.find("missing") != std::string::npos) throw Error(path.string() + ": not found");
  TextureImage t;
  t.path = path;
  t.width = 2;
  t.height = 1;
  t.rgb = {0.5f, 0.5f, 0.5f, 1.0f, 0.25f, 0.0f};
  if (name.find("negative") != std::string::npos) t.rgb[4] = -1.0f;
  if (name.find("nan") != std::string::npos) t.rgb[2] = NAN;
  return t;
}

}  // namespace swell::fuzz
