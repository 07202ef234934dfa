#pragma once
// Immersed-boundary interpolation and spreading (paper eqs. 20-25, docs/method.md §9) as pair passes over
// marker-fluid pairs.
//
// Markers k sit on (or, retracted, just inside) the body surfaces; the forced fluid particles ("rows" r) are the fluid
// particles within the kernel support of at least one marker. Both sides are compact arrays
// (the engine gathers the rows' fields from the particle store), and the pairs come in two lists
// with the block (ELL) layout of kernels/neighbour_blocks.hpp:
//   * the interpolation list: lanes are markers k, entries the rows r within the support of k;
//   * the spreading list, its transpose: lanes are rows r, entries the markers k near r.
// Unlike the particle neighbour blocks there is no self pair to pad a short lane with, so a list
// carries `count` (real entries per lane); padding entries hold a valid index and get weight 0
// from ib_pair_weights, which masks every later pass.
//
// Once per step (positions are held at r^n through both stages, §10.3):
//   ib_pair_weights   W_kj = W(|r_k - r_j|) for every entry of a list (0 on padding).
// Per forcing sweep of a stage, with omega_j = m_j / rho_j:
//   ib_interpolate    s_k = sum_j omega_j W_kj, V_k = sum_j omega_j W_kj V_j / s_k          (eq. 20,
//                     c_kj = omega_j W_kj / s_k), and the marker's mass share
//                     mu_k = sum_j m_j c_kj; a marker without fluid gets V_k = 0, 1/s_k = 0, mu_k = 0.
//   ib_marker_forces  f_k = (V^d_k - V_k) / dt                    (eq. 21, §9.4 [choice] sign)
//                     g_k = f_k / s_k (what the spreading pass needs),
//                     F_k = -mu_k f_k = -sum_j F_kj,  F_kj = m_j c_kj f_k     (eqs. 23, 25 as §9.4)
//   ib_spread         a_j = sum_k F_kj / m_j = omega_j sum_k W_kj g_k                         (eq. 24)
// so sum_j m_j a_j = sum_k f_k mu_k = -sum_k F_k: the IB forces on the fluid and on the bodies
// cancel to round-off. Both pair passes are gathers (the spreading list is the transpose, so no
// scatter and no write conflict); outputs are written for every lane of the blocks in the range,
// padding lanes included.
#include <cstdint>
#include <span>

#include "kernels/derivatives.hpp"

namespace ibsph::kernels {

struct IbPairList {
  NeighbourBlocksView blocks;      // lanes: targets (n_particles of them); entries: source indices
  std::span<const int32_t> count;  // real entries per lane, padded to whole blocks (0 on padding lanes)
};

// W for every entry of `list` (weight.size() == list.blocks.neighbour.size()): targets at
// `target`, sources at `source`, minimum image across periodic directions.
void ib_pair_weights(const IbPairList& list, const PeriodicBox& box, const WendlandQuintic& kernel, VectorIn target,
                     VectorIn source, std::span<double> weight, BlockRange range, LoopKind loop = LoopKind::simd);

struct IbInterpolateIn {
  IbPairList pairs;               // the interpolation list (lanes: markers, entries: rows)
  std::span<const double> weight;  // W_kj per entry (ib_pair_weights)
  VectorIn velocity;              // rows: fluid velocity V_j [m/s]
  ScalarIn volume;                // rows: omega_j [m^2]
  ScalarIn mass;                  // rows: m_j [kg/m]
};
struct IbInterpolateOut {
  VectorOut velocity;  // markers: V_k [m/s]
  ScalarOut inv_shepard;  // markers: 1 / s_k [1] (0 without fluid)
  ScalarOut mass_share;   // markers: mu_k = sum_j m_j c_kj [kg/m]
};
void ib_interpolate(const IbInterpolateIn& in, const IbInterpolateOut& out, BlockRange range,
                    LoopKind loop = LoopKind::simd);

struct IbMarkerForcesIn {
  VectorIn desired;       // V^d_k [m/s]
  VectorIn interpolated;  // V_k [m/s]
  ScalarIn inv_shepard;   // 1 / s_k
  ScalarIn mass_share;    // mu_k [kg/m]
  double dt = 0;          // [s]
};
struct IbMarkerForcesOut {
  VectorOut spread;    // g_k = f_k / s_k [m/s^2]
  VectorOut reaction;  // F_k, the force on the body at marker k [N/m]
};
// Pointwise over markers [begin, end).
void ib_marker_forces(const IbMarkerForcesIn& in, const IbMarkerForcesOut& out, int32_t begin, int32_t end,
                      LoopKind loop = LoopKind::simd);

struct IbSpreadIn {
  IbPairList pairs;                // the spreading list (lanes: rows, entries: markers)
  std::span<const double> weight;  // W_kj per entry
  ScalarIn volume;                 // rows: omega_j
  VectorIn spread;                 // markers: g_k (ib_marker_forces)
};
// rows: a_j = sum_k F_kj / m_j [m/s^2].
void ib_spread(const IbSpreadIn& in, VectorOut acceleration, BlockRange range, LoopKind loop = LoopKind::simd);

}  // namespace ibsph::kernels
