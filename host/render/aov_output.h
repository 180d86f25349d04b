// The AOVs in image files (--aov, docs/aovs.md): layers of the one multi-channel EXR of a render,
// and, on request (--aov-files), a file per AOV beside each output.
//
// Channel names follow OpenEXR's conventions ("Technical Introduction to OpenEXR": the image is R,
// G, B; a layer's channels are "layer.channel"; depth is Z) with Blender Cycles' X, Y, Z for a
// vector pass's components (its multilayer EXRs name them "Normal.X"):
//   R G B                     the image (the mean radiance)
//   albedo.R albedo.G albedo.B   the albedo AOV
//   N.X N.Y N.Z               the normal AOV
//   Z                         the depth AOV (distance along the camera ray, not Cycles' view-axis
//                             depth)
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "image/image_io.h"
#include "render/film.h"

namespace swell {

// Whether `path` names an OpenEXR file (.exr), the one format that takes the AOV layers; PNG and
// the other formats get the image alone.
bool takes_aov_layers(const std::filesystem::path& path);

// The image of `film` with the layers of the AOVs in `aovs` after R, G, B (named as above).
Image image_with_aov_layers(const Film& film, AovSet aovs);

// One file of one AOV.
struct AovFile {
  std::filesystem::path path;
  Aov aov;
};
// The files --aov-files writes for `output`: its path with the extension replaced by
// ".<aov>.exr" (out/box.png -> out/box.albedo.exr, out/box.normal.exr, out/box.depth.exr).
std::vector<AovFile> aov_files_for(const std::filesystem::path& output, AovSet aovs);

// The image of one AOV alone: albedo as R, G, B; normal as X, Y, Z; depth as Z.
Image aov_image(const AovImages& images, Aov aov);

}  // namespace swell
