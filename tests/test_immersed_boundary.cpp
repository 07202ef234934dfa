// The immersed-boundary coupling (docs/method.md §9, paper eqs. 18-25), all tagged [ib]:
//   * the kernel passes (pair weights, interpolation, marker forces, spreading): SIMD = scalar
//     to 1e-13 and both = a brute-force evaluation of the formulas, on random markers over a
//     jittered periodic cloud (the engine's marker-fluid lists checked against brute force too);
//   * the IB forces on the fluid and on the bodies cancel in every stage (1 and 3 sweeps);
//   * a neutrally buoyant body in fluid at rest, g = 0, stays at rest;
//   * a body held fixed in a uniform stream (periodic box): the no-slip error at the markers,
//     1 and 3 sweeps, and 1 sweep with markers 0.5 dx0 apart;
//   * coarse regression runs of both scenario binaries with --method ib.
// The three long physics runs (about 15, 20 and 30 s of CPU in Release) are tagged [long]: the
// sanitizer build leaves them out (tests/CMakeLists.txt), where they would take about an hour;
// the IB code paths they use are all covered by the short cases.
// One file of about 730 lines: the cases share the marker clouds, the brute-force formulas and
// the fixed-body stream set-up defined at its top.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "engine/aligned.hpp"
#include "engine/case_builder.hpp"
#include "engine/simulation.hpp"
#include "engine/immersed_boundary.hpp"
#include "engine/neighbour_search.hpp"
#include "engine/parallel.hpp"
#include "engine/particle_store.hpp"
#include "kernels/immersed_boundary.hpp"
#include "support/stopwatch.hpp"

namespace {

using namespace ibsph;
using kernels::LoopKind;
using Field = aligned_vector<double>;
namespace fs = std::filesystem;

// max_i |a_i - b_i| / max_i |b_i| over the first n entries.
double rel_diff(std::span<const double> a, std::span<const double> b, std::size_t n) {
  double d = 0, m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    d = std::max(d, std::abs(a[i] - b[i]));
    m = std::max(m, std::abs(b[i]));
  }
  return m > 0 ? d / m : d;
}

std::size_t padded(std::size_t n) { return std::max<std::size_t>(8, (n + 7) / 8 * 8); }

// ---- kernels ------------------------------------------------------------------------------------

