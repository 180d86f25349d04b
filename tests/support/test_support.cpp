#include "support/test_support.h"

#include <sys/wait.h>
#include <algorithm>

#include <array>
#include <cstdio>
#include <cstring>

#include "core/error.h"
#include "scene/obj_loader.h"
#include "scene/scene_file.h"

namespace swell {
const std::map<std::string_view, std::string_view>& embedded_test_kernel_files();
}

namespace swell::test {

std::filesystem::path shared_dir() {
  return std::filesystem::path(SWELL_SHARED_DIR);
}

const DeviceContext& default_device() {
  static DeviceContext device(select_device(""));
  return device;
}

std::unique_ptr<DeviceContext> device_named(const std::string& needle) {
  std::string lower_needle = needle;
  std::transform(lower_needle.begin(), lower_needle.end(), lower_needle.begin(), ::tolower);
  for (const DeviceInfo& d : list_devices()) {
    std::string name = d.name;
    std::transform(name.begin(), name.end(), name.begin(), ::tolower);
    if (name.find(lower_needle) != std::string::npos) return std::make_unique<DeviceContext>(d);
  }
  return nullptr;
}

SourceFiles kernel_and_probe_files() {
  SourceFiles files = embedded_kernel_files();
  for (const auto& [name, text] : embedded_test_kernel_files()) files.emplace(name, text);
  return files;
}

Scene load_shared_obj(const std::string& relative, const glm::mat4& transform) {
  Scene scene;
  Warnings warnings;
  load_obj(shared_dir() / "scenes" / relative, transform, scene, warnings);
  return scene;
}

RenderResult render(const DeviceContext& device, const Scene& scene, const RenderSettings& settings,
                    const Camera& camera) {
  Bvh bvh = build_bvh(scene.triangles);
  Renderer renderer(device, scene, bvh);
  return renderer.render(settings, camera);
}

Scene floor_scene(const SceneMaterial& m) {
  Scene scene;
  scene.materials.push_back(m);
  const glm::vec3 a(-2, 0, -2), b(2, 0, -2), c(2, 0, 2), d(-2, 0, 2);
  auto uv = [](glm::vec3 p) { return glm::vec2((p.x + 2.0f) / 4.0f, (2.0f - p.z) / 4.0f); };
  for (const auto& tri : {std::array<glm::vec3, 3>{a, d, c}, std::array<glm::vec3, 3>{a, c, b}}) {
    Triangle t{{tri[0], tri[1], tri[2]}, 0};
    t.has_uvs = true;
    for (int k = 0; k < 3; ++k) t.uv[k] = uv(tri[k]);
    scene.triangles.push_back(t);
  }
  return scene;
}

Camera top_camera() {
  Camera camera;
  camera.position = glm::vec3(0.0f, 3.0f, 0.0f);
  camera.look_at = glm::vec3(0.0f);
  camera.up = glm::vec3(0.0f, 0.0f, -1.0f);
  camera.fov_degrees = 60.0f;
  return camera;
}

void add_sun(Scene& scene, glm::vec3 direction, glm::vec3 irradiance) {
  PunctualLight sun;
  sun.type = PunctualLight::Type::directional;
  sun.direction = glm::normalize(direction);
  sun.intensity = irradiance;
  scene.punctual_lights.push_back(sun);
}

Scene closed_box(glm::vec3 albedo, glm::vec3 emission) {
  Scene scene;
  scene.materials.push_back(SceneMaterial{"wall", albedo, emission});
  append_inward_box(scene, 0);
  return scene;
}

Scene closed_sphere(int subdivisions, glm::vec3 albedo, glm::vec3 emission) {
  const float g = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<glm::vec3> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                              {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                              {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  const int f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                        {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                        {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                        {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  std::vector<std::array<glm::vec3, 3>> tris;
  for (const auto& t : f) {
    tris.push_back({glm::normalize(v[t[0]]), glm::normalize(v[t[1]]), glm::normalize(v[t[2]])});
  }
  for (int s = 0; s < subdivisions; ++s) {
    std::vector<std::array<glm::vec3, 3>> next;
    for (const auto& t : tris) {
      glm::vec3 a = glm::normalize(t[0] + t[1]), b = glm::normalize(t[1] + t[2]),
                c = glm::normalize(t[2] + t[0]);
      next.push_back({t[0], a, c});
      next.push_back({t[1], b, a});
      next.push_back({t[2], c, b});
      next.push_back({a, b, c});
    }
    tris = next;
  }
  Scene scene;
  scene.materials.push_back(SceneMaterial{"wall", albedo, emission});
  for (const auto& t : tris) {
    Triangle tri{{t[0], t[1], t[2]}, 0};
    glm::vec3 n = glm::cross(tri.v[1] - tri.v[0], tri.v[2] - tri.v[0]);
    if (glm::dot(n, tri.v[0]) > 0.0f) std::swap(tri.v[1], tri.v[2]);  // face the centre
    scene.triangles.push_back(tri);
  }
  return scene;
}

glm::vec3 random_direction(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (;;) {
    glm::vec3 v(u(rng), u(rng), u(rng));
    float l2 = glm::dot(v, v);
    if (l2 > 1e-4f && l2 <= 1.0f) return v / std::sqrt(l2);
  }
}

ProjectScene cornell_box() {
  Warnings w;
  SceneFile f = read_scene_file(std::filesystem::path(SWELL_SOURCE_DIR) /
                                "scenes/cornell-box/cornell-box.json");
  return ProjectScene{load_scene(f, w), *f.camera};
}

bool films_bit_identical(const Film& a, const Film& b) {
  return a.sum.size() == b.sum.size() &&
         std::memcmp(a.sum.data(), b.sum.data(), a.sum.size() * sizeof(float)) == 0 &&
         a.count == b.count;
}

bool films_radiance_bit_identical(const Film& a, const Film& b) {
  if (a.sum.size() != b.sum.size() || a.count != b.count) return false;
  for (size_t i = 0; i < a.sum.size(); i += 4) {
    if (std::memcmp(&a.sum[i], &b.sum[i], 3 * sizeof(float)) != 0) return false;
  }
  return true;
}

CommandResult run_command(const std::string& command) {
  FILE* p = popen(("(" + command + ") 2>&1").c_str(), "r");
  if (!p) return {-1, "popen failed: " + command};
  std::string out;
  std::array<char, 4096> buf;
  while (size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

}  // namespace swell::test
