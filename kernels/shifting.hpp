#pragma once
// Particle shifting, eq. 30 (Xu et al.).
//
//   dr_i = beta V_max dt sum_j (rbar_i^2 / r_ij^2) e_ij,   rbar_i = mean_j r_ij,
// over the neighbours within the support, boundary particles included (this keeps fluid off the
// walls), for fluid particles only. [DESIGN 3.12 fix] Next to a one-layer wall eq. 30 alone pushes
// fluid toward the wall (the wall layer is thinner than the fluid's support), so for a fluid
// particle with a boundary neighbour the wall-ward component of dr along the nearest boundary
// neighbour's normal is removed.
#include <cstdint>
#include <span>

#include "kernels/derivatives.hpp"

namespace ibsph::kernels {

struct ShiftingIn {
  std::span<const uint8_t> kind;  // 0 = fluid
  VectorIn normal;                // boundary normals, pointing into the fluid
  double coefficient = 0;         // beta V_max dt [m]
};

// Writes dr for fluid particles and 0 for the others.
void shifting_displacement(const PairContext& ctx, const ShiftingIn& in, VectorOut dr, BlockRange range);

}  // namespace ibsph::kernels
