#include "render/checkpoint.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "core/error.h"
#include "core/file.h"
#include "core/hash.h"
#include "core/output_file.h"

namespace swell {
namespace {

constexpr char kMagic[8] = {'S', 'W', 'E', 'L', 'L', 'C', 'K', '3'};
// What every format's magic starts with, to tell an older or newer checkpoint from another file.
constexpr char kMagicStem[7] = {'S', 'W', 'E', 'L', 'L', 'C', 'K'};
constexpr uint64_t kPrefixBytes = sizeof kMagic + sizeof(uint32_t);
constexpr uint64_t kTrailerBytes = sizeof(uint64_t);
constexpr uint32_t kMaxHeaderBytes = 1u << 24;
// As render settings cap width * height.
constexpr uint64_t kMaxPixels = uint64_t{1} << 31;
// Radiance is a product of non-negative factors, so a render's sums are never negative; this
// leaves room for a rounding error of a lobe's evaluation, and refuses any edited value.
constexpr double kMostNegativeSum = -1e-3;
// Past this many materials the identity holds their hash instead of their values, so that the
// header stays small; the message then names "materials" alone.
constexpr size_t kMaxListedMaterials = 256;

std::vector<float> to_vector(const glm::vec3& v) {
  return {v.x, v.y, v.z};
}

template <class T>
uint64_t hash_of(const T& value, uint64_t h) {
  return fnv1a(&value, sizeof value, h);
}

// Either form of the texels (TextureImage), with their alpha and encoding.
nlohmann::json image_identity(const TextureImage& image) {
  uint64_t h = fnv1a(image.rgb.data(), image.rgb.size() * sizeof(float));
  h = fnv1a(image.alpha.data(), image.alpha.size() * sizeof(float), h);
  h = fnv1a(image.rgba8.data(), image.rgba8.size() * sizeof(uint32_t), h);
  if (image.is_grey8()) h = hash_of(image.layout, h);
  return {{"width", image.width},
          {"height", image.height},
          {"encoding", image.encoding == TextureImage::Encoding::srgb ? "srgb" : "linear"},
          {"texels", hex64(h)}};
}

// A texture slot's image and how it is read (TextureSampler), every field that changes a lookup.
nlohmann::json texture_identity(const TextureSlot& slot) {
  const TextureSampler& s = slot.sampler;
  const glm::mat3x2& t = s.transform;
  return {{"image", slot.image},
          {"wrap_s", static_cast<int>(s.wrap_s)},
          {"wrap_t", static_cast<int>(s.wrap_t)},
          {"nearest", s.nearest},
          {"texcoord", s.texcoord},
          {"transform", {t[0][0], t[1][0], t[2][0], t[0][1], t[1][1], t[2][1]}}};
}

nlohmann::json material_identity(const SceneMaterial& m) {
  nlohmann::json j = {
      {"diffuse", to_vector(m.diffuse)},
      {"emission", to_vector(m.emission)},
      {"glossy", to_vector(m.glossy)},
      {"roughness", m.roughness},
      {"mirror", to_vector(m.mirror)},
      {"glass", to_vector(m.glass)},
      {"ior", m.ior},
      {"glass_roughness", m.glass_roughness},
      {"diffuse_texture", texture_identity(m.diffuse_texture)},
      {"metallic_roughness", m.metallic_roughness},
      {"metallic", m.metallic},
      {"transmission", m.transmission},
      {"metallic_roughness_texture", texture_identity(m.metallic_roughness_texture)},
      {"emission_texture", texture_identity(m.emission_texture)},
      {"glossy_texture", texture_identity(m.glossy_texture)},
      {"roughness_texture", texture_identity(m.roughness_texture)},
      {"metallic_texture", texture_identity(m.metallic_texture)},
      {"normal_texture", texture_identity(m.normal_texture)},
      {"normal_scale", m.normal_scale},
      {"bump_texture", texture_identity(m.bump_texture)},
      {"bump_scale", m.bump_scale}};
  // Coverage only where there is some, so an opaque material's identity is what it was.
  if (m.has_cutouts()) {
    j["alpha"] = {{"mode", m.alpha_mode == SceneMaterial::AlphaMode::mask ? "mask" : "blend"},
                  {"cutoff", m.alpha_cutoff},
                  {"factor", m.alpha_factor},
                  {"texture", texture_identity(m.alpha_texture)}};
  }
  return j;
}

// Positions, shading normals, uvs, vertex colours and material indices hashed apart, so that a
// refused resume says which of them changed. Transforms and quad lights are in the positions (a
// scene's triangles are in world space).
nlohmann::json geometry_identity(const Scene& scene) {
  uint64_t positions = kFnv1aOffset, normals = kFnv1aOffset, uvs = kFnv1aOffset,
           materials = kFnv1aOffset, colors = kFnv1aOffset;
  bool any_colored = false;
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const Triangle& t = scene.triangles[i];
    // The colours that render (Triangle::colored), with the triangle they are on.
    if (t.colored()) {
      any_colored = true;
      colors = hash_of(static_cast<uint64_t>(i), colors);
      colors = fnv1a(t.color, sizeof t.color, colors);
    }
    positions = fnv1a(t.v, sizeof t.v, positions);
    const uint8_t has_normals = t.has_normals ? 1 : 0, has_uvs = t.has_uvs ? 1 : 0;
    normals = hash_of(has_normals, normals);
    if (t.has_normals) normals = fnv1a(t.n, sizeof t.n, normals);
    uvs = hash_of(has_uvs, uvs);
    if (t.has_uvs) {
      uvs = fnv1a(t.uv, sizeof t.uv, uvs);
      // Set 1 only where a file has one, so that the identity of a scene without it is unchanged.
      const glm::vec2 zero(0.0f);
      if (t.uv1[0] != zero || t.uv1[1] != zero || t.uv1[2] != zero)
        uvs = fnv1a(t.uv1, sizeof t.uv1, uvs);
    }
    materials = hash_of(t.material, materials);
  }
  nlohmann::json identity = {{"triangles", scene.triangles.size()},
                             {"positions", hex64(positions)},
                             {"normals", hex64(normals)},
                             {"uvs", hex64(uvs)},
                             {"materials", hex64(materials)}};
  // Only when some triangle is coloured, so that checkpoints of scenes without colours keep their
  // identity.
  if (any_colored) identity["colors"] = hex64(colors);
  return identity;
}

nlohmann::json materials_identity(const Scene& scene) {
  nlohmann::json all = nlohmann::json::object();
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    std::string key = scene.materials[i].name;
    // Names are unique in a loaded scene; an index keeps a duplicate apart all the same.
    if (all.contains(key)) key += "#" + std::to_string(i);
    all[key] = material_identity(scene.materials[i]);
  }
  if (scene.materials.size() > kMaxListedMaterials) {
    const std::string text = all.dump();
    return hex64(fnv1a(text.data(), text.size()));
  }
  return all;
}

