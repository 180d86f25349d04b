// Scene loading: every Cornell box variant of ../shared loads with the triangle, material and
// emitter counts that an independent reading of the files gives; JSON scene files and transforms.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <iterator>
#include <map>
#include <regex>
#include <sstream>

#include "core/file.h"
#include "render/settings.h"
#include "scene/obj_loader.h"
#include "scene/scene_file.h"
#include "support/test_support.h"

namespace swell {
namespace {

// `load` must throw a swell::Error whose message contains `message`; `what` names the case.
void expect_error_containing(const std::function<void()>& load, const std::string& message,
                             const std::string& what) {
  try {
    load();
    ADD_FAILURE() << what << ": no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << what << ": " << e.what();
  }
}

std::string trim(std::string s) {
  size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// What a deliberately simple reading of an OBJ and its MTL says the loader should produce:
// faces of n vertices make n - 2 triangles; a material emits when any Ke component is > 0.
struct ExpectedCounts {
  size_t triangles = 0;
  size_t emissive_triangles = 0;
  size_t materials = 0;
  std::map<std::string, int> illum;  // of each material that gives one
};

ExpectedCounts count_by_hand(const std::filesystem::path& obj) {
  ExpectedCounts e;
  std::map<std::string, bool> emissive;
  std::ifstream in(obj);
  std::string line, current;
  while (std::getline(in, line)) {
    std::istringstream s(trim(line));
    std::string key;
    s >> key;
    if (key == "mtllib") {
      std::string name;
      s >> name;
      std::ifstream mtl(obj.parent_path() / name);
      std::string m, mat;
      while (std::getline(mtl, m)) {
        std::istringstream ms(trim(m));
        std::string k;
        ms >> k;
        if (k == "newmtl") {
          ms >> mat;
          ++e.materials;
          emissive[mat] = false;
        } else if (k == "Ke") {
          float r = 0, g = 0, b = 0;
          ms >> r >> g >> b;
          emissive[mat] = r > 0 || g > 0 || b > 0;
        } else if (k == "illum") {
          int illum = 0;
          ms >> illum;
          e.illum[mat] = illum;
        }
      }
    } else if (key == "usemtl") {
      s >> current;
    } else if (key == "f") {
      size_t n = 0;
      std::string v;
      while (s >> v && v[0] != '#') ++n;
      e.triangles += n - 2;
      if (emissive[current]) e.emissive_triangles += n - 2;
    }
  }
  return e;
}

class CornellVariant : public ::testing::TestWithParam<std::string> {};

TEST_P(CornellVariant, LoadsWithTheCountsOfTheFile) {
  const std::string rel = "scenes/cornell-box/" + GetParam();
  SWELL_REQUIRE_SHARED(rel);
  std::filesystem::path path = test::shared_dir() / rel;
  ExpectedCounts expected = count_by_hand(path);
  Scene scene;
  Warnings warnings;
  load_obj(path, glm::mat4(1.0f), scene, warnings);
  EXPECT_EQ(scene.triangles.size(), expected.triangles);
  EXPECT_EQ(scene.materials.size(), expected.materials);
  EXPECT_EQ(scene.emissive_triangle_count(), expected.emissive_triangles);
  EXPECT_GT(expected.emissive_triangles, 0u);
  // Every face found its material: no fallback "default" material was needed.
  for (const SceneMaterial& m : scene.materials) EXPECT_NE(m.name, "default");
  // Every material the file names is known by its trimmed name.
  for (const SceneMaterial& m : scene.materials) EXPECT_EQ(m.name, trim(m.name));
  // illum 4, 6, 7 and 9 are glass, 3 and 5 mirrors (all these have Ks > 0), and no material of
  // these files falls back to anything with a warning.
  for (const auto& [name, illum] : expected.illum) {
    const SceneMaterial& m = scene.materials[static_cast<size_t>(scene.find_or_add_material(name))];
    bool glass = illum == 4 || illum == 6 || illum == 7 || illum == 9;
    bool mirror = illum == 3 || illum == 5;
    EXPECT_EQ(is_nonzero(m.glass), glass) << name;
    EXPECT_EQ(is_nonzero(m.mirror), mirror) << name;
    if (glass || mirror) EXPECT_FALSE(is_nonzero(m.glossy)) << name;
  }
  EXPECT_EQ(scene.materials.size(), expected.materials) << "the lookups added a material";
  for (const std::string& w : warnings.messages) {
    EXPECT_EQ(w.find("not supported"), std::string::npos) << w;
  }
  // The floor is at y = 0 in every variant (the "Squashed" box is lower, the others 2 high).
  Bounds b = scene.bounds();
  EXPECT_NEAR(b.lo.y, 0.0f, 0.05f);
  EXPECT_GT(b.hi.y, 1.5f);
  EXPECT_LT(b.hi.y, 2.05f);
}

INSTANTIATE_TEST_SUITE_P(AllVariants, CornellVariant,
                         ::testing::Values("CornellBox-Original.obj", "CornellBox-Mirror.obj",
                                           "CornellBox-Sphere.obj", "CornellBox-Glossy.obj",
                                           "CornellBox-Water.obj", "CornellBox-Empty-RG.obj",
                                           "CornellBox-Empty-CO.obj", "CornellBox-Empty-White.obj",
                                           "CornellBox-Empty-Squashed.obj"),
                         [](const auto& info) {
                           std::string n = info.param.substr(11, info.param.size() - 15);
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(CornellOriginal, MaterialsAndInlineComments) {
  SWELL_REQUIRE_SHARED("scenes/cornell-box/CornellBox-Original.obj");
  Scene scene = test::load_shared_obj("cornell-box/CornellBox-Original.obj");
  // 18 quads, two of them the duplicated "bottom faces" of the boxes.
  EXPECT_EQ(scene.triangles.size(), 36u);
  int left = scene.find_or_add_material("leftWall");
  // "Kd 0.63 0.065 0.05" followed by "# Red" in the MTL.
  EXPECT_FLOAT_EQ(scene.materials[left].diffuse.x, 0.63f);
  EXPECT_FLOAT_EQ(scene.materials[left].diffuse.y, 0.065f);
  EXPECT_FLOAT_EQ(scene.materials[left].diffuse.z, 0.05f);
  int light = scene.find_or_add_material("light");
  EXPECT_EQ(scene.materials[light].emission, glm::vec3(17, 12, 4));
  EXPECT_EQ(scene.materials.size(), 8u);  // nothing was added by the lookups
}

TEST(CornellOriginal, NoWarnings) {
  SWELL_REQUIRE_SHARED("scenes/cornell-box/CornellBox-Original.obj");
  Scene scene;
  Warnings warnings;
  load_obj(test::shared_dir() / "scenes/cornell-box/CornellBox-Original.obj", glm::mat4(1.0f),
           scene, warnings);
  EXPECT_TRUE(warnings.messages.empty()) << warnings.messages.front();
}

void expect_vec3_near(const glm::vec3& got, const glm::vec3& want, const char* what) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], 1e-6f) << what << "[" << k << "]";
}

const SceneMaterial& material(Scene& scene, const std::string& name) {
  size_t before = scene.materials.size();
  const SceneMaterial& m = scene.materials[static_cast<size_t>(scene.find_or_add_material(name))];
  EXPECT_EQ(scene.materials.size(), before) << "no material '" << name << "'";
  return m;
}

// The glossy box's sphere and floor: Kd stays beside the GGX lobe of Ks, whose roughness is
// (2 / (Ns + 2))^(1/4), as in ../shared/tools/cycles_render.py.
TEST(LoaderMtl, CornellBoxGlossy) {
  SWELL_REQUIRE_SHARED("scenes/cornell-box/CornellBox-Glossy.obj");
  Scene scene;
  Warnings warnings;
  load_obj(test::shared_dir() / "scenes/cornell-box/CornellBox-Glossy.obj", glm::mat4(1.0f), scene,
           warnings);
  const SceneMaterial& sphere = material(scene, "sphere");
  expect_vec3_near(sphere.diffuse, {0.486f, 0.631f, 0.663f}, "sphere.diffuse");
  expect_vec3_near(sphere.glossy, glm::vec3(0.7f), "sphere.glossy");
  EXPECT_NEAR(sphere.roughness, 0.4925f, 1e-4f);  // Ns 32
  EXPECT_FLOAT_EQ(sphere.roughness, static_cast<float>(std::pow(2.0 / 34.0, 0.25)));
  expect_vec3_near(sphere.mirror, glm::vec3(0.0f), "sphere.mirror");
  expect_vec3_near(sphere.glass, glm::vec3(0.0f), "sphere.glass");  // Tf 1 1 1, but illum 2
  expect_vec3_near(sphere.emission, glm::vec3(0.0f), "sphere.emission");
  const SceneMaterial& floor = material(scene, "floor");
  expect_vec3_near(floor.diffuse, {0.725f, 0.71f, 0.68f}, "floor.diffuse");
  expect_vec3_near(floor.glossy, glm::vec3(0.3f), "floor.glossy");
  EXPECT_NEAR(floor.roughness, 0.3952f, 1e-4f);  // Ns 80
  // Ks 0: no glossy lobe.
  expect_vec3_near(material(scene, "leftWall").glossy, glm::vec3(0.0f), "leftWall.glossy");
  const SceneMaterial& light = material(scene, "light");
  expect_vec3_near(light.diffuse, glm::vec3(0.78f), "light.diffuse");
  expect_vec3_near(light.emission, glm::vec3(10.0f), "light.emission");
  expect_vec3_near(light.glossy, glm::vec3(0.0f), "light.glossy");
  // tinyobjloader's own note on the file's "d" beside "Tr", and the keys swell does not use
  // (Ka; d and Tr where they are not opaque) are the only warnings, each naming the MTL.
  for (const std::string& w : warnings.messages) {
    EXPECT_TRUE(w.find("Both `d` and `Tr`") != std::string::npos ||
                w.find("' ignored") != std::string::npos)
        << w;
    EXPECT_NE(w.find("CornellBox-Glossy.mtl"), std::string::npos) << w;
  }
}

// The sphere box: illum 5 is a mirror of Ks, illum 7 glass of Tf with Ni, and neither has the
// glossy lobe its Ks would give under illum 2.
TEST(LoaderMtl, CornellBoxSphere) {
  SWELL_REQUIRE_SHARED("scenes/cornell-box/CornellBox-Sphere.obj");
  Scene scene = test::load_shared_obj("cornell-box/CornellBox-Sphere.obj");
  const SceneMaterial& left = material(scene, "leftSphere");
  expect_vec3_near(left.mirror, glm::vec3(0.95f), "leftSphere.mirror");
  expect_vec3_near(left.diffuse, glm::vec3(0.01f), "leftSphere.diffuse");
  expect_vec3_near(left.glossy, glm::vec3(0.0f), "leftSphere.glossy");
  expect_vec3_near(left.glass, glm::vec3(0.0f), "leftSphere.glass");
  const SceneMaterial& right = material(scene, "rightSphere");
  expect_vec3_near(right.glass, glm::vec3(0.1f), "rightSphere.glass");
  EXPECT_FLOAT_EQ(right.ior, 2.5f);
  EXPECT_FLOAT_EQ(right.glass_roughness, 0.0f);
  expect_vec3_near(right.diffuse, glm::vec3(0.01f), "rightSphere.diffuse");
  expect_vec3_near(right.glossy, glm::vec3(0.0f), "rightSphere.glossy");
  expect_vec3_near(right.mirror, glm::vec3(0.0f), "rightSphere.mirror");
}

// One triangle using material "m" of `mtl`.
Scene load_mtl(const std::string& mtl, Warnings* warnings_out = nullptr) {
  const std::string obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n";
  Scene scene;
  Warnings warnings;
  load_obj_text(obj, mtl, "test.obj", glm::mat4(1.0f), scene, warnings);
  if (warnings_out) *warnings_out = warnings;
  EXPECT_EQ(scene.triangles.size(), 1u);
  return scene;
}

TEST(LoaderMtl, GlassDefaultsWithoutNiAndTf) {
  // tinyobjloader's own defaults would be ior 1 and transmittance 0.
  for (int illum : {4, 6, 7, 9}) {
    Scene scene =
        load_mtl("newmtl m\nKd 0.2 0.3 0.4\nKs 0.5 0.5 0.5\nillum " + std::to_string(illum) + "\n");
    const SceneMaterial& m = scene.materials[0];
    expect_vec3_near(m.glass, glm::vec3(1.0f), "glass");
    EXPECT_FLOAT_EQ(m.ior, 1.5f) << illum;
    expect_vec3_near(m.diffuse, {0.2f, 0.3f, 0.4f}, "diffuse");
    expect_vec3_near(m.glossy, glm::vec3(0.0f), "glossy");
    expect_vec3_near(m.mirror, glm::vec3(0.0f), "mirror");
  }
  // Given, they are used; a comment after the value is no part of it.
  Scene scene = load_mtl("newmtl m\nTf 0.5 0.6 0.7 # tint\nNi 1.33\nillum 4\n");
  expect_vec3_near(scene.materials[0].glass, {0.5f, 0.6f, 0.7f}, "glass");
  EXPECT_FLOAT_EQ(scene.materials[0].ior, 1.33f);
  // No Kd: no diffuse lobe (the struct's default 0.5 is not used).
  expect_vec3_near(scene.materials[0].diffuse, glm::vec3(0.0f), "diffuse");
}

TEST(LoaderMtl, NiAndTfOfAnotherMaterialAreNotInherited) {
  Scene scene;
  Warnings warnings;
  load_obj_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\nusemtl b\nf 1 2 3\n",
                "newmtl a\nNi 2.0\nTf 0.1 0.1 0.1\nillum 7\nnewmtl b\nillum 7\n", "test.obj",
                glm::mat4(1.0f), scene, warnings);
  ASSERT_EQ(scene.materials.size(), 2u);
  EXPECT_FLOAT_EQ(scene.materials[0].ior, 2.0f);
  EXPECT_FLOAT_EQ(scene.materials[1].ior, 1.5f);
  expect_vec3_near(scene.materials[1].glass, glm::vec3(1.0f), "b.glass");
}

// The PBR extension: Pr or Pm makes the material the metallic-roughness one, Kd its base colour
// and Ni its ior; Ks and illum do not apply. Out of [0, 1] is an error naming the material.
TEST(LoaderMtl, PrOrPmIsTheMetallicRoughnessMaterial) {
  Scene both = load_mtl("newmtl m\nKd 0.8 0.6 0.4\nKs 0.5 0.5 0.5\nPr 0.3\nPm 0.9\nNi 1.45\n");
  const SceneMaterial& m = both.materials[0];
  EXPECT_TRUE(m.metallic_roughness);
  expect_vec3_near(m.diffuse, {0.8f, 0.6f, 0.4f}, "base colour");
  EXPECT_FLOAT_EQ(m.roughness, 0.3f);
  EXPECT_FLOAT_EQ(m.metallic, 0.9f);
  EXPECT_FLOAT_EQ(m.ior, 1.45f);
  expect_vec3_near(m.glossy, glm::vec3(0.0f), "glossy");
  Scene pm = load_mtl("newmtl m\nKd 0.5 0.5 0.5\nPm 1\n");
  EXPECT_TRUE(pm.materials[0].metallic_roughness);
  EXPECT_FLOAT_EQ(pm.materials[0].roughness, 1.0f);  // no Pr, no Ns
  EXPECT_FLOAT_EQ(pm.materials[0].ior, 1.5f);
  Scene pr = load_mtl("newmtl m\nKd 0.5 0.5 0.5\nPr 0.5\n");
  EXPECT_TRUE(pr.materials[0].metallic_roughness);
  EXPECT_FLOAT_EQ(pr.materials[0].metallic, 0.0f);
  Scene none = load_mtl("newmtl m\nKd 0.5 0.5 0.5\nKs 0.5 0.5 0.5\n");
  EXPECT_FALSE(none.materials[0].metallic_roughness);
  expect_error_containing([&] { load_mtl("newmtl m\nPr 1.5\n"); }, "Pr must be in [0, 1]", "Pr");
  expect_error_containing([&] { load_mtl("newmtl m\nPm -1\n"); }, "Pm must be in [0, 1]", "Pm");
}

TEST(LoaderMtl, MirrorOnlyWithKs) {
  for (int illum : {3, 5}) {
    Scene with =
        load_mtl("newmtl m\nKd 0.1 0.1 0.1\nKs 0.9 0.8 0.7\nillum " + std::to_string(illum) + "\n");
    expect_vec3_near(with.materials[0].mirror, {0.9f, 0.8f, 0.7f}, "mirror");
    expect_vec3_near(with.materials[0].glossy, glm::vec3(0.0f), "glossy");
    Scene without = load_mtl("newmtl m\nKd 0.1 0.1 0.1\nillum " + std::to_string(illum) + "\n");
    expect_vec3_near(without.materials[0].mirror, glm::vec3(0.0f), "mirror");
    expect_vec3_near(without.materials[0].diffuse, glm::vec3(0.1f), "diffuse");
  }
}

TEST(LoaderMtl, GlossyRoughnessFromNs) {
  // No Ns reads as Ns 0 (tinyobjloader's default would be 1): roughness 1.
  Scene none = load_mtl("newmtl m\nKs 0.5 0.5 0.5\n");
  expect_vec3_near(none.materials[0].glossy, glm::vec3(0.5f), "glossy");
  EXPECT_FLOAT_EQ(none.materials[0].roughness, 1.0f);
  expect_vec3_near(none.materials[0].diffuse, glm::vec3(0.0f), "diffuse");
  for (float ns : {0.0f, 10.0f, 1000.0f}) {
    Scene scene = load_mtl("newmtl m\nKs 0.5 0.5 0.5\nillum 2\nNs " + std::to_string(ns) + "\n");
    EXPECT_NEAR(scene.materials[0].roughness, std::pow(2.0 / (ns + 2.0), 0.25), 1e-6) << ns;
  }
  // illum 0 and 1 are no exception: Ks > 0 is glossy whatever the illum outside 3..9.
  Scene illum1 = load_mtl("newmtl m\nKs 0.25 0 0\nillum 1\nNs 2\n");
  expect_vec3_near(illum1.materials[0].glossy, {0.25f, 0.0f, 0.0f}, "glossy");
  EXPECT_NEAR(illum1.materials[0].roughness, std::pow(0.5, 0.25), 1e-6);
  // Dissolve (d < 1) without a texture is BLEND coverage of that factor
  // (docs/materials-and-textures.md, "Alpha"), with no warning; Tr is 1 - d; d 1 is opaque.
  Warnings warnings;
  Scene dissolved = load_mtl("newmtl m\nKd 0.5 0.5 0.5\nd 0.5\n", &warnings);
  EXPECT_TRUE(warnings.messages.empty());
  EXPECT_EQ(dissolved.materials[0].alpha_mode, SceneMaterial::AlphaMode::blend);
  EXPECT_FLOAT_EQ(dissolved.materials[0].alpha_factor, 0.5f);
  EXPECT_FALSE(dissolved.materials[0].alpha_texture.present());
  Scene tr = load_mtl("newmtl m\nKd 0.5 0.5 0.5\nTr 0.25\n");
  EXPECT_EQ(tr.materials[0].alpha_mode, SceneMaterial::AlphaMode::blend);
  EXPECT_FLOAT_EQ(tr.materials[0].alpha_factor, 0.75f);
  Scene opaque = load_mtl("newmtl m\nKd 0.5 0.5 0.5\nd 1\nTr 0\n");
  EXPECT_EQ(opaque.materials[0].alpha_mode, SceneMaterial::AlphaMode::opaque);
}

TEST(LoaderMtl, OutOfRangeValuesFailNamingFileAndMaterial) {
  const std::pair<std::string, std::string> cases[] = {
      {"Ks -0.1 0 0\n", "Ks must be finite and non-negative"},
      {"Ks 1e39 0 0\n", "Ks must be finite and non-negative"},
      {"Kd 0 -1 0\n", "Kd must be finite and non-negative"},
      {"Ke 0 0 -2\n", "Ke must be finite and non-negative"},
      {"Tf -0.5 1 1\nillum 7\n", "Tf must be finite and non-negative"},
      {"Ni 0\nillum 7\n", "Ni (the index of refraction of illum 7 glass) must be positive"},
      {"Ni -1.5\nillum 4\n", "Ni (the index of refraction of illum 4 glass) must be positive"},
      {"Ni 1e39\nillum 9\n", "Ni (the index of refraction of illum 9 glass) must be positive"},
      {"Ns -1\nKs 0.5 0.5 0.5\n", "Ns must be finite and non-negative"},
  };
  for (const auto& [body, message] : cases) {
    expect_error_containing([&] { load_mtl("newmtl m\n" + body); },
                            "test.obj: material 'm': " + message, body);
  }
  // Ni is an index of refraction only for glass: Ni 0 on a diffuse material is no error.
  Scene scene = load_mtl("newmtl m\nKd 0.5 0.5 0.5\nNi 0\nillum 2\n");
  EXPECT_FLOAT_EQ(scene.materials[0].ior, 1.5f);
}

// Shading normals ---------------------------------------------------------------------------

Scene load_text(const std::string& obj, const glm::mat4& transform = glm::mat4(1.0f)) {
  Scene scene;
  Warnings warnings;
  load_obj_text(obj, "", "normals.obj", transform, scene, warnings);
  return scene;
}

TEST(LoaderNormals, VnBecomeNormalisedShadingNormals) {
  Scene scene = load_text(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 2\nvn 0 3 4\nvn 1 0 0\nvt 0 0\n"
      "f 1//1 2//2 3//3\nf 2/1/1 4/1/2 3/1/3\nf 1 2 3\n");
  ASSERT_EQ(scene.triangles.size(), 3u);
  const Triangle& t = scene.triangles[0];
  ASSERT_TRUE(t.has_normals);
  expect_vec3_near(t.n[0], {0, 0, 1}, "n[0]");
  expect_vec3_near(t.n[1], {0, 0.6f, 0.8f}, "n[1]");
  expect_vec3_near(t.n[2], {1, 0, 0}, "n[2]");
  EXPECT_TRUE(scene.triangles[1].has_normals) << "v/vt/vn";
  expect_vec3_near(scene.triangles[1].n[1], {0, 0.6f, 0.8f}, "v/vt/vn n[1]");
  EXPECT_FALSE(scene.triangles[2].has_normals) << "no vn";
}

TEST(LoaderNormals, NegativeIndicesCountBackFromTheLastNormal) {
  Scene scene = load_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 1 0 0\nvn 0 1 0\nf 1//-1 2//-2 3//-1\n");
  ASSERT_TRUE(scene.triangles[0].has_normals);
  expect_vec3_near(scene.triangles[0].n[0], {0, 1, 0}, "n[0]");
  expect_vec3_near(scene.triangles[0].n[1], {1, 0, 0}, "n[1]");
}

TEST(LoaderNormals, MissingZeroOrNonFiniteNormalFlatShadesTheFace) {
  const char* vertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  // A vertex of the face without vn.
  Scene some = load_text(std::string(vertices) + "vn 0 0 1\nf 1//1 2//1 3\n");
  EXPECT_FALSE(some.triangles[0].has_normals);
  // A quad with one vertex (1, 1, 0) without vn: of its two triangles, those that use that
  // vertex lack normals, and the other (if the triangulation makes one) has them.
  Scene quad = load_text(std::string(vertices) + "v 1 1 0\nvn 0 0 1\nf 1//1 2//1 4 3//1\n");
  ASSERT_EQ(quad.triangles.size(), 2u);
  for (const Triangle& t : quad.triangles) {
    bool uses = t.v[0] == glm::vec3(1, 1, 0) || t.v[1] == glm::vec3(1, 1, 0) ||
                t.v[2] == glm::vec3(1, 1, 0);
    EXPECT_EQ(t.has_normals, !uses);
  }
  Scene zero = load_text(std::string(vertices) + "vn 0 0 1\nvn 0 0 0\nf 1//1 2//2 3//1\n");
  EXPECT_FALSE(zero.triangles[0].has_normals);
  // 1e39 overflows a float: tinyobjloader reads it as inf.
  Scene inf = load_text(std::string(vertices) + "vn 0 0 1\nvn 1e39 0 0\nf 1//1 2//2 3//1\n");
  EXPECT_FALSE(inf.triangles[0].has_normals);
  // A long but finite normal is normalised without overflow.
  Scene big = load_text(std::string(vertices) + "vn 0 3e38 3e38\nf 1//1 2//1 3//1\n");
  ASSERT_TRUE(big.triangles[0].has_normals);
  expect_vec3_near(big.triangles[0].n[0], glm::vec3(0, 1, 1) / std::sqrt(2.0f), "n[0]");
  // A transform that is singular has no inverse transpose.
  Scene flat = load_text(std::string(vertices) + "vn 0 0 1\nf 1//1 2//1 3//1\n",
                         glm::scale(glm::mat4(1.0f), glm::vec3(1, 1, 0)));
  EXPECT_FALSE(flat.triangles.empty() ? false : flat.triangles[0].has_normals);
}

// Under a non-uniform scale and a rotation, a normal follows the inverse transpose: it stays
// perpendicular to the transformed surface (the plain matrix would tilt it).
TEST(LoaderNormals, NormalsFollowTheInverseTransposeOfTheTransform) {
  // A triangle in the plane x + y = 0, its vn that plane's normal.
  const std::string obj = "v 0 0 0\nv 1 -1 0\nv 0 0 1\nvn 1 1 0\nf 1//1 2//1 3//1\n";
  ObjReference ref;
  ref.scale = glm::vec3(3.0f, 1.0f, 0.5f);
  ref.rotate_degrees = glm::vec3(20.0f, 35.0f, -70.0f);
  ref.translate = glm::vec3(5.0f, -2.0f, 1.0f);
  Scene scene = load_text(obj, ref.matrix());
  ASSERT_EQ(scene.triangles.size(), 1u);
  const Triangle& t = scene.triangles[0];
  ASSERT_TRUE(t.has_normals);
  glm::vec3 geometric = glm::normalize(glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]));
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(glm::length(t.n[k]), 1.0f, 1e-6f);
    EXPECT_NEAR(std::abs(glm::dot(t.n[k], geometric)), 1.0f, 1e-5f) << "not perpendicular";
    EXPECT_NEAR(glm::dot(t.n[k], t.v[1] - t.v[0]), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(t.n[k], t.v[2] - t.v[0]), 0.0f, 1e-5f);
  }
  // The plain matrix applied to the normal would not be perpendicular.
  glm::vec3 naive = glm::normalize(glm::mat3(ref.matrix()) * glm::vec3(1, 1, 0));
  EXPECT_LT(std::abs(glm::dot(naive, geometric)), 0.99f);
  // A mirroring scale flips the normal with the surface: it keeps its side.
  Scene mirrored = load_text(obj, glm::scale(glm::mat4(1.0f), glm::vec3(-1, 1, 1)));
  expect_vec3_near(mirrored.triangles[0].n[0], glm::vec3(-1, 1, 0) / std::sqrt(2.0f), "mirrored");
}

