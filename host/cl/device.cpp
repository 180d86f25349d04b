#include "cl/device.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include "core/error.h"

namespace swell {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\0' || std::isspace(static_cast<unsigned char>(s.back())))) {
    s.pop_back();
  }
  return s;
}

std::string type_name(cl_device_type type) {
  if (type & CL_DEVICE_TYPE_GPU) return "GPU";
  if (type & CL_DEVICE_TYPE_CPU) return "CPU";
  if (type & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
  return "other";
}

constexpr const char* kInstallHint =
    "install an OpenCL driver, e.g. PoCL for the CPU: sudo apt-get install pocl-opencl-icd "
    "(then `clinfo -l` should list a device)";

bool is_pocl(const std::string& platform_name) {
  return platform_name.find("Portable Computing Language") != std::string::npos;
}

#ifdef SWELL_INTEL_OPENCL_VENDORS
// Whether the checkout's vendors folder lists PoCL's ICD beside Intel's (setup.sh links every
// system ICD there), so that PoCL is there without it.
bool system_has_pocl() {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(SWELL_INTEL_OPENCL_VENDORS, ec)) {
    if (entry.path().extension() != ".icd") continue;
    std::ifstream icd(entry.path());
    std::string library;
    std::getline(icd, library);
    if (lower(library).find("pocl") != std::string::npos) return true;
  }
  return false;
}
#endif

// Points ocl-icd (Debian's ICD loader, which the build links) at the vendors folder that
// scripts/setup.sh wrote beside Intel's runtime in this checkout: Intel's ICD and links to every
// system ICD. It must happen before the loader's first call, which reads the variable once per
// process; child processes (the tests' `swell render`, mpirun's ranks) inherit it. Nothing is
// written outside the checkout, so other checkouts and programs on the machine are unaffected.
// With `intel_wanted` false (load_opencl_drivers_for a spec that names PoCL alone,
// device_spec_names_pocl_alone) the folder is left out where the system has PoCL: ocl-icd opens
// every ICD it lists at the first call, and Intel's runtime takes about 90 MB of a process that
// never uses it.
void use_checkout_opencl_vendors(bool intel_wanted = true) {
#ifdef SWELL_INTEL_OPENCL_VENDORS
  static std::once_flag once;
  std::call_once(once, [intel_wanted] {
    const auto set = [](const char* name) {
      const char* v = std::getenv(name);
      return v && *v;
    };
    if (set("OCL_ICD_VENDORS") || set("OPENCL_VENDOR_PATH")) return;  // the user's choice
    if (const char* off = std::getenv("SWELL_NO_INTEL_OPENCL"); off && std::string(off) == "1") {
      return;
    }
    std::error_code ec;
    if (!std::filesystem::is_directory(SWELL_INTEL_OPENCL_VENDORS, ec)) return;
    if (!intel_wanted && system_has_pocl()) return;
    ::setenv("OCL_ICD_VENDORS", SWELL_INTEL_OPENCL_VENDORS, 0);
  });
#else
  (void)intel_wanted;
#endif
}

}  // namespace

bool device_spec_names_pocl_alone(const std::string& spec) {
  if (spec.empty()) return true;
  std::stringstream entries(lower(spec));
  std::string entry;
  while (std::getline(entries, entry, ',')) {
    bool pocl = false;
    for (const char* word : {"pocl", "portable", "pthread", "basic"}) {
      pocl = pocl || entry.find(word) != std::string::npos;
    }
    if (!pocl) return false;
  }
  return true;
}

void load_opencl_drivers_for(const std::string& device_spec) {
  use_checkout_opencl_vendors(!device_spec_names_pocl_alone(device_spec));
}