nlohmann::json environment_identity(const Environment& env) {
  switch (env.kind) {
    case Environment::Kind::none:
      return {{"kind", "none"}};
    case Environment::Kind::constant:
      return {
          {"kind", "constant"}, {"radiance", to_vector(env.radiance)}, {"strength", env.strength}};
    case Environment::Kind::map:
      return {{"kind", "map"}, {"strength", env.strength}, {"map", image_identity(env.image)}};
  }
  return {{"kind", static_cast<int>(env.kind)}};
}

}  // namespace

nlohmann::json render_identity(const RenderSettings& s, const Camera& c, const Scene& scene) {
  // The settings of the identity column (render/settings_table.h), then what else decides the
  // value of a sample.
  nlohmann::json identity = identity_settings(s);
  identity["sample_numbers_version"] = SWELL_SAMPLE_NUMBERS_VERSION;
  identity["camera"] = {{"pos", to_vector(c.position)},
                        {"look_at", to_vector(c.look_at)},
                        {"up", to_vector(c.up)},
                        {"fov", c.fov_degrees}};
  identity["geometry"] = geometry_identity(scene);
  identity["materials"] = materials_identity(scene);
  nlohmann::json textures = nlohmann::json::array();
  for (const TextureImage& t : scene.textures) textures.push_back(image_identity(t));
  identity["textures"] = textures;
  identity["environment"] = environment_identity(scene.environment);
  // Only when there are any, so that checkpoints of scenes without them keep their identity.
  if (!scene.punctual_lights.empty()) {
    nlohmann::json lights = nlohmann::json::array();
    for (const PunctualLight& l : scene.punctual_lights) {
      lights.push_back({{"type", static_cast<int>(l.type)},
                        {"position", to_vector(l.position)},
                        {"direction", to_vector(l.direction)},
                        {"intensity", to_vector(l.intensity)},
                        {"cones", {l.inner_cone, l.outer_cone}}});
    }
    identity["punctual_lights"] = lights;
  }
  // zsobol numbers a pixel's samples in 2^ceil(log2(spp)) slots, so the sample budget's power of
  // two is part of what the samples are: a resume may raise --spp only within it.
  if (s.sampler == Sampler::zsobol) identity["zsobol_log2_spp"] = log2_spp_ceil(s.spp);
  return identity;
}

