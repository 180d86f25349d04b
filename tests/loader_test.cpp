// Scene loading: every Cornell box variant of ../shared loads with the triangle, material and
// emitter counts that an independent reading of the files gives; JSON scene files and transforms.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "core/file.h"
#include "scene/obj_loader.h"
#include "scene/scene_file.h"
#include "support/test_support.h"

namespace swell {
namespace {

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
  std::vector<std::string> unsupported;  // materials with a non-Lambertian model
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
          if (illum >= 3) e.unsupported.push_back(mat);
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
  // Each material swell cannot render yet is named in a warning.
  for (const std::string& name : expected.unsupported) {
    bool named = false;
    for (const std::string& w : warnings.messages)
      named |= w.find("'" + name + "'") != std::string::npos;
    EXPECT_TRUE(named) << "no warning names material " << name;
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

// Windows ("\r\n") and classic Mac ("\r") line ends: the same triangles and materials as "\n".
// swell's line check must split lines exactly as tinyobjloader does (a lone "\r" ends a line
// there), or it checks indices against a different count of vertices than the parser makes.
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
                        "spp": 3, "lights": "nee"})";
  SceneFile f = parse_scene_json(json, dir / "bunny.json");
  ASSERT_EQ(f.objs.size(), 1u);
  EXPECT_EQ(*f.settings.spp, 3);
  EXPECT_EQ(*f.settings.lights, LightStrategy::nee);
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

}  // namespace
}  // namespace swell