TEST_CASE("ib: kernel passes, SIMD = scalar = brute force", "[ib]") {
  // Jittered lattice, periodic in x and y (markers near the seams test the minimum image), random
  // volumes, masses and velocities; markers at random points, some in clusters.
  const int side = 60;
  const double dx = 1.0 / side, h = kernels::support_over_spacing * dx;
  const SearchDomain domain{0, 1, 0, 1, true, true};
  ParticleStore store;
  const CoreFields f = CoreFields::register_in(store);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u01(0, 1), jit(-0.3 * dx, 0.3 * dx), pm(-1, 1);
  const int32_t n = side * side;
  store.resize(n);
  for (int32_t i = 0; i < n; ++i) {
    store[f.x][std::size_t(i)] = (i % side + 0.5) * dx + jit(rng);
    store[f.y][std::size_t(i)] = (i / side + 0.5) * dx + jit(rng);
  }
  NeighbourSearch search(domain, h);
  search.sort(store, f.x, f.y);
  search.build(store, f.x, f.y);
  const auto x = store[f.x], y = store[f.y];
  const auto box = search.periodic_box();
  const kernels::WendlandQuintic kernel(h);

  const int32_t nm = 203;  // not a multiple of the block size
  Field mx(padded(nm), 0.0), my(padded(nm), 0.0);
  for (int32_t k = 0; k < nm; ++k) {
    const bool seam = k % 5 == 0;
    mx[std::size_t(k)] = seam ? 0.01 * u01(rng) : u01(rng);
    my[std::size_t(k)] = seam ? 1.0 - 0.01 * u01(rng) : u01(rng);
  }
  // Marker lists from the cell grid, and by brute force (same set).
  std::vector<int32_t> begin{0}, entries, found;
  int64_t brute_pairs = 0;
  for (int32_t k = 0; k < nm; ++k) {
    found.clear();
    search.particles_near(mx[std::size_t(k)], my[std::size_t(k)], h, x, y, found);
    entries.insert(entries.end(), found.begin(), found.end());
    begin.push_back(int32_t(entries.size()));
    for (int32_t j = 0; j < n; ++j) {
      double ddx = mx[std::size_t(k)] - x[std::size_t(j)], ddy = my[std::size_t(k)] - y[std::size_t(j)];
      box.minimum_image(ddx, ddy);
      brute_pairs += ddx * ddx + ddy * ddy < h * h;
    }
  }
  REQUIRE(int64_t(entries.size()) == brute_pairs);
  IbBlockList list;
  list.assign(begin, entries);
  REQUIRE(list.pairs() == brute_pairs);

  // Source fields (the rows are all particles here).
  const std::size_t pn = padded(std::size_t(n));
  Field vx(pn, 0.0), vy(pn, 0.0), vol(pn, 0.0), mass(pn, 0.0);
  for (std::size_t j = 0; j < std::size_t(n); ++j) {
    vol[j] = dx * dx * (1 + 0.2 * pm(rng));
    mass[j] = 1000 * vol[j] * (1 + 0.01 * pm(rng));
    vx[j] = std::sin(6 * x[j]) + 0.1 * pm(rng);
    vy[j] = std::cos(5 * y[j]) + 0.1 * pm(rng);
  }
  const kernels::VectorIn targets{mx, my}, sources{x, y};
  const kernels::BlockRange all{0, list.blocks()};

  // Weights: SIMD and scalar.
  Field w_scalar(list.weight().size(), -1.0);
  kernels::ib_pair_weights(list.view(), box, kernel, targets, sources, w_scalar, all, LoopKind::scalar);
  kernels::ib_pair_weights(list.view(), box, kernel, targets, sources, list.weight(), all, LoopKind::simd);
  CHECK(rel_diff(list.weight(), w_scalar, w_scalar.size()) <= 1e-13);
  // Padding entries weigh 0, real ones W(r).
  double w_err = 0;
  for (int32_t k = 0; k < nm; ++k) {
    for (int32_t q = begin[std::size_t(k)]; q < begin[std::size_t(k) + 1]; ++q) {
      const auto j = std::size_t(entries[std::size_t(q)]);
      double ddx = mx[std::size_t(k)] - x[j], ddy = my[std::size_t(k)] - y[j];
      box.minimum_image(ddx, ddy);
      w_err = std::max(w_err, std::abs(list.weight()[std::size_t(list.entry(k, q - begin[std::size_t(k)]))] -
                                       kernel.value(std::hypot(ddx, ddy))) / kernel.w_norm);
    }
  }
  CHECK(w_err <= 1e-13);
  double padding_sum = 0;
  for (double w : list.weight()) padding_sum += w;
  double real_sum = 0;
  for (int32_t k = 0; k < nm; ++k)
    for (int32_t q = 0; q < begin[std::size_t(k) + 1] - begin[std::size_t(k)]; ++q)
      real_sum += list.weight()[std::size_t(list.entry(k, q))];
  CHECK(std::abs(padding_sum - real_sum) <= 1e-12 * real_sum);

  // Interpolation: SIMD, scalar, brute force.
  const std::size_t pmk = padded(nm);
  Field ivx[2], ivy[2], inv[2], mu[2];
  for (int o = 0; o < 2; ++o) {
    ivx[o].assign(pmk, 0.0);
    ivy[o].assign(pmk, 0.0);
    inv[o].assign(pmk, 0.0);
    mu[o].assign(pmk, 0.0);
    kernels::ib_interpolate({list.view(), list.weight(), {vx, vy}, vol, mass}, {{ivx[o], ivy[o]}, inv[o], mu[o]}, all,
                            o ? LoopKind::simd : LoopKind::scalar);
  }
  Field bvx(pmk, 0.0), bvy(pmk, 0.0), binv(pmk, 0.0), bmu(pmk, 0.0);
  for (int32_t k = 0; k < nm; ++k) {
    double s = 0, sx = 0, sy = 0, sm = 0;
    for (int32_t j = 0; j < n; ++j) {
      double ddx = mx[std::size_t(k)] - x[std::size_t(j)], ddy = my[std::size_t(k)] - y[std::size_t(j)];
      box.minimum_image(ddx, ddy);
      const double ow = vol[std::size_t(j)] * kernel.value(std::hypot(ddx, ddy));
      s += ow;
      sx += ow * vx[std::size_t(j)];
      sy += ow * vy[std::size_t(j)];
      sm += ow * mass[std::size_t(j)];
    }
    bvx[std::size_t(k)] = sx / s;  // eq. 20, c_kj = omega_j W_kj / sum_j omega_j W_kj
    bvy[std::size_t(k)] = sy / s;
    binv[std::size_t(k)] = 1 / s;
    bmu[std::size_t(k)] = sm / s;
  }
  const auto nmk = std::size_t(nm);
  CHECK(rel_diff(ivx[1], ivx[0], nmk) <= 1e-13);
  CHECK(rel_diff(ivy[1], ivy[0], nmk) <= 1e-13);
  CHECK(rel_diff(inv[1], inv[0], nmk) <= 1e-13);
  CHECK(rel_diff(mu[1], mu[0], nmk) <= 1e-13);
  CHECK(rel_diff(ivx[0], bvx, nmk) <= 1e-12);
  CHECK(rel_diff(ivy[0], bvy, nmk) <= 1e-12);
  CHECK(rel_diff(inv[0], binv, nmk) <= 1e-12);
  CHECK(rel_diff(mu[0], bmu, nmk) <= 1e-12);

  // Marker forces.
  Field dvx(pmk, 0.0), dvy(pmk, 0.0);
  for (std::size_t k = 0; k < nmk; ++k) {
    dvx[k] = pm(rng);
    dvy[k] = pm(rng);
  }
  const double dt = 1e-4;
  Field gx[2], gy[2], fx[2], fy[2];
  for (int o = 0; o < 2; ++o) {
    for (auto* v : {&gx[o], &gy[o], &fx[o], &fy[o]}) v->assign(pmk, 0.0);
    kernels::ib_marker_forces({{dvx, dvy}, {ivx[0], ivy[0]}, inv[0], mu[0], dt}, {{gx[o], gy[o]}, {fx[o], fy[o]}}, 0,
                              nm, o ? LoopKind::simd : LoopKind::scalar);
  }
  double force_err = 0;
  for (std::size_t k = 0; k < nmk; ++k) {
    const double fkx = (dvx[k] - ivx[0][k]) / dt, fky = (dvy[k] - ivy[0][k]) / dt;  // eq. 21
    force_err = std::max({force_err, std::abs(fx[0][k] + mu[0][k] * fkx) / (mu[0][k] * std::abs(fkx)),
                          std::abs(gy[0][k] - fky * inv[0][k]) / std::abs(fky * inv[0][k])});
  }
  CHECK(force_err <= 1e-13);
  CHECK(rel_diff(gx[1], gx[0], nmk) <= 1e-13);
  CHECK(rel_diff(gy[1], gy[0], nmk) <= 1e-13);
  CHECK(rel_diff(fx[1], fx[0], nmk) <= 1e-13);
  CHECK(rel_diff(fy[1], fy[0], nmk) <= 1e-13);

  // Spreading over the transposed list (built here independently of the engine's build).
  std::vector<int32_t> t_begin(std::size_t(n) + 1, 0), t_entries(entries.size());
  std::vector<double> t_w(entries.size());
  for (int32_t j : entries) ++t_begin[std::size_t(j) + 1];
  for (std::size_t j = 0; j < std::size_t(n); ++j) t_begin[j + 1] += t_begin[j];
  std::vector<int32_t> fill(t_begin.begin(), t_begin.end() - 1);
  for (int32_t k = 0; k < nm; ++k)
    for (int32_t q = begin[std::size_t(k)]; q < begin[std::size_t(k) + 1]; ++q) {
      const auto p = std::size_t(fill[std::size_t(entries[std::size_t(q)])]++);
      t_entries[p] = k;
      t_w[p] = list.weight()[std::size_t(list.entry(k, q - begin[std::size_t(k)]))];
    }
  IbBlockList tlist;
  tlist.assign(t_begin, t_entries);
  for (std::size_t j = 0; j < std::size_t(n); ++j)
    for (int32_t q = t_begin[j]; q < t_begin[j + 1]; ++q)
      tlist.weight()[std::size_t(tlist.entry(int32_t(j), q - t_begin[j]))] = t_w[std::size_t(q)];
  Field ax[2], ay[2];
  for (int o = 0; o < 2; ++o) {
    ax[o].assign(pn, 0.0);
    ay[o].assign(pn, 0.0);
    kernels::ib_spread({tlist.view(), tlist.weight(), vol, {gx[0], gy[0]}}, {ax[o], ay[o]}, {0, tlist.blocks()},
                       o ? LoopKind::simd : LoopKind::scalar);
  }
  CHECK(rel_diff(ax[1], ax[0], std::size_t(n)) <= 1e-13);
  CHECK(rel_diff(ay[1], ay[0], std::size_t(n)) <= 1e-13);
  // Brute force: a_j = sum_k F_kj / m_j = sum_k c_kj f_k; momentum: sum_j m_j a_j = -sum_k F_k.
  Field bax(pn, 0.0), bay(pn, 0.0);
  for (int32_t k = 0; k < nm; ++k) {
    const double fkx = (dvx[std::size_t(k)] - ivx[0][std::size_t(k)]) / dt;
    const double fky = (dvy[std::size_t(k)] - ivy[0][std::size_t(k)]) / dt;
    for (int32_t j = 0; j < n; ++j) {
      double ddx = mx[std::size_t(k)] - x[std::size_t(j)], ddy = my[std::size_t(k)] - y[std::size_t(j)];
      box.minimum_image(ddx, ddy);
      const double c = vol[std::size_t(j)] * kernel.value(std::hypot(ddx, ddy)) * binv[std::size_t(k)];
      bax[std::size_t(j)] += c * fkx;
      bay[std::size_t(j)] += c * fky;
    }
  }
  CHECK(rel_diff(ax[0], bax, std::size_t(n)) <= 1e-12);
  CHECK(rel_diff(ay[0], bay, std::size_t(n)) <= 1e-12);
  double px = 0, py = 0, fsx = 0, fsy = 0, scale = 0;
  for (std::size_t j = 0; j < std::size_t(n); ++j) {
    px += mass[j] * ax[1][j];
    py += mass[j] * ay[1][j];
  }
  for (std::size_t k = 0; k < nmk; ++k) {
    fsx += fx[1][k];
    fsy += fy[1][k];
    scale += std::hypot(fx[1][k], fy[1][k]);
  }
  const double momentum_err = std::hypot(px + fsx, py + fsy) / scale;
  WARN("IB kernels: " << nm << " markers, " << brute_pairs << " pairs; momentum |sum m a + sum F_k| / sum |F_k| = "
                      << momentum_err);
  CHECK(momentum_err <= 1e-13);
}

