#include "app/cli.h"

#include <cmath>
#include <cstdlib>
#include <memory>

#include "scene/environment.h"

namespace swell {
namespace {

using Finish = std::vector<std::function<void()>>;

// "(default: off)" for a flag, which CLI11 shows no default for.
std::string flag_help(const char* help, bool default_value) {
  return std::string(help) + " (default: " + (default_value ? "on" : "off") + ")";
}

// A row of the settings table as an option: its flag, help and default; what it is given goes to
// the row's optional in `given`, so that it overrides the scene file's.
// A number or a name is taken as text and converted by the row's own parse (settings.h), not by
// CLI11's, which reads "-1" into an unsigned type as 2^64 - 1 and "010" as octal.
template <class T>
void add_setting(CLI::App* app, const Setting<T>& row, SettingsOverrides& given, Finish& finish) {
  using Raw = std::conditional_t<std::is_same_v<T, bool>, bool, std::string>;
  auto raw = std::make_shared<Raw>();
  CLI::Option* option = nullptr;
  if constexpr (std::is_same_v<T, bool>) {
    option = app->add_flag(row.flag, *raw, flag_help(row.help, row.default_value));
  } else {
    option =
        app->add_option(row.flag, *raw, row.help)->default_str(setting_text(row.default_value));
    option->type_name(kIsNumberSetting<T> ? "INT" : "TEXT");
  }
  finish.push_back([row, raw, option, &given] {
    if (option->count() == 0) return;
    if constexpr (NamedEnum<T>) {
      given.*row.given = parse_enum<T>(*raw, row.flag);
    } else if constexpr (kIsAovSet<T>) {
      given.*row.given = parse_aov_set(*raw, row.flag);
    } else if constexpr (kIsNumberSetting<T>) {
      given.*row.given = parse_setting_number(row, *raw);
    } else {
      given.*row.given = *raw;
    }
  });
}

// An integer option that is not a row: read as text, by the rows' parse, into `target`.
template <class T>
void add_integer(CLI::App* app, const std::string& flag, T& target, NumberRange range,
                 const std::string& help, Finish& finish) {
  auto raw = std::make_shared<std::string>();
  CLI::Option* option =
      app->add_option(flag, *raw, help)->default_str(std::to_string(target))->type_name("INT");
  finish.push_back([=, &target] {
    if (option->count()) target = static_cast<T>(parse_integer_option(*raw, range, flag));
  });
}

// Adds an option "x,y,z" that sets `target` when given.
void add_vec3(CLI::App* app, const std::string& name, std::optional<glm::vec3>& target,
              const std::string& help, Finish& finish) {
  auto raw = std::make_shared<std::vector<float>>();
  app->add_option(name, *raw, help + " (default: the scene file's)")
      ->delimiter(',')
      ->expected(3)
      ->type_name("X,Y,Z");
  finish.push_back([raw, &target] {
    if (!raw->empty()) target = glm::vec3((*raw)[0], (*raw)[1], (*raw)[2]);
  });
}

void add_device_options(CLI::App* render, RenderOptions& ro, Finish& finish) {
  render->add_option("--device", ro.device,
                     "Device: index from `swell devices`, or part of a platform name or vendor "
                     "(pocl, intel) or device name (default: the first CPU device, PoCL's); "
                     "several separated by commas, or all, split the render across them; auto: "
                     "the fastest CPU implementation, by a short calibration render cached in "
                     "~/.cache/swell/auto-device.json");
  add_integer(render, "--chunk-spp", ro.chunk_spp, {1, kIntMax},
              "With several devices or under mpirun: samples per pixel of each chunk the devices "
              "and ranks pull",
              finish);
  render->add_option("--cl-options", ro.cl_options,
                     "Extra OpenCL build options for the kernels (default: none)");
  render->add_flag("--spatial-splits", ro.spatial_splits,
                   flag_help("Build the BVH with spatial splits (SBVH): faster rays where "
                             "triangles are long or large, for a build 20-35x as long",
                             ro.spatial_splits));
  // Up to 2^40 MiB, so that the budget in bytes fits 64 bits.
  add_integer(render, "--device-memory", ro.device_memory_mib, {0, int64_t{1} << 40},
              "Device memory swell may use, in MiB (0: 90% of the device's); a wavefront that does "
              "not fit is made smaller",
              finish);
}

void add_scene_options(CLI::App* render, RenderOptions& ro, Finish& finish) {
  add_vec3(render, "--camera-pos", ro.camera_pos, "Camera position", finish);
  add_vec3(render, "--look-at", ro.look_at, "Point the camera looks at", finish);
  add_vec3(render, "--up", ro.up, "Camera up direction", finish);
  auto fov = std::make_shared<float>();
  CLI::Option* o_fov = render->add_option(
      "--fov", *fov, "Vertical field of view in degrees (default: the scene file's, or 40)");
  auto environment = std::make_shared<std::string>();
  CLI::Option* o_environment = render->add_option(
      "--environment", *environment,
      "Light from every direction that leaves the scene: a lat-long map (EXR, HDR, PNG, ...), one "
      "number (a constant grey radiance) or r,g,b; replaces the scene file's (default: the scene "
      "file's)");
  auto strength = std::make_shared<float>(1.0f);
  CLI::Option* o_strength = render->add_option(
      "--environment-strength", *strength,
      "Scales the environment (the scene file's or --environment's; default: the scene file's, "
      "or 1)");
  finish.push_back([=, &ro] {
    if (o_fov->count()) ro.fov = *fov;
    if (o_environment->count()) {
      ro.environment = parse_environment_option(*environment, "--environment");
    }
    if (o_strength->count()) {
      check_environment_strength(*strength, "--environment-strength");
      ro.environment_strength = *strength;
    }
  });
}

void add_output_options(CLI::App* render, RenderOptions& ro) {
  render->add_option("--output,-o", ro.outputs,
                     "Output image; format from the extension (.exr linear float, with the --aov "
                     "layers; .png 8-bit sRGB, the image alone); repeat for several (default: "
                     "out/<scene>.png and .exr)");
  render->add_flag("--aov-files", ro.aov_files,
                   flag_help("With --aov: also write each AOV to its own EXR beside each output "
                             "(out/x.png -> out/x.albedo.exr, out/x.normal.exr, out/x.depth.exr)",
                             ro.aov_files));
  render->add_option("--stats-json", ro.stats_json,
                     "Write the throughput report as JSON (default: none)");
  render
      ->add_option("--time-limit", ro.time_limit_s,
                   "Stop after this many seconds, writing what is done (0: no limit)")
      ->capture_default_str();
  render->add_flag("--quiet,-q", ro.quiet,
                   flag_help("No progress or scene summary on stderr", ro.quiet));
  render
      ->add_option("--snapshot-spp", ro.snapshot_spp,
                   "Also write the image at these samples per pixel (e.g. 1,2,4,8; default: none)")
      ->delimiter(',');
  render->add_option("--snapshot", ro.snapshot_pattern,
                     "Path pattern of the snapshots, with {spp} (e.g. out/mis-{spp}.exr; "
                     "default: none)");
}

void add_checkpoint_options(CLI::App* render, RenderOptions& ro) {
  render->add_option("--checkpoint", ro.checkpoint,
                     "Save the film to this file every --checkpoint-interval seconds, when "
                     "stopped, and at the end (atomically: written aside, then renamed; default: "
                     "none)");
  render
      ->add_option("--checkpoint-interval", ro.checkpoint_interval_s, "Seconds between checkpoints")
      ->capture_default_str();
  render->add_option("--resume", ro.resume,
                     "Continue the render saved in this checkpoint up to --spp; the result is "
                     "bit-identical to an uninterrupted render (default: none)");
}

// CLI's own range checks print their bounds in full (1.79769e+308 as 309 digits): these say what
// is wanted in words. They see the text before it is converted; what is not a number is left to
// the conversion's own message.
CLI::Validator at_least_one() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        if (end == text.c_str() || *end != '\0' || v >= 1) return "";
        return "must be a whole number of at least 1 (got " + text + ")";
      },
      "INT>=1");
}