std::string checkpoint_bytes(const nlohmann::json& identity, uint64_t samples_done,
                             const Film& film, const std::vector<double>& sums) {
  nlohmann::json header = {{"identity", identity},
                           {"samples_done", samples_done},
                           {"width", film.width},
                           {"height", film.height}};
  if (!sums.empty()) header["double_sums"] = true;
  if (film.has_aovs()) header["aovs"] = true;
  const std::string text = header.dump();
  if (text.size() > kMaxHeaderBytes) {
    throw Error("the checkpoint's header would be " + std::to_string(text.size()) +
                " bytes, more than the 16 MiB a checkpoint may have");
  }
  auto append = [](std::string& bytes, const void* data, size_t size) {
    bytes.append(static_cast<const char*>(data), size);
  };
  const uint32_t n = static_cast<uint32_t>(text.size());
  std::string bytes;
  bytes.reserve(kPrefixBytes + n + film.sum.size() * sizeof(float) +
                film.count.size() * sizeof(uint32_t) + film.aov.size() * sizeof(float) +
                sums.size() * sizeof(double) + kTrailerBytes);
  append(bytes, kMagic, sizeof kMagic);
  append(bytes, &n, sizeof n);
  bytes += text;
  append(bytes, film.sum.data(), film.sum.size() * sizeof(float));
  append(bytes, film.count.data(), film.count.size() * sizeof(uint32_t));
  append(bytes, film.aov.data(), film.aov.size() * sizeof(float));
  append(bytes, sums.data(), sums.size() * sizeof(double));
  const uint64_t checksum = fnv1a(bytes.data(), bytes.size());
  append(bytes, &checksum, sizeof checksum);
  return bytes;
}

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& ck) {
  write_checkpoint(path, ck.identity, ck.samples_done, ck.film, ck.sums);
}

void write_checkpoint(const std::filesystem::path& path, const nlohmann::json& identity,
                      uint64_t samples_done, const Film& film, const std::vector<double>& sums) {
  if (!sums.empty() && sums.size() != film.sum.size() + film.aov.size()) {
    throw Error(path.string() + ": the double sums do not match the film");
  }
  std::string bytes;
  try {
    bytes = checkpoint_bytes(identity, samples_done, film, sums);
  } catch (const Error& e) {
    throw Error(path.string() + ": " + e.what());
  }
  write_file_atomically(path, bytes);
}

