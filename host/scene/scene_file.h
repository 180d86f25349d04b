// Scene files: a JSON file naming OBJ files (each with an optional transform), area lights, the
// camera and render settings; or a bare OBJ file.
//
//   {
//     "objs": [{"path": "box.obj"},
//              {"path": "bunny.obj", "scale": 8, "rotate": [0, 90, 0], "translate": [0, 1, 0]}],
//     "camera": {"pos": [0, 1, 3.9], "look_at": [0, 1, 0], "up": [0, 1, 0], "fov": 40},
//     "width": 512, "height": 512, "spp": 64, "max_bounces": 8, "seed": 0,
//     "sampling": "cosine", "lights": "mis", "paths": 262144, "two_sided_lights": false,
//     "quad_lights": [{"corners": [[-8, 14, -3.5], [8, 14, -3.5], [8, 14, 3.5], [-8, 14, 3.5]],
//                      "radiance": [12, 11, 10]}]
//   }
//
// Paths are relative to the JSON file. A transform scales, then rotates about x, then y, then z
// (degrees), then translates. "fov" is the vertical field of view in degrees. A quad light is a
// black, emissive quad (two triangles, corners 0-1-2 and 0-2-3) that emits radiance (an OBJ
// material's Ke) from the side its corners turn counter-clockwise around (the right-hand rule).
#pragma once

#include <array>
#include <filesystem>
#include <glm/glm.hpp>
#include <optional>
#include <vector>

#include "core/error.h"
#include "render/settings.h"
#include "scene/scene.h"

namespace swell {

struct ObjReference {
  std::filesystem::path path;
  glm::vec3 translate{0.0f};
  glm::vec3 rotate_degrees{0.0f};
  glm::vec3 scale{1.0f};
  glm::mat4 matrix() const;
};

struct QuadLight {
  glm::vec3 corners[4];
  glm::vec3 radiance{0.0f};
  // The quad as its two triangles (see above).
  std::array<Triangle, 2> triangles(int material) const {
    return {Triangle{{corners[0], corners[1], corners[2]}, material},
            Triangle{{corners[0], corners[2], corners[3]}, material}};
  }
};

struct SceneFile {
  std::filesystem::path source;  // the file this came from
  std::vector<ObjReference> objs;
  std::vector<QuadLight> quad_lights;
  std::optional<Camera> camera;
  SettingsOverrides settings;
};

// Reads a scene: a .json scene file, or an .obj (any other extension is read as OBJ). Throws
// swell::Error naming the file, and the key or line, when it is malformed.
SceneFile read_scene_file(const std::filesystem::path& path);

// Parses JSON scene text; `source` names it in errors and anchors relative paths.
SceneFile parse_scene_json(const std::string& text, const std::filesystem::path& source);

// Loads every OBJ the scene file names, and its quad lights, into one scene.
Scene load_scene(const SceneFile& file, Warnings& warnings);

}  // namespace swell
