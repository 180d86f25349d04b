#include "render/device_scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "core/error.h"
#include "image/image_io.h"
#include "render/tangents.h"

namespace swell {

namespace {

// Vertex normals that all equal the geometric normal (within rounding) shade like a flat
// triangle, so they are dropped: the Cornell box's walls then cost no normal interpolation.
bool is_flat(const Triangle& t, const glm::vec3& ng) {
  if (!t.has_normals) return true;
  for (const glm::vec3& n : t.n) {
    if (glm::dot(n, ng) < 0.99999f) return false;
  }
  return true;
}

float mean(const glm::vec3& c) {
  return (c.x + c.y + c.z) / 3.0f;
}

// Rec. 709 luminance.
double luminance(double r, double g, double b) {
  return 0.2126 * r + 0.7152 * g + 0.0722 * b;
}

constexpr double kPi = 3.14159265358979323846;

// The luminance of each material's emission, as light selection weighs its triangles: `plain`,
// of the factor Material::emission, and `textured`, for a triangle with texture coordinates,
// which the emission texture multiplies (kernels/textures.h emitted_radiance): the factor times
// the mean of the texture over its texels (issue 36: "for a textured emitter, averaged over its
// texels"), the power the emitter has when its uvs cover the image once.
struct EmittedLuminance {
  double plain = 0.0, textured = 0.0;
  double of(const Triangle& t) const { return t.has_uvs ? textured : plain; }
};

std::vector<EmittedLuminance> emitted_luminance(const Scene& scene) {
  std::vector<EmittedLuminance> out(scene.materials.size());
  std::vector<std::optional<glm::dvec3>> image_mean(scene.textures.size());
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const SceneMaterial& m = scene.materials[i];
    if (!m.is_emissive()) continue;
    const glm::dvec3 e(m.emission);
    out[i].plain = out[i].textured = luminance(e.x, e.y, e.z);
    if (!m.emission_texture.present()) continue;
    const size_t image = static_cast<size_t>(m.emission_texture.image);
    if (!image_mean[image]) {
      const TextureImage& tex = scene.textures.at(image);
      const size_t n = static_cast<size_t>(tex.width) * static_cast<size_t>(tex.height);
      glm::dvec3 sum(0.0);
      for (size_t k = 0; k < n; ++k) sum += glm::dvec3(glm::vec3(tex.texel(k)));
      image_mean[image] = sum / std::max(1.0, static_cast<double>(n));
    }
    const glm::dvec3 mean_texel = *image_mean[image];
    out[i].textured = luminance(e.x * mean_texel.x, e.y * mean_texel.y, e.z * mean_texel.z);
  }
  return out;
}

}  // namespace

std::vector<ShadingTriangle> shading_triangles(const Scene& scene,
                                               std::vector<VertexNormals>* normals) {
  std::vector<ShadingTriangle> out(scene.triangles.size());
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const Triangle& t = scene.triangles[i];
    ShadingTriangle& s = out[i];
    for (int a = 0; a < 3; ++a) {
      s.v0[a] = t.v[0][a];
      s.v1[a] = t.v[1][a];
      s.v2[a] = t.v[2][a];
    }
    glm::vec3 n = glm::normalize(glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]));
    for (int a = 0; a < 3; ++a) s.normal[a] = n[a];
    s.material = t.material;
    s.light_pdf_area = 0.0f;
    s.normals = -1;
    s.uvs = -1;
    if (normals && !is_flat(t, n)) {
      s.normals = static_cast<int>(normals->size());
      VertexNormals vn{};
      for (int a = 0; a < 3; ++a) {
        vn.n0[a] = t.n[0][a];
        vn.n1[a] = t.n[1][a];
        vn.n2[a] = t.n[2][a];
      }
      normals->push_back(vn);
    }
  }
  return out;
}

