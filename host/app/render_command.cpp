#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <memory>
#include <new>
#include <optional>

#include "app/commands.h"
#include "app/render_steps.h"
#include "bvh/bvh_builder.h"
#include "cl/device.h"
#include "core/error.h"
#include "core/memory.h"
#include "core/output_file.h"
#include "core/stop_signal.h"
#include "image/denoise.h"
#include "image/image_io.h"
#include "mpi/distributed_render.h"
#include "mpi/job.h"
#include "render/aov_output.h"
#include "render/auto_device.h"
#include "render/checkpoint.h"
#include "render/pipeline.h"
#include "render/render_loop.h"
#include "render/renderer.h"
#include "scene/gltf_loader.h"
#include "scene/scene_file.h"
#include "scene/texture.h"

namespace swell {
namespace {

// Progress on stderr: rewritten in place on a terminal, a line every few seconds otherwise.
class ProgressPrinter {
 public:
  ProgressPrinter(uint64_t pixels, bool quiet)
      : pixels_(pixels), quiet_(quiet), tty_(::isatty(STDERR_FILENO) != 0) {}

  void operator()(uint64_t done, uint64_t total, double elapsed) {
    if (quiet_) return;
    bool last = done == total;
    if (!last && elapsed - last_print_ < (tty_ ? 0.25 : 5.0)) return;
    last_print_ = elapsed;
    double fraction = static_cast<double>(done) / static_cast<double>(total);
    double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    std::fprintf(stderr, "%srendering: %5.1f%% (%.1f of %llu spp), %.1f s elapsed, ETA %.1f s%s",
                 tty_ ? "\r" : "", 100.0 * fraction, static_cast<double>(done) / pixels_,
                 static_cast<unsigned long long>(total / pixels_), elapsed, eta,
                 tty_ && !last ? "" : "\n");
    std::fflush(stderr);
  }

