// Tests of the SPH operator passes: renormalisation tensors B, Bh (paper eqs. 5, 7),
// first derivatives (eq. 4, eq. 9, G of docs/method.md §5.2) and second derivatives (eqs. 6, 10):
//   * exactness: linear fields (gradient, divergence, G) and quadratic fields (Laplacians) to
//     1e-9 relative on jittered lattices with random volumes, at interior points, next to a wall
//     (one-sided support), in box corners, and across a periodic seam;
//   * convergence for sin(2 pi x / L) cos(2 pi y / L) at three resolutions;
//   * SIMD and scalar loops agree on a 1e5-particle cloud, for every pass;
//   * the singular / ill-conditioned fallbacks give flags and finite values.
// One file of about 860 lines: every case runs on the same jittered, walled and periodic clouds
// and the same brute-force evaluation of eqs. 4-10 defined at its top, which split files would
// each have to include and keep in step.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <vector>

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include "engine/aligned.hpp"
#include "engine/neighbour_search.hpp"
#include "engine/particle_store.hpp"
#include "kernels/derivatives.hpp"
#include "kernels/pair_distance.hpp"
#include "kernels/renormalised_velocity_derivatives.hpp"
#include "kernels/renormalisation.hpp"

namespace {

using namespace ibsph;
using namespace ibsph::kernels;
using Field = aligned_vector<double>;

struct LatticeSpec {
  int nx = 40, ny = 40;
  double dx = 1.0 / 40;
  bool periodic_x = false, periodic_y = false;
  double jitter = 0.25;      // +- jitter * dx, uniform, per coordinate
  double volume_spread = 0.1;  // volumes dx^2 (1 +- spread), uniform
  uint64_t seed = 1;
  std::vector<std::array<double, 2>> extra;  // additional particles (fallback cases)
};

// A jittered lattice of (i + 1/2, k + 1/2) dx points in [0, nx dx) x [0, ny dx), sorted, with its
// neighbour blocks (radius = the kernel support h = 2.6 dx) and random volumes.
struct Cloud {
  LatticeSpec spec;
  ParticleStore store;
  CoreFields f;
  NeighbourSearch search;
  WendlandQuintic kernel;
  int32_t n = 0;
  Field volume;

  static SearchDomain domain_of(const LatticeSpec& s) {
    SearchDomain d;
    d.x_min = 0;
    d.x_max = s.nx * s.dx;
    d.y_min = 0;
    d.y_max = s.ny * s.dx;
    d.periodic_x = s.periodic_x;
    d.periodic_y = s.periodic_y;
    return d;
  }

  explicit Cloud(const LatticeSpec& s)
      : spec(s),
        f(CoreFields::register_in(store)),
        search(domain_of(s), support_over_spacing * s.dx),
        kernel(WendlandQuintic::for_spacing(s.dx)) {
    std::mt19937_64 rng(s.seed);
    std::uniform_real_distribution<double> jit(-s.jitter * s.dx, s.jitter * s.dx);
    std::uniform_real_distribution<double> vol(1.0 - s.volume_spread, 1.0 + s.volume_spread);
    n = s.nx * s.ny + int32_t(s.extra.size());
    store.resize(n);
    auto x = store[f.x];
    auto y = store[f.y];
    int32_t k = 0;
    for (int iy = 0; iy < s.ny; ++iy) {
      for (int ix = 0; ix < s.nx; ++ix, ++k) {
        x[k] = (ix + 0.5) * s.dx + jit(rng);
        y[k] = (iy + 0.5) * s.dx + jit(rng);
      }
    }
    for (const auto& e : s.extra) {
      x[k] = e[0];
      y[k] = e[1];
      ++k;
    }
    search.sort(store, f.x, f.y);
    search.build(store, f.x, f.y);
    volume.assign(std::size_t(store.padded_size()), 0.0);
    for (int32_t i = 0; i < n; ++i) volume[std::size_t(i)] = s.dx * s.dx * vol(rng);
  }