::Material device_material(const SceneMaterial& m) {
  ::Material d{};
  // No textures (bind_textures sets those the material has), opaque.
  d.diffuse_texture = d.mr_texture = d.alpha_texture = d.normal_texture = d.bump_texture = -1;
  d.emission_texture = d.glossy_texture = d.roughness_texture = d.metallic_texture = -1;
  d.alpha_mode = m.alpha_mode == SceneMaterial::AlphaMode::mask    ? SWELL_ALPHA_MASK
                 : m.alpha_mode == SceneMaterial::AlphaMode::blend ? SWELL_ALPHA_BLEND
                                                                   : SWELL_ALPHA_OPAQUE;
  d.alpha_cutoff = m.alpha_cutoff;
  d.alpha_factor = m.alpha_mode == SceneMaterial::AlphaMode::opaque ? 1.0f : m.alpha_factor;
  for (int a = 0; a < 3; ++a) {
    d.diffuse[a] = m.diffuse[a];
    d.glossy[a] = m.glossy[a];
    d.mirror[a] = m.mirror[a];
    d.glass[a] = m.glass[a];
    d.emission[a] = m.emission[a];
  }
  d.emissive = m.is_emissive() ? 1 : 0;
  d.alpha = m.roughness * m.roughness;
  d.ior = m.ior;
  d.glass_alpha = m.glass_roughness * m.glass_roughness;
  d.kind = is_nonzero(m.glass)                            ? SWELL_KIND_GLASS
           : is_nonzero(m.glossy) || is_nonzero(m.mirror) ? SWELL_KIND_GLOSSY
                                                          : SWELL_KIND_DIFFUSE;
  if (m.metallic_roughness) {
    // No lobes: the kernels evaluate the glTF BSDF from the base colour (`diffuse`), alpha, ior,
    // metallic and transmission, and choose among its strategies themselves
    // (kernels/metallic_roughness.h).
    for (int a = 0; a < 3; ++a) d.glossy[a] = d.mirror[a] = d.glass[a] = 0.0f;
    d.glass_alpha = 0.0f;
    d.kind = SWELL_KIND_METALLIC_ROUGHNESS;
    d.metallic = m.metallic;
    d.transmission = m.transmission;
    d.volume = m.thickness > 0.0f && m.transmission > 0.0f ? 1 : 0;
    for (int a = 0; a < 3; ++a) {
      // A colour of 0 (all absorbed at the distance) is taken as 1e-6, so sigma stays finite.
      d.attenuation[a] =
          d.volume && m.attenuation_distance > 0.0f
              ? -std::log(std::max(m.attenuation_color[a], 1e-6f)) / m.attenuation_distance
              : 0.0f;
    }
    return d;
  }
  // Lobe selection by estimated albedo: each lobe's colour mean (a lobe scales at most that much
  // energy), so a dim lobe is rarely sampled and a black one never.
  const float weight[4] = {mean(m.diffuse), mean(m.glossy), mean(m.mirror), mean(m.glass)};
  float total = weight[0] + weight[1] + weight[2] + weight[3];
  if (total > 0.0f) {
    float running = 0.0f;
    for (int l = 0; l < 4; ++l) {
      running += weight[l];
      // Summed in the order of `total`, so the last present lobe reaches it exactly: 1, whatever
      // the rounding of the division.
      d.lobe_cdf[l] = running == total ? 1.0f : running / total;
    }
  }
  return d;
}

std::vector<::Material> device_materials(const Scene& scene) {
  std::vector<::Material> out;
  for (const SceneMaterial& m : scene.materials) out.push_back(device_material(m));
  if (out.empty()) out.push_back(::Material{});
  return out;
}

Bounds emission_bounds(const Scene& scene, const std::vector<Emitter>& emitters) {
  Bounds box;
  for (const Emitter& e : emitters) {
    if (e.triangle < 0) continue;  // a punctual light: no BSDF ray finds it
    for (const glm::vec3& v : scene.triangles[static_cast<size_t>(e.triangle)].v) box.grow(v);
  }
  if (box.empty()) return box;
  // The bounce rays tested against the box start in the scene, so the rounding of the
  // watertight triangle test and of the slab test is below a few ulps of the scene's largest
  // coordinate M; 2^-16 M is hundreds of times that, and still tiny next to any light.
  Bounds all = scene.bounds();
  float m = 0.0f;
  for (int a = 0; a < 3; ++a) m = std::max({m, std::fabs(all.lo[a]), std::fabs(all.hi[a])});
  glm::vec3 pad(std::ldexp(m, -16));
  box.lo -= pad;
  box.hi += pad;
  return box;
}

double scene_radius(const Scene& scene) {
  Bounds b = scene.bounds();
  return b.empty() ? 1.0 : 0.5 * glm::length(b.extent());
}

double punctual_light_power(const PunctualLight& light, double radius) {
  const double lum = luminance(light.intensity.x, light.intensity.y, light.intensity.z);
  switch (light.type) {
    case PunctualLight::Type::point:
      return 4.0 * kPi * lum;
    case PunctualLight::Type::spot: {
      // pbrt-v4's SpotLight::Phi: full intensity inside the inner cone, half on average between
      // the cones (the smooth falloff is about that), nothing beyond.
      const double ci = std::cos(light.inner_cone), co = std::cos(light.outer_cone);
      return 2.0 * kPi * lum * ((1.0 - ci) + 0.5 * (ci - co));
    }
    case PunctualLight::Type::directional:
      return kPi * radius * radius * lum;
  }
  return 0.0;
}

