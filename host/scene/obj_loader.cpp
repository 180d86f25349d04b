#include "scene/obj_loader.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>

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

// The files an OBJ's mtllib lines name. The OBJ spec's `mtllib filename1 filename2 ...` names
// several libraries separated by blanks; exporters that allow blanks in a file name (Blender
// writes `mtllib my model.mtl`) write one name with blanks. So a line's whole text is one name
// when a file of that name exists beside the OBJ, and a list of names otherwise.
std::vector<std::string> library_file_names(const std::vector<std::string>& lines,
                                            const std::filesystem::path& obj) {
  std::vector<std::string> out;
  for (const std::string& line : lines) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(obj.parent_path() / line, ec)) {
      out.push_back(line);
      continue;
    }
    std::istringstream names(line);
    for (std::string n; names >> n;) out.push_back(n);
  }
  return out;
}

bool finite_non_negative(const float v[3]) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(v[i]) || v[i] < 0.0f) return false;
  }
  return true;
}

bool is_space(char c) {
  return c == ' ' || c == '\t';
}

// What swell reads from one material of an MTL text beside tinyobjloader's material_t.
struct MtlMaterialInfo {
  std::set<std::string> keys;                // the keys it gives
  std::map<std::string, int> key_line;       // the line of each key's first use, in its library
  std::map<std::string, std::string> value;  // each key's (last) value, trimmed
  size_t library = 0;                        // index of the library that defines it
  int newmtl_line = 0;                       // line of its newmtl in that library; 0: none
  std::string name;                          // as its newmtl gives it, for messages
  int map_kd_line = 0;                       // line of its (last) map_Kd in that library; 0: none
};

// The keys each material of an MTL text gives, in the order of tinyobjloader's materials (its
// LoadMtl: lines end at "\n", "\r\n" or a lone "\r"; trailing blanks are trimmed; a key counts
// when a blank and a value follow it; a material is kept at the next "newmtl" when it has a name,
// and the last one always). tinyobjloader fills absent keys with its own defaults (Ni 1, Ns 1, Tf
// 0, Kd 0.6 beside map_Kd), where Blender's reference tool (and so swell) uses others; this tells
// the two apart. The text is the libraries joined, each beginning a line at `library_starts`
// (byte offsets, the first 0); tinyobjloader does not say on which line a key was, so this finds
// the line of each map_Kd, for messages about its texture.
std::vector<MtlMaterialInfo> mtl_materials(const std::string& mtl_text,
                                           const std::vector<size_t>& library_starts) {
  std::vector<MtlMaterialInfo> out;
  MtlMaterialInfo current;
  bool named = false;
  size_t library = 0;
  int line_number = 0;  // within the library
  size_t pos = 0;
  while (pos < mtl_text.size()) {
    while (library + 1 < library_starts.size() && pos >= library_starts[library + 1]) {
      ++library;
      line_number = 0;
    }
    ++line_number;
    size_t end = mtl_text.find_first_of("\r\n", pos);
    if (end == std::string::npos) end = mtl_text.size();
    std::string line = mtl_text.substr(pos, end - pos);
    pos = end + 1;
    if (end + 1 < mtl_text.size() && mtl_text[end] == '\r' && mtl_text[end + 1] == '\n') ++pos;
    size_t last = line.find_last_not_of(" \t");
    line = last == std::string::npos ? std::string() : line.substr(0, last + 1);
    size_t b = 0;
    while (b < line.size() && is_space(line[b])) ++b;
    if (b == line.size() || line[b] == '#') continue;
    size_t e = b;
    while (e < line.size() && !is_space(line[e])) ++e;
    if (e == line.size()) continue;  // a key without a value
    std::string key = line.substr(b, e - b);
    if (key == "newmtl") {
      if (named) out.push_back(current);
      current = MtlMaterialInfo{};
      current.library = library;
      current.newmtl_line = line_number;
      current.name = trim(line.substr(e));
      named = e + 1 < line.size();
      continue;
    }
    current.keys.insert(key);
    current.key_line.emplace(key, line_number);
    size_t v = e;
    while (v < line.size() && is_space(line[v])) ++v;
    current.value[key] = line.substr(v);
    if (key == "map_Kd") current.map_kd_line = line_number;
  }
  out.push_back(current);
  return out;
}

// Whether a map_Kd option moves or clamps the texture, which swell does not do (it repeats the
// texture at the face's vt).
bool has_placement_options(const tinyobj::texture_option_t& o) {
  for (int i = 0; i < 3; ++i) {
    if (o.scale[i] != 1.0f || o.origin_offset[i] != 0.0f || o.turbulence[i] != 0.0f) return true;
  }
  return o.clamp;
}

glm::vec3 to_vec3(const float v[3]) {
  return glm::vec3(v[0], v[1], v[2]);
}

