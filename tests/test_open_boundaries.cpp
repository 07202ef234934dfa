// Open boundaries (docs/method.md §15): a uniform stream through a channel between an inflow and
// an outflow holds its mass and its velocity; particles entering and leaving keep ids unique,
// results independent of the thread count and a resumed run bit-exact; bad input is refused.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <vector>

#include <catch2/catch.hpp>

#include "engine/checkpoint.hpp"
#include "engine/parallel.hpp"
#include "engine/parameter_table.hpp"
#include "engine/simulation.hpp"

using namespace ibsph;

namespace {

// A channel of `cells_x` x `cells_y` spacings between walls sliding at the stream's speed U (the
// uniform stream is then an exact solution of the flow, and the walls are translation invariant),
// an inflow buffer before x = 0 and an outflow buffer after x = L.
struct Channel {
  static constexpr double dx0 = 0.01, U = 0.1;
  int cells_x = 40, cells_y = 10, layers = 6;
  [[nodiscard]] double length() const { return cells_x * dx0; }
  [[nodiscard]] double height() const { return cells_y * dx0; }

  [[nodiscard]] FluidParameters parameters() const {
    FluidParameters p;
    p.dx0 = dx0;
    p.rho0 = 1000;
    p.mu = 1.0;  // nu = 1e-3 m^2/s: Re = U H / nu = 1, the walls' start-up diffuses across in H^2 / nu = 10 s
    p.c = 10 * U;
    p.hold_fluid_volume = false;
    return p;
  }
  [[nodiscard]] OpenBoundary inflow() const {
    OpenBoundary b;
    b.kind = OpenBoundary::Kind::inflow;
    b.side = OpenBoundary::Side::x_min;
    b.position = 0;
    b.span_min = 0;
    b.span_max = height();
    b.speed = U;
    b.ramp_time = 0.5;
    b.layers = layers;
    return b;
  }
  [[nodiscard]] OpenBoundary outflow() const {
    OpenBoundary b = inflow();
    b.kind = OpenBoundary::Kind::outflow;
    b.side = OpenBoundary::Side::x_max;
    b.position = length();
    return b;
  }
  [[nodiscard]] Simulation build(const FluidParameters& p, Vec2 wall_velocity = {U, 0}) const {
    const double margin = layers * dx0;
    SearchDomain domain{-margin - dx0, length() + margin + dx0, -dx0, height() + dx0, false, false};
    Simulation sim(p, domain);
    sim.add_open_boundary(inflow());
    sim.add_open_boundary(outflow());
    const int32_t wall = sim.add_wall(Wall{wall_velocity});
    sim.add_wall_segment(wall, {-margin, 0}, {length() + margin, 0}, {0, 1});
    sim.add_wall_segment(wall, {-margin, height()}, {length() + margin, height()}, {0, -1});
    for (int i = -layers; i < cells_x + layers; ++i)
      for (int j = 0; j < cells_y; ++j) sim.add_fluid_particle({(i + 0.5) * dx0, (j + 0.5) * dx0});
    return sim;
  }
};

// Every state field of the two simulations equal bit for bit.
bool same_state(const Simulation& a, const Simulation& b) {
  if (a.store().size() != b.store().size()) return false;
  for (const auto& f : a.store().fields()) {
    if (f.role != FieldRole::state) continue;
    const auto bytes = [&](const Simulation& s) -> std::pair<const void*, std::size_t> {
      const std::size_t n = std::size_t(s.store().size());
      switch (f.type) {
        case 'f': return {s.store()[FieldId<double>{f.index}].data(), n * sizeof(double)};
        case 'i': return {s.store()[FieldId<int32_t>{f.index}].data(), n * sizeof(int32_t)};
        default: return {s.store()[FieldId<uint8_t>{f.index}].data(), n};
      }
    };
    const auto [pa, na] = bytes(a);
    const auto [pb, nb] = bytes(b);
    if (na != nb || std::memcmp(pa, pb, na) != 0) return false;
  }
  return a.time() == b.time();
}

std::vector<int32_t> sorted_ids(const Simulation& s) {
  const auto id = s.store()[s.core_fields().id];
  std::vector<int32_t> ids(id.begin(), id.begin() + s.store().size());
  std::sort(ids.begin(), ids.end());
  return ids;
}

}  // namespace

