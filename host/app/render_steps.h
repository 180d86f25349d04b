// The steps of `swell render` (app/render_command.cpp) that the Python module (python/module.cpp)
// takes too, so that a render from Python is the command line's render: the same settings, scene,
// camera, devices, render loop, statistics and denoiser, and the same messages.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/commands.h"
#include "bvh/bvh_builder.h"
#include "cl/device.h"
#include "image/image_io.h"
#include "render/checkpoint.h"
#include "render/renderer.h"
#include "scene/scene_file.h"

namespace swell {

// The settings of the render: defaults, then the scene file's, then the command line's; checked.
RenderSettings resolve_settings(const SceneFile& scene_file, const RenderOptions& options);

// Throws swell::Error when --time-limit or --checkpoint-interval is not a usable number.
void check_seconds(const RenderOptions& options);

// The command line's environment in place of the scene file's (scene_file.environment, which
// load_scene reads).
void apply_environment_options(SceneFile& scene_file, const RenderOptions& options);

// The scene's triangles, materials, textures and environment, with the loader's warnings printed
// when `report`. A scene with no light at all gets a white sky (with a warning).
Scene load_scene_reporting(const SceneFile& scene_file, const RenderOptions& options, bool report);

// The scene file's camera (or the glTF model's that --camera names, its first perspective one, or
// one framing the scene), with the command line's changes; throws swell::Error naming the option
// (or the scene's camera) when it is unusable. `report`: whether to warn that a glTF scene without
// a camera is framed from +z.
Camera resolve_camera(const SceneFile& scene_file, const Scene& scene, const RenderOptions& options,
                      const RenderSettings& settings, bool report);

// Warns that punctual lights add nothing with --lights bsdf (no BSDF ray hits a delta light).
void warn_unreachable_lights(const Scene& scene, const RenderSettings& settings);

// A checkpoint to continue (--resume) must belong to this render (`identity`, render_identity)
// and hold no more than --spp; throws swell::Error naming the file and the first difference.
void check_resume(const Checkpoint& resume, const nlohmann::json& identity,
                  const RenderOptions& options, const RenderSettings& settings, uint64_t pixels);

// The BVH the render options ask for (--spatial-splits).
BvhBuildOptions bvh_options(const RenderOptions& options);

// The devices of --device, each with the scene uploaded and the program built for it. The
// uploads, then the builds, run side by side, since each one is mostly one core's work. The scene
// and its BVH are freed between the two: every device holds what it renders by then (a CPU device
// reads the packed texels in place, DeviceScene::read_in_place), and the compiler's memory would
// otherwise come on top of both copies.
struct OpenDevices {
  std::vector<std::unique_ptr<DeviceContext>> contexts;
  std::vector<std::unique_ptr<Renderer>> renderers;
  std::vector<Renderer*> pointers;
};
OpenDevices open_devices(const std::vector<DeviceInfo>& infos, Scene scene, Bvh bvh,
                         const std::string& cl_options);

// What a render produced, however it was split: the film of the samples summed in order and its
// double sums (when the chunks were summed on the host), the table and the stats JSON. `root` is
// false on the ranks of an MPI job other than rank 0, which have nothing to write.
struct Rendered {
  bool root = true;
  RenderResult result;
  std::vector<double> sums;
  std::string table;
  nlohmann::json stats;
};

// This process alone, on one device or split across several.
Rendered render_in_process(const OpenDevices& devices, const RenderSettings& settings,
                           const Camera& camera, const RenderControl& control,
                           const std::optional<Checkpoint>& resume, const RenderOptions& options);

// A render's image denoised (--denoise, image/denoise.h), with the auxiliary images it had and the
// seconds the denoiser took: what the stats JSON's "denoise" says.
struct DenoisedImage {
  Image image;
  double seconds = 0.0;
  std::vector<std::string> auxiliary;  // "albedo", "normal": the AOVs it was given
  nlohmann::json to_json() const;
};
// `color` (and the optional AOV images, 3 channels each, the same size) through OIDN's RT filter.
DenoisedImage denoise_image(const Image& color, const Image* albedo, const Image* normal,
                            const std::string& what);
// The film's image denoised, with its albedo AOV (and its normal AOV, which OIDN takes only with
// an albedo) as auxiliary images when the render has them (--aov albedo,normal).
DenoisedImage denoise_render(const Film& film, const RenderSettings& settings,
                             const std::string& what);

}  // namespace swell
