// The scene on the host: triangles with materials, in world space, plus an optional camera.
#pragma once

#include <cstdint>
#include <filesystem>
#include <glm/glm.hpp>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace swell {

// The largest vertex coordinate a scene may have. The watertight triangle test multiplies three
// coordinate differences (its scaled distance), and traversal multiplies a coordinate by the
// inverse of a direction component clamped at 1e-20: beyond about 7e12 the first overflows single
// precision, beyond about 3e18 the second, and then a box the ray misses can test as entered (an
// endless traversal, found by the OBJ fuzzer). Loading refuses such coordinates, before and after
// a scene file's transform.
constexpr float kMaxCoordinate = 1e12f;
// Why a coordinate beyond it is refused, for the error messages.
constexpr const char* kBeyondCoordinateLimit =
    "beyond +-1e12, where single-precision ray tests overflow";

// Whether every coordinate of p is within +-kMaxCoordinate (false for NaN).
inline bool within_coordinate_limit(const glm::vec3& p) {
  return glm::all(glm::lessThanEqual(glm::abs(p), glm::vec3(kMaxCoordinate)));
}

// How a material reads a texture image: glTF 2.0's sampler (section 5.26) and its texture
// reference's texCoord and KHR_texture_transform. OBJ/MTL and scene-file textures take the
// defaults: repeat, bilinear, the plain mapping of OBJ's vt. The device's TextureDesc
// (kernels/shared/device_types.h) holds the same.
struct TextureSampler {
  enum class Wrap { repeat, clamp_to_edge, mirrored_repeat };
  Wrap wrap_s = Wrap::repeat;
  Wrap wrap_t = Wrap::repeat;
  bool nearest = false;  // magnification filter NEAREST; else bilinear
  int texcoord = 0;      // which texture-coordinate set of the triangle it reads
  // The image position (s, t) that texture coordinates (u, v) read: (s, t) = transform * (u, v, 1),
  // s from the image's left edge and t from its top edge, in [0, 1] across the image. Triangle
  // coordinates are OBJ's (v = 0 the bottom row), so the plain mapping is s = u, t = 1 - v
  // (GLM's matrices are column-major: the columns are the images of u, of v and of 1).
  glm::mat3x2 transform{1.0f, 0.0f, 0.0f, -1.0f, 0.0f, 1.0f};
  bool operator==(const TextureSampler&) const = default;
};

// A material's texture: an image of Scene::textures (-1: none) and how it is read.
struct TextureSlot {
  int image = -1;
  TextureSampler sampler;
  bool present() const { return image >= 0; }
  bool operator==(const TextureSlot&) const = default;
};

