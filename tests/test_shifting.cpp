// Tests of the particle-shifting passes (kernels/shifting.hpp): eq. 30 (Xu) and the Fickian law
// (Lind et al. 2012 with Sun et al.'s anti-pairing term):
//   * a perfect periodic lattice is a fixed point (dr = 0 to round-off);
//   * a particle displaced from its lattice site is shifted back toward it;
//   * the Fickian dr is continuous as a neighbour crosses the support edge, eq. 30's is not;
//   * next to a one-layer wall, wall-ward shifting stops at dx0 from the wall but is not removed
//     for a particle farther away (the rear of a receding body).
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "engine/aligned.hpp"
#include "engine/neighbour_search.hpp"
#include "engine/particle_store.hpp"
#include "kernels/shifting.hpp"

namespace {

using namespace ibsph;
using namespace ibsph::kernels;
using Field = aligned_vector<double>;

constexpr double dx = 1.0;

// Particles at given positions, kind 0 (fluid) unless told, with their neighbour blocks.
struct Cloud {
  ParticleStore store;
  CoreFields f;
  NeighbourSearch search;
  WendlandQuintic kernel = WendlandQuintic::for_spacing(dx);
  Field volume, nx, ny, dr_x, dr_y;
  aligned_vector<uint8_t> kind;

  Cloud(const SearchDomain& domain, const std::vector<std::array<double, 2>>& points,
        const std::vector<std::array<double, 2>>& wall_points = {}, std::array<double, 2> wall_normal = {0, 1})
      : f(CoreFields::register_in(store)), search(domain, support_over_spacing * dx) {
    const auto n = int32_t(points.size() + wall_points.size());
    store.resize(n);
    auto x = store[f.x], y = store[f.y];
    auto k = store[f.kind];
    auto id = store[f.id];
    auto snx = store[f.nx], sny = store[f.ny];
    for (int32_t i = 0; i < n; ++i) {
      const bool wall = i >= int32_t(points.size());
      const auto& p = wall ? wall_points[std::size_t(i) - points.size()] : points[std::size_t(i)];
      x[i] = p[0];
      y[i] = p[1];
      k[i] = wall ? 1 : 0;
      id[i] = i;
      snx[i] = wall ? wall_normal[0] : 0;
      sny[i] = wall ? wall_normal[1] : 0;
    }
    search.sort(store, f.x, f.y);
    search.build(store, f.x, f.y);
    const auto padded = std::size_t(store.padded_size());
    volume.assign(padded, dx * dx);
    dr_x.assign(padded, 0);
    dr_y.assign(padded, 0);
    nx.assign(store[f.nx].begin(), store[f.nx].end());
    ny.assign(store[f.ny].begin(), store[f.ny].end());
    kind.assign(store[f.kind].begin(), store[f.kind].end());
  }

  PairContext ctx() const { return {search.blocks(), search.periodic_box(), kernel, store[f.x], store[f.y], volume}; }
  BlockRange all() const { return {0, search.blocks().n_blocks()}; }
  int32_t index_of(int32_t original_id) const {
    const auto id = store[f.id];
    for (int32_t i = 0; i < store.size(); ++i)
      if (id[i] == original_id) return i;
    return -1;
  }
  void xu(double coefficient = 1.0, double min_wall_distance = dx) {
    const ShiftingIn in{kind, {nx, ny}, coefficient, min_wall_distance};
    shifting_displacement(ctx(), in, {dr_x, dr_y}, all());
  }
  void fickian(double diffusivity = 1.0, double min_wall_distance = dx, LoopKind loop = LoopKind::simd,
               bool records = false) {
    const FickianShiftingIn in{kind, {nx, ny}, diffusivity, kernel.value(dx), 0.2, min_wall_distance};
    PairContext c = ctx();
    if (records) {  // the engine's way: x, y, omega and the kind packed per particle
      record_buffer.assign(4 * std::size_t(all().end) * kernels::block_lanes, 0.0);
      pack_pair_records(c, std::span<const uint8_t>(kind), record_buffer, all());
      c.records = record_buffer;
    }
    fickian_shifting_displacement(c, in, {dr_x, dr_y}, all(), loop);
  }
  Field record_buffer;
};

std::vector<std::array<double, 2>> lattice(int n_x, int n_y, double y0 = 0.5) {
  std::vector<std::array<double, 2>> p;
  for (int b = 0; b < n_y; ++b)
    for (int a = 0; a < n_x; ++a) p.push_back({(a + 0.5) * dx, y0 + b * dx});
  return p;
}

SearchDomain periodic_box(int n_x, int n_y) { return {0, n_x * dx, 0, n_y * dx, true, true}; }

}  // namespace

