// Contact in runs, both solid methods: the gaps between bodies and walls checked after every step
// (Simulation::body_gaps), a run refused at the step where two shapes meet, two disks sent at
// each other stopping short of contact and separating, and an ellipse landing tilted on the floor
// coming to rest lying flat.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include "engine/case_builder.hpp"
#include "engine/case_checks.hpp"
#include "engine/case_reader.hpp"
#include "engine/checkpoint.hpp"

using namespace ibsph;

namespace {

std::unique_ptr<Simulation> build(const std::string& text, const std::string& method) {
  json c = parse_case_text(text, "contact test");
  set_path(c, "solid.method", method);
  const CaseDescription d = read_case(c, "contact_test");
  check_case(d);
  return build_simulation(d);
}

// The smallest body-body and body-wall gaps seen after any step, in dx0.
struct GapWatch {
  double body_body = std::numeric_limits<double>::infinity(), body_wall = std::numeric_limits<double>::infinity();
  void after_step(const Simulation& sim) {
    const SmallestGaps g = sim.body_gaps();
    body_body = std::min(body_body, g.body_body / sim.parameters().dx0);
    body_wall = std::min(body_wall, g.body_wall / sim.parameters().dx0);
  }
};

// A one-body case run to t_end by a method, with the gaps watched after every step and the
// body's largest speed |V| + |Omega| reach over the run.
struct LandingRun {
  std::unique_ptr<Simulation> sim;
  GapWatch watch;
  double peak_speed = 0;
  double reach = 0;
  [[nodiscard]] double speed() const {
    const auto& b = sim->bodies()[0];
    return norm(b.state.velocity) + std::abs(b.state.angular_velocity) * reach;
  }
};

LandingRun run_landing(const std::string& text, const std::string& method, double t_end, double reach) {
  LandingRun r{build(text, method), {}, 0, reach};
  while (r.sim->time() < t_end) {
    r.sim->step();
    r.watch.after_step(*r.sim);
    r.peak_speed = std::max(r.peak_speed, r.speed());
  }
  return r;
}

}  // namespace

TEST_CASE("contact runs: a run stops at the step where two bodies, or a body and a wall, meet", "[contact][long]") {
  // Prescribed motions ignore the contact force, so these bodies are driven into each other and
  // into the wall; the step that makes them meet must throw, naming them. With the direct method
  // the surface particles of the two shapes come within 1e-3 dx0 of each other a step before, and
  // their density (eq. 13) leaves the bound: that step throws, naming the bodies as the cause.
  const std::string two_disks = R"({
    "fluid": {"density_kg_m3": 1000, "nu_m2_s": 1e-6, "sound_speed_m_s": 1},
    "domain": {"x_m": [0, 0.01], "y_m": [0, 0.005]},
    "walls": [{"type": "box"}],
    "bodies": [
      {"shape": {"type": "circle", "radius_m": 0.001}, "density_kg_m3": 1500, "position_m": [0.0035, 0.0025],
       "velocity_m_s": [0.02, 0], "motion": "fixed"},
      {"shape": {"type": "ellipse", "semi_axes_m": [0.0012, 0.0008]}, "density_kg_m3": 1500,
       "position_m": [0.0065, 0.0025], "angle_rad": 0.4, "velocity_m_s": [-0.02, 0], "motion": "fixed"}],
    "numerics": {"dx0_m": 2e-4},
    "t_end_s": 0.1
  })";
  const std::string into_wall = R"({
    "fluid": {"density_kg_m3": 1000, "nu_m2_s": 1e-6, "sound_speed_m_s": 1},
    "domain": {"x_m": [0, 0.01], "y_m": [0, 0.005]},
    "walls": [{"type": "box"}],
    "bodies": [{"shape": {"type": "rectangle", "size_m": [0.0025, 0.0016]}, "density_kg_m3": 1500,
                "position_m": [0.005, 0.0025], "angle_rad": 0.3, "velocity_m_s": [0, -0.02], "motion": "fixed"}],
    "numerics": {"dx0_m": 2e-4},
    "t_end_s": 0.05
  })";
  for (const std::string method : {"direct", "ib"}) {
    INFO(method);
    {
      auto sim = build(two_disks, method);
      // They meet when the ellipse has closed the distance along x between the two shapes (by
      // bisection on the shapes' true gap), at 0.04 m/s.
      RigidBody a = sim->bodies()[0], b = sim->bodies()[1];
      const Vec2 b_start = b.state.position;
      double lo = 0, hi = 0.003;
      for (int k = 0; k < 60; ++k) {
        const double s = 0.5 * (lo + hi);
        b.state.position = b_start - Vec2{s, 0};
        (body_body_contact(a, b).gap > 0 ? lo : hi) = s;
      }
      const double t_meet = lo / 0.04;
      double last_gap = std::numeric_limits<double>::infinity();
      try {
        while (sim->time() < 0.1) {
          sim->step();
          last_gap = sim->body_gaps().body_body;
        }
        FAIL("the bodies met without an error");
      } catch (const BlowUpError& e) {
        std::printf("[contact runs] %s, disks driven together: %s\n", method.c_str(), e.what());
        CHECK_THAT(e.what(), Catch::Contains("bodies 0 and 1"));
        CHECK(last_gap > 0);  // every step before the one that threw had them apart
        if (method == "ib") {
          CHECK_THAT(e.what(), Catch::Contains("overlap"));
          CHECK(sim->time() >= t_meet);  // the step that threw is the one that crossed t_meet
        } else {
          CHECK(sim->time() >= t_meet - sim->last_dt());  // or the one before it
        }
        CHECK(sim->time() - sim->last_dt() < t_meet);
      }
    }
    {
      auto sim = build(into_wall, method);
      try {
        sim->run_until(0.15);  // the lowest corner 1.37 mm above the floor, at 0.02 m/s
        FAIL("the body crossed the wall without an error");
      } catch (const BlowUpError& e) {
        std::printf("[contact runs] %s, rectangle driven into the floor: %s\n", method.c_str(), e.what());
        CHECK_THAT(e.what(), Catch::Contains("body 0") && Catch::Contains("wall plane 0"));
      }
    }
  }
}