std::vector<DeviceInfo> list_devices() {
  use_checkout_opencl_vendors();
  std::vector<cl::Platform> platforms;
  try {
    cl::Platform::get(&platforms);
  } catch (const cl::Error& e) {
    // The ICD loader reports CL_PLATFORM_NOT_FOUND_KHR (-1001) when no driver is installed.
    throw Error(std::string("no OpenCL platform found (") + cl_error_name(e.err()) +
                "): " + kInstallHint);
  }
  if (platforms.empty()) throw Error(std::string("no OpenCL platform found: ") + kInstallHint);
  std::vector<std::pair<std::string, cl::Platform>> named;
  for (const cl::Platform& platform : platforms) {
    named.emplace_back(trim(platform.getInfo<CL_PLATFORM_NAME>()), platform);
  }
  std::stable_sort(named.begin(), named.end(), [](const auto& a, const auto& b) {
    if (is_pocl(a.first) != is_pocl(b.first)) return is_pocl(a.first);
    return a.first < b.first;
  });
  std::vector<DeviceInfo> out;
  for (const auto& [platform_name, platform] : named) {
    std::vector<cl::Device> devices;
    try {
      platform.getDevices(CL_DEVICE_TYPE_ALL, &devices);
    } catch (const cl::Error&) {
      continue;  // CL_DEVICE_NOT_FOUND: a platform without devices
    }
    for (const cl::Device& device : devices) {
      DeviceInfo d;
      d.index = static_cast<int>(out.size());
      d.platform = platform;
      d.device = device;
      d.platform_name = platform_name;
      d.platform_vendor = trim(platform.getInfo<CL_PLATFORM_VENDOR>());
      d.platform_version = trim(platform.getInfo<CL_PLATFORM_VERSION>());
      d.name = trim(device.getInfo<CL_DEVICE_NAME>());
      d.vendor = trim(device.getInfo<CL_DEVICE_VENDOR>());
      cl_device_type type = device.getInfo<CL_DEVICE_TYPE>();
      d.type = type_name(type);
      d.is_cpu = (type & CL_DEVICE_TYPE_CPU) != 0;
      d.compute_units = device.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
      d.global_memory = device.getInfo<CL_DEVICE_GLOBAL_MEM_SIZE>();
      d.max_allocation = device.getInfo<CL_DEVICE_MAX_MEM_ALLOC_SIZE>();
      d.max_work_group_size = device.getInfo<CL_DEVICE_MAX_WORK_GROUP_SIZE>();
      d.opencl_c_version = trim(device.getInfo<CL_DEVICE_OPENCL_C_VERSION>());
      d.driver_version = trim(device.getInfo<CL_DRIVER_VERSION>());
      out.push_back(d);
    }
  }
  if (out.empty()) throw Error(std::string("no OpenCL device found: ") + kInstallHint);
  return out;
}

std::string format_device_table(const std::vector<DeviceInfo>& devices) {
  // Columns as wide as their longest entry: device names are how users pick a device.
  int platform_w = 8, device_w = 6, vendor_w = 6;
  for (const DeviceInfo& d : devices) {
    platform_w = std::max(platform_w, static_cast<int>(d.platform_name.size()));
    device_w = std::max(device_w, static_cast<int>(d.name.size()));
    vendor_w = std::max(vendor_w, static_cast<int>(d.vendor.size()));
  }
  std::ostringstream s;
  char line[1024];
  std::snprintf(line, sizeof line, "%-5s  %-*s  %-*s  %-*s  %-11s  %3s  %10s  %s\n", "index",
                platform_w, "platform", device_w, "device", vendor_w, "vendor", "type", "CUs",
                "memory", "OpenCL C");
  s << line;
  for (const DeviceInfo& d : devices) {
    std::snprintf(line, sizeof line, "%-5d  %-*s  %-*s  %-*s  %-11s  %3u  %6.1f GiB  %s\n", d.index,
                  platform_w, d.platform_name.c_str(), device_w, d.name.c_str(), vendor_w,
                  d.vendor.c_str(), d.type.c_str(), d.compute_units,
                  static_cast<double>(d.global_memory) / (1024.0 * 1024.0 * 1024.0),
                  d.opencl_c_version.c_str());
    s << line;
  }
  return s.str();
}

DeviceInfo select_device(const std::string& spec) {
  std::vector<DeviceInfo> devices = list_devices();
  if (spec.empty()) {
    for (const DeviceInfo& d : devices) {
      if (d.is_cpu) return d;
    }
    return devices.front();
  }
  bool numeric =
      std::all_of(spec.begin(), spec.end(), [](unsigned char c) { return std::isdigit(c); });
  if (numeric) {
    // An index of any length: one beyond 64 bits matches no device, like one beyond the list.
    size_t index = 0;
    const auto [end, ec] = std::from_chars(spec.data(), spec.data() + spec.size(), index);
    if (ec == std::errc() && index < devices.size()) return devices[index];
    throw Error("--device " + spec + ": there is no device " + spec + " (the indices are 0.." +
                std::to_string(devices.size() - 1) + "); the devices are:\n" +
                format_device_table(devices));
  } else {
    // Platforms first: on an Intel CPU, PoCL's device is called "pthread-...-Intel(R) Xeon ...",
    // yet `--device intel` means Intel's platform.
    std::string needle = lower(spec);
    for (const DeviceInfo& d : devices) {
      if (lower(d.platform_name).find(needle) != std::string::npos ||
          lower(d.platform_vendor).find(needle) != std::string::npos) {
        return d;
      }
    }
    for (const DeviceInfo& d : devices) {
      if (lower(d.name).find(needle) != std::string::npos) return d;
    }
  }
  throw Error("--device " + spec +
              ": no OpenCL device matches (give an index or part of a platform or device "
              "name); the devices are:\n" +
              format_device_table(devices));
}