// [long]: 5 s (the stream) and 60 s (Poiseuille) of CPU in Release, out of the sanitizer build's reach.
TEST_CASE("open boundaries: a uniform stream through a channel holds its mass and its velocity", "[open][long]") {
  // Issue bounds: over 10 flow-through times the particle count within 0.5 % of its mean, the mass
  // in minus the mass out within 0.5 % of the throughput, the velocity away from the ends within
  // 1 % of the prescribed one. Measured from t = 10 s (past the ramp and the walls' start-up,
  // H^2 / nu) to t = 10 s + 10 L / U.
  const Channel ch;
  Simulation sim = ch.build(ch.parameters());
  const int32_t initial_particles = sim.store().size();
  const double t_settled = 10, flow_through = ch.length() / Channel::U;
  sim.run_until(t_settled);
  const double mass0 = sim.monitor().mass;
  const auto totals0 = sim.open_boundary_totals();
  std::vector<double> counts;
  double worst_u = 0, worst_v = 0;
  int32_t max_id = 0;
  while (sim.time() < t_settled + 10 * flow_through) {
    sim.step();
    const FluidMonitor m = sim.monitor();
    counts.push_back(double(m.particles));
    const auto& s = sim.store();
    const auto& f = sim.core_fields();
    const auto kind = s[f.kind];
    const auto x = s[f.x], vx = s[f.vx], vy = s[f.vy];
    const auto id = s[f.id];
    for (int32_t i = 0; i < s.size(); ++i) {
      max_id = std::max(max_id, id[i]);
      if (kind[i] != uint8_t(ParticleKind::fluid) || x[i] < 0.25 * ch.length() || x[i] > 0.75 * ch.length()) continue;
      worst_u = std::max(worst_u, std::abs(vx[i] / Channel::U - 1));
      worst_v = std::max(worst_v, std::abs(vy[i] / Channel::U));
    }
  }
  double mean = 0;
  for (double c : counts) mean += c;
  mean /= double(counts.size());
  double worst_count = 0;
  for (double c : counts) worst_count = std::max(worst_count, std::abs(c / mean - 1));
  const auto totals = sim.open_boundary_totals();
  const double entered = totals.entered_mass - totals0.entered_mass, left = totals.left_mass - totals0.left_mass;
  const double mass1 = sim.monitor().mass;
  INFO("mean count " << mean << ", worst " << worst_count << "; entered " << entered << " kg/m, left " << left
                     << " kg/m, fluid mass " << mass0 << " -> " << mass1 << "; worst |u/U - 1| " << worst_u
                     << ", |v/U| " << worst_v << "; steps " << counts.size());
  // The count moves by whole particles as each row crosses a line at its own step: within one
  // column (cells_y particles) of its mean here; the 0.5 % is for a channel of thousands of
  // particles (scenarios/open_channel).
  CHECK(worst_count * mean <= ch.cells_y);
  // Throughput: rho0 U H per second over the window.
  const double throughput = 1000 * Channel::U * ch.height() * 10 * flow_through;
  CHECK(std::abs(entered - left) <= 0.005 * throughput);
  CHECK(std::abs(entered / throughput - 1) <= 0.01);  // what entered is the prescribed stream
  CHECK(mass1 - mass0 == Approx(entered - left).margin(1e-9));  // the fluid's mass is the crossings'
  CHECK(worst_u <= 0.01);
  CHECK(worst_v <= 0.01);
  // Ids unique and never reused: every particle that entered got a new one.
  const auto ids = sorted_ids(sim);
  CHECK(std::adjacent_find(ids.begin(), ids.end()) == ids.end());
  // Ids issued after the start: one per entry, less the replacements still due (a column at most).
  const int64_t issued = int64_t(max_id) + 1 - initial_particles;
  CHECK(issued <= totals.entered);
  CHECK(issued >= totals.entered - ch.cells_y);
  std::printf("uniform stream: count %.1f (worst %.4f), entered %.4f kg/m, left %.4f kg/m (throughput %.4f), "
              "worst |u/U-1| %.2e, |v/U| %.2e\n",
              mean, worst_count, entered, left, throughput, worst_u, worst_v);
}

