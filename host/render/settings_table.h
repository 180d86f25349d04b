// The render settings, one row each: the only place a setting is declared. Everything else reads
// the rows (render/settings.h): the RenderSettings and SettingsOverrides fields, the command line
// (app/cli.cpp, with the defaults in --help), the scene-file keys and their messages, validate(),
// the checkpoint identity, the stats JSON and FrameConstants (make_frame_constants).
//
// Adding a setting (docs/design.md, "Adding a setting"): a row here (and, for a new kind of
// choice, its enum with its names below), the code that uses it, and its test.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>

#include "kernels/shared/device_types.h"

namespace swell {

// A setting that is a choice: an enum class and its names (EnumNames<E>), which the command line
// and scene files use, and the checkpoint identity and the stats JSON write. One generic
// parse_enum / to_string (render/settings.h) reads them, e.g. "--sampling: unknown sampling 'x'
// (expected uniform, cosine or bsdf)".
template <class E>
struct NamedValue {
  E value;
  const char* name;
};
template <class E>
struct EnumNames;  // what: the kind of value, for messages; names: every value's name

enum class Sampling {
  uniform = SWELL_SAMPLING_UNIFORM,
  cosine = SWELL_SAMPLING_COSINE,
  bsdf = SWELL_SAMPLING_BSDF
};
template <>
struct EnumNames<Sampling> {
  static constexpr const char* what = "sampling";
  static constexpr NamedValue<Sampling> names[] = {
      {Sampling::uniform, "uniform"}, {Sampling::cosine, "cosine"}, {Sampling::bsdf, "bsdf"}};
};

enum class LightStrategy {
  bsdf = SWELL_LIGHTS_BSDF,
  nee = SWELL_LIGHTS_NEE,
  mis = SWELL_LIGHTS_MIS
};
template <>
struct EnumNames<LightStrategy> {
  static constexpr const char* what = "light strategy";
  static constexpr NamedValue<LightStrategy> names[] = {
      {LightStrategy::bsdf, "bsdf"}, {LightStrategy::nee, "nee"}, {LightStrategy::mis, "mis"}};
};

// How light sampling draws a direction towards the environment: from the distribution of its
// texels (importance, the default) or uniformly over the sphere (uniform, for the sampling study).
enum class EnvironmentSampling {
  importance = SWELL_ENV_SAMPLING_IMPORTANCE,
  uniform = SWELL_ENV_SAMPLING_UNIFORM
};
template <>
struct EnumNames<EnvironmentSampling> {
  static constexpr const char* what = "environment sampling";
  static constexpr NamedValue<EnvironmentSampling> names[] = {
      {EnvironmentSampling::importance, "importance"}, {EnvironmentSampling::uniform, "uniform"}};
};

// How light sampling draws a direction towards an area light (kernels/triangle_light.h): a
// uniform point on it (area), or near it uniformly over its solid angle (solid-angle, the
// default, as Cycles does).
enum class EmitterSampling {
  area = SWELL_EMITTER_SAMPLING_AREA,
  solid_angle = SWELL_EMITTER_SAMPLING_SOLID_ANGLE
};
template <>
struct EnumNames<EmitterSampling> {
  static constexpr const char* what = "emitter sampling";
  static constexpr NamedValue<EmitterSampling> names[] = {
      {EmitterSampling::area, "area"}, {EmitterSampling::solid_angle, "solid-angle"}};
};

// Which numbers the paths draw (kernels/sampler.h): independent hashes, Owen-scrambled Sobol per
// pixel (the default), or the Z-order Sobol of Ahmed and Wonka.
enum class Sampler {
  independent = SWELL_SAMPLER_INDEPENDENT,
  sobol = SWELL_SAMPLER_SOBOL,
  zsobol = SWELL_SAMPLER_ZSOBOL
};
template <>
struct EnumNames<Sampler> {
  static constexpr const char* what = "sampler";
  static constexpr NamedValue<Sampler> names[] = {{Sampler::independent, "independent"},
                                                  {Sampler::sobol, "sobol"},
                                                  {Sampler::zsobol, "zsobol"}};
};

// Russian roulette's survival probability (kernels/path_vertex.h): sqrt (the square root of the
// throughput, Cycles' rule and the default) or throughput (the throughput itself, pbrt-v3's rule,
// kept for the sampling study and for timing against older builds).
enum class Roulette { sqrt = SWELL_ROULETTE_SQRT, throughput = SWELL_ROULETTE_THROUGHPUT };
template <>
struct EnumNames<Roulette> {
  static constexpr const char* what = "roulette";
  static constexpr NamedValue<Roulette> names[] = {{Roulette::sqrt, "sqrt"},
                                                   {Roulette::throughput, "throughput"}};
};

enum class Integrator { wavefront, megakernel };
template <>
struct EnumNames<Integrator> {
  static constexpr const char* what = "integrator";
  static constexpr NamedValue<Integrator> names[] = {{Integrator::wavefront, "wavefront"},
                                                     {Integrator::megakernel, "megakernel"}};
};

inline constexpr int kIntMax = std::numeric_limits<int>::max();
inline constexpr uint32_t kUint32Max = std::numeric_limits<uint32_t>::max();
inline constexpr size_t kSizeMax = std::numeric_limits<size_t>::max();
// The identity column: whether a checkpoint made with one value may not resume with another.
inline constexpr bool kIdentity = true;
inline constexpr bool kNotIdentity = false;

}  // namespace swell

