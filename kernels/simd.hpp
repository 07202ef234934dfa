#pragma once
// The SIMD batch type every pass uses, chosen at build time for the host (-march=native picks
// AVX-512 or AVX2 on the development machines) or for baseline x86-64 with IBSPH_PORTABLE.
#include <xsimd/xsimd.hpp>

#include <algorithm>
#include <cstdint>

namespace ibsph::kernels {

using batch_d = xsimd::batch<double>;
using batch_i64 = xsimd::batch<int64_t>;
using batch_bool_d = xsimd::batch_bool<double>;
inline constexpr std::size_t simd_width = batch_d::size;

// base[index[l]] for the lanes l of a batch, from 64-bit indices, with the hardware gather.
// xsimd 8.1's batch::gather never reaches its AVX2 / AVX-512 gather instructions (its dispatch
// passes two template arguments to overloads that take one) and inserts element by element.
// Measured on the AVX-512 development host, pass by pass, the element-by-element version is
// faster for most passes (renormalisation 6.2 vs 9.2 ms, vector Laplacian 7.6 vs 13.2 ms;
// pressure gradient the other way, 7.0 vs 5.3 ms), so the pair passes use batch_d::gather and
// this stays for callers that measure a gain.
inline batch_d gather(const double* base, const batch_i64& index) {
#if defined(__AVX512F__)
  static_assert(simd_width == 8);
  return batch_d(_mm512_i64gather_pd(index, base, 8));
#elif defined(__AVX2__)
  static_assert(simd_width == 4);
  return batch_d(_mm256_i64gather_pd(base, index, 8));
#else
  return batch_d::gather(base, index);
#endif
}

// The same from 32-bit indices (widened first).
inline batch_d gather(const double* base, const int32_t* index) {
  alignas(64) int64_t wide[simd_width];
  for (std::size_t l = 0; l < simd_width; ++l) wide[l] = index[l];
  return gather(base, batch_i64::load_aligned(wide));
}

// The smallest of a batch's lanes (std::min order: a NaN lane after the first is dropped).
inline double lanes_min(const batch_d& v) {
  alignas(64) double lanes[simd_width];
  v.store_aligned(lanes);
  return *std::min_element(lanes, lanes + simd_width);
}

// Bit l set when lane l of the comparison is true.
inline uint32_t lane_bits(const batch_bool_d& m) {
#if defined(__AVX512F__)
  return static_cast<uint32_t>(static_cast<__mmask8>(m));
#elif defined(__AVX__)
  return static_cast<uint32_t>(_mm256_movemask_pd(m));
#else
  return static_cast<uint32_t>(_mm_movemask_pd(m));
#endif
}
inline uint32_t lane_bits(bool m) { return m ? 1u : 0u; }

// Lane l true when index[l] != first + l (simd_width consecutive int32 indices): which entries
// of a neighbour-block row are not the lane's own index (the padding).
inline batch_bool_d lanes_not_equal(const int32_t* index, int32_t first) {
#if defined(__AVX512F__) && defined(__AVX512VL__)
  static_assert(simd_width == 8);
  const __m256i j = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(index));
  const __m256i self = _mm256_add_epi32(_mm256_set1_epi32(first), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  return batch_bool_d(_mm256_cmpneq_epi32_mask(j, self));
#else
  alignas(64) double differ[simd_width];
  for (std::size_t l = 0; l < simd_width; ++l) differ[l] = index[l] != first + int32_t(l) ? 1.0 : 0.0;
  return batch_d::load_aligned(differ) != batch_d(0.0);
#endif
}

}  // namespace ibsph::kernels
