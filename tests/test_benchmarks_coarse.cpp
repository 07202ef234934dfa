// Coarse versions of the paper's two benchmarks as regression tests: the real
// scenario binaries at dx0 = 2.5e-4 m, checked against the published reference curves by the
// analysis scripts' --check. The bounds come from the runs in docs/validation/falling_cylinder.md §1.4, §2.3, §4 (each test says
// which figures); they guard the physics of the direct boundary treatment, the
// shifting and the body coupling. The sanitizer stage of .ci/run skips these: under ASan they
// take ten times as long and test no more memory paths than the
// analysis test's short run (tag [long], left out by tests/CMakeLists.txt under IBSPH_SANITIZE).
#include "support/shell_commands.hpp"

using namespace ibsph::test_support;

namespace {

std::string binary(const char* path) { return quoted(std::string(path)); }

// A numpy_check body: the closed box's mean density (fluid.npy of the run in `out`) within 1e-5 of
// rho0 = 1000 kg/m^3 over the whole run.
std::string mean_density_held(const fs::path& out) {
  return "out = '" + out.string() + "'\n" + R"(
f = np.load(out + '/fluid.npy')
drift = np.abs(f['mean_density'] / 1000 - 1).max()
print('max |mean rho / rho0 - 1| = %.2e over %d records to t = %.3f s' % (drift, len(f), f['t'][-1]))
expect(drift < 1e-5, 'mean density within 1e-5 of rho0')
)";
}

}  // namespace

TEST_CASE("regression: falling cylinder, direct, dx0 = 2.5e-4 m, v(t) within 3 % of Glowinski at t = 0.1, 0.2, 0.3 s",
          "[regression][long]") {
  // Convergence study (docs/validation/falling_cylinder.md §1.4, falling cylinder, direct): |v - v_ref| / v_ref at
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
  // The closed box holds its fluid's volume (docs/method.md §5.6), so the mean density stays at rho0
  // up to the spread of rho about it: measured 4.1e-7 over this run, 3.9e-7 over the paper's 0.8 s
  // at 1e-4 m (docs/validation/example_cases.md §6.1). 1e-5 is the cavity test's bound (tests/test_fluid_volume.cpp);
  // without the hold the cavity drifts by 1.5e-2 in 5 s.
  CHECK(numpy_check(dir, mean_density_held(out)));
}

TEST_CASE("regression: Couette migration, direct, dx0 = 2.5e-4 m, y(t) within 0.003 H of Feng up to t = 3 s",
          "[regression][long]") {
  // docs/validation/couette_migration.md §2.3, Couette migration, direct, dx0 = 2.5e-4 m: |y - y_ref| / H is 0.0013 at the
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

TEST_CASE("regression: falling cylinder released 6 dx0 above the bottom settles where the contact force carries its "
          "net weight",
          "[regression][long]") {
  // The end of the paper's run (t = 0.75-0.8 s at 1e-4 m) in 0.25 s of simulated time: dx0 = 2.5e-4 m,
  // released at rest with a gap of 6 dx0 (beyond the kernel support, 2.6 dx0), it lands at about
  // 0.08 s and must come to rest. At rest the fluid carries no force (no hydrostatic pressure,
  // docs/method.md §6.2), so the contact law F0 ((range - gap)/range)^2 = W with F0 = 10 W, range = 2 dx0
  // puts the gap at g* = 2 (1 - sqrt(0.1)) dx0 = 1.3675 dx0: theory. Measured over the last 0.05 s
  // (commit with the facing-surface eq. 13): gap 1.3632-1.3675 dx0, max |vy| 1.6e-4 m/s, fluid force
  // |fy| <= 0.018 W, (fy + contact)/W = 0.9985 on average. The bounds: gap within 0.01 dx0 of g*,
  // |vy| below 1e-3 m/s (2 % of the fall speed), |fy| below 0.05 W. Before eq. 13 took the facing
  // surface's particles in, this run blew up at t = 0.077 s on the wall particle under the body.
  TempDir dir;
  const fs::path out = dir / "run";
  const Result r = run(binary(IBSPH_FALLING_CYLINDER) +
                           " --dx 2.5e-4 --start-y 0.00275 --t-end 0.25 --output-interval 0.002 --snapshot-interval 0"
                           " --quiet --threads 1 --out " + quoted(out),
                       dir / "run.log");
  INFO(r.out);
  REQUIRE(r.status == 0);
  CHECK(numpy_check(dir, "out = '" + out.string() + "'\n" + R"(
b = np.load(out + '/bodies.npy')
R, dx = 0.00125, 2.5e-4
W = (1250 - 1000) * np.pi * R * R * 9.81
rest = b[b['t'] >= 0.2 - 1e-9]
gap = (rest['y'] - R) / dx
g_star = 2 * (1 - np.sqrt(0.1))
print('settled: gap %.4f-%.4f dx0 (g* %.4f), max |vy| %.2e m/s, max |fy|/W %.4f' %
      (gap.min(), gap.max(), g_star, np.abs(rest['vy']).max(), np.abs(rest['fy']).max() / W))
expect(len(rest) >= 20, 'records over the last 0.05 s')
expect(np.all(np.abs(gap - g_star) < 0.01), 'gap within 0.01 dx0 of g*')
expect(np.all(np.abs(rest['vy']) < 1e-3), 'at rest: |vy| < 1e-3 m/s')
expect(np.all(np.abs(rest['fy']) < 0.05 * W), 'no fluid force at rest: |fy| < 0.05 W')
expect(np.all((b['y'] - R) / dx > 0.5), 'kept off the wall row')
)"));
  CHECK(numpy_check(dir, mean_density_held(out)));  // the landing holds it as the fall does
}
