// libFuzzer target: bytes through the checkpoint reader (parse_checkpoint, the same checks as
// read_checkpoint on a file), then what a resume does with an accepted checkpoint: the identity
// compared against a render's, the film's estimate. Each input is read twice: as it is, and with
// its last 8 bytes replaced by the checksum of the rest, since a mutation almost never keeps the
// checksum valid and the checks behind it (the header's fields, the declared size, the values)
// would otherwise see only the seeds. The only acceptable failure is swell::Error naming the
// problem; a crash, a sanitizer report, another exception, an allocation beyond what the input's
// size allows or an accepted film that breaks the reader's promises is a bug.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "core/error.h"
#include "core/hash.h"
#include "render/checkpoint.h"

namespace {

void read(std::string_view bytes) {
  try {
    swell::Checkpoint ck = swell::parse_checkpoint(bytes, "fuzz.ck");
    // The reader allocates only what the input's bytes fill: 20 bytes a pixel at least.
    if (ck.film.pixels() * 20 > bytes.size()) __builtin_trap();
    if (ck.film.total_samples() != ck.samples_done) __builtin_trap();
    for (float v : ck.film.sum) {
      if (!std::isfinite(v) || v < -1e-3f) __builtin_trap();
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
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  read(bytes);
  if (size >= sizeof(uint64_t)) {
    const uint64_t checksum = swell::fnv1a(bytes.data(), size - sizeof checksum);
    std::memcpy(bytes.data() + size - sizeof checksum, &checksum, sizeof checksum);
    read(bytes);
  }
  return 0;
}
