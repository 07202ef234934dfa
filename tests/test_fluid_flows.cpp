// Physics regression tests of the fluid solver with walls (docs/method.md §6, §7,
// §10, §11, §13), all tagged [flows]:
//   * plane Poiseuille start-up (body force between fixed walls) against the transient series
//     solution of Morris, Fox & Zhu (1997), at N = 25 and N = 50 spacings across the gap;
//   * Couette start-up (top wall set moving at t = 0) against its series solution, N = 25 and 50;
//   * Taylor-Green vortex, Re = 100, 50 x 50, shifting on: decay rate of the kinetic energy;
//   * fluid at rest in a closed box with a background pressure stays at rest.
// Every run also checks that the total fluid mass (FluidMonitor::mass) is conserved to round-off.
// Finer resolutions (N = 100, Taylor-Green 100 x 100) are behind the hidden tag [.flows-fine]:
// they only feed the convergence note and are not part of the regular suite.
//
// Particles may be re-sorted at any step (whenever the neighbour lists are rebuilt), so nothing
// here keeps an index across steps: the channel errors are evaluated per particle from its own
// position, the other checks are totals or maxima.
//
// Also here: the neighbour lists with a skin (FluidParameters::neighbour_skin_dx0), checked
// against brute force at every step of a Taylor-Green run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <utility>
#include <memory>
#include <numbers>
#include <random>
#include <span>
#include <string_view>
#include <vector>

#include <catch2/catch.hpp>

#include "engine/simulation.hpp"
#include "engine/neighbour_search.hpp"
#include "engine/particle_store.hpp"
#include "support/stopwatch.hpp"

namespace {

using namespace ibsph;
constexpr double pi = std::numbers::pi;

// Mass is a per-particle constant and no particle is created or destroyed, so the total can only
// change by summation order (the sort permutes the particles every step): relative 1e-14 is
// round-off for the few thousand equal masses summed here.
constexpr double mass_tolerance = 1e-14;

bool is_fluid(const Simulation& sim, int32_t i) {
  return sim.store()[sim.core_fields().kind][std::size_t(i)] == static_cast<uint8_t>(ParticleKind::fluid);
}

double relative_mass_change(const Simulation& sim, double m0) { return std::abs(sim.monitor().mass - m0) / m0; }

// ---- series solutions ---------------------------------------------------------------------------
// Both are Fourier sine series in y with factors exp(-n^2 a), a = pi^2 nu t / L^2 > 0. The terms'
// amplitudes decrease monotonically and, for t > 0, faster than geometrically once n^2 a > 1, so
// the sum stops when an amplitude falls below 1e-17 of the velocity scale: the tail is then below
// double round-off. The cap on n only matters for t -> 0.

// Plane Poiseuille flow from rest under a body force F between fixed walls at y = 0 and y = L
// (Morris, Fox & Zhu 1997, eq. 22):
//   u(y,t) = F/(2 nu) y (L - y) - sum_{n odd} 4 F L^2 / (nu pi^3 n^3) sin(n pi y / L) exp(-n^2 a).
double poiseuille_velocity(double y, double t, double gap, double nu, double force) {
  const double a = pi * pi * nu * t / (gap * gap);
  const double eta = y / gap;
  double sum = 0;
  for (double n = 1; n < 1e6; n += 2) {
    const double amplitude = 4.0 / (pi * pi * pi * n * n * n) * std::exp(-n * n * a);
    sum += amplitude * std::sin(n * pi * eta);
    if (amplitude < 1e-17) break;
  }
  return force * gap * gap / nu * (0.5 * eta * (1.0 - eta) - sum);
}

// Couette flow from rest: bottom wall fixed, top wall moving at U0 from t = 0 (Morris et al. 1997,
// eq. 23):
//   u(y,t) = U0 y / L + sum_{n >= 1} 2 U0 / (n pi) (-1)^n sin(n pi y / L) exp(-n^2 a).
double couette_velocity(double y, double t, double gap, double nu, double wall_speed) {
  const double a = pi * pi * nu * t / (gap * gap);
  const double eta = y / gap;
  double sum = 0;
  for (double n = 1; n < 1e6; n += 1) {
    const double amplitude = 2.0 / (n * pi) * std::exp(-n * n * a);
    const double sign = std::fmod(n, 2.0) == 0 ? 1.0 : -1.0;
    sum += sign * amplitude * std::sin(n * pi * eta);
    if (amplitude < 1e-17) break;
  }
  return wall_speed * (eta + sum);
}

// ---- channel cases (Poiseuille and Couette) -----------------------------------------------------

// A channel periodic in x between two walls at y = 0 and y = L (one layer of wall particles each,
// docs/method.md §7.2, §13.1), fluid on the lattice rows y = k dx0, k = 1..N-1, x = (i + 1/2) dx0.
struct ChannelCase {
  int n_across = 25;      // N: lattice spacings across the gap, dx0 = L / N
  int n_along = 12;       // periodic length in dx0; must be >= 2 h / dx0 = 5.2 (minimum image)
  double gap = 1e-3;      // L [m]
  double rho0 = 1000;     // [kg/m^3]
  double nu = 1e-6;       // [m^2/s], mu = rho0 nu = 1e-3 Pa s
  // Speed of sound: 100 x the peak speed (1.25e-5 m/s in both cases), Mach 0.01, so density
  // fluctuations are of order Ma^2 = 1e-4 (well below the 2 % error bound), and the time step
  // stays set by viscosity: dx0 / c = 0.032 s >> rho dx0^2 / mu = 1.6e-3 s at N = 25, so a larger
  // c would cost nothing in steps but a smaller one would let compressibility show.
  double c = 1.25e-3;
  Vec2 body_force{};      // [m/s^2]
  double top_wall_speed = 0;  // [m/s]

