#include "scene/gltf_loader.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "core/file.h"
#include "image/image_io.h"
#include "scene/gltf_validate.h"
#include "scene/texture.h"

namespace swell {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Extensions swell reads (docs/gltf.md): anything else in extensionsRequired is an error, in
// extensionsUsed a warning.
const std::set<std::string>& known_extensions() {
  static const std::set<std::string> known = {
      "KHR_materials_emissive_strength", "KHR_materials_ior",
      "KHR_materials_transmission",      "KHR_materials_volume",
      "KHR_texture_transform",           "KHR_lights_punctual"};
  return known;
}

// Compressed geometry, which swell cannot decode: an error that says so, required or not, since the
// file's own geometry is then a placeholder or absent.
const char* compression_of(const std::string& extension) {
  if (extension == "KHR_draco_mesh_compression") return "Draco mesh compression";
  if (extension == "EXT_meshopt_compression" || extension == "KHR_meshopt_compression") {
    return "meshopt compression";
  }
  return nullptr;
}

std::string quoted_name(const std::string& n) {
  return n.empty() ? std::string() : " '" + n + "'";
}

std::string pointer(const char* array, size_t i) {
  return std::string("/") + array + "/" + std::to_string(i);
}

// A JSON number as a float, clamped to float's range: a cast of a double beyond it is undefined,
// and a file can say 1e300 anywhere. The checks after it (coordinate limits, ranges) then refuse
// it.
float to_float(double v) {
  if (std::isnan(v)) return std::numeric_limits<float>::quiet_NaN();
  const double m = std::numeric_limits<float>::max();
  return static_cast<float>(std::clamp(v, -m, m));
}

bool finite_all(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// A number of an extension object, or `fallback` when absent; an error naming `where` and the key
// when it is not a finite number.
double ext_number(const tinygltf::Value& o, const char* key, double fallback,
                  const std::string& where, const std::string& name) {
  if (!o.IsObject() || !o.Has(key)) return fallback;
  const tinygltf::Value& v = o.Get(key);
  if (!v.IsNumber() || !std::isfinite(v.GetNumberAsDouble())) {
    throw Error(name + ": " + where + "/" + key + " must be a finite number");
  }
  return v.GetNumberAsDouble();
}

// Everything one load shares: the file, the model, the options and what has been read so far.
struct GltfReader {
  std::string name;  // the file, for messages
  std::filesystem::path base_dir;
  const tinygltf::Model& model;
  const GltfOptions& options;
  const std::map<int, std::string>& image_bytes;  // uri images' bytes, by image
  Scene& scene;
  Warnings& warnings;
  GltfContents contents;
  std::map<int, int> materials;  // glTF material (-1 the default) -> scene material
  // (glTF image, decoded as sRGB colour) -> scene texture (-1: not read)
  std::map<std::pair<int, bool>, int> textures;
  std::set<std::string> warned;  // warnings given once per file, by kind
  size_t degenerate = 0;
  size_t triangles_added = 0;

  [[noreturn]] void fail(const std::string& where, const std::string& why) const {
    throw Error(name + ": " + where + ": " + why);
  }
  void warn_once(const std::string& kind, const std::string& message) {
    if (warned.insert(kind).second) warnings.add(name + ": " + message);
  }
};

void check_extensions(GltfReader& r) {
  const tinygltf::Model& m = r.model;
  for (size_t i = 0; i < m.extensionsRequired.size(); ++i) {
    const std::string& e = m.extensionsRequired[i];
    if (const char* c = compression_of(e)) {
      r.fail(pointer("extensionsRequired", i),
             "'" + e + "' (" + c + ") is not supported: decompress the file first, e.g. with " +
                 "gltf-transform or Blender");
    }
    if (!known_extensions().count(e)) {
      r.fail(pointer("extensionsRequired", i),
             "extension '" + e + "' is required, but swell does not support it (docs/gltf.md)");
    }
  }
  for (size_t i = 0; i < m.extensionsUsed.size(); ++i) {
    const std::string& e = m.extensionsUsed[i];
    if (const char* c = compression_of(e)) {
      r.fail(pointer("extensionsUsed", i),
             "'" + e + "' (" + c + ") is not supported: decompress the file first, e.g. with " +
                 "gltf-transform or Blender");
    }
    if (!known_extensions().count(e)) {
      r.warn_once("ext " + e, pointer("extensionsUsed", i) + ": extension '" + e +
                                  "' is not supported and ignored (docs/gltf.md)");
    }
  }
}

// The node's local transform: its matrix (column-major), or T * R * S (glTF 2.0, section 3.5.2).
glm::mat4 local_matrix(const GltfReader& r, size_t index) {
  const tinygltf::Node& n = r.model.nodes[index];
  const std::string where = pointer("nodes", index);
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16 || !finite_all(n.matrix)) {
      r.fail(where + "/matrix", "must be 16 finite numbers");
    }
    glm::mat4 m;
    for (int c = 0; c < 4; ++c) {
      for (int k = 0; k < 4; ++k) m[c][k] = to_float(n.matrix[static_cast<size_t>(4 * c + k)]);
    }
    return m;
  }
  glm::mat4 t(1.0f), rot(1.0f), s(1.0f);
  if (!n.translation.empty()) {
    if (n.translation.size() != 3 || !finite_all(n.translation)) {
      r.fail(where + "/translation", "must be 3 finite numbers");
    }
    t[3] = glm::vec4(to_float(n.translation[0]), to_float(n.translation[1]),
                     to_float(n.translation[2]), 1.0f);
  }
  if (!n.rotation.empty()) {
    if (n.rotation.size() != 4 || !finite_all(n.rotation)) {
      r.fail(where + "/rotation", "must be 4 finite numbers (a quaternion x, y, z, w)");
    }
    glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
    const double len = glm::length(q);
    if (!(len > 1e-12) || !std::isfinite(len)) r.fail(where + "/rotation", "is a zero quaternion");
    rot = glm::mat4(glm::mat4_cast(q / len));
  }
  if (!n.scale.empty()) {
    if (n.scale.size() != 3 || !finite_all(n.scale))
      r.fail(where + "/scale", "must be 3 finite numbers");
    s[0][0] = to_float(n.scale[0]);
    s[1][1] = to_float(n.scale[1]);
    s[2][2] = to_float(n.scale[2]);
  }
  return t * rot * s;
}

// A node placed in the world, as the traversal meets it.
struct NodeInstance {
  size_t node;
  glm::mat4 world;
};

// At most this many node placements: a file can list a child many times under many parents, and
// the placements (each a copy of its mesh) then grow exponentially with the depth.
constexpr size_t kMaxNodeInstances = size_t{1} << 20;