// An MTL material of the PBR extension (Pr roughness, Pm metallic) as the glTF metallic-roughness
// material: `mat` has its name, Kd (the base colour, times map_Kd) and Ke; Pm absent is 0, Pr
// absent is the glossy lobe's (2 / (Ns + 2))^(1/4) from Ns (1 without Ns), Ni the ior (default
// 1.5). Ks, Tf and illum do not apply.
SceneMaterial to_metallic_roughness(const tinyobj::material_t& m,
                                    const std::set<std::string>& given, SceneMaterial mat, float ns,
                                    const std::string& file) {
  auto fail = [&](const std::string& what) {
    throw Error(file + ": material '" + mat.name + "': " + what);
  };
  auto unit = [&](const char* key, float value) {
    if (!(value >= 0.0f && value <= 1.0f)) {
      fail(std::string(key) + " must be in [0, 1] (got " + std::to_string(value) + ")");
    }
    return value;
  };
  mat.metallic_roughness = true;
  mat.metallic = given.count("Pm") > 0 ? unit("Pm", m.metallic) : 0.0f;
  mat.roughness = given.count("Pr") > 0 ? unit("Pr", m.roughness)
                  : given.count("Ns") > 0
                      ? static_cast<float>(std::pow(2.0 / (static_cast<double>(ns) + 2.0), 0.25))
                      : 1.0f;
  mat.ior = given.count("Ni") > 0 ? m.ior : 1.5f;
  if (!std::isfinite(mat.ior) || !(mat.ior > 0.0f)) {
    fail("Ni must be positive and finite (got " + std::to_string(mat.ior) + ")");
  }
  return mat;
}

// One MTL material as swell's lobes, exactly as Blender's reference tool reads it
// (../shared/tools/cycles_render.py, mtl_materials): Kd diffuse and Ke emission always; then
// illum 4, 6, 7 or 9 is glass (Tf, default 1 1 1; Ni, default 1.5), illum 3 or 5 a mirror (Ks),
// and any other illum with Ks > 0 glossy with roughness (2 / (Ns + 2))^(1/4) (Ns default 0).
SceneMaterial to_scene_material(const tinyobj::material_t& m, const std::set<std::string>& given,
                                const std::string& file, bool blender = false) {
  SceneMaterial mat;
  mat.name = trim(m.name);
  auto fail = [&](const std::string& what) {
    throw Error(file + ": material '" + mat.name + "': " + what);
  };
  const bool has_tf = given.count("Tf") > 0;
  const bool has_ni = given.count("Ni") > 0;
  const bool has_ns = given.count("Ns") > 0;
  const bool has_kd = given.count("Kd") > 0;
  const bool has_map_kd = given.count("map_Kd") > 0;
  if (!finite_non_negative(m.diffuse)) fail("Kd must be finite and non-negative");
  if (!finite_non_negative(m.specular)) fail("Ks must be finite and non-negative");
  if (!finite_non_negative(m.emission)) fail("Ke must be finite and non-negative");
  if (has_tf && !finite_non_negative(m.transmittance)) fail("Tf must be finite and non-negative");
  const float ns = has_ns ? m.shininess : 0.0f;
  if (!std::isfinite(ns) || ns < 0.0f) {
    fail("Ns must be finite and non-negative (got " + std::to_string(ns) + ")");
  }
  // map_Kd without Kd is the texture times 1, as the reference tool reads it (tinyobjloader
  // would make it 0.6).
  mat.diffuse = has_map_kd && !has_kd ? glm::vec3(1.0f) : to_vec3(m.diffuse);
  // map_Ke without Ke is the texture times 1, as map_Kd without Kd is.
  mat.emission =
      given.count("map_Ke") > 0 && given.count("Ke") == 0 ? glm::vec3(1.0f) : to_vec3(m.emission);
  if (given.count("Pr") > 0 || given.count("Pm") > 0)
    return to_metallic_roughness(m, given, mat, ns, file);
  const glm::vec3 ks = to_vec3(m.specular);
  switch (m.illum) {
    case 4:
    case 6:
    case 7:
    case 9: {
      mat.glass = has_tf ? to_vec3(m.transmittance) : glm::vec3(1.0f);
      mat.ior = has_ni ? m.ior : 1.5f;
      if (!std::isfinite(mat.ior) || !(mat.ior > 0.0f)) {
        fail("Ni (the index of refraction of illum " + std::to_string(m.illum) +
             " glass) must be positive and finite (got " + std::to_string(mat.ior) + ")");
      }
      break;
    }
    case 3:
    case 5:
      if (is_nonzero(ks)) mat.mirror = ks;
      break;
    default:
      if (is_nonzero(ks) && blender) {
        // Blender's export of a Principled BSDF, read as Blender's importer reads it: Ks is the
        // Specular level, a dielectric reflectance F0 = 0.08 Ks at normal incidence (0.04, an
        // ior of 1.5, for the exporter's default 0.5), and Ns = 1000 (1 - roughness)^2
        // (docs/materials-and-textures.md, "Blender's MTL files"). swell's glossy lobe has no
        // Fresnel, so its colour is that reflectance.
        const float level = (ks.x + ks.y + ks.z) / 3.0f;
        mat.glossy = glm::vec3(std::min(0.08f * level, 1.0f));
        mat.roughness = std::clamp(1.0f - static_cast<float>(std::sqrt(
                                              std::min(static_cast<double>(ns), 1000.0) / 1000.0)),
                                   0.0f, 1.0f);
      } else if (is_nonzero(ks)) {
        mat.glossy = ks;
        mat.roughness = static_cast<float>(std::pow(2.0 / (static_cast<double>(ns) + 2.0), 0.25));
      }
      break;
  }
  return mat;
}

