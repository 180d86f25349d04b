// The glTF 2.0 loader (scene/gltf_loader.h) on files written here, by hand, one feature each: every
// accessor kind, node transforms, data URIs and the GLB BIN chunk, sparse accessors, cameras,
// lights, extensions and the errors; and against tinygltf's own view of the shared samples.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file.h"
#include "image/image_io.h"
#include "scene/gltf_loader.h"
#include "scene/scene_file.h"
#include "scene/texture.h"
#include "support/test_support.h"

namespace {

using nlohmann::json;
using swell::Error;
using swell::GltfContents;
using swell::Scene;
using swell::Triangle;
using swell::Warnings;

std::string base64(const std::string& in) {
  static const char* const k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += k[(v >> s) & 63];
  }
  if (i + 1 == in.size()) {
    const uint32_t v = uint8_t(in[i]) << 16;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

// A glTF document under construction: one buffer, views and accessors appended.
struct Builder {
  std::string bin;
  json doc = {
      {"asset", {{"version", "2.0"}}}, {"scenes", json::array({{{"nodes", json::array()}}})},
      {"nodes", json::array()},        {"meshes", json::array()},
      {"bufferViews", json::array()},  {"accessors", json::array()}};

  template <class T>
  int view(const std::vector<T>& values, size_t stride = 0) {
    while (bin.size() % 4) bin += '\0';
    json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", values.size() * sizeof(T)}};
    if (stride) v["byteStride"] = stride;
    bin.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
    doc["bufferViews"].push_back(v);
    return static_cast<int>(doc["bufferViews"].size() - 1);
  }
  int accessor(int view, int component_type, size_t count, const char* type,
               bool normalized = false, size_t offset = 0) {
    json a = {{"componentType", component_type}, {"count", count}, {"type", type}};
    if (view >= 0) a["bufferView"] = view;
    if (offset) a["byteOffset"] = offset;
    if (normalized) a["normalized"] = true;
    doc["accessors"].push_back(a);
    return static_cast<int>(doc["accessors"].size() - 1);
  }
  int mesh(json attributes, int indices = -1, int material = -1, int mode = -1) {
    json p = {{"attributes", attributes}};
    if (indices >= 0) p["indices"] = indices;
    if (material >= 0) p["material"] = material;
    if (mode >= 0) p["mode"] = mode;
    doc["meshes"].push_back({{"primitives", json::array({p})}});
    return static_cast<int>(doc["meshes"].size() - 1);
  }
  int node(json n, bool root = true) {
    doc["nodes"].push_back(n);
    const int i = static_cast<int>(doc["nodes"].size() - 1);
    if (root) doc["scenes"][0]["nodes"].push_back(i);
    return i;
  }
  // The document with its buffer as a data URI.
  std::string gltf() const {
    json d = doc;
    d["buffers"] = json::array({{{"byteLength", bin.size()},
                                 {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    return d.dump();
  }
  // The same as a GLB with the buffer in its BIN chunk.
  std::string glb() const {
    json d = doc;
    d["buffers"] = json::array({{{"byteLength", bin.size()}}});
    std::string j = d.dump();
    while (j.size() % 4) j += ' ';
    std::string b = bin;
    while (b.size() % 4) b += '\0';
    auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
    std::string body = u32(uint32_t(j.size())) + u32(0x4E4F534A) + j + u32(uint32_t(b.size())) +
                       u32(0x004E4942) + b;
    return "glTF" + u32(2) + u32(uint32_t(12 + body.size())) + body;
  }
};

// A unit right triangle in z = 0, counter-clockwise seen from +z.
const std::vector<float> kTriangle = {0, 0, 0, 1, 0, 0, 0, 1, 0};

Builder one_triangle() {
  Builder b;
  const int pos = b.accessor(b.view(kTriangle), 5126, 3, "VEC3");
  b.node({{"mesh", b.mesh({{"POSITION", pos}})}});
  return b;
}

GltfContents load(const std::string& bytes, Scene& scene, Warnings& warnings,
                  const glm::mat4& transform = glm::mat4(1.0f), bool binary = false) {
  return swell::load_gltf_bytes(bytes, "test.gltf", "", binary, transform, scene, warnings);
}

std::string error_of(const std::string& bytes) {
  Scene scene;
  Warnings w;
  try {
    load(bytes, scene, w);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

glm::vec3 geometric_normal(const Triangle& t) {
  return glm::normalize(glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]));
}

bool contains(const std::vector<std::string>& messages, const std::string& fragment) {
  for (const std::string& m : messages) {
    if (m.find(fragment) != std::string::npos) return true;
  }
  return false;
}

TEST(GltfLoader, ReadsATriangleFromADataUriAndFromTheGlbBinChunk) {
  const Builder b = one_triangle();
  for (bool binary : {false, true}) {
    Scene scene;
    Warnings w;
    load(binary ? b.glb() : b.gltf(), scene, w, glm::mat4(1.0f), binary);
    ASSERT_EQ(scene.triangles.size(), 1u);
    EXPECT_EQ(scene.triangles[0].v[1], glm::vec3(1, 0, 0));
    EXPECT_EQ(scene.triangles[0].v[2], glm::vec3(0, 1, 0));
    EXPECT_FALSE(scene.triangles[0].has_normals);
    EXPECT_FALSE(scene.triangles[0].has_uvs);
  }
}

// Every component type an attribute may have, normalised as glTF 2.0 section 3.11 says, and every
// index type, with and without an index accessor.
TEST(GltfLoader, ReadsEveryAccessorKind) {
  Builder b;
  const int pos =
      b.accessor(b.view(std::vector<float>{0, 0, 0, 2, 0, 0, 0, 2, 0, 2, 2, 0}), 5126, 4, "VEC3");
  const int nrm = b.accessor(
      b.view(std::vector<int8_t>{0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0}, 4), 5120,
      4, "VEC3", true);
  const int uv8 = b.accessor(b.view(std::vector<uint8_t>{0, 0, 255, 0, 0, 255, 255, 255}), 5121, 4,
                             "VEC2", true);
  const int uv16 = b.accessor(b.view(std::vector<uint16_t>{0, 0, 65535, 0, 0, 65535, 65535, 65535}),
                              5123, 4, "VEC2", true);
  const int col =
      b.accessor(b.view(std::vector<uint16_t>{65535, 0, 0, 65535, 0, 65535, 0, 65535, 0, 0, 65535,
                                              65535, 32768, 32768, 32768, 65535}),
                 5123, 4, "VEC4", true);
  const int tan =
      b.accessor(b.view(std::vector<float>{1, 0, 0, -1, 1, 0, 0, -1, 1, 0, 0, -1, 1, 0, 0, -1}),
                 5126, 4, "VEC4");
  const int i8 = b.accessor(b.view(std::vector<uint8_t>{0, 1, 2, 2, 1, 3}), 5121, 6, "SCALAR");
  const int i16 = b.accessor(b.view(std::vector<uint16_t>{0, 1, 2, 2, 1, 3}), 5123, 6, "SCALAR");
  const int i32 = b.accessor(b.view(std::vector<uint32_t>{0, 1, 2, 2, 1, 3}), 5125, 6, "SCALAR");
  const json attrs = {
      {"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv8}, {"COLOR_0", col}, {"TANGENT", tan}};
  for (int indices : {i8, i16, i32}) b.node({{"mesh", b.mesh(attrs, indices)}});
  json attrs16 = attrs;
  attrs16["TEXCOORD_0"] = uv16;
  b.node({{"mesh", b.mesh(attrs16, i16)}});
  // Not indexed: the four vertices in order, one triangle (the fourth vertex is left over).
  b.node({{"mesh", b.mesh(attrs)}});
  Scene scene;
  Warnings w;
  load(b.gltf(), scene, w);
  ASSERT_EQ(scene.triangles.size(), 4u * 2 + 1);
  for (const Triangle& t : scene.triangles) {
    ASSERT_TRUE(t.has_normals && t.has_uvs && t.has_colors && t.has_tangents);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(t.n[k], glm::vec3(0, 0, 1));
      // glTF uv (u, v) is swell's (u, 1 - v): the vertex at (2, 0) has glTF uv (1, 0).
      EXPECT_FLOAT_EQ(t.uv[k].x, t.v[k].x / 2);
      EXPECT_FLOAT_EQ(t.uv[k].y, 1.0f - t.v[k].y / 2);
      EXPECT_EQ(t.tangent[k], glm::vec4(1, 0, 0, -1));
    }
  }
  EXPECT_EQ(scene.triangles[0].color[0], glm::vec4(1, 0, 0, 1));
  EXPECT_NEAR(scene.triangles[3].color[2].x, 32768.0 / 65535.0, 1e-6);
  // COLOR_0 multiplies the base colour in the kernels (tests/vertex_color_test.cpp): no warning.
  EXPECT_FALSE(contains(w.messages, "COLOR_0"));
}

// Float COLOR_0 outside [0, 1] is clamped, as the factors it multiplies are, with one warning
// naming the primitive; a VEC3 colour has alpha 1.
TEST(GltfLoader, ClampsFloatColorsOutsideTheUnitRange) {
  Builder b;
  const int pos = b.accessor(b.view(kTriangle), 5126, 3, "VEC3");
  const int col =
      b.accessor(b.view(std::vector<float>{1.5f, 0.25f, -0.5f, 0.5f, 0.5f, 0.5f, 0.0f, 1.0f, 2.0f}),
                 5126, 3, "VEC3");
  b.node({{"mesh", b.mesh({{"POSITION", pos}, {"COLOR_0", col}})}});
  Scene scene;
  Warnings w;
  load(b.gltf(), scene, w);
  ASSERT_EQ(scene.triangles.size(), 1u);
  EXPECT_EQ(scene.triangles[0].color[0], glm::vec4(1.0f, 0.25f, 0.0f, 1.0f));
  EXPECT_EQ(scene.triangles[0].color[1], glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
  EXPECT_EQ(scene.triangles[0].color[2], glm::vec4(0.0f, 1.0f, 1.0f, 1.0f));
  EXPECT_TRUE(contains(w.messages, "/meshes/0/primitives/0: COLOR_0 outside [0, 1] is clamped"));
  EXPECT_EQ(w.messages.size(), 1u);
}

// Interleaved attributes: one buffer view with a byteStride, accessors at offsets in it.
TEST(GltfLoader, ReadsInterleavedAttributesWithByteStride) {
  Builder b;
  // position (12 bytes), uv (8 bytes), 4 bytes of padding: a 24-byte stride.
  const std::vector<float> data = {0,     0,    0, 0.25f, 0.5f, 9, 1,     0,    0,
                                   0.75f, 0.5f, 9, 0,     1,    0, 0.25f, 1.0f, 9};
  const int v = b.view(data, 24);
  const int pos = b.accessor(v, 5126, 3, "VEC3");
  const int uv = b.accessor(v, 5126, 3, "VEC2", false, 12);
  b.node({{"mesh", b.mesh({{"POSITION", pos}, {"TEXCOORD_0", uv}})}});
  Scene scene;
  Warnings w;
  load(b.gltf(), scene, w);
  ASSERT_EQ(scene.triangles.size(), 1u);
  EXPECT_EQ(scene.triangles[0].v[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(scene.triangles[0].uv[1], glm::vec2(0.75f, 0.5f));
  EXPECT_EQ(scene.triangles[0].uv[2], glm::vec2(0.25f, 0.0f));
}

// Sparse accessors (section 3.6.2.3), on a buffer view and on zeros (no bufferView).
TEST(GltfLoader, SubstitutesSparseValues) {
  for (bool on_zeros : {false, true}) {
    Builder b;
    const int base = on_zeros ? -1 : b.view(std::vector<float>{0, 0, 0, 5, 5, 5, 0, 1, 0});
    const int idx = b.view(std::vector<uint8_t>{1, 2});
    const int val = b.view(std::vector<float>{1, 0, 0, 0, 1, 0});
    const int pos = b.accessor(base, 5126, 3, "VEC3");
    b.doc["accessors"][pos]["sparse"] = {
        {"count", 2},
        {"indices", {{"bufferView", idx}, {"componentType", 5121}}},
        {"values", {{"bufferView", val}}}};
    b.node({{"mesh", b.mesh({{"POSITION", pos}})}});
    Scene scene;
    Warnings w;
    load(b.gltf(), scene, w);
    ASSERT_EQ(scene.triangles.size(), 1u) << on_zeros;
    EXPECT_EQ(scene.triangles[0].v[0], glm::vec3(0, 0, 0));
    EXPECT_EQ(scene.triangles[0].v[1], glm::vec3(1, 0, 0));
    EXPECT_EQ(scene.triangles[0].v[2], glm::vec3(0, 1, 0));
  }
}

// matrix, TRS and a hierarchy, with the scene file's transform on top.
TEST(GltfLoader, AppliesNodeTransformsAndTheCallersOnTop) {
  Builder b;
  const int pos = b.accessor(b.view(kTriangle), 5126, 3, "VEC3");
  const int mesh = b.mesh({{"POSITION", pos}});
  const int child = b.node({{"mesh", mesh}, {"scale", {2, 2, 2}}}, false);
  // A quarter turn about z (quaternion x, y, z, w), then a translation by (10, 0, 0).
  const double h = std::sqrt(0.5);
  b.node({{"translation", {10, 0, 0}}, {"rotation", {0, 0, h, h}}, {"children", {child}}});
  // A column-major matrix translating by (0, 0, 5).
  b.node({{"mesh", mesh}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1}}});
  Scene scene;
  Warnings w;
  glm::mat4 on_top(1.0f);
  on_top[3] = glm::vec4(0, 100, 0, 1);
  const GltfContents c = load(b.gltf(), scene, w, on_top);
  ASSERT_EQ(scene.triangles.size(), 2u);
  const Triangle& t = scene.triangles[0];
  // (1, 0, 0) scaled by 2 is (2, 0, 0), turned to (0, 2, 0), moved to (10, 2, 0), then (10, 102,
  // 0).
  EXPECT_NEAR(t.v[1].x, 10, 1e-5);
  EXPECT_NEAR(t.v[1].y, 102, 1e-5);
  EXPECT_NEAR(t.v[2].x, 8, 1e-5);
  EXPECT_NEAR(t.v[2].y, 100, 1e-5);
  EXPECT_EQ(scene.triangles[1].v[1], glm::vec3(1, 100, 5));
  // The mesh placed twice is flattened into a copy, and the summary says so.
  EXPECT_EQ(c.flattened_copies, 1u);
  ASSERT_EQ(scene.notes.size(), 1u);
  EXPECT_NE(scene.notes[0].find("flattened"), std::string::npos);
}

// A mirroring node keeps the face's orientation (scene.h's rule for OBJ transforms).
TEST(GltfLoader, NegativeDeterminantKeepsTheOrientation) {
  Builder b;
  const int pos = b.accessor(b.view(kTriangle), 5126, 3, "VEC3");
  const int nrm =
      b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1}), 5126, 3, "VEC3");
  b.node({{"mesh", b.mesh({{"POSITION", pos}, {"NORMAL", nrm}})}, {"scale", {-1, 1, 1}}});
  Scene scene;
  Warnings w;
  load(b.gltf(), scene, w);
  ASSERT_EQ(scene.triangles.size(), 1u);
  const Triangle& t = scene.triangles[0];
  EXPECT_GT(geometric_normal(t).z, 0.99f);
  EXPECT_EQ(t.n[0], glm::vec3(0, 0, 1));
  EXPECT_EQ(t.v[2], glm::vec3(-1, 0, 0));  // corners 1 and 2 swapped
}

TEST(GltfLoader, ReadsTrianglesStripsAndFansAndSkipsOtherModesNamingTheMesh) {
  Builder b;
  const int pos =
      b.accessor(b.view(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}), 5126, 4, "VEC3");
  b.node({{"mesh", b.mesh({{"POSITION", pos}}, -1, -1, 5)}});  // strip: 2 triangles
  // The fan's vertices go round its first.
  const int ring =
      b.accessor(b.view(std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}), 5126, 4, "VEC3");
  b.node({{"mesh", b.mesh({{"POSITION", ring}}, -1, -1, 6)}});  // fan: 2 triangles
  const int lines = b.mesh({{"POSITION", pos}}, -1, -1, 1);
  b.doc["meshes"][lines]["name"] = "wires";
  b.node({{"mesh", lines}});
  Scene scene;
  Warnings w;
  load(b.gltf(), scene, w);
  ASSERT_EQ(scene.triangles.size(), 4u);
  // Every strip and fan triangle winds as the first: facing +z.
  for (const Triangle& t : scene.triangles) EXPECT_GT(geometric_normal(t).z, 0.99f);
  EXPECT_TRUE(contains(w.messages, "mesh /meshes/2 'wires' draws lines, not triangles: skipped"));
}

// Materials as the metallic-roughness material (base colour, factors, ior, transmission, emission);
// KHR_texture_transform and texCoord go to the texture's sampler; the triangles keep TEXCOORD_0 and
// TEXCOORD_1.
TEST(GltfLoader, MapsMaterialsAndTransformsTextureCoordinates) {
  Builder b;
  const int pos = b.accessor(b.view(kTriangle), 5126, 3, "VEC3");
  const int uv0 = b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1}), 5126, 3, "VEC2");
  const int uv1 = b.accessor(b.view(std::vector<float>{0, 0, 0.5f, 0, 0, 0.5f}), 5126, 3, "VEC2");
  b.doc["materials"] = json::array(
      {{{"name", "red"},
        {"pbrMetallicRoughness",
         {{"baseColorFactor", {0.8, 0.1, 0.1, 1}},
          {"metallicFactor", 0},
          {"baseColorTexture",
           {{"index", 0},
            {"texCoord", 1},
            {"extensions",
             {{"KHR_texture_transform", {{"offset", {0.5, 0}}, {"scale", {2, 2}}}}}}}}}},
        {"emissiveFactor", {1, 0.5, 0}},
        {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}}}},
       {{"name", "glassy"},
        {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 1}}, {"roughnessFactor", 0.2}}},
        {"extensions",
         {{"KHR_materials_transmission", {{"transmissionFactor", 1}}},
          {"KHR_materials_ior", {{"ior", 1.33}}},
          {"KHR_materials_volume",
           {{"thicknessFactor", 0.5},
            {"attenuationColor", {0.5, 0.25, 1}},
            {"attenuationDistance", 2}}}}}}});
  // A 1x1 PNG is not needed: the test decoder makes the texture up.
  b.doc["textures"] = json::array({{{"source", 0}}});
  b.doc["images"] = json::array({{{"uri", "data:image/png;base64,iVBORw0KGgo="}}});
  b.node({{"mesh", b.mesh({{"POSITION", pos}, {"TEXCOORD_0", uv0}, {"TEXCOORD_1", uv1}}, -1, 0)}});
  b.node({{"mesh", b.mesh({{"POSITION", pos}}, -1, 1)}});
  Scene scene;
  Warnings w;
  swell::GltfOptions options;
  options.decode = [](const std::string& name, const unsigned char*, size_t, bool) {
    swell::TextureImage t;
    t.path = name;
    t.width = 1;
    t.height = 1;
    t.rgb = {0.5f, 0.5f, 0.5f};
    return t;
  };
  const GltfContents c =
      swell::load_gltf_bytes(b.gltf(), "m.gltf", "", false, glm::mat4(1.0f), scene, w, options);
  ASSERT_EQ(scene.triangles.size(), 2u);
  const swell::SceneMaterial& red = scene.materials[scene.triangles[0].material];
  EXPECT_EQ(red.name, "red");
  EXPECT_EQ(red.diffuse, glm::vec3(0.8f, 0.1f, 0.1f));
  EXPECT_EQ(red.emission, glm::vec3(4, 2, 0));
  EXPECT_EQ(red.diffuse_texture.image, 0);
  ASSERT_EQ(scene.textures.size(), 1u);
  // The triangles keep both sets as the file has them, in OBJ's convention (v = 1 - v)...
  EXPECT_EQ(scene.triangles[0].uv[1], glm::vec2(1.0f, 1.0f));
  EXPECT_EQ(scene.triangles[0].uv1[1], glm::vec2(0.5f, 1.0f));
  EXPECT_EQ(scene.triangles[0].uv1[2], glm::vec2(0.0f, 0.5f));
  // ...and the texture reads set 1 through the extension's transform after OBJ's flip:
  // (u, v) -> (u, 1 - v) -> scaled by 2, offset by (0.5, 0): s = 2 u + 0.5, t = 2 - 2 v.
  const swell::TextureSampler& ts = red.diffuse_texture.sampler;
  EXPECT_EQ(ts.texcoord, 1);
  EXPECT_EQ(ts.transform[0], glm::vec2(2.0f, 0.0f));
  EXPECT_EQ(ts.transform[1], glm::vec2(0.0f, -2.0f));
  EXPECT_EQ(ts.transform[2], glm::vec2(0.5f, 2.0f));
  // TEXCOORD_1 (0.5, 0) of vertex 1 is image position (1.5, 0), as the extension's formula says.
  const glm::vec2 st = ts.transform * glm::vec3(scene.triangles[0].uv1[1], 1.0f);
  EXPECT_FLOAT_EQ(st.x, 1.5f);
  EXPECT_FLOAT_EQ(st.y, 0.0f);
  EXPECT_EQ(ts.wrap_s, swell::TextureSampler::Wrap::repeat);  // no sampler: repeat, bilinear
  EXPECT_FALSE(ts.nearest);
  EXPECT_TRUE(red.metallic_roughness);
  EXPECT_EQ(red.metallic, 0.0f);
  EXPECT_EQ(red.roughness, 1.0f);  // roughnessFactor's default
  const swell::SceneMaterial& glass = scene.materials[scene.triangles[1].material];
  EXPECT_TRUE(glass.metallic_roughness);
  EXPECT_EQ(glass.diffuse, glm::vec3(1));
  EXPECT_EQ(glass.metallic, 1.0f);  // metallicFactor's default
  EXPECT_FLOAT_EQ(glass.roughness, 0.2f);
  EXPECT_FLOAT_EQ(glass.ior, 1.33f);
  EXPECT_FLOAT_EQ(glass.transmission, 1.0f);
  EXPECT_FLOAT_EQ(glass.thickness, 0.5f);  // KHR_materials_volume: a closed volume
  EXPECT_EQ(glass.attenuation_color, glm::vec3(0.5f, 0.25f, 1.0f));
  EXPECT_FLOAT_EQ(glass.attenuation_distance, 2.0f);
  EXPECT_EQ(glass.metallic_roughness_texture.image, -1);
  ASSERT_EQ(c.materials.size(), 2u);
  EXPECT_FLOAT_EQ(c.materials[1].transmission, 1.0f);
}

