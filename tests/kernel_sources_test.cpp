// The include expansion of the embedded kernel sources (host/cl/kernel_sources.cpp).
#include <gtest/gtest.h>

#include <string>

#include "cl/kernel_sources.h"
#include "core/error.h"

namespace swell {
namespace {

size_t count_of(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) {
    ++n;
  }
  return n;
}

// An ordinary header is expanded at its first #include only, like #pragma once.
TEST(KernelSources, OrdinaryHeaderIsExpandedOnce) {
  SourceFiles files = {{"root.cl", "#include \"a.h\"\n#include \"a.h\"\nkernel\n"},
                       {"a.h", "int a_marker;\n"}};
  std::string out = expand_includes(files, "root.cl");
  EXPECT_EQ(count_of(out, "int a_marker;"), 1u) << out;
  EXPECT_EQ(count_of(out, "kernel"), 1u) << out;
}

// A header with the repeatable line is expanded at every #include (the shading headers, once
// per lane width), and an include cycle through it still ends.
TEST(KernelSources, RepeatableHeaderIsExpandedAtEveryInclude) {
  SourceFiles files = {
      {"root.cl", "#include \"t.h\"\n#define W 8\n#include \"t.h\"\n"},
      {"t.h", "// swell: expanded at every include\nint t_marker;\n#include \"t.h\"\n"}};
  std::string out = expand_includes(files, "root.cl");
  EXPECT_EQ(count_of(out, "int t_marker;"), 2u) << out;
}

TEST(KernelSources, MissingIncludeNamesTheFileAndLine) {
  SourceFiles files = {{"root.cl", "int x;\n#include \"absent.h\"\n"}};
  try {
    expand_includes(files, "root.cl");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("root.cl:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("absent.h"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace swell
