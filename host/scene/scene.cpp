#include "scene/scene.h"

#include <algorithm>
#include <cmath>

namespace swell {

size_t Scene::emissive_triangle_count() const {
  return static_cast<size_t>(std::count_if(
      triangles.begin(), triangles.end(),
      [&](const Triangle& t) { return materials[static_cast<size_t>(t.material)].is_emissive(); }));
}

Bounds Scene::bounds() const {
  Bounds b;
  for (const Triangle& t : triangles) {
    for (const glm::vec3& v : t.v) b.grow(v);
  }
  return b;
}

int Scene::find_or_add_material(const std::string& name) {
  for (size_t i = 0; i < materials.size(); ++i) {
    if (materials[i].name == name) return static_cast<int>(i);
  }
  materials.push_back(SceneMaterial{name});
  return static_cast<int>(materials.size() - 1);
}

Camera default_camera(const Bounds& bounds, float fov_degrees) {
  Camera c;
  c.fov_degrees = fov_degrees;
  if (bounds.empty()) return c;
  glm::vec3 half = 0.5f * bounds.extent();
  float tan_half = std::tan(glm::radians(fov_degrees) * 0.5f);
  // 5% margin around the framed extent; the front face of the box sits at half.z.
  float distance = 1.05f * std::max(half.x, half.y) / tan_half + half.z;
  c.look_at = bounds.center();
  c.position = c.look_at + glm::vec3(0.0f, 0.0f, std::max(distance, 1e-3f));
  return c;
}

}  // namespace swell
