// Wavefront OBJ + MTL through tinyobjloader.
#pragma once

#include <filesystem>
#include <functional>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "scene/scene.h"
#include "scene/texture.h"

namespace swell {

// Appends the triangles of `path` (polygons triangulated, positions transformed by `transform`) and
// its materials to `scene`. MTL materials become lobes as Blender's reference tool reads them
// (../shared/tools/cycles_render.py, mtl_materials; docs/materials-and-textures.md): Kd diffuse, Ke
// emission, illum 4/6/7/9 glass (Tf, Ni), illum 3/5 mirror (Ks), otherwise glossy Ks with roughness
// (2 / (Ns + 2))^(1/4). A face whose three vertices have vn gets shading normals (transformed by
// the inverse transpose of `transform`, normalised); a face with a vertex without one, or with a
// zero or non-finite normal, gets none. A transform that mirrors (negative determinant) keeps the
// orientation, as pbrt and Cycles do: each triangle's corners 1 and 2 (with their normals and uvs)
// are swapped, so its geometric normal, the side a one-sided light emits from, still points
// outwards. A face whose three vertices have vt gets them as uvs (as the file has them: v = 0 is
// the bottom row of the image). Degenerate triangles are skipped with a warning that counts them.
// A material name that an MTL (or two libraries) defines twice is a warning naming both newmtl
// lines: faces use the first, as tinyobjloader resolves it. Throws swell::Error naming the file
// (and line where known) for files that cannot be read or parsed, and naming the file and material
// for a material out of range.
//
// The map_Kd texture of each material that a face uses is read (relative to its MTL's folder)
// into scene.textures, once per file, and multiplies Kd (1 1 1 when the MTL gives map_Kd without
// Kd, as Blender's reference tool reads it). A texture that cannot be read, or has a negative or
// non-finite texel, is a warning naming the MTL file and the line of the map_Kd; the material
// keeps its colour alone.
struct ObjTextureOptions {
  ImageReader read = read_texture_image;
  // How it reads a texture of data, not colours (map_Pr, map_Pm, norm, map_bump): integer codes
  // scaled to [0, 1] without the sRGB decoding.
  ImageReader read_data = read_texture_data;
  // Materials whose texture is not read because the caller replaces them (load_scene: a scene
  // file's "materials" entry of that name, or an objs[i].material); empty: none.
  std::function<bool(const std::string& material)> replaced;
};
void load_obj(const std::filesystem::path& path, const glm::mat4& transform, Scene& scene,
              Warnings& warnings, const ObjTextureOptions& textures = {});

// One material library as load_obj_text reads it.
struct MaterialLibrary {
  std::filesystem::path path;  // names it in messages; its folder anchors map_Kd paths
  std::string text;
};

// The same from text in memory: the OBJ and its material libraries, in the order of its mtllib
// lines. `name` names the OBJ in messages. (load_obj reads the files and calls this; so do the
// fuzzers.)
void load_obj_text(const std::string& obj_text, const std::vector<MaterialLibrary>& libraries,
                   const std::string& name, const glm::mat4& transform, Scene& scene,
                   Warnings& warnings, const ObjTextureOptions& textures = {});

// With the MTL text as one library, named as the OBJ `name` with the extension .mtl, beside it.
void load_obj_text(const std::string& obj_text, const std::string& mtl_text,
                   const std::string& name, const glm::mat4& transform, Scene& scene,
                   Warnings& warnings);

}  // namespace swell