std::vector<DeltaLight> delta_lights(const Scene& scene) {
  std::vector<DeltaLight> out;
  for (const PunctualLight& l : scene.punctual_lights) {
    DeltaLight d{};
    d.type = l.type == PunctualLight::Type::point  ? SWELL_DELTA_POINT
             : l.type == PunctualLight::Type::spot ? SWELL_DELTA_SPOT
                                                   : SWELL_DELTA_DIRECTIONAL;
    const glm::vec3 direction = glm::normalize(l.direction);
    for (int a = 0; a < 3; ++a) {
      d.position[a] = l.position[a];
      d.direction[a] = l.type == PunctualLight::Type::point ? 0.0f : direction[a];
      d.intensity[a] = l.intensity[a];
    }
    d.angle_scale = 0.0f;
    d.angle_offset = 1.0f;
    if (l.type == PunctualLight::Type::spot) {
      // KHR_lights_punctual's reference implementation, as written in the extension's README.
      const float cos_outer = std::cos(l.outer_cone);
      d.angle_scale = 1.0f / std::max(1e-3f, std::cos(l.inner_cone) - cos_outer);
      d.angle_offset = -cos_outer * d.angle_scale;
    }
    out.push_back(d);
  }
  return out;
}

std::vector<Emitter> build_emitter_table(const Scene& scene,
                                         std::vector<ShadingTriangle>& triangles, float share) {
  std::vector<Emitter> emitters;
  std::vector<double> power;
  const std::vector<EmittedLuminance> emitted = emitted_luminance(scene);
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const Triangle& t = scene.triangles[i];
    const SceneMaterial& m = scene.materials[static_cast<size_t>(t.material)];
    if (!m.is_emissive()) continue;
    double p = static_cast<double>(t.area()) *
               std::max(emitted[static_cast<size_t>(t.material)].of(t), 1e-6);
    Emitter e{};
    e.triangle = static_cast<int>(i);
    e.area = t.area();
    emitters.push_back(e);
    power.push_back(p);
  }
  // The punctual lights after the triangles, by the same measure: a triangle's power pi A L
  // over pi (so the triangles alone keep the numbers they always had).
  const double radius = scene_radius(scene);
  for (size_t i = 0; i < scene.punctual_lights.size(); ++i) {
    Emitter e{};
    e.triangle = SWELL_DELTA_LIGHT_ENTRY(static_cast<int>(i));
    e.area = 1.0f;  // unused
    emitters.push_back(e);
    power.push_back(std::max(punctual_light_power(scene.punctual_lights[i], radius) / kPi, 1e-6));
  }
  double total = 0.0;
  for (double p : power) total += p;
  double running = 0.0;
  for (size_t i = 0; i < emitters.size(); ++i) {
    running += power[i];
    emitters[i].pdf_select = static_cast<float>(share * (power[i] / total));
    emitters[i].cdf = static_cast<float>(running / total);
    if (emitters[i].triangle < 0) continue;
    triangles[static_cast<size_t>(emitters[i].triangle)].light_pdf_area =
        emitters[i].pdf_select / emitters[i].area;
  }
  if (!emitters.empty()) emitters.back().cdf = 1.0f;  // exact, whatever the rounding
  return emitters;
}

namespace {

// The environment sampling density over the texels of `map`, unnormalised: each texel's
// filtered luminance times sin(theta) at its row. Adds the texels' densities to `total` and their
// own luminance times sin(theta) to `integral`.
std::vector<double> environment_density(const TextureImage& map, double& total, double& integral) {
  const int w = map.width, h = map.height;
  auto lum = [&](int x, int y) {
    x = (x + w) % w;              // columns wrap
    y = std::clamp(y, 0, h - 1);  // rows clamp at the poles
    const float* t = &map.rgb[(static_cast<size_t>(y) * w + x) * 3];
    return luminance(t[0], t[1], t[2]);
  };
  // The mean over a texel of the bilinear interpolation of the luminance: 9/16 of the texel, 3/32
  // of each edge neighbour and 1/64 of each corner one (the tent filter integrated over the
  // texel). So every direction where the filtered map has radiance has density.
  std::vector<double> func(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y) {
    double sin_theta = std::sin(kPi * (y + 0.5) / h);
    for (int x = 0; x < w; ++x) {
      double centre = lum(x, y);
      double edges = lum(x - 1, y) + lum(x + 1, y) + lum(x, y - 1) + lum(x, y + 1);
      double corners =
          lum(x - 1, y - 1) + lum(x + 1, y - 1) + lum(x - 1, y + 1) + lum(x + 1, y + 1);
      double f = (9.0 / 16.0 * centre + 3.0 / 32.0 * edges + 1.0 / 64.0 * corners) * sin_theta;
      func[static_cast<size_t>(y) * w + x] = f;
      total += f;
      integral += centre * sin_theta;
    }
  }
  return func;
}

// A black map's density, sin(theta) alone (so it is still sampled), over `func` (w by h texels);
// returns its total.
double uniform_sphere_density(std::vector<double>& func, int w, int h) {
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x)
      func[static_cast<size_t>(y) * w + x] = std::sin(kPi * (y + 0.5) / h);
  }
  double total = 0.0;
  for (double f : func) total += f;
  return total;
}

