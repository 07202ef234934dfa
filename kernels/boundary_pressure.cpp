#include "kernels/boundary_pressure.hpp"

namespace ibsph::kernels {

void boundary_pressure(const PairContext& ctx, const BoundaryPressureIn& in, std::span<double> p, BlockRange range) {
  const auto& nb = ctx.blocks;
  const auto& w = ctx.kernel;
  for (int32_t b = range.begin; b < range.end; ++b) {
    const int64_t rows = nb.rows(b);
    for (int lane = 0; lane < block_lanes; ++lane) {
      const int32_t i = b * block_lanes + lane;
      if (i >= nb.n_particles || in.kind[i] == 0) continue;
      const double xi = ctx.x[i], yi = ctx.y[i], rhoi = in.rho[i];
      const double nx = in.normal.x[i], ny = in.normal.y[i];
      // B_i . n_i, so that (B_i . grad W_ij) . n_i = grad W_ij . (B_i n_i) (B symmetric).
      const double bnx = in.b.xx[i] * nx + in.b.xy[i] * ny;
      const double bny = in.b.xy[i] * nx + in.b.yy[i] * ny;
      double num = 0, den = 0, shepard = 0, lap_x = 0, lap_y = 0;
      for (int64_t k = 0; k < rows; ++k) {
        const int32_t j = nb.row(b, k)[lane];
        if (j == i) continue;
        const bool fluid = in.kind[j] == 0;
        if (!fluid && nx * in.normal.x[j] + ny * in.normal.y[j] >= in.facing_cos) continue;
        // A convex body does not face itself: the two sides of a sharp corner are one surface.
        if (!fluid && in.kind[i] == body_kind && in.kind[j] == body_kind && in.owner[j] == in.owner[i]) continue;
        double dx = xi - ctx.x[j], dy = yi - ctx.y[j];
        ctx.box.minimum_image(dx, dy);
        const double r = std::sqrt(dx * dx + dy * dy);
        const double omega = ctx.volume[j];
        const double f = w.derivative_over_r(r);  // grad W_ij = f r_ij
        const double proj = omega * f * (dx * bnx + dy * bny) / (0.5 * (rhoi + in.rho[j]));
        num += proj * (fluid ? p[j] : in.p_lagged[j]);
        den += proj;
        if (!fluid) continue;
        const double ww = omega * w.value(r);
        shepard += ww;
        lap_x += ww * in.lap_v.x[j];
        lap_y += ww * in.lap_v.y[j];
      }
      if (den == 0) {
        p[i] = in.p0;
        continue;
      }
      // Across a fluid-free gap there are only facing neighbours: no viscous term to average.
      // At a corner without it (corner_viscous_term false) the balance is the pressure's alone.
      const bool viscous = shepard > 0 && (in.corner_viscous_term || in.corner.empty() || in.corner[i] == 0);
      const double visc_n = viscous ? in.nu * (lap_x * nx + lap_y * ny) / shepard : 0.0;
      const double rhs = -(in.acceleration.x[i] * nx + in.acceleration.y[i] * ny) + visc_n +
                         in.body_force_x * nx + in.body_force_y * ny;
      p[i] = (num - rhs) / den;
    }
  }
}

}  // namespace ibsph::kernels
