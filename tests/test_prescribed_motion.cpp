// Prescribed body motion (engine/rigid_body.hpp, docs/method.md §8.5): the closed-form
// displacement and acceleration against a numerical integral and derivative of the velocity, and
// a body that follows its motion exactly in a run while moving the fluid around it.
#include <cmath>
#include <memory>
#include <numbers>

#include <catch2/catch.hpp>

#include "engine/case_builder.hpp"
#include "engine/rigid_body.hpp"
#include "engine/shapes.hpp"
#include "engine/simulation.hpp"

using namespace ibsph;

namespace {

PrescribedMotion sinusoidal_motion() {
  PrescribedMotion m;
  m.kind = PrescribedMotion::Kind::sinusoidal;
  m.velocity_mean = {0.01, -0.002};
  m.velocity_amplitude = {0.03, 0.02};
  m.angular_mean = 0.5;
  m.angular_amplitude = 2.0;
  m.frequency = 3.0;
  m.phase = 0.7;
  return m;
}

PrescribedMotion table_motion() {
  // Rows from t = 0.1 (the first row's values held before it) to 0.9 (held after).
  PrescribedMotion m;
  m.kind = PrescribedMotion::Kind::table;
  m.table_t = {0.1, 0.25, 0.5, 0.9};
  m.table_velocity = {{0.01, 0}, {0.02, -0.01}, {-0.01, 0.005}, {0, 0.02}};
  m.table_angular_velocity = {1.0, -2.0, 0.5, 3.0};
  return m;
}

// The integral of f from 0 to t by the composite Simpson rule on n intervals.
template <class F>
auto simpson(F f, double t, int n) {
  const double h = t / n;
  auto sum = f(0.0) + f(t);
  for (int k = 1; k < n; ++k) sum += (k % 2 ? 4.0 : 2.0) * f(k * h);
  return (h / 3) * sum;
}

}  // namespace

TEST_CASE("prescribed motion: displacement and rotation are the integrals of the velocities", "[bodies][motion]") {
  // Sinusoidal: Simpson with 2e4 intervals on a smooth integrand, error ~ h^4 |f''''| t, far below
  // the 1e-12 bound. Table: piecewise linear, so the trapezoid rule on a grid through the rows is
  // exact; Simpson on 2e5 intervals crossing the kinks errs by ~h^2 |jump in slope| = 1e-11 m.
  for (const auto& [name, m, tol] : {std::tuple{"sinusoidal", sinusoidal_motion(), 1e-12},
                                     std::tuple{"table", table_motion(), 1e-10}}) {
    INFO(name);
    for (double t : {0.0, 0.05, 0.1, 0.3, 0.77, 1.4}) {
      INFO("t = " << t);
      const Vec2 d = m.displacement(t);
      const Vec2 d_ref = t > 0 ? simpson([&](double s) { return m.velocity(s); }, t, 200000) : Vec2{};
      CHECK(std::abs(d.x - d_ref.x) < tol);
      CHECK(std::abs(d.y - d_ref.y) < tol);
      const double r_ref = t > 0 ? simpson([&](double s) { return m.angular_velocity(s); }, t, 200000) : 0.0;
      CHECK(std::abs(m.rotation(t) - r_ref) < 10 * tol);
    }
  }
}

TEST_CASE("prescribed motion: accelerations are the derivatives of the velocities", "[bodies][motion]") {
  // Central differences with h = 1e-6 s, away from the table's rows: error h^2 |V'''| / 6 for the
  // sinusoid (about 1e-10), round-off |V| eps / h (about 1e-11) for the linear pieces.
  const double h = 1e-6;
  for (const auto& [name, m] : {std::pair{"sinusoidal", sinusoidal_motion()}, std::pair{"table", table_motion()}}) {
    INFO(name);
    for (double t : {0.05, 0.2, 0.33, 0.6, 1.2}) {
      INFO("t = " << t);
      const Vec2 a = m.acceleration(t);
      const Vec2 a_ref = (0.5 / h) * (m.velocity(t + h) - m.velocity(t - h));
      CHECK(std::abs(a.x - a_ref.x) < 1e-8);
      CHECK(std::abs(a.y - a_ref.y) < 1e-8);
      const double b_ref = (m.angular_velocity(t + h) - m.angular_velocity(t - h)) / (2 * h);
      CHECK(std::abs(m.angular_acceleration(t) - b_ref) < 1e-7);
    }
  }
}

TEST_CASE("a body with a prescribed motion follows it in a run and stirs the fluid", "[bodies][motion]") {
  // An ellipse oscillating in a closed box of fluid at rest: after every step its position,
  // angle and velocities are those of the motion at the step's time (to round-off of the sum
  // position + displacement), whatever the fluid does; the fluid is set moving, and the body
  // feels a force.
  const double dx = 2.5e-4, side = 0.012;
  FluidParameters p;
  p.dx0 = dx;
  p.rho0 = 1000;
  p.mu = 0.01;
  p.c = 0.5;
  const DomainSpec box{{0, side}, {0, side}};
  Simulation sim(p, search_domain_for(box, dx));
  add_box_walls(sim, box, WallSpec{});
  PrescribedMotion m;
  m.kind = PrescribedMotion::Kind::sinusoidal;
  m.velocity_amplitude = {0.01, 0.005};
  m.angular_amplitude = 3.0;
  m.frequency = 20.0;
  const BodyState start{{0.5 * side, 0.5 * side}, 0.2};
  sim.add_body(std::make_shared<Ellipse>(0.002, 0.001), 1500, start, m);
  fill_fluid(sim, box, {}, {});
  double largest_force = 0;
  for (int k = 0; k < 200; ++k) {
    sim.step();
    const double t = sim.time();
    const auto& b = sim.bodies()[0];
    const Vec2 x = start.position + m.displacement(t);
    const Vec2 v = m.velocity(t);
    REQUIRE(std::abs(b.state.position.x - x.x) < 1e-15);
    REQUIRE(std::abs(b.state.position.y - x.y) < 1e-15);
    REQUIRE(std::abs(b.state.angle - (start.angle + m.rotation(t))) < 1e-14);
    REQUIRE(std::abs(b.state.velocity.x - v.x) < 1e-15);
    REQUIRE(std::abs(b.state.velocity.y - v.y) < 1e-15);
    REQUIRE(std::abs(b.state.angular_velocity - m.angular_velocity(t)) < 1e-13);
    largest_force = std::max(largest_force, norm(b.force));
  }
  // The body has moved (a quarter period and more) and the fluid with it: its speed is of the
  // order of the body's (0.011 m/s at most).
  CHECK(norm(sim.bodies()[0].state.position - start.position) > 1e-5);
  CHECK(sim.monitor().max_speed > 1e-3);
  CHECK(largest_force > 0);
}
