#include "kernels/shifting.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace ibsph::kernels {

namespace {

// [docs/method.md §11.4, the wall limit] The wall-ward component of dr along the nearest
// boundary particle's normal may only bring particle i down to min_wall_distance from the
// boundary's surface. With this bound at dx0 (the first lattice row's distance), fluid cannot be
// pushed into a one-layer wall or a corner, and fluid left behind a receding body (its rear) is
// still shifted back to the surface: removing every wall-ward component made the shifting a
// ratchet that opened a gap of 1.5-2 dx0 behind a falling cylinder.
void limit_wallward_shift(const PairContext& ctx, VectorIn normal, double min_wall_distance, int32_t i, int32_t wall,
                          double& sx, double& sy) {
  const double nx = normal.x[wall], ny = normal.y[wall];
  const double toward = sx * nx + sy * ny;  // < 0: toward the wall
  if (toward >= 0) return;
  double dx = ctx.x[i] - ctx.x[wall], dy = ctx.y[i] - ctx.y[wall];
  ctx.box.minimum_image(dx, dy);
  const double distance = dx * nx + dy * ny;  // from the boundary's surface, into the fluid
  const double allowed = std::max(distance - min_wall_distance, 0.0);
  const double removed = std::min(-toward, allowed) + toward;  // <= 0
  sx -= removed * nx;
  sy -= removed * ny;
}

}  // namespace

void shifting_displacement(const PairContext& ctx, const ShiftingIn& in, VectorOut dr, BlockRange range) {
  const auto& nb = ctx.blocks;
  const double h2 = ctx.kernel.h * ctx.kernel.h;
  for (int32_t b = range.begin; b < range.end; ++b) {
    const int64_t rows = nb.rows(b);
    for (int lane = 0; lane < block_lanes; ++lane) {
      const int32_t i = b * block_lanes + lane;
      if (i >= nb.n_particles) break;
      dr.x[i] = 0;
      dr.y[i] = 0;
      if (in.kind[i] != 0) continue;
      const double xi = ctx.x[i], yi = ctx.y[i];
      // First sweep: rbar_i and the nearest boundary neighbour.
      double sum_r = 0;
      int count = 0;
      int32_t nearest_wall = -1;
      double nearest_wall_r2 = std::numeric_limits<double>::infinity();
      for (int64_t k = 0; k < rows; ++k) {
        const int32_t j = nb.row(b, k)[lane];
        double dx = xi - ctx.x[j], dy = yi - ctx.y[j];
        ctx.box.minimum_image(dx, dy);
        const double r2 = dx * dx + dy * dy;
        if (j == i || r2 >= h2 || r2 == 0) continue;
        sum_r += std::sqrt(r2);
        ++count;
        if (in.kind[j] != 0 && r2 < nearest_wall_r2) {
          nearest_wall_r2 = r2;
          nearest_wall = j;
        }
      }
      if (count == 0) continue;
      const double rbar = sum_r / count;
      double sx = 0, sy = 0;
      for (int64_t k = 0; k < rows; ++k) {
        const int32_t j = nb.row(b, k)[lane];
        double dx = xi - ctx.x[j], dy = yi - ctx.y[j];
        ctx.box.minimum_image(dx, dy);
        const double r2 = dx * dx + dy * dy;
        if (j == i || r2 >= h2 || r2 == 0) continue;
        const double weight = rbar * rbar / (r2 * std::sqrt(r2));  // (rbar^2 / r^2) / r for e_ij
        sx += weight * dx;
        sy += weight * dy;
      }
      sx *= in.coefficient;
      sy *= in.coefficient;
      if (nearest_wall >= 0) limit_wallward_shift(ctx, in.normal, in.min_wall_distance, i, nearest_wall, sx, sy);
      dr.x[i] = sx;
      dr.y[i] = sy;
    }
  }
}

namespace {

// The j indices of a pair (one particle or one SIMD row) as doubles (exact below 2^53).
inline double index_as_double(const detail::LaneIndex& j) { return double(j.j); }
inline batch_d index_as_double(const detail::BatchIndex& j) {
#if defined(__AVX512F__)
  return batch_d(_mm512_cvtepi32_pd(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(j.row))));
#elif defined(__AVX__)
  return batch_d(_mm256_cvtepi32_pd(_mm_loadu_si128(reinterpret_cast<const __m128i*>(j.row))));
#else
  alignas(64) double v[simd_width];
  for (std::size_t l = 0; l < simd_width; ++l) v[l] = double(j.row[l]);
  return batch_d::load_aligned(v);
#endif
}