std::vector<DeviceInfo> select_devices(const std::string& spec) {
  if (spec.find(',') == std::string::npos && lower(spec) != "all") return {select_device(spec)};
  if (lower(spec) == "all") return list_devices();
  std::vector<DeviceInfo> chosen;
  size_t start = 0;
  for (;;) {
    const size_t comma = spec.find(',', start);
    const std::string entry =
        spec.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (entry.empty()) {
      throw Error("--device " + spec +
                  ": an empty entry in the list (give device indices or names separated by "
                  "commas, or all)");
    }
    DeviceInfo d = select_device(entry);
    for (const DeviceInfo& c : chosen) {
      if (c.index == d.index) {
        throw Error("--device " + spec + ": device " + std::to_string(d.index) + " (" + d.name +
                    ") is listed twice");
      }
    }
    chosen.push_back(d);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return chosen;
}

DeviceContext::DeviceContext(const DeviceInfo& device_info)
    : info(device_info),
      context(info.device),
      queue(context, info.device, CL_QUEUE_PROFILING_ENABLE) {
  // Buffers are uploaded in the host's byte order, and the kernels read the BVH's byte-packed
  // child bounds as words (bvh_traverse.h): both need a little-endian device.
  if (!info.device.getInfo<CL_DEVICE_ENDIAN_LITTLE>()) {
    throw Error("device " + info.name + " is big-endian; swell needs a little-endian device");
  }
}

std::string cl_error_name(cl_int code) {
  switch (code) {
#define SWELL_CL_ERROR(name) \
  case name:                 \
    return #name;
    SWELL_CL_ERROR(CL_DEVICE_NOT_FOUND)
    SWELL_CL_ERROR(CL_DEVICE_NOT_AVAILABLE)
    SWELL_CL_ERROR(CL_COMPILER_NOT_AVAILABLE)
    SWELL_CL_ERROR(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    SWELL_CL_ERROR(CL_OUT_OF_RESOURCES)
    SWELL_CL_ERROR(CL_OUT_OF_HOST_MEMORY)
    SWELL_CL_ERROR(CL_BUILD_PROGRAM_FAILURE)
    SWELL_CL_ERROR(CL_INVALID_VALUE)
    SWELL_CL_ERROR(CL_INVALID_DEVICE)
    SWELL_CL_ERROR(CL_INVALID_BINARY)
    SWELL_CL_ERROR(CL_INVALID_BUILD_OPTIONS)
    SWELL_CL_ERROR(CL_INVALID_PROGRAM_EXECUTABLE)
    SWELL_CL_ERROR(CL_INVALID_KERNEL_NAME)
    SWELL_CL_ERROR(CL_INVALID_KERNEL_ARGS)
    SWELL_CL_ERROR(CL_INVALID_ARG_INDEX)
    SWELL_CL_ERROR(CL_INVALID_ARG_VALUE)
    SWELL_CL_ERROR(CL_INVALID_ARG_SIZE)
    SWELL_CL_ERROR(CL_INVALID_WORK_GROUP_SIZE)
    SWELL_CL_ERROR(CL_INVALID_WORK_ITEM_SIZE)
    SWELL_CL_ERROR(CL_INVALID_GLOBAL_WORK_SIZE)
    SWELL_CL_ERROR(CL_INVALID_BUFFER_SIZE)
    SWELL_CL_ERROR(CL_INVALID_MEM_OBJECT)
    SWELL_CL_ERROR(CL_INVALID_COMMAND_QUEUE)
    SWELL_CL_ERROR(CL_INVALID_CONTEXT)
#undef SWELL_CL_ERROR
    case -1001:
      return "CL_PLATFORM_NOT_FOUND_KHR";
    default:
      return "OpenCL error " + std::to_string(code);
  }
}

}  // namespace swell
