#pragma once
// Pressure of boundary particles (walls, and body surfaces in the direct method) from the
// wall-normal momentum balance, eq. 13 (docs/method.md §7.5):
//   P_i = [ sum_j omega_j P_j / rhobar_ij (B_i . grad W_ij) . n_i - rhs_i ]
//         / [ sum_j omega_j / rhobar_ij (B_i . grad W_ij) . n_i ],
//   rhs_i = (-a_i + nu <lap V>_i + b) . n_i,
// j over the fluid neighbours of i and over the boundary neighbours on a FACING surface
// (n_i . n_j < facing_cos, not i's own body), the latter with their lagged pressure [choice, §7.6]. Boundary
// neighbours on i's own surface lie along it, where (B_i . grad W_ij) . n_i is small, and are left
// out. A facing surface is another boundary across a narrow gap (a body settling on a wall): as the
// fluid is squeezed out, the facing particles become the only neighbours in the normal direction,
// and without them each side extrapolates the lateral fluid's pressure on its own (measured: wall
// +460 Pa, body -110 Pa across a fluid-free gap of 1.13 dx0, then a blow-up). rhobar uses the
// lagged rho_i; b is the uniform body force on the fluid (eq. 11 with a body force; zero in the
// paper's cases). The viscous term nu <lap V>_i at the boundary particle is the kernel-weighted
// (Shepard) average of its fluid neighbours' <lap V> (§7.5: the one-sided Fatehi-Manzari
// Laplacian at the boundary particle itself was unstable).
// A boundary particle with neither fluid nor facing neighbours gets the background pressure p0.
#include <cstdint>
#include <span>

#include "kernels/derivatives.hpp"

namespace ibsph::kernels {

struct BoundaryPressureIn {
  SymTensorIn b;                  // B_i (eq. 5)
  ScalarIn rho;                   // density; lagged at boundary particles
  std::span<const uint8_t> kind;  // 0 = fluid, anything else = boundary
  std::span<const int32_t> owner;  // the wall or body a boundary particle belongs to
  VectorIn normal;                // unit normal of boundary particles, pointing into the fluid
  VectorIn acceleration;          // rigid acceleration of boundary particles [m/s^2]
  VectorIn lap_v;                 // <lap V> of fluid particles [1/s]
  ScalarIn p_lagged;              // pressure of every particle at the previous evaluation [Pa]
  double nu = 0;                  // kinematic viscosity [m^2/s]
  double body_force_x = 0, body_force_y = 0;  // [m/s^2]
  double p0 = 0;                  // background pressure [Pa]
  // 1 at a box's corner particles (may be empty: none), and whether they keep the viscous term.
  std::span<const uint8_t> corner;
  bool corner_viscous_term = true;
  // Boundary neighbours with n_i . n_j below this face i: surfaces within 60 degrees of opposite
  // (a body's underside over a wall: -1; a box corner's two walls: 0; i's own surface: near +1),
  // except the particles of i's own body: a convex body does not face itself, but the two sides
  // of a corner sharper than 60 degrees would pass the test.
  double facing_cos = -0.5;
};
// The kind of the particles on a body's surface (ParticleKind::body of engine/particle_store.hpp).
inline constexpr uint8_t body_kind = 2;

// Reads the fluid pressures of `p` and the lagged boundary pressures of `p_lagged` (a copy of `p`
// taken before the pass, so that the result does not depend on the order blocks are done in), and
// overwrites the boundary entries of `p`.
void boundary_pressure(const PairContext& ctx, const BoundaryPressureIn& in, std::span<double> p, BlockRange range);

}  // namespace ibsph::kernels