void collect_nodes(const GltfReader& r, int index, const glm::mat4& parent, const std::string& from,
                   std::vector<bool>& on_path, std::vector<NodeInstance>& out) {
  const tinygltf::Model& m = r.model;
  if (index < 0 || static_cast<size_t>(index) >= m.nodes.size()) {
    r.fail(from, "names node " + std::to_string(index) + ", but the file has " +
                     std::to_string(m.nodes.size()));
  }
  const size_t i = static_cast<size_t>(index);
  if (on_path[i])
    r.fail(from, "names node " + std::to_string(index) + ", its own ancestor (a cycle)");
  if (out.size() >= kMaxNodeInstances) {
    r.fail(from,
           "the node hierarchy places more than " + std::to_string(kMaxNodeInstances) + " nodes");
  }
  const glm::mat4 world = parent * local_matrix(r, i);
  out.push_back(NodeInstance{i, world});
  on_path[i] = true;
  const tinygltf::Node& n = m.nodes[i];
  for (size_t c = 0; c < n.children.size(); ++c) {
    collect_nodes(r, n.children[c], world, pointer("nodes", i) + "/children/" + std::to_string(c),
                  on_path, out);
  }
  on_path[i] = false;
}

// The scene to render: "scene" (the default), else scene 0.
size_t chosen_scene(const GltfReader& r) {
  const tinygltf::Model& m = r.model;
  if (m.scenes.empty()) {
    throw Error(r.name +
                ": the file has no scenes (\"scenes\" is missing or empty): nothing to render");
  }
  if (m.defaultScene >= 0) {
    if (static_cast<size_t>(m.defaultScene) >= m.scenes.size()) {
      r.fail("/scene", "names scene " + std::to_string(m.defaultScene) + ", but the file has " +
                           std::to_string(m.scenes.size()));
    }
    return static_cast<size_t>(m.defaultScene);
  }
  return 0;
}

// ---- Textures and materials ----

// The KHR_texture_transform of a texture reference (offset, rotation, scale, texCoord) and its
// texCoord, as TextureSampler::texcoord and ::transform. The extension's matrix T * R * S maps glTF
// uvs (v down from the image's top row, section 3.8.4.1) to the image position (s, t) directly;
// triangles hold OBJ's v = 1 - v_gltf, so the sampler's transform is T * R * S * F with
// F (u, v) = (u, 1 - v).
void read_texture_transform(const GltfReader& r, const tinygltf::TextureInfo& info,
                            const std::string& where, TextureSampler& sampler) {
  int tex_coord = info.texCoord;
  glm::dmat3 trs(1.0);
  auto it = info.extensions.find("KHR_texture_transform");
  if (it != info.extensions.end()) {
    const tinygltf::Value& e = it->second;
    const std::string w = where + "/extensions/KHR_texture_transform";
    auto vec2 = [&](const char* key, glm::dvec2 fallback) {
      if (!e.IsObject() || !e.Has(key)) return fallback;
      const tinygltf::Value& v = e.Get(key);
      if (!v.IsArray() || v.ArrayLen() != 2 || !v.Get(0).IsNumber() || !v.Get(1).IsNumber() ||
          !std::isfinite(v.Get(0).GetNumberAsDouble()) ||
          !std::isfinite(v.Get(1).GetNumberAsDouble())) {
        r.fail(w + "/" + key, "must be 2 finite numbers");
      }
      return glm::dvec2(v.Get(0).GetNumberAsDouble(), v.Get(1).GetNumberAsDouble());
    };
    const glm::dvec2 offset = vec2("offset", glm::dvec2(0.0));
    const glm::dvec2 scale = vec2("scale", glm::dvec2(1.0));
    const double rotation = ext_number(e, "rotation", 0.0, w, r.name);
    const double tc = ext_number(e, "texCoord", info.texCoord, w, r.name);
    if (!(tc >= 0.0 && tc < 16.0) || tc != std::floor(tc))
      r.fail(w + "/texCoord", "must be a set index, 0 to 15");
    tex_coord = static_cast<int>(tc);
    // Columns: glm is column-major. translation * rotation * scale, with the extension's rotation
    // matrix [cos sin; -sin cos].
    const double c = std::cos(rotation), s = std::sin(rotation);
    glm::dmat3 translation(1.0), rot(1.0), sc(1.0);
    translation[2] = glm::dvec3(offset, 1.0);
    rot[0] = glm::dvec3(c, -s, 0.0);
    rot[1] = glm::dvec3(s, c, 0.0);
    sc[0][0] = scale.x;
    sc[1][1] = scale.y;
    trs = translation * rot * sc;
  }
  glm::dmat3 flip(1.0);
  flip[1][1] = -1.0;
  flip[2][1] = 1.0;
  const glm::dmat3 m = trs * flip;
  for (int c = 0; c < 3; ++c) {
    sampler.transform[c] = glm::vec2(static_cast<float>(m[c][0]), static_cast<float>(m[c][1]));
  }
  sampler.texcoord = tex_coord;
}

// The glTF sampler of texture `texture` (section 5.26) as the sampler's wrap modes and filter.
// minFilter is not read: swell filters minified lookups as magnified ones (no mip maps).
void read_sampler(const GltfReader& r, int texture, TextureSampler& sampler) {
  const int index = r.model.textures[static_cast<size_t>(texture)].sampler;
  if (index < 0) return;  // repeat, and the implementation's filter: bilinear
  const std::string where = pointer("samplers", static_cast<size_t>(index));
  if (static_cast<size_t>(index) >= r.model.samplers.size()) {
    r.fail(pointer("textures", static_cast<size_t>(texture)) + "/sampler",
           "names sampler " + std::to_string(index) + ", but the file has " +
               std::to_string(r.model.samplers.size()));
  }
  const tinygltf::Sampler& s = r.model.samplers[static_cast<size_t>(index)];
  auto wrap = [&](int v, const char* key) {
    switch (v) {
      case TINYGLTF_TEXTURE_WRAP_REPEAT:
        return TextureSampler::Wrap::repeat;
      case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
        return TextureSampler::Wrap::clamp_to_edge;
      case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
        return TextureSampler::Wrap::mirrored_repeat;
      default:
        r.fail(where + "/" + key, "is " + std::to_string(v) +
                                      "; a wrap mode is 10497 (repeat), 33071 (clamp to edge) "
                                      "or 33648 (mirrored repeat)");
    }
  };
  sampler.wrap_s = wrap(s.wrapS, "wrapS");
  sampler.wrap_t = wrap(s.wrapT, "wrapT");
  if (s.magFilter != -1 && s.magFilter != TINYGLTF_TEXTURE_FILTER_NEAREST &&
      s.magFilter != TINYGLTF_TEXTURE_FILTER_LINEAR) {
    r.fail(where + "/magFilter",
           "is " + std::to_string(s.magFilter) + "; it is 9728 (nearest) or 9729 (linear)");
  }
  sampler.nearest = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
}

