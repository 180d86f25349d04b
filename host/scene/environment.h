// The environment light as asked for (a scene file's "environment", the command line's
// --environment and --environment-strength) and as loaded into Scene::environment.
#pragma once

#include <filesystem>
#include <glm/glm.hpp>
#include <string>

#include "scene/scene.h"
#include "scene/texture.h"

namespace swell {

// An environment before its map is read.
struct EnvironmentSpec {
  Environment::Kind kind = Environment::Kind::none;
  std::filesystem::path path;  // the lat-long map (kind map)
  glm::vec3 radiance{1.0f};    // kind constant
  float strength = 1.0f;
  // Where it was asked for, to begin messages: `scene.json: "environment.path"`, `--environment`.
  std::string origin;
};

// The value of --environment (`option` names it in messages): one number is a constant grey
// radiance, three separated by commas ("r,g,b") a constant colour, anything else the path of a
// map (a file called "2" is "./2"). Radiance must be finite and non-negative. The strength is 1.
// Throws swell::Error "OPTION VALUE: what is wrong".
EnvironmentSpec parse_environment_option(const std::string& value, const std::string& option);

// Throws swell::Error "WHAT VALUE: ..." unless the strength is finite and non-negative.
void check_environment_strength(float strength, const std::string& what);

// The environment, with its map read by `read` (linear RGB, image_io.h read_linear_rgb). Throws
// swell::Error "ORIGIN: FILE: what is wrong" for a map that is missing, unreadable or corrupt,
// has a non-finite texel, or substantial negative ones (texture.h, TexelReport), naming a texel
// by its x, y, channel and value. Negligible negative values are clamped to 0 with a warning.
Environment load_environment(const EnvironmentSpec& spec, const ImageReader& read,
                             Warnings& warnings);

}  // namespace swell