TEST_CASE("contact runs: two disks sent head-on stop short of contact and separate", "[contact][long]") {
  // Two free disks (radius 1 mm = 5 dx0, rho_p = 2 rho_f, no gravity) at 0.02 m/s each towards
  // the other, in water (Re = 40 on the diameter), 2 mm of fluid between them. The contact force
  // (force_N_m = 0.05 N/m over 2 dx0 = 0.5 mm stores 0.05 x 0.5e-3 / 3 = 8e-6 J/m, six times the
  // pair's kinetic energy 1.3e-6 J/m) turns them back before they touch.
  const std::string text = R"({
    "fluid": {"density_kg_m3": 1000, "nu_m2_s": 1e-6, "sound_speed_m_s": 1},
    "domain": {"x_m": [0, 0.012], "y_m": [0, 0.006]},
    "walls": [{"type": "box"}],
    "bodies": [
      {"shape": {"type": "circle", "radius_m": 0.001}, "density_kg_m3": 2000, "position_m": [0.004, 0.003],
       "velocity_m_s": [0.02, 0]},
      {"shape": {"type": "circle", "radius_m": 0.001}, "density_kg_m3": 2000, "position_m": [0.008, 0.003],
       "velocity_m_s": [-0.02, 0]}],
    "contact": {"force_N_m": 0.05},
    "numerics": {"dx0_m": 2e-4},
    "t_end_s": 0.2
  })";
  for (const std::string method : {"direct", "ib"}) {
    INFO(method);
    auto sim = build(text, method);
    GapWatch watch;
    double closest = std::numeric_limits<double>::infinity(), closest_time = 0, max_apart_speed = 0;
    const double dx0 = sim->parameters().dx0;
    while (sim->time() < 0.2) {
      sim->step();
      watch.after_step(*sim);
      const auto& b = sim->bodies();
      const double gap = b[1].state.position.x - b[0].state.position.x - 0.002;
      if (gap < closest) closest = gap, closest_time = sim->time();
      max_apart_speed = std::max(max_apart_speed, b[1].state.velocity.x - b[0].state.velocity.x);
    }
    const auto& b = sim->bodies();
    const double final_gap = b[1].state.position.x - b[0].state.position.x - 0.002;
    std::printf("[contact runs] %s, disks head-on: closest %.3f dx0 at t = %.4f s, smallest gap over the run "
                "%.3f dx0 (walls %.2f dx0), fastest separation %.2e m/s, gap at t = %.2f s %.3f dx0; lateral "
                "drift %.1e m\n",
                method.c_str(), closest / dx0, closest_time, watch.body_body, watch.body_wall,
                max_apart_speed, sim->time(), final_gap / dx0,
                std::max(std::abs(b[0].state.position.y - 0.003), std::abs(b[1].state.position.y - 0.003)));
    CHECK(watch.body_body > 0);  // never touched (and the engine would have thrown)
    CHECK(watch.body_wall > 0);
    CHECK(closest > 0);
    CHECK(max_apart_speed > 0);                 // turned back: moving apart at some time
    CHECK(final_gap > closest + 0.25 * dx0);    // and apart at the end by more than a quarter spacing
    CHECK(closest_time < sim->time() - 0.01);   // the closest approach was not the last moment
  }
}