// ---- engine cases -------------------------------------------------------------------------------

// A closed square box of side `side` with one wall layer, fluid on the full lattice (the body is
// filled), one IB body.
struct BoxCase {
  double side = 0.01, dx = 2.5e-4, radius = 0.00125;
  Vec2 centre{0.005, 0.005};
  double rho_s = 1000, g = 0, p0 = 0, mu = 0.01, c = 1, beta = 0.02;
  int sweeps = 1;
  Vec2 velocity{};     // the body's initial velocity [m/s] and angular velocity [rad/s], kept
  double omega = 0;    // throughout when `prescribed`
  bool prescribed = false;
};

std::unique_ptr<Simulation> make_box(const BoxCase& bc) {
  FluidParameters p;
  p.dx0 = bc.dx;
  p.rho0 = 1000;
  p.mu = bc.mu;
  p.c = bc.c;
  p.p0 = bc.p0;
  p.shifting = ShiftingLaw::xu;  // eq. 30
  p.beta = bc.beta;
  p.gravity = {0, -bc.g};
  p.body_method = BodyMethod::immersed_boundary;
  p.ib_sweeps = bc.sweeps;
  p.ib_marker_retraction_dx0 = 0;  // markers on the surface (the paper)
  const double dx = bc.dx, side = bc.side;
  auto sim = std::make_unique<Simulation>(p, SearchDomain{-dx, side + dx, -dx, side + dx, false, false});
  add_box_walls(*sim, DomainSpec{{0, side}, {0, side}}, WallSpec{});  // closed, corners on bottom and top
  PrescribedMotion motion;
  if (bc.prescribed) motion.kind = PrescribedMotion::Kind::constant;
  sim->add_body(std::make_shared<Circle>(bc.radius), bc.rho_s, BodyState{bc.centre, 0, bc.velocity, bc.omega}, motion);
  fill_fluid(*sim, DomainSpec{{0, side}, {0, side}}, {}, {});  // the lattice fills the body too (ib)
  return sim;
}