// A texture's sampler (section 5.26): wrap modes and the magnification filter, for the base colour
// and the metallic-roughness texture each; KHR_texture_transform's rotation composes with OBJ's
// flip. A wrap mode or filter outside the specification's values is an error naming its pointer.
TEST(GltfLoader, ReadsSamplersAndTextureTransformsIntoEachSlot) {
  auto build = [](json sampler) {
    Builder b;
    const int pos = b.accessor(b.view(kTriangle), 5126, 3, "VEC3");
    const int uv0 = b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1}), 5126, 3, "VEC2");
    b.doc["materials"] =
        json::array({{{"pbrMetallicRoughness",
                       {{"baseColorTexture", {{"index", 0}}},
                        {"metallicRoughnessTexture",
                         {{"index", 1},
                          {"extensions",
                           {{"KHR_texture_transform",
                             {{"rotation", 1.5707963267948966}, {"offset", {0, 1}}}}}}}}}}}});
    b.doc["samplers"] = json::array({sampler, {{"wrapS", 10497}, {"wrapT", 33071}}});
    b.doc["textures"] =
        json::array({{{"source", 0}, {"sampler", 0}}, {{"source", 0}, {"sampler", 1}}});
    b.doc["images"] = json::array({{{"uri", "data:image/png;base64,iVBORw0KGgo="}}});
    b.node({{"mesh", b.mesh({{"POSITION", pos}, {"TEXCOORD_0", uv0}}, -1, 0)}});
    return b.gltf();
  };
  swell::GltfOptions options;
  options.decode = [](const std::string& name, const unsigned char*, size_t, bool) {
    swell::TextureImage t;
    t.path = name;
    t.width = 1;
    t.height = 1;
    t.rgb = {0.5f, 0.5f, 0.5f};
    return t;
  };
  Scene scene;
  Warnings w;
  swell::load_gltf_bytes(
      build({{"wrapS", 33071}, {"wrapT", 33648}, {"magFilter", 9728}, {"minFilter", 9987}}),
      "m.gltf", "", false, glm::mat4(1.0f), scene, w, options);
  using Wrap = swell::TextureSampler::Wrap;
  const swell::SceneMaterial& m = scene.materials[scene.triangles[0].material];
  EXPECT_EQ(m.diffuse_texture.sampler.wrap_s, Wrap::clamp_to_edge);
  EXPECT_EQ(m.diffuse_texture.sampler.wrap_t, Wrap::mirrored_repeat);
  EXPECT_TRUE(m.diffuse_texture.sampler.nearest);
  // No transform: the plain mapping s = u, t = 1 - v.
  EXPECT_EQ(m.diffuse_texture.sampler.transform, swell::TextureSampler{}.transform);
  const swell::TextureSampler& mr = m.metallic_roughness_texture.sampler;
  EXPECT_EQ(mr.wrap_s, Wrap::repeat);
  EXPECT_EQ(mr.wrap_t, Wrap::clamp_to_edge);
  EXPECT_FALSE(mr.nearest);
  // Rotation by pi/2 and offset (0, 1), the extension's example (without its scale): glTF uv
  // (u, v) goes to (v, 1 - u). Triangle coordinates are (u, 1 - v), so (u, w) reads (1 - w, 1 - u).
  for (const glm::vec2 uw :
       {glm::vec2(0.0f, 0.0f), glm::vec2(0.25f, 0.5f), glm::vec2(1.0f, 0.75f)}) {
    const glm::vec2 st = mr.transform * glm::vec3(uw, 1.0f);
    EXPECT_NEAR(st.x, 1.0f - uw.y, 1e-6f);
    EXPECT_NEAR(st.y, 1.0f - uw.x, 1e-6f);
  }
  // Two samplers make two slots of one image (the device's texture table dedups by slot).
  EXPECT_EQ(scene.textures.size(), 2u);  // colour and data decodes of the one image

  EXPECT_NE(error_of(build({{"wrapS", 12345}})).find("/samplers/0/wrapS: is 12345"),
            std::string::npos)
      << error_of(build({{"wrapS", 12345}}));
  EXPECT_NE(error_of(build({{"magFilter", 9987}})).find("/samplers/0/magFilter"),
            std::string::npos);
}

