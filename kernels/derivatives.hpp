#pragma once
// Consistent SPH first and second derivatives as pair passes over neighbour blocks
// (paper eqs. 4, 6, 9, 10; docs/method.md §3-§5). B and Bh come from kernels/renormalisation.hpp.
// With grad W_ij = F r_ij and e_ij (x) grad W_ij = F r_ij (x) r_ij / r_ij:
//
// First derivatives (eq. 4), exact for linear fields:
//   gradient           <grad u>_i = B_i . sum_j omega_j F r_ij (u_j - u_i)
//   vector_gradient    the same per component; (grad u)_ab = d u_b / d x_a
//   divergence         trace of vector_gradient; applied to G it is eq. 9, <div G>_i
//   pressure_gradient  G_i = <grad P / rho>_i = B_i . sum_j omega_j F r_ij (P_j - P_i) / rhobar_ij,
//                      rhobar_ij = (rho_i + rho_j) / 2   (§5.2 [choice], §5.5; the form of eq. 13)
// Second derivatives (eq. 6), exact for quadratic fields (given the eq. 4 gradient as input):
//   laplacian          <lap u>_i = Bh_i : sum_j 2 omega_j F (r_ij (x) r_ij / r_ij^2)
//                                              (u_i - u_j - r_ij . <grad u>_i)
//   vector_laplacian   the same per component, with the vector gradient
//   pressure_laplacian eq. 10: u_i - u_j -> (P_i - P_j) / rhobar_ij and <grad u>_i -> G_i
//   second_derivatives_fused  in one pair loop (tests and benchmarks; the pipeline of
//                      docs/method.md §12.2 runs <lap V> in pass 3 and eqs. 10, 9 in pass 6):
//                      vector_laplacian(V), pressure_laplacian(P, rho, G), divergence(G)
// 1 / r_ij^2 is masked to 0 for the self/padding pairs; first derivatives need no mask
// (r_ij = 0 there). Outputs are written for every lane of the blocks in the range, padding
// lanes (i >= n) included, with meaningless values there.
#include <cstdint>
#include <span>

#include "kernels/renormalisation.hpp"

namespace ibsph::kernels {

using ScalarIn = std::span<const double>;
using ScalarOut = std::span<double>;
using VectorIn = VectorSpans<const double>;
using VectorOut = VectorSpans<double>;
using SymTensorIn = SymTensorSpans<const double>;
using VectorGradientIn = VectorGradientSpans<const double>;
using VectorGradientOut = VectorGradientSpans<double>;

// ---- first derivatives (eq. 4) -------------------------------------------------------------
void gradient(const PairContext& ctx, SymTensorIn b, ScalarIn u, VectorOut grad_u, BlockRange range,
              LoopKind loop = LoopKind::simd);
void vector_gradient(const PairContext& ctx, SymTensorIn b, VectorIn u, VectorGradientOut grad_u, BlockRange range,
                     LoopKind loop = LoopKind::simd);
void divergence(const PairContext& ctx, SymTensorIn b, VectorIn u, ScalarOut div_u, BlockRange range,
                LoopKind loop = LoopKind::simd);

struct PressureIn {
  ScalarIn p;    // pressure [Pa]
  ScalarIn rho;  // density [kg/m^3]
};
// Reads ctx.records if present, with q = P (pack_pair_records(ctx, pr.p, ...)).
void pressure_gradient(const PairContext& ctx, SymTensorIn b, PressureIn pr, VectorOut g, BlockRange range,
                       LoopKind loop = LoopKind::simd);

// ---- second derivatives (eqs. 6, 10) -------------------------------------------------------
void laplacian(const PairContext& ctx, SymTensorIn bh, ScalarIn u, VectorIn grad_u, ScalarOut lap_u,
               BlockRange range, LoopKind loop = LoopKind::simd);
void vector_laplacian(const PairContext& ctx, SymTensorIn bh, VectorIn u, VectorGradientIn grad_u,
                      VectorOut lap_u, BlockRange range, LoopKind loop = LoopKind::simd);
// eq. 10, <div grad P / rho>_i; g = G from pressure_gradient.
void pressure_laplacian(const PairContext& ctx, SymTensorIn bh, PressureIn pr, VectorIn g, ScalarOut out,
                        BlockRange range, LoopKind loop = LoopKind::simd);

// eqs. 10 and 9 in one pair loop: <div grad P / rho>_i (with Bh) and <div G>_i (with B), the
// pressure terms of the modified continuity equation (eq. 8). The engine's pipeline uses this
// one: it needs <lap V> earlier (for the boundary pressure, eq. 13). Reads ctx.records if
// present, with q = P.
void pressure_second_derivatives(const PairContext& ctx, SymTensorIn b, SymTensorIn bh, PressureIn pr, VectorIn g,
                                 ScalarOut div_grad_p_over_rho, ScalarOut div_g, BlockRange range,
                                 LoopKind loop = LoopKind::simd);

// ---- stage 6 fused ---------------------------------------------------------------------------
struct SecondDerivativesIn {
  SymTensorIn b, bh;
  VectorIn v;                 // velocity
  VectorGradientIn grad_v;    // <grad V> (stage 3)
  PressureIn pr;
  VectorIn g;                 // G = <grad P / rho> (stage 5)
};
struct SecondDerivativesOut {
  VectorOut lap_v;              // <lap V>, eq. 6
  ScalarOut div_grad_p_over_rho;  // <div grad P / rho>, eq. 10
  ScalarOut div_g;              // <div <grad P / rho>>, eq. 9
};
void second_derivatives_fused(const PairContext& ctx, const SecondDerivativesIn& in, const SecondDerivativesOut& out,
                              BlockRange range, LoopKind loop = LoopKind::simd);

}  // namespace ibsph::kernels
