#pragma once
// The immersed-boundary coupling of rigid bodies (docs/method.md §9, paper eqs. 18-25).
//
// Each body carries a ring of markers k just inside its surface (body-frame positions at spacing
// about dx0, retracted along the normal by ib_marker_retraction_dx0, §9.2; each with its area
// share dS_k, the surface length it represents); the markers move
// rigidly with the body. Fluid fills the body. Once per step (positions held at r^n through both
// stages, §10.3) build() places the markers, computes W_kj and lists each body's inside fluid
// particles (centre in the body). The pair lists behind them are held between neighbour builds
// (§9.3), like the neighbour lists: each marker's fluid particles from the Morton-ordered cell grid
// (NeighbourSearch::particles_near) within the support plus a slack, the forced fluid particles
// ("rows", ascending particle index), the interpolation list (lanes: markers) and its transpose,
// the spreading list (lanes: rows), and each body's inside candidates; a held pair beyond the
// support has weight 0. apply() then runs one stage's forcing with the passes of
// kernels/immersed_boundary.hpp:
//   V*_j = base_j + dt a_j             the stage velocity without the body (rates of this stage)
//   repeat `sweeps` times (1 = the paper; more = multi-direct forcing, beyond the paper):
//     V_k  = sum_j c_kj V*_j                         (eq. 20)
//     f_k  = (V^d_k - V_k) / dt,  V^d_k = V_b + Omega_b x R_k        (eq. 21, §9.4 [choice])
//     a_j += sum_k F_kj / m_j,  F_kj = m_j c_kj f_k;  V*_j += dt sum_k F_kj / m_j   (eqs. 22-24)
//     F_k += -sum_j F_kj                                                          (eq. 25)
//   the accumulated forcing is added to the fluid acceleration (so the stage update gives eq. 24)
//   f_b = sum_k F_k + sum_{i inside} m_i dV_i/dt,
//   m_b = sum_k R_k x F_k + sum_{i inside} m_i R_i x dV_i/dt           (eqs. 18-19)
// with dV_i/dt the total acceleration of the inside particle in this stage (rates + forcing).
// Every sum has one owner and one order (a marker's or a row's over its list; a body's force over
// its markers, then its inside particles, by index; the diagnostic totals over fixed chunks of
// rows and over bodies, in order), so results are the same on any thread count; the passes run
// on the threads in chunks of blocks when there are many markers, the body sums when there are
// many bodies.
#include <cstdint>
#include <span>
#include <vector>

#include "engine/aligned.hpp"
#include "engine/neighbour_search.hpp"
#include "engine/rigid_body.hpp"
#include "engine/vec2.hpp"
#include "kernels/immersed_boundary.hpp"

namespace ibsph {

// A pair list in the block layout of kernels/immersed_boundary.hpp, with its storage.
class IbBlockList {
 public:
  // Lane l (0 <= l < lanes) gets entries[lane_begin[l], lane_begin[l + 1]); weights are zeroed.
  // Padding entries repeat the lane's first entry (0 for an empty lane); their weight stays 0
  // through ib_pair_weights. Reuses its buffers.
  void assign(std::span<const int32_t> lane_begin, std::span<const int32_t> entries);
  [[nodiscard]] kernels::IbPairList view() const;
  [[nodiscard]] std::span<double> weight() { return {weight_.data(), weight_.size()}; }
  [[nodiscard]] std::span<const double> weight() const { return {weight_.data(), weight_.size()}; }
  [[nodiscard]] int32_t lanes() const { return lanes_; }
  [[nodiscard]] int32_t blocks() const { return static_cast<int32_t>(block_begin_.size()) - 1; }
  [[nodiscard]] int64_t pairs() const { return pairs_; }  // real entries
  // Offset of lane l's k-th entry in the stored arrays.
  [[nodiscard]] int64_t entry(int32_t lane, int32_t k) const {
    const int32_t b = lane / kernels::block_lanes;
    return block_begin_[std::size_t(b)] + int64_t(k) * kernels::block_lanes + lane % kernels::block_lanes;
  }

