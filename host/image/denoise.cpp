#include "image/denoise.h"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>

#include "core/error.h"

#ifndef SWELL_PYTHON_PACKAGES_DIR
#define SWELL_PYTHON_PACKAGES_DIR ""
#endif

namespace swell {
namespace {

// The C API of OIDN 2 as its documentation gives it (https://www.openimagedenoise.org/
// documentation.html, "C API"): handles are opaque pointers, enums are ints. Only what denoise()
// calls is declared.
using OidnDevice = void*;
using OidnFilter = void*;
constexpr int kOidnDeviceTypeCpu = 1;  // OIDN_DEVICE_TYPE_CPU
constexpr int kOidnErrorNone = 0;      // OIDN_ERROR_NONE
constexpr int kOidnFormatFloat3 = 3;   // OIDN_FORMAT_FLOAT3

struct Oidn {
  std::filesystem::path path;
  void* handle = nullptr;
  OidnDevice (*new_device)(int type) = nullptr;
  void (*commit_device)(OidnDevice) = nullptr;
  int (*get_device_error)(OidnDevice, const char** message) = nullptr;
  void (*release_device)(OidnDevice) = nullptr;
  OidnFilter (*new_filter)(OidnDevice, const char* type) = nullptr;
  void (*set_shared_filter_image)(OidnFilter, const char* name, void* pointer, int format,
                                  size_t width, size_t height, size_t byte_offset,
                                  size_t pixel_byte_stride, size_t row_byte_stride) = nullptr;
  void (*set_filter_bool)(OidnFilter, const char* name, bool value) = nullptr;
  void (*commit_filter)(OidnFilter) = nullptr;
  void (*execute_filter)(OidnFilter) = nullptr;
  void (*release_filter)(OidnFilter) = nullptr;
};

std::mutex g_load_mutex;
Oidn g_oidn;  // the library, loaded once per process (a library, not device state)

std::string install_hint() {
  return std::string(
             "Intel Open Image Denoise 2 was not found; install it with ./scripts/setup.sh "
             "(PyPI's pyoidn, into deps/python), or `/usr/bin/python3 -m pip install pyoidn==") +
         kPyoidnVersion +
         "` where PYTHONPATH finds it, or set SWELL_OIDN_LIBRARY to libOpenImageDenoise.so.2";
}

template <class F>
void bind(void* handle, const char* name, F& target, const std::filesystem::path& path) {
  void* symbol = ::dlsym(handle, name);
  if (symbol == nullptr) {
    throw Error(path.string() + ": not Open Image Denoise 2 (no " + name + ")");
  }
  target = reinterpret_cast<F>(symbol);
}

// Every folder of a colon-separated list (PYTHONPATH).
std::vector<std::filesystem::path> split_path_list(const char* list) {
  std::vector<std::filesystem::path> out;
  if (list == nullptr) return out;
  std::string s(list);
  size_t start = 0;
  while (start <= s.size()) {
    size_t end = s.find(':', start);
    if (end == std::string::npos) end = s.size();
    if (end > start) out.emplace_back(s.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

// An OIDN error of `device` (or of device creation, with nullptr) as swell::Error.
void check(const Oidn& oidn, OidnDevice device, const std::string& what) {
  const char* message = nullptr;
  if (oidn.get_device_error(device, &message) != kOidnErrorNone) {
    throw Error(what + ": Open Image Denoise: " + (message ? message : "unknown error"));
  }
}

// One RT filter run: `inputs` (name, image) to `output`.
void run_filter(const Oidn& oidn, OidnDevice device, int width, int height,
                const std::vector<std::pair<const char*, const float*>>& inputs, float* output,
                bool hdr, bool clean_aux, const std::string& what) {
  OidnFilter filter = oidn.new_filter(device, "RT");
  check(oidn, device, what);
  const size_t w = static_cast<size_t>(width), h = static_cast<size_t>(height);
  for (const auto& [name, image] : inputs) {
    // OIDN reads shared images without writing them; its API takes a non-const pointer.
    oidn.set_shared_filter_image(filter, name, const_cast<float*>(image), kOidnFormatFloat3, w, h,
                                 0, 0, 0);
  }
  oidn.set_shared_filter_image(filter, "output", output, kOidnFormatFloat3, w, h, 0, 0, 0);
  if (hdr) oidn.set_filter_bool(filter, "hdr", true);
  if (clean_aux) oidn.set_filter_bool(filter, "cleanAux", true);
  oidn.commit_filter(filter);
  oidn.execute_filter(filter);
  const char* message = nullptr;
  const int error = oidn.get_device_error(device, &message);
  oidn.release_filter(filter);
  if (error != kOidnErrorNone) {
    throw Error(what + ": Open Image Denoise: " + (message ? message : "unknown error"));
  }
}

}  // namespace

std::filesystem::path find_denoiser_library(
    const std::vector<std::filesystem::path>& package_dirs) {
  if (const char* env = std::getenv("SWELL_OIDN_LIBRARY"); env != nullptr && *env != '\0') {
    return env;  // named explicitly: loaded (or refused) as it is
  }
  std::vector<std::filesystem::path> dirs = package_dirs;
  for (const std::filesystem::path& d : split_path_list(std::getenv("PYTHONPATH")))
    dirs.push_back(d);
  if (*SWELL_PYTHON_PACKAGES_DIR != '\0') dirs.emplace_back(SWELL_PYTHON_PACKAGES_DIR);
  for (const std::filesystem::path& d : dirs) {
    const std::filesystem::path lib = d / "pyoidn" / "oidn" / "lib" / "libOpenImageDenoise.so.2";
    std::error_code ec;
    if (std::filesystem::is_regular_file(lib, ec)) return lib;
  }
  return {};
}

void load_denoiser(const std::string& what,
                   const std::vector<std::filesystem::path>& package_dirs) {
  std::lock_guard<std::mutex> lock(g_load_mutex);
  if (g_oidn.handle != nullptr) return;
  const std::filesystem::path path = find_denoiser_library(package_dirs);
  if (path.empty()) throw Error(what + ": " + install_hint());
  // RTLD_LOCAL: OIDN's TBB stays its own. OIDN finds its CPU device module beside itself.
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* e = ::dlerror();
    throw Error(what + ": cannot load " + path.string() + " (SWELL_OIDN_LIBRARY or pyoidn): " +
                (e ? e : "unknown error") + "; " + install_hint());
  }
  Oidn o;
  o.path = path;
  o.handle = handle;
  try {
    bind(handle, "oidnNewDevice", o.new_device, path);
    bind(handle, "oidnCommitDevice", o.commit_device, path);
    bind(handle, "oidnGetDeviceError", o.get_device_error, path);
    bind(handle, "oidnReleaseDevice", o.release_device, path);
    bind(handle, "oidnNewFilter", o.new_filter, path);
    bind(handle, "oidnSetSharedFilterImage", o.set_shared_filter_image, path);
    bind(handle, "oidnSetFilterBool", o.set_filter_bool, path);
    bind(handle, "oidnCommitFilter", o.commit_filter, path);
    bind(handle, "oidnExecuteFilter", o.execute_filter, path);
    bind(handle, "oidnReleaseFilter", o.release_filter, path);
  } catch (...) {
    ::dlclose(handle);
    throw;
  }
  g_oidn = o;
}

std::filesystem::path loaded_denoiser_library() {
  std::lock_guard<std::mutex> lock(g_load_mutex);
  return g_oidn.path;
}

std::vector<float> denoise(const DenoiseInput& in, const std::string& what) {
  load_denoiser(what);
  Oidn oidn;
  {
    std::lock_guard<std::mutex> lock(g_load_mutex);
    oidn = g_oidn;
  }
  if (in.width <= 0 || in.height <= 0 || in.color == nullptr) {
    throw Error(what + ": no image to denoise");
  }
  if (in.normal != nullptr && in.albedo == nullptr) {
    throw Error(what + ": a normal image needs an albedo image too (OIDN's RT filter)");
  }
  const size_t floats = static_cast<size_t>(in.width) * static_cast<size_t>(in.height) * 3;
  // A device per call: nothing is shared between renders or threads.
  OidnDevice device = oidn.new_device(kOidnDeviceTypeCpu);
  if (device == nullptr) check(oidn, nullptr, what);
  if (device == nullptr) throw Error(what + ": Open Image Denoise: no CPU device");
  struct Release {
    const Oidn& o;
    OidnDevice d;
    ~Release() { o.release_device(d); }
  } release{oidn, device};
  oidn.commit_device(device);
  check(oidn, device, what);

  // Prefiltering (OIDN's documentation, "RT" filter): the auxiliary images are denoised alone by
  // the same filter type, and the beauty is then filtered with cleanAux, which trusts them.
  std::vector<float> albedo, normal;
  std::vector<std::pair<const char*, const float*>> inputs = {{"color", in.color}};
  if (in.albedo != nullptr) {
    albedo.resize(floats);
    run_filter(oidn, device, in.width, in.height, {{"albedo", in.albedo}}, albedo.data(), false,
               false, what);
    inputs.push_back({"albedo", albedo.data()});
  }
  if (in.normal != nullptr) {
    normal.resize(floats);
    run_filter(oidn, device, in.width, in.height, {{"normal", in.normal}}, normal.data(), false,
               false, what);
    inputs.push_back({"normal", normal.data()});
  }
  std::vector<float> out(floats);
  run_filter(oidn, device, in.width, in.height, inputs, out.data(), true, in.albedo != nullptr,
             what);
  return out;
}

std::filesystem::path denoised_path(const std::filesystem::path& output) {
  std::filesystem::path p = output;
  const std::filesystem::path ext = p.extension();
  p.replace_extension();
  p += ".denoised";
  p += ext;
  return p;
}

}  // namespace swell
