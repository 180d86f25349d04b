#include "scene/obj_loader.h"

#include <tiny_obj_loader.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace swell {
namespace {

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// Why a material cannot be rendered exactly by a Lambertian BRDF, or empty if it can.
std::string unsupported_reason(const tinyobj::material_t& m) {
  if (m.illum >= 3 && m.illum <= 9) {
    static const char* kModels[] = {"",           "",       "",           "reflection",
                                    "glass",      "mirror", "refraction", "refraction with Fresnel",
                                    "reflection", "glass"};
    return "illum " + std::to_string(m.illum) + ": " + kModels[m.illum];
  }
  if (m.specular[0] > 0 || m.specular[1] > 0 || m.specular[2] > 0) {
    if (m.illum != 0 && m.illum != 1) return "specular Ks";
  }
  if (m.dissolve < 1.0f) return "transparency d < 1";
  return {};
}

}  // namespace

void load_obj(const std::filesystem::path& path, const glm::mat4& transform, Scene& scene,
              Warnings& warnings) {
  const std::string name = path.string();
  {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(name + ": file not found");
    if (std::filesystem::is_directory(path, ec))
      throw Error(name + ": is a folder, not an OBJ file");
    std::ifstream probe(path);
    if (!probe) throw Error(name + ": cannot be read (check its permissions)");
  }

  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  config.mtl_search_path = path.parent_path().string();
  tinyobj::ObjReader reader;
  bool ok = reader.ParseFromFile(name, config);
  if (!reader.Warning().empty()) {
    std::istringstream lines(reader.Warning());
    for (std::string line; std::getline(lines, line);) {
      if (!trim(line).empty()) warnings.add(name + ": " + trim(line));
    }
  }
  if (!ok) throw Error(name + ": " + trim(reader.Error()));

  // Materials of this file, appended (two files may use one name for different materials).
  const auto& materials = reader.GetMaterials();
  std::vector<int> material_index(materials.size());
  int default_material = -1;
  for (size_t i = 0; i < materials.size(); ++i) {
    const tinyobj::material_t& m = materials[i];
    SceneMaterial mat;
    mat.name = trim(m.name);
    mat.albedo = glm::vec3(m.diffuse[0], m.diffuse[1], m.diffuse[2]);
    mat.emission = glm::vec3(m.emission[0], m.emission[1], m.emission[2]);
    std::string reason = unsupported_reason(m);
    if (!reason.empty()) {
      warnings.add(name + ": material '" + mat.name + "' (" + reason +
                   ") is not supported yet; rendering it as diffuse with its Kd");
    }
    material_index[i] = static_cast<int>(scene.materials.size());
    scene.materials.push_back(mat);
  }

  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  size_t degenerate = 0;
  size_t added = 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    const tinyobj::mesh_t& mesh = shape.mesh;
    size_t offset = 0;
    for (size_t f = 0; f < mesh.num_face_vertices.size(); ++f) {
      size_t nv = mesh.num_face_vertices[f];
      if (nv != 3) {  // triangulation leaves only triangles; skip lines or points
        offset += nv;
        continue;
      }
      Triangle tri;
      for (size_t k = 0; k < 3; ++k) {
        int vi = mesh.indices[offset + k].vertex_index;
        glm::vec4 p(attrib.vertices[3 * static_cast<size_t>(vi) + 0],
                    attrib.vertices[3 * static_cast<size_t>(vi) + 1],
                    attrib.vertices[3 * static_cast<size_t>(vi) + 2], 1.0f);
        tri.v[k] = glm::vec3(transform * p);
      }
      offset += 3;
      int mid = mesh.material_ids.empty() ? -1 : mesh.material_ids[f];
      if (mid >= 0 && static_cast<size_t>(mid) < material_index.size()) {
        tri.material = material_index[static_cast<size_t>(mid)];
      } else {
        if (default_material < 0) {
          default_material = static_cast<int>(scene.materials.size());
          scene.materials.push_back(SceneMaterial{"default"});
        }
        tri.material = default_material;
      }
      float area = tri.area();
      if (!(area > 0.0f) || !std::isfinite(area)) {
        ++degenerate;
        continue;
      }
      scene.triangles.push_back(tri);
      ++added;
    }
  }
  if (degenerate > 0) {
    warnings.add(name + ": skipped " + std::to_string(degenerate) +
                 " degenerate triangle(s) with zero area");
  }
  if (added == 0) throw Error(name + ": contains no triangles to render");
}

}  // namespace swell
