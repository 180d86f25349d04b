#include "cl/program.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "core/error.h"
#include "core/hash.h"
#include "kernels/shared/device_types.h"

namespace swell {

std::string default_build_options() {
  // The layout constants of kernels/shared/device_types.h as the host was compiled with them,
  // so the kernels read the BVH the host built.
  return "-cl-std=CL1.2 -DSWELL_BVH_WIDTH=" + std::to_string(SWELL_BVH_WIDTH) +
         " -DSWELL_BLOCK_SIZE=" + std::to_string(SWELL_BLOCK_SIZE);
}

std::filesystem::path user_cache_dir() {
  if (const char* d = std::getenv("SWELL_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
    return std::filesystem::path(x) / "swell";
  if (const char* home = std::getenv("HOME"); home && *home) {
    return std::filesystem::path(home) / ".cache" / "swell";
  }
  return {};
}

namespace {

// FNV-1a of everything the compiled binary depends on, each part followed by a 0xff separator.
std::string cache_key(const std::string& source, const std::string& options, const DeviceInfo& d) {
  uint64_t h = kFnv1aOffset;
  const unsigned char separator = 0xff;
  for (const std::string* part :
       {&source, &options, &d.name, &d.driver_version, &d.platform_name, &d.opencl_c_version}) {
    h = fnv1a(part->data(), part->size(), h);
    h = fnv1a(&separator, 1, h);
  }
  return hex64(h);
}

// user_cache_dir(); empty when caching is off or no folder is known. Off by default on PoCL: it
// caches compiled kernels itself (POCL_KERNEL_CACHE, on by default), and a program created from a
// binary misses that cache, so start-up measured 1.6 s with swell's cache against 0.1 s with PoCL's
// alone. SWELL_KERNEL_CACHE=0 or 1 forces it off or on.
std::filesystem::path cache_dir(const DeviceInfo& device) {
  const char* force = std::getenv("SWELL_KERNEL_CACHE");
  if (force && std::string(force) == "0") return {};
  bool pocl = device.platform_name.find("Portable Computing Language") != std::string::npos;
  if (pocl && !(force && std::string(force) == "1")) return {};
  return user_cache_dir();
}

[[noreturn]] void throw_build_error(const cl::Program& program, const DeviceContext& device,
                                    std::string_view root, cl_int code) {
  std::string log;
  try {
    log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device.info.device);
  } catch (const cl::Error&) {
    log = "(no build log available)";
  }
  throw Error("building kernel program " + std::string(root) + " for device '" + device.info.name +
              "' failed (" + cl_error_name(code) + "); build log:\n" + log);
}

// The program from a cached binary, or an empty program when there is none or it does not load.
cl::Program load_cached(const DeviceContext& device, const std::filesystem::path& file,
                        const std::string& options) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return {};
  std::vector<unsigned char> binary((std::istreambuf_iterator<char>(in)), {});
  try {
    cl::Program program(device.context, {device.info.device}, cl::Program::Binaries{binary});
    program.build({device.info.device}, options.c_str());
    return program;
  } catch (const cl::Error&) {
    std::error_code ec;
    std::filesystem::remove(file, ec);  // stale or foreign: rebuild from source
    return {};
  }
}

void store_cached(const cl::Program& program, const std::filesystem::path& file) {
  try {
    std::vector<std::vector<unsigned char>> binaries = program.getInfo<CL_PROGRAM_BINARIES>();
    if (binaries.size() != 1 || binaries[0].empty()) return;
    std::error_code ec;
    std::filesystem::create_directories(file.parent_path(), ec);
    std::filesystem::path tmp = file;
    tmp += ".tmp-" + std::to_string(::getpid());
    {
      std::ofstream out(tmp, std::ios::binary);
      out.write(reinterpret_cast<const char*>(binaries[0].data()),
                static_cast<std::streamsize>(binaries[0].size()));
      if (!out) return;
    }
    std::filesystem::rename(tmp, file, ec);
    if (ec) std::filesystem::remove(tmp, ec);
  } catch (const std::exception&) {
    // A cache that cannot be written only costs the next start-up a compile.
  }
}

}  // namespace

cl::Program build_program(const DeviceContext& device, const SourceFiles& files,
                          std::string_view root, const std::string& options) {
  std::string source = expand_includes(files, root);
  std::filesystem::path dir = cache_dir(device.info);
  std::filesystem::path cached = dir.empty()
                                     ? std::filesystem::path()
                                     : dir / (cache_key(source, options, device.info) + ".bin");
  if (!cached.empty()) {
    cl::Program program = load_cached(device, cached, options);
    if (program()) return program;
  }
  cl::Program program(device.context, source);
  try {
    program.build({device.info.device}, options.c_str());
  } catch (const cl::Error& e) {
    throw_build_error(program, device, root, e.err());
  }
  if (!cached.empty()) store_cached(program, cached);
  return program;
}

}  // namespace swell
