#include "render/checkpoint.h"

#include <unistd.h>
#include <cstring>
#include <fstream>

#include "core/error.h"
#include "core/hash.h"
#include "core/output_file.h"

namespace swell {
namespace {

constexpr char kMagic[8] = {'S', 'W', 'E', 'L', 'L', 'C', 'K', '1'};

std::string scene_hash(const Scene& scene) {
  uint64_t h = kFnv1aOffset;
  for (const Triangle& t : scene.triangles) {
    h = fnv1a(&t.v, sizeof t.v, h);
    h = fnv1a(&t.material, sizeof t.material, h);
  }
  for (const SceneMaterial& m : scene.materials) {
    h = fnv1a(&m.diffuse, sizeof m.diffuse, h);
    h = fnv1a(&m.emission, sizeof m.emission, h);
    h = fnv1a(&m.diffuse_texture, sizeof m.diffuse_texture, h);
  }
  // Textures and the environment decide the value of a sample too, so a checkpoint of one sky
  // (or its strength) does not resume under another.
  for (const Triangle& t : scene.triangles) {
    if (t.has_uvs) h = fnv1a(&t.uv, sizeof t.uv, h);
  }
  auto hash_image = [&h](const TextureImage& image) {
    h = fnv1a(&image.width, sizeof image.width, h);
    h = fnv1a(&image.height, sizeof image.height, h);
    h = fnv1a(image.rgb.data(), image.rgb.size() * sizeof(float), h);
  };
  for (const TextureImage& t : scene.textures) hash_image(t);
  const Environment& env = scene.environment;
  const int kind = static_cast<int>(env.kind);
  h = fnv1a(&kind, sizeof kind, h);
  if (env.kind != Environment::Kind::none) {
    h = fnv1a(&env.radiance, sizeof env.radiance, h);
    h = fnv1a(&env.strength, sizeof env.strength, h);
    if (env.kind == Environment::Kind::map) hash_image(env.image);
  }
  return hex64(h);
}

std::vector<float> to_vector(const glm::vec3& v) {
  return {v.x, v.y, v.z};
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
  identity["scene"] = scene_hash(scene);
  identity["triangles"] = scene.triangles.size();
  // zsobol numbers a pixel's samples in 2^ceil(log2(spp)) slots, so the sample budget's power of
  // two is part of what the samples are: a resume may raise --spp only within it.
  if (s.sampler == Sampler::zsobol) identity["zsobol_log2_spp"] = log2_spp_ceil(s.spp);
  return identity;
}

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& ck) {
  write_checkpoint(path, ck.identity, ck.samples_done, ck.film, ck.sums);
}

void write_checkpoint(const std::filesystem::path& path, const nlohmann::json& identity,
                      uint64_t samples_done, const Film& film, const std::vector<double>& sums) {
  if (!sums.empty() && sums.size() != film.sum.size()) {
    throw Error(path.string() + ": the double sums do not match the film");
  }
  nlohmann::json header = {{"identity", identity},
                           {"samples_done", samples_done},
                           {"width", film.width},
                           {"height", film.height}};
  if (!sums.empty()) header["double_sums"] = true;
  std::string text = header.dump();
  auto append = [](std::string& bytes, const void* data, size_t size) {
    bytes.append(static_cast<const char*>(data), size);
  };
  const uint32_t n = static_cast<uint32_t>(text.size());
  std::string bytes;
  append(bytes, kMagic, sizeof kMagic);
  append(bytes, &n, sizeof n);
  bytes += text;
  append(bytes, film.sum.data(), film.sum.size() * sizeof(float));
  append(bytes, film.count.data(), film.count.size() * sizeof(uint32_t));
  append(bytes, sums.data(), sums.size() * sizeof(double));
  write_file_atomically(path, bytes);
}

Checkpoint read_checkpoint(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(name + ": checkpoint not found or not readable");
  char magic[8];
  uint32_t n = 0;
  in.read(magic, sizeof magic);
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!in || std::memcmp(magic, kMagic, sizeof magic) != 0) {
    throw Error(name + ": not a swell checkpoint (written by --checkpoint)");
  }
  if (n > (1u << 24)) throw Error(name + ": corrupt checkpoint header");
  std::string text(n, '\0');
  in.read(text.data(), n);
  if (!in) throw Error(name + ": truncated checkpoint");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw Error(name + ": corrupt checkpoint header");
  }
  Checkpoint ck;
  bool double_sums = false;
  try {
    double_sums = header.value("double_sums", false);
    ck.identity = header.at("identity");
    ck.samples_done = header.at("samples_done").get<uint64_t>();
    int w = header.at("width").get<int>(), h = header.at("height").get<int>();
    if (w <= 0 || h <= 0 || static_cast<uint64_t>(w) * h > (uint64_t{1} << 31)) throw Error("size");
    ck.film = Film(w, h);
  } catch (const std::exception&) {
    throw Error(name + ": corrupt checkpoint header");
  }
  in.read(reinterpret_cast<char*>(ck.film.sum.data()),
          static_cast<std::streamsize>(ck.film.sum.size() * sizeof(float)));
  in.read(reinterpret_cast<char*>(ck.film.count.data()),
          static_cast<std::streamsize>(ck.film.count.size() * sizeof(uint32_t)));
  if (!in) throw Error(name + ": truncated checkpoint (the film is incomplete)");
  if (double_sums) {
    ck.sums.resize(ck.film.sum.size());
    in.read(reinterpret_cast<char*>(ck.sums.data()),
            static_cast<std::streamsize>(ck.sums.size() * sizeof(double)));
    if (!in) throw Error(name + ": truncated checkpoint (the double sums are incomplete)");
    for (size_t i = 0; i < ck.sums.size(); ++i) {
      if (static_cast<float>(ck.sums[i]) != ck.film.sum[i]) {
        throw Error(name + ": corrupt checkpoint (the double sums do not match the film)");
      }
    }
  }
  if (ck.film.total_samples() != ck.samples_done) {
    throw Error(name + ": corrupt checkpoint (sample counts do not add up)");
  }
  return ck;
}

void check_resumable(const Checkpoint& ck, const nlohmann::json& identity,
                     const std::filesystem::path& path) {
  for (auto it = identity.begin(); it != identity.end(); ++it) {
    if (!ck.identity.contains(it.key()) || ck.identity[it.key()] != it.value()) {
      std::string was = ck.identity.contains(it.key()) ? ck.identity[it.key()].dump() : "absent";
      throw Error(path.string() + ": cannot resume: the checkpoint was made with " + it.key() +
                  " = " + was + ", this render has " + it.value().dump() +
                  " (only --spp, --paths and outputs may change)");
    }
  }
}

}  // namespace swell