TEST(LoaderNormals, BadNormalIndicesFailNamingFileAndLine) {
  const char* vertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\n";
  const std::pair<std::string, std::string> cases[] = {
      {"f 1//2 2//1 3//1\n", "normals.obj:5: face normal index 2 is out of range"},
      {"f 1//0 2//1 3//1\n", "normals.obj:5: face normal index 0"},
      {"f 1//-2 2//1 3//1\n", "normals.obj:5: face normal index -2 is out of range"},
      {"f 1//x 2//1 3//1\n", "normals.obj:5: face normal index 'x' is not an integer"},
      {"f 1/1/1 2//1 3//1\n", "normals.obj:5: face texture index 1 is out of range"},
      {"f 1//1.5 2//1 3//1\n", "normals.obj:5: face normal index '1.5' is not an integer"},
      // A vn defined after the face.
      {"f 1//1 2//1 3//2\nvn 0 1 0\n", "normals.obj:5: face normal index 2 is out of range"},
      // tinyobjloader reads no normal from a bare "vn" (nor from "vn#"): neither may count here.
      {"vn\nf 1//1 2//1 3//2\n", "normals.obj:6: face normal index 2 is out of range"},
      {"vn# no normal\nf 1//1 2//1 3//2\n", "normals.obj:6: face normal index 2 is out of range"},
  };
  for (const auto& [face, message] : cases) {
    expect_error_containing([&] { load_text(vertices + face); }, message, face);
  }
  // "vn " with a blank after it is a normal (0 0 0) to tinyobjloader, and counts.
  Scene scene = load_text(std::string(vertices) + "vn \nf 1//1 2//1 3//2\n");
  EXPECT_FALSE(scene.triangles[0].has_normals);
}

