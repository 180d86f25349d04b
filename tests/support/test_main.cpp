// The tests' main: each test process gets a folder of its own as TMPDIR, so ctest can run tests
// in parallel (scripts/test.sh runs `ctest -j`). The tests and the swell commands they start
// write their files under std::filesystem::temp_directory_path(), which reads TMPDIR; without
// this, two tests of one executable would share (and remove) the same files.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <system_error>

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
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