 private:
  uint64_t pixels_;
  bool quiet_;
  bool tty_;
  double last_print_ = -1e9;
};

std::string default_output_stem(const std::string& scene) {
  return (std::filesystem::path("out") / std::filesystem::path(scene).stem()).string();
}

}  // namespace

// The settings of the render: defaults, then the scene file's, then the command line's.
RenderSettings resolve_settings(const SceneFile& scene_file, const RenderOptions& options) {
  RenderSettings settings;
  overrides_from(scene_file.settings).apply_to(settings);
  options.settings.apply_to(settings);
  validate(settings);
  return settings;
}

namespace {

// Where the render writes: images, snapshots, statistics and checkpoints. Every path is checked
// before the render starts, so a long render never fails at the end.
struct OutputPlan {
  std::vector<std::string> images;
  std::vector<AovFile> aov_files;  // --aov-files: one file per AOV beside each image
  std::string snapshot_pattern;    // with "{spp}"
  std::vector<int> snapshot_spp;   // sorted, without repeats
  std::string snapshot_path(int spp) const {
    std::string p = snapshot_pattern;
    p.replace(p.find("{spp}"), 5, std::to_string(spp));
    return p;
  }
};

OutputPlan plan_outputs(const RenderOptions& options, const RenderSettings& settings) {
  OutputPlan plan;
  plan.images = options.outputs;
  if (plan.images.empty()) {
    std::filesystem::create_directories("out");
    std::string stem = default_output_stem(options.scene);
    plan.images = {stem + ".png", stem + ".exr"};
  }
  for (const std::string& o : plan.images) {
    check_output_path("--output", o);
    if (settings.denoise) check_output_path("--denoise", denoised_path(o));
  }
  if (options.aov_files && !settings.aovs.any()) {
    throw Error("--aov-files: no AOVs to write; name them with --aov (e.g. --aov albedo,normal)");
  }
  if (options.aov_files) {
    for (const std::string& o : plan.images) {
      for (const AovFile& f : aov_files_for(o, settings.aovs)) {
        // out/x.png and out/x.exr share their AOV files.
        const bool listed = std::any_of(plan.aov_files.begin(), plan.aov_files.end(),
                                        [&](const AovFile& g) { return g.path == f.path; });
        if (listed) continue;
        check_output_path("--aov-files", f.path);
        plan.aov_files.push_back(f);
      }
    }
  } else if (settings.aovs.any() && !settings.denoise &&
             std::none_of(plan.images.begin(), plan.images.end(),
                          [](const std::string& o) { return takes_aov_layers(o); })) {
    // (With --denoise the AOVs are the denoiser's auxiliary images, whatever the outputs.)
    throw Error("--aov " + to_string(settings.aovs) +
                ": no output takes the AOVs; add an EXR output (-o x.exr, whose layers they are) "
                "or --aov-files (a file per AOV)");
  }
  if (!options.snapshot_spp.empty() &&
      options.snapshot_pattern.find("{spp}") == std::string::npos) {
    throw Error(
        "--snapshot " + options.snapshot_pattern +
        ": the pattern must contain {spp} (e.g. out/mis-{spp}.exr) when --snapshot-spp is given");
  }
  plan.snapshot_pattern = options.snapshot_pattern;
  for (int spp : options.snapshot_spp) {
    if (spp <= 0 || spp > settings.spp) {
      throw Error("--snapshot-spp " + std::to_string(spp) + ": must be in 1.." +
                  std::to_string(settings.spp) + " (--spp)");
    }
    check_output_path("--snapshot", plan.snapshot_path(spp));
  }
  plan.snapshot_spp = options.snapshot_spp;
  std::sort(plan.snapshot_spp.begin(), plan.snapshot_spp.end());
  plan.snapshot_spp.erase(std::unique(plan.snapshot_spp.begin(), plan.snapshot_spp.end()),
                          plan.snapshot_spp.end());
  if (!options.stats_json.empty()) check_output_file("--stats-json", options.stats_json);
  if (!options.checkpoint.empty()) check_output_file("--checkpoint", options.checkpoint);
  return plan;
}

// A number as the command line would give it: "-1", "0.5", "nan".
std::string number_text(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

}  // namespace

// The command line's numbers of seconds: finite, so that NaN never means "no limit" through a
// comparison that is always false.
void check_seconds(const RenderOptions& options) {
  if (!(std::isfinite(options.time_limit_s) && options.time_limit_s >= 0.0)) {
    throw Error("--time-limit " + number_text(options.time_limit_s) +
                ": must be a finite number of seconds, 0 or more (0: no limit)");
  }
  if (!(std::isfinite(options.checkpoint_interval_s) && options.checkpoint_interval_s > 0.0)) {
    throw Error("--checkpoint-interval " + number_text(options.checkpoint_interval_s) +
                ": must be a finite, positive number of seconds");
  }
}

namespace {

// Refuses, before the render, an output that would overwrite one of the render's inputs (the
// scene file, its OBJ and MTL files, textures, the environment map, the checkpoint resumed) or
// another output.
void check_output_roles(const OutputPlan& plan, const RenderOptions& options, const Scene& scene,
                        const RenderSettings& settings) {
  FileRoles roles;
  roles.input("the scene", options.scene);
  for (const std::filesystem::path& f : scene.source_files) roles.input("the scene's file", f);
  for (const TextureImage& texture : scene.textures) roles.input("the texture", texture.path);
  if (scene.environment.kind == Environment::Kind::map) {
    roles.input("the environment map", scene.environment.image.path);
  }
  if (!options.resume.empty()) roles.input("--resume", options.resume);
  for (const std::string& o : plan.images) {
    roles.output("--output", o);
    if (settings.denoise) roles.output("--denoise", denoised_path(o).string());
  }
  for (const AovFile& f : plan.aov_files) roles.output("--aov-files", f.path);
  for (int spp : plan.snapshot_spp) roles.output("--snapshot", plan.snapshot_path(spp));
  if (!options.stats_json.empty()) roles.output("--stats-json", options.stats_json);
  if (!options.checkpoint.empty()) roles.output("--checkpoint", options.checkpoint);
}

}  // namespace

// The command line's environment in place of the scene file's (scene_file.environment, which
// load_scene reads).
void apply_environment_options(SceneFile& scene_file, const RenderOptions& options) {
  if (options.environment) scene_file.environment = options.environment;
  if (options.environment_strength && scene_file.environment) {
    scene_file.environment->strength = *options.environment_strength;
  }
}

// The scene's triangles, materials, textures and environment, with the loader's warnings printed.
// A scene with no light at all gets a white sky, so that it renders as something to look at.
// `report` is false on the ranks of an MPI job other than rank 0, which says it once.
Scene load_scene_reporting(const SceneFile& scene_file, const RenderOptions& options, bool report) {
  Warnings warnings;
  Scene scene = load_scene(scene_file, warnings);
  if (report) print_warnings(warnings);
  const bool has_environment = scene.environment.kind != Environment::Kind::none;
  if (scene.emissive_triangle_count() == 0 && scene.punctual_lights.empty() && !has_environment) {
    scene.environment.kind = Environment::Kind::constant;
    scene.environment.radiance = glm::vec3(1.0f);
    scene.environment.strength = options.environment_strength.value_or(1.0f);
    if (report)
      print_warning(
          options.scene +
          ": the scene has no emitters (no material with Ke > 0) and no environment; it is "
          "lit by a constant white sky of radiance 1 (choose another with \"environment\" "
          "or --environment)");
  } else if (options.environment_strength && !has_environment && report) {
    print_warning(
        "--environment-strength is ignored: the scene has no environment (give one with "
        "\"environment\" or --environment)");
  }
  return scene;
}

// Punctual lights are found by light sampling alone (docs/sampling.md, "Delta lights"): with
// --lights bsdf they add nothing, and a scene lit by them alone renders black.
void warn_unreachable_lights(const Scene& scene, const RenderSettings& settings) {
  if (scene.punctual_lights.empty() || settings.lights != LightStrategy::bsdf) return;
  const bool only =
      scene.emissive_triangle_count() == 0 && scene.environment.kind == Environment::Kind::none;
  print_warning(std::to_string(scene.punctual_lights.size()) +
                " punctual (point, spot or directional) lights add nothing with --lights bsdf: no "
                "BSDF ray can hit a delta light" +
                (only ? ", and they are the scene's only lights, so the image is black" : "") +
                " (use nee or mis)");
}

// The model's camera that --camera N names, or else the first perspective one; an orthographic
// camera chosen is an error naming it, as is an N that the model does not place.
std::optional<Camera> model_camera(const Scene& scene, int chosen) {
  if (chosen >= 0) {
    for (const SceneCamera& c : scene.cameras) {
      if (c.index != chosen) continue;
      if (!c.perspective) {
        throw Error("--camera " + std::to_string(chosen) + ": " + c.where +
                    " is orthographic; swell renders perspective cameras only");
      }
      return c.camera;
    }
    throw Error("--camera " + std::to_string(chosen) + ": the scene places no camera " +
                std::to_string(chosen) + " (it places " + std::to_string(scene.cameras.size()) +
                " glTF camera(s))");
  }
  for (const SceneCamera& c : scene.cameras) {
    if (c.perspective) return c.camera;
  }
  if (!scene.cameras.empty()) {
    throw Error(scene.cameras.front().where +
                " is orthographic; swell renders perspective cameras only (give a camera with "
                "--camera-pos and --look-at)");
  }
  return std::nullopt;
}

// The scene file's camera (or the model's, or one framing the scene), with the command line's
// changes. `report`: whether to say that a glTF scene without a camera is framed from +z.
Camera resolve_camera(const SceneFile& scene_file, const Scene& scene, const RenderOptions& options,
                      const RenderSettings& settings, bool report) {
  std::optional<Camera> from_model;
  if (settings.camera >= 0 || !scene_file.camera) from_model = model_camera(scene, settings.camera);
  Camera camera = from_model          ? *from_model
                  : scene_file.camera ? *scene_file.camera
                                      : default_camera(scene.bounds());
  if (!from_model && !scene_file.camera && report) {
    for (const std::filesystem::path& f : scene.source_files) {
      if (!is_gltf_path(f)) continue;
      print_warning(f.string() +
                    ": the glTF scene has no camera; it is framed from +z as a bare OBJ is "
                    "(give one with --camera-pos and --look-at)");
      break;
    }
  }
  if (options.camera_pos) camera.position = *options.camera_pos;
  if (options.look_at) camera.look_at = *options.look_at;
  if (options.up) camera.up = *options.up;
  if (options.fov) camera.fov_degrees = *options.fov;
  // The scene file's check (camera_problem), so that a value is refused from either origin.
  const std::optional<CameraProblem> p = camera_problem(camera);
  if (!p) return camera;
  using Part = CameraProblem::Part;
  auto vec = [](const glm::vec3& v) {
    char text[128];
    std::snprintf(text, sizeof text, "%g,%g,%g", static_cast<double>(v.x), static_cast<double>(v.y),
                  static_cast<double>(v.z));
    return std::string(text);
  };
  std::string what;
  if (p->direction) {
    what = "--camera-pos " + vec(camera.position) + ", --look-at " + vec(camera.look_at) +
           ", --up " + vec(camera.up) + ": " + (p->part == Part::look_at ? "--look-at " : "--up ");
  } else if (p->part == Part::fov) {
    what = "--fov " + number_text(camera.fov_degrees) + ": ";
  } else {
    const glm::vec3& v = p->part == Part::position  ? camera.position
                         : p->part == Part::look_at ? camera.look_at
                                                    : camera.up;
    what = std::string(p->part == Part::position  ? "--camera-pos "
                       : p->part == Part::look_at ? "--look-at "
                                                  : "--up ") +
           vec(v) + ": ";
  }
  // A value the command line did not give is the scene file's (or the default camera's).
  const bool given = p->direction || (p->part == Part::position && options.camera_pos) ||
                     (p->part == Part::look_at && options.look_at) ||
                     (p->part == Part::up && options.up) || (p->part == Part::fov && options.fov);
  throw Error(what + p->message +
              (given ? "" : " (the scene's camera, not given on the command line)"));
}

// A checkpoint to continue must belong to this render and hold no more than --spp.
void check_resume(const Checkpoint& resume, const nlohmann::json& identity,
                  const RenderOptions& options, const RenderSettings& settings, uint64_t pixels) {
  check_resumable(resume, identity, options.resume);
  // The identity holds the render's size, the header the film's: a film of another size would be
  // uploaded as this render's.
  if (resume.film.width != settings.width || resume.film.height != settings.height) {
    throw Error("--resume " + options.resume + ": the checkpoint's film is " +
                std::to_string(resume.film.width) + "x" + std::to_string(resume.film.height) +
                ", this render is " + std::to_string(settings.width) + "x" +
                std::to_string(settings.height));
  }
  if (resume.samples_done > pixels * static_cast<uint64_t>(settings.spp)) {
    throw Error("--resume " + options.resume + ": the checkpoint already has " +
                std::to_string(resume.samples_done / pixels) +
                " samples per pixel, more than --spp " + std::to_string(settings.spp));
  }
}

namespace {

// "map sky.exr (1024x512), strength 1", "constant (1, 1, 1), strength 1" or "none".
std::string describe_environment(const Environment& env) {
  char text[512];
  switch (env.kind) {
    case Environment::Kind::none:
      return "none";
    case Environment::Kind::constant:
      std::snprintf(text, sizeof text, "constant (%g, %g, %g), strength %g",
                    static_cast<double>(env.radiance.x), static_cast<double>(env.radiance.y),
                    static_cast<double>(env.radiance.z), static_cast<double>(env.strength));
      return text;
    case Environment::Kind::map:
      std::snprintf(text, sizeof text, "map %s (%dx%d), strength %g",
                    env.image.path.filename().c_str(), env.image.width, env.image.height,
                    static_cast<double>(env.strength));
      return text;
  }
  return "?";
}

void print_scene_summary(const Scene& scene, const Bvh& bvh,
                         const std::vector<DeviceInfo>& devices) {
  std::fprintf(
      stderr,
      "scene: %zu triangles, %zu materials, %zu emissive triangles, %zu punctual lights, "
      "%zu textures, environment %s; BVH: %zu nodes, %zu blocks (%.0f%% full), depth %d, built in "
      "%.1f ms\n",
      scene.triangles.size(), scene.materials.size(), scene.emissive_triangle_count(),
      scene.punctual_lights.size(), scene.textures.size(),
      describe_environment(scene.environment).c_str(), bvh.stats.nodes, bvh.stats.blocks,
      100.0 * bvh.stats.lane_fill, bvh.stats.depth, bvh.stats.build_seconds * 1e3);
  for (const std::string& note : scene.notes) std::fprintf(stderr, "scene: %s\n", note.c_str());
  for (const DeviceInfo& info : devices) {
    std::fprintf(stderr, "device: %s (%s)\n", info.name.c_str(), info.platform_name.c_str());
  }
}

// Writes the images and the statistics: `table` to stdout, `stats` to --stats-json. Each output is
// written whole or not at all; one that fails is named and the others are still written. Returns
// whether every one was written.
bool write_results(const RenderResult& result, const RenderSettings& settings,
                   const OutputPlan& plan, const std::string& table, const nlohmann::json& stats,
                   const RenderOptions& options) {
  bool all = true;
  auto attempt = [&](const std::string& file, const std::function<void()>& write) {
    try {
      write();
      if (!options.quiet) std::fprintf(stderr, "wrote %s\n", file.c_str());
    } catch (const Error& e) {
      std::fprintf(stderr, "swell: error: %s\n", e.what());
      all = false;
    } catch (const std::bad_alloc&) {
      std::fprintf(stderr, "swell: error: out of host memory while writing %s\n", file.c_str());
      all = false;
    }
  };
  const AovSet aovs = settings.aovs;
  Image image{settings.width, settings.height, 3, result.film.mean_rgb()};
  for (const std::string& o : plan.images) {
    attempt(o, [&] {
      write_image(
          o, aovs.any() && takes_aov_layers(o) ? image_with_aov_layers(result.film, aovs) : image);
    });
  }
  if (!plan.aov_files.empty()) {
    const AovImages images = result.film.aov_images(aovs);
    for (const AovFile& f : plan.aov_files) {
      attempt(f.path.string(), [&] { write_image(f.path, aov_image(images, f.aov)); });
    }
  }
  nlohmann::json j = stats;
  if (settings.denoise) {
    // The raw estimate stays in each output; its denoised copy goes beside it.
    std::optional<DenoisedImage> denoised;
    attempt("the denoised image", [&] {
      denoised = denoise_render(result.film, settings, "--denoise");
      j["denoise"] = denoised->to_json();
    });
    for (const std::string& o : plan.images) {
      const std::string d = denoised_path(o).string();
      if (denoised) attempt(d, [&] { write_image(d, denoised->image); });
    }
  }
  std::fputs(table.c_str(), stdout);
  if (!options.stats_json.empty()) {
    j["settings"] = settings_to_json(settings);  // every setting, as asked for
    attempt(options.stats_json,
            [&] { write_file_atomically(options.stats_json, j.dump(2) + "\n"); });
  }
  if (result.stats.nonfinite_samples > 0) {
    print_warning("dropped " + std::to_string(result.stats.nonfinite_samples) +
                  " NaN or infinite samples (counted as black)");
  }
  return all;
}

// The exit code: 0 for a render that completed or reached its time limit, 128 + the signal that
// stopped it otherwise; a render stopped early says how far it got.
int report_stop(const RenderResult& result, const RenderSettings& settings,
                const RenderOptions& options, uint64_t pixels) {
  if (result.complete) return 0;
  const uint64_t samples_done = result.film.total_samples();
  double spp_done = static_cast<double>(samples_done) / static_cast<double>(pixels);
  int sig = stop_signal();
  std::fprintf(
      stderr,
      "swell: %s after %.2f of %d samples per pixel (%llu samples); the outputs hold them%s%s\n",
      sig ? (sig == SIGINT ? "interrupted (SIGINT)" : "terminated (SIGTERM)")
          : "stopped at the time limit",
      spp_done, settings.spp, static_cast<unsigned long long>(samples_done),
      options.checkpoint.empty() ? "" : "; continue with --resume ", options.checkpoint.c_str());
  return sig ? 128 + sig : 0;
}

}  // namespace

nlohmann::json DenoisedImage::to_json() const {
  return {{"seconds", seconds},
          {"filter", "RT"},
          {"hdr", true},
          {"auxiliary", auxiliary},
          {"library", loaded_denoiser_library().string()}};
}

DenoisedImage denoise_image(const Image& color, const Image* albedo, const Image* normal,
                            const std::string& what) {
  auto rgb = [&](const Image* image, const char* name) -> const float* {
    if (image == nullptr) return nullptr;
    if (image->width != color.width || image->height != color.height || image->channels != 3) {
      throw Error(what + ": the " + name + " image is not " + std::to_string(color.width) + "x" +
                  std::to_string(color.height) + " with 3 channels");
    }
    return image->pixels.data();
  };
  DenoiseInput in;
  in.width = color.width;
  in.height = color.height;
  in.color = rgb(&color, "colour");
  in.albedo = rgb(albedo, "albedo");
  in.normal = rgb(normal, "normal");
  DenoisedImage d;
  if (in.albedo) d.auxiliary.push_back("albedo");
  if (in.normal) d.auxiliary.push_back("normal");
  const auto start = std::chrono::steady_clock::now();
  d.image = Image{color.width, color.height, 3, denoise(in, what)};
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return d;
}

DenoisedImage denoise_render(const Film& film, const RenderSettings& settings,
                             const std::string& what) {
  const Image color{settings.width, settings.height, 3, film.mean_rgb()};
  if (!film.has_aovs() || !settings.aovs.has(Aov::albedo)) {
    return denoise_image(color, nullptr, nullptr, what);
  }
  const AovImages aovs = film.aov_images(settings.aovs);
  const Image albedo{settings.width, settings.height, 3, aovs.albedo};
  std::optional<Image> normal;
  if (settings.aovs.has(Aov::normal))
    normal = Image{settings.width, settings.height, 3, aovs.normal};
  return denoise_image(color, &albedo, normal ? &*normal : nullptr, what);
}

// The table, then each implementation's version and the options its kernels are built with by
// default (a render's stats say what they were built with: --cl-options adds to these).
int run_devices() {
  const std::vector<DeviceInfo> devices = list_devices();
  std::fputs(format_device_table(devices).c_str(), stdout);
  for (const DeviceInfo& d : devices) {
    std::printf("%d: %s, %s; kernels built with %s\n", d.index, d.platform_version.c_str(),
                d.opencl_c_version.c_str(),
                build_options_for(d, "", default_shade_lanes(d)).c_str());
  }
  return 0;
}

// The BVH the render options ask for (--spatial-splits).
BvhBuildOptions bvh_options(const RenderOptions& options) {
  BvhBuildOptions b;
  if (options.spatial_splits) b.spatial_alpha = 1e-5f;
  return b;
}

OpenDevices open_devices(const std::vector<DeviceInfo>& infos, Scene scene, Bvh bvh,
                         const std::string& cl_options) {
  OpenDevices d;
  for (const DeviceInfo& info : infos) d.contexts.push_back(std::make_unique<DeviceContext>(info));
  const size_t n = d.contexts.size();
  // Each step on every device side by side; the first error, after all have ended.
  const auto on_every_device = [n](const std::function<void(size_t)>& step) {
    std::vector<std::future<void>> steps;
    for (size_t i = 0; i < n; ++i) steps.push_back(std::async(std::launch::async, step, i));
    for (std::future<void>& s : steps) s.get();
  };
  std::vector<std::optional<DeviceScene>> uploaded(n);
  on_every_device([&](size_t i) { uploaded[i].emplace(*d.contexts[i], scene, bvh); });
  scene = Scene();
  bvh = Bvh();
  return_free_memory();
  d.renderers.resize(n);
  on_every_device([&](size_t i) {
    d.renderers[i] =
        std::make_unique<Renderer>(*d.contexts[i], std::move(*uploaded[i]), cl_options);
    uploaded[i].reset();
  });
  return_free_memory();  // what the compilers used for a while
  for (const auto& r : d.renderers) d.pointers.push_back(r.get());
  return d;
}

namespace {

// The policies of this render, whichever way it is split: progress on stderr, the stop signals,
// --time-limit, --checkpoint every --checkpoint-interval and the --snapshot-spp images (whose
// rows go to `snapshots`), with the memory budget.
RenderControl make_control(const RenderOptions& options, const RenderSettings& settings,
                           const OutputPlan& plan, const nlohmann::json& identity,
                           size_t device_count, ProgressPrinter& progress,
                           nlohmann::json& snapshots) {
  const uint64_t pixels = static_cast<uint64_t>(settings.width) * settings.height;
  RenderControl control;
  control.on_progress = [&progress](uint64_t done, uint64_t total, double elapsed) {
    progress(done, total, elapsed);
  };
  control.stop_requested = [] { return stop_signal() != 0; };
  control.time_limit_s = options.time_limit_s;
  control.device_memory_limit = options.device_memory_mib << 20;
  control.host_bytes =
      pixels * host_bytes_per_pixel(device_count,
                                    !options.checkpoint.empty() || !plan.snapshot_spp.empty(),
                                    !options.checkpoint.empty(), settings.aovs.any());
  if (!options.checkpoint.empty()) {
    control.checkpoint_interval_s = options.checkpoint_interval_s;
    control.on_checkpoint = [&options, &identity](const FilmPrefix& p) {
      write_checkpoint(options.checkpoint, identity, p.samples_done, p.film, p.sums);
    };
  }
  for (int spp : plan.snapshot_spp) control.snapshot_at.push_back(uint64_t(spp) * pixels);
  control.on_snapshot = [&plan, &snapshots, pixels, settings](const Film& film, uint64_t done,
                                                              double elapsed) {
    int spp = static_cast<int>(done / pixels);
    std::string path = plan.snapshot_path(spp);
    nlohmann::json row = {{"spp", spp}, {"seconds", elapsed}, {"file", path}};
    try {  // a snapshot that cannot be written is named; the render goes on
      write_image(path, settings.aovs.any() && takes_aov_layers(path)
                            ? image_with_aov_layers(film, settings.aovs)
                            : Image{settings.width, settings.height, 3, film.mean_rgb()});
    } catch (const Error& e) {
      std::fprintf(stderr, "swell: error: %s\n", e.what());
      row["error"] = e.what();
    }
    snapshots.push_back(row);
  };
  return control;
}

}  // namespace

// This process alone, on one device or split across several.
Rendered render_in_process(const OpenDevices& devices, const RenderSettings& settings,
                           const Camera& camera, const RenderControl& control,
                           const std::optional<Checkpoint>& resume, const RenderOptions& options) {
  const uint64_t pixels = static_cast<uint64_t>(settings.width) * settings.height;
  LocalRender local = render_local(devices.pointers, settings, camera, control,
                                   resume ? &*resume : nullptr, pixels * options.chunk_spp);
  Rendered r;
  r.result = std::move(local.result);
  r.sums = std::move(local.sums);
  if (devices.pointers.size() > 1) {
    r.table = format_split_stats_table(r.result.stats, local.shares);
    r.stats = split_stats_to_json(r.result.stats, local.shares);
    r.stats["chunk_spp"] = options.chunk_spp;
  } else {
    r.table = format_stats_table(r.result.stats);
    r.stats = stats_to_json(r.result.stats);
  }
  return r;
}

namespace {

// One rank of an MPI job (host/mpi/distributed_render.h), on every device of --device.
Rendered render_in_job(mpi::Job& job, const OpenDevices& devices, const RenderSettings& settings,
                       const Camera& camera, const RenderControl& control,
                       const std::optional<Checkpoint>& resume, const RenderOptions& options) {
  mpi::DistributedControl dc;
  dc.render = control;
  dc.resume = resume ? &*resume : nullptr;
  dc.chunk_spp = options.chunk_spp;
  mpi::DistributedResult d = mpi::render_distributed(job, devices.pointers, settings, camera, dc);
  Rendered r;
  r.root = d.root;
  if (!d.root) return r;
  r.result = std::move(d.result);
  r.sums = std::move(d.sums);
  r.table = format_stats_table(r.result.stats);
  r.stats = stats_to_json(r.result.stats);
  r.stats["chunk_spp"] = options.chunk_spp;
  r.stats["mpi"] = d.report;
  return r;
}

bool is_auto(std::string spec) {
  std::transform(spec.begin(), spec.end(), spec.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return spec == "auto";
}

// The devices of --device, checked against what the render asks of them.
std::vector<DeviceInfo> select_render_devices(const RenderOptions& options,
                                              const OutputPlan& plan) {
  if (options.chunk_spp <= 0) {
    throw Error("--chunk-spp " + std::to_string(options.chunk_spp) + ": must be positive");
  }
  load_opencl_drivers_for(options.device);  // a render opens these devices and no others
  std::vector<DeviceInfo> infos;
  if (is_auto(options.device)) {
    const AutoChoice choice = choose_auto_device(auto_device_cache_file());
    std::fprintf(stderr, "--device auto: %s (%s): %s\n", choice.device.name.c_str(),
                 choice.device.platform_name.c_str(), choice.how.c_str());
    infos = {choice.device};
  } else {
    infos = select_devices(options.device);
  }
  if (infos.size() > 1 && !plan.snapshot_spp.empty()) {
    throw Error("--snapshot-spp: snapshots are written by one device only, not with --device " +
                options.device);
  }
  return infos;
}

// Every output of a finished (or stopped) render, the checkpoint first, then the images and the
// statistics: one that fails is named and the others are still written. Returns whether every
// one was written, the snapshots written during the render included.
bool write_outputs(Rendered& r, const RenderSettings& settings, const OutputPlan& plan,
                   const nlohmann::json& identity, const nlohmann::json& snapshots,
                   const RenderOptions& options) {
  bool written = true;
  if (!options.checkpoint.empty()) {
    try {
      write_checkpoint(options.checkpoint, identity, r.result.film.total_samples(), r.result.film,
                       r.sums);
    } catch (const Error& e) {
      std::fprintf(stderr, "swell: error: %s\n", e.what());
      written = false;
    }
  }
  for (const nlohmann::json& s : snapshots) written = written && !s.contains("error");
  if (!snapshots.empty()) r.stats["snapshots"] = snapshots;
  return write_results(r.result, settings, plan, r.table, r.stats, options) && written;
}

// The render of this process: alone (job == nullptr), or as one rank of an MPI job. Rank 0 of
// a job does what a process alone does; the other ranks only render: no outputs, checkpoints,
// progress or scene summary, since rank 0 has them all.
int render_here(const RenderOptions& options, mpi::Job* job) {
  const bool worker = job != nullptr && !job->root();
  // Everything that can be wrong with the request is checked before the device is touched.
  check_seconds(options);
  SceneFile scene_file = read_scene_file(options.scene);
  apply_environment_options(scene_file, options);
  const RenderSettings settings = resolve_settings(scene_file, options);
  if (job && !options.snapshot_spp.empty()) {
    throw Error(
        "--snapshot-spp is not available under mpirun: the ranks reduce whole chunks, which do "
        "not end at every sample count; render the snapshots without mpirun");
  }
  const OutputPlan plan = worker ? OutputPlan{} : plan_outputs(options, settings);
  std::optional<Checkpoint> resume;
  if (!options.resume.empty() && !worker) resume = read_checkpoint(options.resume);
  Scene scene = load_scene_reporting(scene_file, options, !worker);
  if (!worker) warn_unreachable_lights(scene, settings);
  const Camera camera = resolve_camera(scene_file, scene, options, settings, !worker);
  if (!worker) check_output_roles(plan, options, scene, settings);
  // Without the library, --denoise fails now, saying how to install it, not after the render.
  if (settings.denoise && !worker) load_denoiser("--denoise");

  // What a checkpoint is keyed by; hashing the scene is only worth it when one is read or written.
  nlohmann::json identity;
  if (resume || !options.checkpoint.empty()) identity = render_identity(settings, camera, scene);
  const uint64_t pixels = static_cast<uint64_t>(settings.width) * settings.height;
  if (resume) check_resume(*resume, identity, options, settings, pixels);

  const std::vector<DeviceInfo> infos = select_render_devices(options, plan);
  Bvh bvh = build_bvh(scene.triangles, bvh_options(options));
  if (!options.quiet && !worker) print_scene_summary(scene, bvh, infos);
  // The scene and its BVH go to the devices, which free them once uploaded: nothing reads them
  // after this (the checkpoint identity was hashed above).
  OpenDevices devices = open_devices(infos, std::move(scene), std::move(bvh), options.cl_options);
  // Once the programs are built, so that a signal from then on stops the render gracefully. A
  // rank of a job only ever stops gracefully (core/stop_signal.h); the ranks then agree to start.
  install_stop_signal_handlers(job == nullptr);
  if (job) job->agree_setup("");

  ProgressPrinter progress(pixels, options.quiet);
  nlohmann::json snapshots = nlohmann::json::array();
  const RenderControl control =
      make_control(options, settings, plan, identity, infos.size(), progress, snapshots);
  Rendered r = job ? render_in_job(*job, devices, settings, camera, control, resume, options)
                   : render_in_process(devices, settings, camera, control, resume, options);
  if (!r.root) return stop_signal() ? 128 + stop_signal() : 0;
  print_warnings(r.result.warnings);
  const bool written = write_outputs(r, settings, plan, identity, snapshots, options);
  const int code = report_stop(r.result, settings, options, pixels);
  return written ? code : 1;
}

}  // namespace

int run_render(const std::function<const RenderOptions&()>& read_options) {
  if (!mpi::launched_by_mpirun()) return render_here(read_options(), nullptr);
  mpi::Job job;
  return job.run([&] { return render_here(read_options(), &job); });
}

}  // namespace swell