// A material is a sum of lobes (docs/materials-and-textures.md); a lobe whose colour is zero is
// absent.
// Emission > 0 makes every triangle using it an area light.
//   diffuse  Lambertian, BRDF diffuse / pi
//   glossy   GGX microfacet reflection, alpha = roughness^2, separable Smith G, no Fresnel: the
//            colour scales the lobe (Blender Cycles 3.4's Glossy BSDF, distribution GGX)
//   mirror   perfect specular reflection scaled by the colour
//   glass    dielectric with index of refraction `ior` and exact Fresnel; the colour scales both
//            reflection and transmission (Cycles' Glass BSDF); glass_roughness > 0 makes it a rough
//            GGX dielectric (Walter, Marschner, Li, Torrance, EGSR 2007)
struct SceneMaterial {
  std::string name;
  glm::vec3 diffuse{0.5f};   // Kd
  glm::vec3 emission{0.0f};  // Ke, as emitted radiance
  glm::vec3 glossy{0.0f};    // Ks (illum other than 3..9)
  float roughness = 0.5f;    // of the glossy lobe, in [0, 1]
  glm::vec3 mirror{0.0f};    // Ks with illum 3 or 5
  glm::vec3 glass{0.0f};     // Tf with illum 4, 6, 7 or 9
  float ior = 1.5f;          // Ni
  float glass_roughness = 0.0f;
  // The texture that multiplies `diffuse` (MTL map_Kd, JSON "diffuse_texture", glTF
  // baseColorTexture).
  TextureSlot diffuse_texture;
  // The glTF 2.0 metallic-roughness BSDF instead of the lobes (docs/materials-and-textures.md):
  // `diffuse` is its base colour (times diffuse_texture), `roughness`, `ior` and `emission` are its
  // own, and glossy, mirror, glass and glass_roughness are unused.
  bool metallic_roughness = false;
  float metallic = 1.0f;      // metallicFactor, in [0, 1]
  float transmission = 0.0f;  // KHR_materials_transmission's factor, in [0, 1]
  // KHR_materials_volume: with thickness > 0 and transmission > 0 the mesh is a closed volume
  // (the transmission refracts with `ior`); otherwise thin-walled. Paths inside are attenuated by
  // Beer-Lambert, sigma = -ln(attenuation_color) / attenuation_distance (0: infinitely far, none).
  float thickness = 0.0f;
  glm::vec3 attenuation_color{1.0f};
  float attenuation_distance = 0.0f;
  // A texture of linear texels whose B multiplies `metallic` and whose G multiplies `roughness`
  // (glTF's metallicRoughnessTexture).
  TextureSlot metallic_roughness_texture;
  // Coverage (docs/materials-and-textures.md, "Alpha"): glTF alphaMode, MTL map_d / d. alpha =
  // alpha_factor x alpha_texture's alpha channel (TextureImage::alpha). opaque ignores it; mask
  // keeps the surface where alpha >= alpha_cutoff; blend lets a ray through with probability
  // 1 - alpha.
  enum class AlphaMode { opaque, mask, blend };
  AlphaMode alpha_mode = AlphaMode::opaque;
  float alpha_cutoff = 0.5f;  // glTF's default
  float alpha_factor = 1.0f;  // in [0, 1]
  TextureSlot alpha_texture;
  bool has_cutouts() const { return alpha_mode != AlphaMode::opaque; }
  // The texture that multiplies `emission` (glTF emissiveTexture, sRGB; MTL map_Ke). Light
  // selection weighs such an emitter by the mean of the texture (device_scene.cpp).
  TextureSlot emission_texture;
  // The texture that multiplies `glossy` (MTL map_Ks), sRGB like map_Kd.
  TextureSlot glossy_texture;
  // MTL map_Pr and map_Pm of a metallic-roughness material: linear texels whose R multiplies
  // `roughness` and `metallic`.
  TextureSlot roughness_texture;
  TextureSlot metallic_texture;
  // Shading normals from a texture of linear texels (docs/materials-and-textures.md, "Normal and
  // bump maps"): a tangent-space normal map (glTF normalTexture, MTL norm) whose XY normal_scale
  // multiplies, else a height map (MTL map_bump/bump) whose heights bump_scale (-bm) multiplies.
  TextureSlot normal_texture;
  float normal_scale = 1.0f;
  TextureSlot bump_texture;
  float bump_scale = 1.0f;
  bool is_emissive() const { return emission.x > 0.0f || emission.y > 0.0f || emission.z > 0.0f; }
};

inline bool is_nonzero(const glm::vec3& c) {
  return c.x > 0.0f || c.y > 0.0f || c.z > 0.0f;
}