// The metallic-roughness texture is data (section 3.9.2: linear), the base colour sRGB: one image
// named by both becomes two textures, decoded each way.
TEST(GltfLoader, MetallicRoughnessTextureIsReadAsData) {
  Builder b;
  const int pos = b.accessor(b.view(kTriangle), 5126, 3, "VEC3");
  const int uv0 = b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1}), 5126, 3, "VEC2");
  b.doc["materials"] = json::array(
      {{{"pbrMetallicRoughness",
         {{"baseColorTexture", {{"index", 0}}}, {"metallicRoughnessTexture", {{"index", 0}}}}}}});
  b.doc["textures"] = json::array({{{"source", 0}}});
  b.doc["images"] = json::array({{{"uri", "data:image/png;base64,iVBORw0KGgo="}}});
  b.node({{"mesh", b.mesh({{"POSITION", pos}, {"TEXCOORD_0", uv0}}, -1, 0)}});
  Scene scene;
  Warnings w;
  swell::GltfOptions options;
  options.decode = [](const std::string& name, const unsigned char*, size_t, bool srgb) {
    swell::TextureImage t;
    t.path = name;
    t.width = 1;
    t.height = 1;
    t.rgb.assign(3, srgb ? 0.25f : 0.75f);
    return t;
  };
  swell::load_gltf_bytes(b.gltf(), "m.gltf", "", false, glm::mat4(1.0f), scene, w, options);
  const swell::SceneMaterial& m = scene.materials[scene.triangles[0].material];
  ASSERT_EQ(scene.textures.size(), 2u);
  ASSERT_GE(m.diffuse_texture.image, 0);
  ASSERT_GE(m.metallic_roughness_texture.image, 0);
  EXPECT_EQ(scene.textures[static_cast<size_t>(m.diffuse_texture.image)].rgb[0], 0.25f);
  EXPECT_EQ(scene.textures[static_cast<size_t>(m.metallic_roughness_texture.image)].rgb[0], 0.75f);
}