  [[nodiscard]] double dx0() const { return gap / n_across; }
  [[nodiscard]] int32_t fluid_particles() const { return int32_t(n_along) * (n_across - 1); }
};

std::unique_ptr<Simulation> make_channel(const ChannelCase& cc) {
  const double dx0 = cc.dx0();
  FluidParameters p;
  p.dx0 = dx0;
  p.rho0 = cc.rho0;
  p.mu = cc.rho0 * cc.nu;
  p.c = cc.c;
  p.shifting = ShiftingLaw::off;  // lattice flow parallel to the walls: no shifting needed
  p.body_force = cc.body_force;
  SearchDomain domain;
  domain.x_min = 0;
  domain.x_max = cc.n_along * dx0;
  domain.y_min = 0;
  domain.y_max = cc.gap;
  domain.periodic_x = true;
  auto sim = std::make_unique<Simulation>(p, domain);
  for (int k = 1; k < cc.n_across; ++k) {
    for (int i = 0; i < cc.n_along; ++i) sim->add_fluid_particle({(i + 0.5) * dx0, k * dx0});
  }
  const int32_t bottom = sim->add_wall(Wall{});
  const int32_t top = sim->add_wall(Wall{{cc.top_wall_speed, 0}});
  sim->add_wall_segment(bottom, {0, 0}, {domain.x_max - dx0, 0}, {0, 1});
  sim->add_wall_segment(top, {0, cc.gap}, {domain.x_max - dx0, cc.gap}, {0, -1});
  // One wall particle per dx0 on each wall, none duplicated across the periodic seam.
  REQUIRE(sim->fluid_count() == cc.fluid_particles());
  REQUIRE(sim->store().size() == cc.fluid_particles() + 2 * cc.n_along);
  return sim;
}

// Errors of a channel run at one output time, relative to the velocity scale.
struct ChannelSample {
  double time = 0;
  double error_u = 0;  // max over fluid particles of |u - u_exact| / scale
  double max_v = 0;    // max over fluid particles of |v| / scale
};

struct ChannelRun {
  std::vector<ChannelSample> samples;
  double max_error_u = 0;      // over all samples
  double max_v = 0;            // over all samples
  double max_mass_change = 0;  // relative, over all samples
  int64_t steps = 0;
  double seconds = 0;
};

using ExactProfile = std::function<double(double y, double t)>;

ChannelRun run_channel(const ChannelCase& cc, std::span<const double> times, const ExactProfile& exact,
                       double scale, const char* name) {
  Stopwatch clock;
  auto sim = make_channel(cc);
  const double m0 = sim->monitor().mass;
  REQUIRE(m0 == Approx(cc.fluid_particles() * cc.rho0 * cc.dx0() * cc.dx0()).epsilon(1e-12));
  ChannelRun run;
  for (const double t_out : times) {
    sim->run_until(t_out);
    // run_until does not shorten the last step: compare at the time actually reached.
    ChannelSample s;
    s.time = sim->time();
    const auto& f = sim->core_fields();
    const auto y = sim->store()[f.y];
    const auto vx = sim->store()[f.vx];
    const auto vy = sim->store()[f.vy];
    for (int32_t i = 0; i < sim->store().size(); ++i) {
      if (!is_fluid(*sim, i)) continue;
      s.error_u = std::max(s.error_u, std::abs(vx[std::size_t(i)] - exact(y[std::size_t(i)], s.time)) / scale);
      s.max_v = std::max(s.max_v, std::abs(vy[std::size_t(i)]) / scale);
    }
    run.max_mass_change = std::max(run.max_mass_change, relative_mass_change(*sim, m0));
    run.max_error_u = std::max(run.max_error_u, s.error_u);
    run.max_v = std::max(run.max_v, s.max_v);
    run.samples.push_back(s);
    std::printf("[flows] %s N=%d t=%.4f s (%lld steps): max|u-u_exact|/scale = %.3e, max|v|/scale = %.3e\n", name,
                cc.n_across, s.time, static_cast<long long>(sim->steps()), s.error_u, s.max_v);
  }
  run.steps = sim->steps();
  run.seconds = clock.seconds();
  std::printf("[flows] %s N=%d: max error %.3e of the scale over all times, mass change %.1e, %lld steps, %.2f s\n",
              name, cc.n_across, run.max_error_u, run.max_mass_change, static_cast<long long>(run.steps),
              run.seconds);
  std::fflush(stdout);
  return run;
}

// Poiseuille: nu = 1e-6 m^2/s, L = 1e-3 m, F = 1e-4 m/s^2, u_max = F L^2 / (8 nu) = 1.25e-5 m/s.
// Output times: the diffusion time L^2 / (pi^2 nu) is 0.101 s; 0.0225 and 0.045 s are early in the
// start-up, 0.1125 s is about one diffusion time, 1.0 s is steady (transient below e^-10).
constexpr double channel_times[] = {0.0225, 0.045, 0.1125, 1.0};

ChannelCase poiseuille_case(int n_across) {
  ChannelCase cc;
  cc.n_across = n_across;
  cc.body_force = {1e-4, 0};
  return cc;
}

ChannelRun run_poiseuille(int n_across) {
  const ChannelCase cc = poiseuille_case(n_across);
  const double u_max = cc.body_force.x * cc.gap * cc.gap / (8 * cc.nu);
  const ExactProfile exact = [cc](double y, double t) {
    return poiseuille_velocity(y, t, cc.gap, cc.nu, cc.body_force.x);
  };
  return run_channel(cc, channel_times, exact, u_max, "Poiseuille");
}

// Couette: same L, nu, c; top wall at U0 = 1.25e-5 m/s, bottom wall fixed, fluid at rest at t = 0.
ChannelCase couette_case(int n_across) {
  ChannelCase cc;
  cc.n_across = n_across;
  cc.top_wall_speed = 1.25e-5;
  return cc;
}

ChannelRun run_couette(int n_across) {
  const ChannelCase cc = couette_case(n_across);
  const ExactProfile exact = [cc](double y, double t) {
    return couette_velocity(y, t, cc.gap, cc.nu, cc.top_wall_speed);
  };
  return run_channel(cc, channel_times, exact, cc.top_wall_speed, "Couette");
}

// The channel bounds shared by Poiseuille and Couette.
// * 2 % of the peak speed at N = 25, the specification's bound. Measured (this solver, Release): max error
//   over the four times 6.8e-4 (Poiseuille) and 1.3e-3 (Couette) at N = 25, 1.7e-4 and 3.4e-4 at
//   N = 50, 4.4e-5 and 8.5e-5 at N = 100 ([.flows-fine]): second order (observed 1.96-1.98), in
//   line with an early prototype of the scheme (below 0.1 % at N = 20).
// * the error must fall when the resolution doubles: compared on the maximum over all
//   output times, which the early start-up (largest gradients, t <= 0.11 s) dominates; at steady
//   state both errors are below 1e-6 and say nothing about the discretisation.
// * |v| / scale: the flow is parallel and every lattice row is uniform in x, so v is numerical
//   noise only (measured at most 2.7e-6 at t = 1 s, N = 25; it grows slowly with time as the rows
//   slide past each other, 2e-5 at t = 6 s in a longer probe run). 1e-3 is 20x below the u bound:
//   it catches a spurious cross-flow, not round-off.
constexpr double channel_error_bound = 0.02;
constexpr double channel_v_bound = 1e-3;

void check_channel_pair(const ChannelRun& coarse, const ChannelRun& fine, const char* name) {
  std::printf("[flows] %s: max error N=25 %.3e, N=50 %.3e (ratio %.2f, observed order %.2f)\n", name,
              coarse.max_error_u, fine.max_error_u, coarse.max_error_u / fine.max_error_u,
              std::log2(coarse.max_error_u / fine.max_error_u));
  for (const auto* run : {&coarse, &fine}) {
    CHECK(run->max_mass_change <= mass_tolerance);
    CHECK(run->max_v < channel_v_bound);
  }
  CHECK(coarse.max_error_u < channel_error_bound);
  CHECK(fine.max_error_u < coarse.max_error_u);
}

// ---- Taylor-Green vortex ------------------------------------------------------------------------

// Doubly periodic L x L box, u = U sin(2 pi x/L) cos(2 pi y/L), v = -U cos(2 pi x/L) sin(2 pi y/L),
// p = rho0 U^2 / 4 (cos(4 pi x/L) + cos(4 pi y/L)); Re = U L / nu = 100; the kinetic energy decays
// as exp(-16 pi^2 nu t / L^2).
struct TaylorGreenCase {
  int n = 50;          // lattice points per side
  double length = 1;   // L [m]
  double speed = 1;    // U [m/s]
  double rho0 = 1;     // [kg/m^3]
  double nu = 0.01;    // [m^2/s], Re = 100
  double c = 10;       // 10 U: Mach 0.1 (the usual WCSPH choice; density fluctuations ~ 1 %)
  double beta = 0.05;  // docs/method.md §11.2: 0.02 let particles cluster, 0.05 worked (1.6 % rate error)