struct Triangle {
  glm::vec3 v[3];
  int material = 0;
  // Shading normals at the vertices (OBJ vn, transformed and normalised), when the file has them.
  bool has_normals = false;
  glm::vec3 n[3]{};
  // Texture coordinates at the vertices (OBJ vt: v = 0 is the bottom row of the image), when the
  // file has them: set 0, and set 1 (glTF TEXCOORD_1; zero when the file has none), which a
  // texture reads by its TextureSampler::texcoord.
  bool has_uvs = false;
  glm::vec2 uv[3]{};
  glm::vec2 uv1[3]{};
  // glTF TANGENT at the vertices (xyz transformed like positions and normalised, w the sign of the
  // bitangent, cross(n, t.xyz) * w), when the file has them, for the normal maps (tangents,
  // host/render/tangents.h).
  bool has_tangents = false;
  glm::vec4 tangent[3]{};
  // glTF COLOR_0 at the vertices (linear RGBA in [0, 1]), when the file has them: the RGB
  // multiplies the base colour and the A the coverage (docs/materials-and-textures.md).
  bool has_colors = false;
  glm::vec4 color[3]{};
  // Whether the colours change anything: COLOR_0 of all (1, 1, 1, 1) renders as none.
  bool colored() const {
    return has_colors && (color[0] != glm::vec4(1.0f) || color[1] != glm::vec4(1.0f) ||
                          color[2] != glm::vec4(1.0f));
  }
  float area() const { return 0.5f * glm::length(glm::cross(v[1] - v[0], v[2] - v[0])); }
};

