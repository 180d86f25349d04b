// Host memory: how much this process may still allocate, and big allocations that say what
// needed the memory when there is none left.
#pragma once

#include <cstdint>
#include <new>
#include <string>
#include <utility>

namespace swell {

// The address space this process may still map under its limit (RLIMIT_AS, `ulimit -v`), less
// what it maps now; UINT64_MAX when there is no limit. On a CPU device the device's memory is the
// host's, so its budget counts this as well as the device's global memory.
uint64_t address_space_left();

// "1234 MiB", rounded up.
std::string mib_text(uint64_t bytes);

// Throws swell::Error "out of host memory for <what> (<bytes> MiB)".
[[noreturn]] void throw_out_of_host_memory(const std::string& what, uint64_t bytes);

// Runs `allocate`, turning std::bad_alloc into throw_out_of_host_memory(what, bytes), so that a
// big allocation that fails is named instead of ending the process.
template <class F>
decltype(auto) allocating(const std::string& what, uint64_t bytes, F&& allocate) {
  try {
    return std::forward<F>(allocate)();
  } catch (const std::bad_alloc&) {
    throw_out_of_host_memory(what, bytes);
  }
}

}  // namespace swell
