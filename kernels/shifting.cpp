#include "kernels/shifting.hpp"

#include <cmath>
#include <limits>

namespace ibsph::kernels {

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
      if (nearest_wall >= 0) {
        const double nx = in.normal.x[nearest_wall], ny = in.normal.y[nearest_wall];
        const double toward = sx * nx + sy * ny;  // < 0: toward the wall
        if (toward < 0) {
          sx -= toward * nx;
          sy -= toward * ny;
        }
      }
      dr.x[i] = sx;
      dr.y[i] = sy;
    }
  }
}

}  // namespace ibsph::kernels