// Each row's conditional cdf over `func` (w by h texels), into cdf[h + y w ...]; returns the
// rows' sums, for the marginal cdf.
std::vector<double> fill_row_cdfs(const std::vector<double>& func, int w, int h,
                                  std::vector<float>& cdf) {
  std::vector<double> row_sum(h, 0.0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) row_sum[y] += func[static_cast<size_t>(y) * w + x];
    double running = 0.0;
    float* row = &cdf[h + static_cast<size_t>(y) * w];
    for (int x = 0; x < w; ++x) {
      running += func[static_cast<size_t>(y) * w + x];
      // A row with nothing in it is never picked; give it a uniform cdf anyway.
      row[x] = row_sum[y] > 0.0
                   ? (running == row_sum[y] ? 1.0f : static_cast<float>(running / row_sum[y]))
                   : static_cast<float>(x + 1) / w;
    }
  }
  return row_sum;
}

// The rows' (marginal) cdf over their sums, into cdf[0 .. h).
void fill_marginal_cdf(const std::vector<double>& row_sum, std::vector<float>& cdf) {
  const int h = static_cast<int>(row_sum.size());
  double rows_total = 0.0, running = 0.0;
  for (double r : row_sum) rows_total += r;
  for (int y = 0; y < h; ++y) {
    running += row_sum[y];
    cdf[y] = running == rows_total ? 1.0f : static_cast<float>(running / rows_total);
  }
}

}  // namespace

EnvironmentDistribution build_environment_distribution(const TextureImage& map) {
  const int w = map.width, h = map.height;
  double total = 0.0, integral = 0.0;
  std::vector<double> func = environment_density(map, total, integral);
  EnvironmentDistribution d;
  // d(omega) = sin(theta) dtheta dphi over texels of (pi / h) x (2 pi / w).
  d.integral = integral * (kPi / h) * (2.0 * kPi / w);
  if (!(total > 0.0)) total = uniform_sphere_density(func, w, h);  // a black map: by sin(theta)
  const double mean_func = total / (static_cast<double>(w) * h);
  d.pdf_uv.resize(func.size());
  for (size_t i = 0; i < func.size(); ++i) d.pdf_uv[i] = static_cast<float>(func[i] / mean_func);
  // Each cdf sums in the order of its total, so its last entry is exactly 1 (as device_material).
  d.cdf.assign(static_cast<size_t>(h) + static_cast<size_t>(w) * h, 0.0f);
  fill_marginal_cdf(fill_row_cdfs(func, w, h, d.cdf), d.cdf);
  return d;
}

namespace {

template <typename T>
cl::Buffer upload(const DeviceContext& device, const std::vector<T>& data, size_t& bytes) {
  // A zero-sized buffer is invalid in OpenCL; keep one element. The data is copied straight from
  // `data` (no host copy first: the texel buffers are the scene's largest).
  T one{};
  const size_t n = std::max<size_t>(data.size(), 1);
  bytes += n * sizeof(T);
  return cl::Buffer(device.context, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * sizeof(T),
                    const_cast<T*>(data.empty() ? &one : data.data()));
}

// An array built for this device: a CPU device reads it in place, kept in `read_in_place` for as
// long as the buffer lives; another device gets a copy and the array is freed.
template <typename T>
cl::Buffer upload(const DeviceContext& device, std::vector<T>&& data, size_t& bytes,
                  std::vector<std::shared_ptr<const void>>& read_in_place) {
  if (!device.info.is_cpu || data.empty()) {
    const std::vector<T> built = std::move(data);
    return upload(device, built, bytes);
  }
  auto held = std::make_shared<const std::vector<T>>(std::move(data));
  bytes += held->size() * sizeof(T);
  read_in_place.push_back(held);
  return cl::Buffer(device.context, CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR,
                    held->size() * sizeof(T), const_cast<T*>(held->data()));
}

}  // namespace

