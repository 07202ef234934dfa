#pragma once
// The viscous traction on a body's no-slip surface, from the fluid next to it (docs/method.md
// §7.8). On a rigid no-slip surface the fluid's strain rate along the surface is the body's, zero,
// so the viscous traction n . tau has no normal component and its tangential one is
// mu dU_t/dn, U the fluid's velocity relative to the body's rigid motion. At body particle i,
// with n_i its normal (into the fluid), t_i = (-n_y, n_x), and for each fluid neighbour j the
// offsets d = (x_j - x_i) . n_i, s = (x_j - x_i) . t_i and the relative tangential velocity
//   U_j = (V_j - V_i - Omega x (x_j - x_i)) . t_i,
// the no-slip fit U = d (S + E s + C d) (zero on the surface, linear along it, quadratic across)
// by least squares weighted by W_ij gives dU_t/dn = S. With fewer than four fluid neighbours or a
// fit whose normal matrix is ill-conditioned, S falls back to t_i . (grad V + grad V^T) . n_i from
// the renormalised gradient (eq. 4).
#include <cstdint>
#include <span>

#include "kernels/derivatives.hpp"

namespace ibsph::kernels {

struct WallShearIn {
  std::span<const uint8_t> kind;   // 0 = fluid, body_kind = body surface, anything else skipped
  std::span<const int32_t> owner;  // the body a body particle belongs to
  VectorIn normal;                 // unit normal of body particles, pointing into the fluid
  VectorIn velocity;               // every particle's velocity; body particles': rigid [m/s]
  std::span<const double> body_angular_velocity;  // Omega of each body, by owner [rad/s]
  VectorGradientIn grad_v;         // <grad V> (eq. 4), for the fallback
  double mu = 0;                   // dynamic viscosity [Pa s]
};

// shear[i] = mu dU_t/dn at the body particles of `range`'s blocks [Pa]; other entries untouched.
void wall_shear(const PairContext& ctx, const WallShearIn& in, std::span<double> shear, BlockRange range);

}  // namespace ibsph::kernels