  [[nodiscard]] Field field(double fill = 0.0) const { return Field(std::size_t(store.padded_size()), fill); }
  [[nodiscard]] std::span<const double> x() const { return store[f.x]; }
  [[nodiscard]] std::span<const double> y() const { return store[f.y]; }
  [[nodiscard]] PairContext ctx() const {
    return PairContext{search.blocks(), search.periodic_box(), kernel, x(), y(), volume};
  }
  [[nodiscard]] BlockRange all() const { return BlockRange{0, search.blocks().n_blocks()}; }
  [[nodiscard]] double lx() const { return spec.nx * spec.dx; }
  [[nodiscard]] double ly() const { return spec.ny * spec.dx; }
  [[nodiscard]] double h() const { return kernel.h; }
};

struct Tensors {
  Field bxx, bxy, byy, bhxx, bhxy, bhyy;
  aligned_vector<uint8_t> flags;
  explicit Tensors(const Cloud& c)
      : bxx(c.field()), bxy(c.field()), byy(c.field()), bhxx(c.field()), bhxy(c.field()), bhyy(c.field()),
        flags(std::size_t(c.store.padded_size()), 0) {}
  RenormalisationOut out() { return {{bxx, bxy, byy}, {bhxx, bhxy, bhyy}, flags}; }
  [[nodiscard]] SymTensorIn b() const { return {bxx, bxy, byy}; }
  [[nodiscard]] SymTensorIn bh() const { return {bhxx, bhxy, bhyy}; }
};

Tensors renormalise(const Cloud& c, LoopKind loop = LoopKind::simd, const RenormalisationParams& params = {}) {
  Tensors t(c);
  renormalisation(c.ctx(), t.out(), c.all(), params, loop);
  return t;
}

// Which particles a test looks at.
using Selector = std::function<bool(double x, double y)>;

std::vector<int32_t> select_points(const Cloud& c, const Selector& keep) {
  std::vector<int32_t> out;
  for (int32_t i = 0; i < c.spec.nx * c.spec.ny + int32_t(c.spec.extra.size()); ++i) {
    if (i < c.n && keep(c.x()[std::size_t(i)], c.y()[std::size_t(i)])) out.push_back(i);
  }
  return out;
}

// Coordinates in which the test polynomials are written. Across a periodic seam at x = 0 the
// unwrapped coordinate x' = x (x < L/2) or x - L (x >= L/2) is continuous for every point
// within L/2 - (max offset) of the seam, so a polynomial in x' is a polynomial in the minimum
// image r_ij for the test points near the seam. Coordinates are centred so the fields are O(1).
struct Coordinates {
  double lx_periodic = 0;  // 0: not periodic
  double cx = 0, cy = 0;
  [[nodiscard]] double X(double x) const {
    if (lx_periodic > 0 && x >= 0.5 * lx_periodic) x -= lx_periodic;
    return x - cx;
  }
  [[nodiscard]] double Y(double y) const { return y - cy; }
};

struct Linear {
  double c, gx, gy;
  [[nodiscard]] double operator()(double X, double Y) const { return c + gx * X + gy * Y; }
};
struct Quadratic {
  double c, gx, gy, hxx, hxy, hyy;
  [[nodiscard]] double operator()(double X, double Y) const {
    return c + gx * X + gy * Y + 0.5 * (hxx * X * X + 2 * hxy * X * Y + hyy * Y * Y);
  }
  [[nodiscard]] double laplacian() const { return hxx + hyy; }
  [[nodiscard]] double scale() const {  // |H|_F: the relative errors are relative to this
    return std::sqrt(hxx * hxx + 2 * hxy * hxy + hyy * hyy);
  }
};

template <class Poly>
Field sample(const Cloud& c, const Coordinates& co, const Poly& p) {
  Field u = c.field();
  for (int32_t i = 0; i < c.n; ++i) u[std::size_t(i)] = p(co.X(c.x()[std::size_t(i)]), co.Y(c.y()[std::size_t(i)]));
  return u;
}

struct ExactnessErrors {
  double gradient = 0, vector_gradient = 0, divergence = 0, pressure_gradient = 0;
  double laplacian = 0, vector_laplacian = 0, pressure_laplacian = 0;
  int points = 0;
  int flagged = 0;
  std::string str() const {
    std::ostringstream s;
    s << points << " points: grad " << gradient << ", vector grad " << vector_gradient << ", div " << divergence
      << ", G " << pressure_gradient << ", lap " << laplacian << ", vector lap " << vector_laplacian
      << ", eq.10 lap " << pressure_laplacian << " (flagged " << flagged << ")";
    return s.str();
  }
};

// Max relative errors of every pass on random linear / quadratic fields at the selected points.
ExactnessErrors exactness(const Cloud& c, const Coordinates& co, const std::vector<int32_t>& points, uint64_t seed,
                          const RenormalisationParams& params = {}) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coef(-1.0, 1.0);
  auto lin = [&] { return Linear{coef(rng), coef(rng), coef(rng)}; };
  auto quad = [&] {
    return Quadratic{coef(rng), coef(rng), coef(rng), coef(rng) + 1.5, coef(rng), coef(rng) + 1.0};
  };
  const PairContext ctx = c.ctx();
  const BlockRange all = c.all();
  const Tensors t = renormalise(c, LoopKind::simd, params);
  ExactnessErrors e;
  e.points = int(points.size());
  constexpr uint8_t fallback = renormalisation_flags::b_singular | renormalisation_flags::bh_fallback;
  for (int32_t i : points) e.flagged += (t.flags[std::size_t(i)] & fallback) != 0;

  // Linear scalar: gradient.
  {
    const Linear p = lin();
    const Field u = sample(c, co, p);
    Field gx = c.field(), gy = c.field();
    gradient(ctx, t.b(), u, {gx, gy}, all);
    const double s = std::hypot(p.gx, p.gy);
    for (int32_t i : points) e.gradient = std::max(e.gradient, std::hypot(gx[i] - p.gx, gy[i] - p.gy) / s);
  }
  // Linear vector: vector gradient and divergence.
  {
    const Linear px = lin(), py = lin();
    const Field ux = sample(c, co, px), uy = sample(c, co, py);
    Field a = c.field(), b = c.field(), cc = c.field(), d = c.field(), div = c.field();
    vector_gradient(ctx, t.b(), {ux, uy}, {a, b, cc, d}, all);
    divergence(ctx, t.b(), {ux, uy}, div, all);
    const double s = std::sqrt(px.gx * px.gx + px.gy * px.gy + py.gx * py.gx + py.gy * py.gy);
    for (int32_t i : points) {
      const double err = std::sqrt(std::pow(a[i] - px.gx, 2) + std::pow(b[i] - px.gy, 2) + std::pow(cc[i] - py.gx, 2) +
                                   std::pow(d[i] - py.gy, 2));
      e.vector_gradient = std::max(e.vector_gradient, err / s);
      e.divergence = std::max(e.divergence, std::abs(div[i] - (px.gx + py.gy)) / s);
    }
  }
  // G = <grad P / rho> with a uniform density (exact then: G = grad P / rho0).
  {
    const double rho0 = 998.0;
    const Linear pp{1e5 * coef(rng), 1e3 * coef(rng), 1e3 * coef(rng)};
    const Field p = sample(c, co, pp);
    const Field rho = c.field(rho0);
    Field gx = c.field(), gy = c.field();
    pressure_gradient(ctx, t.b(), {p, rho}, {gx, gy}, all);
    const double s = std::hypot(pp.gx, pp.gy) / rho0;
    for (int32_t i : points) {
      e.pressure_gradient = std::max(e.pressure_gradient, std::hypot(gx[i] - pp.gx / rho0, gy[i] - pp.gy / rho0) / s);
    }
  }
  // Quadratic scalar: Laplacian (eq. 6) with the eq. 4 gradient as input.
  {
    const Quadratic p = quad();
    const Field u = sample(c, co, p);
    Field gx = c.field(), gy = c.field(), lap = c.field();
    gradient(ctx, t.b(), u, {gx, gy}, all);
    laplacian(ctx, t.bh(), u, VectorIn{gx, gy}, lap, all);
    for (int32_t i : points) e.laplacian = std::max(e.laplacian, std::abs(lap[i] - p.laplacian()) / p.scale());
  }
  // Quadratic vector: vector Laplacian with the vector gradient.
  {
    const Quadratic px = quad(), py = quad();
    const Field ux = sample(c, co, px), uy = sample(c, co, py);
    Field a = c.field(), b = c.field(), cc = c.field(), d = c.field(), lx = c.field(), ly = c.field();
    vector_gradient(ctx, t.b(), {ux, uy}, {a, b, cc, d}, all);
    vector_laplacian(ctx, t.bh(), {ux, uy}, VectorGradientIn{a, b, cc, d}, {lx, ly}, all);
    const double s = std::max(px.scale(), py.scale());
    for (int32_t i : points) {
      e.vector_laplacian =
          std::max(e.vector_laplacian, std::hypot(lx[i] - px.laplacian(), ly[i] - py.laplacian()) / s);
    }
  }
  // Eq. 10 with a uniform density: exact Laplacian of P / rho0 given G from pressure_gradient.
  {
    const double rho0 = 1002.0;
    Quadratic pp = quad();
    pp.c *= 1e3;
    pp.gx *= 1e3;
    pp.gy *= 1e3;
    pp.hxx *= 1e3;
    pp.hxy *= 1e3;
    pp.hyy *= 1e3;
    const Field p = sample(c, co, pp);
    const Field rho = c.field(rho0);
    Field gx = c.field(), gy = c.field(), out = c.field();
    pressure_gradient(ctx, t.b(), {p, rho}, {gx, gy}, all);
    pressure_laplacian(ctx, t.bh(), {p, rho}, VectorIn{gx, gy}, out, all);
    for (int32_t i : points) {
      e.pressure_laplacian =
          std::max(e.pressure_laplacian, std::abs(out[i] - pp.laplacian() / rho0) / (pp.scale() / rho0));
    }
  }
  return e;
}