// The image of a texture reference, or -1 (with a warning) when the texture has none.
int texture_image(GltfReader& r, int texture, const std::string& where) {
  const tinygltf::Model& m = r.model;
  if (texture < 0 || static_cast<size_t>(texture) >= m.textures.size()) {
    r.fail(where + "/index", "names texture " + std::to_string(texture) + ", but the file has " +
                                 std::to_string(m.textures.size()));
  }
  const int source = m.textures[static_cast<size_t>(texture)].source;
  if (source < 0) {
    r.warnings.add(
        r.name + ": " + pointer("textures", static_cast<size_t>(texture)) +
        " has no source image (an extension's format?); the material uses its colour alone");
    return -1;
  }
  if (static_cast<size_t>(source) >= m.images.size()) {
    r.fail(pointer("textures", static_cast<size_t>(texture)) + "/source",
           "names image " + std::to_string(source) + ", but the file has " +
               std::to_string(m.images.size()));
  }
  return source;
}

// The image's bytes: from its uri (a file or a data URI, read by tinygltf and kept by the image
// callback) or its buffer view (checked here: tinygltf does not check its range).
std::pair<const unsigned char*, size_t> image_data(const GltfReader& r, int image) {
  const tinygltf::Image& img = r.model.images[static_cast<size_t>(image)];
  const std::string where = pointer("images", static_cast<size_t>(image));
  if (img.bufferView >= 0) {
    return buffer_view_bytes(r.model, img.bufferView, where + "/bufferView", r.name);
  }
  auto it = r.image_bytes.find(image);
  if (it == r.image_bytes.end() || it->second.empty()) {
    r.fail(where, "the image '" + img.uri + "' cannot be read (no such file, or empty)");
  }
  return {reinterpret_cast<const unsigned char*>(it->second.data()), it->second.size()};
}

// The scene texture of glTF image `image`, decoded the first time a material uses it. An image that
// cannot be decoded is an error naming it.
int scene_texture(GltfReader& r, int image, bool srgb) {
  auto found = r.textures.find({image, srgb});
  if (found != r.textures.end()) return found->second;
  const tinygltf::Image& img = r.model.images[static_cast<size_t>(image)];
  const std::string where = pointer("images", static_cast<size_t>(image));
  // A file's texture is named by its path, so that two references share it; an embedded one by the
  // glTF file and the pointer.
  std::filesystem::path path = r.name + "#" + where;
  if (img.bufferView < 0 && !img.uri.empty()) path = r.base_dir / img.uri;
  // The same image read as data is another texture (add_texture shares textures by their path).
  if (!srgb) path += "#linear";
  const auto [bytes, size] = image_data(r, image);
  TextureImage decoded;
  try {
    decoded =
        r.options.decode(img.bufferView < 0 && !img.uri.empty() ? (r.base_dir / img.uri).string()
                                                                : "the embedded image",
                         bytes, size, srgb);
  } catch (const Error& e) {
    r.fail(where + quoted_name(img.name), e.what());
  }
  const int index = add_texture(
      r.scene, path, r.name + ": " + where, r.warnings,
      [&decoded](const std::filesystem::path&) { return std::move(decoded); },
      "the texture is not used");
  r.textures[{image, srgb}] = index;
  return index;
}

// The slot of texture reference `info` (at JSON pointer `where`): its image, decoded as sRGB colour
// or as data, read with the texture's sampler, its texCoord and its KHR_texture_transform. Absent
// (with a warning) when the texture has no image or names a set past TEXCOORD_1.
TextureSlot texture_slot(GltfReader& r, const tinygltf::TextureInfo& info, const std::string& where,
                         bool srgb) {
  TextureSlot slot;
  const int image = texture_image(r, info.index, where);
  if (image < 0) return slot;
  read_sampler(r, info.index, slot.sampler);
  read_texture_transform(r, info, where, slot.sampler);
  if (slot.sampler.texcoord > 1) {
    r.warnings.add(r.name + ": " + where + " reads TEXCOORD_" +
                   std::to_string(slot.sampler.texcoord) +
                   "; swell reads TEXCOORD_0 and TEXCOORD_1 only: the texture is not used");
    return slot;
  }
  slot.image = scene_texture(r, image, srgb);
  return slot;
}

float clamp_factor(double v) {
  return static_cast<float>(std::clamp(v, 0.0, 1.0));
}

