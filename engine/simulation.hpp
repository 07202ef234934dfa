#pragma once
// The fluid-solid solver: weakly compressible SPH with walls and rigid bodies (docs/method.md).
//
// One step (docs/method.md §10): neighbour lists valid at r^n (reused, or rebuilt with the Morton
// sort), then two stages at fixed positions (predictor from state n, corrector from state *),
// each running the passes of the stage pipeline in order (`pipeline_passes()`, §12) and then the
// stage update; V^{n+1} = (V* + V**)/2, rho^{n+1} = (rho* + rho**)/2 (eqs. 26-27),
// r^{n+1} = r^n + dt V^{n+1} (eq. 28) for fluid particles, particle shifting (§11), and the
// bodies moved rigidly.
//
// The work is split by concern over these files:
//   simulation.cpp          construction and building the case (particles, walls, bodies)
//   stage_pipeline.cpp      the table of stage passes, the passes, the stage update
//   time_stepping.cpp       a step: neighbour lists, dt (eq. 29), advection, blow-up check
//   shifting_step.cpp       particle shifting after the advection
//   open_boundaries.cpp     inflow and outflow buffers: their state, particles entering and leaving
//   simulation_state.cpp    the case identity and the state carried between steps (checkpoints)
//
// Walls are one layer of boundary particles with a prescribed velocity (walls that slide along
// themselves, like the moving plates of Couette flow, keep their particles in place: the wall is
// translation invariant) and a pressure from eq. 13.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/aligned.hpp"
#include "engine/contact.hpp"
#include "engine/fluid_parameters.hpp"
#include "engine/immersed_boundary.hpp"
#include "engine/neighbour_search.hpp"
#include "engine/open_boundary.hpp"
#include "engine/particle_store.hpp"
#include "engine/rigid_body.hpp"
#include "engine/vec2.hpp"
#include "kernels/renormalisation.hpp"
#include "kernels/wendland.hpp"

namespace ibsph {

// A wall: a set of boundary particles moving with one prescribed velocity.
struct Wall {
  Vec2 velocity{};  // [m/s], constant in time
};

// Totals over fluid particles (per unit depth); with open boundaries, over the fluid between them
// (not the buffers).
struct FluidMonitor {
  double time = 0;
  int64_t particles = 0;      // fluid particles counted
  double mass = 0;            // [kg/m]
  Vec2 momentum{};            // [kg/s]
  double kinetic_energy = 0;  // [J/m]
  double max_speed = 0;       // [m/s]
  double mean_density = 0;    // average of rho over the fluid particles [kg/m^3]
  double min_density = 0, max_density = 0;
};

// The mass that has crossed the open boundaries since the start (per unit depth).
struct OpenBoundaryTotals {
  double entered_mass = 0;  // into the fluid from the inflow buffers [kg/m]
  double left_mass = 0;     // out of the fluid, into an outflow buffer or back into an inflow one [kg/m]
  int64_t entered = 0, left = 0;  // the same as particle counts (a particle that returns counts -1)
};

// A run stopped because the state is no longer physical (non-finite values or a density ratio
// outside the bound). The message names the step, time and first bad particle.
struct BlowUpError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The two stages of a step (eqs. 26-27).
enum class Stage : uint8_t { predictor, corrector };

class CheckpointWriter;
class CheckpointReader;

class Simulation {
 public:
  // Throws ParameterError (an std::invalid_argument) naming the case-file key of a bad parameter.
  Simulation(const FluidParameters& params, const SearchDomain& domain);

  // ---- building the case (before the first step) ------------------------------------------
  // Particles get volume dx0^2 and mass rho0 dx0^2 (docs/method.md §13).
  void add_fluid_particle(Vec2 position, Vec2 velocity = {}, double pressure = 0);
  int32_t add_wall(const Wall& wall);
  void add_wall_particle(int32_t wall, Vec2 position, Vec2 outward_normal);
  // A straight wall from a to b (inclusive) with particles every dx0 and the given normal
  // (pointing into the fluid).
  void add_wall_segment(int32_t wall, Vec2 a, Vec2 b, Vec2 outward_normal);
  // Marks wall particle i as a corner of the box (FluidParameters::corner_viscous_term).
  void mark_wall_corner(int32_t i);