// Coverage from the MTL (docs/materials-and-textures.md, "Alpha"). `d` (or `Tr` = 1 - d, as
// tinyobjloader reads it into dissolve) is the factor. The texture is map_d's: its alpha channel
// where it has one, else its R (a grey mask, as Crytek Sponza's); without map_d, map_Kd's alpha
// channel where it is not all 1. With a texture the material is MASK at 0.5: the masks real OBJ
// scenes carry are binary (Sponza's leaves, chains and flowers), and a cut keeps the film sharp
// with no noise; with `d` < 1 alone it is BLEND (a uniform dissolve is a fraction of coverage).
void load_alpha(const tinyobj::material_t& m, const MtlMaterialInfo& info,
                const std::vector<MaterialLibrary>& libraries, const std::string& name,
                SceneMaterial& mat, Scene& scene, Warnings& warnings,
                const ObjTextureOptions& options) {
  const bool has_factor = info.keys.count("d") > 0 || info.keys.count("Tr") > 0;
  const float factor = has_factor ? std::clamp(static_cast<float>(m.dissolve), 0.0f, 1.0f) : 1.0f;
  int coverage = -1;
  if (info.keys.count("map_d") > 0) {
    std::string where =
        info.library < libraries.size() ? libraries[info.library].path.string() : name;
    std::filesystem::path folder = info.library < libraries.size()
                                       ? libraries[info.library].path.parent_path()
                                       : std::filesystem::path();
    if (info.key_line.count("map_d")) {
      where += ':';
      where += std::to_string(info.key_line.at("map_d"));
    }
    const std::string texname = trim(m.alpha_texname);
    where += ": map_d '" + texname + "' of material '" + mat.name + "'";
    if (texname.empty()) {
      warnings.add(where + ": no file name; the material is opaque");
    } else {
      std::filesystem::path file(texname);
      if (file.is_relative()) file = folder / file;
      // Coverage is data: a grey level's code scaled to [0, 1], as an alpha channel's, whatever
      // the file's depth (an sRGB decoding would cut a 16-bit mask's 0.6 as 0.32).
      coverage = add_coverage_texture(
          scene, add_data_texture(scene, file, where, warnings, options.read_data,
                                  "its coverage is its d alone"));
    }
  } else if (mat.diffuse_texture.present() &&
             scene.textures[static_cast<size_t>(mat.diffuse_texture.image)].has_partial_alpha()) {
    coverage = mat.diffuse_texture.image;
  }
  if (coverage >= 0) {
    mat.alpha_mode = SceneMaterial::AlphaMode::mask;
    mat.alpha_cutoff = 0.5f;
    mat.alpha_texture.image = coverage;
    mat.alpha_factor = factor;
  } else if (factor < 1.0f) {
    mat.alpha_mode = SceneMaterial::AlphaMode::blend;
    mat.alpha_factor = factor;
  }
}

// A texture statement swell reads: its key, tinyobjloader's file name and options of it, the
// slot it fills, whether its texels are colours (sRGB-decoded 8-bit) or data (map_Pr, map_Pm,
// norm, map_bump: linear), and which materials have the slot (the lobe or material it
// multiplies).
struct MtlTextureKey {
  const char* key;
  const std::string tinyobj::material_t::*texname;
  const tinyobj::texture_option_t tinyobj::material_t::*texopt;
  TextureSlot SceneMaterial::*slot;
  bool colour;
  bool (*applies)(const SceneMaterial&);
  // What the material does without the texture, for the warning when it cannot be read.
  const char* without;
};

const MtlTextureKey kMtlTextureKeys[] = {
    {"map_Kd", &tinyobj::material_t::diffuse_texname, &tinyobj::material_t::diffuse_texopt,
     &SceneMaterial::diffuse_texture, true, [](const SceneMaterial&) { return true; },
     "the material uses its diffuse colour alone"},
    {"map_Ke", &tinyobj::material_t::emissive_texname, &tinyobj::material_t::emissive_texopt,
     &SceneMaterial::emission_texture, true, [](const SceneMaterial& m) { return m.is_emissive(); },
     "the material emits its Ke alone"},
    {"map_Ks", &tinyobj::material_t::specular_texname, &tinyobj::material_t::specular_texopt,
     &SceneMaterial::glossy_texture, true,
     [](const SceneMaterial& m) { return !m.metallic_roughness && is_nonzero(m.glossy); },
     "the material uses its Ks alone"},
    {"map_Pr", &tinyobj::material_t::roughness_texname, &tinyobj::material_t::roughness_texopt,
     &SceneMaterial::roughness_texture, false,
     [](const SceneMaterial& m) { return m.metallic_roughness; }, "the material uses its Pr alone"},
    {"map_Pm", &tinyobj::material_t::metallic_texname, &tinyobj::material_t::metallic_texopt,
     &SceneMaterial::metallic_texture, false,
     [](const SceneMaterial& m) { return m.metallic_roughness; }, "the material uses its Pm alone"},
    // A tangent-space normal map, else a height map (docs/materials-and-textures.md, "Normal and
    // bump maps"); tinyobjloader reads all three spellings of the bump map into bump_texname.
    {"norm", &tinyobj::material_t::normal_texname, &tinyobj::material_t::normal_texopt,
     &SceneMaterial::normal_texture, false, [](const SceneMaterial&) { return true; },
     "the material keeps its smooth normals"},
    {"map_bump", &tinyobj::material_t::bump_texname, &tinyobj::material_t::bump_texopt,
     &SceneMaterial::bump_texture, false, [](const SceneMaterial&) { return true; },
     "the material keeps its smooth normals"},
    {"map_Bump", &tinyobj::material_t::bump_texname, &tinyobj::material_t::bump_texopt,
     &SceneMaterial::bump_texture, false, [](const SceneMaterial&) { return true; },
     "the material keeps its smooth normals"},
    {"bump", &tinyobj::material_t::bump_texname, &tinyobj::material_t::bump_texopt,
     &SceneMaterial::bump_texture, false, [](const SceneMaterial&) { return true; },
     "the material keeps its smooth normals"},
};

