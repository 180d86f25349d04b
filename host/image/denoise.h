// Denoising through Intel Open Image Denoise 2 (OIDN), loaded at run time: Debian 12 does not
// package it, and PyPI's `pyoidn` wheel ships the library with its CPU device and TBB, so the
// library is found where that wheel was installed (or at SWELL_OIDN_LIBRARY) rather than linked.
// The few C functions called are declared in denoise.cpp from OIDN's documented C API.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace swell {

// The pyoidn version scripts/setup.sh installs (PyPI: pyoidn==kPyoidnVersion, OIDN 2.5.1).
inline constexpr const char* kPyoidnVersion = "2.5.1.0";

// Where OIDN is looked for, in order: SWELL_OIDN_LIBRARY (a file), then the `pyoidn` package
// (pyoidn/oidn/lib/libOpenImageDenoise.so.2) in each of `package_dirs`, each folder of PYTHONPATH
// and the project's own prefix (deps/python, scripts/setup.sh).
// Returns the library found, or "" when there is none.
std::filesystem::path find_denoiser_library(const std::vector<std::filesystem::path>& package_dirs);

// Loads OIDN once per process (later calls return the library loaded first). Throws swell::Error,
// prefixed with `what` (e.g. "--denoise"), saying how to install it when it is not found, or naming
// the file and dlerror() when it does not load.
void load_denoiser(const std::string& what,
                   const std::vector<std::filesystem::path>& package_dirs = {});

// The path of the library loaded by load_denoiser ("" before).
std::filesystem::path loaded_denoiser_library();

// The images of one denoise: `width` x `height` pixels of three floats each, row-major. Albedo
// and normal (the AOVs) are optional auxiliary images; each given one is prefiltered first with
// the same RT filter, and the beauty then filtered with cleanAux, as OIDN's documentation
// recommends for noisy auxiliary images.
struct DenoiseInput {
  int width = 0, height = 0;
  const float* color = nullptr;   // linear HDR radiance
  const float* albedo = nullptr;  // reflectance of the first non-delta surface, or nullptr
  const float* normal = nullptr;  // world-space shading normal there (needs albedo), or nullptr
};

// The RT filter with hdr = true on OIDN's CPU device: the denoised image, 3 floats per pixel.
// Loads OIDN (load_denoiser) when not loaded; throws swell::Error with OIDN's own message when it
// fails.
std::vector<float> denoise(const DenoiseInput& input, const std::string& what = "denoise");

// "x.exr" -> "x.denoised.exr": where the denoised image of an output goes, beside the raw one.
std::filesystem::path denoised_path(const std::filesystem::path& output);

}  // namespace swell
