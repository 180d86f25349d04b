#include "support/test_support.h"

#include <algorithm>

#include "core/error.h"
#include "scene/obj_loader.h"

namespace swell {
const std::map<std::string_view, std::string_view>& embedded_test_kernel_files();
}

namespace swell::test {

std::filesystem::path shared_dir() { return std::filesystem::path(SWELL_SHARED_DIR); }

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

RenderResult render(const DeviceContext& device, const Scene& scene,
                    const RenderSettings& settings, const Camera& camera) {
  Bvh bvh = build_bvh(scene.triangles);
  Renderer renderer(device, scene, bvh);
  return renderer.render(settings, camera);
}

Scene closed_box(glm::vec3 albedo, glm::vec3 emission) {
  Scene scene;
  scene.materials.push_back(SceneMaterial{"wall", albedo, emission});
  auto corner = [](int x, int y, int z) {
    return glm::vec3(x ? 1.0f : -1.0f, y ? 1.0f : -1.0f, z ? 1.0f : -1.0f);
  };
  const int faces[6][4][3] = {
      {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}}, {{0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}},
      {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}}, {{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}},
      {{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}}, {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}},
  };
  for (const auto& f : faces) {
    glm::vec3 q[4];
    for (int i = 0; i < 4; ++i) q[i] = corner(f[i][0], f[i][1], f[i][2]);
    scene.triangles.push_back(Triangle{{q[0], q[1], q[2]}, 0});
    scene.triangles.push_back(Triangle{{q[0], q[2], q[3]}, 0});
  }
  // Wind every triangle so its normal points into the box (the emitting side).
  for (Triangle& t : scene.triangles) {
    glm::vec3 n = glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]);
    glm::vec3 centroid = (t.v[0] + t.v[1] + t.v[2]) / 3.0f;
    if (glm::dot(n, -centroid) < 0.0f) std::swap(t.v[1], t.v[2]);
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

}  // namespace swell::test