namespace {

// Bytes in order from a file or from memory, hashed as they are read.
class Source {
 public:
  virtual ~Source() = default;
  // Whether all `n` bytes were there.
  bool read(void* to, size_t n) {
    // An empty section (a film without AOVs) has no storage: `to` may be null, which memcpy and
    // istream::read must not be given.
    if (n == 0) return true;
    if (!read_bytes(to, n)) return false;
    hash_ = fnv1a(to, n, hash_);
    return true;
  }
  uint64_t hash() const { return hash_; }
  // Whether anything follows what has been read.
  virtual bool more() = 0;

 private:
  virtual bool read_bytes(void* to, size_t n) = 0;
  uint64_t hash_ = kFnv1aOffset;
};

class FileSource : public Source {
 public:
  explicit FileSource(std::ifstream& in) : in_(in) {}
  bool more() override { return in_.peek() != std::ifstream::traits_type::eof(); }

 private:
  bool read_bytes(void* to, size_t n) override {
    in_.read(static_cast<char*>(to), static_cast<std::streamsize>(n));
    return static_cast<bool>(in_);
  }
  std::ifstream& in_;
};

class MemorySource : public Source {
 public:
  explicit MemorySource(std::string_view bytes) : bytes_(bytes) {}
  bool more() override { return at_ < bytes_.size(); }

 private:
  bool read_bytes(void* to, size_t n) override {
    if (n > bytes_.size() - at_) return false;
    std::memcpy(to, bytes_.data() + at_, n);
    at_ += n;
    return true;
  }
  std::string_view bytes_;
  size_t at_ = 0;
};

std::string format_number(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

// The header's fields, each checked for its type and range.
struct Header {
  nlohmann::json identity;
  uint64_t samples_done = 0;
  uint64_t width = 0, height = 0;
  bool double_sums = false;
  bool aovs = false;
};

Header parse_header(const std::string& text, const std::string& name) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw Error(name + ": corrupt checkpoint header (not JSON)");
  }
  auto bad = [&name](const std::string& what) {
    return Error(name + ": corrupt checkpoint header (" + what + ")");
  };
  if (!j.is_object()) throw bad("not a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& key = it.key();
    if (key != "identity" && key != "samples_done" && key != "width" && key != "height" &&
        key != "double_sums" && key != "aovs") {
      throw bad("unknown key \"" + key + "\"");
    }
  }
  Header h;
  if (!j.contains("identity") || !j["identity"].is_object()) throw bad("no identity object");
  h.identity = j["identity"];
  auto unsigned_key = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_number_unsigned()) {
      throw bad(std::string("\"") + key + "\" is not a whole number");
    }
    return j[key].get<uint64_t>();
  };
  h.samples_done = unsigned_key("samples_done");
  h.width = unsigned_key("width");
  h.height = unsigned_key("height");
  if (h.width == 0 || h.height == 0 || h.width > kMaxPixels || h.height > kMaxPixels ||
      h.width * h.height > kMaxPixels) {
    throw bad("width " + std::to_string(h.width) + ", height " + std::to_string(h.height) +
              ": a film has 1 to 2^31 pixels");
  }
  if (j.contains("double_sums")) {
    if (!j["double_sums"].is_boolean()) throw bad("\"double_sums\" is not true or false");
    h.double_sums = j["double_sums"].get<bool>();
  }
  if (j.contains("aovs")) {
    if (!j["aovs"].is_boolean()) throw bad("\"aovs\" is not true or false");
    h.aovs = j["aovs"].get<bool>();
  }
  return h;
}

