#include "scene/obj_loader.h"

#include <tiny_obj_loader.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "core/file.h"
#include "scene/obj_validate.h"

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

namespace {

// The names of the material libraries an OBJ refers to (mtllib lines).
std::vector<std::string> material_libraries(const std::string& obj_text) {
  std::vector<std::string> libs;
  std::istringstream in(obj_text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    std::string key;
    s >> key;
    if (key != "mtllib") continue;
    std::string rest;
    std::getline(s, rest);
    rest = trim(rest);
    size_t hash = rest.find('#');
    if (hash != std::string::npos) rest = trim(rest.substr(0, hash));
    if (!rest.empty()) libs.push_back(rest);
  }
  return libs;
}

bool finite_non_negative(const float v[3]) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(v[i]) || v[i] < 0.0f) return false;
  }
  return true;
}

}  // namespace

void load_obj(const std::filesystem::path& path, const glm::mat4& transform, Scene& scene,
              Warnings& warnings) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(name + ": file not found");
  if (std::filesystem::is_directory(path, ec)) throw Error(name + ": is a folder, not an OBJ file");
  std::string obj_text = read_file(path);
  std::string mtl_text;
  for (const std::string& lib : material_libraries(obj_text)) {
    std::filesystem::path mtl = path.parent_path() / lib;
    std::ifstream probe(mtl);
    if (!std::filesystem::is_regular_file(mtl, ec) || !probe) {
      warnings.add(name + ": material library '" + lib + "' not found in '" +
                   path.parent_path().string() + "'; its materials get the default (albedo 0.5)");
      continue;
    }
    mtl_text += read_file(mtl) + "\n";
  }
  load_obj_text(obj_text, mtl_text, name, transform, scene, warnings);
}

void load_obj_text(const std::string& obj_text, const std::string& mtl_text,
                   const std::string& name, const glm::mat4& transform, Scene& scene,
                   Warnings& warnings) {
  validate_obj_text(obj_text, name, warnings);
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  bool ok = reader.ParseFromString(obj_text, mtl_text, config);
  if (!reader.Warning().empty()) {
    std::istringstream lines(reader.Warning());
    std::set<std::string> seen;
    for (std::string line; std::getline(lines, line);) {
      line = trim(line);
      if (line.empty()) continue;
      if (seen.insert(line).second) warnings.add(name + ": " + line);
    }
  }
  if (!ok) throw Error(name + ": " + trim(reader.Error()));

  // Materials of this file, appended (two files may use one name for different materials).
  const auto& materials = reader.GetMaterials();
  std::vector<int> material_index(materials.size());
  int default_material = -1;
  std::set<std::string> unknown_keys;  // warned once per key
  for (size_t i = 0; i < materials.size(); ++i) {
    const tinyobj::material_t& m = materials[i];
    SceneMaterial mat;
    mat.name = trim(m.name);
    if (!finite_non_negative(m.diffuse) || !finite_non_negative(m.emission)) {
      throw Error(name + ": material '" + mat.name +
                  "': Kd and Ke must be finite and non-negative");
    }
    for (const auto& [key, value] : m.unknown_parameter) {
      if (unknown_keys.insert(key).second) {
        warnings.add(name + ": unknown MTL key '" + key + "' ignored (first in material '" +
                     mat.name + "')");
      }
    }
    mat.diffuse = glm::vec3(m.diffuse[0], m.diffuse[1], m.diffuse[2]);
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
  const size_t vertex_count = attrib.vertices.size() / 3;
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
        // validate_obj_text has checked every index with tinyobjloader's reading of the lines;
        // this is the last guard before the array, should the two ever read a line differently.
        if (vi < 0 || static_cast<size_t>(vi) >= vertex_count) {
          throw Error(name + ": a face refers to vertex " + std::to_string(vi + 1) +
                      ", but the file defines " + std::to_string(vertex_count));
        }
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