void require_exact(const ExactnessErrors& e, double tol) {
  REQUIRE(e.points > 0);
  CHECK(e.flagged == 0);
  CHECK(e.gradient < tol);
  CHECK(e.vector_gradient < tol);
  CHECK(e.divergence < tol);
  CHECK(e.pressure_gradient < tol);
  CHECK(e.laplacian < tol);
  CHECK(e.vector_laplacian < tol);
  CHECK(e.pressure_laplacian < tol);
}

// Distance of a point to the nearest non-periodic edge of the cloud's box.
double edge_distance(const Cloud& c, double x, double y) {
  double d = std::numeric_limits<double>::infinity();
  if (!c.spec.periodic_x) d = std::min({d, x, c.lx() - x});
  if (!c.spec.periodic_y) d = std::min({d, y, c.ly() - y});
  return d;
}

// The eq. 7 fallback switched off: shows the scheme itself, wherever the system is regular.
RenormalisationParams no_fallback() {
  RenormalisationParams p;
  p.b_max_condition = std::numeric_limits<double>::infinity();
  p.bh_max_condition = std::numeric_limits<double>::infinity();
  return p;
}

// Largest kappa_inf of the eq. 7 system over the selected particles, to the factor 1.01: the
// smallest threshold that flags none of them (bisection on bh_max_condition).
double largest_bh_condition(const Cloud& c, const std::vector<int32_t>& points) {
  double lo = 1.0, hi = 1e12;
  while (hi > 1.01 * lo) {
    RenormalisationParams p;
    p.bh_max_condition = std::sqrt(lo * hi);
    const Tensors t = renormalise(c, LoopKind::simd, p);
    bool any = false;
    for (int32_t i : points) any = any || (t.flags[std::size_t(i)] & renormalisation_flags::bh_fallback);
    (any ? lo : hi) = p.bh_max_condition;
  }
  return hi;
}

}  // namespace

// Exact for linear (first derivatives) and quadratic (second derivatives) fields, docs/method.md §3.1, §4.1.
// Tolerance 1e-9 relative: the schemes are exact in exact arithmetic; the round-off of the
// Laplacian is about eps |u| / dx^2 times the conditioning of eq. 7, 1e-13 to 1e-11 here.
// The box is closed, so its edges are wall cuts (particles only at y >= 0 at the bottom):
//   * "near-wall rows": the rows at distance dx..3 dx from a wall, whose supports (h = 2.6 dx)
//     are cut: exact with the default thresholds, nothing flagged;
//   * "outermost row" (distance < dx, where a wall's own particle layer sits): the eq. 7 system
//     is ill-conditioned there (kappa 1e2-3e4), the default sends part of it to the fallback;
//     with the fallback off the scheme is still exact there;
//   * corners (both distances < 3 dx), the same two ways.
TEST_CASE("operators: exact for linear and quadratic fields, interior, walls, corners", "[operators]") {
  LatticeSpec s;  // 40 x 40, closed box [0, 1]^2
  s.seed = 11;
  const Cloud c(s);
  const double h = c.h(), dx = s.dx;
  const Coordinates co{0.0, 0.5, 0.5};
  const auto interior = select_points(c, [&](double x, double y) { return edge_distance(c, x, y) > h; });
  const auto near_wall = select_points(c, [&](double x, double y) {
    return y >= dx && y < 3 * dx && x > h && x < c.lx() - h;
  });
  const auto outer_row = select_points(c, [&](double x, double y) { return y < dx && x > h && x < c.lx() - h; });
  auto in_corner = [&](double x, double y) {
    return (x < 3 * dx || x > c.lx() - 3 * dx) && (y < 3 * dx || y > c.ly() - 3 * dx);
  };
  const auto corner_inner = select_points(c, [&](double x, double y) {
    return in_corner(x, y) && edge_distance(c, x, y) >= dx;
  });
  const auto corner_all = select_points(c, in_corner);
  const auto interior_e = exactness(c, co, interior, 101);
  const auto near_wall_e = exactness(c, co, near_wall, 102);
  const auto outer_e = exactness(c, co, outer_row, 103, no_fallback());
  const auto outer_default = exactness(c, co, outer_row, 103);
  const auto corner_inner_e = exactness(c, co, corner_inner, 104);
  const auto corner_all_e = exactness(c, co, corner_all, 105, no_fallback());
  WARN("exactness (max relative errors), interior: " << interior_e.str());
  WARN("exactness, near-wall rows (distance dx..3dx): " << near_wall_e.str());
  WARN("exactness, outermost row, fallback off: " << outer_e.str() << "; default thresholds flag "
                                                  << outer_default.flagged << " of them");
  WARN("exactness, corners without the outermost row: " << corner_inner_e.str());
  WARN("exactness, corners including the outermost row, fallback off: " << corner_all_e.str());
  require_exact(interior_e, 1e-9);
  require_exact(near_wall_e, 1e-9);
  require_exact(outer_e, 1e-9);
  require_exact(corner_inner_e, 1e-9);
  require_exact(corner_all_e, 1e-9);
}