// Windows ("\r\n") and classic Mac ("\r") line ends: the same triangles and materials as "\n".
// swell's line check must split lines exactly as tinyobjloader does (a lone "\r" ends a line
// there), or it checks indices against a different count of vertices than the parser makes.
// The one check of every input path (core/file.h): it only looks at the file's type, so a FIFO is
// never opened; links are followed. The CLI cases (a FIFO as an OBJ, a scene file or a texture,
// /dev/zero as an OBJ) are in bad_input_test.cpp.
TEST(LoaderInputFiles, OnlyRegularFilesPassTheCheck) {
  const auto d = std::filesystem::temp_directory_path() / "swell_loader_input_files";
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  std::ofstream(d / "a.obj") << "v 0 0 0\n";
  ASSERT_EQ(::mkfifo((d / "pipe.obj").c_str(), 0600), 0);
  std::filesystem::create_symlink(d / "pipe.obj", d / "link-to-pipe.obj");
  std::filesystem::create_symlink(d / "a.obj", d / "link-to-a.obj");
  std::filesystem::create_symlink(d / "gone.obj", d / "dangling.obj");
  EXPECT_NO_THROW(check_input_file(d / "a.obj", "an OBJ file"));
  EXPECT_NO_THROW(check_input_file(d / "link-to-a.obj", "an OBJ file"));
  const std::pair<std::filesystem::path, std::string> cases[] = {
      {d / "missing.obj", "missing.obj: file not found"},
      {d / "dangling.obj", "dangling.obj: file not found"},
      {d, d.string() + ": is a folder, not an OBJ file"},
      {d / "pipe.obj", "pipe.obj: is a named pipe (FIFO), not an OBJ file; give a regular file"},
      {d / "link-to-pipe.obj", "link-to-pipe.obj: is a named pipe (FIFO)"},
      {"/dev/null", "/dev/null: is a character device, not an OBJ file"},
  };
  for (const auto& [path, message] : cases) {
    expect_error_containing([&] { check_input_file(path, "an OBJ file"); }, message, path.string());
  }
  expect_error_containing([&] { read_file(d / "pipe.obj"); }, "is a named pipe (FIFO)", "read");
  expect_error_containing([&] { read_file("/dev/null"); }, "is a character device", "read");
  EXPECT_EQ(read_file(d / "link-to-a.obj"), "v 0 0 0\n");
  std::filesystem::remove_all(d);
}

TEST(CornellOriginal, LineEndsCrLfAndCrLoadTheSameTriangles) {
  SWELL_REQUIRE_SHARED("scenes/cornell-box/CornellBox-Original.obj");
  const std::filesystem::path dir = test::shared_dir() / "scenes/cornell-box";
  // The archive's file has "\r\n" line ends; made "\n" first, then each of the three.
  const std::string obj =
      std::regex_replace(read_file(dir / "CornellBox-Original.obj"), std::regex("\r\n"), "\n");
  const std::string mtl = read_file(dir / "CornellBox-Original.mtl");
  ASSERT_EQ(obj.find('\r'), std::string::npos);
  auto load = [&](const std::string& line_end) {
    std::string text = std::regex_replace(obj, std::regex("\n"), line_end);
    Scene scene;
    Warnings warnings;
    load_obj_text(text, mtl, "CornellBox-Original.obj", glm::mat4(1.0f), scene, warnings);
    return scene;
  };
  const Scene lf = load("\n");
  ASSERT_EQ(lf.triangles.size(), 36u);
  for (const std::string line_end : {"\r\n", "\r"}) {
    const Scene other = load(line_end);
    ASSERT_EQ(other.triangles.size(), lf.triangles.size());
    for (size_t i = 0; i < lf.triangles.size(); ++i) {
      for (int k = 0; k < 3; ++k) EXPECT_EQ(other.triangles[i].v[k], lf.triangles[i].v[k]);
      EXPECT_EQ(other.materials[other.triangles[i].material].name,
                lf.materials[lf.triangles[i].material].name);
    }
  }
}

// The default scene reads ../shared's CornellBox-Original (not a copy in the project), with the
// archive's camera; its light faces down into the room, as one-sided emission needs.
TEST(ProjectScene, DefaultSceneIsTheSharedOriginalCornellBox) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  Warnings warnings;
  SceneFile file = read_scene_file(std::filesystem::path(SWELL_SOURCE_DIR) /
                                   "scenes/cornell-box/cornell-box.json");
  Scene scene = load_scene(file, warnings);
  EXPECT_TRUE(warnings.messages.empty());
  Scene direct = test::load_shared_obj("cornell-box/CornellBox-Original.obj");
  EXPECT_EQ(scene.triangles.size(), direct.triangles.size());
  EXPECT_EQ(scene.emissive_triangle_count(), 2u);
  ASSERT_TRUE(file.camera.has_value());
  EXPECT_EQ(file.camera->position, glm::vec3(0.0f, 1.0f, 3.9f));
  EXPECT_EQ(file.camera->look_at, glm::vec3(0.0f, 1.0f, 0.0f));
  EXPECT_FLOAT_EQ(file.camera->fov_degrees, 40.0f);
  for (const Triangle& t : scene.triangles) {
    if (!scene.materials[static_cast<size_t>(t.material)].is_emissive()) continue;
    EXPECT_LT(glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]).y, 0.0f) << "the light must face down";
  }
}

