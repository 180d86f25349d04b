// build/swell: the command line. Each subcommand's work lives in host/app/.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "app/commands.h"
#include "cl/device.h"
#include "core/error.h"

namespace {

// Adds an option "x,y,z" that fills `target` when given.
CLI::Option* add_vec3(CLI::App* app, const std::string& name, std::vector<float>& storage,
                      const std::string& help) {
  return app->add_option(name, storage, help)->delimiter(',')->expected(3)->type_name("X,Y,Z");
}

std::optional<glm::vec3> to_vec3(const std::vector<float>& v) {
  if (v.empty()) return std::nullopt;
  return glm::vec3(v[0], v[1], v[2]);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"swell: an OpenCL wavefront path tracer"};
  app.require_subcommand(1);

  app.add_subcommand("devices", "List every OpenCL platform and device");

  CLI::App* render = app.add_subcommand("render", "Render a scene (.obj or .json scene file)");
  swell::RenderOptions ro;
  int spp = 0, width = 0, height = 0, max_bounces = 0, roulette_start = 0;
  uint32_t seed = 0;
  size_t paths = 0, local_size = 0;
  int samples_per_slot = 4;
  float fov = 0.0f;
  std::string sampling, lights, integrator, environment, environment_sampling, emitter_sampling,
      roulette, sampler;
  float environment_strength = 1.0f;
  std::vector<float> camera_pos, look_at, up;
  bool two_sided = false;
  render->add_option("scene", ro.scene, "Scene: an OBJ file or a JSON scene file")->required();
  render->add_option("--device", ro.device,
                     "Device: index from `swell devices`, or part of a platform or device name "
                     "(default: the first CPU device); several separated by commas, or all, "
                     "split the render across them");
  render->add_option("--chunk-spp", ro.chunk_spp,
                     "With several devices or under mpirun: samples per pixel of each chunk the "
                     "devices and ranks pull (default 4)");
  auto* o_spp = render->add_option("--spp", spp, "Samples per pixel");
  auto* o_width = render->add_option("--width", width, "Image width in pixels");
  auto* o_height = render->add_option("--height", height, "Image height in pixels");
  auto* o_bounces =
      render->add_option("--max-bounces", max_bounces, "Maximum bounces (0: direct lighting only)");
  auto* o_seed = render->add_option("--seed", seed, "Random seed");
  auto* o_sampling =
      render->add_option("--sampling", sampling,
                         "Bounce sampling of diffuse and glossy lobes: uniform, cosine, or bsdf "
                         "(the default: cosine for diffuse, GGX visible normals for glossy)");
  auto* o_lights =
      render->add_option("--lights", lights, "How light is found: bsdf, nee or mis (default)");
  auto* o_environment = render->add_option(
      "--environment", environment,
      "Light from every direction that leaves the scene: a lat-long map (EXR, HDR, PNG, ...), one "
      "number (a constant grey radiance) or r,g,b; replaces the scene file's");
  auto* o_environment_strength =
      render->add_option("--environment-strength", environment_strength,
                         "Scales the environment (the scene file's or --environment's), default 1");
  auto* o_environment_sampling =
      render->add_option("--environment-sampling", environment_sampling,
                         "How light sampling picks directions towards the environment: importance "
                         "(by its texels, default) or uniform");
  auto* o_emitter_sampling = render->add_option(
      "--emitter-sampling", emitter_sampling,
      "How light sampling picks points on area lights: solid-angle (uniform over the solid angle "
      "near a light, by area farther away; default) or area (a uniform point, everywhere)");
  auto* o_roulette = render->add_option(
      "--roulette", roulette,
      "Russian roulette's survival probability: sqrt (of the path's throughput, as Cycles; "
      "default) or throughput (the throughput itself, as pbrt-v3)");
  auto* o_roulette_start = render->add_option(
      "--roulette-start", roulette_start,
      "The first bounce at which Russian roulette may end a path (default 3; above "
      "--max-bounces, none does)");
  auto* o_sampler = render->add_option(
      "--sampler", sampler,
      "Which numbers the paths draw: independent (hashes), sobol (Owen-scrambled Sobol per "
      "pixel, default) or zsobol (Z-order Sobol: blue-noise pixel errors)");
  auto* o_paths =
      render->add_option("--paths", paths, "Paths in flight (wavefront size), default 262144");
  auto* o_samples_per_slot = render->add_option(
      "--samples-per-slot", samples_per_slot,
      "Wavefront: samples per batch per path in flight; above 1, the places of ended paths take "
      "new camera paths (path regeneration). Same image for every value (default 4)");
  auto* o_local =
      render->add_option("--local-size", local_size,
                         "Work-group size of every kernel (default 64 on CPUs, 128 on GPUs, at "
                         "most what every kernel allows)");
  auto* o_integrator =
      render->add_option("--integrator", integrator, "wavefront (default) or megakernel");
  auto* o_two_sided = render->add_flag("--two-sided-lights", two_sided,
                                       "Area lights emit from both faces (as Blender Cycles)");
  add_vec3(render, "--camera-pos", camera_pos, "Camera position");
  add_vec3(render, "--look-at", look_at, "Point the camera looks at");
  add_vec3(render, "--up", up, "Camera up direction");
  auto* o_fov = render->add_option("--fov", fov, "Vertical field of view in degrees");
  render->add_option("--output,-o", ro.outputs,
                     "Output image; format from the extension (.exr linear float, .png 8-bit "
                     "sRGB); repeat for several (default: out/<scene>.png and .exr)");
  render->add_option("--stats-json", ro.stats_json, "Write the throughput report as JSON");
  render->add_option("--time-limit", ro.time_limit_s,
                     "Stop after this many seconds, writing what is done");
  render->add_flag("--quiet,-q", ro.quiet, "No progress or scene summary on stderr");
  render
      ->add_option("--snapshot-spp", ro.snapshot_spp,
                   "Also write the image at these samples per pixel (e.g. 1,2,4,8)")
      ->delimiter(',');
  render->add_option("--checkpoint", ro.checkpoint,
                     "Save the film to this file every --checkpoint-interval seconds, when "
                     "stopped, and at the end (atomically: written aside, then renamed)");
  render->add_option("--checkpoint-interval", ro.checkpoint_interval_s,
                     "Seconds between checkpoints (default 60)");
  render->add_option("--resume", ro.resume,
                     "Continue the render saved in this checkpoint up to --spp; the result is "
                     "bit-identical to an uninterrupted render");
  render->add_option("--cl-options", ro.cl_options, "Extra OpenCL build options for the kernels");
  render->add_flag("--spatial-splits", ro.spatial_splits,
                   "Build the BVH with spatial splits (SBVH): faster rays where triangles are long "
                   "or large, for a build 20-35x as long (off by default)");
  render->add_option("--device-memory", ro.device_memory_mib,
                     "Device memory swell may use, in MiB (default: 90% of the device's); a "
                     "wavefront that does not fit is made smaller");
  render->add_option("--snapshot", ro.snapshot_pattern,
                     "Path pattern of the snapshots, with {spp} (e.g. out/mis-{spp}.exr)");

