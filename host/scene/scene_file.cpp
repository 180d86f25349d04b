#include "scene/scene_file.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/file.h"
#include "render/settings.h"
#include "scene/gltf_loader.h"
#include "scene/obj_loader.h"
#include "scene/texture.h"

namespace swell {
namespace {

using nlohmann::json;

// Reports a problem with one key of the scene file.
[[noreturn]] void fail(const std::filesystem::path& source, const std::string& key,
                       const std::string& message) {
  throw Error(source.string() + ": \"" + key + "\" " + message);
}

void check_keys(const json& object, const std::set<std::string>& allowed,
                const std::filesystem::path& source, const std::string& where) {
  for (auto it = object.begin(); it != object.end(); ++it) {
    if (!allowed.count(it.key())) {
      std::string list;
      for (const std::string& k : allowed) list += (list.empty() ? "" : ", ") + k;
      fail(source, where + it.key(), "is not a known key (known: " + list + ")");
    }
  }
}

float get_number(const json& j, const std::filesystem::path& source, const std::string& key) {
  if (!j.is_number()) fail(source, key, "must be a number");
  double v = j.get<double>();
  // A double beyond float's range would become inf (and the conversion is undefined behaviour).
  if (!std::isfinite(v) || std::abs(v) > static_cast<double>(std::numeric_limits<float>::max())) {
    fail(source, key, "must be finite (at most 3.4e38 in magnitude)");
  }
  return static_cast<float>(v);
}

glm::vec3 get_vec3(const json& j, const std::filesystem::path& source, const std::string& key) {
  if (!j.is_array() || j.size() != 3) fail(source, key, "must be an array of three numbers");
  return {get_number(j[0], source, key), get_number(j[1], source, key),
          get_number(j[2], source, key)};
}

std::string get_string(const json& j, const std::filesystem::path& source, const std::string& key) {
  if (!j.is_string()) fail(source, key, "must be a string");
  return j.get<std::string>();
}

// A quad light at `where` ("quad_lights[0]", or "lights[2]" with "type": "quad").
QuadLight parse_quad_light(const json& j, const std::filesystem::path& source,
                           const std::string& where, bool typed = false) {
  if (!j.is_object()) fail(source, where, "must be an object");
  if (typed) {
    check_keys(j, {"type", "corners", "radiance"}, source, where + ".");
  } else {
    check_keys(j, {"corners", "radiance"}, source, where + ".");
  }
  if (!j.contains("corners")) fail(source, where + ".corners", "is missing");
  if (!j.contains("radiance")) fail(source, where + ".radiance", "is missing");
  const json& corners = j["corners"];
  if (!corners.is_array() || corners.size() != 4) {
    fail(source, where + ".corners", "must be an array of four [x, y, z] points");
  }
  QuadLight q;
  for (size_t c = 0; c < 4; ++c) {
    const std::string key = where + ".corners[" + std::to_string(c) + "]";
    q.corners[c] = get_vec3(corners[c], source, key);
    if (!within_coordinate_limit(q.corners[c])) {
      fail(source, key, std::string("is ") + kBeyondCoordinateLimit);
    }
  }
  for (const Triangle& t : q.triangles(0)) {
    if (t.area() == 0.0f) fail(source, where + ".corners", "must span a quad of non-zero area");
  }
  q.radiance = get_vec3(j["radiance"], source, where + ".radiance");
  if (glm::any(glm::lessThan(q.radiance, glm::vec3(0.0f))) || q.radiance == glm::vec3(0.0f)) {
    fail(source, where + ".radiance", "must be non-negative and not all zero");
  }
  return q;
}

// One entry of "lights" that is not a quad: a punctual light (scene.h PunctualLight), its angles
// given in degrees, each problem named by its key.
PunctualLight parse_punctual_light(const json& j, const std::filesystem::path& source,
                                   const std::string& where, const std::string& type) {
  using Type = PunctualLight::Type;
  PunctualLight l;
  l.name = where;
  std::set<std::string> keys = {"type"};
  std::vector<std::string> required;
  const char* power_key = "intensity";
  if (type == "point") {
    l.type = Type::point;
    required = {"position", "intensity"};
  } else if (type == "spot") {
    l.type = Type::spot;
    required = {"position", "direction", "intensity"};
    keys.insert({"inner_angle", "outer_angle"});
  } else {
    l.type = Type::directional;
    required = {"direction", "irradiance"};
    power_key = "irradiance";
  }
  keys.insert(required.begin(), required.end());
  check_keys(j, keys, source, where + ".");
  for (const std::string& k : required) {
    if (!j.contains(k)) fail(source, where + "." + k, "is missing");
  }
  const std::string power = where + "." + power_key;
  l.intensity = get_vec3(j[power_key], source, power);
  if (glm::any(glm::lessThan(l.intensity, glm::vec3(0.0f))) || l.intensity == glm::vec3(0.0f)) {
    fail(source, power, "must be non-negative and not all zero");
  }
  if (j.contains("position")) l.position = get_vec3(j["position"], source, where + ".position");
  if (j.contains("direction")) {
    l.direction = get_vec3(j["direction"], source, where + ".direction");
  }
  if (l.type == Type::spot) {
    float inner = 0.0f, outer = 45.0f;  // glTF's defaults, in degrees
    if (j.contains("inner_angle"))
      inner = get_number(j["inner_angle"], source, where + ".inner_angle");
    if (j.contains("outer_angle"))
      outer = get_number(j["outer_angle"], source, where + ".outer_angle");
    if (!(outer > 0.0f && outer <= 90.0f)) {
      fail(source, where + ".outer_angle",
           "must be in (0, 90] degrees (got " + std::to_string(outer) + ")");
    }
    if (!(inner >= 0.0f && inner < outer)) {
      fail(source, where + ".inner_angle",
           "must be in [0, outer_angle) degrees (got " + std::to_string(inner) + ")");
    }
    l.inner_cone = glm::radians(inner);
    l.outer_cone = glm::radians(outer);
  }
  if (std::optional<PunctualLightProblem> problem = punctual_light_problem(l)) {
    const std::string key = problem->field == "intensity" ? power_key : problem->field;
    fail(source, where + "." + key, problem->message);
  }
  if (l.type != Type::point) l.direction = glm::normalize(l.direction);
  return l;
}

// "lights": a list of point, spot, directional and quad lights. The string it once was, the
// light-sampling strategy, is now "light_sampling": say so.
void parse_lights(const json& lights, const std::filesystem::path& source, SceneFile& f) {
  if (lights.is_string()) {
    fail(source, "lights",
         "is now a list of lights; the light-sampling strategy (\"" + lights.get<std::string>() +
             "\") moved to \"light_sampling\"");
  }
  if (!lights.is_array()) {
    fail(source, "lights", "must be an array of lights, e.g. [{\"type\": \"point\", ...}]");
  }
  for (size_t i = 0; i < lights.size(); ++i) {
    const std::string where = "lights[" + std::to_string(i) + "]";
    const json& j = lights[i];
    if (!j.is_object()) fail(source, where, "must be an object");
    if (!j.contains("type")) {
      fail(source, where + ".type", "is missing (point, spot, directional or quad)");
    }
    const std::string type = get_string(j["type"], source, where + ".type");
    if (type == "quad") {
      f.quad_lights.push_back(parse_quad_light(j, source, where, true));
    } else if (type == "point" || type == "spot" || type == "directional") {
      f.punctual_lights.push_back(parse_punctual_light(j, source, where, type));
    } else {
      fail(source, where + ".type",
           "is '" + type + "', not a known light type (point, spot, directional or quad)");
    }
  }
}

ObjReference parse_obj(const json& j, const std::filesystem::path& source, size_t index) {
  std::string where = "objs[" + std::to_string(index) + "].";
  if (!j.is_object()) fail(source, "objs[" + std::to_string(index) + "]", "must be an object");
  check_keys(j, {"path", "translate", "rotate", "scale", "material"}, source, where);
  ObjReference o;
  if (!j.contains("path")) fail(source, where + "path", "is missing");
  std::string p = get_string(j["path"], source, where + "path");
  if (p.empty()) fail(source, where + "path", "must not be empty");
  o.path = std::filesystem::path(p);
  if (o.path.is_relative()) o.path = source.parent_path() / o.path;
  if (j.contains("translate")) o.translate = get_vec3(j["translate"], source, where + "translate");
  if (j.contains("rotate")) o.rotate_degrees = get_vec3(j["rotate"], source, where + "rotate");
  if (j.contains("scale")) {
    const json& s = j["scale"];
    o.scale = s.is_array() ? get_vec3(s, source, where + "scale")
                           : glm::vec3(get_number(s, source, where + "scale"));
    if (o.scale.x == 0.0f || o.scale.y == 0.0f || o.scale.z == 0.0f) {
      fail(source, where + "scale", "must not be zero");
    }
  }
  if (j.contains("material")) o.material = get_string(j["material"], source, where + "material");
  return o;
}

// The key of a "materials" entry's texture: "diffuse_texture", or a metallic-roughness material's
// "base_color_texture" (both multiply SceneMaterial::diffuse).
std::string texture_key(const SceneMaterial& m) {
  return m.metallic_roughness ? "base_color_texture" : "diffuse_texture";
}

// A colour lobe: [r, g, b], finite and non-negative.
glm::vec3 get_colour(const json& j, const std::filesystem::path& source, const std::string& key) {
  glm::vec3 c = get_vec3(j, source, key);
  if (glm::any(glm::lessThan(c, glm::vec3(0.0f)))) fail(source, key, "must be non-negative");
  return c;
}

// A number in [0, 1] at j[key], when there is one.
void unit_number(const json& j, const char* key, const std::filesystem::path& source,
                 const std::string& where, float& out) {
  if (!j.contains(key)) return;
  out = get_number(j[key], source, where + "." + key);
  if (!(out >= 0.0f && out <= 1.0f)) {
    fail(source, where + "." + key, "must be in [0, 1] (got " + std::to_string(out) + ")");
  }
}

// A positive index of refraction at j["ior"], when there is one.
void positive_ior(const json& j, const std::filesystem::path& source, const std::string& where,
                  float& out) {
  if (!j.contains("ior")) return;
  out = get_number(j["ior"], source, where + ".ior");
  if (!(out > 0.0f))
    fail(source, where + ".ior", "must be positive (got " + std::to_string(out) + ")");
}

// A "materials" entry's coverage (docs/scene-format.md, "Alpha"): "alpha" (the factor, in [0, 1]),
// "alpha_mode" ("opaque", "mask" or "blend"; by default "mask" with an "alpha_texture", "blend"
// with "alpha" < 1 alone, as the MTL's map_d and d), "alpha_cutoff" (MASK's threshold, at least
// 0, 0.5 by default). The texture itself is read with the entry's other one.
void parse_alpha(const json& j, const std::filesystem::path& source, const std::string& where,
                 SceneMaterial& m) {
  unit_number(j, "alpha", source, where, m.alpha_factor);
  if (j.contains("alpha_cutoff")) {
    m.alpha_cutoff = get_number(j["alpha_cutoff"], source, where + ".alpha_cutoff");
    if (!(m.alpha_cutoff >= 0.0f) || !std::isfinite(m.alpha_cutoff)) {
      fail(source, where + ".alpha_cutoff", "must be a finite number of at least 0");
    }
  }
  const bool textured = j.contains("alpha_texture");
  if (textured)
    m.alpha_mode = SceneMaterial::AlphaMode::mask;
  else if (m.alpha_factor < 1.0f)
    m.alpha_mode = SceneMaterial::AlphaMode::blend;
  if (j.contains("alpha_mode")) {
    const std::string mode = get_string(j["alpha_mode"], source, where + ".alpha_mode");
    if (mode == "opaque")
      m.alpha_mode = SceneMaterial::AlphaMode::opaque;
    else if (mode == "mask")
      m.alpha_mode = SceneMaterial::AlphaMode::mask;
    else if (mode == "blend")
      m.alpha_mode = SceneMaterial::AlphaMode::blend;
    else
      fail(source, where + ".alpha_mode",
           "must be \"opaque\", \"mask\" or \"blend\" (got \"" + mode + "\")");
  }
}

// An entry of "materials" with "type": "metallic_roughness": the glTF 2.0 metallic-roughness
// material, with glTF's defaults for what it does not give (base colour 1, metallic 1, roughness 1,
// ior 1.5, no transmission, no emission), and KHR_materials_volume's thickness (default 0:
// thin-walled), attenuation_color (in [0, 1], default 1 1 1) and attenuation_distance (positive;
// absent: infinite).
SceneMaterial parse_metallic_roughness(const json& j, const std::filesystem::path& source,
                                       const std::string& name) {
  const std::string where = "materials." + name;
  check_keys(j,
             {"type", "base_color", "base_color_texture", "metallic", "roughness", "ior",
              "transmission", "emission", "thickness", "attenuation_color", "attenuation_distance",
              "alpha", "alpha_texture", "alpha_mode", "alpha_cutoff"},
             source, where + ".");
  SceneMaterial m;
  m.name = name;
  m.metallic_roughness = true;
  m.diffuse = glm::vec3(1.0f);
  m.roughness = 1.0f;
  if (j.contains("base_color")) {
    m.diffuse = get_colour(j["base_color"], source, where + ".base_color");
    if (glm::any(glm::greaterThan(m.diffuse, glm::vec3(1.0f)))) {
      fail(source, where + ".base_color", "must be in [0, 1] (a reflectance)");
    }
  }
  if (j.contains("emission")) m.emission = get_colour(j["emission"], source, where + ".emission");
  unit_number(j, "metallic", source, where, m.metallic);
  unit_number(j, "roughness", source, where, m.roughness);
  unit_number(j, "transmission", source, where, m.transmission);
  positive_ior(j, source, where, m.ior);
  if (j.contains("thickness")) {
    m.thickness = get_number(j["thickness"], source, where + ".thickness");
    if (!(m.thickness >= 0.0f)) {
      fail(source, where + ".thickness",
           "must be non-negative (got " + std::to_string(m.thickness) + ")");
    }
  }
  if (j.contains("attenuation_color")) {
    m.attenuation_color = get_colour(j["attenuation_color"], source, where + ".attenuation_color");
    if (glm::any(glm::greaterThan(m.attenuation_color, glm::vec3(1.0f)))) {
      fail(source, where + ".attenuation_color",
           "must be in [0, 1] (what remains at the distance)");
    }
  }
  if (j.contains("attenuation_distance")) {
    m.attenuation_distance =
        get_number(j["attenuation_distance"], source, where + ".attenuation_distance");
    if (!(m.attenuation_distance > 0.0f)) {
      fail(source, where + ".attenuation_distance",
           "must be positive (got " + std::to_string(m.attenuation_distance) + ")");
    }
  }
  parse_alpha(j, source, where, m);
  return m;
}

// One entry of "materials": its lobes; what it does not give is zero (or the default roughness,
// ior and glass_roughness), so an entry describes the whole material.
SceneMaterial parse_material(const json& j, const std::filesystem::path& source,
                             const std::string& name) {
  const std::string where = "materials." + name;
  if (!j.is_object()) {
    fail(source, where, "must be an object of lobes, e.g. {\"diffuse\": [0.8, 0.8, 0.8]}");
  }
  if (j.contains("type")) {
    if (get_string(j["type"], source, where + ".type") != "metallic_roughness") {
      fail(source, where + ".type",
           "must be \"metallic_roughness\" (the glTF material); a material of lobes has no type");
    }
    return parse_metallic_roughness(j, source, name);
  }
  check_keys(
      j,
      {"diffuse", "glossy", "mirror", "glass", "emission", "roughness", "ior", "glass_roughness",
       "diffuse_texture", "alpha", "alpha_texture", "alpha_mode", "alpha_cutoff"},
      source, where + ".");
  SceneMaterial m;
  m.name = name;
  // A texture alone is the texture times 1, as Blender's reference tool reads it.
  m.diffuse = glm::vec3(j.contains("diffuse_texture") ? 1.0f : 0.0f);
  if (j.contains("diffuse")) m.diffuse = get_colour(j["diffuse"], source, where + ".diffuse");
  if (j.contains("glossy")) m.glossy = get_colour(j["glossy"], source, where + ".glossy");
  if (j.contains("mirror")) m.mirror = get_colour(j["mirror"], source, where + ".mirror");
  if (j.contains("glass")) m.glass = get_colour(j["glass"], source, where + ".glass");
  if (j.contains("emission")) m.emission = get_colour(j["emission"], source, where + ".emission");
  unit_number(j, "roughness", source, where, m.roughness);
  unit_number(j, "glass_roughness", source, where, m.glass_roughness);
  positive_ior(j, source, where, m.ior);
  parse_alpha(j, source, where, m);
  return m;
}

// "diffuse_texture" of a "materials" entry: the file, relative to the scene file.
std::filesystem::path parse_texture_path(const json& j, const std::filesystem::path& source,
                                         const std::string& key) {
  std::string p = get_string(j, source, key);
  if (p.empty()) fail(source, key, "must not be empty");
  std::filesystem::path path(p);
  return path.is_relative() ? source.parent_path() / path : path;
}

// "environment": {"path": FILE} or {"radiance": [r, g, b]}, with an optional "strength".
EnvironmentSpec parse_environment(const json& j, const std::filesystem::path& source) {
  if (!j.is_object()) {
    fail(source, "environment",
         "must be an object: {\"path\": \"sky.exr\", \"strength\": 1} or "
         "{\"radiance\": [1, 1, 1]}");
  }
  check_keys(j, {"path", "radiance", "strength"}, source, "environment.");
  const bool has_path = j.contains("path"), has_radiance = j.contains("radiance");
  if (has_path && has_radiance) {
    fail(source, "environment", "gives both \"path\" and \"radiance\"; give one of them");
  }
  if (!has_path && !has_radiance) {
    fail(source, "environment",
         "needs \"path\" (a lat-long map) or \"radiance\" ([r, g, b], a constant)");
  }
  EnvironmentSpec e;
  if (has_path) {
    e.kind = Environment::Kind::map;
    e.path = parse_texture_path(j["path"], source, "environment.path");
    e.origin = source.string() + ": \"environment.path\"";
  } else {
    e.kind = Environment::Kind::constant;
    e.radiance = get_colour(j["radiance"], source, "environment.radiance");
    e.origin = source.string() + ": \"environment.radiance\"";
  }
  if (j.contains("strength")) {
    e.strength = get_number(j["strength"], source, "environment.strength");
    if (!(e.strength >= 0.0f)) {
      fail(source, "environment.strength",
           "must be non-negative (got " + std::to_string(e.strength) + ")");
    }
  }
  return e;
}

Camera parse_camera(const json& j, const std::filesystem::path& source) {
  if (!j.is_object()) fail(source, "camera", "must be an object");
  check_keys(j, {"pos", "look_at", "up", "fov"}, source, "camera.");
  Camera c;
  if (!j.contains("pos")) fail(source, "camera.pos", "is missing");
  if (!j.contains("look_at")) fail(source, "camera.look_at", "is missing");
  c.position = get_vec3(j["pos"], source, "camera.pos");
  c.look_at = get_vec3(j["look_at"], source, "camera.look_at");
  if (j.contains("up")) c.up = get_vec3(j["up"], source, "camera.up");
  if (j.contains("fov")) c.fov_degrees = get_number(j["fov"], source, "camera.fov");
  // The command line's camera has the same check (camera_problem, scene.h).
  if (const std::optional<CameraProblem> p = camera_problem(c)) {
    constexpr const char* keys[] = {"camera.pos", "camera.look_at", "camera.up", "camera.fov"};
    fail(source, keys[static_cast<int>(p->part)], p->message);
  }
  return c;
}

SceneFile parse_scene_json_checked(const std::string& text, const std::filesystem::path& source);

// A "diffuse_texture" is looked up at a face's uvs, and a face without vt has none: on an OBJ whose
// faces of that material all lack them, the texture is read and never seen (the material looks
// like its "diffuse" alone). Says so for objs[index], whose triangles begin at first_triangle.
void warn_unseen_textures(const SceneFile& file, const Scene& scene, size_t index,
                          size_t first_triangle, Warnings& warnings) {
  std::map<int, bool> textured;  // material index -> whether a face of it has uvs
  for (size_t t = first_triangle; t < scene.triangles.size(); ++t) {
    const Triangle& tri = scene.triangles[t];
    const SceneMaterial& m = scene.materials[static_cast<size_t>(tri.material)];
    if (!m.diffuse_texture.present() || !file.diffuse_textures.count(m.name)) continue;
    textured[tri.material] = textured[tri.material] || tri.has_uvs;
  }
  for (const auto& [material, has_uvs] : textured) {
    if (has_uvs) continue;
    const std::string& name = scene.materials[static_cast<size_t>(material)].name;
    warnings.add(file.source.string() + ": \"materials." + name + "." +
                 texture_key(scene.materials[static_cast<size_t>(material)]) +
                 "\" is never seen on objs[" + std::to_string(index) + "] (" +
                 file.objs[index].path.string() + "): its faces of material '" + name +
                 "' have no vt (texture coordinates), so they show the diffuse colour alone");
  }
}

// One object or array being scanned by duplicate_key_warnings.
struct JsonScope {
  bool array = false;
  size_t index = 0;                  // of the current element, in an array
  std::string path;                  // "materials", "objs[0]", ... ("" at the top)
  std::string key;                   // the latest key, in an object
  std::map<std::string, int> lines;  // each key's line, in an object
};

// A key that an object gives twice is valid JSON, and nlohmann keeps the last silently (a
// "materials" entry pasted twice with other lobes, say). nlohmann reports no positions, so this
// scans the text, which json::parse has already accepted, for the keys of every object and their
// lines, and warns naming both.
std::vector<std::string> duplicate_key_warnings(const std::string& text,
                                                const std::filesystem::path& source) {
  std::vector<std::string> out;
  std::vector<JsonScope> scopes;
  int line = 1;
  auto child_path = [&]() -> std::string {
    if (scopes.empty()) return "";
    const JsonScope& s = scopes.back();
    if (s.array) return s.path + "[" + std::to_string(s.index) + "]";
    return s.path.empty() ? s.key : s.path + "." + s.key;
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
    } else if (c == '{' || c == '[') {
      JsonScope s;
      s.array = c == '[';
      s.path = child_path();
      scopes.push_back(std::move(s));
    } else if (c == '}' || c == ']') {
      if (!scopes.empty()) scopes.pop_back();
    } else if (c == ',') {
      if (!scopes.empty() && scopes.back().array) ++scopes.back().index;
    } else if (c == '"') {
      const size_t start = i;
      for (++i; i < text.size() && text[i] != '"'; ++i) {
        if (text[i] == '\\') ++i;  // an escaped character, '"' included
      }
      size_t next = text.find_first_not_of(" \t\r\n", i + 1);
      if (scopes.empty() || scopes.back().array || next == std::string::npos || text[next] != ':') {
        continue;  // a value, not a key
      }
      JsonScope& s = scopes.back();
      // The key as JSON reads it (escapes resolved), so "r\u0065d" and "red" are one key.
      s.key = json::parse(text.substr(start, i - start + 1)).get<std::string>();
      auto [it, added] = s.lines.emplace(s.key, line);
      if (added) continue;
      const std::string name = s.path.empty() ? s.key : s.path + "." + s.key;
      out.push_back(source.string() + ": \"" + name + "\" is given twice, at line " +
                    std::to_string(it->second) + " and at line " + std::to_string(line) +
                    "; the second is used and the first ignored (remove or rename one)");
      it->second = line;
    }
  }
  return out;
}

}  // namespace