// Reads the textures (kMtlTextureKeys) of every material of this file that a face uses and the
// caller does not replace, into scene.textures (add_texture: once per file, a warning when it
// cannot), and the materials' coverage (load_alpha). A bump map's -bm scales its heights
// (SceneMaterial::bump_scale). A texture whose lobe the material does not
// have (map_Ks beside Ks 0, map_Ke without emission, map_Pr of a material without Pr or Pm) is not
// read, with a warning.
void load_textures(const tinyobj::ObjReader& reader, const std::vector<MaterialLibrary>& libraries,
                   const std::vector<MtlMaterialInfo>& given,
                   const std::vector<int>& material_index, const std::string& name, Scene& scene,
                   Warnings& warnings, const ObjTextureOptions& options) {
  const auto& materials = reader.GetMaterials();
  std::vector<bool> used(materials.size(), false);
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    for (int id : shape.mesh.material_ids) {
      if (id >= 0 && static_cast<size_t>(id) < used.size()) used[static_cast<size_t>(id)] = true;
    }
  }
  for (size_t i = 0; i < materials.size() && i < given.size(); ++i) {
    if (!used[i]) continue;
    const tinyobj::material_t& m = materials[i];
    SceneMaterial& mat = scene.materials[static_cast<size_t>(material_index[i])];
    if (options.replaced && options.replaced(mat.name)) continue;
    const MtlMaterialInfo& info = given[i];
    for (const MtlTextureKey& k : kMtlTextureKeys) {
      if (info.keys.count(k.key) == 0) continue;
      // The line of the key in its own library, so the message points at it (map_Kd's last).
      std::string where = name;
      std::filesystem::path folder;
      if (info.library < libraries.size()) {
        where = libraries[info.library].path.string();
        folder = libraries[info.library].path.parent_path();
      }
      const int line = std::string(k.key) == "map_Kd" ? info.map_kd_line
                       : info.key_line.count(k.key)   ? info.key_line.at(k.key)
                                                      : 0;
      if (line > 0) {
        // Appended in two steps: GCC 12 warns falsely (-Wrestrict) about ":" + std::to_string().
        where += ':';
        where += std::to_string(line);
      }
      // Windows exports separate folders with '\\': on this side, '/' (normalised_mtl_text has
      // done it before tinyobjloader read the line).
      const std::string texname = trim(m.*k.texname);
      where += std::string(": ") + k.key + " '" + texname + "' of material '" + mat.name + "'";
      if (texname.empty()) {
        warnings.add(where + (std::string(k.key) == "map_Kd"
                                  ? ": no file name; the material uses its diffuse colour alone"
                                  : ": no file name; the texture is not used"));
        continue;
      }
      if (!k.applies(mat)) {
        warnings.add(where + ": the material has nothing it multiplies (" +
                     (std::string(k.key) == "map_Ke"   ? "no Ke"
                      : std::string(k.key) == "map_Ks" ? "no glossy lobe: Ks 0, or Pr/Pm"
                                                       : "no Pr or Pm") +
                     "); the texture is not used");
        continue;
      }
      if (has_placement_options(m.*k.texopt)) {
        warnings.add(where +
                     ": options -s, -o, -t and -clamp are ignored (the texture repeats at the vt)");
      }
      std::filesystem::path file(texname);
      if (file.is_relative()) file = folder / file;
      if (k.colour) {
        (mat.*k.slot).image = add_texture(scene, file, where, warnings, options.read, k.without);
      } else {
        (mat.*k.slot).image =
            add_data_texture(scene, file, where, warnings, options.read_data, k.without);
      }
      if (k.slot == &SceneMaterial::bump_texture)
        mat.bump_scale = static_cast<float>((m.*k.texopt).bump_multiplier);
    }
    load_alpha(m, info, libraries, name, mat, scene, warnings, options);
  }
}

// The texture statements of the MTL format (map_Kd and the rest, bump, disp, decal, refl, norm).
bool is_texture_key(const std::string& key) {
  return key.rfind("map_", 0) == 0 || key == "bump" || key == "disp" || key == "decal" ||
         key == "refl" || key == "norm";
}

bool is_number(const std::string& token) {
  if (token.empty()) return false;
  char* end = nullptr;
  std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size();
}