TEST_CASE("open boundaries: plane Poiseuille flow from a parabolic inflow keeps its profile and pressure", "[open][long]") {
  // u(y) = 4 U y (H - y) / H^2 between fixed walls, dp/dx = -8 mu U / H^2, p = 0 at the outflow.
  // Issue bounds: the developed profile within 1 % of the analytic one, no pressure drift (the
  // slope of the pressure at the channel's middle from t = 6 s to 10 s, 4 viscous times
  // H^2 / (pi^2 nu) after the ramp, moves it by less than 1 % of the drop along the channel).
  // 20 spacings across (ROWS=10 or 40 in the environment reruns the convergence study). The pressure
  // gradient, averaged over t = 6-10 s (the channel's sound rings at about 5 % in it): -1.9, +0.44,
  // +0.40 % from the analytic value at 10, 20, 40 rows; the 1 % bound at 20 rows is twice the
  // 20-row error and half the 10-row one. The profile at t = 10 s: 1.0, 0.32, 0.29 % of U.
  const int rows = std::getenv("ROWS") ? std::atoi(std::getenv("ROWS")) : 20;
  FluidParameters p = Channel{}.parameters();
  p.dx0 = 0.1 / rows;
  p.c = 20 * Channel::U;  // the pressure drop 8 mu U L / H^2 = 16 Pa is then 0.4 % of rho0 c^2
  const double dx0 = p.dx0, H = 0.1, L = 0.2, U = Channel::U;
  const int layers = 6;
  SearchDomain domain{-(layers + 1) * dx0, L + (layers + 1) * dx0, -dx0, H + dx0, false, false};
  Simulation sim(p, domain);
  OpenBoundary in;
  in.kind = OpenBoundary::Kind::inflow;
  in.side = OpenBoundary::Side::x_min;
  in.position = 0;
  in.span_min = 0;
  in.span_max = H;
  in.profile = OpenBoundary::Profile::parabolic;
  in.speed = U;
  in.ramp_time = 0.5;
  in.layers = layers;
  OpenBoundary out = in;
  out.kind = OpenBoundary::Kind::outflow;
  out.side = OpenBoundary::Side::x_max;
  out.position = L;
  out.pressure = 0;
  sim.add_open_boundary(in);
  sim.add_open_boundary(out);
  const int32_t wall = sim.add_wall(Wall{});
  sim.add_wall_segment(wall, {-layers * dx0, 0}, {L + layers * dx0, 0}, {0, 1});
  sim.add_wall_segment(wall, {-layers * dx0, H}, {L + layers * dx0, H}, {0, -1});
  for (int i = -layers; i < 2 * rows + layers; ++i)
    for (int j = 0; j < rows; ++j) sim.add_fluid_particle({(i + 0.5) * dx0, (j + 0.5) * dx0});
  const double mu = p.mu, dpdx = -8 * mu * U / (H * H);
  // Profile error and the pressure gradient from a least-squares line through the fluid pressures
  // in the middle half, at two times.
  struct Measure {
    double worst_u = 0, worst_v = 0, gradient = 0, p_mid = 0;
  };
  const auto measure = [&]() {
    Measure m;
    const auto& s = sim.store();
    const auto& f = sim.core_fields();
    const auto kind = s[f.kind];
    const auto x = s[f.x], y = s[f.y], vx = s[f.vx], vy = s[f.vy], pr = s[f.p];
    const auto zone = s[sim.zone_field()];
    double sx = 0, sp = 0, sxx = 0, sxp = 0, count = 0;
    for (int32_t i = 0; i < s.size(); ++i) {
      if (kind[i] != uint8_t(ParticleKind::fluid) || zone[i] == uint8_t(Simulation::Zone::inflow) ||
          zone[i] == uint8_t(Simulation::Zone::outflow) || x[i] < 0.25 * L || x[i] > 0.75 * L)
        continue;
      const double u = 4 * U * y[i] * (H - y[i]) / (H * H);
      m.worst_u = std::max(m.worst_u, std::abs(vx[i] - u) / U);
      m.worst_v = std::max(m.worst_v, std::abs(vy[i]) / U);
      sx += x[i], sp += pr[i], sxx += x[i] * x[i], sxp += x[i] * pr[i], count += 1;
    }
    m.gradient = (count * sxp - sx * sp) / (count * sxx - sx * sx);
    m.p_mid = sp / count + m.gradient * (0.5 * L - sx / count);
    return m;
  };
  // The pressure at mid-channel rings with the channel's acoustic modes (about 1 % of the drop);
  // the drift is the slope of a least-squares line through it, sampled every 0.1 s from t = 6 s to
  // 10 s, over those 4 s.
  double st = 0, sp = 0, stt = 0, stp = 0, samples = 0, p_low = 1e300, p_high = -1e300, gradient = 0;
  sim.run_until(6);
  for (int k = 0; k <= 40; ++k) {
    const double t = 6 + 0.1 * k;
    sim.run_until(t);
    const Measure m = measure();
    const double pm = m.p_mid;
    gradient += m.gradient / 41;
    st += t, sp += pm, stt += t * t, stp += t * pm, samples += 1;
    p_low = std::min(p_low, pm), p_high = std::max(p_high, pm);
  }
  const double drift = 4 * (samples * stp - st * sp) / (samples * stt - st * st);
  const Measure late = measure();
  INFO("t = 10 s: |u - u_a|/U " << late.worst_u << ", |v|/U " << late.worst_v << ", dp/dx " << late.gradient
                                << " Pa/m, averaged over t = 6-10 s " << gradient << " (analytic " << dpdx << "); p(L/2) from t = 6 to 10 s: " << p_low << " .. "
                                << p_high << " Pa, drift " << drift << " Pa (analytic level " << -dpdx * 0.5 * L
                                << " Pa)");
  std::printf("poiseuille: |u-u_a|/U %.2e, |v|/U %.2e, dp/dx %.3f Pa/m, averaged over t = 6-10 s %.3f (analytic "
              "%.3f), p(L/2) %.4f .. %.4f Pa, drift %.4f Pa over 4 s\n",
              late.worst_u, late.worst_v, late.gradient, gradient, dpdx, p_low, p_high, drift);
  CHECK(late.worst_u <= 0.01);
  CHECK(late.worst_v <= 0.01);
  CHECK(gradient == Approx(dpdx).epsilon(0.01));
  // The inflow buffer keeps its lattice rows (docs/method.md §15.3): near the walls, where the
  // inflow is slow, entered particles drift across the rows and some come back before their
  // replacement is made; replacements and returners alike are put on their own row.
  {
    const auto& s = sim.store();
    const auto y = s[sim.core_fields().y];
    const auto zone = s[sim.zone_field()];
    int inflow = 0, off_row = 0;
    for (int32_t i = 0; i < s.size(); ++i) {
      if (zone[i] != uint8_t(Simulation::Zone::inflow)) continue;
      ++inflow;
      off_row += y[i] != (std::round(y[i] / dx0 - 0.5) + 0.5) * dx0;
    }
    INFO(off_row << " of " << inflow << " inflow buffer particles off the lattice rows");
    CHECK(inflow > 0);
    CHECK(off_row == 0);
  }
  CHECK(std::abs(drift) <= 0.01 * std::abs(dpdx) * L);
}

