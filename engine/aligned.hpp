#pragma once
// Storage aligned for the widest SIMD loads (64 bytes, one AVX-512 register / cache line), and
// backed by transparent huge pages when it is large.
//
// Why huge pages: a particle field of 1e5-1e6 doubles spans hundreds to thousands of 4 KiB
// pages, and a pair pass streams a dozen such fields plus the neighbour lists, far more pages
// than the data TLB holds. Debian's default THP mode is "madvise", so without the advice below
// these arrays never get 2 MiB pages. The advice changes no value, only the page size.
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace ibsph {

inline constexpr std::size_t simd_alignment = 64;
inline constexpr std::size_t huge_page_bytes = std::size_t(2) << 20;  // x86-64 THP size

template <class T>
struct HugePageAwareAllocator {
  using value_type = T;

  HugePageAwareAllocator() noexcept = default;
  template <class U>
  HugePageAwareAllocator(const HugePageAwareAllocator<U>&) noexcept {}  // NOLINT: rebinding

  [[nodiscard]] T* allocate(std::size_t n) {
    if (n > std::numeric_limits<std::size_t>::max() / sizeof(T) - huge_page_bytes) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    // Arrays of at least one huge page start on a huge-page boundary, so that all their full
    // 2 MiB ranges can be backed by huge pages; smaller ones only need the SIMD alignment.
    const bool large = bytes >= huge_page_bytes;
    const std::size_t alignment = large ? huge_page_bytes : simd_alignment;
    const std::size_t rounded = (bytes + alignment - 1) / alignment * alignment;  // aligned_alloc's rule
    void* p = std::aligned_alloc(alignment, rounded == 0 ? alignment : rounded);
    if (p == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (large) (void)madvise(p, rounded, MADV_HUGEPAGE);  // advice only: if refused, 4 KiB pages
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t) noexcept { std::free(p); }

  template <class U>
  bool operator==(const HugePageAwareAllocator<U>&) const noexcept {
    return true;
  }
};

template <class T>
using aligned_vector = std::vector<T, HugePageAwareAllocator<T>>;

}  // namespace ibsph
