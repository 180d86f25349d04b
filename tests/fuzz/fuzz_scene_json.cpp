// libFuzzer target: JSON scene files through parse_scene_json, the render layer's reading of its
// settings, and load_scene with every OBJ read from one small text in memory (with materials named
// as in the corpus and the Cornell boxes), so the "materials" table, objs[i].material and the
// unused-entry warning run on whatever the parser accepts, and with images (diffuse textures, the
// environment map) from a reader that reads no file. The only acceptable failure is
// swell::Error naming the problem; a crash, a sanitizer report or another exception is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "fake_image.h"
#include "render/settings.h"
#include "scene/obj_loader.h"
#include "scene/scene_file.h"

using swell::fuzz::fake_image;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  try {
    swell::SceneFile f = swell::parse_scene_json(text, "/fuzz/scene.json");
    // Exercise what a render does with the result before loading files.
    swell::RenderSettings s;
    swell::overrides_from(f.settings).apply_to(s);
    swell::validate(s);
    for (const swell::ObjReference& o : f.objs) (void)o.matrix();
    if (f.objs.size() > 64) return 0;
    swell::Warnings warnings;
    swell::Scene scene = swell::load_scene(
        f, warnings,
        [](const swell::ObjReference& o, swell::Scene& scene, swell::Warnings& w) {
          static const std::string kObj =
              "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nvt 0 0\nvt 1 0\n"
              "vt 0 1\nusemtl rightSphere\n"
              "f 1//1 2//1 3//1\nusemtl glassy\nf 1 2 4\nusemtl white\nf 1/1 3/2 4/3\nf 2 3 4\n";
          static const std::string kMtl =
              "newmtl rightSphere\nKd 0.01 0.01 0.01\nTf 0.1 0.1 0.1\nNi 2.5\nillum 7\n"
              "newmtl glassy\nKs 0.5 0.5 0.5\nNs 10\nnewmtl white\nKd 0.8 0.8 0.8\nKe 1 1 1\n"
              "map_Kd wood.png\n";
          swell::ObjTextureOptions textures;
          textures.read = fake_image;
          textures.read_data = fake_image;
          swell::load_obj_text(kObj, {swell::MaterialLibrary{"fuzz.mtl", kMtl}}, "fuzz.obj",
                               o.matrix(), scene, w, textures);
        },
        fake_image, fake_image);
    for (const swell::Triangle& t : scene.triangles) {
      if (t.material < 0 || static_cast<size_t>(t.material) >= scene.materials.size()) {
        __builtin_trap();  // a face without a material
      }
    }
    for (const swell::SceneMaterial& m : scene.materials) {
      if (m.diffuse_texture.image < -1 ||
          m.diffuse_texture.image >= static_cast<int>(scene.textures.size())) {
        __builtin_trap();  // a texture the scene does not hold
      }
    }
    const swell::Environment& env = scene.environment;
    if (!(env.strength >= 0.0f) || !std::isfinite(env.strength)) __builtin_trap();
  } catch (const swell::Error&) {
  }
  return 0;
}