// The AOV sums against what kernels/aov.cl writes: per sample an albedo in [0, 1], a unit normal
// or 0, a depth >= 0 and a hit of 0 or 1; so over n samples every sum is finite, the albedo in
// [0, n], each normal component in [-n, n], the hits a whole number in [0, n], the depth >= 0
// (and 0 without hits). The double sums, where present, round to the float ones.
void check_aov_values(const Checkpoint& ck, const std::string& name) {
  const Film& film = ck.film;
  static const char* const kAovChannel[kAovFloatsPerPixel] = {
      "albedo red", "albedo green", "albedo blue", "depth",
      "normal x",   "normal y",     "normal z",    "hit count"};
  for (size_t p = 0; p < film.pixels(); ++p) {
    const double n = film.count[p];
    const float* a = &film.aov[kAovFloatsPerPixel * p];
    for (size_t c = 0; c < kAovFloatsPerPixel; ++c) {
      const float v = a[c];
      // A float sum of n terms in [0, 1] (or [-1, 1]) may round a little past n.
      const double slack = n * (1.0 + 1e-5);
      bool ok = std::isfinite(v);
      if (c < 3) ok = ok && v >= kMostNegativeSum && v <= slack;
      if (c >= 4 && c < 7) ok = ok && std::fabs(v) <= slack;
      if (c == 3) ok = ok && v >= 0.0f && (a[7] > 0.0f || v == 0.0f);
      if (c == 7) ok = ok && v >= 0.0f && v <= n && v == std::floor(v);
      if (!ok) {
        throw Error(name + ": invalid checkpoint: pixel (" + std::to_string(p % film.width) + ", " +
                    std::to_string(p / film.width) + ") holds an AOV " + kAovChannel[c] +
                    " sum of " + format_number(v) + " over " + std::to_string(film.count[p]) +
                    " samples, which no render writes");
      }
      if (!ck.sums.empty()) {
        const double d = ck.sums[film.sum.size() + kAovFloatsPerPixel * p + c];
        if (!std::isfinite(d) || static_cast<float>(d) != v) {
          throw Error(name + ": invalid checkpoint: pixel (" + std::to_string(p % film.width) +
                      ", " + std::to_string(p / film.width) + ") holds a double AOV " +
                      kAovChannel[c] + " sum of " + format_number(d) +
                      " that does not round to its float sum " + format_number(v));
        }
      }
    }
  }
}

// Every value against what a render writes (kernels/accumulate.cl): it drops a non-finite
// sample, so every sum is finite; radiance and ray counts are never negative; samples go to
// pixels in sample order, so the first S samples give every pixel floor or ceil of S / pixels;
// a pixel without samples has nothing summed.
void check_values(const Checkpoint& ck, const std::string& name) {
  const Film& film = ck.film;
  const uint64_t pixels = film.pixels();
  const uint64_t least = ck.samples_done / pixels;
  auto where = [&film](size_t p) {
    return "pixel (" + std::to_string(p % film.width) + ", " + std::to_string(p / film.width) + ")";
  };
  static const char* const kChannel[4] = {"red", "green", "blue", "ray count"};
  for (size_t p = 0; p < pixels; ++p) {
    const uint32_t n = film.count[p];
    if (n < least || n > least + 1) {
      throw Error(name + ": invalid checkpoint: " + where(p) + " holds " + std::to_string(n) +
                  " samples, where the first " + std::to_string(ck.samples_done) +
                  " samples of the render give every pixel " + std::to_string(least) + " or " +
                  std::to_string(least + 1));
    }
    for (int c = 0; c < 4; ++c) {
      const float v = film.sum[4 * p + c];
      const bool ok =
          std::isfinite(v) && v >= (c == 3 ? 0.0 : kMostNegativeSum) && (n > 0 || v == 0.0f);
      if (!ok) {
        throw Error(name + ": invalid checkpoint: " + where(p) + " holds a " + kChannel[c] +
                    " sum of " + format_number(v) + " over " + std::to_string(n) +
                    " samples; a render's sums are finite, never negative, and 0 without samples");
      }
      if (!ck.sums.empty()) {
        const double d = ck.sums[4 * p + c];
        if (!std::isfinite(d) || static_cast<float>(d) != v) {
          throw Error(name + ": invalid checkpoint: " + where(p) + " holds a double " +
                      kChannel[c] + " sum of " + format_number(d) +
                      " that does not round to its float sum " + format_number(v));
        }
      }
    }
  }
  if (film.has_aovs()) check_aov_values(ck, name);
  if (ck.film.total_samples() != ck.samples_done) {
    throw Error(name + ": invalid checkpoint: the pixels hold " +
                std::to_string(ck.film.total_samples()) + " samples, the header says " +
                std::to_string(ck.samples_done));
  }
}