GltfMaterialRecord material_record(GltfReader& r, size_t index) {
  const tinygltf::Material& mat = r.model.materials[index];
  const std::string where = pointer("materials", index);
  GltfMaterialRecord rec;
  rec.where = r.name + ": " + where + quoted_name(mat.name);
  const auto& pbr = mat.pbrMetallicRoughness;
  if (pbr.baseColorFactor.size() != 4 || !finite_all(pbr.baseColorFactor)) {
    r.fail(where + "/pbrMetallicRoughness/baseColorFactor", "must be 4 finite numbers");
  }
  for (int c = 0; c < 4; ++c)
    rec.base_color[c] = clamp_factor(pbr.baseColorFactor[static_cast<size_t>(c)]);
  if (!std::isfinite(pbr.metallicFactor) || !std::isfinite(pbr.roughnessFactor)) {
    r.fail(where + "/pbrMetallicRoughness", "metallicFactor and roughnessFactor must be finite");
  }
  rec.metallic = clamp_factor(pbr.metallicFactor);
  rec.roughness = clamp_factor(pbr.roughnessFactor);
  if (!mat.emissiveFactor.empty()) {
    if (mat.emissiveFactor.size() != 3 || !finite_all(mat.emissiveFactor)) {
      r.fail(where + "/emissiveFactor", "must be 3 finite numbers");
    }
    for (int c = 0; c < 3; ++c)
      rec.emissive[c] = clamp_factor(mat.emissiveFactor[static_cast<size_t>(c)]);
  }
  auto ext = [&](const char* key) -> const tinygltf::Value* {
    auto it = mat.extensions.find(key);
    return it == mat.extensions.end() ? nullptr : &it->second;
  };
  const std::string ew = where + "/extensions/";
  if (auto e = ext("KHR_materials_emissive_strength")) {
    rec.emissive_strength =
        to_float(std::max(0.0, ext_number(*e, "emissiveStrength", 1.0,
                                          ew + "KHR_materials_emissive_strength", r.name)));
  }
  if (auto e = ext("KHR_materials_ior")) {
    rec.ior = to_float(ext_number(*e, "ior", 1.5, ew + "KHR_materials_ior", r.name));
    // The extension allows 0 (a metal-like f0 of 1) or at least 1.
    if (!(rec.ior >= 1.0f) && rec.ior != 0.0f) {
      r.fail(ew + "KHR_materials_ior/ior", "must be 0 or at least 1");
    }
  }
  if (auto e = ext("KHR_materials_transmission")) {
    rec.transmission = clamp_factor(
        ext_number(*e, "transmissionFactor", 0.0, ew + "KHR_materials_transmission", r.name));
  }
  if (auto e = ext("KHR_materials_volume")) {
    const std::string w = ew + "KHR_materials_volume";
    rec.thickness = to_float(std::max(0.0, ext_number(*e, "thicknessFactor", 0.0, w, r.name)));
    rec.attenuation_distance =
        to_float(std::max(0.0, ext_number(*e, "attenuationDistance", 0.0, w, r.name)));
    if (e->IsObject() && e->Has("attenuationColor")) {
      const tinygltf::Value& v = e->Get("attenuationColor");
      if (!v.IsArray() || v.ArrayLen() != 3) r.fail(w + "/attenuationColor", "must be 3 numbers");
      for (int c = 0; c < 3; ++c) {
        rec.attenuation_color[c] =
            clamp_factor(v.Get(c).IsNumber() ? v.Get(c).GetNumberAsDouble() : 1.0);
      }
    }
  }
  // Section 3.9.5: alphaMode is one of three, alphaCutoff (MASK only) at least 0.
  rec.alpha_mode = mat.alphaMode;
  if (rec.alpha_mode != "OPAQUE" && rec.alpha_mode != "MASK" && rec.alpha_mode != "BLEND") {
    r.fail(where + "/alphaMode",
           "unknown alpha mode \"" + rec.alpha_mode + "\" (OPAQUE, MASK or BLEND)");
  }
  if (!(mat.alphaCutoff >= 0.0) || !std::isfinite(mat.alphaCutoff)) {
    r.fail(where + "/alphaCutoff", "must be a finite number of at least 0");
  }
  rec.alpha_cutoff = to_float(mat.alphaCutoff);
  rec.double_sided = mat.doubleSided;
  rec.base_color_texture = pbr.baseColorTexture.index;
  rec.metallic_roughness_texture = pbr.metallicRoughnessTexture.index;
  rec.normal_texture = mat.normalTexture.index;
  rec.normal_scale = to_float(mat.normalTexture.scale);
  rec.emissive_texture = mat.emissiveTexture.index;
  rec.occlusion_texture = mat.occlusionTexture.index;
  return rec;
}

// A glTF material as swell's metallic-roughness material (docs/materials-and-textures.md, glTF 2.0
// Appendix B): base colour, metallic, roughness, KHR_materials_ior, KHR_materials_transmission,
// KHR_materials_volume (thickness > 0: a closed volume; its thicknessTexture is a rasteriser's
// stand-in for the distance a path tracer measures, and is not read) and emission as emissiveFactor
// x strength. What it cannot take yet warns once per file (docs/gltf.md, "Materials").
SceneMaterial metallic_roughness_of(GltfReader& r, const GltfMaterialRecord& rec,
                                    const std::string& name, const std::string& where) {
  SceneMaterial m;
  m.name = name;
  m.metallic_roughness = true;
  m.diffuse = glm::vec3(rec.base_color);
  m.metallic = rec.metallic;
  m.roughness = rec.roughness;
  m.ior = rec.ior;
  m.transmission = rec.transmission;
  m.thickness = rec.thickness;
  m.attenuation_color = rec.attenuation_color;
  m.attenuation_distance = rec.attenuation_distance;
  m.emission = rec.emissive * rec.emissive_strength;
  // Coverage (section 3.9.5): baseColorFactor's alpha times the base-colour texture's, which
  // scene_material adds as alpha_texture, times COLOR_0's (the triangles', in the kernels).
  m.alpha_mode = rec.alpha_mode == "MASK"    ? SceneMaterial::AlphaMode::mask
                 : rec.alpha_mode == "BLEND" ? SceneMaterial::AlphaMode::blend
                                             : SceneMaterial::AlphaMode::opaque;
  m.alpha_cutoff = rec.alpha_cutoff;
  m.alpha_factor = rec.base_color[3];
  // What the material has that swell does not render yet, and what it renders instead.
  std::vector<std::pair<std::string, std::string>> ignored;
  for (const auto& [what, instead] : ignored) {
    r.warn_once("ignored " + what, where + ": " + what + " not rendered yet: rendered " + instead +
                                       " (docs/gltf.md, \"Materials\")");
  }
  return m;
}