TEST_CASE("shifting: a periodic lattice is a fixed point of both laws", "[shifting]") {
  Cloud c(periodic_box(16, 16), lattice(16, 16));
  for (int law = 0; law < 2; ++law) {
    law == 0 ? c.xu() : c.fickian();
    double worst = 0;
    for (int32_t i = 0; i < c.store.size(); ++i) worst = std::max(worst, std::hypot(c.dr_x[i], c.dr_y[i]));
    INFO("law " << (law == 0 ? "xu" : "fickian") << ", max |dr| = " << worst);
    REQUIRE(worst < 1e-12);  // round-off of sums of O(10) terms of O(1)
  }
}

TEST_CASE("shifting: a displaced particle is shifted back toward its lattice site", "[shifting]") {
  auto points = lattice(16, 16);
  const int32_t moved = 8 * 16 + 8;
  const double ex = 0.2 * dx, ey = -0.1 * dx;
  points[moved][0] += ex;
  points[moved][1] += ey;
  Cloud c(periodic_box(16, 16), points);
  const int32_t i = c.index_of(moved);
  for (int law = 0; law < 2; ++law) {
    law == 0 ? c.xu() : c.fickian();
    const double along = (c.dr_x[i] * ex + c.dr_y[i] * ey) / std::hypot(ex, ey);
    const double across = (c.dr_x[i] * ey - c.dr_y[i] * ex) / std::hypot(ex, ey);
    INFO("law " << (law == 0 ? "xu" : "fickian") << ": dr along the displacement " << along << ", across " << across);
    REQUIRE(along < 0);
    REQUIRE(std::abs(across) < 0.5 * std::abs(along));  // the lattice is not isotropic: not exactly 0
  }
}

TEST_CASE("shifting: Fickian dr is continuous at the support edge, eq. 30's jumps", "[shifting]") {
  // Particle 0 at the origin, a neighbour on each side at 1 dx (so rbar is defined), and a probe
  // neighbour at r = h (1 -+ 1e-7): the jump of dr_0 as the probe enters the support.
  const double h = support_over_spacing * dx;
  const SearchDomain open{-10, 10, -10, 10, false, false};
  auto dr_of = [&](double r_probe, bool fickian) {
    Cloud c(open, {{0, 0}, {0, 1}, {0, -1}, {r_probe, 0}});
    fickian ? c.fickian() : c.xu();
    const int32_t i = c.index_of(0);
    return c.dr_x[i];
  };
  const double jump_xu = std::abs(dr_of(h * (1 - 1e-7), false) - dr_of(h * (1 + 1e-7), false));
  const double jump_fickian = std::abs(dr_of(h * (1 - 1e-7), true) - dr_of(h * (1 + 1e-7), true));
  const double scale_xu = std::abs(dr_of(1.0, false));  // a neighbour at dx instead
  const double scale_fickian = std::abs(dr_of(1.0, true));
  INFO("eq. 30 jump " << jump_xu << " (vs " << scale_xu << " for a neighbour at dx); Fickian jump " << jump_fickian
                      << " (vs " << scale_fickian << ")");
  REQUIRE(jump_xu > 0.05 * scale_xu);             // (rbar/h)^2 of a term at dx: a real kick
  REQUIRE(jump_fickian < 1e-12 * scale_fickian);  // grad W ~ (1 - q)^3 -> 1e-21 at 1e-7 of the edge
}