glm::mat4 ObjReference::matrix() const {
  glm::mat4 m = glm::translate(glm::mat4(1.0f), translate);
  m = glm::rotate(m, glm::radians(rotate_degrees.z), glm::vec3(0, 0, 1));
  m = glm::rotate(m, glm::radians(rotate_degrees.y), glm::vec3(0, 1, 0));
  m = glm::rotate(m, glm::radians(rotate_degrees.x), glm::vec3(1, 0, 0));
  return glm::scale(m, scale);
}

SceneFile parse_scene_json(const std::string& text, const std::filesystem::path& source) {
  try {
    return parse_scene_json_checked(text, source);
  } catch (const json::exception& e) {
    // parse_scene_json_checked checks types and ranges; anything nlohmann still throws (a number
    // too large to represent, say) is bad input too, not a crash.
    throw Error(source.string() + ": invalid scene file: " + e.what());
  }
}

namespace {

// 1-based line and column of byte `offset` (0-based) of `text`.
std::string line_and_column(const std::string& text, size_t offset) {
  size_t line = 1, column = 1;
  for (size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return std::to_string(line) + ":" + std::to_string(column);
}

// nlohmann's DOM builder, told of every event, and the key path of the value being read, so that
// a syntax error or a number out of range says file:line:column and the key, as the checks of the
// values do. What nlohmann reports is rewritten: its reason repeats its own "line, column", its
// "last read" text starts before the mistake, and a number out of range (1e400) has no position.
class SceneJsonReader {
 public:
  SceneJsonReader(const std::string& text, const std::filesystem::path& source, json& result)
      : text_(text), source_(source), dom_(result, true) {}

  bool null() { return done(dom_.null()); }
  bool boolean(bool v) { return done(dom_.boolean(v)); }
  bool number_integer(json::number_integer_t v) { return done(dom_.number_integer(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return done(dom_.number_unsigned(v)); }
  bool number_float(json::number_float_t v, const json::string_t& s) {
    return done(dom_.number_float(v, s));
  }
  bool string(json::string_t& v) { return done(dom_.string(v)); }
  bool binary(json::binary_t& v) { return done(dom_.binary(v)); }
  bool start_object(std::size_t n) {
    path_.push_back({false, "", false, 0});
    return dom_.start_object(n);
  }
  bool key(json::string_t& k) {
    path_.back().key = k;
    path_.back().in_value = true;
    return dom_.key(k);
  }
  bool end_object() {
    path_.pop_back();
    return done(dom_.end_object());
  }
  bool start_array(std::size_t n) {
    path_.push_back({true, "", true, 0});
    return dom_.start_array(n);
  }
  bool end_array() {
    path_.pop_back();
    return done(dom_.end_array());
  }

  template <class Exception>
  bool parse_error(std::size_t position, const std::string& token, const Exception& e) {
    const std::string key = key_path();
    std::string in_key;
    if (!key.empty()) in_key.append("\"").append(key).append("\" ");
    if (e.id == 406) {  // out_of_range.406: a number beyond double's range; position is its end
      const size_t at = position >= token.size() ? position - token.size() : 0;
      throw Error(where(at) + in_key + "is " + shortened(token) +
                  ", a number out of range: it must be finite (at most 3.4e38 in magnitude)");
    }
    // position is one past the byte the lexer stopped at, which may be inside a word: the word
    // is what was written.
    size_t begin = std::min(position > 0 ? position - 1 : 0, text_.size()), end = begin;
    auto word_char = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0; };
    while (begin > 0 && word_char(text_[begin - 1])) --begin;
    if (begin > 0 && (text_[begin - 1] == '-' || text_[begin - 1] == '+')) --begin;
    while (end < text_.size() && word_char(text_[end])) ++end;
    std::string word = text_.substr(begin, end - begin), lower = word;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (!lower.empty() && (lower[0] == '-' || lower[0] == '+')) lower.erase(0, 1);
    if (lower == "nan" || lower == "inf" || lower == "infinity") {
      throw Error(where(begin) + "not valid JSON: " + in_key + "is " + word +
                  ", but JSON has no NaN or infinity: write a finite number");
    }
    std::string what = e.what();
    const size_t column = what.find("column ");
    const size_t colon = what.find(": ", column == std::string::npos ? 0 : column);
    throw Error(where(position > 0 ? position - 1 : 0) +
                "not valid JSON: " + (key.empty() ? "" : "in \"" + key + "\": ") +
                shortened(colon == std::string::npos ? what : what.substr(colon + 2)));
  }

 private:
  struct Level {
    bool array;
    std::string key;  // an object's key being read
    bool in_value;    // an object's: between a key and the end of its value
    size_t index;     // an array's: the element being read
  };

  // A value is complete: the next one is the next element, or comes after a key.
  bool done(bool result) {
    if (!path_.empty()) {
      if (path_.back().array) {
        ++path_.back().index;
      } else {
        path_.back().in_value = false;
      }
    }
    return result;
  }

  // "camera.pos[3]": as far as the values being read go (not into an object between its keys).
  std::string key_path() const {
    std::string p;
    for (const Level& l : path_) {
      if (l.array) {  // appended, not added: GCC 12 warns falsely on "[" + text (-Wrestrict)
        p.append("[").append(std::to_string(l.index)).append("]");
      } else if (l.in_value) {
        p += (p.empty() ? "" : ".") + l.key;
      } else {
        break;
      }
    }
    return p;
  }

  // A number or a "last read" can be the rest of a large file.
  static std::string shortened(const std::string& text) {
    return text.size() <= 200 ? text : text.substr(0, 200) + "...";
  }

  std::string where(size_t offset) const {
    return source_.string() + ":" + line_and_column(text_, offset) + ": ";
  }

  const std::string& text_;
  const std::filesystem::path& source_;
  nlohmann::detail::json_sax_dom_parser<json> dom_;
  std::vector<Level> path_;
};

SceneFile parse_scene_json_checked(const std::string& text, const std::filesystem::path& source) {
  json j;
  SceneJsonReader reader(text, source, j);
  json::sax_parse(text, &reader);
  if (!j.is_object()) throw Error(source.string() + ": a scene file must be a JSON object");
  std::set<std::string> keys = {"objs",   "materials",   "camera",
                                "lights", "quad_lights", "environment"};
  for (const std::string& k : setting_scene_keys()) keys.insert(k);
  check_keys(j, keys, source, "");
  SceneFile f;
  f.source = source;
  f.warnings = duplicate_key_warnings(text, source);
  if (!j.contains("objs")) fail(source, "objs", "is missing (list the OBJ files to load)");
  const json& objs = j["objs"];
  if (!objs.is_array() || objs.empty()) fail(source, "objs", "must be a non-empty array");
  for (size_t i = 0; i < objs.size(); ++i) f.objs.push_back(parse_obj(objs[i], source, i));
  if (j.contains("materials")) {
    const json& materials = j["materials"];
    if (!materials.is_object()) {
      fail(source, "materials", "must be an object that maps material names to their lobes");
    }
    for (auto it = materials.begin(); it != materials.end(); ++it) {
      f.materials[it.key()] = parse_material(it.value(), source, it.key());
      const std::string key = texture_key(f.materials[it.key()]);
      if (it.value().contains(key)) {
        f.diffuse_textures[it.key()] =
            parse_texture_path(it.value()[key], source, "materials." + it.key() + "." + key);
      }
      if (it.value().contains("alpha_texture")) {
        f.alpha_textures[it.key()] = parse_texture_path(it.value()["alpha_texture"], source,
                                                        "materials." + it.key() + ".alpha_texture");
      }
    }
  }
  for (size_t i = 0; i < f.objs.size(); ++i) {
    const std::optional<std::string>& name = f.objs[i].material;
    if (name && !f.materials.count(*name)) {
      fail(source, "objs[" + std::to_string(i) + "].material",
           "names material '" + *name + "', which \"materials\" does not define");
    }
  }
  if (j.contains("quad_lights")) {
    const json& lights = j["quad_lights"];
    if (!lights.is_array()) fail(source, "quad_lights", "must be an array");
    for (size_t i = 0; i < lights.size(); ++i) {
      f.quad_lights.push_back(
          parse_quad_light(lights[i], source, "quad_lights[" + std::to_string(i) + "]"));
    }
  }
  if (j.contains("lights")) parse_lights(j["lights"], source, f);
  if (j.contains("camera")) f.camera = parse_camera(j["camera"], source);
  if (j.contains("environment")) f.environment = parse_environment(j["environment"], source);
  // The settings, as written; the render layer reads them (render/settings.h, overrides_from).
  f.settings.source = source;
  for (const std::string& k : setting_scene_keys()) {
    if (j.contains(k)) f.settings.values[k] = j[k];
  }
  return f;
}

}  // namespace

SceneFile read_scene_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(path.string() + ": file not found");
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".json") {
    SceneFile f;
    f.source = path;
    f.settings.source = path;
    f.objs.push_back(ObjReference{path});
    return f;
  }
  return parse_scene_json(read_file(path), path);
}