TEST_CASE("open boundaries: 1 and 2 threads give the same bits, and a resumed run continues bit-exactly", "[open]") {
  const Channel ch;
  const int before = max_threads();
  const double t_save = 1.3, t_end = 2.6;  // past the ramp; about 70 columns entered by t_end
  set_threads(1);
  Simulation one = ch.build(ch.parameters());
  one.run_until(t_end);
  set_threads(2);
  Simulation two = ch.build(ch.parameters());
  two.run_until(t_save);
  CheckpointWriter saved;
  two.save_state(saved);
  two.run_until(t_end);
  Simulation resumed = ch.build(ch.parameters());
  CheckpointReader in(saved.bytes(), "in memory");
  resumed.load_state(in);
  resumed.run_until(t_end);
  set_threads(before);
  REQUIRE(one.open_boundary_totals().entered > 100);  // particles did enter and leave
  REQUIRE(one.open_boundary_totals().left > 100);
  CHECK(same_state(one, two));
  CHECK(same_state(two, resumed));
  CHECK(std::memcmp(&one.open_boundary_totals(), &two.open_boundary_totals(), sizeof(OpenBoundaryTotals)) == 0);
  CHECK(std::memcmp(&two.open_boundary_totals(), &resumed.open_boundary_totals(), sizeof(OpenBoundaryTotals)) == 0);
}