// "lights": point, spot, directional and quad entries, in the units and conventions of
// docs/scene-format.md (angles in degrees, directions normalised); the quad ones join
// quad_lights, the others reach the scene's punctual_lights.
TEST(SceneFileLights, ListOfPointSpotDirectionalAndQuadLights) {
  std::filesystem::path corpus = std::filesystem::path(SWELL_SOURCE_DIR) / "tests/corpus";
  SceneFile f = parse_scene_json(
      R"({"objs": [{"path": "no_emitters.obj"}], "light_sampling": "nee",
          "lights": [{"type": "point", "position": [1, 2, 3], "intensity": [4, 5, 6]},
                     {"type": "spot", "position": [0, 4, 0], "direction": [0, -2, 0],
                      "intensity": [8, 8, 8], "inner_angle": 20, "outer_angle": 30},
                     {"type": "spot", "position": [0, 4, 0], "direction": [1, 0, 0],
                      "intensity": [1, 1, 1]},
                     {"type": "directional", "direction": [0, 0, -3], "irradiance": [2, 2, 2]},
                     {"type": "quad", "corners": [[0, 1, 0], [1, 1, 0], [1, 1, 1], [0, 1, 1]],
                      "radiance": [1, 1, 1]}]})",
      corpus / "lights.json");
  EXPECT_EQ(*overrides_from(f.settings).lights, LightStrategy::nee);
  ASSERT_EQ(f.punctual_lights.size(), 4u);
  ASSERT_EQ(f.quad_lights.size(), 1u);
  using Type = PunctualLight::Type;
  const PunctualLight &point = f.punctual_lights[0], &spot = f.punctual_lights[1];
  EXPECT_EQ(point.type, Type::point);
  EXPECT_EQ(point.position, glm::vec3(1, 2, 3));
  EXPECT_EQ(point.intensity, glm::vec3(4, 5, 6));
  EXPECT_EQ(point.name, "lights[0]");
  EXPECT_EQ(spot.type, Type::spot);
  EXPECT_EQ(spot.direction, glm::vec3(0, -1, 0));
  EXPECT_FLOAT_EQ(spot.inner_cone, glm::radians(20.0f));
  EXPECT_FLOAT_EQ(spot.outer_cone, glm::radians(30.0f));
  // glTF's defaults: 0 and 45 degrees.
  EXPECT_EQ(f.punctual_lights[2].inner_cone, 0.0f);
  EXPECT_FLOAT_EQ(f.punctual_lights[2].outer_cone, glm::radians(45.0f));
  EXPECT_EQ(f.punctual_lights[3].type, Type::directional);
  EXPECT_EQ(f.punctual_lights[3].direction, glm::vec3(0, 0, -1));
  EXPECT_EQ(f.punctual_lights[3].intensity, glm::vec3(2));
  Warnings warnings;
  Scene scene = load_scene(f, warnings);
  EXPECT_EQ(scene.punctual_lights.size(), 4u);
  EXPECT_EQ(scene.emissive_triangle_count(), 2u);
}

// The light-sampling strategy's key is "light_sampling"; "lights" as a string is an error that
// says where it went, and every bad entry is named by its index and key.
TEST(SceneFileLights, OldStringFormAndBadEntriesNameTheKey) {
  auto message = [](const std::string& lights) {
    try {
      parse_scene_json(R"({"objs": [{"path": "a.obj"}], "lights": )" + lights + "}", "/s.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(R"("mis")"),
            "/s.json: \"lights\" is now a list of lights; the light-sampling strategy (\"mis\") "
            "moved to \"light_sampling\"");
  EXPECT_NE(message("{}").find("must be an array"), std::string::npos);
  EXPECT_NE(message("[1]").find("\"lights[0]\" must be an object"), std::string::npos);
  EXPECT_NE(message(R"([{"position": [0, 0, 0]}])").find("\"lights[0].type\" is missing"),
            std::string::npos);
  EXPECT_NE(message(R"([{"type": "sun"}])").find("\"lights[0].type\" is 'sun'"), std::string::npos);
  const std::string ok = R"({"type": "point", "position": [0, 1, 0], "intensity": [1, 1, 1]})";
  EXPECT_EQ(message("[" + ok + "]"), "no error");
  EXPECT_NE(
      message("[" + ok + R"(, {"type": "point", "position": [0, 1, 0], "intensity": [0, 0, 0]}])")
          .find("\"lights[1].intensity\" must be non-negative and not all zero"),
      std::string::npos);
  EXPECT_NE(message(R"([{"type": "point", "position": [0, 1, 0], "intensity": 1}])")
                .find("\"lights[0].intensity\" must be an array of three numbers"),
            std::string::npos);
  EXPECT_NE(message(R"([{"type": "spot", "position": [0, 1, 0], "direction": [0, -1, 0],
                         "intensity": [1, 1, 1], "inner_angle": -1}])")
                .find("\"lights[0].inner_angle\""),
            std::string::npos);
  EXPECT_NE(message(R"([{"type": "spot", "position": [0, 1, 0], "direction": [0, -1, 0],
                         "intensity": [1, 1, 1], "inner_angle": 10, "outer_angle": 10}])")
                .find("\"lights[0].inner_angle\" must be in [0, outer_angle)"),
            std::string::npos);
  EXPECT_NE(message(R"([{"type": "point", "position": [0, 1, 0], "intensity": [1, 1, 1],
                         "direction": [0, 1, 0]}])")
                .find("\"lights[0].direction\" is not a known key"),
            std::string::npos);
}

// The glTF loader's door: KHR_lights_punctual in candela and lux becomes W/sr and W/m^2 by
// Blender's 683 lm/W, and punctual_light_problem checks what any loader made.
TEST(PunctualLightHost, GltfUnitsAndTheOneCheck) {
  PunctualLight p = gltf_punctual_light("spot", "lamp", glm::vec3(1.0f, 0.5f, 0.25f), 683.0f,
                                        glm::vec3(1, 2, 3), glm::vec3(0, 0, -2), 0.1f, 0.5f);
  EXPECT_EQ(p.type, PunctualLight::Type::spot);
  EXPECT_EQ(p.name, "lamp");
  EXPECT_FLOAT_EQ(p.intensity.x, 1.0f);
  EXPECT_FLOAT_EQ(p.intensity.y, 0.5f);
  EXPECT_FLOAT_EQ(p.intensity.z, 0.25f);
  EXPECT_EQ(p.direction, glm::vec3(0, 0, -1));
  EXPECT_FALSE(punctual_light_problem(p));
  PunctualLight sun = gltf_punctual_light("directional", "sun", glm::vec3(1.0f), 100000.0f,
                                          glm::vec3(0.0f), glm::vec3(0, -1, 0));
  EXPECT_NEAR(sun.intensity.x, 100000.0f / 683.0f, 1e-2);
  EXPECT_FALSE(punctual_light_problem(sun));
  EXPECT_THROW(
      gltf_punctual_light("area", "x", glm::vec3(1.0f), 1.0f, glm::vec3(0.0f), glm::vec3(0, -1, 0)),
      Error);
  PunctualLight bad = p;
  bad.intensity.y = -1.0f;
  EXPECT_EQ(punctual_light_problem(bad)->field, "intensity");
  bad = p;
  bad.intensity.x = std::nanf("");
  EXPECT_EQ(punctual_light_problem(bad)->field, "intensity");
  bad = p;
  bad.direction = glm::vec3(0.0f);
  EXPECT_EQ(punctual_light_problem(bad)->field, "direction");
  bad = p;
  bad.outer_cone = 2.0f;  // beyond pi/2
  EXPECT_EQ(punctual_light_problem(bad)->field, "outer_angle");
  bad = p;
  bad.inner_cone = 0.6f;  // beyond the outer cone
  EXPECT_EQ(punctual_light_problem(bad)->field, "inner_angle");
  bad = p;
  bad.position.x = 1e13f;
  EXPECT_EQ(punctual_light_problem(bad)->field, "position");
  // A point light has no direction to check, a directional light no position.
  PunctualLight point = p;
  point.type = PunctualLight::Type::point;
  point.direction = glm::vec3(0.0f);
  EXPECT_FALSE(punctual_light_problem(point));
  sun.position = glm::vec3(1e30f);
  EXPECT_FALSE(punctual_light_problem(sun));
}

// A quad light of the scene file becomes two black, emissive triangles that cover the quad and
// face the side its corners turn counter-clockwise around.
TEST(SceneFileJson, QuadLightBecomesTwoEmissiveTriangles) {
  std::filesystem::path corpus = std::filesystem::path(SWELL_SOURCE_DIR) / "tests/corpus";
  SceneFile f = parse_scene_json(
      R"({"objs": [{"path": "no_emitters.obj"}],
          "quad_lights": [{"corners": [[-8, 14, -3.5], [8, 14, -3.5], [8, 14, 3.5], [-8, 14, 3.5]],
                           "radiance": [12, 11, 10]}]})",
      corpus / "quad.json");
  ASSERT_EQ(f.quad_lights.size(), 1u);
  Warnings warnings;
  Scene scene = load_scene(f, warnings);
  Scene obj_only = load_scene(read_scene_file(corpus / "no_emitters.obj"), warnings);
  ASSERT_EQ(scene.triangles.size(), obj_only.triangles.size() + 2);
  EXPECT_EQ(scene.emissive_triangle_count(), 2u);
  float area = 0.0f;
  for (size_t i = obj_only.triangles.size(); i < scene.triangles.size(); ++i) {
    const Triangle& t = scene.triangles[i];
    const SceneMaterial& m = scene.materials[static_cast<size_t>(t.material)];
    EXPECT_EQ(m.emission, glm::vec3(12.0f, 11.0f, 10.0f));
    EXPECT_EQ(m.diffuse, glm::vec3(0.0f));
    EXPECT_LT(glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]).y, 0.0f) << "the corners face down";
    area += t.area();
  }
  EXPECT_FLOAT_EQ(area, 16.0f * 7.0f);
}

TEST(SceneFileJson, TransformsAndRelativePaths) {
  SWELL_REQUIRE_SHARED("scenes/stanford-bunny/stanford-bunny.obj");
  std::filesystem::path bunny = test::shared_dir() / "scenes/stanford-bunny/stanford-bunny.obj";
  // Scene files are parsed from text here; their paths (never written) only anchor relative
  // OBJ paths, so the bunny is read where it lives in ../shared.
  std::filesystem::path dir = bunny.parent_path();
  Scene plain = test::load_shared_obj("stanford-bunny/stanford-bunny.obj");
  std::string json = R"({"objs": [{"path": ")" + bunny.string() +
                     R"(", "scale": 8, "translate": [0.135, -0.264, 0.012]}],
                        "camera": {"pos": [0, 1, 3.9], "look_at": [0, 1, 0], "fov": 40},
                        "spp": 3, "light_sampling": "nee"})";
  SceneFile f = parse_scene_json(json, dir / "bunny.json");
  ASSERT_EQ(f.objs.size(), 1u);
  EXPECT_EQ(f.settings.values["spp"], 3);
  EXPECT_EQ(f.settings.values["light_sampling"], "nee");
  EXPECT_EQ(*overrides_from(f.settings).lights, LightStrategy::nee);
  Warnings warnings;
  Scene scaled = load_scene(f, warnings);
  ASSERT_EQ(scaled.triangles.size(), plain.triangles.size());
  Bounds a = plain.bounds(), b = scaled.bounds();
  for (int k = 0; k < 3; ++k) {
    float t = glm::vec3(0.135f, -0.264f, 0.012f)[k];
    EXPECT_NEAR(b.lo[k], 8.0f * a.lo[k] + t, 1e-4f);
    EXPECT_NEAR(b.hi[k], 8.0f * a.hi[k] + t, 1e-4f);
  }
  // The bunny then stands on the floor (y = 0) of the Cornell box.
  EXPECT_NEAR(b.lo.y, 0.0f, 0.01f);

  // A relative path is resolved against the scene file's folder.
  SceneFile rel = parse_scene_json(
      R"({"objs": [{"path": "stanford-bunny.obj", "rotate": [0, 90, 0]}]})", dir / "scene.json");
  Scene rotated = load_scene(rel, warnings);
  // Rotating 90 degrees about y maps (x, z) to (z, -x).
  Bounds r = rotated.bounds();
  EXPECT_NEAR(r.lo.x, a.lo.z, 1e-4f);
  EXPECT_NEAR(r.hi.z, -a.lo.x, 1e-4f);
}

