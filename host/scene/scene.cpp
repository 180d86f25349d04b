#include "scene/scene.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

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

std::optional<PunctualLightProblem> punctual_light_problem(const PunctualLight& light) {
  using Type = PunctualLight::Type;
  if (!finite(light.intensity)) return PunctualLightProblem{"intensity", "must be finite"};
  if (glm::any(glm::lessThan(light.intensity, glm::vec3(0.0f)))) {
    return PunctualLightProblem{"intensity", "must be non-negative"};
  }
  if (light.type != Type::directional) {
    if (!finite(light.position)) return PunctualLightProblem{"position", "must be finite"};
    if (!within_coordinate_limit(light.position)) {
      return PunctualLightProblem{"position", std::string("is ") + kBeyondCoordinateLimit};
    }
  }
  if (light.type != Type::point) {
    if (!finite(light.direction)) return PunctualLightProblem{"direction", "must be finite"};
    // Normalising it must give a finite unit vector (a denormal length would not).
    const glm::vec3 unit = light.direction / glm::length(light.direction);
    if (!(glm::length(light.direction) > 0.0f) || !finite(unit)) {
      return PunctualLightProblem{"direction", "must not be zero"};
    }
  }
  if (light.type == Type::spot) {
    constexpr float kHalfPi = 1.57079632679489662f;
    if (!std::isfinite(light.inner_cone) || !(light.inner_cone >= 0.0f)) {
      return PunctualLightProblem{"inner_angle", "must be at least 0"};
    }
    if (!std::isfinite(light.outer_cone) || !(light.outer_cone <= kHalfPi)) {
      return PunctualLightProblem{"outer_angle", "must be at most 90 degrees"};
    }
    if (!(light.inner_cone < light.outer_cone)) {
      return PunctualLightProblem{"inner_angle", "must be less than outer_angle"};
    }
  }
  return std::nullopt;
}

PunctualLight gltf_punctual_light(const std::string& type, const std::string& name,
                                  const glm::vec3& colour, float intensity,
                                  const glm::vec3& position, const glm::vec3& direction,
                                  float inner_cone, float outer_cone) {
  PunctualLight l;
  if (type == "point") {
    l.type = PunctualLight::Type::point;
  } else if (type == "spot") {
    l.type = PunctualLight::Type::spot;
  } else if (type == "directional") {
    l.type = PunctualLight::Type::directional;
  } else {
    throw Error("light type '" + type + "' is not point, spot or directional");
  }
  l.name = name;
  // candela -> W/sr and lux -> W/m^2 alike (docs/scene-format.md, "Light units").
  l.intensity = colour * (intensity / kLumensPerWatt);
  l.position = position;
  const float length = glm::length(direction);
  l.direction = length > 0.0f ? direction / length : direction;
  l.inner_cone = inner_cone;
  l.outer_cone = outer_cone;
  return l;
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

void append_inward_box(Scene& scene, int material) {
  const auto corner = [](int x, int y, int z) {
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
    for (Triangle t :
         {Triangle{{q[0], q[1], q[2]}, material}, Triangle{{q[0], q[2], q[3]}, material}}) {
      // Wound so that the normal points into the box, towards its centre.
      const glm::vec3 n = glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]);
      if (glm::dot(n, -(t.v[0] + t.v[1] + t.v[2])) < 0.0f) std::swap(t.v[1], t.v[2]);
      scene.triangles.push_back(t);
    }
  }
}

}  // namespace swell