// SWELL_SETTING(member, Type, flag, scene_key, default, min, max, identity, frame_constant, help)
//   member: the field of RenderSettings and SettingsOverrides, and the name of the setting in the
//     checkpoint identity and the stats JSON ("settings").
//   Type: int, uint32_t or size_t (a number in min..max), bool (a flag; min and max are {}), or an
//     enum with EnumNames (min and max are {}: the names are its range).
//   flag: the command-line option. scene_key: the scene file's key, or nullptr (command line only).
//   identity: kIdentity when a checkpoint made with another value must not resume.
//   frame_constant: the FrameConstants field the kernels read it from (&FrameConstants::x, set by
//     make_frame_constants), or nullptr.
//   help: the --help text; --help adds the default.
// clang-format off
#define SWELL_SETTINGS(SWELL_SETTING)                                                               \
  SWELL_SETTING(width, int, "--width", "width", 512, 1, kIntMax, kIdentity,                         \
                &FrameConstants::width, "Image width in pixels")                                    \
  SWELL_SETTING(height, int, "--height", "height", 512, 1, kIntMax, kIdentity,                      \
                &FrameConstants::height, "Image height in pixels")                                  \
  /* The sample budget: a resume may raise it. FrameConstants::log2_spp is derived from it. */      \
  SWELL_SETTING(spp, int, "--spp", "spp", 64, 1, kIntMax, kNotIdentity, nullptr,                    \
                "Samples per pixel")                                                                \
  /* Cycles' meaning: 0 is direct lighting only. */                                                 \
  SWELL_SETTING(max_bounces, int, "--max-bounces", "max_bounces", 8, 0, 1024, kIdentity,            \
                &FrameConstants::max_bounces, "Maximum bounces (0: direct lighting only)")          \
  SWELL_SETTING(seed, uint32_t, "--seed", "seed", 0, 0, kUint32Max, kIdentity,                      \
                &FrameConstants::seed, "Random seed")                                               \
  SWELL_SETTING(sampling, Sampling, "--sampling", "sampling", Sampling::bsdf, {}, {}, kIdentity,    \
                &FrameConstants::sampling,                                                          \
                "Bounce sampling of diffuse and glossy lobes: uniform, cosine, or bsdf (cosine "    \
                "for diffuse, GGX visible normals for glossy)")                                     \
  SWELL_SETTING(lights, LightStrategy, "--lights", "light_sampling", LightStrategy::mis, {}, {},    \
                kIdentity, &FrameConstants::lights, "How light is found: bsdf, nee or mis")         \
  SWELL_SETTING(environment_sampling, EnvironmentSampling, "--environment-sampling",                \
                "environment_sampling", EnvironmentSampling::importance, {}, {}, kIdentity,         \
                &FrameConstants::env_sampling,                                                      \
                "How light sampling picks directions towards the environment: importance (by its "  \
                "texels) or uniform")                                                               \
  SWELL_SETTING(emitter_sampling, EmitterSampling, "--emitter-sampling", nullptr,                   \
                EmitterSampling::solid_angle, {}, {}, kIdentity, &FrameConstants::emitter_sampling, \
                "How light sampling picks points on area lights: solid-angle (uniform over the "    \
                "solid angle near a light, by area farther away) or area (a uniform point, "        \
                "everywhere)")                                                                      \
  SWELL_SETTING(sampler, Sampler, "--sampler", "sampler", Sampler::sobol, {}, {}, kIdentity,        \
                &FrameConstants::sampler,                                                           \
                "Which numbers the paths draw: independent (hashes), sobol (Owen-scrambled Sobol "  \
                "per pixel) or zsobol (Z-order Sobol: blue-noise pixel errors)")                    \
  SWELL_SETTING(integrator, Integrator, "--integrator", nullptr, Integrator::wavefront, {}, {},     \
                kIdentity, nullptr, "The integrator: wavefront or megakernel")                      \
  /* Paths in flight per batch (the wavefront size); device memory is proportional to it. */        \
  SWELL_SETTING(paths, size_t, "--paths", "paths", size_t{1} << 18, 1, size_t{1} << 26,             \
                kNotIdentity, nullptr, "Paths in flight (wavefront size)")                          \
  /* Samples a wavefront batch holds per path in flight. Above 1, new camera paths of the batch  */ \
  /* take the places of the paths that end (path regeneration), so the wavefront stays full until*/ \
  /* the batch's last bounces; 16 bytes of radiance and 8 of sampler key per sample. Every value */ \
  /* gives the same image, bit for bit. The megakernel ignores it. 4 took 0.97x the time of     */ \
  /* fixed slots without regeneration on the Cornell box and 0.90x on the Sphere box, where 1   */ \
  /* took 1.10x and 0.98x (medians of 10 interleaved rounds; docs/benchmarks.md).               */ \
  SWELL_SETTING(samples_per_slot, int, "--samples-per-slot", nullptr, 4, 1, 64, kNotIdentity,       \
                nullptr,                                                                            \
                "Wavefront: samples per batch per path in flight; above 1, the places of ended "    \
                "paths take new camera paths (path regeneration). Same image for every value")      \
  /* 0 picks one from the device. */                                                                \
  SWELL_SETTING(local_size, size_t, "--local-size", nullptr, 0, 0, 1024, kNotIdentity,              \
                nullptr,                                                                            \
                "Work-group size of every kernel (0: 64 on CPUs, 128 on GPUs; at most what every "  \
                "kernel allows)")                                                                   \
  /* 5, Mitsuba's rr_depth, has 0.79x the relMSE of 3 per sample on the two-sided Cornell       */  \
  /* reference and 0.95x per second, but costs the bunny in the box about 1.4x the time per     */  \
  /* path, whose noise was not measured (docs/sampling.md, "Russian roulette"); so 3 stays.      */ \
  SWELL_SETTING(roulette_start, int, "--roulette-start", nullptr, 3, 0, 1025, kIdentity,            \
                &FrameConstants::roulette_start,                                                    \
                "The first bounce at which Russian roulette may end a path (above --max-bounces, "  \
                "none does)")                                                                       \
  SWELL_SETTING(roulette, Roulette, "--roulette", nullptr, Roulette::sqrt, {}, {}, kIdentity,       \
                &FrameConstants::roulette_rule,                                                     \
                "Russian roulette's survival probability: sqrt (of the path's throughput, as "      \
                "Cycles) or throughput (the throughput itself, as pbrt-v3)")                        \
  /* Both faces (Blender Cycles' default) or only the front face, the side the triangle's      */   \
  /* winding faces (pbrt's and Mitsuba's default).                                              */  \
  SWELL_SETTING(two_sided_lights, bool, "--two-sided-lights", "two_sided_lights", false, {}, {},    \
                kIdentity, &FrameConstants::two_sided_lights,                                       \
                "Area lights emit from both faces (as Blender Cycles)")                              \
  /* A glTF file's camera by its index in the file's "cameras" (-1: the scene's first           */  \
  /* perspective camera); the camera's position is in the checkpoint identity already.          */  \
  SWELL_SETTING(camera, int, "--camera", nullptr, -1, -1, kIntMax, kNotIdentity, nullptr,           \
                "The glTF camera to render through: its index in the file's cameras (-1: the "     \
                "scene's first perspective camera)")
// clang-format on