TEST_CASE("ib: the engine's marker-fluid lists hold the brute-force pairs, and only they have weight", "[ib]") {
  // The lists are held between neighbour builds while they cover the motion (docs/method.md
  // §9.3): they reach beyond the support by a slack, so they hold every pair inside it; a pair
  // beyond it has weight 0. Checked after the build and after steps that held the lists, against
  // a brute-force loop over all particles.
  BoxCase bc;
  bc.centre = {0.0047, 0.0052};
  bool held_between = true;  // whether the motion leaves steps on which the lists are held
  SECTION("a falling body: the fluid moves and the neighbour lists are rebuilt now and then") {
    bc.rho_s = 1500;
    bc.g = 9.81;
  }
  SECTION("a body driven at 0.2 m/s and turning at 200 rad/s: the lists are made every step") {
    bc.prescribed = true;
    bc.velocity = {0.2, 0.1};
    bc.omega = 200;
    held_between = false;
  }
  auto sim = make_box(bc);
  sim->prepare_step();
  const auto& ib = sim->immersed_boundary();
  const auto& st = sim->store();
  const auto& f = sim->core_fields();
  const double h = sim->support_radius();
  REQUIRE(ib.marker_count() == std::lround(2 * std::numbers::pi * bc.radius / bc.dx));
  const auto check_lists = [&] {
    const auto& list = ib.interpolation_list();
    const auto weight = list.weight();
    const auto view = list.view();
    const auto rows = ib.forced_particles();
    REQUIRE(std::is_sorted(rows.begin(), rows.end()));
    int64_t weighted = 0, brute = 0, wrong = 0;
    for (int32_t k = 0; k < ib.marker_count(); ++k) {
      const double mx = ib.marker_x()[std::size_t(k)], my = ib.marker_y()[std::size_t(k)];
      const auto distance = [&](int32_t j) {
        return std::hypot(mx - st[f.x][std::size_t(j)], my - st[f.y][std::size_t(j)]);
      };
      std::vector<int32_t> listed;  // the marker's particles with weight, in list order
      const int32_t b = k / kernels::block_lanes, lane = k % kernels::block_lanes;
      for (int32_t q = 0; q < view.count[std::size_t(k)]; ++q) {
        const int64_t entry = view.blocks.block_begin[std::size_t(b)] + int64_t(q) * kernels::block_lanes + lane;
        const int32_t j = rows[std::size_t(view.blocks.neighbour[std::size_t(entry)])];
        const double w = weight[std::size_t(entry)];
        wrong += (w > 0) != (distance(j) < h);  // weight exactly where the pair is inside the support
        if (w > 0) listed.push_back(j);
      }
      std::vector<int32_t> expected;
      for (int32_t j = 0; j < st.size(); ++j) {
        if (st[f.kind][std::size_t(j)] == 0 && distance(j) < h) expected.push_back(j);
      }
      std::sort(listed.begin(), listed.end());
      wrong += listed != expected;
      weighted += int64_t(listed.size());
      brute += int64_t(expected.size());
    }
    CHECK(wrong == 0);
    CHECK(weighted == brute);
    CHECK(list.pairs() >= brute);  // the held pairs: those inside the support and some beyond
    CHECK(ib.spreading_list().pairs() == list.pairs());
  };
  check_lists();
  // Steps until the neighbour lists have been rebuilt twice (the particles renumbered): the pair
  // lists must be made anew after each, and, for the falling body, held on the steps between.
  const int64_t made = ib.list_builds(), neighbour_builds = sim->neighbour_builds();
  int steps = 0;
  while (sim->neighbour_builds() < neighbour_builds + 2 && steps < 400) {
    sim->step();
    sim->prepare_step();
    check_lists();
    ++steps;
  }
  INFO("pair lists made " << ib.list_builds() - made << " times, neighbour lists " << sim->neighbour_builds() - neighbour_builds
                          << " times, in " << steps << " steps");
  CHECK(sim->neighbour_builds() >= neighbour_builds + 2);
  CHECK(ib.list_builds() - made >= 2);
  if (held_between) CHECK(ib.list_builds() - made < steps);
  double ds = 0;
  for (double s : ib.marker_area_share()) ds += s;
  CHECK(ds == Approx(2 * std::numbers::pi * bc.radius).epsilon(1e-14));
}