// One line of MTL text as tinyobjloader should read it: in a texture statement, each of the
// options -o, -s and -t, which the MTL spec gives one to three numbers (u [v [w]]), gets all
// three, the missing ones at the spec's defaults (0 for -o and -t, 1 for -s), since
// tinyobjloader always takes three and so swallowed the file name of `-o 0.1 file.png`; and the
// file name's '\' separators (Windows exports) become '/'. Other lines are kept as they are.
std::string normalised_mtl_line(const std::string& line) {
  std::vector<std::string> tokens;
  {
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && is_space(line[i])) ++i;
      size_t b = i;
      while (i < line.size() && !is_space(line[i])) ++i;
      if (i > b) tokens.push_back(line.substr(b, i - b));
    }
  }
  if (tokens.size() < 2 || !is_texture_key(tokens[0])) return line;
  std::string out = tokens[0];
  size_t t = 1;
  // Options, as tinyobjloader's ParseTextureNameAndOption takes them; what follows is the name.
  while (t < tokens.size() && tokens[t].size() > 1 && tokens[t][0] == '-' &&
         !is_number(tokens[t])) {
    const std::string option = tokens[t++];
    out += " " + option;
    if (option == "-o" || option == "-s" || option == "-t") {
      const char* fill = option == "-s" ? "1" : "0";
      int given = 0;
      // At most three numbers, and never the last token, which is the file name.
      while (given < 3 && t + 1 < tokens.size() && is_number(tokens[t])) {
        out += " " + tokens[t++];
        ++given;
      }
      for (; given < 3; ++given) out += std::string(" ") + fill;
    } else {
      // Every other option takes its fixed count (-mm two, the others one): kept as written.
      const int count = option == "-mm" ? 2 : 1;
      for (int k = 0; k < count && t + 1 < tokens.size(); ++k) out += " " + tokens[t++];
    }
  }
  for (; t < tokens.size(); ++t) {
    std::string name = tokens[t];
    std::replace(name.begin(), name.end(), '\\', '/');
    out += " " + name;
  }
  return out;
}

// The MTL text with every line normalised (normalised_mtl_line), its line ends kept, so that
// line numbers stay those of the file.
std::string normalised_mtl_text(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find_first_of("\r\n", pos);
    if (end == std::string::npos) end = text.size();
    out += normalised_mtl_line(text.substr(pos, end - pos));
    // "\r\n" is one line end, as a lone "\r" or "\n" is.
    size_t next = std::min(end + 1, text.size());
    if (end + 1 < text.size() && text[end] == '\r' && text[end + 1] == '\n') ++next;
    out += text.substr(end, next - end);
    pos = next;
  }
  return out;
}

// Whether an MTL text is Blender's export (its first line "# Blender MTL File: ..." or, since
// Blender 3, "# Blender 3.6.0 MTL File: ..."), whose Ks means what Blender's importer reads.
bool is_blender_mtl(const std::string& text) {
  const size_t end = text.find_first_of("\r\n");
  const std::string first = text.substr(0, end);
  return first.rfind("# Blender", 0) == 0 && first.find("MTL File") != std::string::npos;
}

// The MTL keys swell reads (to_scene_material, to_metallic_roughness, load_textures; newmtl starts
// a material).
bool is_used_mtl_key(const std::string& key) {
  static const std::set<std::string> used = {
      "Kd",     "Ks",     "Ke",     "Ns",     "Ni",       "Tf",       "illum",
      "map_Kd", "map_Ke", "map_Ks", "map_Pr", "map_Pm",   "Pr",       "Pm",
      "d",      "Tr",     "map_d",  "norm",   "map_bump", "map_Bump", "bump"};
  return used.count(key) > 0;
}

// Why swell ignores a key tinyobjloader knows, for the warning; "" for a key it does not know.
std::string ignored_key_reason(const std::string& key) {
  static const std::map<std::string, std::string> known = {
      {"map_Ka", "ambient texture: a path tracer finds the ambient light itself"},
      {"disp", "displacement is not supported"},
      {"decal", "decal textures are not supported"},
      {"refl", "reflection maps are not supported"},
      {"Ps", "PBR sheen is not supported"},
      {"Pc", "PBR clearcoat is not supported"},
      {"Pcr", "PBR clearcoat roughness is not supported"},
      {"aniso", "anisotropy is not supported"},
      {"anisor", "anisotropy is not supported"},
      {"map_Ps", "sheen textures are not supported"},
      {"map_Ns", "specular exponent textures are not supported"},
      {"Kt", "transmittance is read from Tf"},
  };
  auto it = known.find(key);
  return it != known.end() ? it->second : "";
}

// Warns once per key and library about every MTL key swell does not use, tinyobjloader's own
// keys included (it parses map_d, bump, Pr and the rest, so they never reach
// unknown_parameter), naming the library and the line. `d 1` and `Tr 0` (opaque, as Blender and
// most exporters write them) and Ka change nothing and are not warned about.
void warn_ignored_keys(const std::vector<MtlMaterialInfo>& given,
                       const std::vector<MaterialLibrary>& libraries, const std::string& name,
                       Warnings& warnings) {
  std::set<std::pair<size_t, std::string>> warned;
  for (const MtlMaterialInfo& info : given) {
    for (const auto& [key, line] : info.key_line) {
      // Ka, the ambient colour of a rasteriser's lighting model, is what a path tracer computes
      // (the light that arrives from everywhere else): nothing of it is lost, so it is silent.
      if (is_used_mtl_key(key) || key == "Ka") continue;
      const std::string value = info.value.count(key) ? trim(info.value.at(key)) : "";
      if ((key == "d" && is_number(value) && std::strtod(value.c_str(), nullptr) == 1.0) ||
          (key == "Tr" && is_number(value) && std::strtod(value.c_str(), nullptr) == 0.0)) {
        continue;
      }
      if (!warned.insert({info.library, key}).second) continue;
      std::string where =
          info.library < libraries.size() ? libraries[info.library].path.string() : name;
      where += ':';
      where += std::to_string(line);
      const std::string reason = ignored_key_reason(key);
      warnings.add(where + ": " + (reason.empty() ? "unknown MTL key" : "MTL key") + " '" + key +
                   "' ignored" + (reason.empty() ? "" : ": " + reason) + " (first in material '" +
                   info.name + "')");
    }
  }
}