TEST_CASE("contact runs: an ellipse landing tilted on the floor comes to rest lying flat", "[contact][long]") {
  // An ellipse of aspect 2 (semi-axes 2 and 1 mm, 4 dx0 on the minor one), rho_p = 2 rho_f,
  // released at rest tilted by 40 degrees with its lowest point 1.2 mm above the floor, in a
  // fluid ten times as viscous as water. Lying flat (the major axis along the floor) is its only
  // stable rest state: on its tip the weight's torque about the contact point turns it over.
  const std::string text = R"({
    "fluid": {"density_kg_m3": 1000, "nu_m2_s": 1e-5, "sound_speed_m_s": 1},
    "domain": {"x_m": [0, 0.012], "y_m": [0, 0.008]},
    "walls": [{"type": "box"}],
    "gravity_m_s2": [0, -9.81],
    "bodies": [{"shape": {"type": "ellipse", "semi_axes_m": [0.002, 0.001]}, "density_kg_m3": 2000,
                "position_m": [0.006, 0.0027], "angle_rad": 0.6981317}],
    "numerics": {"dx0_m": 2.5e-4},
    "t_end_s": 1.0
  })";
  for (const std::string method : {"direct", "ib"}) {
    INFO(method);
    const LandingRun run = run_landing(text, method, 1.0, 0.002);
    const auto& sim = run.sim;
    const auto& watch = run.watch;
    const double peak_speed = run.peak_speed;
    const auto speed = [&] { return run.speed(); };
    const auto& b = sim->bodies()[0];
    // The angle of the major axis from the floor, folded into [0, 90] degrees.
    const double turned = std::remainder(b.state.angle, std::numbers::pi);
    const double tilt_deg = std::abs(turned) * 180 / std::numbers::pi;
    std::printf("[contact runs] %s, ellipse on the floor at t = %.2f s: tilt %.2e degrees, centre %.3f mm above "
                "the floor (lying flat: 1.000 mm + gap), gap to the floor %.3f dx0 (smallest over the run "
                "%.3f dx0), speed %.2e of its peak %.3e m/s\n",
                method.c_str(), sim->time(), tilt_deg, b.state.position.y * 1e3, sim->body_gaps().body_wall /
                sim->parameters().dx0, watch.body_wall, speed() / peak_speed, peak_speed);
    CHECK(watch.body_wall > 0);
    CHECK(tilt_deg < 2);                   // lying flat: the bound of the settling-ellipse benchmark
    CHECK(speed() < 0.01 * peak_speed);    // at rest
  }
}

TEST_CASE("contact runs: a fluid particle inside a body of particles is named in the blow-up report", "[contact]") {
  // The direct method's body is a layer of particles; a fluid particle that gets through it (the
  // coarse falling cylinder at c = 2 m/s, landing: docs/validation/known_problems.md section 8) has no fluid
  // around it and is the first to leave the density bound. Put one there by hand, with a density
  // outside the bound, and the report must say where it is. With IB the fluid fills the body, so
  // nothing is said there.
  const std::string one_body = R"({
    "fluid": {"density_kg_m3": 1000, "nu_m2_s": 1e-6, "sound_speed_m_s": 1},
    "domain": {"x_m": [0, 0.01], "y_m": [0, 0.01]},
    "walls": [{"type": "box"}],
    "bodies": [{"shape": {"type": "circle", "radius_m": 0.002}, "density_kg_m3": 1000, "position_m": [0.005, 0.005],
                "motion": "fixed"}],
    "numerics": {"dx0_m": 2.5e-4},
    "t_end_s": 0.01
  })";
  for (const std::string method : {"direct", "ib"}) {
    INFO(method);
    auto sim = build(one_body, method);
    auto& store = sim->store();
    const auto& core = sim->core_fields();
    const auto x = store[core.x], y = store[core.y], rho = store[core.rho];
    const auto kind = store[core.kind];
    // The fluid particle nearest to (0.005, 0.0075), moved to 0.5 mm inside the circle's top.
    int32_t pick = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int32_t i = 0; i < store.size(); ++i) {
      const double d = std::hypot(x[i] - 0.005, y[i] - 0.0075);
      if (kind[i] == static_cast<uint8_t>(ParticleKind::fluid) && d < best) best = d, pick = i;
    }
    REQUIRE(pick >= 0);
    // 1 mm and a fraction of a spacing down: inside the circle, between the lattice sites (with
    // IB the body is full of fluid particles, and one on top of another is refused, below).
    const double dx0 = sim->parameters().dx0;
    x[pick] += 0.41 * dx0;
    y[pick] -= 0.001 + 0.37 * dx0;
    rho[pick] = 300;
    try {
      sim->step();
      FAIL("no blow-up reported");
    } catch (const BlowUpError& e) {
      std::printf("[contact runs] %s, fluid particle put inside the body: %s\n", method.c_str(), e.what());
      if (method == "direct") {
        CHECK_THAT(e.what(), Catch::Contains("it is inside body 0, "));
        CHECK_THAT(e.what(), Catch::Contains(" dx0) below the surface"));
        CHECK_THAT(e.what(), Catch::Contains("fluid got through the body's particle layer"));
      } else {
        CHECK_THAT(e.what(), !Catch::Contains("inside body"));
      }
    }
  }
}

