#include "render/device_scene.h"

namespace swell {

std::vector<ShadingTriangle> shading_triangles(const Scene& scene) {
  std::vector<ShadingTriangle> out(scene.triangles.size());
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const Triangle& t = scene.triangles[i];
    ShadingTriangle& s = out[i];
    for (int a = 0; a < 3; ++a) {
      s.v0[a] = t.v[0][a];
      s.v1[a] = t.v[1][a];
      s.v2[a] = t.v[2][a];
    }
    glm::vec3 n = glm::normalize(glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]));
    for (int a = 0; a < 3; ++a) s.normal[a] = n[a];
    s.material = t.material;
    s.light_pdf_area = 0.0f;
    s.pad0 = s.pad1 = 0;
  }
  return out;
}

std::vector<::Material> device_materials(const Scene& scene) {
  std::vector<::Material> out;
  for (const SceneMaterial& m : scene.materials) {
    ::Material d{};
    for (int a = 0; a < 3; ++a) {
      d.albedo[a] = m.albedo[a];
      d.emission[a] = m.emission[a];
    }
    d.emissive = m.is_emissive() ? 1 : 0;
    out.push_back(d);
  }
  if (out.empty()) out.push_back(::Material{});
  return out;
}

std::vector<Emitter> build_emitter_table(const Scene& scene,
                                         std::vector<ShadingTriangle>& triangles) {
  std::vector<Emitter> emitters;
  std::vector<double> power;
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const Triangle& t = scene.triangles[i];
    const SceneMaterial& m = scene.materials[static_cast<size_t>(t.material)];
    if (!m.is_emissive()) continue;
    // Rec. 709 luminance of the emitted radiance.
    double luminance = 0.2126 * m.emission.x + 0.7152 * m.emission.y + 0.0722 * m.emission.z;
    double p = static_cast<double>(t.area()) * std::max(luminance, 1e-6);
    Emitter e{};
    e.triangle = static_cast<int>(i);
    e.area = t.area();
    emitters.push_back(e);
    power.push_back(p);
  }
  double total = 0.0;
  for (double p : power) total += p;
  double running = 0.0;
  for (size_t i = 0; i < emitters.size(); ++i) {
    running += power[i];
    emitters[i].pdf_select = static_cast<float>(power[i] / total);
    emitters[i].cdf = static_cast<float>(running / total);
    triangles[static_cast<size_t>(emitters[i].triangle)].light_pdf_area =
        emitters[i].pdf_select / emitters[i].area;
  }
  if (!emitters.empty()) emitters.back().cdf = 1.0f;  // exact, whatever the rounding
  return emitters;
}

namespace {

template <typename T>
cl::Buffer upload(const DeviceContext& device, const std::vector<T>& data, size_t& bytes) {
  // A zero-sized buffer is invalid in OpenCL; keep one element.
  std::vector<T> copy = data.empty() ? std::vector<T>(1) : data;
  bytes += copy.size() * sizeof(T);
  return cl::Buffer(device.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                    copy.size() * sizeof(T), copy.data());
}

}  // namespace

DeviceScene::DeviceScene(const DeviceContext& device, const Scene& scene, const Bvh& bvh) {
  std::vector<ShadingTriangle> tris = shading_triangles(scene);
  std::vector<Emitter> table = build_emitter_table(scene, tris);
  num_emitters = static_cast<int>(table.size());
  nodes = upload(device, bvh.nodes, bytes);
  blocks = upload(device, bvh.blocks, bytes);
  triangles = upload(device, tris, bytes);
  materials = upload(device, device_materials(scene), bytes);
  emitters = upload(device, table, bytes);
}

}  // namespace swell