// The emissive texture is read as sRGB colour and multiplies emissiveFactor x strength; without
// emission (emissiveFactor's default 0) it is not read. No warning either way.
TEST(GltfLoader, EmissiveTextureIsReadAsColourWhereTheMaterialEmits) {
  Builder b;
  const int pos = b.accessor(b.view(kTriangle), 5126, 3, "VEC3");
  const int uv0 = b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1}), 5126, 3, "VEC2");
  b.doc["materials"] = json::array(
      {{{"emissiveFactor", {1, 0.5, 0.25}},
        {"emissiveTexture", {{"index", 0}}},
        {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4}}}}}},
       {{"emissiveTexture", {{"index", 0}}}}});
  b.doc["extensionsUsed"] = json::array({"KHR_materials_emissive_strength"});
  b.doc["textures"] = json::array({{{"source", 0}}});
  b.doc["images"] = json::array({{{"uri", "data:image/png;base64,iVBORw0KGgo="}}});
  b.node({{"mesh", b.mesh({{"POSITION", pos}, {"TEXCOORD_0", uv0}}, -1, 0)}});
  b.node({{"mesh", b.mesh({{"POSITION", pos}, {"TEXCOORD_0", uv0}}, -1, 1)}});
  Scene scene;
  Warnings w;
  swell::GltfOptions options;
  options.decode = [](const std::string& name, const unsigned char*, size_t, bool srgb) {
    swell::TextureImage t;
    t.path = name;
    t.width = 1;
    t.height = 1;
    t.rgb.assign(3, srgb ? 0.25f : 0.75f);
    return t;
  };
  swell::load_gltf_bytes(b.gltf(), "m.gltf", "", false, glm::mat4(1.0f), scene, w, options);
  ASSERT_EQ(scene.triangles.size(), 2u);
  const swell::SceneMaterial& glow = scene.materials[scene.triangles[0].material];
  const swell::SceneMaterial& dark = scene.materials[scene.triangles[1].material];
  EXPECT_EQ(glow.emission, glm::vec3(4.0f, 2.0f, 1.0f));
  ASSERT_GE(glow.emission_texture.image, 0);
  EXPECT_EQ(scene.textures[static_cast<size_t>(glow.emission_texture.image)].rgb[0], 0.25f);
  EXPECT_FALSE(dark.is_emissive());
  EXPECT_FALSE(dark.emission_texture.present());
  for (const std::string& m : w.messages) EXPECT_EQ(m.find("emissive"), std::string::npos) << m;
}