  // A rigid body. Direct method: one layer of body particles on its surface at spacing about dx0
  // (§7, §13). Immersed boundary: markers at ib_marker_spacing_dx0, retracted by
  // ib_marker_retraction_dx0 (§9); the caller fills the body with fluid. With `fixed` the body's
  // motion is prescribed: it keeps the initial velocity and angular velocity (zero: held in
  // place); its force and torque are still computed. Returns the body index.
  int32_t add_body(std::shared_ptr<const BodyShape> shape, double density, const BodyState& initial,
                   bool fixed = false);
  // A body whose motion is prescribed as a function of time (engine/rigid_body.hpp); a
  // PrescribedMotion of kind none is a free body.
  int32_t add_body(std::shared_ptr<const BodyShape> shape, double density, const BodyState& initial,
                   const PrescribedMotion& motion);
  // Planes the bodies are kept off by the contact force (the channel walls; bodies are kept off
  // each other too, engine/contact.hpp).
  void add_contact_plane(const ContactPlane& plane) { contact_planes_.push_back(plane); }
  // An inflow or outflow (engine/open_boundary.hpp, docs/method.md §15); the fluid particles the
  // caller lays out in its buffer become the buffer's at the first step. A case needs at least one
  // of each, and numerics.hold_fluid_volume off. Throws ParameterError naming the case-file key
  // (open_boundaries[k].*) of a value that cannot work. Returns the boundary's index.
  int32_t add_open_boundary(const OpenBoundary& boundary);
  // True if p lies inside a body or closer than `margin` to its surface (for laying out fluid).
  [[nodiscard]] bool inside_any_body(Vec2 p, double margin) const;

  // ---- running ------------------------------------------------------------------------------
  void step();                   // one predictor-corrector step
  void run_until(double t_end);  // steps until time() >= t_end (last step not shortened)
  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] double last_dt() const { return dt_; }
  // eq. 29's dx_min for the step prepared last: the smallest pair distance inside the support.
  [[nodiscard]] double min_pair_distance() const { return min_pair_distance_; }
  [[nodiscard]] int64_t steps() const { return steps_; }
  [[nodiscard]] FluidMonitor monitor() const;
  // The smallest gaps between the bodies' true shapes, and between a body and a contact plane, at
  // the current state (engine/contact.hpp; pairs farther apart than the contact range or 2 dx0,
  // whichever is larger, are not measured). Every step ends by refusing a gap <= 0 (check_state).
  [[nodiscard]] SmallestGaps body_gaps() const;

  // ---- checkpoints ---------------------------------------------------------------------------
  // Appends everything carried from one step to the next: the case identity (parameters, domain,
  // walls, contact planes, bodies: to refuse a checkpoint of another case), every `state` field of
  // the particle store in its current order (padding included; a field registered later is
  // included automatically), the bodies' state, state at t^n, accelerations (the lagged ones eq.
  // 13 uses), force, torque and contact force, and time, step count, last dt, smallest pair
  // distance and whether a step was prepared. Scratch fields are recomputed inside a step before
  // they are read and are not saved.
  void save_state(CheckpointWriter& out) const;
  // Restores what save_state wrote into a simulation built the same way (same parameters, same
  // particles, walls and bodies added in the same order). Throws CheckpointError naming the first
  // difference; the simulation is unchanged then. After it, step() continues bit-exactly.
  void load_state(CheckpointReader& in);