TEST_CASE("ib: forces on the fluid and on the bodies cancel in every stage", "[ib]") {
  Stopwatch clock;
  for (const int sweeps : {1, 3}) {
    BoxCase bc;  // a falling body (rho_s = 1250, g = 9.81), off-centre so nothing cancels by symmetry
    bc.side = 0.01;
    bc.centre = {0.0046, 0.006};
    bc.rho_s = 1250;
    bc.g = 9.81;
    bc.sweeps = sweeps;
    auto sim = make_box(bc);
    double worst = 0, worst_vs_body = 0;
    int forced_stages = 0;
    constexpr int steps = 100;
    for (int s = 0; s < steps; ++s) {
      sim->step();
      for (const auto& t : sim->ib_stage_totals()) {
        REQUIRE(t.sweeps == sweeps);
        const double miss = norm(t.on_fluid + t.on_bodies);
        if (t.magnitude == 0) {  // the very first predictor: everything at rest, no forcing at all
          CHECK(miss == 0);
          continue;
        }
        ++forced_stages;
        worst = std::max(worst, miss / t.magnitude);
        worst_vs_body = std::max(worst_vs_body, miss / norm(t.on_bodies));
      }
    }
    std::printf("[ib] conservation, %d sweep(s), %d steps x 2 stages: max |F_fluid + F_bodies| = %.2e of sum_k |F_k|, "
                "%.2e of |F_bodies|; body vy = %.4f m/s; %.1f s\n",
                sweeps, steps, worst, worst_vs_body, sim->bodies()[0].state.velocity.y, clock.seconds());
    std::fflush(stdout);
    CHECK(forced_stages == 2 * steps - 1);
    CHECK(worst <= 1e-12);
    CHECK(worst_vs_body <= 1e-12);
  }
}

TEST_CASE("ib: results do not depend on the thread count", "[ib]") {
  // 60 x 60 lattice: above the 256-block threshold, so the pair passes do run on two threads.
  BodyState result[2];
  for (int o = 0; o < 2; ++o) {
    set_threads(o + 1);
    BoxCase bc;
    bc.side = 0.015;
    bc.centre = {0.0071, 0.009};
    bc.rho_s = 1250;
    bc.g = 9.81;
    bc.sweeps = 2;
    auto sim = make_box(bc);
    for (int s = 0; s < 40; ++s) sim->step();
    result[o] = sim->bodies()[0].state;
  }
  set_threads(1);
  std::printf("[ib] 1 vs 2 threads after 40 steps: v = (%.17g, %.17g) and (%.17g, %.17g) m/s\n", result[0].velocity.x,
              result[0].velocity.y, result[1].velocity.x, result[1].velocity.y);
  CHECK(result[0].velocity.x == result[1].velocity.x);
  CHECK(result[0].velocity.y == result[1].velocity.y);
  CHECK(result[0].angular_velocity == result[1].angular_velocity);
  CHECK(result[0].position.y == result[1].position.y);
}

TEST_CASE("ib: a body's markers are one contiguous range: adding more after another body's is refused", "[ib]") {
  // The force sums of apply() run over each body's markers as one range, in the order added.
  ImmersedBoundary ib;
  const auto surface = Circle(1e-3).surface(2.5e-4);
  ib.add_markers(0, surface);
  ib.add_markers(0, surface);  // right after its own: the range grows
  ib.add_markers(1, surface);
  CHECK(ib.marker_count() == int32_t(3 * surface.points.size()));
  CHECK_THROWS_AS(ib.add_markers(0, surface), std::invalid_argument);
  CHECK(ib.marker_count() == int32_t(3 * surface.points.size()));  // nothing added
  CHECK_THROWS_AS(ib.add_markers(-1, surface), std::invalid_argument);
}

TEST_CASE("ib: a neutrally buoyant body in fluid at rest, g = 0, stays at rest", "[ib]") {
  Stopwatch clock;
  BoxCase bc;
  bc.centre = {0.0046, 0.0053};  // off-centre
  bc.p0 = 100;                   // a background pressure, so that eq. 13 and the forcing see non-zero values
  auto sim = make_box(bc);
  for (int k = 0; k < 500; ++k) sim->step();
  const auto& body = sim->bodies()[0];
  const double speed = norm(body.state.velocity);
  std::printf("[ib] body at rest, 500 steps: |v| = %.3e m/s, |omega| = %.3e rad/s, max fluid |V| = %.3e m/s, %.1f s\n",
              speed, std::abs(body.state.angular_velocity), sim->monitor().max_speed, clock.seconds());
  std::fflush(stdout);
  CHECK(speed < 1e-10);
  CHECK(std::abs(body.state.angular_velocity) * bc.radius < 1e-10);
  CHECK(sim->monitor().max_speed < 1e-10);
}

