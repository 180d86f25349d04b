// The scene in device memory: BVH, shading triangles, materials and the light-sampling table.
#pragma once

#include <memory>
#include <vector>

#include "bvh/bvh_builder.h"
#include "cl/device.h"
#include "scene/scene.h"

namespace swell {

// The light-sampling table: every emissive triangle, then every punctual light
// (Scene::punctual_lights, as entries whose triangle is SWELL_DELTA_LIGHT_ENTRY(index)), each
// chosen with probability proportional to its power (luminance-weighted, as pbrt's
// PowerLightSampler): a triangle's pi A L, a punctual light's punctual_light_power, both over pi.
// `share` is the probability that light sampling picks an entry at all (1 - env_select):
// Emitter::pdf_select and ShadingTriangle::light_pdf_area include it, the cdf does not. Also sets
// ShadingTriangle::light_pdf_area for MIS.
std::vector<Emitter> build_emitter_table(const Scene& scene,
                                         std::vector<ShadingTriangle>& triangles,
                                         float share = 1.0f);

// A punctual light's power for light selection, in watts of luminance (docs/sampling.md, "Delta
// lights"): 4 pi I for a point light, pbrt-v4's 2 pi I ((1 - cos inner) + (cos inner - cos
// outer) / 2) for a spot, and E pi r^2 for a directional light, the irradiance over the disc of
// the scene's bounding radius r (scene_radius), as the environment's pi r^2 integral.
double punctual_light_power(const PunctualLight& light, double radius);
// Half the diagonal of the scene's bounds (1 for an empty scene).
double scene_radius(const Scene& scene);
// The punctual lights as the kernels read them (kernel_args.h, delta_lights).
std::vector<DeltaLight> delta_lights(const Scene& scene);

// A box around the emitters' triangles, padded for the kernels' conservative ray test
// (SceneConstants::emission); empty when there are none.
Bounds emission_bounds(const Scene& scene, const std::vector<Emitter>& emitters);

// The triangles as shading reads them; with `normals`, the vertex normals of every triangle that
// is not flat are appended there and indexed by ShadingTriangle::normals.
std::vector<ShadingTriangle> shading_triangles(const Scene& scene,
                                               std::vector<VertexNormals>* normals = nullptr);
::Material device_material(const SceneMaterial& m);
std::vector<::Material> device_materials(const Scene& scene);

// Environment importance sampling's distribution over a lat-long map (kernels/environment.h):
// each texel's density p_uv over [0,1]^2, proportional to its luminance averaged over the texel
// as bilinear filtering spreads it, times sin(theta) at its row; the rows' cdf (height entries),
// then each row's conditional cdf (width entries each), each ending at exactly 1.
struct EnvironmentDistribution {
  std::vector<float> pdf_uv;
  std::vector<float> cdf;
  double integral = 0.0;  // of the luminance over the sphere, in W m^-2 (unscaled by strength)
};
EnvironmentDistribution build_environment_distribution(const TextureImage& map);

// What the frame constants say about the scene: its lights (FrameConstants::num_emitters, env_*)
// and whether it has textures and vertex colours.
struct SceneConstants {
  int num_emitters = 0;      // entries of the light-sampling table
  int num_delta_lights = 0;  // of which punctual lights
  int env_kind = SWELL_ENV_NONE;
  int env_width = 0, env_height = 0, env_offset = 0;
  glm::vec3 env_radiance{0.0f};
  float env_select = 0.0f;  // P(light sampling picks the environment), by power
  float env_shadow_length = 1.0f;
  bool has_textures = false;       // some material has a texture
  bool has_vertex_colors = false;  // some triangle has VertexColors
  // FrameConstants::emission_lo, emission_hi: a padded box around the emissive triangles (empty
  // when nothing emits).
  Bounds emission;
};

struct DeviceScene {
  DeviceScene(const DeviceContext& device, const Scene& scene, const Bvh& bvh);
  cl::Buffer nodes, blocks, triangles, materials, emitters, delta_lights, normals, uvs, textures,
      texels, texels8, texel_decode, env_cdf, tangents, vertex_colors;
  SceneConstants constants;      // what the frame constants say about it
  size_t bytes = 0;              // device memory held by the scene
  size_t texture_bytes = 0;      // of which the textures' texels
  size_t environment_bytes = 0;  // and the environment map's texels and distribution
  // Every triangle's material is SWELL_KIND_DIFFUSE: the wavefront needs no sort by material.
  bool all_diffuse = true;
  // Some material is MASK or BLEND: the program is built with SWELL_ALPHA_TEST, its triangles
  // carry SWELL_PRIM_CUTOUT, and the wavefront runs intersect_sorted and shadow_cutouts.
  bool has_cutouts = false;
  double upload_s = 0.0;  // building and uploading it (RenderStats::setup_s counts it)
  // On a CPU device, the host arrays its buffers read in place (CL_MEM_USE_HOST_PTR) instead of
  // holding copies: the scene's packed 8-bit texels (pack_texels8) and the arrays built for it
  // here. The device's memory is the host's, so a copy would only double it.
  std::vector<std::shared_ptr<const void>> read_in_place;
};

}  // namespace swell