  // ---- the pipeline, pass by pass (for the bench suite) -------------------------------------
  // Names of the passes of one stage, in order (§12): the names of the pipeline table.
  static std::vector<std::string_view> pipeline_passes();
  // Start of a step: the neighbour lists (reused, or rebuilt with the Morton sort when a
  // particle has moved half the skin since the last build), the IB pair lists, dt.
  void prepare_step();
  // The next prepare_step() sorts and rebuilds the lists whatever the motion (bench hook).
  void invalidate_neighbour_lists() { force_rebuild_ = true; }
  // Neighbour-list builds so far (each with a Morton sort), for the bench and the progress line.
  [[nodiscard]] int64_t neighbour_builds() const { return neighbour_builds_; }
  // One pass of the stage pipeline on the current state, or "shifting_displacements" (the
  // shifting's dr only, not applied).
  void run_pass(std::string_view name);

  // ---- state --------------------------------------------------------------------------------
  [[nodiscard]] ParticleStore& store() { return store_; }
  [[nodiscard]] const ParticleStore& store() const { return store_; }
  [[nodiscard]] const CoreFields& core_fields() const { return core_; }
  [[nodiscard]] const FluidParameters& parameters() const { return params_; }
  [[nodiscard]] const SearchDomain& domain() const { return domain_; }
  [[nodiscard]] const NeighbourSearch& search() const { return search_; }
  [[nodiscard]] int32_t fluid_count() const;
  [[nodiscard]] const std::vector<Wall>& walls() const { return walls_; }
  [[nodiscard]] const std::vector<RigidBody>& bodies() const { return bodies_; }
  [[nodiscard]] const std::vector<OpenBoundary>& open_boundaries() const { return open_boundaries_; }
  [[nodiscard]] const OpenBoundaryTotals& open_boundary_totals() const { return open_totals_; }
  // Where a particle is with respect to the open boundaries (the `zone` field; without open
  // boundaries there is no such field and every fluid particle is interior).
  enum class Zone : uint8_t {
    interior = 0,
    inflow = 1,    // in an inflow buffer
    outflow = 2,   // in an outflow buffer
    entered = 3,   // interior, came from an inflow buffer: its replacement enters at the next build
    leaving = 4,   // past the back of an outflow buffer or back into an inflow one: removed at the next build
  };
  [[nodiscard]] FieldId<uint8_t> zone_field() const { return zone_; }
  [[nodiscard]] double support_radius() const { return kernel_.h; }
  // Particle i for messages: "id 7 (wall 0) at (x, y) m".
  [[nodiscard]] std::string describe_particle(int32_t i) const;
  // Immersed boundary: the markers and pair lists of the current step, and the forcing totals of
  // the predictor and corrector stages of the last step.
  [[nodiscard]] const ImmersedBoundary& immersed_boundary() const { return ib_; }
  [[nodiscard]] ImmersedBoundary& immersed_boundary() { return ib_; }
  [[nodiscard]] const std::array<IbStageTotals, 2>& ib_stage_totals() const { return ib_totals_; }

 private:
  // ---- building (simulation.cpp) ----
  // A new particle with mass rho0 dx0^2 and density from the EOS; returns its index.
  int32_t append_particle(ParticleKind kind, int32_t owner, Vec2 position, Vec2 velocity, double pressure);

  // ---- the stage pipeline (stage_pipeline.cpp) ----
  struct Pass {
    std::string_view name;
    void (Simulation::*run)();
  };
  static std::span<const Pass> stage_pipeline();  // the passes of a stage, in order
  void run_stage(Stage stage);                    // the pipeline, then the stage update
  void pass_boundary_kinematics();
  void pass_volumes();
  void pass_renormalised_velocity_derivatives();
  void pass_boundary_pressure();
  void pass_pressure_gradient();
  void pass_pressure_second_derivatives();
  void pass_rates();
  void pass_immersed_boundary();
  void pass_body_forces();
  void direct_body_forces();
  void update_stage(Stage stage);
  [[nodiscard]] kernels::PairContext pair_context() const;
  // pair_context() with PairContext::records packed from q (the record field of the pass it is
  // for: v_x, P or the kind), into pair_records_.
  template <class Q>
  [[nodiscard]] kernels::PairContext pair_context_with_records(std::span<Q> q);
  // pair_context() with the records as they are (the caller knows they are current).
  [[nodiscard]] kernels::PairContext pair_context_with_packed_records() const;

