// Host memory: how much this process may still allocate, and big allocations that say what
// needed the memory when there is none left.
#pragma once

#include <cstddef>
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

// Allocates on 4096-byte boundaries: host arrays that a CPU device reads in place
// (CL_MEM_USE_HOST_PTR). PoCL reads them in place at any alignment (measured); Intel's CPU
// runtime only when they are page aligned (Intel, "OpenCL Developer Guide for Intel Core and
// Xeon Processors": "Mapping Memory Objects").
template <class T>
struct PageAlignedAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlignment{4096};
  PageAlignedAllocator() = default;
  template <class U>
  PageAlignedAllocator(const PageAlignedAllocator<U>&) {}
  T* allocate(size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlignment)); }
  void deallocate(T* p, size_t) { ::operator delete(p, kAlignment); }
  template <class U>
  bool operator==(const PageAlignedAllocator<U>&) const {
    return true;
  }
};

// Hands memory that was freed back to the system (glibc's malloc_trim: free pages inside the
// heaps too, not only at their tops), so that the host memory a large load or build used for a
// while is not counted against the render; a no-op elsewhere.
void return_free_memory();

}  // namespace swell