TEST_CASE("operators: exact across a periodic seam", "[operators]") {
  LatticeSpec s;
  s.nx = 48;
  s.ny = 24;
  s.periodic_x = true;
  s.seed = 12;
  const Cloud c(s);
  const double h = c.h(), dx = s.dx;
  const Coordinates co{c.lx(), 0.0, 0.3};
  auto at_seam = [&](double x) { return x < h || x > c.lx() - h; };
  // Within h of the seam x = 0 = L, on both sides, away from the closed walls in y...
  const auto seam = select_points(c, [&](double x, double y) { return at_seam(x) && y > h && y < c.ly() - h; });
  // ... and where the seam meets the walls (near-wall rows with the defaults, all rows without
  // the fallback).
  const auto seam_wall = select_points(c, [&](double x, double y) {
    return at_seam(x) && edge_distance(c, x, y) >= dx && edge_distance(c, x, y) < 3 * dx;
  });
  const auto seam_outer = select_points(c, [&](double x, double y) { return at_seam(x) && edge_distance(c, x, y) < dx; });
  const auto seam_e = exactness(c, co, seam, 201);
  const auto seam_wall_e = exactness(c, co, seam_wall, 202);
  const auto seam_outer_e = exactness(c, co, seam_outer, 203, no_fallback());
  WARN("exactness, periodic seam: " << seam_e.str());
  WARN("exactness, periodic seam, near-wall rows: " << seam_wall_e.str());
  WARN("exactness, periodic seam, outermost rows, fallback off: " << seam_outer_e.str());
  require_exact(seam_e, 1e-9);
  require_exact(seam_wall_e, 1e-9);
  require_exact(seam_outer_e, 1e-9);
}

// The default thresholds must leave every particle but the outermost row on the exact path with
// margin: with thresholds 100x stricter than the defaults nothing is flagged there. Reports the
// measured condition numbers.
TEST_CASE("operators: renormalisation thresholds have margin on lattices with walls", "[operators]") {
  LatticeSpec s;
  s.nx = 60;
  s.ny = 60;
  s.dx = 1.0 / 60;
  s.seed = 13;
  const Cloud c(s);
  const RenormalisationParams defaults;
  RenormalisationParams strict;
  strict.b_max_condition = defaults.b_max_condition / 100;
  strict.bh_max_condition = defaults.bh_max_condition / 100;
  const auto inner = select_points(c, [&](double x, double y) { return edge_distance(c, x, y) >= s.dx; });
  const auto outer = select_points(c, [&](double x, double y) { return edge_distance(c, x, y) < s.dx; });
  const Tensors t = renormalise(c, LoopKind::simd, strict);
  const Tensors td = renormalise(c);
  int flagged_inner = 0, flagged_outer = 0, indefinite_outer = 0, indefinite_inner = 0;
  for (int32_t i : inner) {
    flagged_inner += t.flags[std::size_t(i)] != 0;
    indefinite_inner += (td.flags[std::size_t(i)] & renormalisation_flags::bh_indefinite) != 0;
  }
  for (int32_t i : outer) {
    flagged_outer += (td.flags[std::size_t(i)] & renormalisation_flags::bh_fallback) != 0;
    indefinite_outer += (td.flags[std::size_t(i)] & renormalisation_flags::bh_indefinite) != 0;
  }
  CHECK(flagged_inner == 0);
  CHECK(indefinite_inner == 0);
  // bh_require_positive: every indefinite exact-path Bh goes to the (positive) fallback.
  RenormalisationParams positive;
  positive.bh_require_positive = true;
  const Tensors tp = renormalise(c, LoopKind::simd, positive);
  int positive_fallbacks = 0;
  for (int32_t i = 0; i < c.n; ++i) {
    const uint8_t fl = tp.flags[std::size_t(i)];
    if (fl & renormalisation_flags::bh_indefinite) CHECK((fl & renormalisation_flags::bh_fallback) != 0);
    positive_fallbacks += (fl & renormalisation_flags::bh_fallback) != 0;
    const double a = tp.bhxx[std::size_t(i)], b = tp.bhxy[std::size_t(i)], d = tp.bhyy[std::size_t(i)];
    INFO("particle " << i << " flags " << int(fl) << " Bh " << a << " " << b << " " << d);
    CHECK((a > 0 && a * d - b * b > 0));
  }
  CHECK(positive_fallbacks == indefinite_outer + flagged_outer);
  WARN("60x60 closed box: largest kappa_inf of eq. 7, all but the outermost row: " << largest_bh_condition(c, inner)
       << ", outermost row: " << largest_bh_condition(c, outer) << "; with the defaults the outermost row has "
       << flagged_outer << " of " << outer.size() << " on the fallback and " << indefinite_outer
       << " with an indefinite exact-path Bh");
}

TEST_CASE("operators: singular and ill-conditioned supports fall back without NaN", "[operators]") {
  LatticeSpec s;
  s.nx = 20;
  s.ny = 20;
  s.dx = 0.05;
  s.seed = 14;
  // Outside the lattice's reach (more than h = 0.13 from it and from each other):
  s.extra = {{-1.0, -1.0},                                     // isolated: no neighbour
             {-1.0, 1.0},  {-0.98, 1.0},                        // a pair: one direction
             {2.0, 0.0},   {2.02, 0.0},  {2.04, 0.0}, {2.06, 0.0},  // collinear points
             {2.0, 2.0},   {2.0, 2.0 + 1e-9}};                  // a near-coincident pair
  const Cloud c(s);
  const Tensors t = renormalise(c);
  const Tensors ts = renormalise(c, LoopKind::scalar);
  auto index_of = [&](double x, double y) {
    for (int32_t i = 0; i < c.n; ++i) {
      if (c.x()[std::size_t(i)] == x && c.y()[std::size_t(i)] == y) return i;
    }
    return int32_t(-1);
  };
  using namespace renormalisation_flags;
  const int32_t iso = index_of(-1.0, -1.0);
  REQUIRE(iso >= 0);
  CHECK(t.flags[iso] == (b_singular | bh_fallback));
  CHECK(t.bxx[iso] == 0.0);
  CHECK(t.byy[iso] == 0.0);
  CHECK(t.bhxx[iso] == 0.0);
  CHECK(t.bhyy[iso] == 0.0);
  for (auto xy : std::vector<std::array<double, 2>>{{-1.0, 1.0}, {2.02, 0.0}, {2.0, 2.0}}) {
    const int32_t i = index_of(xy[0], xy[1]);
    REQUIRE(i >= 0);
    CHECK((t.flags[i] & b_singular) != 0);
    CHECK((t.flags[i] & bh_fallback) != 0);
    CHECK(t.bxy[i] == 0.0);
    CHECK(t.bxx[i] == t.byy[i]);
    CHECK(t.bxx[i] > 0.0);    // -(2 / tr A) > 0, A negative semi-definite
    CHECK(t.bhxx[i] == t.bhyy[i]);
    CHECK(t.bhxx[i] > 0.0);  // -2 / min(M_aacc, tr A / 2) > 0 with a neighbour
  }
  for (int32_t i = 0; i < c.n; ++i) {
    REQUIRE(t.flags[i] == ts.flags[i]);
  }
  // Every pass stays finite everywhere (lattice, fallback particles, padding lanes).
  Field u = c.field(), gx = c.field(), gy = c.field(), lap = c.field();
  for (int32_t i = 0; i < c.n; ++i) u[std::size_t(i)] = std::sin(3 * c.x()[std::size_t(i)]) + c.y()[std::size_t(i)];
  const PairContext ctx = c.ctx();
  gradient(ctx, t.b(), u, {gx, gy}, c.all());
  laplacian(ctx, t.bh(), u, VectorIn{gx, gy}, lap, c.all());
  for (std::size_t i = 0; i < u.size(); ++i) {
    REQUIRE(std::isfinite(t.bxx[i]));
    REQUIRE(std::isfinite(t.bxy[i]));
    REQUIRE(std::isfinite(t.byy[i]));
    REQUIRE(std::isfinite(t.bhxx[i]));
    REQUIRE(std::isfinite(t.bhxy[i]));
    REQUIRE(std::isfinite(t.bhyy[i]));
    REQUIRE(std::isfinite(gx[i]));
    REQUIRE(std::isfinite(gy[i]));
    REQUIRE(std::isfinite(lap[i]));
  }
  CHECK(gx[std::size_t(iso)] == 0.0);
  CHECK(lap[std::size_t(iso)] == 0.0);
  // The lattice itself (but its outermost row, see the thresholds test) is on the exact path.
  int lattice_flagged = 0;
  for (int32_t i = 0; i < c.n; ++i) {
    const double x = c.x()[std::size_t(i)], y = c.y()[std::size_t(i)];
    const bool extra = x < -0.5 || x > 1.5;
    if (!extra && edge_distance(c, x, y) >= s.dx) lattice_flagged += t.flags[std::size_t(i)] != 0;
  }
  CHECK(lattice_flagged == 0);
}

