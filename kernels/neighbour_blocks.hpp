#pragma once
// The neighbour structure every pair pass reads, as seen by kernels (built by engine/).
//
// Particles are grouped in blocks of `block_lanes` consecutive particles (Morton order, so a
// block is a compact patch of space). Block b stores its neighbour indices column by column
// ("ELL" layout): entry (row k, lane l) is neighbour[block_begin[b] + k * block_lanes + l], the
// k-th neighbour of particle b * block_lanes + l. A block has as many rows as its busiest lane;
// shorter lanes are padded with the particle's own index, a self pair with r = 0 that every pass
// masks out (its r^2 = 0 weight is zero), so pair loops are branch-free and SIMD loads of a row
// are contiguous. Particle arrays are padded to a whole number of blocks.
//
// Pairs may lie beyond the kernel support (a skin): passes get W = W' = 0 there, because the
// Wendland polynomial is clamped at q = 1.
#include <cmath>
#include <cstdint>
#include <span>
#include <type_traits>

#include <xsimd/xsimd.hpp>

namespace ibsph::kernels {

inline constexpr int block_lanes = 8;

struct NeighbourBlocksView {
  std::span<const int64_t> block_begin;  // n_blocks + 1 offsets into `neighbour`
  std::span<const int32_t> neighbour;    // column-major per block, see above
  int32_t n_particles = 0;               // real particles; arrays hold n_blocks * block_lanes

  [[nodiscard]] int32_t n_blocks() const { return static_cast<int32_t>(block_begin.size()) - 1; }
  [[nodiscard]] int64_t rows(int32_t b) const { return (block_begin[b + 1] - block_begin[b]) / block_lanes; }
  [[nodiscard]] const int32_t* row(int32_t b, int64_t k) const {
    return neighbour.data() + block_begin[b] + k * block_lanes;
  }
};

// A range of blocks [begin, end): the unit of work a thread takes.
struct BlockRange {
  int32_t begin = 0;
  int32_t end = 0;
};

// Periodic directions by their lengths; a length of 0 means "not periodic". The minimum-image
// shift r -= L * round(r / L) is branch-free; it is exact because the search requires every
// periodic length to be at least two supports, so a pair within the support has one image.
struct PeriodicBox {
  double lx = 0.0, ly = 0.0;
  double inv_lx = 0.0, inv_ly = 0.0;

  static PeriodicBox make(double length_x_or_0, double length_y_or_0) {
    PeriodicBox box;
    box.lx = length_x_or_0;
    box.ly = length_y_or_0;
    box.inv_lx = length_x_or_0 > 0 ? 1.0 / length_x_or_0 : 0.0;
    box.inv_ly = length_y_or_0 > 0 ? 1.0 / length_y_or_0 : 0.0;
    return box;
  }

  // r_ij = r_i - r_j under the minimum-image convention; works for double and xsimd batches.
  // rint / nearbyint (round half to even) compile to one rounding instruction, where std::round
  // is a library call; ties sit at half a period, never inside the support.
  template <class T>
  void minimum_image(T& dx, T& dy) const {
    // A direction that is not periodic is skipped (a branch the same for every pair of a pass).
    if constexpr (std::is_same_v<T, double>) {
      if (lx > 0) dx -= lx * std::rint(dx * inv_lx);
      if (ly > 0) dy -= ly * std::rint(dy * inv_ly);
    } else {
      if (lx > 0) dx = dx - T(lx) * xsimd::nearbyint(dx * T(inv_lx));
      if (ly > 0) dy = dy - T(ly) * xsimd::nearbyint(dy * T(inv_ly));
    }
  }
};

}  // namespace ibsph::kernels