// A warning with its digits removed: tinyobjloader's line numbers in the libraries joined (as
// the OBJ's parse reads them) are not those within each library.
std::string without_digits(std::string s) {
  s.erase(std::remove_if(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; }), s.end());
  return s;
}

// tinyobjloader's warnings about each library (its LoadMtl's), each once, naming the library;
// returns them, so that parse_obj does not repeat them naming the OBJ.
std::set<std::string> warn_library_parse(const std::vector<MaterialLibrary>& libraries,
                                         Warnings& warnings) {
  std::set<std::string> all;
  for (const MaterialLibrary& lib : libraries) {
    std::map<std::string, int> material_map;
    std::vector<tinyobj::material_t> materials;
    std::istringstream in(normalised_mtl_text(lib.text));
    std::string warning, error;
    tinyobj::LoadMtl(&material_map, &materials, &in, &warning, &error);
    std::istringstream lines(warning + "\n" + error);
    for (std::string line; std::getline(lines, line);) {
      line = trim(line);
      if (line.empty()) continue;
      if (all.insert(without_digits(line)).second) warnings.add(lib.path.string() + ": " + line);
    }
  }
  return all;
}

// The libraries as one MTL text, as tinyobjloader reads them (at the first mtllib); the byte
// offset where each begins goes to `library_starts`, for mtl_materials' line numbers.
std::string joined_libraries(const std::vector<MaterialLibrary>& libraries,
                             std::vector<size_t>& library_starts) {
  std::string mtl_text;
  for (const MaterialLibrary& lib : libraries) {
    library_starts.push_back(mtl_text.size());
    mtl_text += normalised_mtl_text(lib.text) + "\n";
  }
  return mtl_text;
}

// Parses the OBJ (triangulated) and its MTL text into `reader`; tinyobjloader's warnings become
// swell's, once each, and its error throws.
void parse_obj(tinyobj::ObjReader& reader, const std::string& obj_text, const std::string& mtl_text,
               const std::string& name, Warnings& warnings,
               const std::set<std::string>& library_warnings = {}) {
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  bool ok = reader.ParseFromString(obj_text, mtl_text, config);
  if (!reader.Warning().empty()) {
    std::istringstream lines(reader.Warning());
    std::set<std::string> seen;
    for (std::string line; std::getline(lines, line);) {
      line = trim(line);
      // Those about a library were said naming it (warn_library_parse).
      if (line.empty() || library_warnings.count(without_digits(line))) continue;
      if (seen.insert(line).second) warnings.add(name + ": " + line);
    }
  }
  if (!ok) throw Error(name + ": " + trim(reader.Error()));
}

// Where material i's newmtl is, "file.mtl:LINE", for messages.
std::string newmtl_location(const MtlMaterialInfo& info,
                            const std::vector<MaterialLibrary>& libraries,
                            const std::string& name) {
  std::string where =
      info.library < libraries.size() ? libraries[info.library].path.string() : name;
  if (info.newmtl_line > 0) {
    where += ':';
    where += std::to_string(info.newmtl_line);
  }
  return where;
}

// A name given to two materials (in one MTL or in two libraries of one OBJ) is resolved silently
// by tinyobjloader: usemtl finds the first (its material map keeps the first insert) and the
// later one is never used. Says so, naming both definitions.
void warn_duplicate_materials(const std::vector<tinyobj::material_t>& materials,
                              const std::vector<MtlMaterialInfo>& given,
                              const std::vector<MaterialLibrary>& libraries,
                              const std::string& name, Warnings& warnings) {
  std::map<std::string, size_t> first;  // by tinyobjloader's name, its map's key
  for (size_t i = 0; i < materials.size() && i < given.size(); ++i) {
    const std::string& key = materials[i].name;
    if (key.empty()) continue;
    auto [it, added] = first.emplace(key, i);
    if (added) continue;
    const std::string a = newmtl_location(given[it->second], libraries, name);
    const std::string b = newmtl_location(given[i], libraries, name);
    warnings.add(name + ": material '" + trim(key) + "' is defined twice, at " + a + " and at " +
                 b + "; faces use the first, the second is ignored (rename one of them)");
  }
}