// Fixed body in a uniform stream: periodic box L x L, fluid started at U along x, the body held
// fixed at the centre. slip(): max_k |V_k| / U of the fluid velocity interpolated at the markers
// (eq. 20, evaluated from the particles directly, not by the engine's lists).
struct StreamCase {
  double L = 0.01, dx = 2.5e-4, radius = 0.00125, U = 0.01, mu = 0.01, c = 0.25;
  int sweeps = 1;
  double retraction = 0;  // markers moved inward by this [dx]
  double spacing = 1;     // marker spacing [dx]
};
struct StreamResult {
  double max_slip = 0, rms_slip = 0, mean_u = 0, drag = 0;
};
class Stream {
 public:
  explicit Stream(const StreamCase& sc) : sc_(sc) {
    FluidParameters p;
    p.dx0 = sc.dx;
    p.rho0 = 1000;
    p.mu = sc.mu;
    p.c = sc.c;
    p.shifting = ShiftingLaw::xu;  // eq. 30
    p.beta = 0.02;
    p.body_method = BodyMethod::immersed_boundary;
    p.ib_sweeps = sc.sweeps;
    p.ib_marker_retraction_dx0 = sc.retraction;
    p.ib_marker_spacing_dx0 = sc.spacing;
    sim_ = std::make_unique<Simulation>(p, SearchDomain{0, sc.L, 0, sc.L, true, true});
    sim_->add_body(std::make_shared<Circle>(sc.radius), 1000, BodyState{{0.5 * sc.L, 0.5 * sc.L}}, /*fixed=*/true);
    const auto n = std::lround(sc.L / sc.dx);
    for (long a = 0; a < n; ++a)
      for (long b = 0; b < n; ++b)
        sim_->add_fluid_particle({(double(a) + 0.5) * sc.dx, (double(b) + 0.5) * sc.dx}, {sc.U, 0});
  }
  Simulation& sim() { return *sim_; }
  StreamResult measure() const {
    const auto& st = sim_->store();
    const auto& f = sim_->core_fields();
    const kernels::WendlandQuintic w(sim_->support_radius());
    const auto surface = Circle(sc_.radius).surface(sc_.spacing * sc_.dx);
    const double L = sc_.L;
    StreamResult res;
    double sum2 = 0;
    for (std::size_t k = 0; k < surface.points.size(); ++k) {
      const Vec2 m = sim_->bodies()[0].to_world(surface.points[k] - sc_.retraction * sc_.dx * surface.normals[k]);
      double s = 0, sx = 0, sy = 0;
      for (int32_t j = 0; j < st.size(); ++j) {
        const auto i = std::size_t(j);
        double ddx = m.x - st[f.x][i], ddy = m.y - st[f.y][i];
        ddx -= L * std::rint(ddx / L);
        ddy -= L * std::rint(ddy / L);
        const double ow = st[f.mass][i] / st[f.rho][i] * w.value(std::hypot(ddx, ddy));
        s += ow;
        sx += ow * st[f.vx][i];
        sy += ow * st[f.vy][i];
      }
      const double slip = std::hypot(sx / s, sy / s) / sc_.U;
      res.max_slip = std::max(res.max_slip, slip);
      sum2 += slip * slip;
    }
    res.rms_slip = std::sqrt(sum2 / double(surface.points.size()));
    res.mean_u = sim_->monitor().momentum.x / sim_->monitor().mass;
    res.drag = sim_->bodies()[0].force.x;
    return res;
  }
  StreamResult report(const char* tag) const {
    const StreamResult r = measure();
    std::printf("[ib] %s: fixed body in a stream, L = %.3g m, %d sweep(s), t = %.3f s (%lld steps): marker slip max "
                "%.3e, rms %.3e of U (engine, last corrector stage: %.3e); mean fluid u = %.4f U, drag %.3e N/m\n",
                tag, sc_.L, sc_.sweeps, sim_->time(), static_cast<long long>(sim_->steps()), r.max_slip, r.rms_slip,
                sim_->immersed_boundary().last_stage_slip().max / sc_.U, r.mean_u / sc_.U, r.drag);
    std::fflush(stdout);
    return r;
  }

 private:
  StreamCase sc_;
  std::unique_ptr<Simulation> sim_;
};

TEST_CASE("ib-explore: fixed body in a stream, slip against time", "[.ib-explore]") {
  for (const double L : {0.01, 0.02}) {
    for (const int sweeps : {1, 3}) {
      StreamCase sc;
      sc.L = L;
      sc.sweeps = sweeps;
      Stream s(sc);
      for (const double t : {0.02, 0.05, 0.1, 0.2, 0.3, 0.5}) {
        s.sim().run_until(t);
        s.report("explore");
      }
    }
  }
}

// The slip against resolution and marker placement: IB_EXPLORE_DX (spacings per radius, default
// 5), IB_EXPLORE_RETRACTION [dx] (default 0), IB_EXPLORE_SPACING (marker spacing [dx], default 1),
// 1 and 3 sweeps, reported from t = 0.1 to 0.5 s.
TEST_CASE("ib-explore: fixed body in a stream, slip against resolution", "[.ib-explore-dx]") {
  const char* n = std::getenv("IB_EXPLORE_DX");
  const char* r = std::getenv("IB_EXPLORE_RETRACTION");
  const char* m = std::getenv("IB_EXPLORE_SPACING");
  for (const int sweeps : {1, 3}) {
    StreamCase sc;
    sc.L = 0.02;
    sc.dx = sc.radius / (n ? std::atof(n) : 5.0);
    sc.retraction = r ? std::atof(r) : 0.0;
    sc.spacing = m ? std::atof(m) : 1.0;
    sc.sweeps = sweeps;
    Stream s(sc);
    std::printf("[ib] explore: R / dx = %.3g, retraction %.3g dx, marker spacing %.3g dx\n", sc.radius / sc.dx,
                sc.retraction, sc.spacing);
    for (const double t : {0.1, 0.2, 0.3, 0.4, 0.5}) {
      s.sim().run_until(t);
      s.report("explore-dx");
    }
  }
}