// Convergence on a periodic box (no boundary), h / dx fixed = 2.6, jitter +-0.25 dx and random
// volumes +-10 % at every resolution. Theory: eq. 4 is exact for linear fields, so its
// truncation error is the quadratic remainder B.T2:H / 2 = O(h); eq. 6 is exact for quadratics,
// its error is the cubic remainder, also O(h). On a symmetric arrangement these leading terms
// cancel (order 2), but the random jitter and volumes are statistically the same at every
// resolution, so they do not cancel: the expected observed order is 1 (between 1 and 2
// pre-asymptotically). Bound 0.9 = 1 minus a 10 % allowance for the sampling noise of the
// random arrangement.
TEST_CASE("operators: first-order convergence of gradient and Laplacian", "[operators]") {
  const double L = 1.0;
  const double k = 2 * std::numbers::pi / L;
  std::vector<double> err_grad, err_lap, dxs;
  for (int n : {32, 64, 128}) {
    LatticeSpec s;
    s.nx = s.ny = n;
    s.dx = L / n;
    s.periodic_x = s.periodic_y = true;
    s.seed = 300 + uint64_t(n);
    const Cloud c(s);
    const Tensors t = renormalise(c);
    const PairContext ctx = c.ctx();
    Field u = c.field(), gx = c.field(), gy = c.field(), lap = c.field();
    for (int32_t i = 0; i < c.n; ++i) {
      u[std::size_t(i)] = std::sin(k * c.x()[std::size_t(i)]) * std::cos(k * c.y()[std::size_t(i)]);
    }
    gradient(ctx, t.b(), u, {gx, gy}, c.all());
    laplacian(ctx, t.bh(), u, VectorIn{gx, gy}, lap, c.all());
    double eg = 0, ng = 0, el = 0, nl = 0;
    for (int32_t i = 0; i < c.n; ++i) {
      const double x = c.x()[std::size_t(i)], y = c.y()[std::size_t(i)];
      const double ex = k * std::cos(k * x) * std::cos(k * y);
      const double ey = -k * std::sin(k * x) * std::sin(k * y);
      const double el_exact = -2 * k * k * std::sin(k * x) * std::cos(k * y);
      eg += std::pow(gx[i] - ex, 2) + std::pow(gy[i] - ey, 2);
      ng += ex * ex + ey * ey;
      el += std::pow(lap[i] - el_exact, 2);
      nl += el_exact * el_exact;
    }
    err_grad.push_back(std::sqrt(eg / ng));
    err_lap.push_back(std::sqrt(el / nl));
    dxs.push_back(s.dx);
  }
  std::ostringstream msg;
  msg << "convergence (relative L2 errors at N = 32, 64, 128):";
  for (std::size_t r = 0; r < dxs.size(); ++r) msg << "\n  grad " << err_grad[r] << "  lap " << err_lap[r];
  for (std::size_t r = 1; r < dxs.size(); ++r) {
    const double pg = std::log(err_grad[r - 1] / err_grad[r]) / std::log(dxs[r - 1] / dxs[r]);
    const double pl = std::log(err_lap[r - 1] / err_lap[r]) / std::log(dxs[r - 1] / dxs[r]);
    msg << "\n  order " << r << ": grad " << pg << "  lap " << pl;
    CHECK(pg >= 0.9);
    CHECK(pl >= 0.9);
  }
  WARN(msg.str());
}

namespace {

// max |a - b| over real particles divided by max |b|.
double rel_diff(const Field& a, const Field& b, int32_t n) {
  double d = 0, m = 0;
  for (int32_t i = 0; i < n; ++i) {
    d = std::max(d, std::abs(a[std::size_t(i)] - b[std::size_t(i)]));
    m = std::max(m, std::abs(b[std::size_t(i)]));
  }
  return m > 0 ? d / m : d;
}

}  // namespace

