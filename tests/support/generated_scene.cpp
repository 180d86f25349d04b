#include "support/generated_scene.h"

#include <cmath>

namespace swell::test {

GeneratedScene displaced_sphere_in_box(size_t triangles) {
  GeneratedScene g;
  Scene& s = g.scene;
  auto material = [&](const char* name, glm::vec3 diffuse, glm::vec3 emission) {
    SceneMaterial m;
    m.name = name;
    m.diffuse = diffuse;
    m.emission = emission;
    s.materials.push_back(m);
    return static_cast<int>(s.materials.size() - 1);
  };
  const int white = material("white", glm::vec3(0.7f), glm::vec3(0.0f));
  const int red = material("red", glm::vec3(0.6f, 0.05f, 0.05f), glm::vec3(0.0f));
  const int green = material("green", glm::vec3(0.1f, 0.5f, 0.1f), glm::vec3(0.0f));
  const int light = material("light", glm::vec3(0.0f), glm::vec3(17.0f, 12.0f, 4.0f));
  const int sphere = material("sphere", glm::vec3(0.8f, 0.75f, 0.6f), glm::vec3(0.0f));
  // A quad a, b, c, d whose winding (a, b, c) faces into the box.
  auto quad = [&](glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, int m) {
    s.triangles.push_back(Triangle{{a, b, c}, m});
    s.triangles.push_back(Triangle{{a, c, d}, m});
  };
  // The box [-1, 1]^3, open towards +z where the camera is.
  quad({-1, -1, 1}, {1, -1, 1}, {1, -1, -1}, {-1, -1, -1}, white);  // floor, normal +y
  quad({-1, 1, -1}, {1, 1, -1}, {1, 1, 1}, {-1, 1, 1}, white);      // ceiling, normal -y
  quad({-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1}, white);  // back, normal +z
  quad({-1, -1, 1}, {-1, -1, -1}, {-1, 1, -1}, {-1, 1, 1}, red);    // left, normal +x
  quad({1, -1, -1}, {1, -1, 1}, {1, 1, 1}, {1, 1, -1}, green);      // right, normal -x
  const float h = 0.999f, l = 0.25f;                                // the light, facing down
  quad({-l, h, -l}, {l, h, -l}, {l, h, l}, {-l, h, l}, light);
  // The sphere: an n x n/2 grid of quads in (phi, theta), radius displaced by two sine waves, so
  // it is a connected, curved mesh like a scan, with ~n^2 triangles of similar size.
  const size_t box = s.triangles.size();
  const size_t n =
      static_cast<size_t>(std::sqrt(static_cast<double>(triangles > box ? triangles - box : 2)));
  const glm::vec3 centre(0.0f, -0.35f, -0.1f);
  const float pi = 3.14159265f;
  auto p = [&](size_t i, size_t j) {
    float th = pi * static_cast<float>(j) / static_cast<float>(n / 2);
    float ph = 2.0f * pi * static_cast<float>(i % n) / static_cast<float>(n);
    float r = 0.6f * (1.0f + 0.04f * std::sin(23.0f * th) * std::cos(19.0f * ph) +
                      0.015f * std::sin(71.0f * ph + 5.0f * th));
    return centre + glm::vec3(r * std::sin(th) * std::cos(ph), r * std::cos(th),
                              r * std::sin(th) * std::sin(ph));
  };
  for (size_t j = 0; j < n / 2; ++j) {
    for (size_t i = 0; i < n; ++i) {
      glm::vec3 a = p(i, j), b = p(i + 1, j), c = p(i + 1, j + 1), d = p(i, j + 1);
      // Wound so the normal points outwards; the quads at the poles have a degenerate triangle,
      // which every intersector rejects alike.
      s.triangles.push_back(Triangle{{a, b, c}, sphere});
      s.triangles.push_back(Triangle{{a, c, d}, sphere});
    }
  }
  g.camera.position = {0.0f, 0.0f, 3.6f};
  g.camera.look_at = {0.0f, 0.0f, 0.0f};
  g.camera.up = {0.0f, 1.0f, 0.0f};
  g.camera.fov_degrees = 40.0f;
  return g;
}

}  // namespace swell::test
