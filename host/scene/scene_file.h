// Scene files: a JSON file naming OBJ files (each with an optional transform and material), a
// table of materials, area lights, the camera and render settings; or a bare OBJ file.
//
//   {
//     "objs": [{"path": "box.obj"},
//              {"path": "bunny.obj", "scale": 8, "rotate": [0, 90, 0], "translate": [0, 1, 0],
//               "material": "porcelain"}],
//     "materials": {"porcelain": {"diffuse": [0.8, 0.8, 0.8], "glossy": [0.2, 0.2, 0.2],
//                                 "roughness": 0.3},
//                   "rightSphere": {"glass": [1, 1, 1], "ior": 1.5}},
//     "camera": {"pos": [0, 1, 3.9], "look_at": [0, 1, 0], "up": [0, 1, 0], "fov": 40},
//     "width": 512, "height": 512, "spp": 64, "max_bounces": 8, "seed": 0,
//     "sampling": "cosine", "light_sampling": "mis", "paths": 262144,
//     "two_sided_lights": false,
//     "quad_lights": [{"corners": [[-8, 14, -3.5], [8, 14, -3.5], [8, 14, 3.5], [-8, 14, 3.5]],
//                      "radiance": [12, 11, 10]}],
//     "lights": [{"type": "point", "position": [0, 4, 0], "intensity": [50, 50, 50]},
//                {"type": "spot", "position": [0, 4, 0], "direction": [0, -1, 0],
//                 "intensity": [80, 80, 80], "inner_angle": 20, "outer_angle": 30},
//                {"type": "directional", "direction": [-1, -2, 0], "irradiance": [3, 3, 3]},
//                {"type": "quad", "corners": [...], "radiance": [...]}],
//     "environment": {"path": "sky.exr", "strength": 1},
//     "environment_sampling": "importance", "sampler": "independent"
//   }
//
// "lights" are point and spot lights of radiant intensity W/sr and directional lights of
// irradiance W/m^2 (scene.h, PunctualLight; docs/scene-format.md, "Lights"), and quad lights as
// "quad_lights" has them. The render settings ("width" to "sampler" above) are the scene-file keys
// of the settings table (render/settings_table.h), with the same types and ranges as their
// command-line options.
//
// Paths are relative to the JSON file. A transform scales, then rotates about x, then y, then z
// (degrees), then translates. "fov" is the vertical field of view in degrees. A quad light is a
// black, emissive quad (two triangles, corners 0-1-2 and 0-2-3) that emits radiance (an OBJ
// material's Ke) from the side its corners turn counter-clockwise around (the right-hand rule).
//
// "materials" maps a name to lobes (scene.h, SceneMaterial): "diffuse", "glossy", "mirror",
// "glass", "emission" (each [r, g, b], finite and non-negative; absent is zero), "roughness" (of
// glossy, in [0, 1], default 0.5), "ior" (of glass, positive, default 1.5) and "glass_roughness"
// (in [0, 1], default 0), and "diffuse_texture" (an image file that multiplies "diffuse", which is
// then 1 1 1 when absent; scene/texture.h). An entry replaces, whole, every MTL material of that
// name in every OBJ; objs[i].material gives every face of that OBJ the entry of that name instead
// of its MTL's.
//
// "environment" is the light from every direction that escapes the scene: {"path": FILE} a
// lat-long map (scene.h, Environment), or {"radiance": [r, g, b]} a constant; either with an
// optional "strength" (finite, non-negative, default 1) that scales it.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <glm/glm.hpp>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "scene/environment.h"
#include "scene/scene.h"
#include "scene/texture.h"

namespace swell {

struct ObjReference {
  std::filesystem::path path;
  glm::vec3 translate{0.0f};
  glm::vec3 rotate_degrees{0.0f};
  glm::vec3 scale{1.0f};
  // A name from the scene file's "materials": every face gets it, whatever its MTL says.
  std::optional<std::string> material;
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

// The render settings a scene file gives, as written there: the keys of the settings table
// (render/settings_table.h) that the file has, with their JSON values. The render layer converts
// and checks them (render/settings.h, overrides_from), naming `source` and the key.
struct SceneSettings {
  std::filesystem::path source;  // the scene file, for messages
  nlohmann::json values = nlohmann::json::object();
};

struct SceneFile {
  std::filesystem::path source;  // the file this came from
  std::vector<ObjReference> objs;
  std::map<std::string, SceneMaterial> materials;  // "materials", by name (each's name set)
  // The "diffuse_texture" of those entries that give one, by name, relative paths resolved
  // against the scene file's folder; load_scene reads them.
  std::map<std::string, std::filesystem::path> diffuse_textures;
  // Each entry's "alpha_texture" (docs/scene-format.md, "Alpha"), resolved the same way.
  std::map<std::string, std::filesystem::path> alpha_textures;
  std::optional<EnvironmentSpec> environment;  // "environment", its map not read yet
  // "quad_lights", then the "lights" entries of type quad, in order.
  std::vector<QuadLight> quad_lights;
  std::vector<PunctualLight> punctual_lights;  // "lights" of type point, spot and directional
  std::optional<Camera> camera;
  SceneSettings settings;
  // What parse_scene_json found questionable in the text itself (a key given twice, which JSON
  // resolves silently to the last); load_scene passes them on with its own.
  std::vector<std::string> warnings;
};

// Reads a scene: a .json scene file, or a bare model: a .gltf or .glb (glTF 2.0, gltf_loader.h), or
// an .obj (any other extension is read as OBJ). Throws
// swell::Error naming the file, and the key or line, when it is malformed.
SceneFile read_scene_file(const std::filesystem::path& path);

// Parses JSON scene text; `source` names it in errors and anchors relative paths.
SceneFile parse_scene_json(const std::string& text, const std::filesystem::path& source);

// Loads every OBJ and glTF file the scene file names (objs[i].path ending in .gltf or .glb: the
// transform applies on top of the file's own node transforms), and its quad lights, into one scene;
// applies "materials" and objs[i].material; reads the textures of the materials in use (a texture
// that cannot be read is a warning naming the file and the key, and the material keeps its colour
// alone) and the environment (a map that cannot be read, or has a negative or non-finite texel, is
// an error). Warns about a "materials" entry that no OBJ material is called and no objs[i].material
// names, and about a "diffuse_texture" on an OBJ none of whose faces with that material has vt
// (texture coordinates), where the texture would be read and never seen.
//
// parse_scene_json warns (SceneFile::warnings) about a key that an object gives twice, a
// "materials" entry above all, naming both lines: the last one is used.
Scene load_scene(const SceneFile& file, Warnings& warnings);

// The same with another way to load each OBJ (load_scene passes load_obj on its path and
// matrix; the fuzzer passes OBJ text from memory), and to read images (the fuzzer's reads no
// file): colours by `read`, data by `read_data` (an alpha_texture: coverage is linear). The OBJ
// loader appends to the scene, as load_obj does.
using ObjLoader = std::function<void(const ObjReference&, Scene&, Warnings&)>;
Scene load_scene(const SceneFile& file, Warnings& warnings, const ObjLoader& load,
                 const ImageReader& read = read_texture_image,
                 const ImageReader& read_data = read_texture_data);

}  // namespace swell