  [[nodiscard]] double decay_rate() const { return 16 * pi * pi * nu / (length * length); }
};

struct TaylorGreenResult {
  double rate = 0;             // fitted decay rate of KE [1/s]
  double rate_error = 0;       // |rate - exact| / exact
  double ke_ratio = 0;         // KE(t_e) / KE(0)
  double ke_ratio_error = 0;   // |KE(t_e)/KE(0) - e^-1| / e^-1
  double max_mass_change = 0;  // relative, over every step
  int64_t steps = 0;
  double seconds = 0;
};

TaylorGreenResult run_taylor_green(const TaylorGreenCase& tg) {
  Stopwatch clock;
  const double dx0 = tg.length / tg.n;
  FluidParameters p;
  p.dx0 = dx0;
  p.rho0 = tg.rho0;
  p.mu = tg.rho0 * tg.nu;
  p.c = tg.c;
  p.shifting = ShiftingLaw::xu;  // eq. 30
  p.beta = tg.beta;
  SearchDomain domain{0, tg.length, 0, tg.length, true, true};
  Simulation sim(p, domain);
  const double k = 2 * pi / tg.length;
  double ke_lattice = 0;
  for (int j = 0; j < tg.n; ++j) {
    for (int i = 0; i < tg.n; ++i) {
      const double x = (i + 0.5) * dx0, y = (j + 0.5) * dx0;
      const double u = tg.speed * std::sin(k * x) * std::cos(k * y);
      const double v = -tg.speed * std::cos(k * x) * std::sin(k * y);
      const double pressure = tg.rho0 * tg.speed * tg.speed / 4 * (std::cos(2 * k * x) + std::cos(2 * k * y));
      sim.add_fluid_particle({x, y}, {u, v}, pressure);
      ke_lattice += 0.5 * tg.rho0 * dx0 * dx0 * (u * u + v * v);
    }
  }
  const FluidMonitor m0 = sim.monitor();
  // The monitor's totals at t = 0 are plain sums over the lattice (mass rho0 dx0^2 per particle).
  REQUIRE(m0.mass == Approx(tg.n * tg.n * tg.rho0 * dx0 * dx0).epsilon(1e-12));
  REQUIRE(m0.kinetic_energy == Approx(ke_lattice).epsilon(1e-12));

  // Sample log KE after every step up to one e-folding time t_e = 1 / rate.
  const double t_e = 1 / tg.decay_rate();
  std::vector<double> t{0.0}, log_ke{std::log(m0.kinetic_energy)};
  TaylorGreenResult r;
  while (sim.time() < t_e) {
    sim.step();
    const FluidMonitor m = sim.monitor();
    r.max_mass_change = std::max(r.max_mass_change, std::abs(m.mass - m0.mass) / m0.mass);
    t.push_back(sim.time());
    log_ke.push_back(std::log(m.kinetic_energy));
  }
  // Least-squares slope of log KE over the samples with t <= t_e (all but possibly the last).
  std::size_t n_fit = t.size();
  if (t.back() > t_e) --n_fit;
  double st = 0, sl = 0;
  for (std::size_t i = 0; i < n_fit; ++i) st += t[i], sl += log_ke[i];
  const double t_mean = st / double(n_fit), l_mean = sl / double(n_fit);
  double stt = 0, stl = 0;
  for (std::size_t i = 0; i < n_fit; ++i) {
    stt += (t[i] - t_mean) * (t[i] - t_mean);
    stl += (t[i] - t_mean) * (log_ke[i] - l_mean);
  }
  r.rate = -stl / stt;
  r.rate_error = std::abs(r.rate - tg.decay_rate()) / tg.decay_rate();
  // KE(t_e): log KE interpolated linearly between the two samples around t_e.
  const std::size_t last = t.size() - 1;
  const double w = (t_e - t[last - 1]) / (t[last] - t[last - 1]);
  r.ke_ratio = std::exp((1 - w) * log_ke[last - 1] + w * log_ke[last] - log_ke[0]);
  r.ke_ratio_error = std::abs(r.ke_ratio - std::exp(-1.0)) / std::exp(-1.0);
  r.steps = sim.steps();
  r.seconds = clock.seconds();
  const FluidMonitor m_end = sim.monitor();
  std::printf(
      "[flows] Taylor-Green %dx%d, Re=%.0f, beta=%.3g: KE decay rate %.5f 1/s (exact %.5f, error %.3e), "
      "KE(t_e)/KE(0) = %.5f (e^-1 = %.5f, error %.3e), density %.5f..%.5f, mass change %.1e, %lld steps, "
      "%.2f s\n",
      tg.n, tg.n, tg.speed * tg.length / tg.nu, tg.beta, r.rate, tg.decay_rate(), r.rate_error, r.ke_ratio,
      std::exp(-1.0), r.ke_ratio_error, m_end.min_density, m_end.max_density, r.max_mass_change,
      static_cast<long long>(r.steps), r.seconds);
  std::fflush(stdout);
  return r;
}

}  // namespace

