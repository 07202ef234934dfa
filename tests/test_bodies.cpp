// Rigid bodies with the direct boundary treatment: the circle's surface ring, and a body at rest in
// fluid at rest staying at rest (its companion that fails without coupling: tests/test_coupling.cpp;
// the contact forces: tests/test_contact.cpp); and a hundred bodies giving the same bits on 1 and 2
// threads by both methods.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>
#include <memory>
#include <numbers>

#include <catch2/catch.hpp>

#include "engine/case_builder.hpp"
#include "engine/case_reader.hpp"
#include "engine/parallel.hpp"
#include "engine/shapes.hpp"
#include "engine/simulation.hpp"
#include "engine/rigid_body.hpp"

using namespace ibsph;

TEST_CASE("circle: mass properties and surface samples", "[bodies]") {
  const double r = 0.00125, dx = 1e-4;
  const Circle c(r);
  REQUIRE(c.area() == Approx(std::numbers::pi * r * r).epsilon(1e-15));
  REQUIRE(c.polar_moment_of_area() == Approx(0.5 * std::numbers::pi * r * r * r * r).epsilon(1e-15));
  REQUIRE(c.signed_distance({r, 0}) == Approx(0).margin(1e-18));
  REQUIRE(c.signed_distance({0, 0}) == Approx(-r));
  const auto s = c.surface(dx);
  REQUIRE(s.points.size() == std::size_t(std::lround(2 * std::numbers::pi * r / dx)));  // docs/method.md §7.2
  double length = 0;
  Vec2 normal_sum{};
  for (std::size_t k = 0; k < s.points.size(); ++k) {
    REQUIRE(norm(s.points[k]) == Approx(r).epsilon(1e-14));
    REQUIRE(norm(s.normals[k]) == Approx(1).epsilon(1e-14));
    REQUIRE(dot(s.normals[k], s.points[k]) == Approx(r).epsilon(1e-14));  // outward
    length += s.arc_lengths[k];
    normal_sum += s.arc_lengths[k] * s.normals[k];
  }
  REQUIRE(length == Approx(2 * std::numbers::pi * r).epsilon(1e-14));
  REQUIRE(norm(normal_sum) < 1e-15);  // closed surface: integral of n dS = 0
  REQUIRE_THROWS_WITH(Circle(-1.0), Catch::Contains("-1"));
}

TEST_CASE("a body at rest in fluid at rest, without gravity, stays at rest", "[bodies]") {
  // A closed box with a background pressure, so that the boundary pressures (eq. 13) and the
  // surface force sums (eqs. 16-17) are exercised with non-zero values: the body's pressure
  // force is -P0 sum n dS, zero up to round-off for a closed surface.
  const double dx = 2.5e-4, side = 0.01, radius = 0.00125;
  FluidParameters p;
  p.dx0 = dx;
  p.rho0 = 1000;
  p.mu = 0.01;
  p.c = 1;
  p.p0 = 100;
  p.shifting = ShiftingLaw::xu;  // eq. 30
  p.beta = 0.02;
  Simulation sim(p, SearchDomain{-dx, side + dx, -dx, side + dx, false, false});
  add_box_walls(sim, DomainSpec{{0, side}, {0, side}}, WallSpec{});  // closed, corners on bottom and top
  sim.add_body(std::make_shared<Circle>(radius), 1000, BodyState{{0.5 * side, 0.5 * side}});
  fill_fluid(sim, DomainSpec{{0, side}, {0, side}}, {}, {});  // the lattice, at rest, at P0, outside the body
  for (int k = 0; k < 500; ++k) sim.step();
  const auto& body = sim.bodies()[0];
  const double speed = norm(body.state.velocity);
  std::printf("body at rest, 500 steps: |v| = %.3e m/s, |omega| = %.3e rad/s, max fluid |V| = %.3e m/s\n", speed,
              std::abs(body.state.angular_velocity), sim.monitor().max_speed);
  REQUIRE(speed < 1e-12);  // round-off: the state is an exact rest state of the discrete equations
  REQUIRE(std::abs(body.state.angular_velocity) * radius < 1e-12);
  REQUIRE(sim.monitor().max_speed < 1e-12);
}