TEST_CASE("contact runs: a blow-up with two bodies closer than dx0 names them and the contact force", "[contact]") {
  // Two shapes closer than a spacing leave no room for the fluid between them (the DKT disks by
  // the direct method at d / dx0 = 30 with a 2 dx0 range: docs/validation/dkt_uhlmann2005.md 7.4). Two IB disks
  // driven at each other without a contact force come within dx0; a density out of bounds then
  // must name the pair, their gap and the contact settings that let them come so close.
  const std::string two_disks = R"({
    "fluid": {"density_kg_m3": 1000, "nu_m2_s": 1e-6, "sound_speed_m_s": 1},
    "domain": {"x_m": [0, 0.01], "y_m": [0, 0.01]},
    "walls": [{"type": "box"}],
    "bodies": [
      {"shape": {"type": "circle", "radius_m": 0.002}, "density_kg_m3": 1500, "position_m": [0.0028125, 0.005],
       "velocity_m_s": [0.05, 0]},
      {"shape": {"type": "circle", "radius_m": 0.002}, "density_kg_m3": 1500, "position_m": [0.0071875, 0.005],
       "velocity_m_s": [-0.05, 0]}],
    "gravity_m_s2": [0, 0],
    "contact": {"range_dx0": 0},
    "numerics": {"dx0_m": 2.5e-4},
    "t_end_s": 0.1
  })";
  auto sim = build(two_disks, "ib");
  const double dx0 = sim->parameters().dx0;
  REQUIRE(sim->body_gaps().body_body > 1.4 * dx0);  // 1.5 dx0 at the start
  for (int k = 0; k < 200 && sim->body_gaps().body_body >= 0.9 * dx0; ++k) sim->step();
  const double gap = sim->body_gaps().body_body;
  REQUIRE(gap < 0.9 * dx0);
  REQUIRE(gap > 0.5 * dx0);
  auto& store = sim->store();
  const auto& core = sim->core_fields();
  const auto rho = store[core.rho];
  const auto kind = store[core.kind];
  int32_t pick = 0;
  while (kind[pick] != static_cast<uint8_t>(ParticleKind::fluid)) ++pick;
  rho[pick] = 300;
  try {
    sim->step();
    FAIL("no blow-up reported");
  } catch (const BlowUpError& e) {
    std::printf("[contact runs] two disks %.2f dx0 apart: %s\n", gap / dx0, e.what());
    CHECK_THAT(e.what(), Catch::Contains("; bodies 0 and 1 are "));
    CHECK_THAT(e.what(), Catch::Contains(" dx0) apart (the contact force, contact.range_dx0 = 0 and "
                                         "contact.force_net_weights = 10, let them come this close"));
  }
}