// The reference scene of ../shared: its "materials" entry replaces the MTL's rightSphere whole
// (clear glass of ior 1.5, no diffuse), and leaves leftSphere to the MTL mapping.
TEST(SceneFileMaterials, ReferenceCboxSphereReplacesTheMtlMaterialWhole) {
  SWELL_REQUIRE_SHARED("reference/cbox-sphere/scene.json");
  SWELL_REQUIRE_SHARED("scenes/cornell-box/CornellBox-Sphere.obj");
  SceneFile f = read_scene_file(test::shared_dir() / "reference/cbox-sphere/scene.json");
  ASSERT_EQ(f.materials.size(), 1u);
  Warnings warnings;
  Scene scene = load_scene(f, warnings);
  for (const std::string& w : warnings.messages)
    EXPECT_EQ(w.find("unused"), std::string::npos) << w;
  const SceneMaterial& right = material(scene, "rightSphere");
  expect_vec3_near(right.glass, glm::vec3(1.0f), "rightSphere.glass");
  EXPECT_FLOAT_EQ(right.ior, 1.5f);
  expect_vec3_near(right.diffuse, glm::vec3(0.0f), "rightSphere.diffuse");
  expect_vec3_near(right.glossy, glm::vec3(0.0f), "rightSphere.glossy");
  expect_vec3_near(right.emission, glm::vec3(0.0f), "rightSphere.emission");
  const SceneMaterial& left = material(scene, "leftSphere");
  expect_vec3_near(left.mirror, glm::vec3(0.95f), "leftSphere.mirror");
  expect_vec3_near(left.diffuse, glm::vec3(0.01f), "leftSphere.diffuse");
  Scene direct = test::load_shared_obj("cornell-box/CornellBox-Sphere.obj");
  EXPECT_EQ(scene.triangles.size(), direct.triangles.size());
  EXPECT_EQ(scene.materials.size(), direct.materials.size());
}

// Two OBJs from memory, both with a material "paint" in their MTL, and a third without an MTL.
Scene load_in_memory(const std::string& json, Warnings& warnings) {
  SceneFile f = parse_scene_json(json, "/scenes/scene.json");
  return load_scene(f, warnings, [](const ObjReference& obj, Scene& scene, Warnings& w) {
    const std::string name = obj.path.filename().string();
    const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    if (name == "plain.obj") {
      load_obj_text(tri + "f 1 2 3\nf 1 3 2\n", "", name, obj.matrix(), scene, w);
    } else {
      load_obj_text("mtllib m.mtl\n" + tri + "usemtl paint\nf 1 2 3\nusemtl other\nf 1 3 2\n",
                    "newmtl paint\nKd 0.1 0.2 0.3\nKs 0.4 0.4 0.4\nNs 10\nnewmtl other\nKd 0.5 0.5 "
                    "0.5\n",
                    name, obj.matrix(), scene, w);
    }
  });
}

TEST(SceneFileMaterials, AnEntryReplacesItsNameInEveryObj) {
  Warnings warnings;
  Scene scene = load_in_memory(
      R"({"objs": [{"path": "a.obj"}, {"path": "b.obj"}],
          "materials": {"paint": {"mirror": [0.9, 0.9, 0.9], "diffuse": [0.05, 0.05, 0.05]}}})",
      warnings);
  EXPECT_TRUE(warnings.messages.empty()) << warnings.messages.front();
  ASSERT_EQ(scene.triangles.size(), 4u);
  int paint = 0, other = 0;
  for (const Triangle& t : scene.triangles) {
    const SceneMaterial& m = scene.materials[static_cast<size_t>(t.material)];
    if (m.name == "paint") {
      ++paint;
      expect_vec3_near(m.mirror, glm::vec3(0.9f), "paint.mirror");
      expect_vec3_near(m.diffuse, glm::vec3(0.05f), "paint.diffuse");
      // Whole: the MTL's glossy Ks is gone, and roughness, ior are the table's defaults.
      expect_vec3_near(m.glossy, glm::vec3(0.0f), "paint.glossy");
      EXPECT_FLOAT_EQ(m.roughness, 0.5f);
      EXPECT_FLOAT_EQ(m.ior, 1.5f);
      EXPECT_FLOAT_EQ(m.glass_roughness, 0.0f);
    } else {
      ++other;
      EXPECT_EQ(m.name, "other");
      expect_vec3_near(m.diffuse, glm::vec3(0.5f), "other.diffuse");
    }
  }
  EXPECT_EQ(paint, 2);
  EXPECT_EQ(other, 2);
}

TEST(SceneFileMaterials, EveryKeyIsRead) {
  SceneFile f = parse_scene_json(
      R"({"objs": [{"path": "a.obj"}],
          "materials": {"all": {"diffuse": [0.1, 0.2, 0.3], "glossy": [0.4, 0.5, 0.6],
                                "roughness": 0.25, "mirror": [0.7, 0.8, 0.9],
                                "glass": [0.3, 0.2, 0.1], "ior": 1.33, "glass_roughness": 0.125,
                                "emission": [4, 5, 6]},
                        "glass": {"glass": [1, 1, 1]}}})",
      "/s/scene.json");
  ASSERT_EQ(f.materials.size(), 2u);
  const SceneMaterial& m = f.materials.at("all");
  EXPECT_EQ(m.name, "all");
  expect_vec3_near(m.diffuse, {0.1f, 0.2f, 0.3f}, "diffuse");
  expect_vec3_near(m.glossy, {0.4f, 0.5f, 0.6f}, "glossy");
  EXPECT_FLOAT_EQ(m.roughness, 0.25f);
  expect_vec3_near(m.mirror, {0.7f, 0.8f, 0.9f}, "mirror");
  expect_vec3_near(m.glass, {0.3f, 0.2f, 0.1f}, "glass");
  EXPECT_FLOAT_EQ(m.ior, 1.33f);
  EXPECT_FLOAT_EQ(m.glass_roughness, 0.125f);
  expect_vec3_near(m.emission, {4, 5, 6}, "emission");
  // Defaults: no diffuse, ior 1.5, smooth glass.
  const SceneMaterial& g = f.materials.at("glass");
  expect_vec3_near(g.diffuse, glm::vec3(0.0f), "glass.diffuse");
  EXPECT_FLOAT_EQ(g.ior, 1.5f);
  EXPECT_FLOAT_EQ(g.glass_roughness, 0.0f);
  EXPECT_FLOAT_EQ(g.roughness, 0.5f);
}

// "type": "metallic_roughness": the glTF material with glTF's names and defaults; a lobe key in it,
// another type or a value out of range is an error naming the key.
TEST(SceneFileMaterials, MetallicRoughnessForm) {
  SceneFile f = parse_scene_json(
      R"({"objs": [{"path": "a.obj"}],
          "materials": {"gold": {"type": "metallic_roughness", "base_color": [1, 0.78, 0.34],
                                 "metallic": 0.75, "roughness": 0.25, "ior": 1.33,
                                 "transmission": 0.5, "emission": [1, 2, 3]},
                        "plain": {"type": "metallic_roughness"}}})",
      "/s/scene.json");
  const SceneMaterial& m = f.materials.at("gold");
  EXPECT_TRUE(m.metallic_roughness);
  expect_vec3_near(m.diffuse, {1.0f, 0.78f, 0.34f}, "base_color");
  EXPECT_FLOAT_EQ(m.metallic, 0.75f);
  EXPECT_FLOAT_EQ(m.roughness, 0.25f);
  EXPECT_FLOAT_EQ(m.ior, 1.33f);
  EXPECT_FLOAT_EQ(m.transmission, 0.5f);
  expect_vec3_near(m.emission, {1, 2, 3}, "emission");
  const SceneMaterial& d = f.materials.at("plain");
  EXPECT_TRUE(d.metallic_roughness);
  expect_vec3_near(d.diffuse, glm::vec3(1.0f), "default base_color");
  EXPECT_FLOAT_EQ(d.metallic, 1.0f);
  EXPECT_FLOAT_EQ(d.roughness, 1.0f);
  EXPECT_FLOAT_EQ(d.ior, 1.5f);
  EXPECT_FLOAT_EQ(d.transmission, 0.0f);
  EXPECT_FLOAT_EQ(d.thickness, 0.0f);
  EXPECT_FLOAT_EQ(d.attenuation_distance, 0.0f);
  // KHR_materials_volume's keys.
  SceneFile v = parse_scene_json(
      R"({"objs": [{"path": "a.obj"}],
          "materials": {"amber": {"type": "metallic_roughness", "transmission": 1, "thickness": 2,
                                  "attenuation_color": [0.9, 0.5, 0.1],
                                  "attenuation_distance": 0.2}}})",
      "/s/scene.json");
  const SceneMaterial& a = v.materials.at("amber");
  EXPECT_FLOAT_EQ(a.thickness, 2.0f);
  expect_vec3_near(a.attenuation_color, {0.9f, 0.5f, 0.1f}, "attenuation_color");
  EXPECT_FLOAT_EQ(a.attenuation_distance, 0.2f);
  const std::string head = R"({"objs": [{"path": "a.obj"}], "materials": {"m": )";
  for (const auto& [entry, message] : std::vector<std::pair<std::string, std::string>>{
           {R"({"type": "metallic_roughness", "glossy": [1, 1, 1]})", "materials.m.glossy"},
           {R"({"type": "principled"})", "\"materials.m.type\" must be \"metallic_roughness\""},
           {R"({"type": "metallic_roughness", "metallic": 1.5})",
            "\"materials.m.metallic\" must be in [0, 1]"},
           {R"({"type": "metallic_roughness", "base_color": [1.2, 0, 0]})",
            "\"materials.m.base_color\" must be in [0, 1]"},
           {R"({"type": "metallic_roughness", "transmission": -0.1})",
            "\"materials.m.transmission\" must be in [0, 1]"},
           {R"({"type": "metallic_roughness", "ior": 0})", "\"materials.m.ior\" must be positive"},
           {R"({"type": "metallic_roughness", "thickness": -1})",
            "\"materials.m.thickness\" must be non-negative"},
           {R"({"type": "metallic_roughness", "attenuation_color": [1.5, 1, 1]})",
            "\"materials.m.attenuation_color\" must be in [0, 1]"},
           {R"({"type": "metallic_roughness", "attenuation_distance": 0})",
            "\"materials.m.attenuation_distance\" must be positive"}}) {
    expect_error_containing([&] { parse_scene_json(head + entry + "}}", "/s/scene.json"); },
                            message, entry);
  }
}

TEST(SceneFileMaterials, ObjMaterialGivesEveryFaceOneMaterial) {
  Warnings warnings;
  Scene scene = load_in_memory(
      R"({"objs": [{"path": "plain.obj", "material": "white"}, {"path": "a.obj"},
                   {"path": "b.obj", "material": "white"}, {"path": "plain.obj"}],
          "materials": {"white": {"diffuse": [0.8, 0.8, 0.8], "emission": [1, 1, 1]}}})",
      warnings);
  EXPECT_TRUE(warnings.messages.empty()) << warnings.messages.front();
  ASSERT_EQ(scene.triangles.size(), 8u);
  // plain.obj and b.obj share one "white"; a.obj keeps its MTL's; the last plain.obj its default.
  const int white = scene.triangles[0].material;
  EXPECT_EQ(scene.materials[static_cast<size_t>(white)].name, "white");
  expect_vec3_near(scene.materials[static_cast<size_t>(white)].diffuse, glm::vec3(0.8f), "white");
  for (size_t t : {0, 1, 4, 5}) EXPECT_EQ(scene.triangles[t].material, white) << t;
  EXPECT_EQ(scene.materials[static_cast<size_t>(scene.triangles[2].material)].name, "paint");
  EXPECT_EQ(scene.materials[static_cast<size_t>(scene.triangles[6].material)].name, "default");
  EXPECT_EQ(scene.emissive_triangle_count(), 4u);
  // b.obj's own materials, used by no face, are not kept: white, a's paint and other, default.
  EXPECT_EQ(scene.materials.size(), 4u);
}