// The scene material of glTF material `index` (-1: the default material, base colour 1, metallic 1,
// roughness 1, section 3.9.6), with its base-colour texture unless the caller replaces it.
int scene_material(GltfReader& r, int index) {
  auto found = r.materials.find(index);
  if (found != r.materials.end()) return found->second;
  const tinygltf::Model& m = r.model;
  if (index >= 0 && static_cast<size_t>(index) >= m.materials.size()) {
    throw Error(r.name + ": a primitive names material " + std::to_string(index) +
                ", but the file has " + std::to_string(m.materials.size()));
  }
  GltfMaterialRecord rec;
  std::string name = "default";
  std::string where = "the default material";
  if (index >= 0) {
    rec = material_record(r, static_cast<size_t>(index));
    const tinygltf::Material& mat = m.materials[static_cast<size_t>(index)];
    name = mat.name.empty() ? "material " + std::to_string(index) : mat.name;
    where = pointer("materials", static_cast<size_t>(index)) + quoted_name(mat.name);
  } else {
    rec.where = r.name + ": the default material";
  }
  SceneMaterial sm = metallic_roughness_of(r, rec, name, where);
  // The base colour's texture multiplies its factor; the metallic-roughness texture's B scales
  // metallic and its G roughness, read as data (section 3.9.2).
  if (index >= 0 && !(r.options.replaced && r.options.replaced(name))) {
    const tinygltf::PbrMetallicRoughness& pbr =
        m.materials[static_cast<size_t>(index)].pbrMetallicRoughness;
    const std::string pw =
        pointer("materials", static_cast<size_t>(index)) + "/pbrMetallicRoughness";
    if (pbr.baseColorTexture.index >= 0) {
      sm.diffuse_texture = texture_slot(r, pbr.baseColorTexture, pw + "/baseColorTexture", true);
      // Its alpha is the coverage (section 3.9.5).
      if (sm.has_cutouts() && sm.diffuse_texture.present()) sm.alpha_texture = sm.diffuse_texture;
    }
    if (pbr.metallicRoughnessTexture.index >= 0) {
      sm.metallic_roughness_texture =
          texture_slot(r, pbr.metallicRoughnessTexture, pw + "/metallicRoughnessTexture", false);
    }
  }
  // The emissive texture (sRGB) multiplies emissiveFactor x strength (section 3.9.3), through its
  // own sampler and texture coordinates; without emission (emissiveFactor's default is 0) it
  // changes nothing and is not read.
  if (index >= 0 && rec.emissive_texture >= 0 && is_nonzero(sm.emission) &&
      !(r.options.replaced && r.options.replaced(name))) {
    sm.emission_texture =
        texture_slot(r, m.materials[static_cast<size_t>(index)].emissiveTexture,
                     pointer("materials", static_cast<size_t>(index)) + "/emissiveTexture", true);
  }
  // A tangent-space normal map of linear texels whose XY `scale` multiplies (section 3.9.3).
  if (rec.normal_texture >= 0 && !(r.options.replaced && r.options.replaced(name))) {
    const std::string tw = pointer("materials", static_cast<size_t>(index)) + "/normalTexture";
    const int image = texture_image(r, rec.normal_texture, tw);
    if (image >= 0) {
      sm.normal_texture.image = scene_texture(r, image, false);
      sm.normal_scale = rec.normal_scale;
    }
  }
  const int scene_index = static_cast<int>(r.scene.materials.size());
  r.scene.materials.push_back(sm);
  rec.scene_material = scene_index;
  r.contents.materials.push_back(rec);
  r.materials[index] = scene_index;
  return scene_index;
}

// ---- Geometry ----

// A primitive's attributes, read and checked.
struct PrimitiveData {
  AccessorValues positions, normals, uvs[2], tangents, colors;
  bool has_normals = false, has_tangents = false, has_colors = false;
  bool has_uvs[2] = {false, false};  // TEXCOORD_0, TEXCOORD_1
  std::vector<uint32_t> indices;     // the triangles' corners
};

void check_finite(const GltfReader& r, const AccessorValues& v, int accessor, const char* what) {
  for (size_t i = 0; i < v.values.size(); ++i) {
    if (!std::isfinite(v.values[i])) {
      r.fail(accessor_pointer(accessor), std::string(what) + " element " +
                                             std::to_string(i / static_cast<size_t>(v.components)) +
                                             " is " +
                                             (std::isnan(v.values[i]) ? "NaN" : "infinite"));
    }
    if (std::abs(v.values[i]) > kMaxCoordinate) {
      r.fail(accessor_pointer(accessor), std::string(what) + " element " +
                                             std::to_string(i / static_cast<size_t>(v.components)) +
                                             " is " + kBeyondCoordinateLimit);
    }
  }
}

// Reads attribute `key` of the primitive, when it has it, checking its count against POSITION's.
bool read_attribute(const GltfReader& r, const tinygltf::Primitive& p, const std::string& key,
                    const std::string& where, std::vector<int> types, size_t count,
                    AccessorValues& out) {
  auto it = p.attributes.find(key);
  if (it == p.attributes.end()) return false;
  out = read_accessor(r.model, it->second, AccessorUse{key + " of " + where, std::move(types)},
                      r.name);
  if (out.count != count) {
    r.fail(accessor_pointer(it->second), key + " of " + where + " has " +
                                             std::to_string(out.count) + " elements, POSITION " +
                                             std::to_string(count));
  }
  if (key != "POSITION") check_finite(r, out, it->second, key.c_str());
  return true;
}

// The corners of the primitive's triangles (section 3.7.2.1): a list, a strip or a fan, indexed or
// not; an index past the vertices is an error naming the accessor.
std::vector<uint32_t> triangle_corners(const GltfReader& r, const tinygltf::Primitive& p, int mode,
                                       size_t vertices, const std::string& where) {
  std::vector<uint32_t> seq;
  if (p.indices >= 0) {
    const AccessorValues idx =
        read_accessor(r.model, p.indices,
                      AccessorUse{"indices of " + where, {TINYGLTF_TYPE_SCALAR}, true}, r.name);
    seq.resize(idx.count);
    for (size_t i = 0; i < idx.count; ++i) {
      const double v = idx.values[i];
      if (!(v < static_cast<double>(vertices))) {
        r.fail(accessor_pointer(p.indices),
               "index " + std::to_string(static_cast<uint64_t>(v)) + " (element " +
                   std::to_string(i) + ", indices of " + where + ") is past the " +
                   std::to_string(vertices) + " vertices of its POSITION");
      }
      seq[i] = static_cast<uint32_t>(v);
    }
  } else {
    if (vertices > 0xFFFFFFFFu) r.fail(where, "has more vertices than swell indexes");
    seq.resize(vertices);
    for (size_t i = 0; i < vertices; ++i) seq[i] = static_cast<uint32_t>(i);
  }
  std::vector<uint32_t> out;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    out.assign(seq.begin(), seq.begin() + static_cast<std::ptrdiff_t>(seq.size() / 3 * 3));
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 0; i + 2 < seq.size(); ++i) {
      // Every other triangle reversed, so that all wind alike.
      const size_t a = i, b = i + 1 + i % 2, c = i + 2 - i % 2;
      out.insert(out.end(), {seq[a], seq[b], seq[c]});
    }
  } else {  // fan
    for (size_t i = 1; i + 1 < seq.size(); ++i) out.insert(out.end(), {seq[i], seq[i + 1], seq[0]});
  }
  return out;
}

glm::vec3 vec3_at(const AccessorValues& v, size_t e) {
  return glm::vec3(v.at(e, 0), v.at(e, 1), v.at(e, 2));
}