namespace {

// The environment's power as pbrt-v4 counts an infinite light's: pi r^2 times its radiance
// integrated over the sphere, for a scene of bounding radius r; an area light's is pi A L.
// Light sampling chooses between them by these powers.
float environment_select(const Scene& scene, double env_integral) {
  double area_power = 0.0;
  const std::vector<EmittedLuminance> emitted = emitted_luminance(scene);
  for (const Triangle& t : scene.triangles) {
    const SceneMaterial& m = scene.materials[static_cast<size_t>(t.material)];
    if (m.is_emissive())
      area_power += kPi * t.area() * emitted[static_cast<size_t>(t.material)].of(t);
  }
  const double r = scene_radius(scene);
  for (const PunctualLight& l : scene.punctual_lights) area_power += punctual_light_power(l, r);
  double env_power = kPi * r * r * env_integral;
  if (!(env_power > 0.0)) return area_power > 0.0 ? 0.0f : 1.0f;
  return static_cast<float>(env_power / (env_power + area_power));
}

// Where each texture image begins in the buffer of its form: the float images' texels appended
// to `texel_data` as float4s, the 8-bit images' words counted in `texels8` (upload_texels8 writes
// them from the scene, without a concatenated host copy). For the texture table.
std::vector<int> append_texture_texels(const Scene& scene, std::vector<cl_float4>& texel_data,
                                       size_t& texels8) {
  std::vector<int> image_offset;
  for (const TextureImage& t : scene.textures) {
    if (t.is_8bit()) {
      image_offset.push_back(static_cast<int>(texels8));
      texels8 += t.rgba8.size();
      continue;
    }
    image_offset.push_back(static_cast<int>(texel_data.size()));
    // Alpha enters here, in .w (TextureImage::alpha; 1 where the image has none).
    for (size_t i = 0, p = 0; i + 2 < t.rgb.size(); i += 3, ++p) {
      const float a = p < t.alpha.size() ? t.alpha[p] : 1.0f;
      texel_data.push_back({{t.rgb[i], t.rgb[i + 1], t.rgb[i + 2], a}});
    }
  }
  return image_offset;
}

// The block of the 8-bit images' words when they lie in it as the texel buffer needs them: all
// in one block (pack_texels8), each at its offset; null otherwise.
std::shared_ptr<const uint32_t> packed_texels8(const Scene& scene,
                                               const std::vector<int>& image_offset) {
  std::shared_ptr<const uint32_t> block;
  for (size_t i = 0; i < scene.textures.size(); ++i) {
    const TexelWords& words = scene.textures[i].rgba8;
    if (words.empty()) continue;
    if (!block) block = words.block();
    if (words.block() != block || words.offset() != static_cast<size_t>(image_offset[i])) {
      return nullptr;
    }
  }
  return block;
}

// How the kernels read an image's texels (TextureDesc::format).
int texel_format(const TextureImage& image) {
  if (!image.is_8bit()) return SWELL_TEXELS_FLOAT4;
  const bool srgb = image.encoding == TextureImage::Encoding::srgb;
  switch (image.layout) {
    case TextureImage::Layout8::grey:
      return srgb ? SWELL_TEXELS_GREY_SRGB8 : SWELL_TEXELS_GREY_LINEAR8;
    case TextureImage::Layout8::grey_coverage:
      return srgb ? SWELL_TEXELS_GREY_COVERAGE_SRGB8 : SWELL_TEXELS_GREY_COVERAGE_LINEAR8;
    case TextureImage::Layout8::rgba:
      break;
  }
  return srgb ? SWELL_TEXELS_SRGB8 : SWELL_TEXELS_LINEAR8;
}

// The 8-bit texel buffer: `texels8` words, each 8-bit image's at its offset. A CPU device reads
// the scene's packed block in place (DeviceScene::read_in_place).
cl::Buffer upload_texels8(const DeviceContext& device, const Scene& scene,
                          const std::vector<int>& image_offset, size_t texels8, size_t& bytes,
                          std::vector<std::shared_ptr<const void>>& read_in_place) {
  const size_t n = std::max<size_t>(texels8, 1);
  bytes += n * sizeof(cl_uint);
  if (device.info.is_cpu && texels8 > 0) {
    if (std::shared_ptr<const uint32_t> block = packed_texels8(scene, image_offset)) {
      read_in_place.push_back(block);
      return cl::Buffer(device.context, CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR,
                        texels8 * sizeof(cl_uint), const_cast<uint32_t*>(block.get()));
    }
  }
  cl::Buffer buffer(device.context, CL_MEM_READ_ONLY, n * sizeof(cl_uint));
  for (size_t i = 0; i < scene.textures.size(); ++i) {
    const TextureImage& t = scene.textures[i];
    if (!t.is_8bit()) continue;
    device.queue.enqueueWriteBuffer(buffer, CL_TRUE,
                                    static_cast<size_t>(image_offset[i]) * sizeof(cl_uint),
                                    t.rgba8.size() * sizeof(cl_uint), t.rgba8.data());
  }
  return buffer;
}

// The environment in the frame constants; a map's texels (each with its density p_uv beside its
// colour) are appended to `texel_data`, its cdf goes to `cdf`. Returns the environment's
// luminance integrated over the sphere, for environment_select.
double add_environment(const Environment& env, std::vector<cl_float4>& texel_data,
                       std::vector<float>& cdf, SceneConstants& constants) {
  if (env.kind == Environment::Kind::map) {
    EnvironmentDistribution d = build_environment_distribution(env.image);
    constants.env_kind = SWELL_ENV_MAP;
    constants.env_width = env.image.width;
    constants.env_height = env.image.height;
    constants.env_offset = static_cast<int>(texel_data.size());
    constants.env_radiance = glm::vec3(env.strength);
    for (size_t i = 0; i < d.pdf_uv.size(); ++i) {
      const float* t = &env.image.rgb[i * 3];
      texel_data.push_back({{t[0], t[1], t[2], d.pdf_uv[i]}});
    }
    cdf = std::move(d.cdf);
    return d.integral * env.strength;
  }
  if (env.kind == Environment::Kind::constant) {
    constants.env_kind = SWELL_ENV_CONSTANT;
    constants.env_radiance = env.radiance * env.strength;
    return 4.0 * kPi *
           luminance(constants.env_radiance.x, constants.env_radiance.y, constants.env_radiance.z);
  }
  return 0.0;
}

// The textures and the environment map share one buffer (the kernels index one texel array), so
// it must fit in one allocation.
void check_texel_allocation(const DeviceContext& device, size_t texel_bytes, size_t texture_bytes,
                            size_t environment_bytes) {
  if (texel_bytes > device.info.max_allocation) {
    throw Error("the textures (" + std::to_string(texture_bytes >> 20) +
                " MiB) and the environment map (" + std::to_string(environment_bytes >> 20) +
                " MiB) need one buffer of " + std::to_string(texel_bytes >> 20) +
                " MiB, more than the largest allocation '" + device.info.name + "' allows (" +
                std::to_string(device.info.max_allocation >> 20) +
                " MiB); use smaller textures or map");
  }
}

// The kernels index the 8-bit texels with an int, a grey image's from 4 times its word offset.
void check_texels8_index(size_t texels8) {
  if (texels8 > static_cast<size_t>(std::numeric_limits<int>::max()) / 4) {
    throw Error("the 8-bit textures take " + std::to_string((texels8 * 4) >> 20) +
                " MiB, more than the kernels index (2048 MiB); use smaller textures");
  }
}

// With an environment: how often light sampling picks it, and how long a shadow ray towards it
// must be to leave the scene.
void set_environment_lighting(const Scene& scene, double env_integral, SceneConstants& constants) {
  if (constants.env_kind != SWELL_ENV_NONE) {
    constants.env_select = environment_select(scene, env_integral);
  }
  // Directional lights' shadow rays go as far.
  Bounds b = scene.bounds();
  float diagonal = b.empty() ? 0.0f : glm::length(b.extent());
  // From any point in the bounds, a point this far away is outside them.
  constants.env_shadow_length = 2.0f * diagonal + 1.0f;
}

int device_wrap(TextureSampler::Wrap wrap) {
  switch (wrap) {
    case TextureSampler::Wrap::clamp_to_edge:
      return SWELL_WRAP_CLAMP_TO_EDGE;
    case TextureSampler::Wrap::mirrored_repeat:
      return SWELL_WRAP_MIRRORED_REPEAT;
    case TextureSampler::Wrap::repeat:
      break;
  }
  return SWELL_WRAP_REPEAT;
}

// The texture table: one TextureDesc per distinct slot (image and sampler) the materials use.
class TextureTable {
 public:
  TextureTable(const Scene& scene, const std::vector<int>& image_offset)
      : scene_(scene), image_offset_(image_offset) {}

