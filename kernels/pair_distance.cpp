// See pair_distance.hpp.
#include "kernels/pair_distance.hpp"

#include <algorithm>
#include <limits>

#include "kernels/renormalisation.hpp"  // detail::BatchIndex (the inline lane loads)
#include "kernels/simd.hpp"

namespace ibsph::kernels {

namespace {

// One loop for both: with `masked`, a pair counts only if excluded_i + excluded_j < 1.5.
template <bool masked>
double smallest_r2(const NeighbourBlocksView& nb, const PeriodicBox& box, std::span<const double> x,
                   std::span<const double> y, const double* excluded, double below, BlockRange range) {
  const double limit = below * below;
  batch_d smallest(std::numeric_limits<double>::infinity());
  for (int32_t b = range.begin; b < range.end; ++b) {
    const int64_t rows = nb.rows(b);
    for (int lane0 = 0; lane0 < block_lanes; lane0 += int(simd_width)) {
      const int32_t i0 = b * block_lanes + lane0;
      const batch_d xi = batch_d::load_unaligned(x.data() + i0);
      const batch_d yi = batch_d::load_unaligned(y.data() + i0);
      batch_d ei(0.0);
      if constexpr (masked) ei = batch_d::load_unaligned(excluded + i0);
      for (int64_t k = 0; k < rows; ++k) {
        const int32_t* row = nb.row(b, k) + lane0;
        const detail::BatchIndex j{row};
        batch_d dx = xi - j(x.data());
        batch_d dy = yi - j(y.data());
        box.minimum_image(dx, dy);
        const batch_d r2 = dx * dx + dy * dy;
        // A row is padded with the lane's own index; every other entry is a neighbour j != i.
        batch_bool_d counted = lanes_not_equal(row, i0);
        if constexpr (masked) counted = counted & (ei + j(excluded) < batch_d(1.5));
        smallest = xsimd::select(counted & (r2 < batch_d(limit)), xsimd::min(smallest, r2), smallest);
      }
    }
  }
  return lanes_min(smallest);
}

}  // namespace

double min_pair_distance_squared(const NeighbourBlocksView& nb, const PeriodicBox& box, std::span<const double> x,
                                 std::span<const double> y, double below, BlockRange range) {
  return smallest_r2<false>(nb, box, x, y, nullptr, below, range);
}

double min_pair_distance_squared_excluding(const NeighbourBlocksView& nb, const PeriodicBox& box,
                                           std::span<const double> x, std::span<const double> y,
                                           std::span<const double> excluded, double below, BlockRange range) {
  return smallest_r2<true>(nb, box, x, y, excluded.data(), below, range);
}

}  // namespace ibsph::kernels