// One primitive of a mesh placed at `world`, appended as triangles.
void add_primitive(GltfReader& r, size_t mesh, size_t prim, const glm::mat4& world) {
  const tinygltf::Primitive& p = r.model.meshes[mesh].primitives[prim];
  const std::string where = pointer("meshes", mesh) + "/primitives/" + std::to_string(prim);
  const std::string mesh_name = pointer("meshes", mesh) + quoted_name(r.model.meshes[mesh].name);
  const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
      mode != TINYGLTF_MODE_TRIANGLE_FAN) {
    static const char* const kModes[] = {"points", "lines", "line loop", "line strip"};
    const std::string mode_name =
        mode >= 0 && mode < 4 ? kModes[mode] : "mode " + std::to_string(mode);
    r.warn_once("mode " + where, where + " of mesh " + mesh_name + " draws " + mode_name +
                                     ", not triangles: skipped");
    return;
  }
  if (!p.targets.empty()) {
    r.warn_once("morph", "morph targets are ignored: meshes are read in their base shape");
  }
  PrimitiveData d;
  auto pos = p.attributes.find("POSITION");
  if (pos == p.attributes.end()) r.fail(where, "has no POSITION attribute");
  d.positions = read_accessor(r.model, pos->second,
                              AccessorUse{"POSITION of " + where, {TINYGLTF_TYPE_VEC3}}, r.name);
  check_finite(r, d.positions, pos->second, "POSITION");
  const size_t n = d.positions.count;
  d.has_normals = read_attribute(r, p, "NORMAL", where, {TINYGLTF_TYPE_VEC3}, n, d.normals);
  d.has_tangents = read_attribute(r, p, "TANGENT", where, {TINYGLTF_TYPE_VEC4}, n, d.tangents);
  d.has_colors =
      read_attribute(r, p, "COLOR_0", where, {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4}, n, d.colors);
  const int material = scene_material(r, p.material);
  // TEXCOORD_0 and TEXCOORD_1, which the material's textures choose between (their samplers hold
  // each texture reference's texCoord and KHR_texture_transform).
  for (int set = 0; set < 2; ++set) {
    d.has_uvs[set] = read_attribute(r, p, "TEXCOORD_" + std::to_string(set), where,
                                    {TINYGLTF_TYPE_VEC2}, n, d.uvs[set]);
  }
  // A texture naming a set the primitive lacks reads the other one (the file is invalid: a
  // texCoord names an attribute of the primitive, section 3.9.2).
  const SceneMaterial& sm = r.scene.materials[static_cast<size_t>(material)];
  for (const TextureSlot* slot : {&sm.diffuse_texture, &sm.metallic_roughness_texture}) {
    const int set = slot->sampler.texcoord;
    if (!slot->present() || d.has_uvs[set] || !d.has_uvs[1 - set]) continue;
    r.warn_once("missing set " + where, where + " has no TEXCOORD_" + std::to_string(set) +
                                            " for its material's textures: they read TEXCOORD_" +
                                            std::to_string(1 - set));
    d.uvs[set] = d.uvs[1 - set];
    d.has_uvs[set] = true;
  }
  d.indices = triangle_corners(r, p, mode, n, where);

  const glm::mat3 normal_matrix = glm::transpose(glm::inverse(glm::mat3(world)));
  const bool mirrored = glm::determinant(glm::mat3(world)) < 0.0f;
  for (size_t t = 0; t + 2 < d.indices.size(); t += 3) {
    Triangle tri;
    tri.material = material;
    tri.has_normals = d.has_normals;
    tri.has_uvs = d.has_uvs[0] || d.has_uvs[1];
    tri.has_tangents = d.has_tangents;
    tri.has_colors = d.has_colors;
    for (size_t k = 0; k < 3; ++k) {
      const size_t e = d.indices[t + k];
      tri.v[k] = glm::vec3(world * glm::vec4(vec3_at(d.positions, e), 1.0f));
      if (!within_coordinate_limit(tri.v[k])) {
        r.fail(accessor_pointer(pos->second),
               "POSITION element " + std::to_string(e) +
                   " lies beyond +-1e12 after its node's "
                   "transform, where single-precision ray tests overflow");
      }
      if (d.has_normals) {
        const glm::vec3 nn = normal_matrix * vec3_at(d.normals, e);
        const float len = glm::length(nn);
        if (len > 0.0f && std::isfinite(len)) {
          tri.n[k] = nn / len;
        } else {
          tri.has_normals = false;
        }
      }
      for (int set = 0; set < 2; ++set) {
        if (!d.has_uvs[set]) continue;
        // glTF's v runs down from the image's top row (section 3.8.4.1); swell's up from the
        // bottom row, as OBJ's (the samplers' transforms flip it back).
        glm::vec2& uv = set == 0 ? tri.uv[k] : tri.uv1[k];
        uv = glm::vec2(to_float(d.uvs[set].at(e, 0)), to_float(1.0 - d.uvs[set].at(e, 1)));
        if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) tri.has_uvs = false;
      }
      if (d.has_tangents) {
        const glm::vec3 tv = glm::mat3(world) * vec3_at(d.tangents, e);
        const float len = glm::length(tv);
        const float w = d.tangents.at(e, 3) < 0.0 ? -1.0f : 1.0f;
        tri.tangent[k] =
            len > 0.0f && std::isfinite(len) ? glm::vec4(tv / len, w) : glm::vec4(0.0f);
      }
      if (d.has_colors) {
        // A multiplier of the base colour and its alpha (section 3.9.2), so in [0, 1] as they are
        // (float colours outside are clamped, as the factors are; normalised integers are inside).
        for (int c = 0; c < 4; ++c) {
          const double v = c < d.colors.components ? d.colors.at(e, c) : 1.0;
          tri.color[k][c] = clamp_factor(v);
          if (tri.color[k][c] != static_cast<float>(v)) {
            r.warn_once("color range " + where,
                        where +
                            ": COLOR_0 outside [0, 1] is clamped (it multiplies the base "
                            "colour and its alpha)");
          }
        }
      }
    }
    if (!tri.has_normals) {
      for (glm::vec3& nn : tri.n) nn = glm::vec3(0.0f);
    }
    if (mirrored) {
      std::swap(tri.v[1], tri.v[2]);
      std::swap(tri.n[1], tri.n[2]);
      std::swap(tri.uv[1], tri.uv[2]);
      std::swap(tri.uv1[1], tri.uv1[2]);
      std::swap(tri.tangent[1], tri.tangent[2]);
      std::swap(tri.color[1], tri.color[2]);
    }
    const float area = tri.area();
    if (!(area > 0.0f) || !std::isfinite(area)) {
      ++r.degenerate;
      continue;
    }
    r.scene.triangles.push_back(tri);
    ++r.triangles_added;
  }
}

// ---- Cameras and lights ----

void check_cameras(const GltfReader& r) {
  for (size_t i = 0; i < r.model.cameras.size(); ++i) {
    const tinygltf::Camera& c = r.model.cameras[i];
    if (c.type != "perspective") continue;
    const double y = c.perspective.yfov;
    if (!(y > 0.0 && y < kPi)) {
      char text[64];
      std::snprintf(text, sizeof text, "%g", y);
      r.fail(pointer("cameras", i) + "/perspective/yfov",
             std::string("is ") + text + "; the vertical field of view must be in (0, pi) radians");
    }
  }
}