// ---- the tests ----------------------------------------------------------------------------------

TEST_CASE("flows: neighbour lists with a skin hold every pair inside the support at every step", "[flows]") {
  // A 30 x 30 lattice in a doubly periodic box (shifting on) with a random velocity per particle
  // (uniform in the disc of 1 m/s): neighbours start out moving independently, so pair distances
  // change about as fast as the particles move (about 0.045 dx0 per step), the worst case for the
  // reuse rule (a smooth flow such as a Taylor-Green vortex moves neighbours together and did not
  // catch a rule three times too lax). The lists are reused while no particle has moved half the
  // skin. At the start of every step the pairs inside the support from the lists must be exactly
  // the brute-force pairs (minimum image), and the step's dx_min (eq. 29) the brute-force minimum.
  const double skin = GENERATE(0.1, 0.2, 0.5);
  constexpr int n = 30;
  constexpr double length = 1, dx0 = length / n;
  FluidParameters p;
  p.dx0 = dx0;
  p.rho0 = 1;
  p.mu = 0.01;
  p.c = 10;
  p.shifting = ShiftingLaw::xu;  // eq. 30
  p.beta = 0.05;
  p.neighbour_skin_dx0 = skin;
  const SearchDomain domain{0, length, 0, length, true, true};
  Simulation sim(p, domain);
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double speed = std::sqrt(u01(rng)), angle = 2 * pi * u01(rng);
      sim.add_fluid_particle({(i + 0.5) * dx0, (j + 0.5) * dx0}, {speed * std::cos(angle), speed * std::sin(angle)});
    }
  }
  const double h = sim.support_radius();
  const auto box = sim.search().periodic_box();
  constexpr int steps = 150;
  int64_t checked_pairs = 0;
  for (int s = 0; s < steps; ++s) {
    sim.prepare_step();  // step() prepares again at the same positions: the same lists
    const auto x = sim.store()[sim.core_fields().x], y = sim.store()[sim.core_fields().y];
    const auto r2_of = [&](int32_t i, int32_t j) {
      double dx = x[i] - x[j], dy = y[i] - y[j];
      box.minimum_image(dx, dy);
      return dx * dx + dy * dy;
    };
    std::vector<std::pair<int32_t, int32_t>> expected, listed;
    double min_r2 = std::numeric_limits<double>::infinity();
    for (int32_t i = 0; i < n * n; ++i)
      for (int32_t j = 0; j < n * n; ++j)
        if (i != j && r2_of(i, j) < h * h) {
          expected.emplace_back(i, j);
          min_r2 = std::min(min_r2, r2_of(i, j));
        }
    const auto view = sim.search().blocks();
    for (int32_t b = 0; b < view.n_blocks(); ++b)
      for (int64_t r = 0; r < view.rows(b); ++r)
        for (int32_t l = 0; l < kernels::block_lanes; ++l) {
          const int32_t i = b * kernels::block_lanes + l, j = view.row(b, r)[l];
          if (i < n * n && i != j && r2_of(i, j) < h * h) listed.emplace_back(i, j);
        }
    std::sort(listed.begin(), listed.end());
    INFO("skin " << skin << " dx0, step " << s << ", builds so far " << sim.neighbour_builds());
    REQUIRE(listed == expected);
    // The listing's r^2 and the pass's may differ by FMA contraction: one rounding.
    REQUIRE(sim.min_pair_distance() == Approx(std::sqrt(min_r2)).epsilon(1e-15));
    checked_pairs += int64_t(expected.size());
    sim.step();
  }
  std::printf("[flows] neighbour skin %.2f dx0: %lld builds in %d steps, %lld pairs checked against brute force\n",
              skin, static_cast<long long>(sim.neighbour_builds()), steps, static_cast<long long>(checked_pairs));
  std::fflush(stdout);
  // The particles moved by more than the skin (so stale lists would have shown), and the lists
  // were reused in between (so the skin did something).
  REQUIRE(sim.neighbour_builds() > 2);
  REQUIRE(sim.neighbour_builds() < steps);
}