// The magic and the format version: an older or another format is refused, naming it.
void check_format(Source& in, uint64_t size, const std::string& name) {
  char magic[8];
  if (size < sizeof magic || !in.read(magic, sizeof magic) ||
      std::memcmp(magic, kMagicStem, sizeof kMagicStem) != 0) {
    throw Error(name + ": not a swell checkpoint (written by --checkpoint)");
  }
  if (magic[7] == '1') {
    throw Error(name +
                ": a checkpoint written by an older swell (format SWELLCK1, without a checksum "
                "or a full scene identity), which this one cannot trust; render again");
  }
  if (magic[7] == '2') {
    throw Error(name +
                ": a checkpoint written by an older swell (format SWELLCK2, before the AOVs "
                "and the \"aovs\" setting of the identity), which this one cannot resume; "
                "render again");
  }
  if (magic[7] != kMagic[7]) {
    throw Error(name + ": a checkpoint of another format (" + std::string(magic, sizeof magic) +
                "; this swell reads SWELLCK3)");
  }
}

// The size the header declares, checked against the file's before the film is allocated.
void check_declared_size(const Header& h, uint32_t n, uint64_t size, const std::string& name) {
  const uint64_t pixels = h.width * h.height;
  const uint64_t per_pixel =
      4 * sizeof(float) + sizeof(uint32_t) + (h.aovs ? kAovBytesPerPixel : 0) +
      (h.double_sums ? (4 + (h.aovs ? kAovFloatsPerPixel : 0)) * sizeof(double) : 0);
  const uint64_t declared = kPrefixBytes + n + pixels * per_pixel + kTrailerBytes;
  const std::string film_text = std::to_string(h.width) + "x" + std::to_string(h.height) +
                                (h.aovs ? " film with AOVs" : " film") +
                                (h.double_sums ? " and double sums" : "");
  if (size < declared) {
    throw Error(name + ": truncated checkpoint (its header declares a " + film_text + ", " +
                std::to_string(declared) + " bytes; the file has " + std::to_string(size) + ")");
  }
  if (size > declared) {
    throw Error(name + ": trailing bytes after the checkpoint (its header declares a " + film_text +
                ", " + std::to_string(declared) + " bytes; the file has " + std::to_string(size) +
                ", " + std::to_string(size - declared) + " more)");
  }
}

Checkpoint parse(Source& in, uint64_t size, const std::string& name) {
  check_format(in, size, name);
  uint32_t n = 0;
  if (size < kPrefixBytes + kTrailerBytes || !in.read(&n, sizeof n)) {
    throw Error(name + ": truncated checkpoint (" + std::to_string(size) + " bytes)");
  }
  // The header's length is checked against the file's before it is read.
  if (n > kMaxHeaderBytes) {
    throw Error(name + ": corrupt checkpoint header (" + std::to_string(n) +
                " bytes long, more than the 16 MiB a checkpoint may have)");
  }
  if (n > size - kPrefixBytes - kTrailerBytes) {
    throw Error(name + ": truncated checkpoint (a header of " + std::to_string(n) +
                " bytes in a file of " + std::to_string(size) + ")");
  }
  std::string text(n, '\0');
  if (!in.read(text.data(), n)) throw Error(name + ": truncated checkpoint (in the header)");
  const Header h = parse_header(text, name);

  check_declared_size(h, n, size, name);

  Checkpoint ck;
  ck.identity = h.identity;
  ck.samples_done = h.samples_done;
  ck.film = Film(static_cast<int>(h.width), static_cast<int>(h.height), h.aovs);
  bool whole = in.read(ck.film.sum.data(), ck.film.sum.size() * sizeof(float)) &&
               in.read(ck.film.count.data(), ck.film.count.size() * sizeof(uint32_t)) &&
               in.read(ck.film.aov.data(), ck.film.aov.size() * sizeof(float));
  if (whole && h.double_sums) {
    ck.sums.resize(ck.film.sum.size() + ck.film.aov.size());
    whole = in.read(ck.sums.data(), ck.sums.size() * sizeof(double));
  }
  const uint64_t computed = in.hash();
  uint64_t stored = 0;
  whole = whole && in.read(&stored, sizeof stored);
  // The file shrank or grew while it was read.
  if (!whole) throw Error(name + ": truncated checkpoint (the film is incomplete)");
  if (in.more()) throw Error(name + ": trailing bytes after the checkpoint");
  if (stored != computed) {
    throw Error(name + ": checksum mismatch (the file is damaged or was edited)");
  }
  check_values(ck, name);
  return ck;
}