void add_camera(GltfReader& r, const NodeInstance& at, int index,
                const std::filesystem::path& source) {
  const tinygltf::Model& m = r.model;
  if (index < 0 || static_cast<size_t>(index) >= m.cameras.size()) {
    r.fail(pointer("nodes", at.node) + "/camera", "names camera " + std::to_string(index) +
                                                      ", but the file has " +
                                                      std::to_string(m.cameras.size()));
  }
  const tinygltf::Camera& c = m.cameras[static_cast<size_t>(index)];
  SceneCamera sc;
  sc.source = source;
  sc.index = index;
  sc.where = r.name + ": " + pointer("cameras", static_cast<size_t>(index)) + quoted_name(c.name);
  sc.perspective = c.type == "perspective";
  if (!sc.perspective && c.type != "orthographic") {
    r.fail(pointer("cameras", static_cast<size_t>(index)) + "/type",
           "is '" + c.type + "'; a camera is perspective or orthographic");
  }
  // glTF cameras look down their node's -z with +y up (section 3.10.1).
  const glm::mat3 basis(at.world);
  sc.camera.position = glm::vec3(at.world * glm::vec4(0, 0, 0, 1));
  sc.camera.look_at = sc.camera.position + glm::normalize(basis * glm::vec3(0, 0, -1));
  sc.camera.up = glm::normalize(basis * glm::vec3(0, 1, 0));
  if (sc.perspective) sc.camera.fov_degrees = static_cast<float>(c.perspective.yfov * 180.0 / kPi);
  r.scene.cameras.push_back(sc);
}

// A KHR_lights_punctual light placed by a node, into Scene::punctual_lights in watts
// (gltf_punctual_light: I cd is I / 683 W/sr, I lux I / 683 W/m^2, as Blender's importer reads it).
void add_light(GltfReader& r, const NodeInstance& at, const tinygltf::Value& ref) {
  const std::string from = pointer("nodes", at.node) + "/extensions/KHR_lights_punctual";
  if (!ref.IsObject() || !ref.Has("light") || !ref.Get("light").IsInt()) {
    r.fail(from, "must give \"light\", the index of a light");
  }
  const int index = ref.Get("light").GetNumberAsInt();
  const tinygltf::Model& m = r.model;
  if (index < 0 || static_cast<size_t>(index) >= m.lights.size()) {
    r.fail(from + "/light", "names light " + std::to_string(index) + ", but the file has " +
                                std::to_string(m.lights.size()));
  }
  const tinygltf::Light& l = m.lights[static_cast<size_t>(index)];
  const std::string where = "/extensions/KHR_lights_punctual/lights/" + std::to_string(index);
  if (l.type != "point" && l.type != "spot" && l.type != "directional") {
    r.fail(where + "/type", "is '" + l.type + "'; a light is point, spot or directional");
  }
  glm::vec3 color(1.0f);
  if (!l.color.empty()) {
    if (l.color.size() != 3 || !finite_all(l.color) ||
        std::any_of(l.color.begin(), l.color.end(), [](double c) { return c < 0.0; })) {
      r.fail(where + "/color", "must be 3 finite, non-negative numbers");
    }
    color = glm::vec3(to_float(l.color[0]), to_float(l.color[1]), to_float(l.color[2]));
  }
  if (!std::isfinite(l.intensity) || l.intensity < 0.0) {
    char text[64];
    std::snprintf(text, sizeof text, "%g", l.intensity);
    r.fail(where + "/intensity",
           std::string("is ") + text + "; it must be finite and non-negative");
  }
  if (l.range > 0.0) {
    r.warn_once("range", where +
                             ": range is ignored: lights fall off with the inverse square law to "
                             "any distance (docs/gltf.md)");
  }
  const glm::vec3 position(at.world * glm::vec4(0, 0, 0, 1));
  const glm::vec3 direction = glm::mat3(at.world) * glm::vec3(0, 0, -1);  // lights shine along -z
  const PunctualLight light = gltf_punctual_light(
      l.type, r.name + ": " + where + quoted_name(l.name), color, to_float(l.intensity), position,
      direction, to_float(l.spot.innerConeAngle), to_float(l.spot.outerConeAngle));
  if (const std::optional<PunctualLightProblem> p = punctual_light_problem(light)) {
    // Position and direction come from the node; the rest from the light.
    const bool of_node = p->field == "position" || p->field == "direction";
    const std::string field = p->field == "inner_angle"   ? "/spot/innerConeAngle"
                              : p->field == "outer_angle" ? "/spot/outerConeAngle"
                                                          : "/" + p->field;
    r.fail(of_node ? pointer("nodes", at.node) + " (" + p->field + " of " + where + ")"
                   : where + field,
           p->message);
  }
  r.scene.punctual_lights.push_back(light);
}

void warn_unsupported_features(GltfReader& r) {
  const tinygltf::Model& m = r.model;
  if (!m.skins.empty())
    r.warn_once("skins", "skins are ignored: meshes are read in their bind pose");
  if (!m.animations.empty())
    r.warn_once("anim", "animations are ignored: the scene is read at rest");
}

// Every placed node's meshes, cameras and lights.
void add_nodes(GltfReader& r, const glm::mat4& transform, const std::filesystem::path& source) {
  const tinygltf::Model& m = r.model;
  const size_t s = chosen_scene(r);
  std::vector<bool> on_path(m.nodes.size(), false);
  std::vector<NodeInstance> nodes;
  const std::vector<int>& roots = m.scenes[s].nodes;
  for (size_t i = 0; i < roots.size(); ++i) {
    collect_nodes(r, roots[i], transform, pointer("scenes", s) + "/nodes/" + std::to_string(i),
                  on_path, nodes);
  }
  std::map<size_t, size_t> placements;  // mesh -> times placed
  for (const NodeInstance& at : nodes) {
    const tinygltf::Node& n = m.nodes[at.node];
    if (n.mesh >= 0) {
      if (static_cast<size_t>(n.mesh) >= m.meshes.size()) {
        r.fail(pointer("nodes", at.node) + "/mesh", "names mesh " + std::to_string(n.mesh) +
                                                        ", but the file has " +
                                                        std::to_string(m.meshes.size()));
      }
      const size_t mesh = static_cast<size_t>(n.mesh);
      ++placements[mesh];
      for (size_t p = 0; p < m.meshes[mesh].primitives.size(); ++p)
        add_primitive(r, mesh, p, at.world);
    }
    if (n.camera >= 0) add_camera(r, at, n.camera, source);
    auto light = n.extensions.find("KHR_lights_punctual");
    if (light != n.extensions.end()) add_light(r, at, light->second);
  }
  size_t shared = 0;
  for (const auto& [mesh, count] : placements) {
    r.contents.mesh_instances += count;
    if (count > 1) {
      ++shared;
      r.contents.flattened_copies += count - 1;
    }
  }
  if (shared > 0) {
    r.scene.notes.push_back(r.name + ": " + std::to_string(shared) +
                            " mesh(es) placed by several nodes, flattened into " +
                            std::to_string(r.contents.flattened_copies) +
                            " extra copies (instancing comes later)");
  }
}

