// Wavefront OBJ + MTL through tinyobjloader.
#pragma once

#include <filesystem>
#include <glm/glm.hpp>

#include "core/error.h"
#include "scene/scene.h"

namespace swell {

// Appends the triangles of `path` (polygons triangulated, positions transformed by `transform`)
// and its materials to `scene`. MTL materials become lobes as Blender's reference tool reads them
// (../shared/tools/cycles_render.py, mtl_materials; README "Scene files"): Kd diffuse, Ke emission,
// illum 4/6/7/9 glass (Tf, Ni), illum 3/5 mirror (Ks), otherwise glossy Ks with roughness
// (2 / (Ns + 2))^(1/4). A face whose three vertices have vn gets shading normals (transformed by
// the inverse transpose of `transform`, normalised); a face with a vertex without one, or with a
// zero or non-finite normal, gets none. Degenerate triangles are skipped with a warning that
// counts them. Throws swell::Error naming the file (and line where known) for files that cannot be
// read or parsed, and naming the file and material for a material out of range.
void load_obj(const std::filesystem::path& path, const glm::mat4& transform, Scene& scene,
              Warnings& warnings);

// The same from text in memory: the OBJ and the contents of its material libraries. `name` names
// the input in messages. (load_obj reads the files and calls this; so does the fuzzer.)
void load_obj_text(const std::string& obj_text, const std::string& mtl_text,
                   const std::string& name, const glm::mat4& transform, Scene& scene,
                   Warnings& warnings);

}  // namespace swell