TEST(SceneFileMaterials, AnUnusedEntryWarnsNamingIt) {
  Warnings warnings;
  Scene scene = load_in_memory(
      R"({"objs": [{"path": "a.obj"}, {"path": "plain.obj", "material": "used"}],
          "materials": {"used": {"diffuse": [1, 1, 1]}, "pain": {"diffuse": [1, 0, 0]},
                        "paint": {"glossy": [1, 1, 1]}}})",
      warnings);
  ASSERT_EQ(warnings.messages.size(), 1u);
  EXPECT_EQ(warnings.messages[0],
            "/scenes/scene.json: \"materials.pain\" is unused: no OBJ material is called 'pain' "
            "and no objs[i].material names it");
  // A name replaced only in an OBJ whose faces all get objs[i].material has no effect: unused.
  Warnings w2;
  load_in_memory(R"({"objs": [{"path": "a.obj", "material": "used"}],
                     "materials": {"used": {}, "paint": {}}})",
                 w2);
  ASSERT_EQ(w2.messages.size(), 1u);
  EXPECT_NE(w2.messages[0].find("\"materials.paint\" is unused"), std::string::npos);
}

TEST(SceneFileMaterials, BadEntriesFailNamingTheKey) {
  const std::pair<std::string, std::string> cases[] = {
      {R"("materials": {"m": {"roughness": 1.5}})",
       "\"materials.m.roughness\" must be in [0, 1] (got 1.5"},
      {R"("materials": {"m": {"roughness": -0.01}})",
       "\"materials.m.roughness\" must be in [0, 1]"},
      {R"("materials": {"m": {"glass_roughness": -0.1}})",
       "\"materials.m.glass_roughness\" must be in [0, 1]"},
      {R"("materials": {"m": {"ior": 0}})", "\"materials.m.ior\" must be positive"},
      {R"("materials": {"m": {"ior": -1.5}})", "\"materials.m.ior\" must be positive"},
      {R"("materials": {"m": {"ior": 1e39}})", "\"materials.m.ior\" must be finite"},
      {R"("materials": {"m": {"ior": "glass"}})", "\"materials.m.ior\" must be a number"},
      {R"("materials": {"m": {"diffuse": [0.5, 0.5]}})",
       "\"materials.m.diffuse\" must be an array of three numbers"},
      {R"("materials": {"m": {"glossy": [0.5, -0.5, 0.5]}})",
       "\"materials.m.glossy\" must be non-negative"},
      {R"("materials": {"m": {"emission": [1e39, 0, 0]}})",
       "\"materials.m.emission\" must be finite"},
      {R"("materials": {"m": {"shiny": [1, 1, 1]}})",
       "\"materials.m.shiny\" is not a known key (known: alpha, alpha_cutoff, alpha_mode, "
       "alpha_texture, diffuse, diffuse_texture, emission, glass, glass_roughness, glossy, ior, "
       "mirror, roughness)"},
      {R"("materials": {"m": [1, 1, 1]})", "\"materials.m\" must be an object of lobes"},
      {R"("materials": [{"diffuse": [1, 1, 1]}])", "\"materials\" must be an object"},
      {R"("materials": {"m": {}}, "objs": [{"path": "a.obj", "material": "n"}])",
       "\"objs[0].material\" names material 'n', which \"materials\" does not define"},
      {R"("objs": [{"path": "a.obj", "material": 3}])", "\"objs[0].material\" must be a string"},
  };
  for (const auto& [body, message] : cases) {
    std::string json = "{" + body + "}";
    if (body.find("\"objs\"") == std::string::npos)
      json = R"({"objs": [{"path": "a.obj"}], )" + body + "}";
    expect_error_containing([&] { parse_scene_json(json, "/s/scene.json"); },
                            "/s/scene.json: " + message, json);
  }
}

// nlohmann's messages rewritten: file:line:column and the key of the value being read; a NaN or
// Infinity literal (which JSON has not) and a number beyond double's range (which nlohmann throws
// as out_of_range, with no position) said as such.
TEST(SceneFileJson, SyntaxErrorsSayLineColumnAndKey) {
  const std::pair<std::string, std::string> cases[] = {
      {"{\"objs\": [{\"path\": \"a.obj\"}],\n \"camera\": {\"fov\": NaN}}",
       "/s/scene.json:2:20: not valid JSON: \"camera.fov\" is NaN, but JSON has no NaN"},
      {R"({"objs": [{"path": "a.obj", "scale": [1, -inf, 1]}]})",
       "/s/scene.json:1:42: not valid JSON: \"objs[0].scale[1]\" is -inf, but JSON has no NaN"},
      {R"({"spp": Infinity})", "/s/scene.json:1:9: not valid JSON: \"spp\" is Infinity"},
      {R"({"spp": 1e400, "objs": []})",
       "/s/scene.json:1:9: \"spp\" is 1e400, a number out of range: it must be finite"},
      {"{\"objs\": [{\"path\": \"a.obj\"}],\n\n  \"width\": -1e999}",
       "/s/scene.json:3:12: \"width\" is -1e999, a number out of range"},
      {R"({"objs": [1 2]})",
       "/s/scene.json:1:13: not valid JSON: in \"objs[1]\": syntax error while parsing array - "
       "unexpected number literal; expected ']'"},
      {R"({"objs": [], })",
       "/s/scene.json:1:14: not valid JSON: syntax error while parsing object key"},
  };
  for (const auto& [json, message] : cases) {
    expect_error_containing([&] { parse_scene_json(json, "/s/scene.json"); }, message, json);
    try {
      parse_scene_json(json, "/s/scene.json");
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).find("json.exception"), std::string::npos) << e.what();
    }
  }
}

// print_warnings shows kWarningsPerKind of each kind (the text less quoted names and digits),
// then a line per kind cut short; the other kinds are shown whole and in order.
TEST(Warnings, RepeatsAreSummarisedAfterAFewOfEachKind) {
  EXPECT_EQ(warning_kind("a.obj:12: unknown OBJ statement 'foo'"),
            warning_kind("a.obj:7: unknown OBJ statement 'bar'"));
  EXPECT_EQ(warning_kind("s.json: \"materials.m1\" is unused: no OBJ material is called 'm1'"),
            warning_kind("s.json: \"materials.x\" is unused: no OBJ material is called 'x'"));
  EXPECT_NE(warning_kind("a.obj:12: unknown OBJ statement 'foo'"),
            warning_kind("a.obj: skipped 3 degenerate triangles"));
  Warnings w;
  for (int i = 0; i < 1000; ++i)
    w.add("s.json: \"materials.m" + std::to_string(i) + "\" is unused");
  w.add("a.obj: skipped 3 degenerate triangles");
  testing::internal::CaptureStderr();
  print_warnings(w);
  const std::string out = testing::internal::GetCapturedStderr();
  std::vector<std::string> lines;
  std::istringstream in(out);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), kWarningsPerKind + 2) << out;
  EXPECT_EQ(lines[0], "swell: warning: s.json: \"materials.m0\" is unused");
  EXPECT_EQ(lines[kWarningsPerKind], "swell: warning: a.obj: skipped 3 degenerate triangles");
  EXPECT_EQ(lines.back(),
            "swell: warning: ... and 995 more like: s.json: \"materials.m0\" is unused");
}

// The scene layer keeps "sampling" and "light_sampling" as written; the render layer checks them
// and names the scene file and key.
TEST(SceneFileSettings, RenderLayerChecksNamesNamingFileAndKey) {
  SceneFile f = parse_scene_json(
      R"({"objs": [{"path": "a.obj"}], "sampling": "stratified", "light_sampling": "nee",
          "spp": 9})",
      "/s/scene.json");
  EXPECT_EQ(f.settings.values["sampling"], "stratified");
  EXPECT_EQ(f.settings.source, std::filesystem::path("/s/scene.json"));
  try {
    overrides_from(f.settings);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "/s/scene.json: \"sampling\": unknown sampling 'stratified' (expected uniform, "
              "cosine or bsdf)");
  }
  f.settings.values["sampling"] = "cosine";
  SettingsOverrides o = overrides_from(f.settings);
  EXPECT_EQ(*o.sampling, Sampling::cosine);
  EXPECT_EQ(*o.lights, LightStrategy::nee);
  EXPECT_EQ(*o.spp, 9);
  EXPECT_FALSE(o.width.has_value());
  f.settings.values["light_sampling"] = "sun";
  EXPECT_THROW(overrides_from(f.settings), Error);
}

// --- Mirroring transforms (issue 39, class 10). ---

// A triangle with distinct uvs and normals at its corners, loaded under `transform`.
Triangle load_corner_triangle(const glm::mat4& transform) {
  Scene scene = load_text(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nvn 0.1 0 1\nvn 0 0.1 1\n"
      "f 1/1/1 2/2/2 3/3/3\n",
      transform);
  EXPECT_EQ(scene.triangles.size(), 1u);
  return scene.triangles.empty() ? Triangle{} : scene.triangles[0];
}

// The winding flips exactly when the determinant is negative: corners 1 and 2 swap, their uvs and
// normals with them; a rotation by 180 degrees (two negative scales) keeps it.
TEST(LoaderTransform, WindingFlipsExactlyWhenTheDeterminantIsNegative) {
  const glm::vec3 v[3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const glm::vec2 uv[3] = {{0, 0}, {1, 0}, {0, 1}};
  const glm::vec3 n[3] = {{0, 0, 1}, {0.1f, 0, 1}, {0, 0.1f, 1}};
  auto scaled = [](glm::vec3 s) { return glm::scale(glm::mat4(1.0f), s); };
  const glm::mat4 turned =
      glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, 3)), 0.7f, glm::vec3(1, 2, 0));
  const std::pair<glm::mat4, bool> cases[] = {
      {glm::mat4(1.0f), false},
      {scaled({-1, 1, 1}), true},
      {scaled({1, -1, 1}), true},
      {scaled({1, 1, -1}), true},
      {scaled({-1, -1, 1}), false},
      {scaled({-1, -1, -1}), true},
      {turned, false},
      {turned * scaled({2, 3, -0.5f}), true},
      {turned * scaled({-2, -3, 0.5f}), false},
  };
  for (size_t c = 0; c < std::size(cases); ++c) {
    const auto& [m, flips] = cases[c];
    ASSERT_EQ(glm::determinant(m) < 0.0f, flips) << "case " << c;
    const Triangle t = load_corner_triangle(m);
    const glm::mat3 normal_matrix = glm::transpose(glm::inverse(glm::mat3(m)));
    const int order[3] = {0, flips ? 2 : 1, flips ? 1 : 2};
    for (int k = 0; k < 3; ++k) {
      const int from = order[k];
      const glm::vec3 p = glm::vec3(m * glm::vec4(v[from], 1.0f));
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(t.v[k][a], p[a], 1e-5f) << "case " << c << " " << k;
      EXPECT_EQ(t.uv[k], uv[from]) << "case " << c << " corner " << k;
      const glm::vec3 want = glm::normalize(normal_matrix * n[from]);
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(t.n[k][a], want[a], 1e-5f) << "case " << c;
    }
    // The geometric normal keeps the side of the file's (its vn, as the inverse transpose takes
    // it): the side a one-sided light emits from.
    const glm::vec3 geometric = glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]);
    EXPECT_GT(glm::dot(geometric, normal_matrix * n[0]), 0.0f) << "case " << c;
  }
}