namespace {

// The scene file's objs[i] into the scene, an error naming the entry where the file is JSON.
void load_entry(const SceneFile& file, size_t i, const ObjLoader& load, Scene& scene,
                Warnings& warnings) {
  try {
    load(file.objs[i], scene, warnings);
  } catch (const Error& e) {
    if (file.source.extension() != ".json") throw;
    throw Error(file.source.string() + ": objs[" + std::to_string(i) + "]: " + e.what());
  }
}

// A "materials" entry that no OBJ material is called and no objs[i].material names.
void warn_unused_materials(const SceneFile& file, const std::set<std::string>& used,
                           Warnings& warnings) {
  for (const auto& [name, material] : file.materials) {
    if (!used.count(name)) {
      warnings.add(file.source.string() + ": \"materials." + name +
                   "\" is unused: no OBJ material is called '" + name +
                   "' and no objs[i].material names it");
    }
  }
}

// Each quad light: two black, emissive triangles with a material of their own.
void add_quad_lights(const SceneFile& file, Scene& scene) {
  for (size_t i = 0; i < file.quad_lights.size(); ++i) {
    const QuadLight& q = file.quad_lights[i];
    int material = static_cast<int>(scene.materials.size());
    scene.materials.push_back(
        SceneMaterial{"quad_lights[" + std::to_string(i) + "]", glm::vec3(0.0f), q.radiance});
    for (const Triangle& t : q.triangles(material)) scene.triangles.push_back(t);
  }
}

}  // namespace

