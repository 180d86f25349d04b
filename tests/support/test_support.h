// Helpers shared by the tests: the shared-data folder, one OpenCL device per process, and
// renders of in-memory scenes.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <random>
#include <string>

#include "bvh/bvh_builder.h"
#include "cl/device.h"
#include "cl/kernel_sources.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace swell::test {

// ../shared next to the source tree (public scenes, reference renders).
std::filesystem::path shared_dir();

// Skips the current test, with a message, when a file under ../shared is absent.
#define SWELL_REQUIRE_SHARED(relative)                                                \
  do {                                                                                \
    if (!std::filesystem::exists(::swell::test::shared_dir() / (relative))) {         \
      GTEST_SKIP() << "needs " << (::swell::test::shared_dir() / (relative)).string() \
                   << ", which is absent (../shared is not part of a user's clone)";  \
    }                                                                                 \
  } while (0)

// Skips the current test when the default scene's OBJ (../shared's CornellBox-Original) is absent.
#define SWELL_REQUIRE_DEFAULT_SCENE() \
  SWELL_REQUIRE_SHARED("scenes/cornell-box/CornellBox-Original.obj")

// The first CPU OpenCL device, created once per process.
const DeviceContext& default_device();

// The device whose name contains `needle` (case-insensitive), or nullptr.
std::unique_ptr<DeviceContext> device_named(const std::string& needle);

// Kernel files plus the test probe kernels (tests/kernels/*.cl, named "kernels/<file>"), for
// building probe programs.
SourceFiles kernel_and_probe_files();

// Loads an OBJ from ../shared/scenes.
Scene load_shared_obj(const std::string& relative, const glm::mat4& transform = glm::mat4(1.0f));

// The project's default scene (scenes/cornell-box/cornell-box.json: ../shared's
// CornellBox-Original) and its camera. Tests that use it start with SWELL_REQUIRE_DEFAULT_SCENE().
struct ProjectScene {
  Scene scene;
  Camera camera;
};
ProjectScene cornell_box();

// Whether two films hold the same sums and sample counts, bit for bit.
bool films_bit_identical(const Film& a, const Film& b);
// The same for the radiance alone: the rays counted in each pixel (Film::sum's w) may differ.
bool films_radiance_bit_identical(const Film& a, const Film& b);

// Runs `command` in a subshell; its exit status (128 + signal when killed) and its stdout and
// stderr together.
struct CommandResult {
  int exit_code;
  std::string output;
};
CommandResult run_command(const std::string& command);

// Renders an in-memory scene on `device`.
RenderResult render(const DeviceContext& device, const Scene& scene, const RenderSettings& settings,
                    const Camera& camera);

// The floor tests' plane: y = 0 over [-2, 2]^2 facing +y, of material `m` (the scene's only one),
// two triangles (a, d, c) with x < z and (a, c, b) with x > z (a, b, c, d the corners from
// (-2, 0, -2) counter-clockwise seen from above), with texture coordinates u = (x + 2) / 4,
// v = (2 - z) / 4, so its tangent T = +x and bitangent B = cross(N, T) = -z. top_camera sees it
// fill the image.
Scene floor_scene(const SceneMaterial& m);

// The floor tests' view: 3 above the origin, looking straight down at the plane y = 0, the
// image's up along -z, a 60 degree field of view.
Camera top_camera();

// Adds a directional light (a sun) travelling along `direction` (normalised here), of irradiance
// `irradiance` on a surface facing it.
void add_sun(Scene& scene, glm::vec3 direction, glm::vec3 irradiance);

// A closed cube [-1, 1]^3 of six quads with normals pointing inwards, all of one material.
Scene closed_box(glm::vec3 albedo, glm::vec3 emission);

// A closed sphere of radius 1 (a subdivided icosahedron, 20 * 4^subdivisions triangles) with
// normals pointing inwards, all of one material.
Scene closed_sphere(int subdivisions, glm::vec3 albedo, glm::vec3 emission);

// Uniformly distributed unit vector.
glm::vec3 random_direction(std::mt19937& rng);

}  // namespace swell::test