  // The index of `slot`'s entry, added the first time; -1 for an absent slot.
  int index_of(const TextureSlot& slot) {
    if (!slot.present()) return -1;
    for (size_t i = 0; i < slots_.size(); ++i) {
      if (slots_[i] == slot) return static_cast<int>(i);
    }
    const TextureImage& image = scene_.textures.at(static_cast<size_t>(slot.image));
    const TextureSampler& s = slot.sampler;
    TextureDesc d{};
    d.offset = image_offset_.at(static_cast<size_t>(slot.image));
    d.width = image.width;
    d.height = image.height;
    d.format = texel_format(image);
    d.wrap_s = device_wrap(s.wrap_s);
    d.wrap_t = device_wrap(s.wrap_t);
    d.filter = s.nearest ? SWELL_FILTER_NEAREST : SWELL_FILTER_LINEAR;
    d.texcoord = s.texcoord;
    // Row by row: s = m[0] u + m[1] v + m[2], t = m[3] u + m[4] v + m[5] (GLM: [column][row]).
    for (int c = 0; c < 3; ++c) {
      d.transform[c] = s.transform[c][0];
      d.transform[3 + c] = s.transform[c][1];
    }
    slots_.push_back(slot);
    descs_.push_back(d);
    return static_cast<int>(descs_.size() - 1);
  }
  const std::vector<TextureDesc>& descs() const { return descs_; }

