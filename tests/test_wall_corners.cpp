// The corner particles of a box (docs/method.md §7.7): add_box_walls marks exactly the four
// corners, and numerics.corner_viscous_term = false changes the flow from there only.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/case_builder.hpp"
#include "engine/case_reader.hpp"

using namespace ibsph;

namespace {

std::unique_ptr<Simulation> cavity(bool corner_viscous_term) {
  json c = load_case_file(std::string(IBSPH_SOURCE_DIR) + "/scenarios/lid_driven_cavity/case_re100.json");
  set_path(c, "numerics.dx0_m", 0.05);
  set_path(c, "numerics.corner_viscous_term", corner_viscous_term);
  set_path(c, "numerics.hold_fluid_volume", false);  // its correction is global: it would carry any change everywhere
  return build_simulation(read_case(c, "cavity"));
}

// The passes of the next stage up to eq. 13's.
void to_boundary_pressure(Simulation& sim) {
  sim.prepare_step();
  for (const auto pass : Simulation::pipeline_passes()) {
    sim.run_pass(pass);
    if (pass == "boundary_pressure") break;
  }
}

}  // namespace

TEST_CASE("wall corners: only the four corners of a box are marked, and dropping their viscous term acts from there",
          "[operators]") {
  // The lid-driven cavity (the lid's corners see the largest viscous term of any wall particle),
  // coarse, stepped from its start in both settings until a pressure differs anywhere at the
  // predictor's eq. 13 (after one step: at the first predictor the fluid is still at rest).
  const auto with = cavity(true), without = cavity(false);
  int steps = 0;
  for (;; ++steps) {
    REQUIRE(steps < 50);
    to_boundary_pressure(*with);
    to_boundary_pressure(*without);
    bool any = false;
    for (int32_t i = 0; i < with->store().size(); ++i)
      any = any || with->store()[with->core_fields().p][std::size_t(i)] != without->store()[with->core_fields().p][std::size_t(i)];
    if (any) break;
    with->step();
    without->step();
  }
  const auto& s = with->store();
  const auto& f = with->core_fields();
  const auto& s2 = without->store();
  const auto corner = s.find_byte("wall_corner");
  int marked = 0, differ = 0, corners_differ = 0;
  double farthest = 0;  // the largest distance from a corner of a changed pressure
  for (int32_t i = 0; i < s.size(); ++i) {
    const double x = s[f.x][std::size_t(i)], y = s[f.y][std::size_t(i)];
    const bool at_corner = (std::abs(x) < 1e-12 || std::abs(x - 1) < 1e-12) && (std::abs(y) < 1e-12 || std::abs(y - 1) < 1e-12);
    const bool is_marked = s[corner][std::size_t(i)] != 0;
    CHECK(is_marked == at_corner);
    marked += is_marked;
    REQUIRE(s2[f.id][std::size_t(i)] == s[f.id][std::size_t(i)]);  // the same particle order
    const bool same = s2[f.p][std::size_t(i)] == s[f.p][std::size_t(i)];
    if (!same) ++differ;
    if (!same) {
      const double dx = std::min(std::abs(x), std::abs(x - 1)), dy = std::min(std::abs(y), std::abs(y - 1));
      farthest = std::max(farthest, std::hypot(dx, dy));
    }
    if (!same && is_marked) ++corners_differ;
  }
  std::printf("[wall corners] 20 x 20 cavity: %d corner particles marked; after %d steps eq. 13 without the corner "
              "viscous term first changes %d pressures, %d of them at corners, the farthest %.2f supports from a corner\n",
              marked, steps, differ, corners_differ, farthest / with->support_radius());
  CHECK(marked == 4);
  CHECK(corners_differ >= 2);  // the lid's two corners, where the setting acts, changed
  // ... and nothing far from a corner did: within one step a change crosses one support per
  // dependent pair pass (eq. 13, the pressure gradient and the next stage's velocity derivatives,
  // eq. 13 and gradient: five), so 5 supports bound it (measured 3.85).
  CHECK(farthest < 5 * with->support_radius());
}