  // ---- a step (time_stepping.cpp) ----
  // Lists (and the IB pairs) for the step; true if they were built here. Leaves dt alone.
  bool prepare_lists();
  // Rebuilds the neighbour lists (Morton sort included) unless they cover the current positions:
  // no particle has moved more than half the skin since the last build. True if it rebuilt.
  bool refresh_neighbour_lists();
  [[nodiscard]] double max_displacement_since_build() const;
  // dt (eq. 29) from the listing's dx_min (just built) or from a pass over the lists.
  void compute_time_step(bool lists_just_built);
  [[nodiscard]] double max_speed_squared() const;  // eq. 29's V_max^2 at the start of a step
  void set_time_step(double min_pair_distance, double vmax2);  // eq. 29 (dx_min infinity: no pair)
  // Throws for a zero or non-finite dt, naming the closest pair: std::invalid_argument before the
  // first step (the layout is bad), BlowUpError after.
  [[noreturn]] void refuse_time_step(double vmax2) const;
  // The factor that brings the fluid's total volume sum m/rho back to its initial value
  // (FluidParameters::hold_fluid_volume; 1 when off). The first call records that value.
  double fluid_volume_correction();
  // r^{n+1} = r^n + dt V^{n+1} for the fluid (eq. 28), rho and P scaled by `density_factor`;
  // returns V_max^2 over the fluid.
  double advect_fluid(double density_factor);
  // Bodies to X^{n+1}, their particles with them, everything wrapped into periodic boxes.
  void move_bodies_and_wrap();
  void check_state() const;
  void check_bodies_apart() const;  // BlowUpError naming two bodies (or a body and a wall) in contact

  // ---- shifting (shifting_step.cpp) ----
  [[nodiscard]] bool shifting_enabled(double vmax2) const;
  // The displacements dr at r^{n+1} into shift_x_, shift_y_; false (nothing computed) when off.
  bool shifting_displacements(double vmax2);
  void shift_fluid(double vmax2);  // lists refreshed for r^{n+1}, dr computed and applied

  // ---- open boundaries (open_boundaries.cpp) ----
  // The buffers' state for the stage: inflow velocity and extrapolated pressure, outflow pressure
  // and extrapolated velocity (a pass of the stage pipeline; nothing without open boundaries).
  void pass_open_boundaries();
  // At the first neighbour-list build: the fluid particles in the buffers become buffer particles.
  void classify_open_boundary_particles();
  // After the advection and shifting: particles that crossed a line change zone.
  void cross_open_boundaries();
  // Before a neighbour-list build: replacements enter the inflow buffers, leaving particles go.
  void exchange_open_boundary_particles();
  [[nodiscard]] bool in_open_fluid(uint8_t zone) const {
    return zone == uint8_t(Zone::interior) || zone == uint8_t(Zone::entered);
  }

  // ---- case identity (simulation_state.cpp) ----
  // Named numbers that identify the case (parameters, domain, walls, bodies) for checkpoints.
  [[nodiscard]] std::vector<std::pair<std::string, double>> describe_case() const;

  FluidParameters params_;
  SearchDomain domain_;
  kernels::WendlandQuintic kernel_;
  ParticleStore store_;
  CoreFields core_;
  NeighbourSearch search_;
  std::vector<Wall> walls_;
  std::vector<RigidBody> bodies_;
  std::vector<ContactPlane> contact_planes_;
  std::vector<OpenBoundary> open_boundaries_;
  FieldId<uint8_t> zone_;  // registered by the first add_open_boundary
  FieldId<double> buffer_row_;  // an inflow buffer particle's coordinate along the line (its lattice row)
  FieldId<double> ref_x_, ref_y_, ref_nx_, ref_ny_;  // body particles: body-frame position and normal
  FieldId<double> built_x_, built_y_;                // positions at the last neighbour-list build
  FieldId<uint8_t> wall_corner_;                     // 1 at a box's corner particles