 private:
  const Scene& scene_;
  const std::vector<int>& image_offset_;
  std::vector<TextureSlot> slots_;
  std::vector<TextureDesc> descs_;
};

// Points each textured material at its entries in the texture table; returns the table.
std::vector<TextureDesc> bind_textures(const Scene& scene, const std::vector<int>& image_offset,
                                       std::vector<::Material>& mats, SceneConstants& constants) {
  TextureTable table(scene, image_offset);
  for (size_t i = 0; i < scene.materials.size(); ++i) {
    const SceneMaterial& m = scene.materials[i];
    mats[i].diffuse_texture = table.index_of(m.diffuse_texture);
    mats[i].mr_texture = m.metallic_roughness ? table.index_of(m.metallic_roughness_texture) : -1;
    mats[i].alpha_texture = m.has_cutouts() ? table.index_of(m.alpha_texture) : -1;
    mats[i].emission_texture = m.is_emissive() ? table.index_of(m.emission_texture) : -1;
    // The lobes' textures where their lobe exists: a metallic-roughness material has no glossy
    // lobe, and only it has metallic.
    mats[i].glossy_texture =
        !m.metallic_roughness && is_nonzero(m.glossy) ? table.index_of(m.glossy_texture) : -1;
    mats[i].roughness_texture = m.metallic_roughness ? table.index_of(m.roughness_texture) : -1;
    mats[i].metallic_texture = m.metallic_roughness ? table.index_of(m.metallic_texture) : -1;
    // A normal map, else a height map: a material has one way to perturb its normal.
    mats[i].normal_texture = table.index_of(m.normal_texture);
    mats[i].normal_scale = m.normal_scale;
    mats[i].bump_texture = m.normal_texture.present() ? -1 : table.index_of(m.bump_texture);
    mats[i].bump_scale = m.bump_scale;
  }
  constants.has_textures = !table.descs().empty();
  return table.descs();
}

// Whether a material looks up any texture (its triangles need their texture coordinates).
bool has_texture(const ::Material& m) {
  return m.diffuse_texture >= 0 || m.mr_texture >= 0 || m.alpha_texture >= 0 ||
         m.emission_texture >= 0 || m.glossy_texture >= 0 || m.roughness_texture >= 0 ||
         m.metallic_texture >= 0 || m.normal_texture >= 0 || m.bump_texture >= 0;
}

// Texture coordinates, only for the triangles a texture is looked up on (ShadingTriangle::uvs
// indexes them).
std::vector<TriangleUVs> triangle_uvs(const Scene& scene, const std::vector<::Material>& mats,
                                      std::vector<ShadingTriangle>& tris) {
  std::vector<TriangleUVs> uv_data;
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const Triangle& t = scene.triangles[i];
    const ::Material& m = mats[static_cast<size_t>(t.material)];
    if (!t.has_uvs || !has_texture(m)) continue;
    tris[i].uvs = static_cast<int>(uv_data.size());
    TriangleUVs uv{};
    uv.tangents = -1;  // vertex_tangents sets those of the normal-mapped triangles
    uv.colors = -1;    // triangle_colors sets those of the coloured triangles
    for (int v = 0; v < 3; ++v) {
      uv.uv[2 * v] = t.uv[v].x;
      uv.uv[2 * v + 1] = t.uv[v].y;
      uv.uv[6 + 2 * v] = t.uv1[v].x;
      uv.uv[6 + 2 * v + 1] = t.uv1[v].y;
    }
    uv_data.push_back(uv);
  }
  return uv_data;
}

// The vertex colours of the triangles whose COLOR_0 is not all 1 (Triangle::colored), indexed from
// their TriangleUVs where they have one, else from ShadingTriangle::uvs (SWELL_UVS_COLORS_ONLY).
std::vector<VertexColors> triangle_colors(const Scene& scene, std::vector<ShadingTriangle>& tris,
                                          std::vector<TriangleUVs>& uvs) {
  std::vector<VertexColors> out;
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const Triangle& t = scene.triangles[i];
    if (!t.colored()) continue;
    const int index = static_cast<int>(out.size());
    if (tris[i].uvs >= 0) {
      uvs[static_cast<size_t>(tris[i].uvs)].colors = index;
    } else {
      tris[i].uvs = SWELL_UVS_COLORS_ONLY(index);
    }
    VertexColors c{};
    for (int a = 0; a < 4; ++a) {
      c.c0[a] = t.color[0][a];
      c.c1[a] = t.color[1][a];
      c.c2[a] = t.color[2][a];
    }
    out.push_back(c);
  }
  return out;
}

