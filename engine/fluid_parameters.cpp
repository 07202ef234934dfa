#include "engine/fluid_parameters.hpp"

#include <array>

namespace ibsph {

std::span<const std::string_view> choice_names(ShiftingLaw) {
  static constexpr std::array<std::string_view, 3> names{"fickian", "xu", "off"};
  return names;
}

std::span<const std::string_view> choice_names(BodyMethod) {
  static constexpr std::array<std::string_view, 2> names{"direct", "ib"};
  return names;
}

std::span<const std::string_view> choice_names(DirectViscousTraction) {
  static constexpr std::array<std::string_view, 2> names{"gradient", "wall_fit"};
  return names;
}

const std::vector<Parameter<FluidParameters>>& fluid_parameter_table() {
  using P = FluidParameters;
  using kernels::RenormalisationParams;
  static const std::vector<Parameter<P>> table{
      parameter<P, &P::rho0>("fluid.density_kg_m3", "kg/m^3", positive, "reference density rho0 of the fluid (eq. 3)"),
      parameter<P, &P::mu>("fluid.mu_Pa_s", "Pa s", positive,
                           "dynamic viscosity mu (or give fluid.nu_m2_s, the kinematic one)", true),
      parameter<P, &P::c>("fluid.sound_speed_m_s", "m/s", positive,
                          "speed of sound c of the equation of state (eq. 3); about 10 times the largest flow speed",
                          true),
      parameter<P, &P::p0>("fluid.background_pressure_Pa", "Pa", finite,
                           "background pressure P0 of the equation of state (eq. 3)"),
      parameter<P, &P::body_force>("fluid.body_force_m_s2", "m/s^2", finite,
                                   "uniform body force per unit mass on the fluid (drives a channel flow)"),
      parameter<P, &P::dx0>("numerics.dx0_m", "m", positive,
                            "initial particle spacing dx0; the default is the falling cylinder's validated "
                            "resolution, 12.5 spacings per radius (per smallest feature of other shapes)",
                            false, "smallest body feature (radius, half-thickness) / 12.5; without bodies, the domain's shortest side / 50"),
      parameter<P, &P::alpha>("numerics.time_step_factor", "", open_interval(0, 1), "factor alpha of the time step, eq. 29"),
      parameter<P, &P::shifting>("numerics.shifting.law", "", finite,
                                 "particle shifting after each step: fickian (Lind/Sun, continuous at the support edge), "
                                 "xu (the paper's eq. 30) or off"),
      parameter<P, &P::fickian_a>("numerics.shifting.fickian_a", "", non_negative,
                                  "coefficient A of the Fickian law, D = A (h/2) V_max dt"),
      parameter<P, &P::beta>("numerics.shifting.beta", "", non_negative, "coefficient beta of eq. 30 (law xu)"),
      parameter<P, &P::neighbour_skin_dx0>("numerics.neighbour_skin_dx0", "dx0", non_negative,
                                           "skin of the neighbour lists: speed only, results keep every pair inside "
                                           "the support"),
      parameter<P, &P::hold_fluid_volume>("numerics.hold_fluid_volume", "", finite,
                                          "hold the fluid's total volume (sum of m/rho) at its initial value, as a "
                                          "closed or periodic domain does; off: the mean density may drift"),
      parameter<P, &P::corner_viscous_term>("numerics.corner_viscous_term", "", finite,
                                            "keep the viscous term of eq. 13 at a box's four corner particles; false "
                                            "drops it there (docs/method.md 7.7: it can run away at a corner)"),
      parameter<P, &P::max_density_ratio>("numerics.max_density_ratio", "", positive,
                                          "blow-up guard: the run stops when |rho/rho0 - 1| exceeds this"),
      parameter<P, &P::dt_factor>("numerics.debug_dt_factor", "", positive,
                                  "debug: multiplies the eq. 29 time step (> 1 makes a run unstable)"),
      parameter<P, &P::renormalisation, &RenormalisationParams::b_max_condition>(
          "numerics.renormalisation.b_max_condition", "", at_least(1),
          "B (eq. 5) falls back to the identity when the condition number of its matrix reaches this"),
      parameter<P, &P::renormalisation, &RenormalisationParams::bh_max_condition>(
          "numerics.renormalisation.bh_max_condition", "", at_least(1),
          "Bh (eq. 7) falls back when the condition number of its system reaches this"),
      parameter<P, &P::renormalisation, &RenormalisationParams::bh_require_positive>(
          "numerics.renormalisation.bh_require_positive", "", finite,
          "Bh also falls back when it is not positive definite"),
      parameter<P, &P::gravity>("gravity_m_s2", "m/s^2", finite,
                                "gravity, acting on the bodies as their net weight (M - rho0 A) g"),
      parameter<P, &P::contact_range_dx0>("contact.range_dx0", "dx0", non_negative,
                                          "the repulsion between bodies and walls and between bodies acts below "
                                          "this gap (0: no contact force)"),
      parameter<P, &P::contact_force_net_weights>("contact.force_net_weights", "", non_negative,
                                                  "repulsion at touching, in net weights |M - rho0 A| |g| of the body "
                                                  "(of the heavier of two bodies)"),
      parameter<P, &P::contact_force_N_m>("contact.force_N_m", "N/m", non_negative,
                                          "repulsion at touching at least this (for bodies without net weight)"),
      parameter<P, &P::contact_wall_force_factor>("contact.wall_force_factor", "", positive,
                                                  "the repulsion between a body and a wall is this times the one "
                                                  "the two laws above give the body (1: the same law as between "
                                                  "bodies)"),
      parameter<P, &P::contact_friction>("contact.friction", "", non_negative,
                                         "Coulomb friction coefficient of the contact's tangential force, a "
                                         "spring-slider per contact (0: frictionless; docs/method.md 8.4)"),
      parameter<P, &P::body_method>("solid.method", "", finite,
                                    "solid-boundary treatment of the bodies: direct (body particles) or ib "
                                    "(immersed boundary)"),
      parameter<P, &P::direct_viscous_traction>(
          "solid.direct.viscous_traction", "", finite,
          "viscous traction of eqs. 16-17 at a body particle: gradient (its renormalised velocity "
          "gradient, the paper) or wall_fit (tangential, from a no-slip fit of the fluid next to it; "
          "docs/method.md 7.8)"),
      parameter<P, &P::ib_sweeps>("solid.ib.sweeps", "", at_least(1),
                                  "forcing sweeps per stage (1 = the paper; more = multi-direct forcing)"),
      parameter<P, &P::ib_marker_spacing_dx0>("solid.ib.marker_spacing_dx0", "dx0", positive,
                                              "spacing of the markers on a body surface"),
      parameter<P, &P::ib_marker_retraction_dx0>("solid.ib.marker_retraction_dx0", "dx0", non_negative,
                                                 "markers moved inward from the surface by this (0 = on the "
                                                 "surface, the paper, right for slow flow; 0.75 suits boundary "
                                                 "layers as thin as the kernel: "
                                                 "docs/validation/immersed_boundary.md 3.3)"),
  };
  return table;
}

void validate(const FluidParameters& p) { validate(fluid_parameter_table(), p); }

}  // namespace ibsph
