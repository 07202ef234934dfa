// Coarse versions of the paper's two benchmarks as regression tests (issue 5, item 4): the real
// scenario binaries at dx0 = 2.5e-4 m, checked against the published reference curves by the
// analysis scripts' --check. The bounds come from the convergence study in README "Results"
// (each test says which figures); they guard the physics of the direct boundary treatment, the
// shifting and the body coupling. The sanitizer stage of .ci/run skips these (names start with
// "regression:"): under ASan they take ten times as long and test no more memory paths than the
// analysis test's short run.
#include "scenario_process.hpp"

using namespace ibsph::test_support;

namespace {

std::string binary(const char* path) { return quoted(std::string(path)); }

}  // namespace

TEST_CASE("regression: falling cylinder, direct, dx0 = 2.5e-4 m, v(t) within 3 % of Glowinski at t = 0.1, 0.2, 0.3 s",
          "[regression]") {
  // Convergence study (README, falling cylinder, direct, commit of this test): |v - v_ref| / v_ref
  // at t = 0.1 / 0.2 / 0.3 s is 1.7 / 1.9 / 2.2 % at dx0 = 2.5e-4 m and decreases with dx0. The
  // bound, 3 %, is that largest coarse deviation plus the digitisation error of the reference (a
  // few tenths of a percent of the axis, its file says) rounded up: the coarse run passing it says
  // nothing broke; it is not the accuracy of the method (the paper-resolution bound is 5 %).
  TempDir dir;
  const fs::path out = dir / "run";
  const Result r = run(binary(IBSPH_FALLING_CYLINDER) +
                           " --dx 2.5e-4 --t-end 0.305 --snapshot-interval 0 --quiet --threads 1 --out " + quoted(out),
                       dir / "run.log");
  INFO(r.out);
  REQUIRE(r.status == 0);
  const Result check = run(script("falling_cylinder") + " " + quoted(out) +
                               " --no-figures --check --times 0.1,0.2,0.3 --v-tol 0.03 --peak-tol off",
                           dir / "check.log");
  INFO(check.out);
  CHECK(check.status == 0);
}

TEST_CASE("regression: Couette migration, direct, dx0 = 2.5e-4 m, y(t) within 0.01 H of Feng up to t = 3 s",
          "[regression]") {
  // Convergence study (README, Couette migration, direct): the largest |y - y_ref| / H over the
  // reference times up to 3 s is 0.0017 H at dx0 = 2.5e-4 m. The bound 0.01 H is that figure
  // plus the reference's digitisation error (0.005 H, half a minor tick of Feng's figure) rounded
  // up; the acceptance bound at the paper's resolution is 0.03 H.
  TempDir dir;
  const fs::path out = dir / "run";
  const Result r = run(binary(IBSPH_COUETTE_MIGRATION) +
                           " --dx 2.5e-4 --t-end 3 --output-interval 0.05 --snapshot-interval 0 --quiet --threads 1 "
                           "--out " +
                           quoted(out),
                       dir / "run.log");
  INFO(r.out);
  REQUIRE(r.status == 0);
  const Result check = run(script("couette_migration") + " " + quoted(out) +
                               " --no-figures --check --tol 0.01 --until 3 --final-tol off",
                           dir / "check.log");
  INFO(check.out);
  CHECK(check.status == 0);
}
