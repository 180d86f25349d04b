// libFuzzer target: a glTF 2.0 file (JSON or GLB, told by the GLB magic) through swell's loader:
// the GLB container check, tinygltf's parser (compiled from its header in this build), the
// accessor, node, camera, light and material checks, with no file read beside the input and images
// made up from their bytes. The only acceptable failure is swell::Error (a reported bad input);
// anything else — a crash, a sanitizer report, another exception — is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "bvh/bvh_builder.h"
#include "core/error.h"
#include "scene/gltf_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  swell::Scene scene;
  swell::Warnings warnings;
  swell::GltfOptions options;
  options.read_files = false;
  // An image of fewer than 4 bytes fails to decode; any other is a 2x1 texture.
  options.decode = [](const std::string& name, const unsigned char*, size_t bytes, bool) {
    if (bytes < 4) throw swell::Error(name + ": cannot read image");
    swell::TextureImage t;
    t.path = name;
    t.width = 2;
    t.height = 1;
    t.rgb = {0.5f, 0.5f, 0.5f, 1.0f, 0.25f, 0.0f};
    return t;
  };
  try {
    swell::load_gltf_bytes(input, "fuzz.gltf", "", false, glm::mat4(1.0f), scene, warnings,
                           options);
  } catch (const swell::Error&) {
    return 0;
  }
  // What the device trusts: unit shading normals, finite uvs and positions within the limit, and
  // materials and textures the scene holds.
  for (const swell::Triangle& t : scene.triangles) {
    for (int k = 0; k < 3; ++k) {
      if (!swell::within_coordinate_limit(t.v[k])) __builtin_trap();
      if (t.has_normals && !(std::abs(glm::length(t.n[k]) - 1.0f) < 1e-3f)) __builtin_trap();
      if (t.has_uvs && !(std::isfinite(t.uv[k].x) && std::isfinite(t.uv[k].y))) __builtin_trap();
      if (t.has_uvs && !(std::isfinite(t.uv1[k].x) && std::isfinite(t.uv1[k].y))) __builtin_trap();
    }
    if (t.material < 0 || t.material >= static_cast<int>(scene.materials.size())) __builtin_trap();
  }
  for (const swell::SceneMaterial& m : scene.materials) {
    if (m.diffuse_texture.image < -1 ||
        m.diffuse_texture.image >= static_cast<int>(scene.textures.size())) {
      __builtin_trap();
    }
  }
  for (const swell::PunctualLight& l : scene.punctual_lights) {
    if (swell::punctual_light_problem(l)) __builtin_trap();
  }
  if (scene.triangles.empty() || scene.triangles.size() > 100000) return 0;
  swell::BvhBuildOptions bvh;
  bvh.parallel_threshold = 0;
  try {
    swell::build_bvh(scene.triangles, bvh);
  } catch (const swell::Error&) {
  }
  return 0;
}