TEST_CASE("flows: plane Poiseuille start-up matches the series solution, converging with resolution", "[flows][long]") {
  const ChannelRun coarse = run_poiseuille(25);
  const ChannelRun fine = run_poiseuille(50);
  check_channel_pair(coarse, fine, "Poiseuille");
}

TEST_CASE("flows: Couette start-up matches the series solution, converging with resolution", "[flows][long]") {
  const ChannelRun coarse = run_couette(25);
  const ChannelRun fine = run_couette(50);
  check_channel_pair(coarse, fine, "Couette");
}

TEST_CASE("flows: Taylor-Green vortex kinetic energy decays at the viscous rate", "[flows][long]") {
  const TaylorGreenResult r = run_taylor_green(TaylorGreenCase{});
  // Both 2 % bounds are the specification's; the early prototype of docs/method.md §11.2 measured a 1.6 %
  // rate error with beta = 0.05 at this resolution. Measured here: rate error 1.29 %, KE(t_e) error 1.02 % at
  // 50 x 50; 0.28 % and 0.16 % at 100 x 100 ([.flows-fine]), so the error is discretisation
  // (about second order), and the margin at 50 x 50 is only 1.5x.
  CHECK(r.rate_error < 0.02);
  CHECK(r.ke_ratio_error < 0.02);
  CHECK(r.max_mass_change <= mass_tolerance);
}