TEST_CASE("open boundaries: input that cannot work is refused with the key named", "[open]") {
  const Channel ch;
  const FluidParameters p = ch.parameters();
  const SearchDomain domain{-0.1, 0.5, -0.01, 0.11, false, false};
  auto refused = [&](OpenBoundary b, const std::string& key, SearchDomain d = {-0.1, 0.5, -0.01, 0.11, false, false}) {
    Simulation sim(p, d);
    try {
      sim.add_open_boundary(b);
    } catch (const ParameterError& e) {
      INFO(e.what());
      CHECK(e.path() == key);
      return;
    }
    FAIL("accepted " << key);
  };
  OpenBoundary thin = ch.inflow();
  thin.layers = 2;  // 2 dx0 < support 2.6 dx0 + half the skin
  refused(thin, "open_boundaries[0].layers");
  OpenBoundary no_ramp = ch.inflow();
  no_ramp.ramp_time = 0;
  refused(no_ramp, "open_boundaries[0].ramp_time_s");
  no_ramp.ramp_time = -1;
  refused(no_ramp, "open_boundaries[0].ramp_time_s");
  OpenBoundary empty_span = ch.inflow();
  empty_span.span_max = empty_span.span_min;
  refused(empty_span, "open_boundaries[0].span_m");
  OpenBoundary backwards = ch.inflow();
  backwards.speed = -0.1;
  refused(backwards, "open_boundaries[0].speed_m_s");
  SearchDomain periodic = domain;
  periodic.periodic_x = true;
  refused(ch.inflow(), "open_boundaries[0].side", periodic);
  {
    FluidParameters held = p;
    held.hold_fluid_volume = true;
    Simulation sim(held, domain);
    REQUIRE_THROWS_AS(sim.add_open_boundary(ch.inflow()), ParameterError);
    try {
      sim.add_open_boundary(ch.inflow());
    } catch (const ParameterError& e) {
      CHECK(e.path() == "numerics.hold_fluid_volume");
    }
  }
  {  // an outflow without an inflow: refused at the first step, nothing run
    Simulation sim(p, domain);
    sim.add_open_boundary(ch.outflow());
    for (int i = 0; i < 40; ++i)
      for (int j = 0; j < 10; ++j) sim.add_fluid_particle({(i + 0.5) * 0.01, (j + 0.5) * 0.01});
    try {
      sim.step();
      FAIL("an outflow without an inflow ran");
    } catch (const ParameterError& e) {
      INFO(e.what());
      CHECK(e.path() == "open_boundaries");
      CHECK(sim.steps() == 0);
    }
  }
}
