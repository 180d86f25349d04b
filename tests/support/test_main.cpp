// The tests' main: each test process gets a folder of its own as TMPDIR, so ctest can run tests
// in parallel (scripts/test.sh runs `ctest -j`). The tests and the swell commands they start
// write their files under std::filesystem::temp_directory_path(), which reads TMPDIR; without
// this, two tests of one executable would share (and remove) the same files.
//
// It also picks the OpenCL implementation the tests see, from SWELL_TEST_IMPLEMENTATION
// (tests/CMakeLists.txt registers the device-independent tests once per implementation):
// - unset or `pocl`: PoCL alone, as before Intel's runtime was installed (SWELL_NO_INTEL_OPENCL=1);
// - `intel`: Intel's CPU runtime alone (ocl-icd reads only its ICD); every test skips, saying why,
//   where it is not installed;
// - `all`: every implementation installed (the tests across implementations).
// The swell commands the tests start inherit the choice through the environment.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

#include "cl/device.h"

namespace {

// Skips every test when Intel's runtime is not what the tests see.
class IntelOnly : public testing::Environment {
 public:
  void SetUp() override {
    std::string why;
    try {
      for (const swell::DeviceInfo& d : swell::list_devices()) {
        if (d.platform_name.find("Intel") != std::string::npos) return;
      }
      why = "it lists no device";
    } catch (const std::exception& e) {
      why = e.what();
    }
    GTEST_SKIP() << "needs Intel's CPU OpenCL runtime (installed by scripts/setup.sh into "
                 << SWELL_TEST_INTEL_OPENCL_DIR << "): " << why;
  }
};

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  const char* implementation = std::getenv("SWELL_TEST_IMPLEMENTATION");
  const std::string which = implementation ? implementation : "pocl";
  if (which == "intel") {
    const std::string vendors = std::string(SWELL_TEST_INTEL_OPENCL_DIR) + "/vendors-intel";
    setenv("OCL_ICD_VENDORS", vendors.c_str(), 1);
    testing::AddGlobalTestEnvironment(new IntelOnly);
  } else if (which == "pocl") {
    setenv("SWELL_NO_INTEL_OPENCL", "1", 1);
  } else if (which != "all") {
    std::fprintf(stderr, "swell tests: SWELL_TEST_IMPLEMENTATION=%s: expected pocl, intel or all\n",
                 which.c_str());
    return 1;
  }
  std::string pattern = (std::filesystem::temp_directory_path() / "swell_test_XXXXXX").string();
  const char* dir = mkdtemp(pattern.data());
  if (dir == nullptr) {
    std::perror("swell tests: cannot create a temporary folder");
    return 1;
  }
  setenv("TMPDIR", dir, 1);
  int result = RUN_ALL_TESTS();
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
  return result;
}