TEST(GltfLoader, ReadsCamerasWithTheirNodesTransform) {
  Builder b = one_triangle();
  b.doc["cameras"] =
      json::array({{{"type", "perspective"},
                    {"name", "front"},
                    {"perspective", {{"yfov", 0.5}, {"znear", 0.1}}}},
                   {{"type", "orthographic"},
                    {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.1}, {"zfar", 9}}}}});
  // Turned a quarter about y: the camera's -z looks along -x.
  const double h = std::sqrt(0.5);
  b.node({{"camera", 0}, {"translation", {5, 0, 0}}, {"rotation", {0, h, 0, h}}});
  b.node({{"camera", 1}});
  Scene scene;
  Warnings w;
  load(b.gltf(), scene, w);
  ASSERT_EQ(scene.cameras.size(), 2u);
  const swell::SceneCamera& c = scene.cameras[0];
  EXPECT_TRUE(c.perspective);
  EXPECT_EQ(c.index, 0);
  EXPECT_NE(c.where.find("/cameras/0 'front'"), std::string::npos);
  EXPECT_NEAR(c.camera.position.x, 5, 1e-6);
  EXPECT_NEAR(c.camera.look_at.x, 4, 1e-6);
  EXPECT_NEAR(c.camera.up.y, 1, 1e-6);
  EXPECT_NEAR(c.camera.fov_degrees, 0.5 * 180 / 3.14159265358979, 1e-4);
  EXPECT_FALSE(scene.cameras[1].perspective);
}

