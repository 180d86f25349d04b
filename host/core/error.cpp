#include "core/error.h"

#include <cstdio>

namespace swell {

void print_warning(const std::string& message) {
  std::fprintf(stderr, "swell: warning: %s\n", message.c_str());
}

void print_warnings(const Warnings& warnings) {
  for (const std::string& m : warnings.messages) print_warning(m);
}

}  // namespace swell