  // Scratch fields (recomputed inside a step).
  FieldId<double> volume_, bxx_, bxy_, byy_, bhxx_, bhxy_, bhyy_;
  FieldId<uint8_t> renorm_flags_;
  FieldId<double> dvx_dx_, dvx_dy_, dvy_dx_, dvy_dy_;  // <grad V>, (grad V)_ab = d V_b / d x_a
  FieldId<double> lap_vx_, lap_vy_;                    // <lap V>
  FieldId<double> gx_, gy_;                            // G = <grad P / rho>
  FieldId<double> div_grad_p_, div_g_;                 // eqs. 10 and 9
  FieldId<double> ax_, ay_, drho_dt_;                  // rates
  FieldId<double> vx_n_, vy_n_, rho_n_;                // state n kept through the stages
  FieldId<double> bax_, bay_;                          // boundary particle acceleration
  FieldId<double> p_lagged_;                           // p before the boundary-pressure pass (eq. 13)
  FieldId<double> wall_shear_;                         // body particles: mu dU_t/dn (wall_fit traction)
  std::vector<double> body_angular_velocity_;          // by body, for the wall_fit traction
  FieldId<double> shift_x_, shift_y_;                  // shifting displacement
  aligned_vector<double> pair_records_;                // (x, y, omega, q) per particle, see pair_context_with_records
  // The stage runs (run_stage and run_pass count them), and the one whose pressure gradient pass
  // packed the pressure records: its pressure second derivatives pass reuses them (P, x, y and
  // omega do not change between the two passes).
  int64_t stage_runs_ = 0, pressure_records_run_ = -1;

  // Carried from one step to the next, like the state fields and the bodies: whatever is added
  // here must be saved and restored by save_state / load_state.
  ImmersedBoundary ib_;
  std::array<IbStageTotals, 2> ib_totals_{};
  std::vector<IbTarget> ib_targets_;
  std::vector<Rotation> body_rotation_;  // each body's rotation at r^{n+1}, for its particles
  Stage current_stage_ = Stage::predictor;
  int64_t contact_step_ = -1;  // the step whose contact forces the bodies hold (pass_body_forces)
  // The friction's tangential springs at the start of the step, and after it (pass_body_forces;
  // kept by step()).
  TangentialSprings tangential_springs_, tangential_springs_next_;

  OpenBoundaryTotals open_totals_;
  int32_t next_id_ = 0;             // the id the next particle gets (ids are never reused)
  std::vector<int32_t> near_scratch_;  // open boundaries: the fluid near a mirror point
  std::vector<uint8_t> keep_scratch_;  // open boundaries: the particles kept at an exchange
  aligned_vector<double> buffer_flag_;  // open boundaries: 1 for a buffer particle, for eq. 29's dx_min
  double fluid_volume_target_ = 0;  // sum m/rho of the fluid at the first step (0: not yet taken)
  double time_ = 0;
  double dt_ = 0;
  double min_pair_distance_ = 0;
  int64_t steps_ = 0;
  bool prepared_ = false;
  bool dt_pending_ = false;   // step(): dt comes from the predictor's first pair pass
  double pending_vmax2_ = 0;  // V_max^2 for it, taken before the boundary kinematics
  // lists_current_: search_ holds the lists of built_x_, built_y_ (false before the first build
  // and after load_state, which restores built_x_, built_y_; the next step lists from them
  // again, in the same order, so a resumed run continues bit-exactly). lists_ever_built_ (saved):
  // built_x_, built_y_ hold a build.
  bool lists_current_ = false;
  bool lists_ever_built_ = false;
  bool force_rebuild_ = false;
  int64_t neighbour_builds_ = 0;
  double displacement_since_build_ = 0;  // the largest particle displacement since built_x_, built_y_ [m]
};

}  // namespace ibsph
