#pragma once
// The SIMD batch type every pass uses, chosen at build time for the host (-march=native picks
// AVX-512 here) or for baseline x86-64 with IBSPH_PORTABLE.
#include <xsimd/xsimd.hpp>

#include <cstdint>

namespace ibsph::kernels {

using batch_d = xsimd::batch<double>;
using batch_i64 = xsimd::batch<int64_t>;
using batch_bool_d = xsimd::batch_bool<double>;
inline constexpr std::size_t simd_width = batch_d::size;

// Gather a batch of doubles base[index[0..W-1]] from 32-bit indices.
// xsimd 8.1 gathers need an index batch of the same width as the data batch (int64 for double),
// so the 32-bit indices are widened first.
inline batch_d gather(const double* base, const int32_t* index) {
  alignas(64) int64_t wide[simd_width];
  for (std::size_t l = 0; l < simd_width; ++l) wide[l] = index[l];
  return batch_d::gather(base, batch_i64::load_aligned(wide));
}

}  // namespace ibsph::kernels