TEST_CASE("a body of any shape at rest in fluid at rest stays at rest, sharp corners included", "[bodies]") {
  // The same box and background pressure, with the other shapes, tilted. The pressure force on a
  // body at rest is -P0 sum n dS: zero because the samples' n dS close up exactly (a sharp
  // corner's sample carries the two half intervals, body_shape.hpp; docs/method.md §7.3), and so
  // is its torque; any error of the corner treatment in eq. 13 would set the body moving.
  const double dx = 2.5e-4, side = 0.01;
  const std::vector<std::pair<const char*, std::shared_ptr<const BodyShape>>> shapes{
      {"square", std::make_shared<Rectangle>(0.0015, 0.0015)},
      {"rounded rectangle", std::make_shared<Rectangle>(0.002, 0.001, 0.0004)},
      {"ellipse", std::make_shared<Ellipse>(0.002, 0.001)},
      {"triangle", std::make_shared<ConvexPolygon>(std::vector<Vec2>{{-0.002, -0.0012}, {0.0021, -0.001}, {0, 0.0018}})},
  };
  for (const auto& [name, shape] : shapes) {
    INFO(name);
    FluidParameters p;
    p.dx0 = dx;
    p.rho0 = 1000;
    p.mu = 0.01;
    p.p0 = 100;
    const DomainSpec box{{0, side}, {0, side}};
    Simulation sim(p, search_domain_for(box, dx));
    add_box_walls(sim, box, WallSpec{});
    sim.add_body(shape, 1000, BodyState{{0.5 * side, 0.5 * side}, 0.3});
    fill_fluid(sim, box, {}, {});
    for (int k = 0; k < 300; ++k) sim.step();
    const auto& body = sim.bodies()[0];
    std::printf("%s at rest, 300 steps: |v| = %.3e m/s, |omega| = %.3e rad/s, max fluid |V| = %.3e m/s\n", name,
                norm(body.state.velocity), std::abs(body.state.angular_velocity), sim.monitor().max_speed);
    CHECK(norm(body.state.velocity) < 1e-12);
    CHECK(std::abs(body.state.angular_velocity) * shape->bounding_radius() < 1e-12);
    CHECK(sim.monitor().max_speed < 1e-12);
  }
}

TEST_CASE("a hundred bodies: 1 and 2 threads give the same bits, both methods", "[bodies][threads]") {
  // scenarios/sedimentation_box (100 bodies of four shapes): with this many bodies the IB marker
  // search, the inside searches and the body force sums run on the threads, one body or one
  // marker share per thread, and must still give the serial order's bits.
  const int threads_before = ibsph::max_threads();
  for (const std::string method : {"direct", "ib"}) {
    INFO(method);
    std::vector<std::vector<double>> result;
    for (const int threads : {1, 2}) {
      ibsph::set_threads(threads);
      json c = load_case_file(std::string(IBSPH_SOURCE_DIR) + "/scenarios/sedimentation_box/case.json");
      set_path(c, "solid.method", method);
      auto sim = build_simulation(read_case(c, "sedimentation_box"));
      for (int s = 0; s < 20; ++s) sim->step();
      std::vector<double> state;
      for (const auto& b : sim->bodies()) {
        state.insert(state.end(), {b.state.position.x, b.state.position.y, b.state.angle, b.state.velocity.x,
                                   b.state.velocity.y, b.state.angular_velocity, b.force.x, b.force.y, b.torque});
      }
      const auto& st = sim->store();
      const auto& f = sim->core_fields();
      for (int32_t i = 0; i < st.size(); ++i) state.insert(state.end(), {st[f.x][i], st[f.vx][i], st[f.rho][i]});
      result.push_back(std::move(state));
    }
    ibsph::set_threads(threads_before);
    REQUIRE(result[0].size() == result[1].size());
    std::size_t differ = 0;
    for (std::size_t k = 0; k < result[0].size(); ++k) differ += result[0][k] != result[1][k];
    std::printf("[bodies] 100 bodies, %s, 20 steps: %zu of %zu values differ between 1 and 2 threads\n", method.c_str(),
                differ, result[0].size());
    CHECK(differ == 0);
  }
}