  CLI::App* compare = app.add_subcommand(
      "compare", "Compare an image with a reference: bias, RMSE, relMSE, block-mean errors");
  swell::CompareOptions co;
  compare->add_option("test", co.test, "Image to check (any format OpenImageIO reads)")->required();
  compare->add_option("reference", co.reference, "Reference image")->required();
  compare->add_option("--json", co.json, "Also write the figures as JSON");
  compare->add_option("--block", co.block_size, "Block size for block-mean errors (default 16)")
      ->check(CLI::PositiveNumber);
  compare->add_option("--max-rel-mean-error", co.max_rel_mean_error,
                      "Exit 2 when a channel's relative mean error exceeds this (e.g. 0.01)");
  compare->add_option("--max-block-p95", co.max_block_p95,
                      "Exit 2 when the block-mean 95th percentile error exceeds this (e.g. 0.03)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    if (app.got_subcommand("devices")) return swell::run_devices();
    if (app.got_subcommand("compare")) return swell::run_compare(co);
    const std::string where = "--";
    if (o_spp->count()) ro.settings.spp = spp;
    if (o_width->count()) ro.settings.width = width;
    if (o_height->count()) ro.settings.height = height;
    if (o_bounces->count()) ro.settings.max_bounces = max_bounces;
    if (o_seed->count()) ro.settings.seed = seed;
    if (o_paths->count()) ro.settings.paths = paths;
    if (o_samples_per_slot->count()) ro.settings.samples_per_slot = samples_per_slot;
    if (o_two_sided->count()) ro.settings.two_sided_lights = two_sided;
    if (o_sampling->count()) ro.settings.sampling = swell::parse_sampling(sampling, "--sampling");
    if (o_lights->count()) ro.settings.lights = swell::parse_lights(lights, "--lights");
    if (o_environment_sampling->count()) {
      ro.settings.environment_sampling =
          swell::parse_environment_sampling(environment_sampling, "--environment-sampling");
    }
    if (o_emitter_sampling->count()) {
      ro.settings.emitter_sampling =
          swell::parse_emitter_sampling(emitter_sampling, "--emitter-sampling");
    }
    if (o_roulette->count()) ro.settings.roulette = swell::parse_roulette(roulette, "--roulette");
    if (o_roulette_start->count()) ro.settings.roulette_start = roulette_start;
    if (o_sampler->count()) ro.settings.sampler = swell::parse_sampler(sampler, "--sampler");
    if (o_environment->count()) {
      ro.environment = swell::parse_environment_option(environment, "--environment");
    }
    if (o_environment_strength->count()) {
      swell::check_environment_strength(environment_strength, "--environment-strength");
      ro.environment_strength = environment_strength;
    }
    if (o_integrator->count()) {
      ro.integrator = swell::parse_integrator(integrator, "--integrator");
    }
    if (o_local->count()) ro.local_size = local_size;
    if (o_fov->count()) ro.fov = fov;
    ro.camera_pos = to_vec3(camera_pos);
    ro.look_at = to_vec3(look_at);
    ro.up = to_vec3(up);
    return swell::run_render(ro);
  } catch (const swell::Error& e) {
    std::fprintf(stderr, "swell: error: %s\n", e.what());
    return 1;
  } catch (const cl::Error& e) {
    std::fprintf(stderr, "swell: OpenCL error: %s in %s\n", swell::cl_error_name(e.err()).c_str(),
                 e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swell: error: %s\n", e.what());
    return 1;
  }
}