TEST_CASE("flows: fluid at rest in a closed box with a background pressure stays at rest", "[flows]") {
  Stopwatch clock;
  constexpr int n = 20;         // 20 x 20 fluid lattice
  constexpr double dx0 = 1e-3;  // [m]
  FluidParameters p;
  p.dx0 = dx0;
  p.rho0 = 1000;
  p.mu = 1e-3;
  p.c = 1;
  // Background pressure: a uniform P0 > 0 must exert no net force (only pressure differences
  // enter G and eq. 13), which a zero pressure field would not test. 100 Pa = 0.1 rho0 c^2.
  p.p0 = 100;
  // Fluid at x, y = k dx0, k = 1..n; wall lines at 0 and (n + 1) dx0 (first fluid row dx0 from
  // the wall, docs/method.md §13.1).
  const double side = (n + 1) * dx0;
  SearchDomain domain{0, side, 0, side, false, false};
  Simulation sim(p, domain);
  for (int j = 1; j <= n; ++j) {
    for (int i = 1; i <= n; ++i) sim.add_fluid_particle({i * dx0, j * dx0}, {}, p.p0);
  }
  const int32_t wall = sim.add_wall(Wall{});
  sim.add_wall_segment(wall, {dx0, 0}, {n * dx0, 0}, {0, 1});         // bottom
  sim.add_wall_segment(wall, {dx0, side}, {n * dx0, side}, {0, -1});  // top
  sim.add_wall_segment(wall, {0, dx0}, {0, n * dx0}, {1, 0});         // left
  sim.add_wall_segment(wall, {side, dx0}, {side, n * dx0}, {-1, 0});  // right
  // Corners: one particle each with the diagonal normal into the box.
  const double d = 1 / std::sqrt(2.0);
  sim.add_wall_particle(wall, {0, 0}, {d, d});
  sim.add_wall_particle(wall, {side, 0}, {-d, d});
  sim.add_wall_particle(wall, {0, side}, {d, -d});
  sim.add_wall_particle(wall, {side, side}, {-d, -d});
  REQUIRE(sim.fluid_count() == n * n);
  REQUIRE(sim.store().size() == n * n + 4 * n + 4);

  const FluidMonitor m0 = sim.monitor();
  // P = P0 at rho = rho0 (EOS P - P0 = c^2 (rho - rho0)).
  CHECK(m0.min_density == Approx(p.rho0).epsilon(1e-14));
  CHECK(m0.max_density == Approx(p.rho0).epsilon(1e-14));
  double max_mass_change = 0;
  for (int s = 0; s < 1000; ++s) {
    sim.step();
    max_mass_change = std::max(max_mass_change, relative_mass_change(sim, m0.mass));
  }
  const auto& f = sim.core_fields();
  const auto& st = sim.store();
  double max_speed = 0, max_dp = 0, max_drho = 0, max_wall_dp = 0;
  for (int32_t i = 0; i < st.size(); ++i) {
    const auto k = std::size_t(i);
    if (is_fluid(sim, i)) {
      max_speed = std::max(max_speed, std::hypot(st[f.vx][k], st[f.vy][k]));
      max_dp = std::max(max_dp, std::abs(st[f.p][k] - p.p0));
      max_drho = std::max(max_drho, std::abs(st[f.rho][k] - p.rho0));
    } else {
      max_wall_dp = std::max(max_wall_dp, std::abs(st[f.p][k] - p.p0));
    }
  }
  std::printf(
      "[flows] rest box %dx%d, P0=%.0f Pa, %lld steps to t=%.4f s: max|V| = %.3e m/s (monitor %.3e), "
      "max|P-P0| fluid %.3e Pa, wall %.3e Pa, max|rho-rho0| %.3e, mass change %.1e, %.2f s\n",
      n, n, p.p0, static_cast<long long>(sim.steps()), sim.time(), max_speed, sim.monitor().max_speed, max_dp,
      max_wall_dp, max_drho, max_mass_change, clock.seconds());
  std::fflush(stdout);
  // 1e-10 m/s, the specification's bound. A uniform pressure and zero velocity are an exact steady state of
  // the discrete equations (the renormalised operators are exact on constants), so only round-off
  // of the pressure P0 ~ 1e2 Pa can move the fluid: measured 1.2e-15 m/s after 1000 steps (wall
  // pressures within 4e-14 Pa of P0, fluid pressure and density exactly unchanged).
  CHECK(max_speed < 1e-10);
  CHECK(sim.monitor().max_speed < 1e-10);
  CHECK(max_mass_change <= mass_tolerance);
}