// KHR_lights_punctual in Blender's importer units: I cd is I / 683 W/sr, I lux I / 683 W/m^2.
TEST(GltfLoader, ReadsPunctualLightsInWatts) {
  Builder b = one_triangle();
  b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc["extensions"] = {{"KHR_lights_punctual",
                          {{"lights",
                            {{{"type", "point"}, {"intensity", 683}, {"color", {1, 0.5, 0}}},
                             {{"type", "spot"},
                              {"intensity", 1366},
                              {"spot", {{"innerConeAngle", 0.1}, {"outerConeAngle", 0.5}}}},
                             {{"type", "directional"}, {"intensity", 6830}, {"range", 4}}}}}}};
  auto light = [](int i) { return json{{"KHR_lights_punctual", {{"light", i}}}}; };
  b.node({{"extensions", light(0)}, {"translation", {1, 2, 3}}});
  b.node({{"extensions", light(1)}});
  b.node({{"extensions", light(2)}, {"rotation", {-std::sqrt(0.5), 0, 0, std::sqrt(0.5)}}});
  Scene scene;
  Warnings w;
  load(b.gltf(), scene, w);
  const std::vector<swell::PunctualLight>& l = scene.punctual_lights;
  ASSERT_EQ(l.size(), 3u);
  EXPECT_EQ(l[0].type, swell::PunctualLight::Type::point);
  EXPECT_EQ(l[0].position, glm::vec3(1, 2, 3));
  EXPECT_NEAR(l[0].intensity.x, 1.0, 1e-6);
  EXPECT_NEAR(l[0].intensity.y, 0.5, 1e-6);
  EXPECT_NEAR(l[0].intensity.z, 0.0, 1e-6);
  EXPECT_NE(l[0].name.find("/extensions/KHR_lights_punctual/lights/0"), std::string::npos);
  EXPECT_EQ(l[1].type, swell::PunctualLight::Type::spot);
  EXPECT_NEAR(l[1].intensity.z, 2.0, 1e-6);
  EXPECT_NEAR(l[1].inner_cone, 0.1, 1e-7);
  EXPECT_NEAR(l[1].outer_cone, 0.5, 1e-7);
  EXPECT_NEAR(l[1].direction.z, -1.0, 1e-6);
  EXPECT_EQ(l[2].type, swell::PunctualLight::Type::directional);
  EXPECT_NEAR(l[2].intensity.x, 10.0, 1e-5);  // W/m^2
  // -90 degrees about x turns -z to -y: the sun shines down.
  EXPECT_NEAR(l[2].direction.y, -1.0, 1e-6);
  EXPECT_TRUE(contains(w.messages, "range is ignored"));
}

TEST(GltfLoader, ExtensionsAreKnownWarnedOrRefused) {
  Builder b = one_triangle();
  b.doc["extensionsUsed"] = {"KHR_texture_transform", "KHR_materials_sheen"};
  Scene scene;
  Warnings w;
  load(b.gltf(), scene, w);
  EXPECT_TRUE(contains(w.messages, "/extensionsUsed/1: extension 'KHR_materials_sheen'"));
  EXPECT_FALSE(contains(w.messages, "KHR_texture_transform"));
  b.doc["extensionsRequired"] = {"KHR_materials_sheen"};
  EXPECT_NE(error_of(b.gltf()).find("test.gltf: /extensionsRequired/0: extension "
                                    "'KHR_materials_sheen' is required"),
            std::string::npos);
  b.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  EXPECT_NE(error_of(b.gltf()).find("Draco"), std::string::npos);
}

// Every error names the file and the JSON pointer; none crashes.
TEST(GltfLoader, ErrorsNameTheFileAndThePointer) {
  struct Case {
    std::function<void(Builder&)> spoil;
    std::string fragment;
  };
  const std::vector<Case> cases = {
      {[](Builder& b) { b.doc["accessors"][0]["count"] = 4; }, "test.gltf: /accessors/0"},
      {[](Builder& b) { b.doc["accessors"][0]["byteOffset"] = 4; }, "run past the 36 bytes"},
      {[](Builder& b) { b.doc["bufferViews"][0]["byteLength"] = 1000; }, "/bufferViews/0"},
      {[](Builder& b) { b.doc["accessors"][0]["type"] = "VEC2"; }, "type is VEC2, expected VEC3"},
      {[](Builder& b) { b.doc["accessors"][0]["componentType"] = 5130; }, "componentType 5130"},
      {[](Builder& b) { b.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 7; },
       "names accessor 7, but the file has 1"},
      {[](Builder& b) { b.doc["meshes"][0]["primitives"][0]["attributes"].erase("POSITION"); },
       "/meshes/0/primitives/0: has no POSITION"},
      {[](Builder& b) { b.doc["nodes"][0]["mesh"] = 3; }, "/nodes/0/mesh: names mesh 3"},
      {[](Builder& b) { b.doc["scenes"][0]["nodes"] = {4}; }, "/scenes/0/nodes/0: names node 4"},
      {[](Builder& b) { b.doc["scene"] = 2; }, "/scene: names scene 2"},
      {[](Builder& b) {
         b.doc["nodes"][0]["scale"] = {1, 1};
       },
       "/nodes/0/scale"},
      {[](Builder& b) {
         b.doc["nodes"][0]["rotation"] = {0, 0, 0, 0};
       },
       "zero quaternion"},
      {[](Builder& b) { b.doc["nodes"][0]["children"] = {0}; }, "a cycle"},
      {[](Builder& b) { b.doc["meshes"][0]["primitives"][0]["material"] = 2; }, "material 2"},
      {[](Builder& b) {
         b.doc["nodes"][0]["scale"] = {1e13, 1, 1};
       },
       "beyond +-1e12"},
      {[](Builder& b) {
         b.doc["cameras"] = {
             {{"type", "perspective"}, {"perspective", {{"yfov", 4}, {"znear", 1}}}}};
       },
       "/cameras/0/perspective/yfov: is 4"},
  };
  for (const Case& c : cases) {
    Builder b = one_triangle();
    c.spoil(b);
    const std::string e = error_of(b.gltf());
    EXPECT_NE(e.find(c.fragment), std::string::npos) << c.fragment << "\n" << e;
    EXPECT_EQ(e.rfind("test.gltf", 0), 0u) << e;
  }
  // The GLB container.
  const std::string glb = one_triangle().glb();
  for (size_t cut : {size_t{0}, size_t{5}, size_t{12}, size_t{19}, glb.size() - 1}) {
    const std::string e = error_of(glb.substr(0, cut));
    EXPECT_NE(e.find("test.gltf"), std::string::npos) << cut << ": " << e;
    EXPECT_NE(e.find("(no error)"), 0u) << cut;
  }
}

