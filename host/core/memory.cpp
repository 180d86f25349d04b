#include "core/memory.h"

#include <sys/resource.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <unistd.h>

#include <fstream>
#include <limits>

#include "core/error.h"

namespace swell {

uint64_t address_space_left() {
  rlimit limit{};
  if (::getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) {
    return std::numeric_limits<uint64_t>::max();
  }
  // The first number of /proc/self/statm: the pages mapped now.
  uint64_t pages = 0;
  std::ifstream("/proc/self/statm") >> pages;
  const uint64_t mapped = pages * static_cast<uint64_t>(::sysconf(_SC_PAGESIZE));
  const uint64_t cap = static_cast<uint64_t>(limit.rlim_cur);
  return mapped < cap ? cap - mapped : 0;
}

std::string mib_text(uint64_t bytes) {
  return std::to_string((bytes >> 20) + ((bytes & ((1u << 20) - 1)) != 0 ? 1 : 0)) + " MiB";
}

void throw_out_of_host_memory(const std::string& what, uint64_t bytes) {
  throw Error("out of host memory for " + what + " (" + mib_text(bytes) + ")");
}

void return_free_memory() {
#if defined(__GLIBC__)
  ::malloc_trim(0);
#endif
}

}  // namespace swell