// The leaf blocks with SWELL_PRIM_CUTOUT set on the triangles of MASK and BLEND materials, whose
// hits traversal tests for alpha (kernels/alpha.h).
std::vector<TriangleBlock> flag_cutouts(std::vector<TriangleBlock> blocks,
                                        const std::vector<ShadingTriangle>& tris,
                                        const std::vector<::Material>& mats) {
  for (TriangleBlock& b : blocks) {
    for (int& prim : b.prim) {
      if (prim < 0) continue;
      const ::Material& m = mats[static_cast<size_t>(tris[static_cast<size_t>(prim)].material)];
      if (m.alpha_mode != SWELL_ALPHA_OPAQUE) prim |= SWELL_PRIM_CUTOUT;
    }
  }
  return blocks;
}

// Whether every triangle's material is SWELL_KIND_DIFFUSE (DeviceScene::all_diffuse).
bool all_triangles_diffuse(const Scene& scene, const std::vector<::Material>& mats) {
  bool all = true;
  for (const Triangle& t : scene.triangles) {
    all = all && mats[static_cast<size_t>(t.material)].kind == SWELL_KIND_DIFFUSE;
  }
  return all;
}

}  // namespace

DeviceScene::DeviceScene(const DeviceContext& device, const Scene& scene, const Bvh& bvh) {
  const auto start = std::chrono::steady_clock::now();
  // The texel buffer: every texture, then the environment map.
  std::vector<cl_float4> texel_data;
  size_t texel8_count = 0;
  const std::vector<int> image_offset = append_texture_texels(scene, texel_data, texel8_count);
  texture_bytes = texel_data.size() * sizeof(cl_float4) + texel8_count * sizeof(cl_uint);
  std::vector<float> cdf;
  const double env_integral = add_environment(scene.environment, texel_data, cdf, constants);
  environment_bytes = texel_data.size() * sizeof(cl_float4) + texel8_count * sizeof(cl_uint) -
                      texture_bytes + cdf.size() * sizeof(float);
  // The larger of the two texel buffers (float4 and 8-bit) is the one that must fit.
  check_texel_allocation(
      device, std::max(texel_data.size() * sizeof(cl_float4), texel8_count * sizeof(cl_uint)),
      texture_bytes, environment_bytes);
  check_texels8_index(texel8_count);
  set_environment_lighting(scene, env_integral, constants);

  std::vector<VertexNormals> vertex_normals;
  std::vector<ShadingTriangle> tris = shading_triangles(scene, &vertex_normals);
  std::vector<Emitter> table = build_emitter_table(scene, tris, 1.0f - constants.env_select);
  constants.num_emitters = static_cast<int>(table.size());
  constants.num_delta_lights = static_cast<int>(scene.punctual_lights.size());
  constants.emission = emission_bounds(scene, table);
  std::vector<::Material> mats = device_materials(scene);
  const std::vector<TextureDesc> texture_table =
      bind_textures(scene, image_offset, mats, constants);
  std::vector<TriangleUVs> uv_data = triangle_uvs(scene, mats, tris);
  std::vector<VertexTangents> tangent_data = vertex_tangents(scene, mats, tris, uv_data);
  std::vector<VertexColors> color_data = triangle_colors(scene, tris, uv_data);
  constants.has_vertex_colors = !color_data.empty();
  all_diffuse = all_triangles_diffuse(scene, mats);
  has_cutouts = false;
  for (const ::Material& m : mats) has_cutouts = has_cutouts || m.alpha_mode != SWELL_ALPHA_OPAQUE;
  std::vector<std::shared_ptr<const void>>& held = read_in_place;
  nodes = upload(device, bvh.nodes, bytes);
  blocks = has_cutouts ? upload(device, flag_cutouts(bvh.blocks, tris, mats), bytes, held)
                       : upload(device, bvh.blocks, bytes);
  materials = upload(device, mats, bytes);
  emitters = upload(device, std::move(table), bytes, held);
  delta_lights = upload(device, swell::delta_lights(scene), bytes);
  triangles = upload(device, std::move(tris), bytes, held);
  normals = upload(device, std::move(vertex_normals), bytes, held);
  uvs = upload(device, std::move(uv_data), bytes, held);
  textures = upload(device, texture_table, bytes);
  tangents = upload(device, std::move(tangent_data), bytes, held);
  vertex_colors = upload(device, std::move(color_data), bytes, held);
  texels = upload(device, std::move(texel_data), bytes, held);
  texels8 = upload_texels8(device, scene, image_offset, texel8_count, bytes, held);
  texel_decode = upload(device, texel_decode_table(), bytes);
  env_cdf = upload(device, std::move(cdf), bytes, held);
  upload_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace swell