// A bare .glb, and a scene file with objs[i].path a .gltf, its transform on top and its material
// replacing every primitive's.
TEST(GltfLoader, SceneFilesLoadGltfWithTransformAndMaterial) {
  const auto dir = std::filesystem::temp_directory_path() / "gltf_scene";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "tri.glb", std::ios::binary) << one_triangle().glb();
  std::ofstream(dir / "tri.gltf") << one_triangle().gltf();
  std::ofstream(dir / "scene.json") << R"({"objs": [{"path": "tri.gltf", "translate": [0, 0, 4],
      "material": "white"}], "materials": {"white": {"diffuse": [1, 1, 1]}}})";
  Warnings w;
  Scene bare = swell::load_scene(swell::read_scene_file(dir / "tri.glb"), w);
  ASSERT_EQ(bare.triangles.size(), 1u);
  Scene s = swell::load_scene(swell::read_scene_file(dir / "scene.json"), w);
  ASSERT_EQ(s.triangles.size(), 1u);
  EXPECT_EQ(s.triangles[0].v[1], glm::vec3(1, 0, 4));
  EXPECT_EQ(s.materials[s.triangles[0].material].name, "white");
  EXPECT_EQ(s.materials[s.triangles[0].material].diffuse, glm::vec3(1));
  // A glTF file's lights reach the scene through load_scene, beside the scene file's.
  std::ofstream(dir / "lit.gltf") << swell::read_file(std::string(SWELL_SOURCE_DIR) +
                                                      "/tests/corpus/gltf_light_range.gltf");
  std::ofstream(dir / "lit.json") << R"({"objs": [{"path": "lit.gltf"}],
      "lights": [{"type": "point", "position": [0, 3, 0], "intensity": [1, 1, 1]}]})";
  Scene lit = swell::load_scene(swell::read_scene_file(dir / "lit.json"), w);
  EXPECT_EQ(lit.punctual_lights.size(), 2u);
}

// An image embedded in a buffer view (GLB) or a data URI decodes through OpenImageIO exactly as the
// same PNG read from a file: one decoder, one sRGB rule.
TEST(GltfLoader, EmbeddedImagesDecodeAsTheSameFileDoes) {
  const auto png = std::filesystem::temp_directory_path() / "gltf_embedded.png";
  swell::Image image;
  image.width = 2;
  image.height = 1;
  image.channels = 3;
  image.pixels = {0.5f, 0.25f, 0.0f, 1.0f, 0.04f, 0.8f};
  swell::write_image(png, image);
  const std::string bytes = swell::read_file(png);
  const swell::TextureImage expected = swell::read_texture_image(png);
  for (bool in_view : {false, true}) {
    Builder b;
    const int pos = b.accessor(b.view(kTriangle), 5126, 3, "VEC3");
    const int uv = b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1}), 5126, 3, "VEC2");
    b.doc["materials"] =
        json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    b.doc["textures"] = json::array({{{"source", 0}}});
    if (in_view) {
      const int v = b.view(std::vector<char>(bytes.begin(), bytes.end()));
      b.doc["images"] = json::array({{{"bufferView", v}, {"mimeType", "image/png"}}});
    } else {
      b.doc["images"] = json::array({{{"uri", "data:image/png;base64," + base64(bytes)}}});
    }
    b.node({{"mesh", b.mesh({{"POSITION", pos}, {"TEXCOORD_0", uv}}, -1, 0)}});
    Scene scene;
    Warnings w;
    load(in_view ? b.glb() : b.gltf(), scene, w, glm::mat4(1.0f), in_view);
    ASSERT_EQ(scene.textures.size(), 1u) << in_view;
    EXPECT_EQ(scene.textures[0].width, 2);
    EXPECT_EQ(scene.textures[0].rgba8, expected.rgba8) << in_view;
    EXPECT_EQ(scene.textures[0].rgb, expected.rgb) << in_view;
    EXPECT_EQ(scene.materials[scene.triangles[0].material].diffuse_texture.image, 0);
  }
  // A buffer view past its buffer is an error naming the image's reference.
  Builder b = one_triangle();
  b.doc["materials"] =
      json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
  b.doc["meshes"][0]["primitives"][0]["material"] = 0;
  b.doc["textures"] = json::array({{{"source", 0}}});
  b.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 4}, {"byteLength", 4000}});
  b.doc["images"] = json::array({{{"bufferView", 1}, {"mimeType", "image/png"}}});
  EXPECT_NE(error_of(b.glb()).find("/bufferViews/1: its 4000 bytes from byte 4 run past"),
            std::string::npos)
      << error_of(b.glb());
}

// glTF's UV origin is the image's top-left (section 3.8.4.1). TextureCoordinateTest's four quads
// each show the quadrant of its template that their place names ("Top Left" at the top left, and so
// on: its screenshot): each quad's uvs must lie in that quadrant of the image as the kernels read
// it (kernels/textures.h: v = 0 is the bottom row). An upside-down v puts the top quads' uvs in the
// bottom half.
TEST(GltfLoader, TextureCoordinateTestHasItsUvOriginTopLeft) {
  const std::filesystem::path file =
      swell::test::shared_dir() /
      "scenes/gltf-samples/TextureCoordinateTest/TextureCoordinateTest.gltf";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " missing";
  Scene scene;
  Warnings w;
  swell::load_gltf(file, glm::mat4(1.0f), scene, w);
  const swell::Bounds all = scene.bounds();
  int checked = 0;
  for (const Triangle& tri : scene.triangles) {
    if (!tri.has_uvs) continue;
    const glm::vec3 c = (tri.v[0] + tri.v[1] + tri.v[2]) / 3.0f - all.center();
    if (std::abs(c.x) < 0.1f * all.extent().x || std::abs(c.y) < 0.1f * all.extent().y) continue;
    const glm::vec2 uv = (tri.uv[0] + tri.uv[1] + tri.uv[2]) / 3.0f;
    EXPECT_EQ(c.x > 0, uv.x > 0.5f) << c.x << " " << c.y << ": u " << uv.x;
    EXPECT_EQ(c.y > 0, uv.y > 0.5f) << c.x << " " << c.y << ": v " << uv.y;
    ++checked;
  }
  EXPECT_EQ(checked, 8);  // two triangles per quad
}

// ---- Against tinygltf's own view of the shared samples ----

