#pragma once
// Pressure of boundary particles (walls, and body surfaces in the direct method) from the
// wall-normal momentum balance, eq. 13 (DESIGN 3.6):
//   P_i = [ sum_j omega_j P_j / rhobar_ij (B_i . grad W_ij) . n_i - rhs_i ]
//         / [ sum_j omega_j / rhobar_ij (B_i . grad W_ij) . n_i ],
//   rhs_i = (-a_i + nu <lap V>_i + b) . n_i,
// j over the FLUID neighbours of i [choice, DESIGN 3.6: boundary neighbours lie along the surface,
// where (B_i . grad W_ij) . n_i is small, and their pressure would be lagged], rhobar with the
// lagged rho_i, b the uniform body force on the fluid (eq. 11 with a body force; zero in the
// paper's cases). The viscous term nu <lap V>_i at the boundary particle is the kernel-weighted
// (Shepard) average of its fluid neighbours' <lap V> (DESIGN 3.12: the one-sided Fatehi-Manzari
// Laplacian at the boundary particle itself was unstable).
// A boundary particle without fluid neighbours gets the background pressure p0.
#include <cstdint>
#include <span>

#include "kernels/derivatives.hpp"

namespace ibsph::kernels {

struct BoundaryPressureIn {
  SymTensorIn b;                  // B_i (eq. 5)
  ScalarIn rho;                   // density; lagged at boundary particles
  std::span<const uint8_t> kind;  // 0 = fluid, anything else = boundary
  VectorIn normal;                // unit normal of boundary particles, pointing into the fluid
  VectorIn acceleration;          // rigid acceleration of boundary particles [m/s^2]
  VectorIn lap_v;                 // <lap V> of fluid particles [1/s]
  double nu = 0;                  // kinematic viscosity [m^2/s]
  double body_force_x = 0, body_force_y = 0;  // [m/s^2]
  double p0 = 0;                  // background pressure [Pa]
};

// Reads the fluid pressures of `p` and overwrites the boundary entries of `p` (fluid entries are
// only read, so the update can be in place).
void boundary_pressure(const PairContext& ctx, const BoundaryPressureIn& in, std::span<double> p, BlockRange range);

}  // namespace ibsph::kernels
