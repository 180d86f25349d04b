// Wavefront OBJ + MTL through tinyobjloader.
#pragma once

#include <filesystem>
#include <glm/glm.hpp>

#include "core/error.h"
#include "scene/scene.h"

namespace swell {

// Appends the triangles of `path` (polygons triangulated, positions transformed by `transform`)
// and its materials to `scene`. `Kd` is the diffuse albedo and `Ke` the emitted radiance; other
// material models fall back to diffuse with a warning naming the material. Degenerate triangles
// are skipped with a warning that counts them. Throws swell::Error naming the file (and line where
// known) for files that cannot be read or parsed.
void load_obj(const std::filesystem::path& path, const glm::mat4& transform, Scene& scene,
              Warnings& warnings);

// The same from text in memory: the OBJ and the contents of its material libraries. `name` names
// the input in messages. (load_obj reads the files and calls this; so does the fuzzer.)
void load_obj_text(const std::string& obj_text, const std::string& mtl_text,
                   const std::string& name, const glm::mat4& transform, Scene& scene,
                   Warnings& warnings);

}  // namespace swell
