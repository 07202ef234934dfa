// Holding the fluid's volume (numerics.hold_fluid_volume, docs/method.md §5.6): the lid-driven
// cavity of scenarios/lid_driven_cavity/case_re100.json, coarse (25 x 25) and short (5 s), keeps
// its mean density at rho0 with the hold, and drifts without it (measured 1.5e-2 in 5 s: the bias
// of the discrete divergence, 1.4e-3 of rho0 per second at 50 x 50).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <string>

#include "engine/case_builder.hpp"
#include "engine/case_reader.hpp"

using namespace ibsph;

namespace {

double largest_mean_density_change(bool hold) {
  json c = load_case_file(std::string(IBSPH_SOURCE_DIR) + "/scenarios/lid_driven_cavity/case_re100.json");
  set_path(c, "numerics.dx0_m", 0.04);
  set_path(c, "numerics.hold_fluid_volume", hold);
  auto sim = build_simulation(read_case(c, "cavity"));
  const double rho0 = 1.0;  // the case's fluid.density_kg_m3
  double worst = 0;
  for (double t = 0.5; t <= 5.0 + 1e-9; t += 0.5) {
    sim->run_until(t);
    worst = std::max(worst, std::abs(sim->monitor().mean_density / rho0 - 1));
  }
  return worst;
}

}  // namespace

TEST_CASE("fluid volume: the cavity's mean density stays at rho0 with the hold and drifts without it", "[flows][long]") {
  const double held = largest_mean_density_change(true);
  const double free = largest_mean_density_change(false);
  std::printf("cavity 25 x 25, 5 s: max |mean rho / rho0 - 1| = %.3e held, %.3e not held\n", held, free);
  // The hold keeps sum m / rho fixed, so the mean density moves only with the spread of rho about
  // it (measured 2.4e-6); 1e-5 is four times that, and a hundredth of the analysis scripts' 1e-3.
  CHECK(held < 1e-5);
  // Without the hold the drift must show, or the test above says nothing.
  CHECK(free > 1e-3);
}
