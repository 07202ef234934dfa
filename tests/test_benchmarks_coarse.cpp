// Coarse versions of the paper's two benchmarks as regression tests (issue 5, item 4): the real
// scenario binaries at dx0 = 2.5e-4 m, checked against the published reference curves by the
// analysis scripts' --check. The bounds come from the runs in README "Status" (each test says
// which figures); they guard the physics of the direct boundary treatment, the
// shifting and the body coupling. The sanitizer stage of .ci/run skips these: under ASan they
// take ten times as long and test no more memory paths than the
// analysis test's short run (tag [long], left out by tests/CMakeLists.txt under IBSPH_SANITIZE).
#include "scenario_process.hpp"

using namespace ibsph::test_support;

namespace {

std::string binary(const char* path) { return quoted(std::string(path)); }

}  // namespace

TEST_CASE("regression: falling cylinder, direct, dx0 = 2.5e-4 m, v(t) within 3 % of Glowinski at t = 0.1, 0.2, 0.3 s",
          "[regression][long]") {
  // Convergence study (README "Status", falling cylinder, direct): |v - v_ref| / v_ref at
  // t = 0.1 / 0.2 / 0.3 s is 1.5 / 1.9 / 2.6 % at dx0 = 2.5e-4 m, 2.4 / 1.1 / 2.0 % at 2e-4 m and
  // 4.2 / 0.3 / 0.7 % at 1e-4 m. The bound, 3 %, is the largest coarse figure (2.6 %) with 0.4
  // points of headroom: a regression guard on the coarse answer (a change that moves it by more
  // than a sixth of its own error fails), not the accuracy of the method (5 % at 1e-4 m).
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

TEST_CASE("regression: Couette migration, direct, dx0 = 2.5e-4 m, y(t) within 0.003 H of Feng up to t = 3 s",
          "[regression][long]") {
  // README "Status", Couette migration, direct, dx0 = 2.5e-4 m: |y - y_ref| / H is 0.0013 at the
  // two reference times up to 3 s (0.77 and 2.35 s). The bound 0.003 H is about twice that: a
  // regression guard on the coarse answer; the acceptance bound at the paper's resolution is 0.03 H.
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
                               " --no-figures --check --tol 0.003 --until 3 --final-tol off",
                           dir / "check.log");
  INFO(check.out);
  CHECK(check.status == 0);
}