// A closed cube wound counter-clockwise seen from outside (as OBJ files are), mirrored about x,
// and about x and z with a rotation: every geometric normal points outwards, as pbrt's do (it
// flips the normals of a transform that swaps handedness), and agrees with the shading normal.
TEST(LoaderTransform, MirroredCubeKeepsItsNormalsOutward) {
  const std::string cube =
      "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
      "vn 0 0 -1\nvn 0 0 1\nvn -1 0 0\nvn 1 0 0\nvn 0 -1 0\nvn 0 1 0\n"
      "f 1//1 4//1 3//1 2//1\nf 5//2 6//2 7//2 8//2\nf 1//3 5//3 8//3 4//3\n"
      "f 2//4 3//4 7//4 6//4\nf 1//5 2//5 6//5 5//5\nf 4//6 8//6 7//6 3//6\n";
  const glm::vec3 centre(4.0f, -1.0f, 2.0f);
  for (const glm::vec3& scale :
       {glm::vec3(1, 1, 1), glm::vec3(-1, 1, 1), glm::vec3(-2, 1, -0.5f)}) {
    ObjReference ref;
    ref.scale = scale;
    ref.rotate_degrees = glm::vec3(10.0f, 30.0f, -20.0f);
    ref.translate = centre;
    Scene scene = load_text(cube, ref.matrix());
    ASSERT_EQ(scene.triangles.size(), 12u);
    for (const Triangle& t : scene.triangles) {
      const glm::vec3 geometric = glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]);
      const glm::vec3 middle = (t.v[0] + t.v[1] + t.v[2]) / 3.0f;
      EXPECT_GT(glm::dot(geometric, middle - centre), 0.0f) << "inwards, scale " << scale.x;
      ASSERT_TRUE(t.has_normals);
      for (const glm::vec3& sn : t.n) EXPECT_GT(glm::dot(sn, geometric), 0.0f);
    }
  }
}

// An emissive quad facing the camera, seen directly, in a scene file; mirrored about x it lights
// the other half of the image as brightly (a mirror that flipped the winding would turn the
// one-sided light away from the camera: a black image).
TEST(SceneFileJson, MirroredEmitterShinesAsTheUnmirroredOneMirroredInTheImage) {
  const auto dir = std::filesystem::temp_directory_path() / "swell_loader_mirror";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "quad.mtl") << "newmtl light\nKd 0 0 0\nKe 5 5 5\n";
  // Counter-clockwise seen from +z, where the camera is.
  std::ofstream(dir / "quad.obj")
      << "mtllib quad.mtl\nv 0.1 -0.4 0\nv 0.9 -0.4 0\nv 0.9 0.4 0\nv 0.1 0.4 0\n"
         "usemtl light\nf 1 2 3 4\n";
  auto render_with = [&](const std::string& transform, const std::string& file) {
    std::ofstream(dir / file) << R"({"objs": [{"path": "quad.obj")" << transform << R"(}],
        "camera": {"pos": [0, 0, 3], "look_at": [0, 0, 0], "fov": 40}})";
    SceneFile f = read_scene_file(dir / file);
    Warnings warnings;
    Scene scene = load_scene(f, warnings);
    EXPECT_EQ(scene.emissive_triangle_count(), 2u);
    RenderSettings s;
    s.width = s.height = 32;
    s.spp = 4;
    s.max_bounces = 1;
    s.paths = 4096;
    return test::render(test::default_device(), scene, s, *f.camera).film.mean_rgb();
  };
  const std::vector<float> plain = render_with("", "plain.json");
  const std::vector<float> mirrored = render_with(R"(, "scale": [-1, 1, 1])", "mirrored.json");
  ASSERT_EQ(plain.size(), mirrored.size());
  // Each half's radiance: the quad lies right of the centre, its mirror image left.
  auto halves = [](const std::vector<float>& rgb) {
    std::pair<double, double> sums{0.0, 0.0};
    for (int y = 0; y < 32; ++y) {
      for (int x = 0; x < 32; ++x) {
        (x < 16 ? sums.first : sums.second) += rgb[3 * static_cast<size_t>(y * 32 + x)];
      }
    }
    return sums;
  };
  const auto [plain_left, plain_right] = halves(plain);
  const auto [mirrored_left, mirrored_right] = halves(mirrored);
  EXPECT_EQ(plain_left, 0.0);
  EXPECT_EQ(mirrored_right, 0.0);
  ASSERT_GT(plain_right, 0.0);
  // Only the pixels on the quad's edges differ (their jittered samples cover it differently).
  EXPECT_NEAR(mirrored_left / plain_right, 1.0, 0.05);
  // A pixel inside the quad sees the emitter with every sample: exactly its radiance, mirrored.
  const size_t row = 16 * 32;
  EXPECT_EQ(plain[3 * (row + 23)], 5.0f);
  EXPECT_EQ(mirrored[3 * (row + 31 - 23)], 5.0f);
}

// --- Names given twice, and textures never seen (issue 39, class 10). ---

// JSON resolves a key given twice silently, to the last: the warning names both lines.
TEST(SceneFileMaterials, DuplicateNamesWarnNamingBothLines) {
  SceneFile f = parse_scene_json(
      "{\"objs\": [{\"path\": \"a.obj\"}],\n"
      " \"materials\": {\"paint\": {\"diffuse\": [1, 0, 0]},\n"
      "               \"glass\": {\"diffuse\": [1, 1, 1]},\n"
      "               \"p\\u0061int\": {\"diffuse\": [0, 1, 0]}}}",
      "/scenes/scene.json");
  ASSERT_EQ(f.warnings.size(), 1u);
  EXPECT_EQ(f.warnings[0],
            "/scenes/scene.json: \"materials.paint\" is given twice, at line 2 and at line 4; the "
            "second is used and the first ignored (remove or rename one)");
  EXPECT_EQ(f.materials.at("paint").diffuse, glm::vec3(0, 1, 0)) << "nlohmann keeps the last";
  // load_scene passes it on.
  Warnings warnings;
  load_in_memory(
      "{\"objs\": [{\"path\": \"a.obj\", \"path\": \"b.obj\"}],\n"
      "\"materials\": {\"paint\": {}, \"paint\": {\"glossy\": [1, 1, 1]}}}",
      warnings);
  ASSERT_EQ(warnings.messages.size(), 2u);
  EXPECT_NE(warnings.messages[0].find("\"objs[0].path\" is given twice, at line 1 and at line 1"),
            std::string::npos)
      << warnings.messages[0];
  EXPECT_NE(
      warnings.messages[1].find("\"materials.paint\" is given twice, at line 2 and at line 2"),
      std::string::npos)
      << warnings.messages[1];
  // One key in two objects, strings that look like keys, and escaped quotes are no duplicates.
  SceneFile g = parse_scene_json(
      R"({"objs": [{"path": "a\"b\":.obj"}, {"path": "paint"}],
          "materials": {"paint": {"diffuse": [1, 0, 0]}, "pain\"t": {"diffuse": [1, 0, 0]}}})",
      "/scenes/scene.json");
  EXPECT_TRUE(g.warnings.empty()) << g.warnings.front();
}

// tinyobjloader resolves a newmtl name given twice to the first (its map keeps the first); the
// warning names both lines, in one library or in two.
TEST(LoaderMtl, DuplicateMaterialNamesWarnNamingBothLines) {
  const std::string obj = "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl paint\nf 1 2 3\n";
  {
    Scene scene;
    Warnings warnings;
    load_obj_text(obj,
                  {MaterialLibrary{"/m/a.mtl",
                                   "newmtl paint\nKd 1 0 0\n\nnewmtl other\n"
                                   "Kd 0 0 1\nnewmtl paint\nKd 0 1 0\n"}},
                  "/m/a.obj", glm::mat4(1.0f), scene, warnings);
    ASSERT_EQ(warnings.messages.size(), 1u);
    EXPECT_EQ(warnings.messages[0],
              "/m/a.obj: material 'paint' is defined twice, at /m/a.mtl:1 and at /m/a.mtl:6; "
              "faces use the first, the second is ignored (rename one of them)");
    ASSERT_EQ(scene.triangles.size(), 1u);
    EXPECT_EQ(scene.materials[static_cast<size_t>(scene.triangles[0].material)].diffuse,
              glm::vec3(1, 0, 0));
  }
  Scene scene;
  Warnings warnings;
  load_obj_text(obj,
                {MaterialLibrary{"/m/a.mtl", "newmtl paint\nKd 1 0 0\n"},
                 MaterialLibrary{"/m/b.mtl", "# b\nnewmtl paint\nKd 0 1 0\n"}},
                "/m/a.obj", glm::mat4(1.0f), scene, warnings);
  ASSERT_EQ(warnings.messages.size(), 1u);
  EXPECT_NE(warnings.messages[0].find("'paint' is defined twice, at /m/a.mtl:1 and at /m/b.mtl:2"),
            std::string::npos)
      << warnings.messages[0];
}

// A "diffuse_texture" on an OBJ whose faces of that material have no vt is read and never seen.
TEST(SceneFileMaterials, TextureOnAnObjWithoutVtWarns) {
  auto load = [](const std::string& json, Warnings& warnings) {
    SceneFile f = parse_scene_json(json, "/scenes/scene.json");
    return load_scene(
        f, warnings,
        [](const ObjReference& obj, Scene& scene, Warnings& w) {
          const std::string name = obj.path.filename().string();
          const std::string vt = name == "uv.obj" ? "vt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n" : "";
          load_obj_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl paint\n" +
                            (vt.empty() ? std::string("f 1 2 3\n") : vt),
                        "newmtl paint\nKd 0.5 0.5 0.5\n", name, obj.matrix(), scene, w);
        },
        [](const std::filesystem::path& path) {
          TextureImage image;
          image.path = path;
          image.width = image.height = 1;
          image.rgb = {0.5f, 0.5f, 0.5f};
          return image;
        });
  };
  Warnings warnings;
  load(R"({"objs": [{"path": "flat.obj"}, {"path": "uv.obj"}],
           "materials": {"paint": {"diffuse_texture": "wood.png"}}})",
       warnings);
  ASSERT_EQ(warnings.messages.size(), 1u);
  EXPECT_EQ(warnings.messages[0],
            "/scenes/scene.json: \"materials.paint.diffuse_texture\" is never seen on objs[0] "
            "(/scenes/flat.obj): its faces of material 'paint' have no vt (texture coordinates), "
            "so they show the diffuse colour alone");
  // The same through objs[i].material; an OBJ with vt does not warn.
  Warnings w2;
  load(
      R"({"objs": [{"path": "uv.obj", "material": "wood"}, {"path": "flat.obj", "material": "wood"}],
           "materials": {"wood": {"diffuse_texture": "wood.png"}}})",
      w2);
  ASSERT_EQ(w2.messages.size(), 1u);
  EXPECT_NE(w2.messages[0].find("never seen on objs[1] (/scenes/flat.obj)"), std::string::npos)
      << w2.messages[0];
  Warnings w3;
  load(R"({"objs": [{"path": "uv.obj"}], "materials": {"paint": {"diffuse_texture": "wood.png"}}})",
       w3);
  EXPECT_TRUE(w3.messages.empty()) << w3.messages.front();
}

}  // namespace
}  // namespace swell

// --- MTL input as exporters write it (issue 36). ---

