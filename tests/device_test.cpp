// Device selection and device swapping. ctest runs this with POCL_DEVICES="pthread basic", so
// PoCL exposes its single-threaded `basic` device next to the `pthread` one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "core/error.h"
#include "render/auto_device.h"
#include "scene/scene_file.h"
#include "support/image_stats.h"
#include "support/test_support.h"

namespace swell {
namespace {

bool has_device(const std::string& needle) {
  return test::device_named(needle) != nullptr;
}

TEST(Devices, SelectByIndexNameAndDefault) {
  std::vector<DeviceInfo> all = list_devices();
  ASSERT_FALSE(all.empty());
  for (const DeviceInfo& d : all) {
    EXPECT_EQ(select_device(std::to_string(d.index)).name, d.name);
    EXPECT_FALSE(d.name.empty());
    EXPECT_GT(d.compute_units, 0u);
    EXPECT_GT(d.global_memory, 0u);
    EXPECT_NE(d.opencl_c_version.find("OpenCL C"), std::string::npos);
  }
  EXPECT_TRUE(select_device("").is_cpu);
  if (has_device("basic")) {
    EXPECT_NE(select_device("BASIC").name.find("basic"), std::string::npos);  // case-insensitive
    EXPECT_NE(select_device("pthread").name.find("pthread"), std::string::npos);
  }
  // A platform name matches too.
  EXPECT_EQ(select_device(all.front().platform_name.substr(0, 8)).index, all.front().index);
}

// With one implementation, --device auto is its first CPU device, with nothing to measure or cache
// (implementations_test.cpp tests the calibration with two).
// The specs for which `swell render` leaves Intel's runtime unloaded (load_opencl_drivers_for):
// those that can only name PoCL's devices.
TEST(Devices, SpecsThatNamePoclAlone) {
  for (const char* spec : {"", "pocl", "PoCL", "pthread", "basic", "Portable", "pocl,basic"}) {
    EXPECT_TRUE(device_spec_names_pocl_alone(spec)) << "'" << spec << "'";
  }
  for (const char* spec : {"0", "1", "intel", "all", "auto", "pocl,intel", "p", "cpu"}) {
    EXPECT_FALSE(device_spec_names_pocl_alone(spec)) << "'" << spec << "'";
  }
}

TEST(Devices, AutoWithOneImplementationPicksIt) {
  std::vector<DeviceInfo> all = list_devices();
  const std::string platform = all.front().platform_name;
  if (std::any_of(all.begin(), all.end(),
                  [&](const DeviceInfo& d) { return d.is_cpu && d.platform_name != platform; })) {
    GTEST_SKIP() << "several CPU implementations are listed";
  }
  AutoChoice choice = choose_auto_device("");
  EXPECT_EQ(choice.device.index, select_device("").index);
  EXPECT_EQ(choice.how, "the only CPU implementation");
}

// `pocl` and `intel` name the implementations by platform vendor and name.
TEST(Devices, ImplementationsByName) {
  for (const DeviceInfo& d : list_devices()) {
    if (d.platform_name.find("Portable Computing Language") != std::string::npos) {
      EXPECT_EQ(select_device("pocl").platform_name, d.platform_name);
    }
    if (d.platform_name.find("Intel") != std::string::npos) {
      EXPECT_EQ(select_device("intel").platform_name, d.platform_name);
    }
  }
}

TEST(Devices, NoMatchListsTheDevices) {
  try {
    select_device("no-such-device-xyz");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("--device no-such-device-xyz"), std::string::npos) << m;
    EXPECT_NE(m.find(list_devices().front().name), std::string::npos) << m;
  }
  EXPECT_THROW(select_device("99"), Error);
}

// The same kernels on PoCL's single-threaded `basic` device and its `pthread` device render the
// same image: within noise with different seeds (|z| < 5 for the image and every 8x8 block), and
// with the same seed to within float rounding.
TEST(Devices, BasicAndPthreadRenderTheSameImage) {
  SWELL_REQUIRE_DEFAULT_SCENE();
  auto basic = test::device_named("basic");
  auto pthread = test::device_named("pthread");
  if (!basic || !pthread) GTEST_SKIP() << "needs PoCL's basic and pthread devices (POCL_DEVICES)";
  test::ProjectScene cornell = test::cornell_box();
  const Scene& scene = cornell.scene;
  RenderSettings s;
  s.width = s.height = 64;
  s.spp = 32;
  RenderResult a = test::render(*pthread, scene, s, cornell.camera);
  RenderResult same_seed = test::render(*basic, scene, s, cornell.camera);
  s.seed = 77;
  RenderResult b = test::render(*basic, scene, s, cornell.camera);
  test::NoiseAgreement n =
      test::compare_within_noise(a.film.mean_rgb(), b.film.mean_rgb(), 64, 64, 8);
  EXPECT_LT(n.whole_image_z, 5.0);
  EXPECT_LT(n.worst_block_z, 5.0);
  std::vector<float> x = a.film.mean_rgb(), y = same_seed.film.mean_rgb();
  double max_diff = 0.0;
  for (size_t i = 0; i < x.size(); ++i)
    max_diff = std::max(max_diff, std::fabs(double(x[i]) - y[i]));
  EXPECT_LT(max_diff, 1e-3);
  EXPECT_EQ(a.stats.device.find("pthread") != std::string::npos, true);
  EXPECT_EQ(b.stats.device.find("basic") != std::string::npos, true);
}

}  // namespace
}  // namespace swell