// ---- finer resolutions, for the convergence note only ([.flows-fine], hidden) --------------------

TEST_CASE("flows-fine: Poiseuille and Couette start-up at N = 25, 50, 100", "[.flows-fine]") {
  for (const char* name : {"Poiseuille", "Couette"}) {
    std::vector<double> errors;
    for (const int n_across : {25, 50, 100}) {
      const ChannelRun run = std::string_view(name) == "Poiseuille" ? run_poiseuille(n_across) : run_couette(n_across);
      CHECK(run.max_mass_change <= mass_tolerance);
      errors.push_back(run.max_error_u);
    }
    std::printf("[flows-fine] %s max errors N=25 %.3e, N=50 %.3e, N=100 %.3e; observed orders %.2f, %.2f\n", name,
                errors[0], errors[1], errors[2], std::log2(errors[0] / errors[1]), std::log2(errors[1] / errors[2]));
    CHECK(errors[2] < errors[1]);
  }
}

TEST_CASE("flows-fine: Taylor-Green vortex at 50 x 50 and 100 x 100", "[.flows-fine]") {
  for (const int n : {50, 100}) {
    TaylorGreenCase tg;
    tg.n = n;
    const TaylorGreenResult r = run_taylor_green(tg);
    CHECK(r.max_mass_change <= mass_tolerance);
  }
}
