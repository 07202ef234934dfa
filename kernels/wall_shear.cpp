#include "kernels/wall_shear.hpp"

#include <cmath>

#include "kernels/boundary_pressure.hpp"

namespace ibsph::kernels {

void wall_shear(const PairContext& ctx, const WallShearIn& in, std::span<double> shear, BlockRange range) {
  const auto& nb = ctx.blocks;
  const double h = ctx.kernel.h;
  for (int32_t b = range.begin; b < range.end; ++b) {
    const int64_t rows = nb.rows(b);
    for (int lane = 0; lane < block_lanes; ++lane) {
      const int32_t i = b * block_lanes + lane;
      if (i >= nb.n_particles || in.kind[i] != body_kind) continue;
      const double nx = in.normal.x[i], ny = in.normal.y[i], tx = -ny, ty = nx;
      const double omega = in.body_angular_velocity[std::size_t(in.owner[i])];
      // Normal equations of the fit in the offsets over h (so that the matrix is O(1)).
      double m00 = 0, m01 = 0, m02 = 0, m11 = 0, m12 = 0, m22 = 0, r0 = 0, r1 = 0, r2 = 0;
      int fluid = 0;
      for (int64_t k = 0; k < rows; ++k) {
        const int32_t j = nb.row(b, k)[lane];
        if (j == i || in.kind[j] != 0) continue;
        double dx = ctx.x[j] - ctx.x[i], dy = ctx.y[j] - ctx.y[i];
        ctx.box.minimum_image(dx, dy);
        const double r = std::sqrt(dx * dx + dy * dy);
        if (r >= h) continue;
        const double w = ctx.kernel.value(r);
        const double d = (dx * nx + dy * ny) / h, s = (dx * tx + dy * ty) / h;
        const double u = (in.velocity.x[j] - in.velocity.x[i] + omega * dy) * tx +
                         (in.velocity.y[j] - in.velocity.y[i] - omega * dx) * ty;
        const double a0 = d, a1 = d * s, a2 = d * d;
        m00 += w * a0 * a0, m01 += w * a0 * a1, m02 += w * a0 * a2;
        m11 += w * a1 * a1, m12 += w * a1 * a2, m22 += w * a2 * a2;
        r0 += w * a0 * u, r1 += w * a1 * u, r2 += w * a2 * u;
        ++fluid;
      }
      // S = first component of M^-1 r (Cramer's rule); the determinant against the product of
      // the diagonal measures the conditioning (1 for orthogonal columns).
      const double c00 = m11 * m22 - m12 * m12, c01 = m02 * m12 - m01 * m22, c02 = m01 * m12 - m02 * m11;
      const double det = m00 * c00 + m01 * c01 + m02 * c02;
      const double diag = m00 * m11 * m22;
      if (fluid >= 4 && diag > 0 && det > 1e-6 * diag) {
        shear[i] = in.mu * (c00 * r0 + c01 * r1 + c02 * r2) / (det * h);
      } else {  // t . (grad V + grad V^T) . n, (grad V)_ab = d V_b / d x_a
        const double gxx = in.grad_v.dux_dx[i], gxy = in.grad_v.duy_dx[i];
        const double gyx = in.grad_v.dux_dy[i], gyy = in.grad_v.duy_dy[i];
        // t_a (g_ab + g_ba) n_b with g_ab = d V_b / d x_a
        const double tgn = tx * (gxx * nx + gxy * ny) + ty * (gyx * nx + gyy * ny);
        const double ngt = nx * (gxx * tx + gxy * ty) + ny * (gyx * tx + gyy * ty);
        shear[i] = in.mu * (tgn + ngt);
      }
    }
  }
}

}  // namespace ibsph::kernels