TEST_CASE("contact runs: particles on top of each other are refused before the first step", "[contact]") {
  // A step from eq. 29 with two particles 1e-5 dx0 apart would be so small that the run could not
  // progress: refused as bad input at step 0 (later it is a blow-up), naming both particles.
  const std::string box = R"({
    "fluid": {"density_kg_m3": 1000, "nu_m2_s": 1e-6, "sound_speed_m_s": 1},
    "domain": {"x_m": [0, 0.005], "y_m": [0, 0.005]},
    "walls": [{"type": "box"}],
    "numerics": {"dx0_m": 2.5e-4},
    "t_end_s": 0.01
  })";
  auto sim = build(box, "direct");
  auto& store = sim->store();
  const auto& core = sim->core_fields();
  const auto x = store[core.x], y = store[core.y];
  const auto kind = store[core.kind];
  int32_t a = -1, b = -1;
  for (int32_t i = 0; i < store.size() && b < 0; ++i) {
    if (kind[i] != static_cast<uint8_t>(ParticleKind::fluid)) continue;
    (a < 0 ? a : b) = i;
  }
  REQUIRE(b >= 0);
  x[b] = x[a] + 1e-5 * sim->parameters().dx0;
  y[b] = y[a];
  try {
    sim->step();
    FAIL("two coincident particles were not refused");
  } catch (const std::invalid_argument& e) {
    std::printf("[contact runs] coincident particles: %s\n", e.what());
    CHECK_THAT(e.what(), Catch::Contains("particles coincide"));
  }
}

TEST_CASE("contact runs: friction holds an ellipse on the floor under tilted gravity, and without friction it slides",
          "[contact][long]") {
  // An ellipse of aspect 2 (semi-axes 2 and 1 mm) lying flat on the floor at the gap where the
  // repulsion carries its weight, gravity tilted by alpha = atan(0.2) (the fluid feels none: the
  // tangential load is the body's net weight W sin(alpha), docs/method.md §6.2). With friction
  // 0.5 (twice tan(alpha), so that the undamped spring's overshoot stays under the Coulomb cap,
  // tests/test_contact.cpp) the contact holds it: it rocks onto a tilted rest and stops, at the
  // tilt theta where the contact force, the reaction to the weight, points through the centroid:
  // the support point's offset along the floor over its height, (a^2 - b^2) sin cos / (a^2 sin^2 +
  // b^2 cos^2) of theta, equals tan(alpha), so tan(theta) = 0.0679, theta = 3.884 degrees (the
  // fluid's force at rest is small: 2 % allowed); without friction only the fluid resists it and
  // it slides along the floor. With friction, a
  // checkpoint taken mid-run continues with the bytes of the uninterrupted run (the springs are
  // part of the state).
  const double alpha = std::atan(0.2), dx0 = 2.5e-4, range = 2 * dx0;
  const double gap = range * (1 - std::sqrt(std::cos(alpha) / 10));  // F0 depth^2 = W cos(alpha)
  char gravity[96], y0[32];
  std::snprintf(gravity, sizeof gravity, "[%.17g, %.17g]", 9.81 * std::sin(alpha), -9.81 * std::cos(alpha));
  std::snprintf(y0, sizeof y0, "%.17g", 0.001 + gap);
  const std::string text = std::string(R"({
    "fluid": {"density_kg_m3": 1000, "nu_m2_s": 1e-5, "sound_speed_m_s": 1},
    "domain": {"x_m": [0, 0.012], "y_m": [0, 0.006]},
    "walls": [{"type": "box"}],
    "gravity_m_s2": )") + gravity + R"(,
    "bodies": [{"shape": {"type": "ellipse", "semi_axes_m": [0.002, 0.001]}, "density_kg_m3": 2000,
                "position_m": [0.005, )" + y0 + R"(], "angle_rad": 0}],
    "numerics": {"dx0_m": 2.5e-4},
    "t_end_s": 0.3
  })";
  for (const std::string method : {"direct", "ib"}) {
    INFO(method);
    double moved[2], speed[2], tilt = 0;
    for (const double friction : {0.5, 0.0}) {
      json c = parse_case_text(text, "friction test");
      set_path(c, "solid.method", method);
      set_path(c, "contact.friction", friction);
      const CaseDescription d = read_case(c, "friction_test");
      check_case(d);
      auto sim = build_simulation(d);
      GapWatch watch;
      std::string mid;
      int64_t mid_step = 0;
      while (sim->time() < 0.3) {
        sim->step();
        watch.after_step(*sim);
        if (friction > 0 && mid.empty() && sim->time() >= 0.1) {
          CheckpointWriter w;
          sim->save_state(w);
          mid = w.bytes();
          mid_step = sim->steps();
        }
      }
      const auto& b = sim->bodies()[0];
      const int k = friction > 0 ? 0 : 1;
      moved[k] = (b.state.position.x - 0.005) / dx0;
      speed[k] = norm(b.state.velocity) + std::abs(b.state.angular_velocity) * 0.002;
      if (friction > 0) tilt = b.state.angle;
      std::printf("[contact runs] %s, ellipse under tilted gravity, friction %.1f: moved %.3f dx0 along the floor "
                  "by t = %.2f s, tilt %.2f degrees, speed %.3e m/s, smallest gap to the floor %.3f dx0\n",
                  method.c_str(), friction, moved[k], sim->time(), b.state.angle * 180 / std::numbers::pi, speed[k],
                  watch.body_wall);
      CHECK(watch.body_wall > 0);
      if (friction > 0) {
        // The same run continued from its checkpoint at t = 0.1 s: the same bytes at the end.
        auto again = build_simulation(d);
        CheckpointReader in(mid, "in memory");
        again->load_state(in);
        REQUIRE(in.at_end());
        while (again->steps() < sim->steps()) again->step();
        CheckpointWriter end_a, end_b;
        sim->save_state(end_a);
        again->save_state(end_b);
        CHECK(again->steps() > mid_step);
        CHECK(end_a.bytes() == end_b.bytes());
      }
    }
    // The rest tilt: 0.8 t^2 - 3 t + 0.2 = 0 for t = tan(theta) (a = 2 b); clockwise, as the load
    // pushes the body along +x.
    const double rest_tilt = -std::atan((3 - std::sqrt(9 - 0.64)) / 1.6);
    CHECK(tilt == Approx(rest_tilt).epsilon(0.02));
    CHECK(std::abs(moved[0]) < 1);  // rolled onto its tilt, not slid
    CHECK(moved[1] > 10);
    // At rest: slower than 1 % of the frictionless body's mean sliding speed.
    CHECK(speed[0] < 0.01 * moved[1] * dx0 / 0.3);
  }
}

