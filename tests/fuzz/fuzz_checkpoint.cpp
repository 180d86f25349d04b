// libFuzzer target: bytes through the checkpoint reader (parse_checkpoint, the same checks as
// read_checkpoint on a file), then what a resume does with an accepted checkpoint: the identity
// compared against a render's, the film's estimate. The only acceptable failure is swell::Error
// naming the problem; a crash, a sanitizer report, another exception, an allocation beyond what
// the input's size allows or an accepted film that breaks the reader's promises is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/error.h"
#include "render/checkpoint.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    swell::Checkpoint ck = swell::parse_checkpoint(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.ck");
    // The reader allocates only what the input's bytes fill: 20 bytes a pixel at least.
    if (ck.film.pixels() * 20 > size) __builtin_trap();
    if (ck.film.total_samples() != ck.samples_done) __builtin_trap();
    for (float v : ck.film.sum) {
      if (!std::isfinite(v)) __builtin_trap();
    }
    for (float v : ck.film.mean_rgb()) {
      if (!std::isfinite(v)) __builtin_trap();
    }
    if (!ck.sums.empty() && ck.sums.size() != ck.film.sum.size()) __builtin_trap();
    // A resume compares the identity with the render's, and may refuse it.
    swell::RenderSettings settings;
    settings.width = ck.film.width;
    settings.height = ck.film.height;
    try {
      swell::check_resumable(ck, swell::render_identity(settings, swell::Camera{}, swell::Scene{}),
                             "fuzz.ck");
    } catch (const swell::Error&) {
    }
  } catch (const swell::Error&) {
  }
  return 0;
}
