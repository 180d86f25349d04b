// What a render is asked to do: image size, sample budget and sampling strategy.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "kernels/shared/device_types.h"

namespace swell {

enum class Sampling {
  uniform = SWELL_SAMPLING_UNIFORM,
  cosine = SWELL_SAMPLING_COSINE,
  bsdf = SWELL_SAMPLING_BSDF
};
enum class LightStrategy {
  bsdf = SWELL_LIGHTS_BSDF,
  nee = SWELL_LIGHTS_NEE,
  mis = SWELL_LIGHTS_MIS
};
// How light sampling draws a direction towards the environment (--environment-sampling,
// "environment_sampling"): from the distribution of its texels (importance, the default) or
// uniformly over the sphere (uniform, for the sampling study). kernels/shared/device_types.h.
enum class EnvironmentSampling {
  importance = SWELL_ENV_SAMPLING_IMPORTANCE,
  uniform = SWELL_ENV_SAMPLING_UNIFORM
};
// How light sampling draws a direction towards an area light (--emitter-sampling;
// kernels/triangle_light.h): a uniform point on it (area), or near it uniformly over its solid
// angle (solid-angle, the default, as Cycles does).
enum class EmitterSampling {
  area = SWELL_EMITTER_SAMPLING_AREA,
  solid_angle = SWELL_EMITTER_SAMPLING_SOLID_ANGLE
};
// Which numbers the paths draw (--sampler, "sampler"; kernels/sampler.h): independent hashes,
// Owen-scrambled Sobol per pixel (the default), or the Z-order Sobol of Ahmed and Wonka.
enum class Sampler {
  independent = SWELL_SAMPLER_INDEPENDENT,
  sobol = SWELL_SAMPLER_SOBOL,
  zsobol = SWELL_SAMPLER_ZSOBOL
};
// Russian roulette's survival probability (--roulette; kernels/path_vertex.h): sqrt (the
// square root of the throughput, Cycles' rule and the default) or throughput (the throughput
// itself, pbrt-v3's rule and swell's until 2026-12-19).
enum class Roulette { sqrt = SWELL_ROULETTE_SQRT, throughput = SWELL_ROULETTE_THROUGHPUT };
enum class Integrator { wavefront, megakernel };

struct RenderSettings {
  int width = 512;
  int height = 512;
  int spp = 64;
  int max_bounces = 8;  // Cycles' meaning: 0 is direct lighting only
  uint32_t seed = 0;
  Sampling sampling = Sampling::bsdf;
  LightStrategy lights = LightStrategy::mis;
  EnvironmentSampling environment_sampling = EnvironmentSampling::importance;
  EmitterSampling emitter_sampling = EmitterSampling::solid_angle;
  Sampler sampler = Sampler::sobol;
  Integrator integrator = Integrator::wavefront;
  // Paths in flight per batch (the wavefront size); device memory is proportional to it.
  size_t paths = size_t{1} << 18;
  // Samples a wavefront batch holds per path in flight (--samples-per-slot). Above 1, new camera
  // paths of the batch take the places of the paths that end (path regeneration), so the
  // wavefront stays full until the batch's last bounces; 16 bytes of radiance and 8 of sampler
  // key per sample. Every value gives the same image, bit for bit. The megakernel ignores it.
  // 4: 0.97x the time of the build before it (fixed slots, no regeneration) on the Cornell box
  // and 0.90x on the Sphere box, where 1 gave 1.10x and 0.98x (medians of 10 interleaved
  // rounds, 2026-12-20; README "Benchmarks").
  int samples_per_slot = 4;
  // Work-group size of every kernel; 0 picks one from the device.
  size_t local_size = 0;
  // Russian roulette from this bounce on (--roulette-start). 5, Mitsuba's rr_depth, has 0.79x
  // the relMSE of 3 per sample on the two-sided Cornell reference and 0.95x per second, but costs
  // the bunny in the box about 1.4x the time per path, whose noise was not measured (README,
  // "Light sampling near a light"); so 3 stays.
  int roulette_start = 3;
  Roulette roulette = Roulette::sqrt;
  // Whether area lights emit from both faces (Blender Cycles' default) or only from the front
  // face, the side the triangle's winding faces (pbrt's and Mitsuba's default).
  bool two_sided_lights = false;
};

// Settings a scene file may give; unset fields keep the defaults (and the command line
// overrides both).
struct SettingsOverrides {
  std::optional<int> width, height, spp, max_bounces;
  std::optional<uint32_t> seed;
  std::optional<Sampling> sampling;
  std::optional<LightStrategy> lights;
  std::optional<size_t> paths;
  std::optional<bool> two_sided_lights;
  std::optional<EnvironmentSampling> environment_sampling;
  std::optional<EmitterSampling> emitter_sampling;
  std::optional<Sampler> sampler;
  std::optional<Roulette> roulette;     // command line only
  std::optional<int> roulette_start;    // command line only
  std::optional<int> samples_per_slot;  // command line only
  void apply_to(RenderSettings& s) const;
};

// The settings a scene file gives (scene/scene_file.h), converted: the sampling, light strategy
// and environment sampling names are checked here, and an unknown one throws swell::Error naming
// the scene file and the key, e.g. `scene.json: "sampling": unknown sampling 'x' (expected uniform,
// cosine or bsdf)`.
struct SceneSettings;
SettingsOverrides overrides_from(const SceneSettings& scene);

// Parse the names used on the command line and in scene files; throw swell::Error naming
// `what` (an option or a file) and the accepted values.
Sampling parse_sampling(const std::string& value, const std::string& what);
LightStrategy parse_lights(const std::string& value, const std::string& what);
EnvironmentSampling parse_environment_sampling(const std::string& value, const std::string& what);
EmitterSampling parse_emitter_sampling(const std::string& value, const std::string& what);
Sampler parse_sampler(const std::string& value, const std::string& what);
Roulette parse_roulette(const std::string& value, const std::string& what);
Integrator parse_integrator(const std::string& value, const std::string& what);
const char* to_string(Sampling s);
const char* to_string(LightStrategy l);
const char* to_string(EnvironmentSampling e);
const char* to_string(EmitterSampling e);
const char* to_string(Sampler s);
const char* to_string(Roulette r);
const char* to_string(Integrator i);

// ceil(log2(spp)) for spp >= 1: zsobol numbers a pixel's samples in 2^log2_spp_ceil(spp) slots.
int log2_spp_ceil(int spp);

// Throws swell::Error naming the offending setting when a value is out of range.
void validate(const RenderSettings& s);

}  // namespace swell
