#pragma once
// The solver's parameters: the fluid, the numerics, the solid-boundary method and the contact
// model. Each member's initialiser is its default, and the defaults are the configuration the
// benchmarks were validated with (docs/validation/README.md); the paper's literal choices stay
// available by name (eq. 30 shifting: ShiftingLaw::xu; markers on the surface:
// ib_marker_retraction_dx0 = 0).
//
// fluid_parameter_table() describes every member once (case-file key with its SI unit, unit,
// rule, meaning): the Simulation validates with it, the case reader reads and writes with it,
// the scenario binaries make their flags from it and the checkpoint identifies the case by it.
// Adding a parameter: its member here, with its default, and its row in fluid_parameters.cpp.
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "engine/parameter_table.hpp"
#include "engine/vec2.hpp"
#include "kernels/renormalisation.hpp"

namespace ibsph {

// Which particle-shifting law runs after each step (docs/method.md §11).
enum class ShiftingLaw : uint8_t {
  fickian,  // Lind et al. 2012 with Sun et al. 2017's anti-pairing term, D = A (h/2) V_max dt
  xu,       // the paper's eq. 30 (after Xu, Stansby & Laurence 2009), coefficient beta
  off,
};
std::span<const std::string_view> choice_names(ShiftingLaw);

// The solid-boundary treatment of the bodies; channel walls are boundary particles with eq. 13
// in both.
enum class BodyMethod : uint8_t {
  direct,             // one layer of body particles, eq. 13, body force by eqs. 16-17
  immersed_boundary,  // markers, fluid fills the body, forcing by eqs. 20-25, body force by eqs. 18-19
};
std::span<const std::string_view> choice_names(BodyMethod);

// How the direct method's eqs. 16-17 take the viscous traction n . tau at a body particle
// (docs/method.md §7.8).
enum class DirectViscousTraction : uint8_t {
  gradient,  // mu (grad V + grad V^T) . n with the particle's renormalised gradient (eq. 4): the paper
  wall_fit,  // mu dU_t/dn t from a no-slip fit of the fluid neighbours' relative velocity (kernels/wall_shear.hpp)
};
std::span<const std::string_view> choice_names(DirectViscousTraction);

struct FluidParameters {
  // ---- fluid ----
  double rho0 = 1000;      // reference density [kg/m^3]
  double mu = 1e-3;        // dynamic viscosity [Pa s]
  double c = 1;            // speed of sound [m/s]
  double p0 = 0;           // background pressure in the EOS P - P0 = c^2 (rho - rho0) [Pa]
  Vec2 body_force{};       // uniform body force on the fluid [m/s^2]
  // ---- numerics ----
  double dx0 = 0;          // initial particle spacing [m] (no default)
  double alpha = 0.5;      // time-step factor of eq. 29
  ShiftingLaw shifting = ShiftingLaw::fickian;
  double fickian_a = 2;    // A of the Fickian law (delta+-SPH uses 4)
  double beta = 0.02;      // beta of eq. 30 (the paper: 0.02 falling cylinder, 0.01 Couette)
  // Skin of the neighbour lists [dx0]: pairs are listed out to the support plus the skin and the
  // lists (with the Morton sort) are rebuilt once a particle has moved half of it (docs/engine.md).
  double neighbour_skin_dx0 = 0.2;
  // Hold the fluid's total volume sum_i m_i / rho_i at its initial value, as a closed or periodic
  // domain holds its area: removes the drift of the mean density that the bias of the discrete
  // divergence integrates up in long runs (docs/method.md §5).
  bool hold_fluid_volume = true;
  // Keep eq. 13's viscous term at a box's corner particles (docs/method.md §7.7): false drops it
  // there, where a fluid particle pressed into the corner can make it run away.
  bool corner_viscous_term = true;
  double max_density_ratio = 0.5;  // blow-up guard: |rho / rho0 - 1| above this stops the run
  double dt_factor = 1;    // debug: multiplies the eq. 29 time step (> 1 lets a test force a blow-up)
  kernels::RenormalisationParams renormalisation{};
  // ---- bodies ----
  Vec2 gravity{};          // on bodies only, as net weight (M - rho0 A) g [m/s^2]
  // Repulsion between bodies and walls and between bodies (docs/method.md §8.4): F = F0 ((range -
  // gap) / range)^2 for a gap below the range, F0 = contact_force_net_weights |M - rho0 A| |g| of
  // the heavier body, or contact_force_N_m where larger (range 0 turns it off).
  double contact_range_dx0 = 2;
  double contact_force_net_weights = 10;
  double contact_force_N_m = 0;  // F0 at least this [N/m] (for bodies without net weight)
  // A body-wall contact's F0 is this times a body's own (Glowinski et al. 2001 give the walls a
  // stiffness of their own); 1: the same law for both.
  double contact_wall_force_factor = 1;
  // Coulomb friction of the contact, a tangential spring-slider per contact (engine/contact.hpp);
  // 0: frictionless.
  double contact_friction = 0;
  BodyMethod body_method = BodyMethod::direct;
  DirectViscousTraction direct_viscous_traction = DirectViscousTraction::gradient;
  int ib_sweeps = 1;                   // IB forcing sweeps per stage: 1 = the paper, more = multi-direct forcing
  double ib_marker_spacing_dx0 = 1;    // IB marker spacing on body surfaces [dx0]
  // IB markers moved inward from the surface along its normal [dx0]; 0 = on the surface (the
  // paper). Compensates the kernel-width thickening of the diffuse interface (docs/method.md §9).
  double ib_marker_retraction_dx0 = 0.75;
};

// Every member of FluidParameters, once, with its case-file key (docs/case-format.md).
const std::vector<Parameter<FluidParameters>>& fluid_parameter_table();

// Throws ParameterError naming the case-file key of the first value that breaks its rule.
void validate(const FluidParameters& p);

}  // namespace ibsph