CLI::Validator finite_non_negative() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0' || (std::isfinite(v) && v >= 0.0)) return "";
        return "must be a finite number, 0 or more (got " + text + ")";
      },
      "FLOAT>=0");
}

void add_compare_options(CLI::App* compare, CompareOptions& co) {
  compare->add_option("test", co.test, "Image to check (any format OpenImageIO reads)")->required();
  compare->add_option("reference", co.reference, "Reference image")->required();
  compare->add_option("--json", co.json, "Also write the figures as JSON (default: none)");
  compare->add_option("--block", co.block_size, "Block size for block-mean errors")
      ->check(at_least_one())
      ->capture_default_str();
  compare
      ->add_option("--max-rel-mean-error", co.max_rel_mean_error,
                   "Exit 2 when a channel's relative mean error exceeds this, or either image "
                   "has a NaN or infinite value (e.g. 0.01; 0: never)")
      ->check(finite_non_negative())
      ->capture_default_str();
  compare
      ->add_option("--max-block-p95", co.max_block_p95,
                   "Exit 2 when the block-mean 95th percentile error exceeds this, or either "
                   "image has a NaN or infinite value (e.g. 0.03; 0: never)")
      ->check(finite_non_negative())
      ->capture_default_str();
}

}  // namespace

CommandLine::CommandLine() {
  app.require_subcommand(1);
  devices = app.add_subcommand("devices", "List every OpenCL platform and device");

  render = app.add_subcommand("render", "Render a scene (.obj or .json scene file)");
  RenderOptions& ro = render_options;
  render->add_option("scene", ro.scene, "Scene: an OBJ file or a JSON scene file")->required();
  add_device_options(render, ro, finish_);
  for_each_setting([&](const auto& row) { add_setting(render, row, ro.settings, finish_); });
  add_scene_options(render, ro, finish_);
  add_output_options(render, ro);
  add_checkpoint_options(render, ro);

  compare = app.add_subcommand(
      "compare", "Compare an image with a reference: bias, RMSE, relMSE, block-mean errors");
  add_compare_options(compare, compare_options);
}

void CommandLine::finish() {
  for (const std::function<void()>& f : finish_) f();
}

}  // namespace swell