Scene load_scene(const SceneFile& file, Warnings& warnings) {
  return load_scene(file, warnings, [&file](const ObjReference& obj, Scene& scene, Warnings& w) {
    // The textures of materials that the scene file replaces are never used: not read.
    auto replaced = [&file, &obj](const std::string& material) {
      return obj.material.has_value() || file.materials.count(material) > 0;
    };
    if (is_gltf_path(obj.path)) {
      GltfOptions options;
      options.replaced = replaced;
      load_gltf(obj.path, obj.matrix(), scene, w, options);
      return;
    }
    ObjTextureOptions textures;
    textures.replaced = replaced;
    load_obj(obj.path, obj.matrix(), scene, w, textures);
  });
}

Scene load_scene(const SceneFile& file, Warnings& warnings, const ObjLoader& load,
                 const ImageReader& read, const ImageReader& read_data) {
  Scene scene;
  for (const std::string& w : file.warnings) warnings.add(w);
  // The environment first: a map that cannot be read fails before a large OBJ is parsed.
  if (file.environment) scene.environment = load_environment(*file.environment, read, warnings);
  std::set<std::string> used;           // "materials" entries that took effect
  std::map<std::string, int> assigned;  // objs[i].material entries, by their index in the scene
  std::map<std::string, int> textures;  // "materials" entries' diffuse_texture, once read
  // An entry as it goes into the scene, with its texture read the first time it is used.
  std::map<std::string, int> coverage;  // and their alpha_texture
  auto entry_material = [&](const std::string& name, const SceneMaterial& entry) {
    SceneMaterial m = entry;
    auto alpha_path = file.alpha_textures.find(name);
    if (alpha_path != file.alpha_textures.end()) {
      auto [it, first] = coverage.emplace(name, -1);
      if (first) {
        // Read as data, as MTL's map_d.
        it->second = add_coverage_texture(
            scene,
            add_data_texture(scene, alpha_path->second,
                             file.source.string() + ": \"materials." + name + ".alpha_texture\"",
                             warnings, read_data, "its coverage is its alpha alone"));
      }
      m.alpha_texture.image = it->second;
    }
    auto path = file.diffuse_textures.find(name);
    if (path == file.diffuse_textures.end()) return m;
    auto [it, first] = textures.emplace(name, -1);
    if (first) {
      it->second = add_texture(
          scene, path->second,
          file.source.string() + ": \"materials." + name + "." + texture_key(entry) + "\"",
          warnings, read);
    }
    m.diffuse_texture.image = it->second;
    return m;
  };
  for (size_t i = 0; i < file.objs.size(); ++i) {
    const ObjReference& obj = file.objs[i];
    const size_t first_material = scene.materials.size();
    const size_t first_triangle = scene.triangles.size();
    load_entry(file, i, load, scene, warnings);
    if (obj.material) {
      // One material for the whole OBJ: its own are used by no triangle, and dropped.
      auto entry = file.materials.find(*obj.material);
      if (entry == file.materials.end()) {  // parse_scene_json refuses this; a guard for callers
        throw Error(file.source.string() + ": \"objs[" + std::to_string(i) +
                    "].material\" names material '" + *obj.material +
                    "', which \"materials\" does not define");
      }
      scene.materials.resize(first_material);
      auto [it, added] = assigned.emplace(*obj.material, static_cast<int>(first_material));
      if (added) scene.materials.push_back(entry_material(entry->first, entry->second));
      for (size_t t = first_triangle; t < scene.triangles.size(); ++t) {
        scene.triangles[t].material = it->second;
      }
      used.insert(*obj.material);
      warn_unseen_textures(file, scene, i, first_triangle, warnings);
      continue;
    }
    // An entry replaces the OBJ's material of its name whole (lobes it does not give are zero).
    for (size_t m = first_material; m < scene.materials.size(); ++m) {
      auto entry = file.materials.find(scene.materials[m].name);
      if (entry == file.materials.end()) continue;
      scene.materials[m] = entry_material(entry->first, entry->second);
      used.insert(entry->first);
    }
    warn_unseen_textures(file, scene, i, first_triangle, warnings);
  }
  warn_unused_materials(file, used, warnings);
  add_quad_lights(file, scene);
  // The scene file's "lights" beside those its glTF files brought (KHR_lights_punctual).
  scene.punctual_lights.insert(scene.punctual_lights.end(), file.punctual_lights.begin(),
                               file.punctual_lights.end());
  pack_texels8(scene);
  return scene;
}

}  // namespace swell
