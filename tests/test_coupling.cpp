// The fluid-body coupling does something, and the right thing: the companions of the "a body at
// rest stays at rest" tests (tests/test_bodies.cpp, tests/test_immersed_boundary.cpp), which a
// solver without any coupling would also pass.
//
// A neutrally buoyant cylinder (R = 1 mm) set moving at U0 = 1 cm/s through water at rest, in a
// box 16 R wide periodic both ways, no gravity. The fluid takes up the body's momentum: at once
// through the pressure (in potential flow the added mass rho_f pi R^2 would halve the speed), then
// through the viscous stress, which at Re = U0 2R / nu = 20 and t = 0.1 s is the larger part (the
// early boundary layer, sqrt(nu t) = 0.3 R). The reference is the runs themselves at two
// resolutions, both methods (the `coupling-explore` case below), V / U0 at t = 0.1 s:
//     dx0 = R / 8:   direct 0.2721, ib 0.2756        dx0 = R / 16:  direct 0.2567, ib 0.2605
// (first order: limits 0.241 and 0.245, the two methods within 1.5 % of each other). Without any
// fluid force on the body V / U0 stays 1.
// In a periodic box the total momentum, the body's plus the fluid's outside it, cannot change:
// the immersed boundary's forcing is action and reaction by construction (eqs. 22-25) and keeps it
// to 4e-4 of m U0 (2.4e-3 at R / 16); the direct method's surface force (eqs. 16-17) is a
// quadrature of the boundary particles' stress, not the reaction of the fluid's rates, and misses
// by 10 % of m U0 at R / 8 and 4.9 % at R / 16 (first order in dx0).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "engine/case_builder.hpp"
#include "engine/case_checks.hpp"
#include "engine/case_reader.hpp"

using namespace ibsph;

namespace {

struct Outcome {
  double velocity_ratio = 0;     // V / U0 at the end
  double momentum_change = 0;    // |total momentum change| / initial body momentum
};

Outcome run_moving_body(const std::string& method, double dx0 = 1.25e-4) {
  const double radius = 1e-3, u0 = 0.01;
  json c = parse_case_text(R"({
    "fluid": {"density_kg_m3": 1000, "nu_m2_s": 1e-6, "sound_speed_m_s": 0.2},
    "domain": {"x_m": [0, 0.016], "y_m": [0, 0.016], "periodic_x": true, "periodic_y": true},
    "bodies": [{"shape": {"type": "circle", "radius_m": 0.001}, "density_kg_m3": 1000,
                "position_m": [0.008, 0.008], "velocity_m_s": [0.01, 0]}],
    "numerics": {"dx0_m": 1.25e-4},
    "t_end_s": 0.1
  })", "moving body");
  set_path(c, "solid.method", method);
  set_path(c, "numerics.dx0_m", dx0);
  const CaseDescription d = read_case(c, "moving_body");
  check_case(d);
  auto sim = build_simulation(d);
  const double body_mass = 1000 * std::numbers::pi * radius * radius;
  // The fluid outside the body (with the immersed boundary the fluid inside moves with the body
  // and its momentum is the body's: eqs. 18-19 count its rate of change).
  const auto total_momentum = [&] {
    const auto& s = sim->store();
    const auto& f = sim->core_fields();
    const auto& b = sim->bodies()[0];
    double fluid = 0;
    for (int32_t i = 0; i < s.size(); ++i) {
      if (s[f.kind][std::size_t(i)] != 0) continue;
      const Vec2 r{s[f.x][std::size_t(i)] - b.state.position.x, s[f.y][std::size_t(i)] - b.state.position.y};
      if (b.shape->signed_distance(r) >= 0) fluid += s[f.mass][std::size_t(i)] * s[f.vx][std::size_t(i)];
    }
    return body_mass * b.state.velocity.x + fluid;
  };
  const double p_start = total_momentum();
  sim->run_until(d.header.t_end);  // 20 acoustic times R / c, a tenth of R^2 / nu
  Outcome o;
  o.velocity_ratio = sim->bodies()[0].state.velocity.x / u0;
  o.momentum_change = std::abs(total_momentum() - p_start) / (body_mass * u0);
  std::printf("[coupling] %s, dx0 = R / %.0f: neutrally buoyant cylinder set moving at U0 in fluid at rest, after "
              "%lld steps (t = %.3f s): V / U0 = %.4f; body + outside fluid momentum changed by %.2e of m U0\n",
              method.c_str(), radius / dx0, static_cast<long long>(sim->steps()), sim->time(), o.velocity_ratio,
              o.momentum_change);
  return o;
}

}  // namespace

TEST_CASE("coupling: a cylinder set moving in fluid at rest hands its momentum to the fluid at the converged rate",
          "[coupling][long]") {
  for (const char* method : {"direct", "ib"}) {
    INFO(method);
    const Outcome o = run_moving_body(method);
    // Bound: the two methods' mean at R / 8 (0.274), within the change from R / 8 to R / 16
    // (0.015): a coupling off by more than the discretisation error at this resolution fails.
    CHECK(std::abs(o.velocity_ratio - 0.274) < 0.015);
    // Momentum: the measured figures above with a fifth to spare.
    CHECK(o.momentum_change < (std::string(method) == "ib" ? 5e-4 * 1.2 : 0.10 * 1.2));
  }
}

TEST_CASE("coupling-explore: the moving cylinder at two resolutions", "[.coupling-explore]") {
  for (const char* method : {"direct", "ib"})
    for (const double dx0 : {1.25e-4, 6.25e-5}) run_moving_body(method, dx0);
}
