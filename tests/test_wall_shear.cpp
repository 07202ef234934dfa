// The wall_fit viscous traction (kernels/wall_shear.cpp): on a flat body surface with a fluid
// velocity that the no-slip fit represents exactly (the body's rigid motion plus
// d (S0 + S1 x + C d) along +x, d the height above it), the kernel returns mu dU_t/dn =
// -mu (S0 + S1 x_i) (t = (-n_y, n_x) = -x) at every body particle to rounding, on a jittered cloud
// (and, with S1 = 0 and no rotation, across a periodic seam); with the body
// moving rigidly and no shear it returns zero; and a body particle without fluid neighbours falls
// back to t . mu (grad V + grad V^T) . n.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "engine/neighbour_search.hpp"
#include "engine/particle_store.hpp"
#include "kernels/boundary_pressure.hpp"
#include "kernels/wall_shear.hpp"
#include "kernels/wendland.hpp"

namespace {

using namespace ibsph;
using namespace ibsph::kernels;
using Field = aligned_vector<double>;

struct FlatWall {
  ParticleStore store;
  CoreFields f;
  NeighbourSearch search;
  WendlandQuintic kernel;
  int32_t n = 0;
  double dx, wall_y = 0.25;
  Field volume, nx, ny, vx, vy, gxx, gxy, gyx, gyy, shear;
  std::vector<uint8_t> kind;
  std::vector<int32_t> owner;

  static SearchDomain domain(bool periodic_x) {
    SearchDomain d;
    d.x_min = 0, d.x_max = 1, d.y_min = 0, d.y_max = 1;
    d.periodic_x = periodic_x;  // periodic: the surface has no ends, and its pairs cross the seam
    return d;
  }

  // A row of body particles on y = wall_y (exact lattice positions) and jittered fluid above it;
  // nothing below, as in the direct method's empty body.
  FlatWall(int cells, uint64_t seed, bool periodic_x)
      : f(CoreFields::register_in(store)),
        search(domain(periodic_x), support_over_spacing / cells),
        kernel(WendlandQuintic::for_spacing(1.0 / cells)),
        dx(1.0 / cells) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> jitter(-0.2 * dx, 0.2 * dx);
    const int rows = cells / 2;
    n = cells * rows;
    store.resize(n);
    auto x = store[f.x], y = store[f.y];
    for (int k = 0; k < n; ++k) {
      const int row = k / cells;
      x[k] = (k % cells + 0.5) * dx + (row > 0 ? jitter(rng) : 0.0);
      y[k] = wall_y + row * dx + (row > 0 ? jitter(rng) : 0.0);
    }
    search.sort(store, f.x, f.y);
    search.build(store, f.x, f.y);
    const auto sized = [&](double fill) { return Field(std::size_t(store.padded_size()), fill); };
    volume = sized(dx * dx), nx = sized(0), ny = sized(0), vx = sized(0), vy = sized(0);
    gxx = sized(0), gxy = sized(0), gyx = sized(0), gyy = sized(0), shear = sized(-99);
    kind.assign(std::size_t(store.padded_size()), 0);
    owner.assign(std::size_t(store.padded_size()), 0);
    x = store[f.x], y = store[f.y];  // the sort permutes the store
    for (int32_t i = 0; i < n; ++i) {
      if (y[i] == wall_y) kind[i] = body_kind, ny[i] = 1;  // normal into the fluid
    }
  }

  // Body moving at (vbx, vby) turning at omega about (0.5, wall_y - 0.1); the fluid at that rigid
  // velocity plus d (s0 + s1 x + c d) along the surface (+x).
  void set_velocity(double vbx, double vby, double omega, double s0, double s1, double c) {
    const auto x = store[f.x], y = store[f.y];
    for (int32_t i = 0; i < n; ++i) {
      const double rx = x[i] - 0.5, ry = y[i] - (wall_y - 0.1), d = y[i] - wall_y;
      vx[i] = vbx - omega * ry + (kind[i] == 0 ? d * (s0 + s1 * x[i] + c * d) : 0.0);
      vy[i] = vby + omega * rx;
    }
  }

  [[nodiscard]] PairContext ctx() const {
    return PairContext{search.blocks(), search.periodic_box(), kernel, store[f.x], store[f.y], volume};
  }
  void run(double omega, double mu) {
    const std::vector<double> body_omega{omega};
    const WallShearIn in{kind, owner, {nx, ny}, {vx, vy}, body_omega, {gxx, gyx, gxy, gyy}, mu};
    wall_shear(ctx(), in, shear, {0, search.blocks().n_blocks()});
  }
};

}  // namespace

TEST_CASE("wall shear: the no-slip fit is exact for a sheared flow over a moving flat surface, with and without a "
          "periodic seam",
          "[operators]") {
  // Across the seam the field must be periodic: no rotation, no variation along the surface.
  const bool periodic = GENERATE(false, true);
  FlatWall w(40, 7, periodic);
  const double mu = 1.3e-3, s0 = 2.0, s1 = periodic ? 0.0 : -1.5, c = 40.0, omega = periodic ? 0.0 : 0.7;
  w.set_velocity(0.3, -0.2, omega, s0, s1, c);
  w.run(omega, mu);
  const auto x = w.store[w.f.x];
  int bodies = 0;
  double worst = 0;
  for (int32_t i = 0; i < w.n; ++i) {
    if (w.kind[i] != body_kind) continue;
    ++bodies;
    // U along t = (-n_y, n_x) = (-1, 0) is -d (s0 + s1 x + c d): dU_t/dn = -(s0 + s1 x).
    const double expected = -mu * (s0 + s1 * x[i]);
    worst = std::max(worst, std::abs(w.shear[i] - expected) / (mu * s0));
  }
  REQUIRE(bodies == 40);
  // Exact representation: only rounding (the fit's normal equations in offsets over h, O(1)).
  CHECK(worst < 1e-10);
}

TEST_CASE("wall shear: zero for a fluid moving rigidly with the body, and the gradient fallback without fluid",
          "[operators]") {
  FlatWall w(40, 11, false);
  const double mu = 2e-3, omega = -1.1;
  w.set_velocity(0.5, 0.1, omega, 0, 0, 0);
  w.run(omega, mu);
  double worst = 0;
  for (int32_t i = 0; i < w.n; ++i) {
    if (w.kind[i] == body_kind) worst = std::max(worst, std::abs(w.shear[i]));
  }
  CHECK(worst < 1e-12 * mu);
  // Every fluid particle turned into a wall (kind 1): no fluid neighbour, so the fallback
  // t . mu (g + g^T) . n with t = (-1, 0), n = (0, 1): -mu (d Vx/dy + d Vy/dx).
  for (int32_t i = 0; i < w.n; ++i) {
    if (w.kind[i] == 0) w.kind[i] = 1;
    w.gxx[i] = 0.3, w.gxy[i] = 0.7, w.gyx[i] = -0.4, w.gyy[i] = -0.3;  // g_ab = d V_b / d x_a
  }
  w.run(omega, mu);
  for (int32_t i = 0; i < w.n; ++i) {
    if (w.kind[i] == body_kind) REQUIRE(w.shear[i] == Approx(-mu * (-0.4 + 0.7)).epsilon(1e-14));
  }
}
