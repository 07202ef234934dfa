#pragma once
// The first pair pass of every stage (pass 3 of docs/method.md §12.2; the fusion is §4.5):
// B_i and Bh_i (eqs. 5, 7), <grad V>_i (eq. 4) and <lap V>_i (eq. 6) in one loop over the pairs.
//
// Why they fuse: <grad V>_i = B_i . S_i and, with the T1 sum the renormalisation already
// accumulates, eq. 6's sum splits into
//   sum_j 2 omega_j F (r r / r^2) (u_i - u_j - r . g_i) = 2 (L_i - T1_i . g_i),
//   L_ab = sum_j omega_j F x_a x_b (u_i - u_j) / r^2,   (T1 . g)_ab = T1_abc g_c,
// where every factor is a sum over the pairs of i or a value at i; so B, Bh, the gradient and
// then the Laplacian are all finished per particle after one sweep. Algebraically identical to
// renormalisation() + vector_gradient() + vector_laplacian() (tests/test_operators.cpp checks the
// agreement and the exactness).
#include "kernels/derivatives.hpp"

namespace ibsph::kernels {

struct RenormalisedVelocityDerivativesOut {
  RenormalisationOut tensors;
  VectorGradientOut grad_v;  // <grad V>, (grad V)_ab = d V_b / d x_a
  VectorOut lap_v;           // <lap V>
};

// Reads ctx.records if present, with q = v.x (pack_pair_records(ctx, v.x, ...)).
// If min_r2_below_support is given, it also receives what kernels::min_pair_distance_squared
// (ctx.blocks, ctx.box, ctx.x, ctx.y, ctx.kernel.h, range) returns, the same bits: eq. 29's dx_min
// at these positions, measured in the pair loop that already has every r^2 (a pass the less).
void renormalised_velocity_derivatives(const PairContext& ctx, VectorIn v,
                                       const RenormalisedVelocityDerivativesOut& out, BlockRange range,
                                       const RenormalisationParams& params = {}, LoopKind loop = LoopKind::simd,
                                       double* min_r2_below_support = nullptr);

}  // namespace ibsph::kernels