// The stream case: L = 16 R (blockage 2R / L = 1/8), U = 0.01 m/s, Re = U 2R / nu = 2.5, Mach 0.04,
// dx0 = 2.5e-4 m (5 spacings per radius), markers retracted by 0.75 dx0 (the scenarios' default).
// "Developed": t = 0.3 s is about 2 R^2 / nu (the viscous time of the body scale) and 2.4 R / U;
// the drag has then fallen to the quasi-steady level of a periodic array (Hasimoto's Stokes drag at
// the mean speed, 7e-4 N/m, measured 9.4e-4 at 0.3 s and 6.5e-4 at 0.5 s); the mean stream
// slows to 0.87 U by 0.3 s (nothing drives it). Measured with [.ib-explore-dx], max slip at
// t = 0.3 / 0.4 / 0.5 s:
//   1 sweep, markers dx0 apart:     1.29 / 1.26 / 1.41 % of U (R / dx0 = 10: 1.27 / 1.20 / 1.08 %);
//   3 sweeps, markers dx0 apart:    0.35 / 0.39 / 0.46 %       (R / dx0 = 10: 0.30 % at 0.3 s);
//   1 sweep, markers 0.5 dx0 apart: 0.25 / 0.35 / 0.41 %.
// The single sweep leaves about 1.3 % at either resolution: one sweep changes the marker velocity by
// M (V^d - V*) with M_lk = sum_j c_lj c_kj, whose row sums are well below 1 for markers dx0 apart,
// and the acoustic response of the fluid undoes a fixed fraction of each correction, so the residual
// does not shrink with dt. Denser markers (larger row sums) or more sweeps reach 1 %; both are
// checked against it, and the paper's placement is held to its measured level with a margin.
TEST_CASE("ib: a fixed body in a uniform stream: no-slip at the markers, 1 and 3 sweeps", "[ib][long]") {
  Stopwatch clock;
  struct Config {
    int sweeps;
    double spacing;
  };
  const Config configs[] = {{1, 1.0}, {3, 1.0}, {1, 0.5}};
  StreamResult r[3];
  for (int o = 0; o < 3; ++o) {
    StreamCase sc;
    sc.L = 0.02;
    sc.sweeps = configs[o].sweeps;
    sc.spacing = configs[o].spacing;
    sc.retraction = 0.75;
    Stream s(sc);
    s.sim().run_until(0.3);
    r[o] = s.report("test");
  }
  std::printf("[ib] fixed body in a stream, t = 0.3 s: marker slip max %.2f %% of U with 1 sweep, %.2f %% with 3 sweeps "
              "(markers dx0 apart), %.2f %% with 1 sweep and markers 0.5 dx0 apart; %.1f s\n",
              100 * r[0].max_slip, 100 * r[1].max_slip, 100 * r[2].max_slip, clock.seconds());
  std::fflush(stdout);
  CHECK(r[1].max_slip < 0.01);            // 3 sweeps: within 1 % of U
  CHECK(r[2].max_slip < 0.01);            // 1 sweep, denser markers: within 1 % of U
  CHECK(r[0].max_slip < 0.02);            // 1 sweep, markers dx0 apart: measured 1.29 %
  CHECK(r[1].max_slip < 0.5 * r[0].max_slip);
}

// ---- the scenario binaries with --method ib ---------------------------------------------------

// A fresh directory, removed with everything in it afterwards.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    path_ = fs::temp_directory_path() / ("ibsph_" + tag + "_" + std::to_string(std::random_device{}()));
    fs::remove_all(path_);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// One body record of bodies.npy.
struct BodyRecord {
  double t, x, y, vx, vy, omega;
};

// Runs a scenario binary into `dir` and reads back bodies.npy (through numpy, like test_npy.cpp).
std::vector<BodyRecord> run_scenario(const std::string& binary, const std::string& args, const TempDir& dir) {
  const std::string python = IBSPH_PYTHON;
  if (python.empty()) FAIL("numpy is required to read bodies.npy: configure with -DIBSPH_PYTHON=<python3 with numpy>");
  const fs::path exe = fs::path(IBSPH_BINARY_DIR) / "bin" / binary;
  REQUIRE(fs::exists(exe));
  std::string command = "'";
  command += exe.string();
  command += "' ";
  command += args;
  command += " --threads 1 --quiet --out '";
  command += dir.path().string();
  command += "'";
  INFO(command);
  REQUIRE(std::system(command.c_str()) == 0);
  // run.json records the method and its options.
  std::ifstream run_json(dir.path() / "run.json");
  const std::string run((std::istreambuf_iterator<char>(run_json)), std::istreambuf_iterator<char>());
  CHECK(run.find("\"method\": \"ib\"") != std::string::npos);
  CHECK(run.find("\"sweeps\"") != std::string::npos);
  CHECK(run.find("\"status\": \"completed\"") != std::string::npos);
  const fs::path table = dir.path() / "bodies.txt";
  const std::string script = "import numpy as np; b = np.load('" + (dir.path() / "bodies.npy").string() +
                             "'); np.savetxt('" + table.string() +
                             "', np.column_stack([b[k] for k in ('t', 'x', 'y', 'vx', 'vy', 'omega')]), fmt='%.17g')";
  std::string convert = "'";  // built by appending: GCC 12 warns falsely (-Wrestrict) on "..." + std::string&&
  convert += python;
  convert += "' -c \"";
  convert += script;
  convert += "\"";
  REQUIRE(std::system(convert.c_str()) == 0);
  std::ifstream in(table);
  std::vector<BodyRecord> rows;
  BodyRecord r{};
  while (in >> r.t >> r.x >> r.y >> r.vx >> r.vy >> r.omega) rows.push_back(r);
  REQUIRE(rows.size() > 2);
  return rows;
}

// Linear interpolation of a record column at time t.
template <class Get>
double at_time(const std::vector<BodyRecord>& rows, double t, Get get) {
  for (std::size_t k = 1; k < rows.size(); ++k) {
    if (rows[k].t >= t) {
      const double s = (t - rows[k - 1].t) / (rows[k].t - rows[k - 1].t);
      return (1 - s) * get(rows[k - 1]) + s * get(rows[k]);
    }
  }
  return get(rows.back());
}

