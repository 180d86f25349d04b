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

namespace {

bool finite(const glm::vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

std::optional<CameraProblem> camera_problem(const Camera& c) {
  using Part = CameraProblem::Part;
  const glm::vec3 parts[] = {c.position, c.look_at, c.up};
  const Part names[] = {Part::position, Part::look_at, Part::up};
  for (int i = 0; i < 3; ++i) {
    if (!finite(parts[i])) return CameraProblem{names[i], "must be finite"};
  }
  // Camera rays start at the position: beyond the scene's coordinate limit their traversal
  // overflows too; and beyond it, the point looked at could make the view direction overflow.
  if (!within_coordinate_limit(c.position)) {
    return CameraProblem{Part::position, std::string("is ") + kBeyondCoordinateLimit};
  }
  if (!within_coordinate_limit(c.look_at)) {
    return CameraProblem{Part::look_at, std::string("is ") + kBeyondCoordinateLimit};
  }
  if (!(c.fov_degrees > 0.0f && c.fov_degrees < 180.0f)) {
    return CameraProblem{Part::fov, "must be between 0 and 180 degrees"};
  }
  const glm::vec3 forward = c.look_at - c.position;
  if (glm::length(forward) == 0.0f) {
    return CameraProblem{Part::look_at,
                         "must differ from the camera position (the view direction is zero)", true};
  }
  // The right vector as make_frame_constants computes it: an up along the view direction, too
  // small or too large to normalise leaves it zero or not finite.
  const glm::vec3 right = glm::normalize(glm::cross(glm::normalize(forward), c.up));
  if (!finite(right) || !(glm::length(right) > 0.5f)) {
    return CameraProblem{Part::up, "must not be parallel to the view direction (nor zero)", true};
  }
  return std::nullopt;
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