// Appends the materials of this file to scene.materials (two files may use one name for
// different materials) and returns where each of tinyobjloader's materials went.
std::vector<int> add_materials(const tinyobj::ObjReader& reader,
                               const std::vector<MtlMaterialInfo>& given,
                               const std::vector<MaterialLibrary>& libraries,
                               const std::string& name, Scene& scene, Warnings& warnings) {
  const auto& materials = reader.GetMaterials();
  std::vector<int> material_index(materials.size());
  warn_duplicate_materials(materials, given, libraries, name, warnings);
  warn_ignored_keys(given, libraries, name, warnings);
  for (size_t i = 0; i < materials.size(); ++i) {
    const tinyobj::material_t& m = materials[i];
    // tinyobjloader reads the MTL text once, for the first mtllib; any further mtllib adds an
    // empty material, which gives no keys.
    const bool blender = i < given.size() && given[i].library < libraries.size() &&
                         is_blender_mtl(libraries[given[i].library].text);
    SceneMaterial mat = to_scene_material(
        m, i < given.size() ? given[i].keys : std::set<std::string>{}, name, blender);
    material_index[i] = static_cast<int>(scene.materials.size());
    scene.materials.push_back(mat);
  }
  return material_index;
}

// What turning tinyobjloader's faces into triangles reads: its arrays, the transform and the
// file's name for messages.
struct FaceSource {
  const tinyobj::attrib_t& attrib;
  size_t vertex_count, normal_count, texcoord_count;
  const glm::mat4& transform;
  // Normals follow the inverse transpose of the transform, so they stay perpendicular to the
  // surface under non-uniform scaling.
  glm::mat3 normal_matrix;
  const std::string& name;
};

// Corner k of `tri` from one face vertex: its position (transformed), its uv (has_uvs false when
// it has no vt) and its normal (zero when it has no vn).
void read_face_vertex(const FaceSource& src, const tinyobj::index_t& index, size_t k, Triangle& tri,
                      bool& has_uvs) {
  const std::string& name = src.name;
  int vi = index.vertex_index;
  // validate_obj_text has checked every index with tinyobjloader's reading of the lines;
  // this is the last guard before the array, should the two ever read a line differently.
  if (vi < 0 || static_cast<size_t>(vi) >= src.vertex_count) {
    throw Error(name + ": a face refers to vertex " + std::to_string(vi + 1) +
                ", but the file defines " + std::to_string(src.vertex_count));
  }
  glm::vec4 p(src.attrib.vertices[3 * static_cast<size_t>(vi) + 0],
              src.attrib.vertices[3 * static_cast<size_t>(vi) + 1],
              src.attrib.vertices[3 * static_cast<size_t>(vi) + 2], 1.0f);
  tri.v[k] = glm::vec3(src.transform * p);
  // The file's own coordinates were checked (validate_obj_text); a transform can still
  // move or scale them out of range.
  if (!within_coordinate_limit(tri.v[k])) {
    const glm::vec3& v = tri.v[k];
    throw Error(name + ": vertex " + std::to_string(vi + 1) + " lies at (" + std::to_string(v.x) +
                ", " + std::to_string(v.y) + ", " + std::to_string(v.z) +
                ") after the scene file's transform, " + kBeyondCoordinateLimit);
  }
  tri.n[k] = glm::vec3(0.0f);
  int ti = index.texcoord_index;
  if (ti == -1) {
    has_uvs = false;  // this vertex has no vt
  } else {
    // The same guard as for vertices: validate_obj_text checked the index.
    if (ti < 0 || static_cast<size_t>(ti) >= src.texcoord_count) {
      throw Error(name + ": a face refers to texture coordinate " + std::to_string(ti + 1) +
                  ", but the file defines " + std::to_string(src.texcoord_count));
    }
    tri.uv[k] = glm::vec2(src.attrib.texcoords[2 * static_cast<size_t>(ti) + 0],
                          src.attrib.texcoords[2 * static_cast<size_t>(ti) + 1]);
  }
  int ni = index.normal_index;
  if (ni == -1) return;  // this vertex has no vn
  // The same guard for normals: validate_obj_text checked the index, this keeps the array.
  if (ni < 0 || static_cast<size_t>(ni) >= src.normal_count) {
    throw Error(name + ": a face refers to normal " + std::to_string(ni + 1) +
                ", but the file defines " + std::to_string(src.normal_count));
  }
  glm::vec3 n(src.attrib.normals[3 * static_cast<size_t>(ni) + 0],
              src.attrib.normals[3 * static_cast<size_t>(ni) + 1],
              src.attrib.normals[3 * static_cast<size_t>(ni) + 2]);
  tri.n[k] = src.normal_matrix * n;
}

// Normalises the triangle's vertex normals, or drops them all (flat shading) when one is missing,
// zero or not finite; drops its uvs when a vertex had no vt.
void finish_shading(Triangle& tri, bool has_uvs) {
  tri.has_normals = true;
  for (size_t k = 0; k < 3; ++k) {
    // A vertex without vn, or a normal that is zero or not finite: the face is flat shaded.
    // Divided by its largest component first, so a long normal's length cannot overflow.
    glm::vec3 a = glm::abs(tri.n[k]);
    float largest = std::max(a.x, std::max(a.y, a.z));
    if (!(largest > 0.0f) || !std::isfinite(largest)) {
      tri.has_normals = false;
      break;
    }
    tri.n[k] = glm::normalize(tri.n[k] / largest);
  }
  if (!tri.has_normals) {
    for (glm::vec3& n : tri.n) n = glm::vec3(0.0f);
  }
  // A face with a vertex without vt has no uvs at all (its material's texture is not used).
  tri.has_uvs = has_uvs;
  if (!has_uvs) {
    for (glm::vec2& uv : tri.uv) uv = glm::vec2(0.0f);
  }
}