// Pinhole camera with a vertical field of view.
struct Camera {
  glm::vec3 position{0.0f, 0.0f, 1.0f};
  glm::vec3 look_at{0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fov_degrees = 40.0f;
};

// A camera a scene file's model holds (a glTF camera with its node's transform), for the render
// to choose (--camera). `index` is its place in the file's "cameras", `where` names it in messages
// ("model.gltf: /cameras/1 'Front'"). An orthographic camera is listed so that choosing it can be
// refused by name.
struct SceneCamera {
  std::filesystem::path source;
  int index = 0;
  std::string where;
  bool perspective = true;
  Camera camera;
};

// What is wrong with a camera, whoever gave it: the part and why, e.g. {position, "is beyond
// +-1e12, ..."}. Each origin names the part its own way (a scene file's "camera.pos", the
// command line's --camera-pos).
struct CameraProblem {
  enum class Part { position, look_at, up, fov } part;
  std::string message;
  // The view direction is zero or along up: the problem is of position, look_at and up together.
  bool direction = false;
};

// The one check of a camera, for the scene file and the command line alike: every number finite,
// the position and the point looked at within kMaxCoordinate, the field of view in (0, 180)
// degrees, and a view direction that is neither zero nor along up, so that the frame the kernels
// get (make_frame_constants) is finite. nullopt when it is fine.
std::optional<CameraProblem> camera_problem(const Camera& c);

struct Bounds {
  glm::vec3 lo{std::numeric_limits<float>::infinity()};
  glm::vec3 hi{-std::numeric_limits<float>::infinity()};
  void grow(const glm::vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void grow(const Bounds& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
  bool empty() const { return lo.x > hi.x; }
  glm::vec3 center() const { return 0.5f * (lo + hi); }
  glm::vec3 extent() const { return hi - lo; }
  // Surface area; 0 for an empty box.
  float area() const {
    if (empty()) return 0.0f;
    glm::vec3 e = extent();
    return 2.0f * (e.x * e.y + e.y * e.z + e.z * e.x);
  }
};

// An 8-bit image's texel words (TextureImage::rgba8), read-only: a run of `size` words from
// `offset` in a block of memory that several images may share. Loading gives each image a block
// of its own; pack_texels8 (texture.h) then moves every image of a scene into one page-aligned
// block in scene order, which a CPU device reads in place instead of holding a copy
// (device_scene.cpp, upload_texels8).
class TexelWords {
 public:
  TexelWords() = default;
  explicit TexelWords(std::vector<uint32_t> words);  // in a block of their own
  TexelWords(std::shared_ptr<const uint32_t> block, size_t offset, size_t size)
      : block_(std::move(block)), offset_(offset), size_(size) {}

  const uint32_t* data() const { return block_ ? block_.get() + offset_ : nullptr; }
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  uint32_t operator[](size_t i) const { return data()[i]; }
  const uint32_t* begin() const { return data(); }
  const uint32_t* end() const { return data() + size_; }
  // The block's first word, which keeps the block alive, and where these words begin in it.
  const std::shared_ptr<const uint32_t>& block() const { return block_; }
  size_t offset() const { return offset_; }
  bool operator==(const TexelWords& other) const;  // the same words

 private:
  std::shared_ptr<const uint32_t> block_;
  size_t offset_ = 0;
  size_t size_ = 0;
};

// A texture's image, row 0 the top row of the file, in one of two forms
// (docs/materials-and-textures.md, "Texture memory"):
//   float  `rgb`, linear RGB, 3 floats per texel, and `alpha`: files of more than 8 bits per
//          channel (16-bit PNG, EXR, HDR) and images made in code;
//   8-bit  `rgba8`, the file's codes, one word per texel (R | G << 8 | B << 16 | A << 24), or
//          for a grey file one code per texel, four to a word (`layout`), which stay 8 bits on
//          the device and decode through texel_decode_table() (image_io.h): RGB by `encoding`,
//          A always linear. Every 8-bit file is kept so (issue 36: 4 bytes a texel where float4
//          took 16, 1 for grey).
struct TextureImage {
  std::filesystem::path path;  // for messages
  int width = 0;
  int height = 0;
  std::vector<float> rgb;  // float: width * height * 3
  // float: linear coverage, width * height, from the file's alpha channel; empty where the file
  // has none or it is all 1 (the texel's .w is then 1). has_alpha_channel: the file has one.
  std::vector<float> alpha;
  bool has_alpha_channel = false;
  TexelWords rgba8;  // 8-bit: width * height words (A 255 where the file has none), or for grey
  // How rgba8 holds the texels: a word each (rgba), or a code each, four to a word, texel i in
  // byte i % 4 of word i / 4 from the low byte (grey: R = G = B the code, A 1; grey_coverage: A
  // the code too, linear, for a grey mask read as coverage).
  enum class Layout8 { rgba, grey, grey_coverage };
  Layout8 layout = Layout8::rgba;
  enum class Encoding { srgb, linear };
  Encoding encoding = Encoding::srgb;  // of rgba8's RGB: colours are sRGB, data linear

  bool is_8bit() const { return !rgba8.empty(); }
  bool is_grey8() const { return is_8bit() && layout != Layout8::rgba; }
  // Whether the image holds width * height texels in one of its forms.
  bool has_texels() const;
  // Texel i (y * width + x), linear RGBA, decoded as the kernels decode it.
  glm::vec4 texel(size_t i) const;
  // Whether any texel's alpha is below 1 (a cut-out coverage).
  bool has_partial_alpha() const;
};
// The float form of an image (environment maps are filtered and sampled as floats).
TextureImage float_texels(const TextureImage& image);

// Light arriving from infinitely far away, from every direction a path escapes into
// (docs/scene-format.md, "Environment light").
//   constant  radiance `radiance` * strength from every direction
//   map       a lat-long image: direction d (y up) is at u = 0.5 + atan2(d.x, -d.z) / (2 pi),
//             v = acos(d.y) / pi, v = 0 the top row; radiance texel * strength
struct Environment {
  enum class Kind { none, constant, map };
  Kind kind = Kind::none;
  glm::vec3 radiance{1.0f};  // constant
  float strength = 1.0f;
  TextureImage image;  // map
};

// A light at a point, or infinitely far away: a delta light, reached only by light sampling
// (docs/scene-format.md, "Punctual lights"; docs/sampling.md, "Delta lights"). The scene file's
// "lights" entries and glTF's KHR_lights_punctual (gltf_punctual_light below) fill it.
//   point        radiant intensity `intensity` (W/sr per channel) from `position` in every
//                direction: irradiance I cos(theta) / r^2 at distance r
//   spot         the same along `direction`, times KHR_lights_punctual's smooth falloff between
//                the cones: s = clamp((cos(angle to the axis) - cos outer) / (cos inner - cos
//                outer), 0, 1), squared
//   directional  irradiance `intensity` (W/m^2 per channel, on a plane facing it) arriving along
//                `direction` from infinitely far away (a sun)
struct PunctualLight {
  enum class Type { point, spot, directional };
  Type type = Type::point;
  std::string name;               // for messages ("lights[2]", a glTF light's name)
  glm::vec3 position{0.0f};       // point, spot
  glm::vec3 direction{0, 0, -1};  // spot, directional: unit, the way the light travels
  glm::vec3 intensity{0.0f};      // W/sr (point, spot) or W/m^2 (directional)
  float inner_cone = 0.0f;        // spot: radians from the axis, 0 <= inner < outer <= pi/2
  float outer_cone = 0.7853981633974483f;  // spot: pi/4, glTF's default
};

// What is wrong with a punctual light, whoever gave it (the scene file, a glTF file): the
// field ("intensity", "position", "direction", "inner_angle", "outer_angle") and why; nullopt
// when it is fine. Every number finite, intensity non-negative and not all zero, the position
// within kMaxCoordinate, a non-zero direction, 0 <= inner < outer <= pi/2.
struct PunctualLightProblem {
  std::string field;
  std::string message;
};
std::optional<PunctualLightProblem> punctual_light_problem(const PunctualLight& light);

// Lumens per watt at 555 nm: the photometric-to-radiometric factor of Blender's glTF importer
// (io_import_scene_gltf2, PBR_WATTS_TO_LUMENS = 683), so that swell and Cycles agree on a glTF
// light (docs/scene-format.md, "Light units").
constexpr float kLumensPerWatt = 683.0f;

// A KHR_lights_punctual light as a PunctualLight, for the glTF loader: `type` is the extension's
// "point", "spot" or "directional"; colour x intensity is in candela (point, spot: I / 683 W/sr)
// or lux (directional: I / 683 W/m^2); `position` and `direction` are the node's world-space
// origin and -z axis (the extension's lights shine along -z); the cone angles are the
// extension's, in radians (defaults 0 and pi/4). `range` has no counterpart (the loader warns).
// Throws swell::Error for an unknown type; check the result with punctual_light_problem.
PunctualLight gltf_punctual_light(const std::string& type, const std::string& name,
                                  const glm::vec3& colour, float intensity,
                                  const glm::vec3& position, const glm::vec3& direction,
                                  float inner_cone = 0.0f, float outer_cone = 0.7853981633974483f);

struct Scene {
  std::vector<Triangle> triangles;
  std::vector<SceneMaterial> materials;
  std::vector<TextureImage> textures;  // the images that TextureSlot::image indexes
  Environment environment;
  std::vector<PunctualLight> punctual_lights;  // delta lights, beside the emissive triangles
  // Every file the scene was read from (OBJ and MTL files; textures and the environment map are
  // in their own entries), so that no output can overwrite one.
  std::vector<std::filesystem::path> source_files;
  // The cameras of the model files, in the order the files and their scenes' nodes list them.
  std::vector<SceneCamera> cameras;
  // Lines for the scene summary about how the scene was built (a glTF mesh flattened into copies).
  std::vector<std::string> notes;

  size_t emissive_triangle_count() const;
  Bounds bounds() const;
  // The material called `name`, added with default values if there is none yet.
  int find_or_add_material(const std::string& name);
};

// A camera that frames the whole scene from +z (used when a bare OBJ is rendered): looking at the
// centre of the bounds, far enough that the larger of width and height fits the field of view.
Camera default_camera(const Bounds& bounds, float fov_degrees = 40.0f);

// Appends the 12 triangles of the box [-1, 1]^3 in `material`, each wound so that its normal
// points into the box: the closed furnace box of the tests and of --device auto's calibration.
void append_inward_box(Scene& scene, int material);

}  // namespace swell
