// `--device auto`: the fastest installed CPU implementation, chosen by a short calibration render
// and remembered in the user's cache (docs/devices-and-mpi.md, "--device auto").
#pragma once

#include <filesystem>
#include <string>

#include "cl/device.h"

namespace swell {

struct AutoChoice {
  DeviceInfo device;
  std::string how;  // what was measured, or where the choice was read from (for stderr)
};

// The first CPU device of each implementation (platform); with one, that one. With several, the
// one a calibration render found fastest, read from `cache_file` when it holds a choice for the
// same implementations, versions and kernels, else measured now and written there (an empty path
// caches nothing). Throws swell::Error when there is no CPU device.
AutoChoice choose_auto_device(const std::filesystem::path& cache_file);

// The cache file (auto-device.json in swell's cache folder: $SWELL_CACHE_DIR, else
// $XDG_CACHE_HOME/swell, else ~/.cache/swell); empty when no folder is known.
std::filesystem::path auto_device_cache_file();

}  // namespace swell