// The scene material of face f: its own, or the file's "default" one, appended to the scene the
// first time a face without a (known) material needs it.
int face_material(const tinyobj::mesh_t& mesh, size_t f, const std::vector<int>& material_index,
                  int& default_material, Scene& scene) {
  int mid = mesh.material_ids.empty() ? -1 : mesh.material_ids[f];
  if (mid >= 0 && static_cast<size_t>(mid) < material_index.size()) {
    return material_index[static_cast<size_t>(mid)];
  }
  if (default_material < 0) {
    default_material = static_cast<int>(scene.materials.size());
    scene.materials.push_back(SceneMaterial{"default"});
  }
  return default_material;
}

// Appends the file's triangles to scene.triangles, skipping degenerate ones with a warning that
// counts them; throws when none is left.
void add_triangles(const tinyobj::ObjReader& reader, const std::vector<int>& material_index,
                   const std::string& name, const glm::mat4& transform, Scene& scene,
                   Warnings& warnings) {
  const tinyobj::attrib_t& attrib = reader.GetAttrib();
  const FaceSource src{attrib,
                       attrib.vertices.size() / 3,
                       attrib.normals.size() / 3,
                       attrib.texcoords.size() / 2,
                       transform,
                       glm::transpose(glm::inverse(glm::mat3(transform))),
                       name};
  // A transform that mirrors (negative determinant: an odd number of negative scales) turns
  // counter-clockwise corners clockwise, and so the geometric normal, which decides the side a
  // one-sided light emits from, inwards. pbrt and Cycles keep a mirrored object's orientation:
  // swapping two corners (with their normals and uvs) restores it.
  const bool mirrored = glm::determinant(transform) < 0.0f;
  int default_material = -1;
  size_t degenerate = 0;
  size_t added = 0;
  // Room for every face at once: growing by doubling could leave up to twice the triangles'
  // memory reserved (Crytek Sponza's 262,267 triangles are just past 2^18).
  size_t faces = 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes())
    faces += shape.mesh.num_face_vertices.size();
  scene.triangles.reserve(scene.triangles.size() + faces);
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
      bool has_uvs = true;
      for (size_t k = 0; k < 3; ++k) {
        read_face_vertex(src, mesh.indices[offset + k], k, tri, has_uvs);
      }
      finish_shading(tri, has_uvs);
      if (mirrored) {
        std::swap(tri.v[1], tri.v[2]);
        std::swap(tri.n[1], tri.n[2]);
        std::swap(tri.uv[1], tri.uv[2]);
      }
      offset += 3;
      tri.material = face_material(mesh, f, material_index, default_material, scene);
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

}  // namespace

void load_obj(const std::filesystem::path& path, const glm::mat4& transform, Scene& scene,
              Warnings& warnings, const ObjTextureOptions& textures) {
  const std::string name = path.string();
  std::string obj_text = read_file(path, "an OBJ file");
  scene.source_files.push_back(path);
  std::vector<MaterialLibrary> libraries;
  for (const std::string& lib : library_file_names(material_libraries(obj_text), path)) {
    std::filesystem::path mtl = path.parent_path() / lib;
    // Checked before it is opened: opening a FIFO would block.
    std::error_code ec;
    if (!std::filesystem::is_regular_file(mtl, ec) || !std::ifstream(mtl)) {
      warnings.add(name + ": material library '" + lib + "' not found in '" +
                   path.parent_path().string() + "'; its materials get the default (diffuse 0.5)");
      continue;
    }
    libraries.push_back(MaterialLibrary{mtl, read_file(mtl)});
    scene.source_files.push_back(mtl);
  }
  load_obj_text(obj_text, libraries, name, transform, scene, warnings, textures);
}

void load_obj_text(const std::string& obj_text, const std::string& mtl_text,
                   const std::string& name, const glm::mat4& transform, Scene& scene,
                   Warnings& warnings) {
  std::filesystem::path mtl = name;
  mtl.replace_extension(".mtl");
  std::vector<MaterialLibrary> libraries;
  if (!mtl_text.empty()) libraries.push_back(MaterialLibrary{mtl, mtl_text});
  load_obj_text(obj_text, libraries, name, transform, scene, warnings);
}

void load_obj_text(const std::string& obj_text, const std::vector<MaterialLibrary>& libraries,
                   const std::string& name, const glm::mat4& transform, Scene& scene,
                   Warnings& warnings, const ObjTextureOptions& textures) {
  std::vector<size_t> library_starts;
  const std::string mtl_text = joined_libraries(libraries, library_starts);
  validate_obj_text(obj_text, name, warnings);
  const std::set<std::string> library_warnings = warn_library_parse(libraries, warnings);
  tinyobj::ObjReader reader;
  parse_obj(reader, obj_text, mtl_text, name, warnings, library_warnings);
  const std::vector<MtlMaterialInfo> given = mtl_materials(mtl_text, library_starts);
  const std::vector<int> material_index =
      add_materials(reader, given, libraries, name, scene, warnings);
  load_textures(reader, libraries, given, material_index, name, scene, warnings, textures);
  add_triangles(reader, material_index, name, transform, scene, warnings);
}

}  // namespace swell