// SIMD and scalar loops of every pass agree on a 1e5-particle cloud (closed box, so walls and
// corners are in; plus fallback particles). Metric: max over particles of |simd - scalar|
// divided by the max |scalar| of that output field; tolerance 1e-12 (the two differ only by FMA
// contraction and the order of operations inside the final contractions).
TEST_CASE("operators: SIMD and scalar loops agree on 1e5 particles", "[operators]") {
  LatticeSpec s;
  s.nx = s.ny = 316;
  s.dx = 1.0 / 316;
  s.seed = 15;
  s.extra = {{-1.0, -1.0}, {-1.0, 1.0}, {-1.0 + 0.5 / 316, 1.0}};
  const Cloud c(s);
  const int32_t n = c.n;
  const PairContext ctx = c.ctx();
  const BlockRange all = c.all();
  const Tensors ts = renormalise(c, LoopKind::scalar);
  const Tensors tv = renormalise(c, LoopKind::simd);
  std::ostringstream msg;
  double worst = 0;
  auto report = [&](const char* name, double d) {
    msg << "\n  " << name << ": " << d;
    worst = std::max(worst, d);
    CHECK(d <= 1e-12);
  };
  report("B xx", rel_diff(tv.bxx, ts.bxx, n));
  report("B xy", rel_diff(tv.bxy, ts.bxy, n));
  report("B yy", rel_diff(tv.byy, ts.byy, n));
  report("Bh xx", rel_diff(tv.bhxx, ts.bhxx, n));
  report("Bh xy", rel_diff(tv.bhxy, ts.bhxy, n));
  report("Bh yy", rel_diff(tv.bhyy, ts.bhyy, n));
  int flag_mismatch = 0;
  for (int32_t i = 0; i < n; ++i) flag_mismatch += tv.flags[std::size_t(i)] != ts.flags[std::size_t(i)];
  CHECK(flag_mismatch == 0);

  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> noise(-1.0, 1.0);
  Field u = c.field(), vx = c.field(), vy = c.field(), p = c.field(), rho = c.field(1000.0);
  for (int32_t i = 0; i < n; ++i) {
    const double x = c.x()[std::size_t(i)], y = c.y()[std::size_t(i)];
    u[i] = std::sin(6 * x) * std::cos(5 * y) + 1e-3 * noise(rng);
    vx[i] = std::cos(4 * y) + 1e-3 * noise(rng);
    vy[i] = std::sin(3 * x) * y + 1e-3 * noise(rng);
    p[i] = 1e3 * (std::cos(2 * x + y) + 1e-3 * noise(rng));
    rho[i] = 1000.0 * (1.0 + 0.01 * noise(rng));
  }
  // Each pass runs both ways on the same (scalar-path) inputs.
  auto both = [&](auto&& run) {
    run(LoopKind::scalar, 0);
    run(LoopKind::simd, 1);
  };
  Field gx[2] = {c.field(), c.field()}, gy[2] = {c.field(), c.field()};
  both([&](LoopKind k, int o) { gradient(ctx, ts.b(), u, {gx[o], gy[o]}, all, k); });
  report("gradient x", rel_diff(gx[1], gx[0], n));
  report("gradient y", rel_diff(gy[1], gy[0], n));

  Field g4[2][4];
  for (auto& side : g4)
    for (auto& f : side) f = c.field();
  both([&](LoopKind k, int o) {
    vector_gradient(ctx, ts.b(), {vx, vy}, {g4[o][0], g4[o][1], g4[o][2], g4[o][3]}, all, k);
  });
  for (int q = 0; q < 4; ++q) report("vector gradient", rel_diff(g4[1][q], g4[0][q], n));

  Field div[2] = {c.field(), c.field()};
  both([&](LoopKind k, int o) { divergence(ctx, ts.b(), {vx, vy}, div[o], all, k); });
  report("divergence", rel_diff(div[1], div[0], n));

  Field pgx[2] = {c.field(), c.field()}, pgy[2] = {c.field(), c.field()};
  both([&](LoopKind k, int o) { pressure_gradient(ctx, ts.b(), {p, rho}, {pgx[o], pgy[o]}, all, k); });
  report("G x", rel_diff(pgx[1], pgx[0], n));
  report("G y", rel_diff(pgy[1], pgy[0], n));

  Field lap[2] = {c.field(), c.field()};
  both([&](LoopKind k, int o) { laplacian(ctx, ts.bh(), u, VectorIn{gx[0], gy[0]}, lap[o], all, k); });
  report("laplacian", rel_diff(lap[1], lap[0], n));

  const VectorGradientIn gv{g4[0][0], g4[0][1], g4[0][2], g4[0][3]};
  Field lvx[2] = {c.field(), c.field()}, lvy[2] = {c.field(), c.field()};
  both([&](LoopKind k, int o) { vector_laplacian(ctx, ts.bh(), {vx, vy}, gv, {lvx[o], lvy[o]}, all, k); });
  report("vector laplacian x", rel_diff(lvx[1], lvx[0], n));
  report("vector laplacian y", rel_diff(lvy[1], lvy[0], n));

  const VectorIn g{pgx[0], pgy[0]};
  Field lp[2] = {c.field(), c.field()};
  both([&](LoopKind k, int o) { pressure_laplacian(ctx, ts.bh(), {p, rho}, g, lp[o], all, k); });
  report("eq. 10", rel_diff(lp[1], lp[0], n));

  Field dg[2] = {c.field(), c.field()};
  both([&](LoopKind k, int o) { divergence(ctx, ts.b(), g, dg[o], all, k); });
  report("eq. 9", rel_diff(dg[1], dg[0], n));

  // Fused stage-6 pass, both loops, against the single scalar passes.
  Field f_lx[2] = {c.field(), c.field()}, f_ly[2] = {c.field(), c.field()};
  Field f_lp[2] = {c.field(), c.field()}, f_dg[2] = {c.field(), c.field()};
  both([&](LoopKind k, int o) {
    second_derivatives_fused(ctx, {ts.b(), ts.bh(), {vx, vy}, gv, {p, rho}, g},
                             {{f_lx[o], f_ly[o]}, f_lp[o], f_dg[o]}, all, k);
  });
  for (int o = 0; o < 2; ++o) {
    report(o ? "fused simd: lap V x" : "fused scalar: lap V x", rel_diff(f_lx[o], lvx[0], n));
    report(o ? "fused simd: lap V y" : "fused scalar: lap V y", rel_diff(f_ly[o], lvy[0], n));
    report(o ? "fused simd: eq. 10" : "fused scalar: eq. 10", rel_diff(f_lp[o], lp[0], n));
    report(o ? "fused simd: eq. 9" : "fused scalar: eq. 9", rel_diff(f_dg[o], dg[0], n));
  }
  // The engine's first stage pass (B, Bh, <grad V>, <lap V> in one loop), both loops, against the
  // single scalar passes: the same sums regrouped (see kernels/renormalised_velocity_derivatives.hpp).
  for (int o = 0; o < 2; ++o) {
    const LoopKind k = o ? LoopKind::simd : LoopKind::scalar;
    Tensors tf(c);
    Field fg[4] = {c.field(), c.field(), c.field(), c.field()};
    Field flx = c.field(), fly = c.field();
    renormalised_velocity_derivatives(ctx, {vx, vy}, {tf.out(), {fg[0], fg[1], fg[2], fg[3]}, {flx, fly}}, all, {},
                                      k);
    const char* tag = o ? "first pass simd: " : "first pass scalar: ";
    report((std::string(tag) + "B xx").c_str(), rel_diff(tf.bxx, ts.bxx, n));
    report((std::string(tag) + "Bh xy").c_str(), rel_diff(tf.bhxy, ts.bhxy, n));
    report((std::string(tag) + "Bh yy").c_str(), rel_diff(tf.bhyy, ts.bhyy, n));
    for (int q = 0; q < 4; ++q) report((std::string(tag) + "grad V").c_str(), rel_diff(fg[q], g4[0][q], n));
    report((std::string(tag) + "lap V x").c_str(), rel_diff(flx, lvx[0], n));
    report((std::string(tag) + "lap V y").c_str(), rel_diff(fly, lvy[0], n));
    int mismatch = 0;
    for (int32_t i = 0; i < n; ++i) mismatch += tf.flags[std::size_t(i)] != ts.flags[std::size_t(i)];
    CHECK(mismatch == 0);
  }

  // The engine's pressure pass (eqs. 10 and 9 fused), both loops, against the single scalar passes.
  Field pp_lp[2] = {c.field(), c.field()}, pp_dg[2] = {c.field(), c.field()};
  both([&](LoopKind k, int o) {
    pressure_second_derivatives(ctx, ts.b(), ts.bh(), {p, rho}, g, pp_lp[o], pp_dg[o], all, k);
  });
  for (int o = 0; o < 2; ++o) {
    report(o ? "pressure pass simd: eq. 10" : "pressure pass scalar: eq. 10", rel_diff(pp_lp[o], lp[0], n));
    report(o ? "pressure pass simd: eq. 9" : "pressure pass scalar: eq. 9", rel_diff(pp_dg[o], dg[0], n));
  }
  WARN("SIMD vs scalar, " << n << " particles, " << c.search.pairs() << " pairs (max |d| / max |scalar|); worst "
                          << worst << msg.str());

  // The passes that read PairContext::records (the engine packs them): the same values reach the
  // same arithmetic, so both loops must give the same bits as without records.
  const auto with_records = [&](std::span<const double> q, Field& records) {
    records.assign(4 * std::size_t(ctx.blocks.n_blocks()) * kernels::block_lanes, 0.0);
    pack_pair_records(ctx, q, records, all);
    PairContext r = ctx;
    r.records = records;
    return r;
  };
  Field records_v, records_p;
  const PairContext ctx_v = with_records(vx, records_v), ctx_p = with_records(p, records_p);
  int differing = 0;
  const auto same_bits = [&](const Field& a, const Field& b) {
    for (int32_t i = 0; i < n; ++i) differing += a[std::size_t(i)] != b[std::size_t(i)];
  };
  for (int o = 0; o < 2; ++o) {
    const LoopKind k = o ? LoopKind::simd : LoopKind::scalar;
    Tensors ta(c), tb(c);
    Field ga[4] = {c.field(), c.field(), c.field(), c.field()}, gb[4] = {c.field(), c.field(), c.field(), c.field()};
    Field la[2] = {c.field(), c.field()}, lb[2] = {c.field(), c.field()};
    renormalised_velocity_derivatives(ctx, {vx, vy}, {ta.out(), {ga[0], ga[1], ga[2], ga[3]}, {la[0], la[1]}}, all, {}, k);
    renormalised_velocity_derivatives(ctx_v, {vx, vy}, {tb.out(), {gb[0], gb[1], gb[2], gb[3]}, {lb[0], lb[1]}}, all, {},
                                      k);
    for (const auto& [a, b] : {std::pair{&ta.bxx, &tb.bxx}, {&ta.bxy, &tb.bxy}, {&ta.byy, &tb.byy}, {&ta.bhxx, &tb.bhxx},
                               {&ta.bhxy, &tb.bhxy}, {&ta.bhyy, &tb.bhyy}})
      same_bits(*a, *b);
    for (int q = 0; q < 4; ++q) same_bits(ga[q], gb[q]);
    for (int q = 0; q < 2; ++q) same_bits(la[q], lb[q]);
    Field pa[2] = {c.field(), c.field()}, pb[2] = {c.field(), c.field()};
    pressure_gradient(ctx, ts.b(), {p, rho}, {pa[0], pa[1]}, all, k);
    pressure_gradient(ctx_p, ts.b(), {p, rho}, {pb[0], pb[1]}, all, k);
    for (int q = 0; q < 2; ++q) same_bits(pa[q], pb[q]);
    Field sa[2] = {c.field(), c.field()}, sb[2] = {c.field(), c.field()};
    pressure_second_derivatives(ctx, ts.b(), ts.bh(), {p, rho}, g, sa[0], sa[1], all, k);
    pressure_second_derivatives(ctx_p, ts.b(), ts.bh(), {p, rho}, g, sb[0], sb[1], all, k);
    for (int q = 0; q < 2; ++q) same_bits(sa[q], sb[q]);
    // The first pass measuring eq. 29's dx_min on the way (Simulation::step with the lists
    // reused): the outputs keep their bits, and the SIMD loop's minimum is the dx_min pass's.
    Tensors tm(c);
    Field gm[4] = {c.field(), c.field(), c.field(), c.field()};
    Field lm[2] = {c.field(), c.field()};
    double min_r2 = -1;
    renormalised_velocity_derivatives(ctx_v, {vx, vy}, {tm.out(), {gm[0], gm[1], gm[2], gm[3]}, {lm[0], lm[1]}}, all,
                                      {}, k, &min_r2);
    for (const auto& [a, b] : {std::pair{&ta.bxx, &tm.bxx}, {&ta.bhyy, &tm.bhyy}}) same_bits(*a, *b);
    for (int q = 0; q < 4; ++q) same_bits(ga[q], gm[q]);
    for (int q = 0; q < 2; ++q) same_bits(la[q], lm[q]);
    const double pass_r2 = min_pair_distance_squared(ctx.blocks, ctx.box, ctx.x, ctx.y, ctx.kernel.h, all);
    INFO((o ? "simd" : "scalar") << " loop: min r^2 " << min_r2 << ", dx_min pass " << pass_r2);
    REQUIRE(pass_r2 > 0);
    REQUIRE(pass_r2 < ctx.kernel.h * ctx.kernel.h);
    if (k == LoopKind::simd) {
      CHECK(min_r2 == pass_r2);  // the same arithmetic on the same values
    } else {
      CHECK(min_r2 == Approx(pass_r2).epsilon(1e-15));  // scalar vs SIMD: FMA contraction, one rounding
    }
  }
  // dx_min without the pairs of two excluded particles (open boundaries' buffers): nothing
  // excluded gives the plain pass's value; a random half excluded gives the minimum over the
  // listed pairs with at least one particle kept, found by a scalar loop over the lists.
  {
    const int32_t padded_n = ctx.blocks.n_blocks() * block_lanes;
    std::vector<double> none(std::size_t(padded_n), 0.0), half(std::size_t(padded_n), 0.0);
    std::mt19937_64 pick(3);
    for (int32_t i = 0; i < n; ++i) half[std::size_t(i)] = double(pick() % 2);
    const double plain = min_pair_distance_squared(ctx.blocks, ctx.box, ctx.x, ctx.y, ctx.kernel.h, all);
    CHECK(min_pair_distance_squared_excluding(ctx.blocks, ctx.box, ctx.x, ctx.y, none, ctx.kernel.h, all) == plain);
    double expected = std::numeric_limits<double>::infinity(), excluded_only = expected;
    for (int32_t b = 0; b < ctx.blocks.n_blocks(); ++b)
      for (int64_t r = 0; r < ctx.blocks.rows(b); ++r)
        for (int l = 0; l < block_lanes; ++l) {
          const int32_t i = b * block_lanes + l, j = ctx.blocks.row(b, r)[l];
          if (i >= n || j == i) continue;
          double dx = ctx.x[std::size_t(i)] - ctx.x[std::size_t(j)], dy = ctx.y[std::size_t(i)] - ctx.y[std::size_t(j)];
          ctx.box.minimum_image(dx, dy);
          const double r2 = dx * dx + dy * dy;
          if (!(r2 < ctx.kernel.h * ctx.kernel.h)) continue;
          if (half[std::size_t(i)] + half[std::size_t(j)] < 1.5) {
            expected = std::min(expected, r2);
          } else {
            excluded_only = std::min(excluded_only, r2);
          }
        }
    const double got = min_pair_distance_squared_excluding(ctx.blocks, ctx.box, ctx.x, ctx.y, half, ctx.kernel.h, all);
    INFO("kept pairs' min r^2 " << expected << ", excluded pairs' " << excluded_only << ", all " << plain);
    CHECK(got == Approx(expected).epsilon(1e-15));
    CHECK(std::min(got, excluded_only) == Approx(plain).epsilon(1e-15));
  }
  CHECK(differing == 0);
}