namespace swell {
namespace {

// A folder of its own under the test's TMPDIR, emptied.
std::filesystem::path fresh_folder(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

const char* kTriangleObj =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl m\n"
    "f 1/1 2/2 3/3\n";

// Loads dir/a.obj (mtllib line + a textured triangle) with dir/<mtl_name> holding `mtl`; the
// texture reads go to a reader that records the paths and returns a 1x1 texel.
struct MtlLoad {
  Scene scene;
  Warnings warnings;
  std::vector<std::filesystem::path> read;
  std::vector<std::filesystem::path> read_data;  // by ObjTextureOptions::read_data
};
MtlLoad load_with_mtl(const std::filesystem::path& dir, const std::string& mtllib_line,
                      const std::string& mtl_name, const std::string& mtl) {
  std::ofstream(dir / "a.obj") << mtllib_line << "\n" << kTriangleObj;
  if (!mtl_name.empty()) std::ofstream(dir / mtl_name) << mtl;
  MtlLoad out;
  ObjTextureOptions options;
  options.read = [&out](const std::filesystem::path& p) {
    out.read.push_back(p);
    TextureImage t;
    t.path = p;
    t.width = t.height = 1;
    t.rgb = {0.5f, 0.5f, 0.5f};
    return t;
  };
  options.read_data = [&out](const std::filesystem::path& p) {
    out.read_data.push_back(p);
    TextureImage t;
    t.path = p;
    t.width = t.height = 1;
    t.rgb = {0.5f, 0.5f, 1.0f};
    return t;
  };
  load_obj(dir / "a.obj", glm::mat4(1.0f), out.scene, out.warnings, options);
  return out;
}

size_t count_containing(const Warnings& w, const std::string& text) {
  return static_cast<size_t>(
      std::count_if(w.messages.begin(), w.messages.end(),
                    [&](const auto& m) { return m.find(text) != std::string::npos; }));
}

}  // namespace

// norm is a tangent-space normal map and map_bump/bump a height map with -bm its scale, both
// read as data (not sRGB), without the "ignored" warnings.
TEST(LoaderMtlInput, NormAndBumpMapsAreReadAsDataWithTheBumpScale) {
  const auto dir = fresh_folder("swell_mtl_normal_maps");
  MtlLoad l = load_with_mtl(dir, "mtllib a.mtl", "a.mtl",
                            "newmtl m\nKd 1 1 1\nmap_Kd c.png\nmap_bump -bm 0.3 h.png\n");
  ASSERT_EQ(l.read_data.size(), 1u);
  EXPECT_EQ(l.read_data[0], dir / "h.png");
  const SceneMaterial& m = l.scene.materials[0];
  EXPECT_GE(m.bump_texture.image, 0);
  EXPECT_NE(m.bump_texture.image, m.diffuse_texture.image);
  EXPECT_FLOAT_EQ(m.bump_scale, 0.3f);
  EXPECT_EQ(count_containing(l.warnings, "ignored"), 0u);
  MtlLoad n = load_with_mtl(dir, "mtllib a.mtl", "a.mtl", "newmtl m\nKd 1 1 1\nnorm n.png\n");
  ASSERT_EQ(n.read_data.size(), 1u);
  EXPECT_EQ(n.read_data[0], dir / "n.png");
  EXPECT_GE(n.scene.materials[0].normal_texture.image, 0);
  EXPECT_EQ(count_containing(n.warnings, "ignored"), 0u);
  MtlLoad b = load_with_mtl(dir, "mtllib a.mtl", "a.mtl", "newmtl m\nKd 1 1 1\nbump h.png\n");
  EXPECT_GE(b.scene.materials[0].bump_texture.image, 0);
  EXPECT_FLOAT_EQ(b.scene.materials[0].bump_scale, 1.0f);
}

// Windows exports write `map_Kd textures\wood.png`: the '\' is a folder separator here too.
TEST(LoaderMtlInput, BackslashTexturePathsAreFound) {
  const auto dir = fresh_folder("swell_mtl_backslash");
  MtlLoad l = load_with_mtl(dir, "mtllib a.mtl", "a.mtl",
                            "newmtl m\nKd 1 1 1\nmap_Kd textures\\wood.png\n");
  ASSERT_EQ(l.read.size(), 1u);
  EXPECT_EQ(l.read[0], dir / "textures/wood.png");
  EXPECT_GE(l.scene.materials[0].diffuse_texture.image, 0);
}

// The MTL spec gives -o, -s and -t one to three numbers (u [v [w]]); tinyobjloader always takes
// three, so `-o 0.1 file.png` lost its file name. Each is padded with the spec's defaults.
TEST(LoaderMtlInput, TextureOptionsTakeOneToThreeNumbers) {
  const auto dir = fresh_folder("swell_mtl_options");
  for (const std::string& options :
       {"-o 0.1", "-o 0.1 0.2", "-o 0.1 0.2 0.3", "-s 2", "-s 2 2 -t 0.5", "-t 1 1 1 -o 0.5",
        "-clamp on -s 3", "-bm 2 -o 1"}) {
    MtlLoad l = load_with_mtl(dir, "mtllib a.mtl", "a.mtl",
                              "newmtl m\nKd 1 1 1\nmap_Kd " + options + " wood.png\n");
    ASSERT_EQ(l.read.size(), 1u) << options;
    EXPECT_EQ(l.read[0], dir / "wood.png") << options;
    // swell repeats the texture at the vt: the placement options are ignored, with a warning.
    EXPECT_EQ(count_containing(l.warnings, "options -s, -o, -t and -clamp are ignored"), 1u)
        << options;
  }
}

// `mtllib` names several libraries separated by blanks, as the OBJ spec has it; a name with
// blanks (Blender writes them) is one library when a file of that whole name exists.
TEST(LoaderMtlInput, MtllibNamesWithSpaces) {
  const auto dir = fresh_folder("swell_mtl_mtllib");
  MtlLoad one =
      load_with_mtl(dir, "mtllib my model.mtl", "my model.mtl", "newmtl m\nKd 0.25 0 0\n");
  ASSERT_FALSE(one.scene.materials.empty());
  EXPECT_EQ(one.scene.materials[0].diffuse, glm::vec3(0.25f, 0.0f, 0.0f));
  EXPECT_EQ(count_containing(one.warnings, "not found"), 0u);
  std::ofstream(dir / "second.mtl") << "newmtl n\nKd 0 0.5 0\n";
  MtlLoad two =
      load_with_mtl(dir, "mtllib first.mtl second.mtl", "first.mtl", "newmtl m\nKd 0.25 0 0\n");
  EXPECT_EQ(count_containing(two.warnings, "not found"), 0u);
  bool has_n = false;
  for (const SceneMaterial& m : two.scene.materials) has_n = has_n || m.name == "n";
  EXPECT_TRUE(has_n);
  EXPECT_EQ(two.scene.materials[0].diffuse, glm::vec3(0.25f, 0.0f, 0.0f));
}

// Every MTL key swell does not use warns once, naming the library and line, tinyobjloader's own
// keys (map_d, bump, ...) as well as those it does not know; `d 1` (opaque) and Ka (the ambient
// light a path tracer computes) change nothing and are not warned about, and Pr and Pm are read
// (the metallic-roughness material), as are map_Ke, map_Ks, map_Pr and map_Pm
// (material_textures_test.cpp), and norm, map_bump and bump (normal_map_test.cpp).
TEST(LoaderMtlInput, EveryIgnoredKeyWarnsOnceNamingTheMtl) {
  const auto dir = fresh_folder("swell_mtl_keys");
  const std::vector<std::string> keys = {"map_Ka", "foo"};
  std::string mtl = "newmtl m\nKd 1 1 1\nd 1\nKa 0.2 0.2 0.2\n";
  for (const std::string& k : keys) {
    mtl += k + (k[0] == 'm' || k == "bump" || k == "norm" ? " t.png\n" : " 0.5\n");
  }
  mtl += "Pr 0.5\nPm 0.5\n";                           // read: the metallic-roughness material
  mtl += "newmtl n\nKd 1 1 1\nmap_d t.png\nPr 0.3\n";  // again: no second warning
  MtlLoad l = load_with_mtl(dir, "mtllib a.mtl", "a.mtl", mtl);
  for (size_t i = 0; i < keys.size(); ++i) {
    const std::string where = (dir / "a.mtl").string() + ":" + std::to_string(5 + i) + ": ";
    EXPECT_EQ(count_containing(l.warnings, "'" + keys[i] + "' ignored"), 1u) << keys[i];
    EXPECT_EQ(count_containing(l.warnings, where), 1u) << keys[i];
  }
  EXPECT_EQ(count_containing(l.warnings, "unknown MTL key 'foo' ignored"), 1u);
  EXPECT_EQ(count_containing(l.warnings, "'map_d' ignored"), 0u);  // read: coverage
  EXPECT_EQ(count_containing(l.warnings, "'d' ignored"), 0u);
  EXPECT_EQ(count_containing(l.warnings, "'Ka' ignored"), 0u);
  EXPECT_EQ(count_containing(l.warnings, "'Pr' ignored"), 0u);
  EXPECT_EQ(count_containing(l.warnings, "'Pm' ignored"), 0u);
  for (const char* read : {"map_Ke", "map_Ks", "map_Pr", "map_Pm"}) {
    MtlLoad r = load_with_mtl(dir, "mtllib b.mtl", "b.mtl",
                              std::string("newmtl m\nKd 1 1 1\n") + read + " t.png\n");
    EXPECT_EQ(count_containing(r.warnings, "ignored"), 0u) << read;
  }
  EXPECT_EQ(count_containing(l.warnings, "a.obj"), 0u);
}

// tinyobjloader's own warnings about an MTL file are shown once each, naming the MTL file.
TEST(LoaderMtlInput, TinyobjloaderWarningsNameTheMtl) {
  const auto dir = fresh_folder("swell_mtl_tinyobj_warnings");
  MtlLoad l = load_with_mtl(dir, "mtllib a.mtl", "a.mtl", "newmtl m\nKd 1 1 1\nd 0.5\nTr 0.5\n");
  const std::string expected = (dir / "a.mtl").string() + ": Both `d` and `Tr`";
  EXPECT_EQ(count_containing(l.warnings, expected), 1u);
  EXPECT_EQ(count_containing(l.warnings, "Both `d` and `Tr`"), 1u);
}

// Blender's MTL export writes a Principled BSDF's Specular 0.5 as `Ks 0.5 0.5 0.5` (and Ns 0 for
// roughness 1): read as Blender's importer reads it, a dielectric reflectance of 0.08 Ks = 0.04,
// not a glossy lobe of half the light. Other MTL files keep Ks as the glossy colour.
TEST(LoaderMtlInput, BlenderKsIsASpecularLevelNotAGlossyColour) {
  const std::string material = "newmtl m\nNs 0\nKd 0.8 0.8 0.8\nKs 0.5 0.5 0.5\nillum 2\n";
  Scene blender = load_mtl("# Blender MTL File: 'scene.blend'\n# Material Count: 1\n" + material);
  expect_vec3_near(blender.materials[0].glossy, glm::vec3(0.04f), "glossy");
  EXPECT_FLOAT_EQ(blender.materials[0].roughness, 1.0f);
  expect_vec3_near(blender.materials[0].diffuse, glm::vec3(0.8f), "diffuse");
  // Blender 3's header, and its default roughness 0.5: Ns = 1000 (1 - 0.5)^2 = 250.
  Scene v3 = load_mtl(
      "# Blender 3.6.0 MTL File: 'scene.blend'\nnewmtl m\nNs 250\nKd 0.8 0.8 0.8\n"
      "Ks 0.5 0.5 0.5\nillum 2\n");
  EXPECT_NEAR(v3.materials[0].roughness, 0.5f, 1e-6);
  expect_vec3_near(v3.materials[0].glossy, glm::vec3(0.04f), "glossy");
  Scene other = load_mtl(material);
  expect_vec3_near(other.materials[0].glossy, glm::vec3(0.5f), "glossy");
}

}  // namespace swell