template <class T>
inline constexpr std::size_t lanes_of = std::is_same_v<T, double> ? 1 : simd_width;

// Fickian shifting (docs/method.md §11.3): dr_i = -D sum_j omega_j (1 + R (W_ij / W(dx0))^4) grad_i W_ij,
// and the nearest boundary neighbour for the wall-ward limit. Self and padding pairs (r = 0) add
// nothing, because r_ij = 0; pairs beyond the support add nothing, because W = F = 0 there.
struct FickianShiftingPass {
  detail::Geometry g;
  const uint8_t* kind;
  int32_t n_particles;
  double h2, inv_w0, anti_pairing, minus_diffusivity;
  const FickianShiftingIn* in;
  const PairContext* ctx;
  double* dr_x;
  double* dr_y;

  template <class T>
  struct Acc {
    T xi, yi, sx, sy;
    T nearest_r2;  // per lane: r^2 of the nearest boundary neighbour so far (infinity: none)
    T nearest;     // per lane: its index as a double (-1: none)
  };
  template <class T>
  Acc<T> start(int32_t i) const {
    return {detail::load<T>(g.x + i), detail::load<T>(g.y + i), T(0.0), T(0.0),
            T(std::numeric_limits<double>::infinity()), T(-1.0)};
  }
  // The kinds of the lanes' j as doubles (the record field q when there are no records).
  static double kind_of(const uint8_t* kind, const detail::LaneIndex& j) { return double(kind[j.j]); }
  static batch_d kind_of(const uint8_t* kind, const detail::BatchIndex& j) {
    alignas(64) double k[simd_width];
    for (std::size_t l = 0; l < simd_width; ++l) k[l] = double(kind[j.row[l]]);
    return batch_d::load_aligned(k);
  }
  template <class T, class J>
  void pair(Acc<T>& a, const J& j) const {
    T kind_j;  // the record field: the particle kind
    const auto p = detail::pair_geometry(g, a.xi, a.yi, j, kind_j, [&] { return kind_of(kind, j); });  // p.w = omega_j F(r)
    const T w_ratio = g.kernel.value(p.r) * T(inv_w0);
    const T w_ratio2 = w_ratio * w_ratio;
    const T weight = p.w * (T(1.0) + T(anti_pairing) * w_ratio2 * w_ratio2);
    a.sx += weight * p.dx;  // grad_i W_ij = F(r) r_ij
    a.sy += weight * p.dy;
    // The nearest boundary neighbour within the support (the first in row order at equal r^2):
    // most rows have none, so the lanes' kinds are tested first; a row with one updates every
    // lane by selects, without a branch per lane (with many bodies such rows are frequent).
    const auto boundary = kind_j != T(0.0);
    if (lane_bits(boundary) == 0) return;
    using detail::select;
    const auto nearer = detail::both(boundary, detail::both(p.r2 < T(h2), p.r2 < a.nearest_r2));
    a.nearest_r2 = select(nearer, p.r2, a.nearest_r2);
    a.nearest = select(nearer, T(index_as_double(j)), a.nearest);
  }
  template <class T>
  void finish(const Acc<T>& a, int32_t i0) const {
    constexpr std::size_t W = lanes_of<T>;
    alignas(64) double sx[W], sy[W], nearest[W];
    detail::store(sx, a.sx * T(minus_diffusivity));
    detail::store(sy, a.sy * T(minus_diffusivity));
    detail::store(nearest, a.nearest);
    for (std::size_t l = 0; l < W; ++l) {
      const int32_t i = i0 + int32_t(l);
      if (i >= n_particles) break;
      if (kind[i] != 0) {  // boundary particles do not shift
        sx[l] = sy[l] = 0;
      } else if (nearest[l] >= 0) {
        limit_wallward_shift(*ctx, in->normal, in->min_wall_distance, i, int32_t(nearest[l]), sx[l], sy[l]);
      }
      dr_x[i] = sx[l];
      dr_y[i] = sy[l];
    }
  }
};

}  // namespace

void fickian_shifting_displacement(const PairContext& ctx, const FickianShiftingIn& in, VectorOut dr,
                                   BlockRange range, LoopKind loop) {
  const FickianShiftingPass pass{detail::Geometry(ctx),
                                 in.kind.data(),
                                 ctx.blocks.n_particles,
                                 ctx.kernel.h * ctx.kernel.h,
                                 1.0 / in.w_at_spacing,
                                 in.anti_pairing,
                                 -in.diffusivity,
                                 &in,
                                 &ctx,
                                 dr.x.data(),
                                 dr.y.data()};
  detail::run_blocks(pass, ctx.blocks, range, loop);
}

}  // namespace ibsph::kernels
