#pragma once
// Storage aligned for the widest SIMD loads (64 bytes, one AVX-512 register / cache line).
#include <vector>

#include <xsimd/xsimd.hpp>

namespace ibsph {

inline constexpr std::size_t simd_alignment = 64;

template <class T>
using aligned_vector = std::vector<T, xsimd::aligned_allocator<T, simd_alignment>>;

}  // namespace ibsph
