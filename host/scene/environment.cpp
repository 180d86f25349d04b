#include "scene/environment.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <vector>

#include "core/error.h"

namespace swell {
namespace {

// A whole token as a number, or nothing ("1x", "" and "sky.exr" are not numbers).
std::optional<float> whole_number(const std::string& token) {
  if (token.empty()) return std::nullopt;
  char* end = nullptr;
  const float v = std::strtof(token.c_str(), &end);
  if (end != token.c_str() + token.size()) return std::nullopt;
  return v;
}

}  // namespace

EnvironmentSpec parse_environment_option(const std::string& value, const std::string& option) {
  const std::string what = option + " " + value;
  if (value.empty()) throw Error(option + ": needs a file, a number or r,g,b");
  std::vector<std::string> parts;
  for (size_t b = 0;;) {
    size_t comma = value.find(',', b);
    parts.push_back(value.substr(b, comma == std::string::npos ? std::string::npos : comma - b));
    if (comma == std::string::npos) break;
    b = comma + 1;
  }
  std::vector<float> numbers;
  for (const std::string& p : parts) {
    std::optional<float> v = whole_number(p);
    if (!v) break;
    numbers.push_back(*v);
  }
  EnvironmentSpec spec;
  spec.origin = option;
  if (numbers.size() == parts.size()) {
    // Numbers: a radiance. strtof reads "nan" and "inf" too, and 1e39 overflows to inf.
    if (numbers.size() != 1 && numbers.size() != 3) {
      throw Error(what + ": give one number (a grey radiance) or three (r,g,b), not " +
                  std::to_string(numbers.size()));
    }
    for (float v : numbers) {
      if (!std::isfinite(v) || v < 0.0f) {
        throw Error(what + ": the radiance must be finite and non-negative");
      }
    }
    spec.kind = Environment::Kind::constant;
    spec.radiance =
        numbers.size() == 1 ? glm::vec3(numbers[0]) : glm::vec3(numbers[0], numbers[1], numbers[2]);
    return spec;
  }
  spec.kind = Environment::Kind::map;
  spec.path = value;
  return spec;
}

void check_environment_strength(float strength, const std::string& what) {
  if (!std::isfinite(strength) || strength < 0.0f) {
    char value[32];
    std::snprintf(value, sizeof value, "%g", static_cast<double>(strength));
    throw Error(what + " " + value + ": the environment strength must be finite and non-negative");
  }
}

Environment load_environment(const EnvironmentSpec& spec, const ImageReader& read,
                             Warnings& warnings) {
  Environment env;
  env.kind = spec.kind;
  env.radiance = spec.radiance;
  env.strength = spec.strength;
  if (spec.kind != Environment::Kind::map) return env;
  try {
    // Filtered and sampled as floats (device_scene.cpp), whatever the file's depth.
    env.image = float_texels(read(spec.path));
  } catch (const Error& e) {
    throw Error(spec.origin + ": " + e.what());
  }
  const std::string file = spec.origin + ": " + spec.path.string() + ": ";
  if (!env.image.has_texels()) {
    throw Error(file + "the image has no texels");
  }
  // One NaN or infinite texel would make every sample that sees it (and the sampling
  // distribution built over the map) NaN or infinite; radiance is never negative.
  const TexelReport texels = check_texels(env.image);
  if (!texels.non_finite.empty()) {
    throw Error(file + texels.non_finite + "; an environment map must be finite");
  }
  if (texels.negative > 0) {
    if (!texels.negatives_negligible()) {
      const std::string of =
          texels.negative > 1
              ? ", the most negative of " + std::to_string(texels.negative) + " negative values"
              : "";
      throw Error(file + texels.most_negative + of + "; an environment map must be non-negative");
    }
    warnings.add(file + std::to_string(texels.negative) +
                 " slightly negative values (the most negative " + texels.most_negative +
                 ") are taken as 0");
    clamp_negative_texels(env.image);
  }
  env.image.path = spec.path;
  return env;
}

}  // namespace swell