TEST_CASE("operators: B and Bh equal an independent evaluation of eqs. 5 and 7 with Eigen's solvers", "[operators]") {
  // The engine solves eq. 5 (a 2x2 inverse) and eq. 7 (a 3x3 system) in closed form, lane by
  // lane. Here both come from their definitions instead: the sums over a brute-force neighbour
  // loop, the tensors M_abcd = Q_abcd + T1_abg B_gh T2_hcd assembled index by index, and Eigen's
  // LU solvers (an implementation the engine shares nothing with). On a jittered lattice away
  // from the edges both paths are exact arithmetic of the same sums; the difference is round-off
  // of the sums and of the solves, relative 1e-10 with the system's condition (5-8 there).
  LatticeSpec spec;
  spec.nx = spec.ny = 24;
  spec.dx = 1.0 / 24;
  Cloud c(spec);
  const Tensors t = renormalise(c, LoopKind::scalar);
  const auto x = c.x(), y = c.y();
  const double h = c.h();
  int checked = 0;
  for (int32_t i = 0; i < c.n; ++i) {
    if (edge_distance(c, x[std::size_t(i)], y[std::size_t(i)]) < 1.2 * h) continue;  // full supports only
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    double T1[2][2][2] = {}, T2[2][2][2] = {}, Q[2][2][2][2] = {};
    for (int32_t j = 0; j < c.n; ++j) {
      const double r[2] = {x[std::size_t(i)] - x[std::size_t(j)], y[std::size_t(i)] - y[std::size_t(j)]};
      const double rr = std::hypot(r[0], r[1]);
      if (j == i || rr >= h) continue;
      const double w = c.volume[std::size_t(j)] * c.kernel.derivative(rr);  // omega_j W'
      const double e[2] = {r[0] / rr, r[1] / rr};
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) {
          A(a, b) += w * r[a] * e[b];  // omega r (x) grad W, grad W = W' e
          for (int g = 0; g < 2; ++g) {
            T1[a][b][g] += w * e[a] * e[b] * e[g];
            T2[a][b][g] += w * rr * rr * e[a] * e[b] * e[g];
            for (int d = 0; d < 2; ++d) Q[a][b][g][d] += w * rr * e[a] * e[b] * e[g] * e[d];
          }
        }
      }
    }
    const Eigen::Matrix2d B = -A.fullPivLu().inverse();  // eq. 5
    // Eq. 7: Bh_ab M_abcd = -delta_cd, for the symmetric unknowns (Bh_xx, Bh_xy, Bh_yy).
    const int pairs[3][2] = {{0, 0}, {0, 1}, {1, 1}};
    Eigen::Matrix3d K;
    Eigen::Vector3d rhs;
    for (int row = 0; row < 3; ++row) {
      const int cc = pairs[row][0], dd = pairs[row][1];
      rhs(row) = cc == dd ? -1.0 : 0.0;
      for (int col = 0; col < 3; ++col) {
        const int a = pairs[col][0], b = pairs[col][1];
        double m = Q[a][b][cc][dd];
        for (int g = 0; g < 2; ++g)
          for (int k = 0; k < 2; ++k) m += T1[a][b][g] * B(g, k) * T2[k][cc][dd];
        K(row, col) = (a == b ? 1.0 : 2.0) * m;  // Bh_xy and Bh_yx both multiply M_xy..
      }
    }
    const Eigen::Vector3d bh = K.fullPivLu().solve(rhs);
    const auto close = [](double got, double want, double scale) { return std::abs(got - want) <= 1e-10 * scale; };
    const double b_scale = B.cwiseAbs().maxCoeff(), bh_scale = bh.cwiseAbs().maxCoeff();
    INFO("particle " << i);
    REQUIRE((t.flags[std::size_t(i)] & (renormalisation_flags::b_singular | renormalisation_flags::bh_fallback)) == 0);
    CHECK(close(t.bxx[std::size_t(i)], B(0, 0), b_scale));
    CHECK(close(t.bxy[std::size_t(i)], B(0, 1), b_scale));
    CHECK(close(t.byy[std::size_t(i)], B(1, 1), b_scale));
    CHECK(close(t.bhxx[std::size_t(i)], bh(0), bh_scale));
    CHECK(close(t.bhxy[std::size_t(i)], bh(1), bh_scale));
    CHECK(close(t.bhyy[std::size_t(i)], bh(2), bh_scale));
    ++checked;
  }
  std::printf("[operators] B and Bh at %d interior particles equal the Eigen evaluation of eqs. 5 and 7 to 1e-10\n", checked);
  REQUIRE(checked > 100);
}
