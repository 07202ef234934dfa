// Steady slow-flow drag on a fixed cylinder in one cell of a square array (scenarios/cylinder_array,
// docs/validation.md §6.4) at a / dx0 = 6.4, against Sangani & Acrivos (1982), by both methods.
// This is where the immersed boundary's placement of its markers shows: in slow flow the markers on
// the body's surface (the paper's placement) give the body's own drag, and a retraction d makes the
// body act as a circle of radius a - d.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "engine/case_builder.hpp"
#include "engine/case_reader.hpp"

using namespace ibsph;

namespace {

struct SteadyDrag {
  double balance;  // F / (rho0 g A): A the area whose fluid the body holds (exact: 1)
  double k;        // F_SA / (mu U), Sangani & Acrivos's dimensionless drag
};

// The case file at dx0 = 1.25e-4 m (80 spacings per cell), averaged over t = 54-60 s as analyse.py
// does (the flow rate is within e^-6 of steady by then).
SteadyDrag steady_drag(const std::string& method, double retraction_dx0) {
  json c = load_case_file(std::string(IBSPH_SOURCE_DIR) + "/scenarios/cylinder_array/case.json");
  set_path(c, "numerics.dx0_m", 1.25e-4);
  set_path(c, "solid.method", method);
  if (method == "ib") set_path(c, "solid.ib.marker_retraction_dx0", retraction_dx0);
  auto sim = build_simulation(read_case(c, "array"));
  const double rho0 = 1000, nu = 1e-6, g = 1e-5, L = 0.01, a = 8e-4;  // the case file's
  const double area_body = std::numbers::pi * a * a, area_cell = L * L;
  double force = 0, momentum = 0;
  int samples = 0;
  for (double t = 54.0; t <= 60.0 + 1e-9; t += 0.1) {
    sim->run_until(t);
    force += sim->bodies()[0].force.x;
    momentum += sim->monitor().momentum.x;
    ++samples;
  }
  force /= samples;
  const double U = momentum / samples / (rho0 * area_cell);
  // The direct method's fluid lies outside the body, the immersed boundary's fills it (docs/validation.md §6.4).
  const bool direct = method == "direct";
  const double held = rho0 * g * (direct ? area_cell - area_body : area_cell);
  // F_SA = G L^2 of the pressure-driven flow with the same velocities: the direct force plus the
  // linear pressure's push rho0 g A_body on the solid; the immersed boundary's force holds it already.
  const double force_sa = force + (direct ? rho0 * g * area_body : 0.0);
  return {force / held, force_sa / (rho0 * nu * U)};
}

// Sangani & Acrivos (1982), square array: their series, which gives their Table 1 to 0.1 %.
double sangani_acrivos(double phi) {
  return 4 * std::numbers::pi / (-0.5 * std::log(phi) - 0.738 + phi - 0.887 * phi * phi + 2.038 * phi * phi * phi);
}

}  // namespace

TEST_CASE("drag: a fixed cylinder in a periodic array, direct and ib (markers on the surface), against Sangani & "
          "Acrivos 1982",
          "[flows][ib][long]") {
  const double phi = std::numbers::pi * 8e-4 * 8e-4 / 1e-4;
  const double k_ref = sangani_acrivos(phi);
  const SteadyDrag direct = steady_drag("direct", 0);
  const SteadyDrag ib = steady_drag("ib", 0);
  std::printf("periodic array, a / dx0 = 6.4: k_ref %.4f; direct k %.4f (%+.2f %%), balance %.4f; "
              "ib on the surface k %.4f (%+.2f %%), balance %.4f\n",
              k_ref, direct.k, 100 * (direct.k / k_ref - 1), direct.balance, ib.k, 100 * (ib.k / k_ref - 1), ib.balance);
  // Measured (docs/validation.md §6.4): direct -1.6 % at a / dx0 = 6.4, -1.2 % at 8; ib with the
  // markers on the surface -1.0 % and -0.3 %. The bound 3 % is about twice the larger error at this
  // resolution; a retraction of 0.75 dx0 gives -8.4 % here and fails it, as it should.
  CHECK(std::abs(direct.k / k_ref - 1) < 0.03);
  CHECK(std::abs(ib.k / k_ref - 1) < 0.03);
  // The immersed boundary's forcing carries exactly what holds the fluid (measured 0.9960); the
  // direct method's surface sum of eqs. 16-17 falls short by 2.3 % at this resolution (1.9 % at
  // a / dx0 = 8), a discretisation error of the force, bounded here at 3 %.
  CHECK(std::abs(ib.balance - 1) < 0.01);
  CHECK(std::abs(direct.balance - 1) < 0.03);
}
