// glTF 2.0 (.gltf with its buffers and images, or .glb) through tinygltf (Debian's libtinygltf,
// 2.7). What is read, what is ignored and why: docs/gltf.md.
#pragma once

#include <filesystem>
#include <functional>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "scene/scene.h"

namespace swell {

// What a glTF material gives beside the lobes it maps to today (docs/gltf.md, "Materials"), for
// the metallic-roughness material. Texture references are image indices into Scene::textures once
// read (-1: none or not read yet).
struct GltfMaterialRecord {
  std::string where;        // "model.gltf: /materials/2 'Metal'"
  int scene_material = -1;  // the SceneMaterial it became
  glm::vec4 base_color{1.0f};
  float metallic = 1.0f;
  float roughness = 1.0f;
  glm::vec3 emissive{0.0f};
  float emissive_strength = 1.0f;     // KHR_materials_emissive_strength
  float ior = 1.5f;                   // KHR_materials_ior
  float transmission = 0.0f;          // KHR_materials_transmission
  float thickness = 0.0f;             // KHR_materials_volume
  float attenuation_distance = 0.0f;  // 0: infinite
  glm::vec3 attenuation_color{1.0f};
  std::string alpha_mode = "OPAQUE";
  float alpha_cutoff = 0.5f;
  bool double_sided = false;
  // glTF texture indices (into the file's "textures"), -1 when absent.
  int base_color_texture = -1, metallic_roughness_texture = -1, normal_texture = -1,
      emissive_texture = -1, occlusion_texture = -1;
  float normal_scale = 1.0f;
};

// What load_gltf read beside the scene's triangles, materials, textures, cameras and punctual
// lights.
struct GltfContents {
  std::vector<GltfMaterialRecord> materials;
  size_t mesh_instances = 0;    // primitives' meshes placed by nodes, copies included
  size_t flattened_copies = 0;  // of those, the second and later placements of a mesh
};

// How load_gltf reads what the file refers to.
struct GltfOptions {
  // Materials whose textures are not read because the caller replaces them (load_scene: a scene
  // file's "materials" entry of that name, or an objs[i].material); empty: none.
  std::function<bool(const std::string& material)> replaced;
  // Whether buffers and images in other files are read (the fuzzer reads none).
  bool read_files = true;
  // Decodes an image file's bytes into linear RGB; `name` names it in messages. By default
  // OpenImageIO (image_io.h, decode_linear_rgb), the one decoder of every texture: PNG and JPEG
  // 8-bit are sRGB and decoded as such when `srgb` (colour textures), as data otherwise (the
  // metallic-roughness texture).
  std::function<TextureImage(const std::string& name, const unsigned char* bytes, size_t size,
                             bool srgb)>
      decode;
};

// Appends the default scene (else scene 0) of the glTF file at `path` to `scene`: its nodes'
// triangle primitives flattened into world-space triangles (node matrix or TRS, then `transform`;
// a mesh placed by several nodes is copied, and Scene::notes says so), their materials (as the
// closest lobes, docs/gltf.md), base-colour textures, perspective and orthographic cameras in
// Scene::cameras, and KHR_lights_punctual lights in Scene::punctual_lights (gltf_punctual_light).
// glTF's UV origin is the image's top-left; the triangles' uvs are stored as OBJ's (v = 0 the
// bottom row), so v becomes 1 - v. A transform with a negative determinant keeps the faces'
// orientation as for an OBJ (corners 1 and 2 swapped). Throws swell::Error naming the file and the
// JSON pointer of what is wrong (docs/gltf.md, "Errors").
GltfContents load_gltf(const std::filesystem::path& path, const glm::mat4& transform, Scene& scene,
                       Warnings& warnings, const GltfOptions& options = {});

// The same from the file's bytes in memory: `name` names it in messages, `base_dir` anchors
// relative uris. The format (GLB or JSON) is told by the GLB magic; `binary` asks for GLB (a .glb
// file without the magic is an error saying so).
GltfContents load_gltf_bytes(const std::string& bytes, const std::string& name,
                             const std::filesystem::path& base_dir, bool binary,
                             const glm::mat4& transform, Scene& scene, Warnings& warnings,
                             const GltfOptions& options = {});

// Whether a path names a glTF file (.gltf or .glb, any case).
bool is_gltf_path(const std::filesystem::path& path);

}  // namespace swell