// The first place where `was` (the checkpoint's) and `now` (this render's) differ, as a path
// below `at` ("materials.shiny.roughness", "textures[0].texels"); false when they are equal.
bool first_difference(const nlohmann::json& was, const nlohmann::json& now, const std::string& at,
                      std::string& where, std::string& was_text, std::string& now_text) {
  auto child = [&at](const std::string& key) { return at.empty() ? key : at + "." + key; };
  if (was.is_object() && now.is_object()) {
    // Numbers (counts, sizes, parameters) first: they say more than a hash that differs with them.
    for (auto it = now.begin(); it != now.end(); ++it) {
      if (it.value().is_number() && was.contains(it.key()) &&
          first_difference(was[it.key()], it.value(), child(it.key()), where, was_text, now_text)) {
        return true;
      }
    }
    for (auto it = now.begin(); it != now.end(); ++it) {
      if (!was.contains(it.key())) {
        where = child(it.key());
        was_text = "absent";
        now_text = it.value().dump();
        return true;
      }
      if (first_difference(was[it.key()], it.value(), child(it.key()), where, was_text, now_text)) {
        return true;
      }
    }
    for (auto it = was.begin(); it != was.end(); ++it) {
      if (!now.contains(it.key())) {
        where = child(it.key());
        was_text = it.value().dump();
        now_text = "absent";
        return true;
      }
    }
    return false;
  }
  // Arrays of structures entry by entry; a colour or a position whole.
  auto structured = [](const nlohmann::json& array) {
    for (const nlohmann::json& v : array) {
      if (v.is_structured()) return true;
    }
    return false;
  };
  if (was.is_array() && now.is_array() && was.size() == now.size() && structured(now)) {
    for (size_t i = 0; i < now.size(); ++i) {
      if (first_difference(was[i], now[i], at + "[" + std::to_string(i) + "]", where, was_text,
                           now_text)) {
        return true;
      }
    }
    return false;
  }
  if (was == now) return false;
  auto describe = [](const nlohmann::json& v) {
    if (v.is_array() && v.size() > 4) return "a list of " + std::to_string(v.size());
    std::string text = v.dump();
    return text.size() > 200 ? text.substr(0, 200) + "..." : text;
  };
  where = at;
  was_text = describe(was);
  now_text = describe(now);
  return true;
}

}  // namespace

Checkpoint read_checkpoint(const std::filesystem::path& path) {
  const std::string name = path.string();
  check_input_file(path, "a checkpoint");
  std::error_code error;
  const uint64_t size = std::filesystem::file_size(path, error);
  std::ifstream in(path, std::ios::binary);
  if (error || !in) throw Error(name + ": checkpoint cannot be read (check its permissions)");
  FileSource source(in);
  return parse(source, size, name);
}

Checkpoint parse_checkpoint(std::string_view bytes, const std::string& name) {
  MemorySource source(bytes);
  return parse(source, bytes.size(), name);
}

void check_resumable(const Checkpoint& ck, const nlohmann::json& identity,
                     const std::filesystem::path& path) {
  std::string where, was, now;
  if (first_difference(ck.identity, identity, "", where, was, now)) {
    throw Error(path.string() + ": cannot resume: the checkpoint was made with " + where + " = " +
                was + ", this render has " + now + " (only --spp, --paths and outputs may change)");
  }
}

}  // namespace swell
