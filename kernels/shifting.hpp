#pragma once
// Particle shifting, eq. 30 (Xu et al.).
//
//   dr_i = beta V_max dt sum_j (rbar_i^2 / r_ij^2) e_ij,   rbar_i = mean_j r_ij,
// over the neighbours within the support, boundary particles included (this keeps fluid off the
// walls), for fluid particles only. [§11.4 wall limit] Next to a one-layer wall eq. 30 alone pushes
// fluid toward the wall (the wall layer is thinner than the fluid's support), so for a fluid
// particle with a boundary neighbour the wall-ward component of dr along the nearest boundary
// neighbour's normal is limited so that it cannot bring the particle closer than
// min_wall_distance (dx0) to the boundary's surface (shifting.cpp says why not removed outright).
#include <cstdint>
#include <span>

#include "kernels/derivatives.hpp"

namespace ibsph::kernels {

struct ShiftingIn {
  std::span<const uint8_t> kind;  // 0 = fluid
  VectorIn normal;                // boundary normals, pointing into the fluid
  double coefficient = 0;         // beta V_max dt [m]
  double min_wall_distance = 0;   // wall-ward shifting stops this far from a boundary [m] (dx0)
};

// Writes dr for fluid particles and 0 for the others.
void shifting_displacement(const PairContext& ctx, const ShiftingIn& in, VectorOut dr, BlockRange range);

// Fickian shifting (Lind et al. 2012, with the anti-pairing term of Sun et al. 2017, "delta+-SPH"):
//
//   dr_i = -D sum_j omega_j (1 + R (W_ij / W(dx0))^n) grad_i W_ij,   R = 0.2, n = 4,
//
// over every neighbour (boundary particles included), the same wall-ward removal as above.
// Unlike eq. 30 each term vanishes smoothly at the edge of the support (grad W and W do), so a
// neighbour entering or leaving the support does not kick the particle, and the anti-pairing
// term pushes apart particles closer than dx0 harder than the concentration gradient alone.
struct FickianShiftingIn {
  std::span<const uint8_t> kind;  // 0 = fluid
  VectorIn normal;                // boundary normals, pointing into the fluid
  double diffusivity = 0;         // D [m^2]: the caller's A (h / 2) V_max dt
  double w_at_spacing = 0;        // W(dx0)
  double anti_pairing = 0.2;      // R
  double min_wall_distance = 0;   // wall-ward shifting stops this far from a boundary [m] (dx0)
};
// loop: SIMD (one lane per particle of a block) or the scalar reference loop over the same rows.
// Reads ctx.records if present, with q = in.kind (pack_pair_records(ctx, in.kind, ...)).
void fickian_shifting_displacement(const PairContext& ctx, const FickianShiftingIn& in, VectorOut dr,
                                   BlockRange range, LoopKind loop = LoopKind::simd);

}  // namespace ibsph::kernels
