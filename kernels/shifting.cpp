#include "kernels/shifting.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ibsph::kernels {

namespace {

// [DESIGN 3.12 fix, refined] The wall-ward component of dr along the nearest boundary particle's
// normal may only bring particle i down to min_wall_distance from the boundary's surface. With
// this bound at dx0 (the first lattice row's distance), fluid cannot be pushed into a one-layer
// wall or a corner, and fluid left behind a receding body (its rear) is still shifted back to the
// surface: removing every wall-ward component made the shifting a ratchet that opened a gap of
// 1.5-2 dx0 behind a falling cylinder.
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

void fickian_shifting_displacement(const PairContext& ctx, const FickianShiftingIn& in, VectorOut dr,
                                   BlockRange range) {
  const auto& nb = ctx.blocks;
  const auto& kernel = ctx.kernel;
  const double h2 = kernel.h * kernel.h;
  const double inv_w0 = 1.0 / in.w_at_spacing;
  for (int32_t b = range.begin; b < range.end; ++b) {
    const int64_t rows = nb.rows(b);
    for (int lane = 0; lane < block_lanes; ++lane) {
      const int32_t i = b * block_lanes + lane;
      if (i >= nb.n_particles) break;
      dr.x[i] = 0;
      dr.y[i] = 0;
      if (in.kind[i] != 0) continue;
      const double xi = ctx.x[i], yi = ctx.y[i];
      int32_t nearest_wall = -1;
      double nearest_wall_r2 = std::numeric_limits<double>::infinity();
      double sx = 0, sy = 0;
      for (int64_t k = 0; k < rows; ++k) {
        const int32_t j = nb.row(b, k)[lane];
        double dx = xi - ctx.x[j], dy = yi - ctx.y[j];
        ctx.box.minimum_image(dx, dy);
        const double r2 = dx * dx + dy * dy;
        if (j == i || r2 >= h2) continue;
        const double r = std::sqrt(r2);
        const double w_ratio = kernel.value(r) * inv_w0;
        const double w_ratio2 = w_ratio * w_ratio;
        const double weight = ctx.volume[j] * (1.0 + in.anti_pairing * w_ratio2 * w_ratio2) * kernel.derivative_over_r(r);
        sx += weight * dx;  // grad_i W_ij = F(r) r_ij
        sy += weight * dy;
        if (in.kind[j] != 0 && r2 < nearest_wall_r2) {
          nearest_wall_r2 = r2;
          nearest_wall = j;
        }
      }
      sx *= -in.diffusivity;
      sy *= -in.diffusivity;
      if (nearest_wall >= 0) limit_wallward_shift(ctx, in.normal, in.min_wall_distance, i, nearest_wall, sx, sy);
      dr.x[i] = sx;
      dr.y[i] = sy;
    }
  }
}

}  // namespace ibsph::kernels