// Bound from a measured study (falling_cylinder --method ib, 1 sweep, t <= 0.1 s). With the
// markers on the surface (--ib-retraction 0, the paper's placement) the body falls slower than the
// reference at every point, by 22, 21, 17 % at t = 0.012, 0.022, 0.043 s with dx0 = 2.5e-4 m and by
// 12-16 % at dx0 = 1.67e-4 m: about first order in dx0, the signature of the diffuse interface (the
// forcing spreads over the kernel support h = 2.6 dx0 on both sides of the markers, so the body acts
// larger than R). Retracting the markers compensates it: 0.5 dx0 gives 6-11 % slow, 1 dx0 2-8 % fast,
// 0.75 dx0 (the default) +4.3, +3.6, -0.9, +0.7, -0.2, -0.1 % at the six points to 0.1 s here, and
// -2.1 % at 0.1 s at dx0 = 1e-4 m (docs/validation/falling_cylinder.md §1.3). The bound is the coarse error with a margin of 40 %
// for round-off-level changes in the solver: 6 %.
TEST_CASE("ib: falling cylinder, coarse, against Glowinski et al. 2001", "[ib][scenario][long]") {
  Stopwatch clock;
  const TempDir dir("fc_ib");
  const auto rows = run_scenario("falling_cylinder", "--method ib --dx 2.5e-4 --t-end 0.1 --output-interval 0.002", dir);
  // Reference points of scenarios/falling_cylinder/reference_glowinski2001_v.csv up to 0.1 s.
  const double ref_t[] = {0.011531476044331385, 0.02195991699240965, 0.04289518716951818, 0.06385285399832724,
                          0.07668893500421692, 0.09770539304373999};
  const double ref_v[] = {-0.010165210301059976, -0.01675045580685686, -0.02591138624775595, -0.033926727954170836,
                          -0.0373611845029168, -0.04236935578131068};
  double worst = 0;
  for (std::size_t k = 0; k < std::size(ref_t); ++k) {
    const double v = at_time(rows, ref_t[k], [](const BodyRecord& r) { return r.vy; });
    const double rel = (v - ref_v[k]) / std::abs(ref_v[k]);
    std::printf("[ib] falling cylinder, ib, dx0 = 2.5e-4 m: t = %.4f s  v = %+.5f m/s  ref %+.5f  (v - ref)/|ref| = %+.4f\n",
                ref_t[k], v, ref_v[k], rel);
    worst = std::max(worst, std::abs(rel));
  }
  const auto& last = rows.back();
  std::printf("[ib] falling cylinder, ib, coarse to t = %.3f s: worst deviation %.3f, |x - x0| = %.2e m, |omega| = %.2e "
              "rad/s; %.1f s\n",
              last.t, worst, std::abs(last.x - 0.01), std::abs(last.omega), clock.seconds());
  std::fflush(stdout);
  CHECK(worst < 0.06);
  CHECK(std::abs(last.x - 0.01) < 1e-6);  // the symmetric set-up keeps the body on the axis
}

// Bounds from the physics, checked at t = 0.75-1.0 s, after about 3 viscous times R^2 / nu = 0.31 s
// of the body: a free neutrally buoyant cylinder in simple shear translates with the fluid at its
// centre height and spins at half the shear rate (-1 rad/s here); its height follows Feng (2002),
// whose first point is at 0.767 s. Measured (1 sweep, dx0 = 2.5e-4 m, markers retracted by
// 0.75 dx0, the default): vx 2.1 % above the local fluid speed, omega = -0.915 rad/s (8.5 % below
// half the shear rate; the direct method gives -1.00 to -1.06 at this resolution: the diffuse
// interface), y/H 0.0010 below Feng at 0.767 s. (Markers on the surface: +3.9 %, -0.87 rad/s,
// -0.0027 H.) Bounds: vx within 10 % of the local fluid speed, omega within 20 % of -1 rad/s, y
// within 0.005 H of Feng (the digitisation error of the reference, a few % of its 0.25 H axis).
TEST_CASE("ib: Couette migration, coarse, early spin and translation", "[ib][scenario][long]") {
  Stopwatch clock;
  const TempDir dir("couette_ib");
  const double H = 0.01, wall_speed = 0.01;
  const auto rows = run_scenario("couette_migration", "--method ib --dx 2.5e-4 --t-end 1.0 --output-interval 0.01", dir);
  // Averages over t = 0.75-1.0 s.
  double vx = 0, u_local = 0, omega = 0;
  int count = 0;
  for (const auto& r : rows) {
    if (r.t < 0.75) continue;
    vx += r.vx;
    u_local += wall_speed * (2 * r.y / H - 1);  // the linear Couette profile at the centre
    omega += r.omega;
    ++count;
  }
  REQUIRE(count > 10);
  vx /= count;
  u_local /= count;
  omega /= count;
  const double feng_t = 0.7669473892796965, feng_y = 0.007496074507084119;
  const double y = at_time(rows, feng_t, [](const BodyRecord& r) { return r.y; });
  std::printf("[ib] Couette, ib, dx0 = 2.5e-4 m, t = 0.75-1.0 s: vx = %.5f m/s (fluid at the centre %.5f, %+.2f %%), "
              "omega = %.4f rad/s (half the shear rate: -1); y/H = %.5f at t = %.3f s (Feng %.5f, %+.4f H); %.1f s\n",
              vx, u_local, 100 * (vx / u_local - 1), omega, y / H, feng_t, feng_y / H, (y - feng_y) / H, clock.seconds());
  std::fflush(stdout);
  CHECK(std::abs(vx / u_local - 1) < 0.1);
  CHECK(std::abs(omega + 1) < 0.2);
  CHECK(std::abs(y - feng_y) / H < 0.005);
}

}  // namespace