TEST_CASE("contact runs: a rectangle landing flat on the floor rests on both corners, without rocking",
          "[contact][long]") {
  // A 4 x 2 mm rectangle (rho_p = 2 rho_f) released tilted by 2 degrees, its low corner 0.83 mm
  // (3.3 dx0) above the floor, with the
  // contact range at 3 dx0: a flat face resting within 2 dx0 of a wall leaves a film of one
  // particle layer under it, which the direct method does not survive. Against a wall a
  // shape with corners touches at each corner within range (docs/method.md §8.4), so it comes to
  // rest on both bottom corners, each carrying half its net weight: ((range - s) / range)^2 =
  // 1/20, s = 3 (1 - sqrt(0.05)) dx0 = 2.329 dx0 (one support point would carry it all at
  // 2.051 dx0, jumping from corner to corner as the body rocks). At rest: its speed, rotation
  // included, below 1 % of its peak, and its angle within 0.01 degrees of flat.
  const std::string text = R"({
    "fluid": {"density_kg_m3": 1000, "nu_m2_s": 1e-5, "sound_speed_m_s": 1},
    "domain": {"x_m": [0, 0.012], "y_m": [0, 0.008]},
    "walls": [{"type": "box"}],
    "gravity_m_s2": [0, -9.81],
    "bodies": [{"shape": {"type": "rectangle", "size_m": [0.004, 0.002]}, "density_kg_m3": 2000,
                "position_m": [0.006, 0.0019], "angle_rad": 0.035}],
    "contact": {"range_dx0": 3},
    "numerics": {"dx0_m": 2.5e-4},
    "t_end_s": 0.8
  })";
  for (const std::string method : {"direct", "ib"}) {
    INFO(method);
    const LandingRun run = run_landing(text, method, 0.8, std::hypot(0.002, 0.001));
    const auto& sim = run.sim;
    const auto& watch = run.watch;
    const double peak_speed = run.peak_speed;
    const auto speed = [&] { return run.speed(); };
    const auto& b = sim->bodies()[0];
    const double gap = sim->body_gaps().body_wall / sim->parameters().dx0;
    const double tilt_deg = std::abs(std::remainder(b.state.angle, std::numbers::pi)) * 180 / std::numbers::pi;
    std::printf("[contact runs] %s, rectangle on the floor at t = %.2f s: gap %.4f dx0 (two corners: 2.3292), tilt "
                "%.2e degrees, speed %.2e of its peak %.3e m/s\n",
                method.c_str(), sim->time(), gap, tilt_deg, speed() / peak_speed, peak_speed);
    CHECK(watch.body_wall > 0);
    CHECK(gap == Approx(3 * (1 - std::sqrt(0.05))).epsilon(0.005));
    CHECK(tilt_deg < 0.01);
    CHECK(speed() < 0.01 * peak_speed);
  }
}
