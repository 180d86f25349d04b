#include <cmath>

#include "render/renderer.h"

namespace swell {

FrameConstants make_frame_constants(const RenderSettings& s, const Camera& camera,
                                    const SceneConstants& scene) {
  FrameConstants fc{};
  glm::vec3 forward = glm::normalize(camera.look_at - camera.position);
  glm::vec3 right = glm::normalize(glm::cross(forward, camera.up));
  glm::vec3 up = glm::cross(right, forward);
  float half_height = std::tan(glm::radians(camera.fov_degrees) * 0.5f);
  float half_width = half_height * static_cast<float>(s.width) / static_cast<float>(s.height);
  glm::vec3 horizontal = 2.0f * half_width * right;
  glm::vec3 vertical = 2.0f * half_height * up;
  glm::vec3 top_left = forward - 0.5f * horizontal + 0.5f * vertical;
  for (int a = 0; a < 3; ++a) {
    fc.camera_origin[a] = camera.position[a];
    fc.camera_top_left[a] = top_left[a];
    fc.camera_horizontal[a] = horizontal[a];
    fc.camera_vertical[a] = vertical[a];
  }
  // The settings the kernels read (their rows' FrameConstants column), and what derives from them.
  put_frame_settings(fc, s);
  fc.log2_spp = log2_spp_ceil(s.spp);
  fc.num_emitters = scene.num_emitters;
  fc.num_delta_lights = scene.num_delta_lights;
  fc.env_kind = scene.env_kind;
  fc.env_width = scene.env_width;
  fc.env_height = scene.env_height;
  fc.env_offset = scene.env_offset;
  for (int a = 0; a < 3; ++a) fc.env_radiance[a] = scene.env_radiance[a];
  fc.env_select = scene.env_select;
  fc.env_shadow_length = scene.env_shadow_length;
  fc.has_textures = scene.has_textures ? 1 : 0;
  fc.has_vertex_colors = scene.has_vertex_colors ? 1 : 0;
  fc.has_emission = scene.emission.empty() ? 0 : 1;
  for (int a = 0; a < 3; ++a) {
    fc.emission_lo[a] = fc.has_emission ? scene.emission.lo[a] : 0.0f;
    fc.emission_hi[a] = fc.has_emission ? scene.emission.hi[a] : 0.0f;
  }
  return fc;
}

}  // namespace swell