 private:
  std::vector<int64_t> block_begin_{0};
  aligned_vector<int32_t> neighbour_;
  aligned_vector<int32_t> count_;
  aligned_vector<double> weight_;
  int32_t lanes_ = 0;
  int64_t pairs_ = 0;
};

// The totals of one stage's forcing (per unit depth), for monitoring and for the tests.
struct IbStageTotals {
  Vec2 on_fluid{};        // sum_j m_j (IB acceleration of j), over all sweeps [N/m]
  Vec2 on_bodies{};       // sum_k F_k over all markers and sweeps [N/m]
  double magnitude = 0;   // sum_k |F_k| over all markers and sweeps [N/m] (the scale of the two totals)
  int sweeps = 0;
  int64_t pairs = 0;      // marker-fluid pairs
};

// The rigid motion a body's markers are driven to in a stage.
struct IbTarget {
  Vec2 velocity{};              // [m/s]
  double angular_velocity = 0;  // [rad/s]
};

class ImmersedBoundary {
 public:
  // Markers of `body` at the samples' body-frame points, area share = the samples' arc lengths.
  void add_markers(int32_t body, const SurfaceSamples& surface);
  [[nodiscard]] bool empty() const { return body_.empty(); }
  [[nodiscard]] int32_t marker_count() const { return static_cast<int32_t>(body_.size()); }
  [[nodiscard]] int32_t forced_count() const { return static_cast<int32_t>(row_fluid_.size()); }

  // Which build of `search` is current (a new one may have renumbered the particles), and the
  // largest particle displacement since it [m].
  struct FluidDisplacement {
    int64_t neighbour_build = 0;
    double since_neighbour_build = 0;
  };
  // Once per step, with `search` valid for (x, y): see the header comment. `n` particles,
  // fluid = kind 0.
  void build(const NeighbourSearch& search, std::span<const double> x, std::span<const double> y,
             std::span<const uint8_t> kind, int32_t n, const std::vector<RigidBody>& bodies,
             const kernels::WendlandQuintic& kernel, const FluidDisplacement& fluid);

  struct StageIn {
    std::span<const double> base_vx, base_vy;  // the velocity the stage starts from (V^n) [m/s]
    std::span<const double> volume;            // omega = m / rho of this stage [m^2]
    std::span<const double> mass;              // [kg/m], the same in both stages of a step
    double dt = 0;                             // [s]
    int sweeps = 1;
  };
  // One stage: adds the forcing to (ax, ay) of the forced fluid particles and sets force and
  // torque of every body that has markers (eqs. 18-19, read from (ax, ay) after the forcing).
  // targets[b] is body b's target motion.
  IbStageTotals apply(const StageIn& in, std::span<double> ax, std::span<double> ay, std::span<const IbTarget> targets,
                      std::vector<RigidBody>& bodies);

  // The no-slip error left by the last apply(): max and rms over markers of |V_k - V^d_k|, V_k
  // interpolated from the forced stage velocity [m/s]. A diagnostic, on request: one more
  // interpolation (as costly as a sweep's), which overwrites the interpolation outputs that the
  // next apply() recomputes. Valid until the next build().
  struct Slip {
    double max = 0, rms = 0;
  };
  [[nodiscard]] Slip last_stage_slip();

  // ---- inspection (tests, bench) -----------------------------------------------------------
  // World positions at the last build.
  [[nodiscard]] std::span<const double> marker_x() const { return {mx_.data(), body_.size()}; }
  [[nodiscard]] std::span<const double> marker_y() const { return {my_.data(), body_.size()}; }
  [[nodiscard]] std::span<const double> marker_area_share() const { return {ds_.data(), ds_.size()}; }
  [[nodiscard]] std::span<const int32_t> marker_body() const { return body_; }
  [[nodiscard]] const IbBlockList& interpolation_list() const { return interp_; }
  [[nodiscard]] const IbBlockList& spreading_list() const { return spread_; }
  // The forced fluid particles ("rows"), by index: row r of the lists is particle forced_particles()[r].
  [[nodiscard]] std::span<const int32_t> forced_particles() const { return row_fluid_; }
  // How many times the pair lists were made (build() reuses them while they hold).
  [[nodiscard]] int64_t list_builds() const { return list_builds_; }
  // The next build() makes the pair lists anew (after the particles were replaced).
  void drop_lists() { held_.valid = false; }
  // The kernel passes alone on the current lists and stage arrays (the bench suite).
  void run_interpolation_pass(kernels::LoopKind loop);
  void run_spreading_pass(kernels::LoopKind loop);