// tinygltf's model of a file, without decoding images.
tinygltf::Model tinygltf_model(const std::filesystem::path& path) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int,
                           const unsigned char*, int, void*) { return true; },
                        nullptr);
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = path.extension() == ".glb"
                      ? loader.LoadBinaryFromFile(&model, &err, &warn, path.string())
                      : loader.LoadASCIIFromFile(&model, &err, &warn, path.string());
  EXPECT_TRUE(ok) << err;
  return model;
}

glm::mat4 node_matrix(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    glm::mat4 m;
    for (int i = 0; i < 16; ++i) m[i / 4][i % 4] = static_cast<float>(n.matrix[i]);
    return m;
  }
  glm::mat4 m(1.0f);
  if (n.translation.size() == 3) {
    m = glm::translate(m, glm::vec3(n.translation[0], n.translation[1], n.translation[2]));
  }
  if (n.rotation.size() == 4) {
    m = m * glm::mat4_cast(
                glm::quat(static_cast<float>(n.rotation[3]), static_cast<float>(n.rotation[0]),
                          static_cast<float>(n.rotation[1]), static_cast<float>(n.rotation[2])));
  }
  if (n.scale.size() == 3) m = glm::scale(m, glm::vec3(n.scale[0], n.scale[1], n.scale[2]));
  return m;
}

// Triangles (index count / 3 of every triangle-list primitive placed) and the bounds of the
// POSITION accessors' min and max corners, placed by their nodes.
void expected_view(const tinygltf::Model& m, int node, const glm::mat4& parent, size_t& triangles,
                   swell::Bounds& bounds) {
  const tinygltf::Node& n = m.nodes[static_cast<size_t>(node)];
  const glm::mat4 world = parent * node_matrix(n);
  if (n.mesh >= 0) {
    for (const tinygltf::Primitive& p : m.meshes[static_cast<size_t>(n.mesh)].primitives) {
      if (p.mode != -1 && p.mode != TINYGLTF_MODE_TRIANGLES) continue;
      const tinygltf::Accessor& pos = m.accessors[static_cast<size_t>(p.attributes.at("POSITION"))];
      triangles +=
          (p.indices >= 0 ? m.accessors[static_cast<size_t>(p.indices)].count : pos.count) / 3;
      for (int c = 0; c < 8; ++c) {
        const glm::vec3 corner(c & 1 ? pos.maxValues[0] : pos.minValues[0],
                               c & 2 ? pos.maxValues[1] : pos.minValues[1],
                               c & 4 ? pos.maxValues[2] : pos.minValues[2]);
        bounds.grow(glm::vec3(world * glm::vec4(corner, 1.0f)));
      }
    }
  }
  for (int child : n.children) expected_view(m, child, world, triangles, bounds);
}

TEST(GltfLoader, SharedSamplesMatchTinygltfsView) {
  const std::filesystem::path dir = swell::test::shared_dir() / "scenes/gltf-samples";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " missing";
  for (const char* name : {"DamagedHelmet", "NormalTangentMirrorTest", "AlphaBlendModeTest",
                           "TextureSettingsTest", "OrientationTest", "TextureCoordinateTest"}) {
    const std::filesystem::path file = dir / name / (std::string(name) + ".gltf");
    const tinygltf::Model m = tinygltf_model(file);
    size_t triangles = 0;
    swell::Bounds box;
    const size_t s = m.defaultScene >= 0 ? static_cast<size_t>(m.defaultScene) : 0;
    for (int root : m.scenes[s].nodes) expected_view(m, root, glm::mat4(1.0f), triangles, box);
    Scene scene;
    Warnings w;
    swell::GltfOptions options;
    // The geometry only: textures are decoded in the render tests.
    options.replaced = [](const std::string&) { return true; };
    swell::load_gltf(file, glm::mat4(1.0f), scene, w, options);
    size_t degenerate = 0;
    for (const std::string& msg : w.messages) {
      if (msg.find("degenerate") != std::string::npos) {
        degenerate = std::stoul(msg.substr(msg.find("skipped ") + 8));
      }
    }
    EXPECT_EQ(scene.triangles.size() + degenerate, triangles) << name;
    // The accessors' min/max corners, placed, bound every vertex; for axis-aligned placements
    // (all six samples) they are the bounds themselves.
    const swell::Bounds b = scene.bounds();
    const float tol = 1e-4f * glm::length(box.extent());
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(b.lo[a], box.lo[a], tol) << name << " axis " << a;
      EXPECT_NEAR(b.hi[a], box.hi[a], tol) << name << " axis " << a;
    }
  }
}

}  // namespace

namespace {

// normalTexture: a tangent-space normal map read as data (not sRGB), its `scale` kept, and no
// "not rendered" warning.
TEST(GltfLoader, ReadsTheNormalTextureAsDataWithItsScale) {
  Builder b;
  const int pos = b.accessor(b.view(kTriangle), 5126, 3, "VEC3");
  const int uv0 = b.accessor(b.view(std::vector<float>{0, 0, 1, 0, 0, 1}), 5126, 3, "VEC2");
  b.doc["materials"] =
      json::array({{{"name", "bumpy"},
                    {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}},
                    {"normalTexture", {{"index", 0}, {"scale", 0.25}}}}});
  b.doc["textures"] = json::array({{{"source", 0}}});
  b.doc["images"] = json::array({{{"uri", "data:image/png;base64,iVBORw0KGgo="}}});
  b.node({{"mesh", b.mesh({{"POSITION", pos}, {"TEXCOORD_0", uv0}}, -1, 0)}});
  Scene scene;
  Warnings w;
  swell::GltfOptions options;
  std::vector<bool> srgb_flags;
  options.decode = [&srgb_flags](const std::string& name, const unsigned char*, size_t, bool srgb) {
    srgb_flags.push_back(srgb);
    swell::TextureImage t;
    t.path = name;
    t.width = t.height = 1;
    t.rgb = {0.5f, 0.5f, 1.0f};
    return t;
  };
  swell::load_gltf_bytes(b.gltf(), "m.gltf", "", false, glm::mat4(1.0f), scene, w, options);
  const swell::SceneMaterial& m = scene.materials.at(0);
  ASSERT_TRUE(m.normal_texture.present());
  EXPECT_FLOAT_EQ(m.normal_scale, 0.25f);
  // The base colour (sRGB) and the normal map (data) are two textures of the one image.
  EXPECT_NE(m.normal_texture.image, m.diffuse_texture.image);
  EXPECT_EQ(srgb_flags, (std::vector<bool>{true, false}));
  EXPECT_FALSE(contains(w.messages, "normal maps not rendered"));
}

}  // namespace
