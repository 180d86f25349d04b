// FNV-1a, 64-bit (Fowler, Noll, Vo): a fast, stable hash for cache keys and scene identities.
// Not cryptographic; collisions only cost a cache miss or a refused resume.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace swell {

constexpr uint64_t kFnv1aOffset = 14695981039346656037ull;

inline uint64_t fnv1a(const void* data, size_t n, uint64_t h = kFnv1aOffset) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

// The hash as 16 lowercase hex digits.
inline std::string hex64(uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace swell