TEST_CASE("shifting: wall-ward shifting stops at dx0 from a one-layer wall", "[shifting]") {
  // A wall layer at y = 0 (normal +y), fluid rows from y = y0 up; in a strip periodic in x.
  // The fluid's support is cut by the wall, so both laws push the first row toward the wall.
  std::vector<std::array<double, 2>> wall;
  for (int a = 0; a < 16; ++a) wall.push_back({(a + 0.5) * dx, 0});
  for (const double y0 : {1.0, 0.6, 1.6}) {
    Cloud c({0, 16 * dx, -dx, 12 * dx, true, false}, lattice(16, 10, y0), wall);
    for (int law = 0; law < 2; ++law) {
      law == 0 ? c.xu(0.05) : c.fickian(0.05);
      const int32_t i = c.index_of(0);  // a particle of the first row
      const double y = c.store[c.f.y][i];
      const double y_new = y + c.dr_y[i];
      INFO("law " << (law == 0 ? "xu" : "fickian") << ", first row at " << y << " dx0 -> " << y_new);
      if (y <= dx) {
        REQUIRE(c.dr_y[i] >= 0);  // never pushed closer than dx0 (nor further when already closer)
      } else {
        REQUIRE(c.dr_y[i] < 0);  // still drawn toward the wall...
        REQUIRE(y_new >= dx - 1e-15);  // ...but not past dx0
      }
    }
  }
}

TEST_CASE("shifting: the SIMD Fickian pass gives the scalar loop's displacements", "[shifting]") {
  // A jittered lattice over a one-layer wall (so the wall-ward limit acts on the first rows), in a
  // strip periodic in x. The two loops sum the same pairs in the same order; they may differ only
  // by FMA contraction, a few ulps of the largest term, hence the 1e-12 relative bound.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.2 * dx, 0.2 * dx);
  auto fluid = lattice(24, 12, 1.0);
  for (auto& p : fluid) {
    p[0] += jitter(rng);
    p[1] += jitter(rng);
  }
  std::vector<std::array<double, 2>> wall;
  for (int a = 0; a < 24; ++a) wall.push_back({(a + 0.5) * dx, 0});
  Cloud c({0, 24 * dx, -dx, 14 * dx, true, false}, fluid, wall);
  c.fickian(0.05, dx, LoopKind::scalar);
  const Field sx = c.dr_x, sy = c.dr_y;
  c.fickian(0.05, dx, LoopKind::simd);
  double scale = 0, worst = 0;
  int limited = 0;
  for (int32_t i = 0; i < c.store.size(); ++i) {
    scale = std::max(scale, std::hypot(sx[i], sy[i]));
    worst = std::max(worst, std::hypot(c.dr_x[i] - sx[i], c.dr_y[i] - sy[i]));
    if (c.kind[i] == 0 && c.store[c.f.y][i] + sy[i] < dx + 1e-12 && sy[i] >= 0) ++limited;
  }
  INFO("max |dr| " << scale << ", max |simd - scalar| " << worst << ", particles held at dx0 or pushed off: " << limited);
  REQUIRE(scale > 0);
  REQUIRE(worst <= 1e-12 * scale);
  for (int32_t i = 0; i < c.store.size(); ++i) {
    if (c.kind[i] != 0) REQUIRE((c.dr_x[i] == 0 && c.dr_y[i] == 0));
  }
  // With the pair records (PairContext::records, q = the kind), both loops: the same bits.
  for (const LoopKind loop : {LoopKind::scalar, LoopKind::simd}) {
    c.fickian(0.05, dx, loop);
    const Field gx = c.dr_x, gy = c.dr_y;
    c.fickian(0.05, dx, loop, true);
    int differing = 0;
    for (int32_t i = 0; i < c.store.size(); ++i) differing += c.dr_x[i] != gx[i] || c.dr_y[i] != gy[i];
    REQUIRE(differing == 0);
  }
}
