#include "render/device_scene.h"

namespace swell {

namespace {

// Vertex normals that all equal the geometric normal (within rounding) shade like a flat
// triangle, so they are dropped: the Cornell box's walls then cost no normal interpolation.
bool is_flat(const Triangle& t, const glm::vec3& ng) {
  if (!t.has_normals) return true;
  for (const glm::vec3& n : t.n) {
    if (glm::dot(n, ng) < 0.99999f) return false;
  }
  return true;
}

float mean(const glm::vec3& c) {
  return (c.x + c.y + c.z) / 3.0f;
}

}  // namespace

std::vector<ShadingTriangle> shading_triangles(const Scene& scene,
                                               std::vector<VertexNormals>* normals) {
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
    s.normals = -1;
    s.pad1 = 0;
    if (normals && !is_flat(t, n)) {
      s.normals = static_cast<int>(normals->size());
      VertexNormals vn{};
      for (int a = 0; a < 3; ++a) {
        vn.n0[a] = t.n[0][a];
        vn.n1[a] = t.n[1][a];
        vn.n2[a] = t.n[2][a];
      }
      normals->push_back(vn);
    }
  }
  return out;
}

::Material device_material(const SceneMaterial& m) {
  ::Material d{};
  for (int a = 0; a < 3; ++a) {
    d.diffuse[a] = m.diffuse[a];
    d.glossy[a] = m.glossy[a];
    d.mirror[a] = m.mirror[a];
    d.glass[a] = m.glass[a];
    d.emission[a] = m.emission[a];
  }
  d.emissive = m.is_emissive() ? 1 : 0;
  d.alpha = m.roughness * m.roughness;
  d.ior = m.ior;
  d.glass_alpha = m.glass_roughness * m.glass_roughness;
  d.kind = is_nonzero(m.glass)                            ? SWELL_KIND_GLASS
           : is_nonzero(m.glossy) || is_nonzero(m.mirror) ? SWELL_KIND_GLOSSY
                                                          : SWELL_KIND_DIFFUSE;
  // Lobe selection by estimated albedo: each lobe's colour mean (a lobe scales at most that much
  // energy), so a dim lobe is rarely sampled and a black one never.
  const float weight[4] = {mean(m.diffuse), mean(m.glossy), mean(m.mirror), mean(m.glass)};
  float total = weight[0] + weight[1] + weight[2] + weight[3];
  if (total > 0.0f) {
    float running = 0.0f;
    for (int l = 0; l < 4; ++l) {
      running += weight[l];
      // Summed in the order of `total`, so the last present lobe reaches it exactly: 1, whatever
      // the rounding of the division.
      d.lobe_cdf[l] = running == total ? 1.0f : running / total;
    }
  }
  return d;
}

std::vector<::Material> device_materials(const Scene& scene) {
  std::vector<::Material> out;
  for (const SceneMaterial& m : scene.materials) out.push_back(device_material(m));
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
  std::vector<VertexNormals> vertex_normals;
  std::vector<ShadingTriangle> tris = shading_triangles(scene, &vertex_normals);
  std::vector<Emitter> table = build_emitter_table(scene, tris);
  num_emitters = static_cast<int>(table.size());
  nodes = upload(device, bvh.nodes, bytes);
  blocks = upload(device, bvh.blocks, bytes);
  triangles = upload(device, tris, bytes);
  std::vector<::Material> mats = device_materials(scene);
  for (const Triangle& t : scene.triangles) {
    all_diffuse = all_diffuse && mats[static_cast<size_t>(t.material)].kind == SWELL_KIND_DIFFUSE;
  }
  materials = upload(device, mats, bytes);
  emitters = upload(device, table, bytes);
  normals = upload(device, vertex_normals, bytes);
}

}  // namespace swell