 private:
  [[nodiscard]] bool lists_hold(const NeighbourSearch& search, const std::vector<RigidBody>& bodies,
                                const FluidDisplacement& fluid) const;
  void make_lists(const NeighbourSearch& search, std::span<const double> x, std::span<const double> y,
                  std::span<const uint8_t> kind, int32_t n, const kernels::WendlandQuintic& kernel,
                  const std::vector<RigidBody>& bodies, const FluidDisplacement& fluid);
  void hold_inside_candidates(const NeighbourSearch& search, std::span<const double> x, std::span<const double> y,
                              std::span<const uint8_t> kind, const std::vector<RigidBody>& bodies, double slack);
  void find_inside(const kernels::PeriodicBox& box, std::span<const double> x, std::span<const double> y,
                   const std::vector<RigidBody>& bodies);
  void interpolate(kernels::LoopKind loop = kernels::LoopKind::simd);
  void spread(kernels::LoopKind loop = kernels::LoopKind::simd);

  // Markers (padded to whole blocks where the passes read or write them).
  std::vector<int32_t> body_;
  std::vector<kernels::BlockRange> marker_range_;  // each body's markers [begin, end)
  std::vector<double> local_x_, local_y_, ds_;
  aligned_vector<double> mx_, my_, rx_, ry_;            // world position and R_k = position - centre at r^n
  aligned_vector<double> dvx_, dvy_;                    // V^d_k
  aligned_vector<double> vx_, vy_, inv_s_, mu_;         // interpolation outputs
  aligned_vector<double> gx_, gy_, fx_, fy_;            // f_k / s_k, and F_k of one sweep
  aligned_vector<double> fx_sum_, fy_sum_;              // F_k over the sweeps
  // Rows: the forced fluid particles.
  std::vector<int32_t> row_fluid_;
  aligned_vector<double> row_x_, row_y_, row_vx_, row_vy_, row_volume_, row_mass_;
  aligned_vector<double> row_ax_, row_ay_, row_acc_x_, row_acc_y_;
  IbBlockList interp_, spread_;
  // Inside fluid particles of each body: [inside_begin_[b], inside_begin_[b + 1]).
  std::vector<int32_t> inside_begin_, inside_;
  std::vector<double> inside_rx_, inside_ry_;
  // Build scratch.
  std::vector<int32_t> row_of_, candidates_, lane_begin_, entries_, fill_;
  std::vector<std::vector<int32_t>> thread_entries_;  // build(): each thread's share of the marker search
  struct alignas(64) InsideList {  // one body's inside search (a cache line of its own: threads fill them)
    std::vector<int32_t> candidates;  // held with the pair lists
    std::vector<int32_t> index;
    std::vector<double> rx, ry;
  };
  std::vector<InsideList> inside_of_body_;
  // The pair lists' validity: made on neighbour build neighbour_build with reach h + slack, when
  // the particles had moved fluid_at_build since it and the bodies stood at position, angle.
  struct HeldLists {
    bool valid = false;
    int64_t neighbour_build = 0;
    double slack = 0, fluid_at_build = 0;
    std::vector<Vec2> position;
    std::vector<double> angle;
  };
  HeldLists held_;
  std::vector<double> marker_reach_;  // each body's farthest marker from its centre [m]
  std::vector<Rotation> body_rotation_;  // each body's rotation at r^n, for its markers
  int64_t list_builds_ = 0;
  std::vector<Vec2> on_fluid_chunk_, on_bodies_of_;  // apply(): the totals' parts, in a fixed order
  bool rows_have_mass_ = false;      // row_mass_ gathered since build()
  bool last_sweep_pending_ = false;  // row_vx_, row_vy_ lack the last sweep's update (last_stage_slip)
  double dt_ = 0;                    // of the last apply()
};

}  // namespace ibsph