// ---- tinygltf's callbacks ----

struct CallbackData {
  std::map<int, std::string> image_bytes;
  bool read_files = true;
};

// tinygltf's image callback: keeps the bytes of images given by a uri (a file that tinygltf has
// read, or a data URI it has decoded), to be decoded by OpenImageIO when a material uses them. Its
// own decoder (stb_image, which the Debian library is built with) is never called. An image in a
// buffer view is read later, with its range checked: tinygltf 2.7 passes a pointer into the buffer
// without checking the view's range, so these bytes are not touched here.
bool keep_image_bytes(tinygltf::Image* image, const int index, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void* user) {
  if (image->bufferView >= 0) return true;
  auto* data = static_cast<CallbackData*>(user);
  if (bytes && size > 0)
    data->image_bytes[index].assign(reinterpret_cast<const char*>(bytes),
                                    static_cast<size_t>(size));
  return true;
}

bool file_exists(const std::string& path, void* user) {
  if (!static_cast<CallbackData*>(user)->read_files) return false;
  std::error_code ec;
  // A regular file only: a FIFO would block the read.
  return std::filesystem::is_regular_file(path, ec);
}

std::string expand_path(const std::string& path, void*) {
  return path;
}

bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                     void* user) {
  if (!static_cast<CallbackData*>(user)->read_files) {
    if (err) *err += path + ": not read\n";
    return false;
  }
  try {
    const std::string bytes = read_file(path, "a file the glTF file refers to");
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const Error& e) {
    if (err) *err += std::string(e.what()) + "\n";
    return false;
  }
}

bool write_whole_file(std::string*, const std::string&, const std::vector<unsigned char>&, void*) {
  return false;
}

// tinygltf's messages, one per line, without its trailing blanks.
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.pop_back();
    if (!line.empty()) out.push_back(line);
  }
  return out;
}

// tinygltf names a buffer file it cannot read by its uri alone ("File not found : a.bin"): the
// pointer of the buffer with that uri, " (/buffers/1)", or "".
std::string buffer_named_by(const std::string& bytes, bool glb, const std::string& err) {
  std::string text = bytes;
  if (glb) {  // validate_glb has checked the JSON chunk's header
    uint32_t length = 0;
    std::memcpy(&length, bytes.data() + 12, 4);
    text = bytes.substr(20, length);
  }
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (!doc.is_object() || !doc.contains("buffers") || !doc["buffers"].is_array()) return "";
  for (size_t i = 0; i < doc["buffers"].size(); ++i) {
    const nlohmann::json& b = doc["buffers"][i];
    if (!b.is_object() || !b.contains("uri") || !b["uri"].is_string()) continue;
    const std::string uri = b["uri"];
    if (!uri.empty() && uri.rfind("data:", 0) != 0 && err.find(uri) != std::string::npos) {
      return " (" + pointer("buffers", i) + ")";
    }
  }
  return "";
}

}  // namespace

bool is_gltf_path(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".gltf" || ext == ".glb";
}

GltfContents load_gltf(const std::filesystem::path& path, const glm::mat4& transform, Scene& scene,
                       Warnings& warnings, const GltfOptions& options) {
  const std::string bytes = read_file(path, "a glTF file");
  scene.source_files.push_back(path);
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return load_gltf_bytes(bytes, path.string(), path.parent_path(), ext == ".glb", transform, scene,
                         warnings, options);
}

GltfContents load_gltf_bytes(const std::string& bytes, const std::string& name,
                             const std::filesystem::path& base_dir, bool binary,
                             const glm::mat4& transform, Scene& scene, Warnings& warnings,
                             const GltfOptions& options_in) {
  GltfOptions options = options_in;
  if (!options.decode) {
    options.decode = [](const std::string& n, const unsigned char* b, size_t s, bool srgb) {
      return texture_image_from(decode_texels(n, b, s, srgb), n, srgb);
    };
  }
  const bool glb = binary || has_glb_magic(bytes);
  if (glb) validate_glb(bytes, name);
  if (bytes.size() > 0xFFFFFFFFu) throw Error(name + ": larger than the 4 GiB tinygltf reads");
  CallbackData data;
  data.read_files = options.read_files;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_image_bytes, &data);
  loader.SetFsCallbacks(
      tinygltf::FsCallbacks{file_exists, expand_path, read_whole_file, write_whole_file, &data});
  tinygltf::Model model;
  std::string err, warn;
  const std::string dir = base_dir.empty() ? std::string(".") : base_dir.string();
  const bool ok =
      glb ? loader.LoadBinaryFromMemory(&model, &err, &warn,
                                        reinterpret_cast<const unsigned char*>(bytes.data()),
                                        static_cast<unsigned int>(bytes.size()), dir)
          : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(),
                                       static_cast<unsigned int>(bytes.size()), dir);
  if (!ok) {
    std::string message = name + ": cannot read glTF";
    for (const std::string& line : lines_of(err)) message += ": " + line;
    throw Error(message + buffer_named_by(bytes, glb, err));
  }
  GltfReader r{name, base_dir, model, options, data.image_bytes, scene, warnings, {}, {}, {}, {}};
  for (const std::string& line : lines_of(warn)) {
    // An image file that cannot be read is an error when a material uses it (image_data).
    if (line.rfind("Failed to load external 'uri' for image", 0) == 0) continue;
    if (line.find("File not found") != std::string::npos) continue;
    r.warn_once("tinygltf " + line, line);
  }
  check_extensions(r);
  check_cameras(r);
  warn_unsupported_features(r);
  add_nodes(r, transform, name);
  if (r.degenerate > 0) {
    warnings.add(name + ": skipped " + std::to_string(r.degenerate) +
                 " degenerate triangle(s) with zero area");
  }
  if (r.triangles_added == 0) throw Error(name + ": contains no triangles to render");
  return std::move(r.contents);
}

}  // namespace swell
