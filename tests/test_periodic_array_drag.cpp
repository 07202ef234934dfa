// Steady slow-flow drag on a fixed cylinder in one cell of a square array (scenarios/cylinder_array,
// docs/validation/example_cases.md §6.4) at a / dx0 = 6.4, against Sangani & Acrivos (1982), by both methods: the
// case file run by `ibsph run` and checked by its analysis script (which holds the force each
// method's body carries and Sangani & Acrivos's definition of the drag).
// This is where the immersed boundary's placement of its markers shows: in slow flow the markers on
// the body's surface (the paper's placement) give the body's own drag, and a retraction d makes the
// body act as a circle of radius a - d.
#include <cstdio>
#include <string>

#include "support/shell_commands.hpp"

using namespace ibsph::test_support;

namespace {

// The case file at dx0 = 1.25e-4 m (80 spacings per cell) to its t = 60 s; "" on success, else the
// failing step's output.
std::string run_and_check(const TempDir& dir, const std::string& name, const std::string& sets,
                          const std::string& bounds) {
  const fs::path out = dir / name;
  const Result r = run(quoted(std::string(IBSPH_RUNNER)) + " run " +
                           quoted(std::string(IBSPH_SOURCE_DIR) + "/scenarios/cylinder_array/case.json") +
                           " --set numerics.dx0_m=1.25e-4 " + sets + " --threads 1 --out " + quoted(out),
                       dir / (name + ".log"));
  if (r.status != 0) return r.out;
  const Result check = run(script("cylinder_array") + " " + quoted(out) + " --no-figures --check " + bounds,
                           dir / (name + "_check.log"));
  std::printf("%s", check.out.c_str());
  return check.status == 0 ? "" : check.out;
}

}  // namespace

TEST_CASE("drag: a fixed cylinder in a periodic array, direct and ib (markers on the surface), against Sangani & "
          "Acrivos 1982",
          "[flows][ib][long]") {
  // Measured (docs/validation/example_cases.md §6.4): k = F / (mu U) -1.6 % from Sangani & Acrivos with the direct
  // method at a / dx0 = 6.4 (-1.2 % at 8), -1.0 % with the immersed boundary's markers on the
  // surface (-0.3 % at 8). The drag bound 3 % is about twice the larger error at this resolution; a
  // retraction of 0.75 dx0 gives -8.4 % here and fails it, as it should. The balance against the
  // body force the body holds: the immersed boundary's forcing carries it to 0.4 % (bound 1 %); the
  // direct method's surface sum of eqs. 16-17 falls short by 2.3 % at this resolution (1.9 % at
  // a / dx0 = 8), a discretisation error of the force, bounded at 3 %.
  TempDir dir;
  const std::string direct = run_and_check(dir, "direct", "", "--drag-tol 0.03 --balance-tol 0.03");
  INFO(direct);
  CHECK(direct.empty());
  const std::string ib = run_and_check(dir, "ib", "--set solid.method=ib --set solid.ib.marker_retraction_dx0=0",
                                       "--drag-tol 0.03 --balance-tol 0.01");
  INFO(ib);
  CHECK(ib.empty());
}
