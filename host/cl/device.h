// OpenCL platforms and devices: listing, choosing one from a --device spec, and the context and
// profiling queue swell runs on.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cl/opencl.h"

namespace swell {

struct DeviceInfo {
  int index = 0;  // position in list_devices(), across all platforms
  cl::Platform platform;
  cl::Device device;
  std::string platform_name;
  std::string platform_vendor;   // "The pocl project", "Intel(R) Corporation"
  std::string platform_version;  // the implementation's own version string
  std::string name;
  std::string vendor;
  std::string type;  // "CPU", "GPU", "accelerator" or "other"
  bool is_cpu = false;
  uint32_t compute_units = 0;
  uint64_t global_memory = 0;
  uint64_t max_allocation = 0;
  size_t max_work_group_size = 0;
  std::string opencl_c_version;
  std::string driver_version;
};

// Every device of every platform: PoCL's platform first (so that index 0 and the default device
// are what they were before a second implementation was installed), then the others by platform
// name, so the indices do not depend on the order the ICD loader reads its vendors folder in.
// Throws swell::Error saying how to install PoCL when there is no OpenCL platform at all.
//
// Intel's CPU runtime, where scripts/setup.sh installed it into this checkout, is listed beside
// the system's ICDs: before the first OpenCL call, swell points ocl-icd at the checkout's vendors
// folder (OCL_ICD_VENDORS), unless OCL_ICD_VENDORS or OPENCL_VENDOR_PATH is set already or
// SWELL_NO_INTEL_OPENCL=1 (docs/devices-and-mpi.md, "Two OpenCL implementations").
std::vector<DeviceInfo> list_devices();

// For a process that opens the devices of one --device spec and no others (`swell render`), as
// its first OpenCL call: where the spec names PoCL alone (the default, or entries naming pocl,
// pthread or basic) and the system has PoCL, Intel's runtime is not loaded, since ocl-icd opens
// every driver it lists at the first call and Intel's takes about 90 MB (docs/devices-and-mpi.md).
// Other processes (the Python module, the tests) see every device, whatever they choose later.
void load_opencl_drivers_for(const std::string& device_spec);
// Whether a --device spec names PoCL's devices alone: the default (the first CPU device, PoCL's,
// which is listed first) or entries that each contain pocl, portable, pthread or basic (PoCL's
// vendor and platform, its device kinds). Indices count every platform's devices, so they do not.
bool device_spec_names_pocl_alone(const std::string& spec);

// The device a --device spec names: an index into list_devices(), or a case-insensitive substring
// of the platform name or vendor (`pocl`, `intel`), else of the device name (`pthread`); an empty
// spec picks the first CPU device (else the first device). Throws swell::Error listing the
// devices when nothing matches.
DeviceInfo select_device(const std::string& spec);

// The devices a --device list names: indices or names (as select_device reads them) separated by
// commas, or `all` for every device; an empty spec is the one default device. Throws
// swell::Error naming the option for an empty entry, a device listed twice, or one that matches
// nothing.
std::vector<DeviceInfo> select_devices(const std::string& spec);

// A human-readable table of list_devices(), for `swell devices` and error messages.
std::string format_device_table(const std::vector<DeviceInfo>& devices);

// A device with its context and an in-order queue with profiling enabled.
struct DeviceContext {
  explicit DeviceContext(const DeviceInfo& info);
  DeviceInfo info;
  cl::Context context;
  cl::CommandQueue queue;
};

// A readable name for an OpenCL error code.
std::string cl_error_name(cl_int code);

}  // namespace swell
