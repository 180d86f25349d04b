// libFuzzer target: OBJ + MTL text through swell's loader (validation, tinyobjloader, the MTL
// mapping and its checks, vn and vt indices, shading normals and uvs, map_Kd textures through an
// image reader that reads no file), then the BVH builder and a few ray
// queries on whatever geometry came out. Input: OBJ text, optionally followed by a NUL byte and MTL
// text. The only acceptable failure is swell::Error (a reported bad input); anything else — a
// crash, a sanitizer report, another exception — is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "bvh/bvh_builder.h"
#include "bvh/ray_queries.h"
#include "core/error.h"
#include "fake_image.h"
#include "scene/obj_loader.h"

using swell::fuzz::fake_image;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string input(reinterpret_cast<const char*>(data), size);
  size_t nul = input.find('\0');
  std::string obj = input.substr(0, nul);
  std::string mtl = nul == std::string::npos ? "" : input.substr(nul + 1);
  swell::Scene scene;
  swell::Warnings warnings;
  try {
    swell::ObjTextureOptions textures;
    textures.read = fake_image;
    textures.read_data = fake_image;
    swell::load_obj_text(obj, {swell::MaterialLibrary{"fuzz.mtl", mtl}}, "fuzz.obj",
                         glm::mat4(1.0f), scene, warnings, textures);
  } catch (const swell::Error&) {
    return 0;
  }
  // Shading normals are unit length where a face has them (the device trusts that).
  for (const swell::Triangle& t : scene.triangles) {
    if (!t.has_normals) continue;
    for (const glm::vec3& n : t.n) {
      if (!(std::abs(glm::length(n) - 1.0f) < 1e-3f)) __builtin_trap();
    }
  }
  // uvs are finite where a face has them, and a material's texture is one the scene holds.
  for (const swell::Triangle& t : scene.triangles) {
    if (!t.has_uvs) continue;
    for (const glm::vec2& uv : t.uv) {
      if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) __builtin_trap();
    }
  }
  for (const swell::SceneMaterial& m : scene.materials) {
    if (m.diffuse_texture.image < -1 ||
        m.diffuse_texture.image >= static_cast<int>(scene.textures.size())) {
      __builtin_trap();
    }
  }
  if (scene.triangles.empty() || scene.triangles.size() > 100000) return 0;
  swell::BvhBuildOptions options;
  options.parallel_threshold = 0;
  swell::Bvh bvh;
  try {
    bvh = swell::build_bvh(scene.triangles, options);
  } catch (const swell::Error&) {
    return 0;
  }
  swell::Bounds b = scene.bounds();
  glm::vec3 c = b.center();
  for (glm::vec3 d : {glm::vec3(1, 0, 0), glm::vec3(0, -1, 0), glm::vec3(0.3f, 0.5f, -0.8f)}) {
    glm::vec3 o = c - d * (glm::length(b.extent()) + 1.0f);
    swell::HostHit h = swell::closest_hit_bvh(bvh, o, d, INFINITY);
    swell::HostHit r = swell::closest_hit_brute_force(scene.triangles, o, d, INFINITY);
    if ((h.prim < 0) != (r.prim < 0) && std::isfinite(glm::length(b.extent()))) {
      // Tolerated only where single precision cannot place the hit (huge or tiny coordinates).
      if (glm::length(b.extent()) < 1e6f && glm::length(b.extent()) > 1e-3f) __builtin_trap();
    }
  }
  return 0;
}
