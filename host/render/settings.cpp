#include "render/settings.h"

#include "core/error.h"
#include "scene/scene_file.h"

namespace swell {

void SettingsOverrides::apply_to(RenderSettings& s) const {
  if (width) s.width = *width;
  if (height) s.height = *height;
  if (spp) s.spp = *spp;
  if (max_bounces) s.max_bounces = *max_bounces;
  if (seed) s.seed = *seed;
  if (sampling) s.sampling = *sampling;
  if (lights) s.lights = *lights;
  if (paths) s.paths = *paths;
  if (two_sided_lights) s.two_sided_lights = *two_sided_lights;
  if (environment_sampling) s.environment_sampling = *environment_sampling;
  if (emitter_sampling) s.emitter_sampling = *emitter_sampling;
  if (roulette) s.roulette = *roulette;
  if (roulette_start) s.roulette_start = *roulette_start;
  if (samples_per_slot) s.samples_per_slot = *samples_per_slot;
  if (sampler) s.sampler = *sampler;
}

SettingsOverrides overrides_from(const SceneSettings& scene) {
  SettingsOverrides o;
  o.width = scene.width;
  o.height = scene.height;
  o.spp = scene.spp;
  o.max_bounces = scene.max_bounces;
  o.seed = scene.seed;
  o.paths = scene.paths;
  o.two_sided_lights = scene.two_sided_lights;
  const std::string file = scene.source.string();
  if (scene.sampling) o.sampling = parse_sampling(*scene.sampling, file + ": \"sampling\"");
  if (scene.lights) o.lights = parse_lights(*scene.lights, file + ": \"lights\"");
  if (scene.environment_sampling) {
    o.environment_sampling = parse_environment_sampling(*scene.environment_sampling,
                                                        file + ": \"environment_sampling\"");
  }
  if (scene.sampler) o.sampler = parse_sampler(*scene.sampler, file + ": \"sampler\"");
  return o;
}

Sampling parse_sampling(const std::string& value, const std::string& what) {
  if (value == "uniform") return Sampling::uniform;
  if (value == "cosine") return Sampling::cosine;
  if (value == "bsdf") return Sampling::bsdf;
  throw Error(what + ": unknown sampling '" + value + "' (expected uniform, cosine or bsdf)");
}

LightStrategy parse_lights(const std::string& value, const std::string& what) {
  if (value == "bsdf") return LightStrategy::bsdf;
  if (value == "nee") return LightStrategy::nee;
  if (value == "mis") return LightStrategy::mis;
  throw Error(what + ": unknown light strategy '" + value + "' (expected bsdf, nee or mis)");
}

EnvironmentSampling parse_environment_sampling(const std::string& value, const std::string& what) {
  if (value == "importance") return EnvironmentSampling::importance;
  if (value == "uniform") return EnvironmentSampling::uniform;
  throw Error(what + ": unknown environment sampling '" + value +
              "' (expected importance or uniform)");
}

EmitterSampling parse_emitter_sampling(const std::string& value, const std::string& what) {
  if (value == "area") return EmitterSampling::area;
  if (value == "solid-angle") return EmitterSampling::solid_angle;
  throw Error(what + ": unknown emitter sampling '" + value + "' (expected area or solid-angle)");
}

Sampler parse_sampler(const std::string& value, const std::string& what) {
  if (value == "independent") return Sampler::independent;
  if (value == "sobol") return Sampler::sobol;
  if (value == "zsobol") return Sampler::zsobol;
  throw Error(what + ": unknown sampler '" + value + "' (expected independent, sobol or zsobol)");
}

Roulette parse_roulette(const std::string& value, const std::string& what) {
  if (value == "sqrt") return Roulette::sqrt;
  if (value == "throughput") return Roulette::throughput;
  throw Error(what + ": unknown roulette '" + value + "' (expected sqrt or throughput)");
}

Integrator parse_integrator(const std::string& value, const std::string& what) {
  if (value == "wavefront") return Integrator::wavefront;
  if (value == "megakernel") return Integrator::megakernel;
  throw Error(what + ": unknown integrator '" + value + "' (expected wavefront or megakernel)");
}

const char* to_string(Sampling s) {
  switch (s) {
    case Sampling::uniform:
      return "uniform";
    case Sampling::cosine:
      return "cosine";
    case Sampling::bsdf:
      return "bsdf";
  }
  return "?";
}

const char* to_string(LightStrategy l) {
  switch (l) {
    case LightStrategy::bsdf:
      return "bsdf";
    case LightStrategy::nee:
      return "nee";
    case LightStrategy::mis:
      return "mis";
  }
  return "?";
}

const char* to_string(EnvironmentSampling e) {
  switch (e) {
    case EnvironmentSampling::importance:
      return "importance";
    case EnvironmentSampling::uniform:
      return "uniform";
  }
  return "?";
}

const char* to_string(EmitterSampling e) {
  return e == EmitterSampling::area ? "area" : "solid-angle";
}

const char* to_string(Roulette r) {
  return r == Roulette::sqrt ? "sqrt" : "throughput";
}

const char* to_string(Sampler s) {
  switch (s) {
    case Sampler::independent:
      return "independent";
    case Sampler::sobol:
      return "sobol";
    case Sampler::zsobol:
      return "zsobol";
  }
  return "?";
}

int log2_spp_ceil(int spp) {
  int l = 0;
  while (l < 31 && (int64_t{1} << l) < spp) ++l;
  return l;
}

const char* to_string(Integrator i) {
  return i == Integrator::wavefront ? "wavefront" : "megakernel";
}

void validate(const RenderSettings& s) {
  // Pixel indices are 32-bit on the device.
  if (s.width <= 0 || s.height <= 0) {
    throw Error("image size " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                ": --width and --height must be positive");
  }
  if (static_cast<uint64_t>(s.width) * static_cast<uint64_t>(s.height) > (uint64_t{1} << 31)) {
    throw Error("image size " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                " is too large (at most 2^31 pixels)");
  }
  if (s.spp <= 0) throw Error("--spp " + std::to_string(s.spp) + ": must be positive");
  if (s.max_bounces < 0 || s.max_bounces > 1024) {
    throw Error("--max-bounces " + std::to_string(s.max_bounces) + ": must be in 0..1024");
  }
  if (s.paths == 0 || s.paths > (size_t{1} << 26)) {
    throw Error("--paths " + std::to_string(s.paths) + ": must be in 1..67108864");
  }
  if (s.roulette_start < 0 || s.roulette_start > 1025) {
    throw Error("--roulette-start " + std::to_string(s.roulette_start) + ": must be in 0..1025");
  }
  if (s.samples_per_slot < 1 || s.samples_per_slot > 64) {
    throw Error("--samples-per-slot " + std::to_string(s.samples_per_slot) + ": must be in 1..64");
  }
}

}  // namespace swell
