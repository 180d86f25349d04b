// libFuzzer target: JSON scene files through parse_scene_json. The only acceptable failure is
// swell::Error naming the problem; a crash, a sanitizer report or another exception is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "render/settings.h"
#include "scene/scene_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  try {
    swell::SceneFile f = swell::parse_scene_json(text, "/fuzz/scene.json");
    // Exercise what a render does with the result before loading files.
    swell::RenderSettings s;
    swell::overrides_from(f.settings).apply_to(s);
    swell::validate(s);
    for (const swell::ObjReference& o : f.objs) (void)o.matrix();
  } catch (const swell::Error&) {
  }
  return 0;
}
