// Foundation tests: particle store registry and Morton sort, neighbour search against
// brute force, Wendland kernel identities.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "engine/aligned.hpp"
#include "engine/morton.hpp"
#include "engine/neighbour_search.hpp"
#include "engine/parallel.hpp"
#include "engine/particle_store.hpp"
#include "kernels/wendland.hpp"

using namespace ibsph;

namespace {

struct Cloud {
  ParticleStore store;
  CoreFields f;
  Cloud() : f(CoreFields::register_in(store)) {}
};

enum class Layout { random, clustered, lattice };

// Fill a cloud of n particles in [0, lx] x [0, ly].
void fill_cloud(Cloud& c, int32_t n, double lx, double ly, Layout layout, uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  c.store.resize(n);
  auto x = c.store[c.f.x];
  auto y = c.store[c.f.y];
  if (layout == Layout::lattice) {
    // Square lattice filling the box row by row (the last row may be partial).
    const auto per_row = static_cast<int32_t>(std::ceil(std::sqrt(double(n) * lx / ly)));
    const double dx = lx / per_row;
    for (int32_t i = 0; i < n; ++i) {
      x[i] = (i % per_row + 0.5) * dx;
      y[i] = (i / per_row + 0.5) * dx;
    }
  } else if (layout == Layout::clustered) {
    // Ten Gaussian clumps with a spread of a few percent of the box's length: dense cells.
    std::normal_distribution<double> g(0.0, 1.0);
    std::vector<std::pair<double, double>> centres;
    for (int k = 0; k < 10; ++k) centres.emplace_back(u01(rng) * lx, u01(rng) * ly);
    for (int32_t i = 0; i < n; ++i) {
      const auto& [cx, cy] = centres[std::size_t(i) % centres.size()];
      const double spread = 0.03 * std::max(lx, ly);
      x[i] = std::clamp(cx + spread * g(rng), 0.0, lx * (1 - 1e-12));
      y[i] = std::clamp(cy + spread * g(rng), 0.0, ly * (1 - 1e-12));
    }
  } else {
    for (int32_t i = 0; i < n; ++i) {
      x[i] = u01(rng) * lx;
      y[i] = u01(rng) * ly;
    }
  }
  auto id = c.store[c.f.id];
  std::iota(id.begin(), id.begin() + n, 0);
}

// Pair sets as sorted keys id_i << 32 | id_j.
using PairSet = std::vector<uint64_t>;
uint64_t pair_key(int32_t a, int32_t b) { return (uint64_t(uint32_t(a)) << 32) | uint32_t(b); }

// Independent reference: sort by the longer axis and sweep a window of one radius along it
// (wrapping around when that axis is periodic); O(n^2) in the worst case, fine for tests.
PairSet brute_force(const Cloud& c, double radius, double lx, double ly, const kernels::PeriodicBox& box) {
  const int32_t n = c.store.size();
  const bool along_x = lx >= ly;
  const auto a = along_x ? c.store[c.f.x] : c.store[c.f.y];  // sweep coordinate
  const auto b = along_x ? c.store[c.f.y] : c.store[c.f.x];  // the other one
  const double la = along_x ? lx : ly;
  const bool periodic_a = (along_x ? box.lx : box.ly) > 0;
  const double period_b = along_x ? box.ly : box.lx;
  const auto id = c.store[c.f.id];
  std::vector<int32_t> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int32_t p, int32_t q) { return a[p] < a[q]; });
  PairSet pairs;
  for (int32_t s = 0; s < n; ++s) {
    const int32_t i = order[std::size_t(s)];
    for (int32_t step = 1; step < n; ++step) {
      const int32_t t = s + step;
      if (t >= n && !periodic_a) break;
      const int32_t j = order[std::size_t(t % n)];
      const double gap = a[j] - a[i] + (t >= n ? la : 0.0);  // >= 0, growing along the sweep
      if (gap >= radius) break;
      double db = b[i] - b[j];
      if (period_b > 0) db -= period_b * std::round(db / period_b);
      if (gap * gap + db * db < radius * radius) {
        pairs.push_back(pair_key(id[i], id[j]));
        pairs.push_back(pair_key(id[j], id[i]));
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

PairSet searched_pairs(const Cloud& c, const NeighbourSearch& search) {
  PairSet pairs;
  const auto view = search.blocks();
  const auto id = c.store[c.f.id];
  for (int32_t b = 0; b < view.n_blocks(); ++b)
    for (int64_t k = 0; k < view.rows(b); ++k)
      for (int32_t l = 0; l < kernels::block_lanes; ++l) {
        const int32_t i = b * kernels::block_lanes + l;
        const int32_t j = view.row(b, k)[l];
        if (i >= view.n_particles || j == i) continue;
        pairs.push_back(pair_key(id[i], id[j]));
      }
  std::sort(pairs.begin(), pairs.end());
  REQUIRE(std::adjacent_find(pairs.begin(), pairs.end()) == pairs.end());  // no pair listed twice
  return pairs;
}

}  // namespace

TEST_CASE("particle store: every registered field follows its particle through a permutation", "[foundation]") {
  Cloud c;
  const auto extra = c.store.add_real("extra_tracer");
  const auto extra_int = c.store.add_int("extra_tag");
  const auto scratch = c.store.add_real("scratch_value", FieldRole::scratch, -7.0);
  const int32_t n = 1003;
  fill_cloud(c, n, 1.0, 1.0, Layout::random, 7);
  auto id = c.store[c.f.id];
  for (int32_t i = 0; i < n; ++i) {
    c.store[extra][i] = 3.0 * id[i] + 0.5;
    c.store[extra_int][i] = 11 * id[i];
    c.store[c.f.kind][i] = uint8_t(id[i] % 3);
    c.store[c.f.vx][i] = std::sin(double(id[i]));
  }
  REQUIRE(c.store.padded_size() % kernels::block_lanes == 0);
  REQUIRE(c.store.padded_size() >= n);
  REQUIRE(c.store[scratch][n - 1] == -7.0);

  std::vector<int32_t> perm(static_cast<std::size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(3));
  std::vector<double> x_before(c.store[c.f.x].begin(), c.store[c.f.x].begin() + n);
  c.store.permute(perm);
  for (int32_t k = 0; k < n; ++k) {
    const int32_t i = c.store[c.f.id][k];
    REQUIRE(i == perm[std::size_t(k)]);
    REQUIRE(c.store[extra][k] == 3.0 * i + 0.5);
    REQUIRE(c.store[extra_int][k] == 11 * i);
    REQUIRE(c.store[c.f.kind][k] == uint8_t(i % 3));
    REQUIRE(c.store[c.f.vx][k] == std::sin(double(i)));
    REQUIRE(c.store[c.f.x][k] == x_before[std::size_t(i)]);
  }
  // Every field the registry lists is either permuted (state) or declared scratch.
  for (const auto& info : c.store.fields()) {
    if (info.name == "scratch_value") REQUIRE(info.role == FieldRole::scratch);
  }
  REQUIRE_THROWS_WITH(c.store.add_real("x"), Catch::Contains("'x' registered twice"));
  REQUIRE_THROWS_WITH(c.store.permute(std::vector<int32_t>(5)), Catch::Contains("5 entries for 1003"));
}

TEST_CASE("particle store: removing and appending keeps every field with its particle, and the lists exact",
          "[foundation][neighbours]") {
  // The open boundaries' operations (particles leave through an outflow and enter from an inflow):
  // rounds of random removals and appends, shrinking the cloud below and growing it above its
  // first size, each followed by a Morton sort and a build checked against brute force.
  const auto periodic = GENERATE(std::make_pair(false, false), std::make_pair(true, true));
  Cloud c;
  const auto tracer = c.store.add_real("extra_tracer");
  const auto tag = c.store.add_int("extra_tag");
  const auto flag = c.store.add_byte("extra_flag");
  const auto scratch = c.store.add_real("scratch_value", FieldRole::scratch, -7.0);
  const int32_t n0 = 4000;
  fill_cloud(c, n0, 1.0, 1.0, Layout::random, 11);
  // Every field a function of the particle's permanent id.
  auto stamp = [&](int32_t i) {
    const int32_t id = c.store[c.f.id][i];
    c.store[tracer][i] = 3.0 * id + 0.5;
    c.store[tag][i] = 11 * id;
    c.store[flag][i] = uint8_t(id % 251);
    c.store[c.f.vx][i] = std::sin(double(id));
  };
  for (int32_t i = 0; i < n0; ++i) stamp(i);
  const double radius = std::sqrt(20.0 / (M_PI * n0));
  const SearchDomain domain{0.0, 1.0, 0.0, 1.0, periodic.first, periodic.second};
  NeighbourSearch search(domain, radius);
  search.sort_and_build(c.store, c.f.x, c.f.y);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int32_t next_id = n0;
  // Remove 40 %, 10 %, 60 %, 5 % of the particles; append 1000, 2500, 500, 6000.
  const std::vector<std::pair<double, int32_t>> rounds{{0.4, 1000}, {0.1, 2500}, {0.6, 500}, {0.05, 6000}};
  for (const auto& [fraction, appended] : rounds) {
    const int32_t n = c.store.size();
    std::vector<uint8_t> keep(static_cast<std::size_t>(n));
    std::vector<int32_t> survivors;
    for (int32_t i = 0; i < n; ++i) {
      keep[std::size_t(i)] = u01(rng) >= fraction;
      if (keep[std::size_t(i)]) survivors.push_back(c.store[c.f.id][i]);
    }
    const int32_t kept = c.store.remove_unkept(keep);
    REQUIRE(kept == int32_t(survivors.size()));
    REQUIRE(c.store.size() == kept);
    // The survivors in their order, each with its own values, the padding at the fills.
    for (int32_t k = 0; k < kept; ++k) {
      const int32_t id = c.store[c.f.id][k];
      REQUIRE(id == survivors[std::size_t(k)]);
      REQUIRE(c.store[tracer][k] == 3.0 * id + 0.5);
      REQUIRE(c.store[tag][k] == 11 * id);
      REQUIRE(c.store[flag][k] == uint8_t(id % 251));
      REQUIRE(c.store[c.f.vx][k] == std::sin(double(id)));
    }
    for (int32_t k = kept; k < c.store.padded_size(); ++k) {
      REQUIRE(c.store[c.f.id][k] == -1);
      REQUIRE(c.store[tracer][k] == 0.0);
      REQUIRE(c.store[scratch][k] == -7.0);
    }
    c.store.resize(kept + appended);
    for (int32_t i = kept; i < kept + appended; ++i) {
      REQUIRE(c.store[c.f.id][i] == -1);  // a new particle starts at every field's fill
      REQUIRE(c.store[scratch][i] == -7.0);
      c.store[c.f.id][i] = next_id++;
      c.store[c.f.x][i] = u01(rng);
      c.store[c.f.y][i] = u01(rng);
      stamp(i);
    }
    search.sort_and_build(c.store, c.f.x, c.f.y);
    const int32_t m = c.store.size();
    std::vector<int32_t> ids(c.store[c.f.id].begin(), c.store[c.f.id].begin() + m);
    std::sort(ids.begin(), ids.end());
    REQUIRE(std::adjacent_find(ids.begin(), ids.end()) == ids.end());  // ids unique
    for (int32_t k = 0; k < m; ++k) {
      const int32_t id = c.store[c.f.id][k];
      REQUIRE(c.store[tracer][k] == 3.0 * id + 0.5);
      REQUIRE(c.store[tag][k] == 11 * id);
    }
    const PairSet expected = brute_force(c, radius, 1.0, 1.0, search.periodic_box());
    INFO("removed " << fraction << ", appended " << appended << ", particles " << m);
    REQUIRE(searched_pairs(c, search) == expected);
    REQUIRE(search.pairs() == int64_t(expected.size()));
  }
  REQUIRE_THROWS_WITH(c.store.remove_unkept(std::vector<uint8_t>(3)), Catch::Contains("3 entries for"));
}

TEST_CASE("morton codes interleave the cell bits", "[foundation]") {
  REQUIRE(morton_code(0, 0) == 0);
  REQUIRE(morton_code(1, 0) == 1);
  REQUIRE(morton_code(0, 1) == 2);
  REQUIRE(morton_code(3, 3) == 15);
  REQUIRE(morton_code(0xffffffffu, 0) == 0x5555555555555555ULL);
  REQUIRE(morton_code(0, 0xffffffffu) == 0xaaaaaaaaaaaaaaaaULL);
}

TEST_CASE("neighbour search returns exactly the brute-force pairs", "[foundation][neighbours]") {
  // Radii chosen for ~20 neighbours per particle on average; one box only slightly wider than
  // two radii in each direction.
  const auto layout = GENERATE(Layout::random, Layout::clustered, Layout::lattice);
  const auto periodic = GENERATE(std::make_pair(false, false), std::make_pair(true, false),
                                 std::make_pair(false, true), std::make_pair(true, true));
  const int32_t n = GENERATE(1000, 20000, 100000);
  const bool narrow = GENERATE(false, true);
  // ~20 neighbours per particle; a narrow box is a strip only 2.01 radii wide across the
  // periodic direction (or across x when nothing is periodic), with the same density.
  const double radius_unit_box = std::sqrt(20.0 / (M_PI * n));
  double lx = 1.0, ly = 1.0, radius = radius_unit_box;
  if (narrow) {
    radius = 0.01;
    const double width = 2.01 * radius, length = double(n) * M_PI * radius * radius / 20.0 / width;
    lx = width;
    ly = length;
    if (periodic.second && !periodic.first) std::swap(lx, ly);
  }
  Cloud c;
  fill_cloud(c, n, lx, ly, layout, uint32_t(n + 17 * int(layout)));
  SearchDomain domain{0.0, lx, 0.0, ly, periodic.first, periodic.second};
  // On 2 threads as well: the 1000-particle cloud is below the parallel threshold, so one of the
  // two threads' lists stays empty (its minimum distance once defaulted to 0: dt = 0).
  const int threads = GENERATE(1, 2);
  // 2 threads: below the parallel threshold (1e3) and above it (2e4); at 1e5 nothing differs from
  // 2e4 but the brute-force time.
  if (threads == 2 && n > 20000) return;
  const int threads_before = max_threads();
  set_threads(threads);
  NeighbourSearch search(domain, radius);
  Cloud fused = c;  // the engine's sort_and_build on a copy: the same order and blocks as sort + build
  search.sort(c.store, c.f.x, c.f.y);
  search.build(c.store, c.f.x, c.f.y);
  NeighbourSearch search_fused(domain, radius);
  search_fused.sort_and_build(fused.store, fused.f.x, fused.f.y);
  set_threads(threads_before);
  {
    const auto a = search.blocks(), b = search_fused.blocks();
    REQUIRE(std::equal(a.block_begin.begin(), a.block_begin.end(), b.block_begin.begin(), b.block_begin.end()));
    REQUIRE(std::equal(a.neighbour.begin(), a.neighbour.end(), b.neighbour.begin(), b.neighbour.end()));
    const auto xa = c.store[c.f.x], xb = fused.store[fused.f.x];
    REQUIRE(std::equal(xa.begin(), xa.end(), xb.begin(), xb.end()));
    REQUIRE(search_fused.min_pair_distance() == search.min_pair_distance());
  }

  const auto box = search.periodic_box();
  const PairSet expected = brute_force(c, radius, lx, ly, box);
  const PairSet found = searched_pairs(c, search);
  INFO("n = " << n << " layout " << int(layout) << " periodic " << periodic.first << periodic.second << " narrow "
              << narrow << " threads " << threads << " pairs " << expected.size());
  REQUIRE(found.size() == expected.size());
  REQUIRE(found == expected);
  REQUIRE(search.pairs() == int64_t(found.size()));
  // The geometry the kernels see: r_ij under the minimum image equals the brute-force one (first
  // 200 blocks), and the smallest pair distance (for the time step) is the minimum over all pairs.
  const auto view = search.blocks();
  const auto x = c.store[c.f.x];
  const auto y = c.store[c.f.y];
  double worst = 0.0;
  double min_distance = std::numeric_limits<double>::infinity();
  for (int32_t b = 0; b < view.n_blocks(); ++b)
    for (int64_t k = 0; k < view.rows(b); ++k)
      for (int32_t l = 0; l < kernels::block_lanes; ++l) {
        const int32_t i = b * kernels::block_lanes + l, j = view.row(b, k)[l];
        if (i >= n || i == j) continue;
        double dx = x[i] - x[j], dy = y[i] - y[j];
        box.minimum_image(dx, dy);
        min_distance = std::min(min_distance, std::sqrt(dx * dx + dy * dy));
        if (b >= 200) continue;
        // Independent: the smallest of the nine images.
        double best = 1e300;
        for (int sx = -1; sx <= 1; ++sx)
          for (int sy = -1; sy <= 1; ++sy) {
            const double ex = x[i] - x[j] + sx * box.lx, ey = y[i] - y[j] + sy * box.ly;
            best = std::min(best, std::hypot(ex, ey));
          }
        worst = std::max(worst, std::abs(std::hypot(dx, dy) - best) / best);
      }
  REQUIRE(worst <= 1e-14);
  REQUIRE(search.min_pair_distance() == min_distance);
}

TEST_CASE("particles in a disc of any radius: the brute-force set, by index, after the particles moved",
          "[foundation][neighbours]") {
  // The immersed boundary's inside test asks for every particle within a body's bounding circle,
  // many search radii wide. Discs from a fraction of a cell to wider than the box, centred inside,
  // at the edge and outside the box; positions moved by up to half the skin (a quarter of the
  // radius here) after the build; every periodic combination.
  const auto periodic = GENERATE(std::make_pair(false, false), std::make_pair(true, false),
                                 std::make_pair(false, true), std::make_pair(true, true));
  const auto layout = GENERATE(Layout::random, Layout::clustered);
  const int32_t n = 5000;
  const double lx = 1.0, ly = 0.6, radius = 0.03;
  Cloud c;
  fill_cloud(c, n, lx, ly, layout, 99u + uint32_t(layout));
  const SearchDomain domain{0.0, lx, 0.0, ly, periodic.first, periodic.second};
  NeighbourSearch search(domain, radius);
  search.sort_and_build(c.store, c.f.x, c.f.y);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pm(-1.0, 1.0), u01(0.0, 1.0);
  auto x = c.store[c.f.x], y = c.store[c.f.y];
  for (int32_t i = 0; i < n; ++i) {
    x[i] += 0.25 * radius * pm(rng) / std::sqrt(2.0);
    y[i] += 0.25 * radius * pm(rng) / std::sqrt(2.0);
  }
  const auto box = search.periodic_box();
  std::vector<int32_t> found;
  int64_t total = 0;
  for (int q = 0; q < 200; ++q) {
    const double within = (q % 5 == 0 ? 0.5 : q % 5 == 1 ? 2.0 : q % 5 == 2 ? 7.0 : q % 5 == 3 ? 20.0 : 40.0) * radius;
    const double px = -0.2 + 1.4 * u01(rng) * lx, py = -0.2 + 1.4 * u01(rng) * ly;
    found.clear();
    found.push_back(-7);  // what the call finds is appended
    search.particles_in_disc(px, py, within, x, y, found);
    std::vector<int32_t> expected{-7};
    for (int32_t j = 0; j < n; ++j) {
      double dx = px - x[j], dy = py - y[j];
      box.minimum_image(dx, dy);
      if (dx * dx + dy * dy <= within * within) expected.push_back(j);
    }
    INFO("query " << q << " at (" << px << ", " << py << "), within " << within << ", periodic " << periodic.first
                  << periodic.second);
    REQUIRE(found == expected);
    total += int64_t(expected.size()) - 1;
  }
  REQUIRE(total > 20000);  // the discs hold particles: the comparison is not of empty sets
}

TEST_CASE("neighbour search refuses a periodic box narrower than two radii", "[foundation][neighbours]") {
  REQUIRE_THROWS_WITH(NeighbourSearch(SearchDomain{0, 1.9, 0, 10, true, false}, 1.0),
                      Catch::Contains("periodic length in x 1.9"));
  REQUIRE_THROWS_WITH(NeighbourSearch(SearchDomain{0, 10, 0, 1.5, false, true}, 1.0),
                      Catch::Contains("periodic length in y 1.5"));
  REQUIRE_THROWS_WITH(NeighbourSearch(SearchDomain{0, 1, 0, 1, false, false}, -2.0), Catch::Contains("-2"));
}

TEST_CASE("Morton order makes neighbours close in memory", "[foundation][neighbours]") {
  const int32_t n = 100000;
  Cloud c;
  const auto layout = GENERATE(Layout::random, Layout::lattice);
  fill_cloud(c, n, 1.0, 1.0, layout, 99);
  if (layout == Layout::lattice) {  // lattice points in random order, as a random-order reference
    std::vector<int32_t> perm(static_cast<std::size_t>(n));
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), std::mt19937(5));
    c.store.permute(perm);
  }
  // The engine's configuration: support 2.6 lattice spacings (about 20 neighbours).
  const double radius = 2.6 / std::sqrt(double(n));
  NeighbourSearch search(SearchDomain{0, 1, 0, 1, false, false}, radius);
  auto mean_index_distance = [&] {
    search.build(c.store, c.f.x, c.f.y);
    const auto view = search.blocks();
    double sum = 0;
    int64_t count = 0;
    for (int32_t b = 0; b < view.n_blocks(); ++b)
      for (int64_t k = 0; k < view.rows(b); ++k)
        for (int32_t l = 0; l < kernels::block_lanes; ++l) {
          const int32_t i = b * kernels::block_lanes + l, j = view.row(b, k)[l];
          if (i >= n || i == j) continue;
          sum += std::abs(double(i) - double(j));
          ++count;
        }
    return sum / double(count);
  };
  const double random_order = mean_index_distance();
  search.sort(c.store, c.f.x, c.f.y);
  const double morton_order = mean_index_distance();
  std::printf("mean |i - j| over neighbour pairs, 1e5 particles (%s): random order %.1f, Morton order %.1f (ratio %.1f)\n",
              layout == Layout::lattice ? "lattice" : "random", random_order, morton_order, random_order / morton_order);
  // Z-order's mean is dominated by the few pairs that straddle the top-level seams of the curve
  // (index jumps of order N/4); it scales as N h / L, i.e. as sqrt(N x particles per cell), while a
  // random order gives N/3. At 1e5 particles and 2.6 spacings per support that theory puts the
  // ratio near 100 (measured 95-100 here, see the printed figures); the assertion takes 90 so
  // that the test fails on a real loss of locality (a broken sort gives ~1) and not on the
  // cloud's draw.
  REQUIRE(morton_order * 90.0 <= random_order);
}

TEST_CASE("Wendland quintic: partition of unity, zero gradient sum, support, derivative", "[foundation][kernel]") {
  const double dx0 = 1e-3;
  const auto w = kernels::WendlandQuintic::for_spacing(dx0);
  REQUIRE(w.h == Approx(2.6e-3));
  // Interior lattice point: sum over the whole lattice (including the point itself).
  double sum_w = 0, sum_gx = 0, sum_gy = 0;
  for (int a = -5; a <= 5; ++a)
    for (int b = -5; b <= 5; ++b) {
      const double rx = a * dx0, ry = b * dx0, r = std::hypot(rx, ry);
      sum_w += w.value(r) * dx0 * dx0;
      sum_gx += w.derivative_over_r(r) * rx * dx0 * dx0;
      sum_gy += w.derivative_over_r(r) * ry * dx0 * dx0;
    }
  std::printf("Wendland on a lattice, h = 2.6 dx0: sum W dx0^2 = %.6f, |sum grad W dx0^2| = %.2e 1/m\n", sum_w,
              std::hypot(sum_gx, sum_gy));
  // The lattice sum is a quadrature of the unit integral of W; its error for this C2 kernel at
  // 2.6 spacings per support is 1.05e-2 (an independent numpy sum gives 1.0104732), falling as
  // the sampling refines (checked below). The 1e-3 level is reached only past h = 4 dx0, so the
  // engine never relies on sum W V = 1: every operator is renormalised (docs/method.md §2-§4).
  REQUIRE(sum_w == Approx(1.0104731521070870).epsilon(1e-12));
  double previous_error = std::abs(sum_w - 1.0);
  for (double ratio : {4.0, 6.0, 8.0}) {
    const auto wr = kernels::WendlandQuintic(ratio * dx0);
    double s = 0;
    for (int a = -9; a <= 9; ++a)
      for (int b = -9; b <= 9; ++b) s += wr.value(std::hypot(a * dx0, b * dx0)) * dx0 * dx0;
    std::printf("  h = %.0f dx0: sum W dx0^2 - 1 = %.2e\n", ratio, s - 1.0);
    REQUIRE(std::abs(s - 1.0) < previous_error);
    previous_error = std::abs(s - 1.0);
  }
  REQUIRE(previous_error < 1e-3);
  // grad W has units of 1/m^3 so sum grad W dx0^2 has units 1/m: compare with the scale 1/h.
  REQUIRE(std::hypot(sum_gx, sum_gy) * w.h < 1e-12);

  // Non-negative, vanishing at and beyond the support, continuous derivative.
  for (int k = 0; k <= 1000; ++k) {
    const double r = 1.2 * w.h * k / 1000.0;
    REQUIRE(w.value(r) >= 0.0);
    if (r >= w.h) {
      REQUIRE(w.value(r) == 0.0);
      REQUIRE(w.derivative(r) == 0.0);
      REQUIRE(w.derivative_over_r(r) == 0.0);
    }
  }
  // W' against a central difference of W (error O(eps^2 W''') ~ 1e-8 relative here).
  for (int k = 1; k < 100; ++k) {
    const double r = w.h * k / 100.0, eps = 1e-6 * w.h;
    const double fd = (w.value(r + eps) - w.value(r - eps)) / (2 * eps);
    REQUIRE(w.derivative(r) == Approx(fd).epsilon(1e-6).margin(1e-8 * w.w_norm / w.h));
    REQUIRE(w.derivative_over_r(r) * r == Approx(w.derivative(r)).epsilon(1e-14));
  }
  // Normalisation: integral of W over the disc = 1 (midpoint rule in r).
  double integral = 0;
  const int m = 20000;
  for (int k = 0; k < m; ++k) {
    const double r = (k + 0.5) * w.h / m;
    integral += w.value(r) * 2 * M_PI * r * (w.h / m);
  }
  REQUIRE(integral == Approx(1.0).epsilon(1e-8));
}

TEST_CASE("threads: every block goes to exactly one pass call and parallel_max is exact on any team", "[foundation]") {
  // The pair passes' chunks (engine/parallel.hpp): each thread starts on its own territory and
  // then takes the others' leftovers; a chunk visited twice, or never, would add or lose a
  // block's sums. Team sizes beyond the 2 cores too, so that the territories are drained by
  // threads the machine runs one after the other.
  const int threads_before = max_threads();
  for (const int threads : {1, 2, 3, 5}) {
    set_threads(threads);
    for (const int32_t n_blocks : {0, 1, 255, 256, 257, 1000, 2269}) {
      std::vector<std::atomic<int>> visits(static_cast<std::size_t>(n_blocks));
      std::atomic<int> bad_ranges{0};
      for_each_block_range(n_blocks, [&](kernels::BlockRange r) {
        if (r.begin < 0 || r.end > n_blocks || r.begin >= r.end || r.end - r.begin > blocks_per_chunk) ++bad_ranges;
        for (int32_t b = std::max(0, r.begin); b < std::min(n_blocks, r.end); ++b) ++visits[std::size_t(b)];
      });
      INFO("threads " << threads << ", blocks " << n_blocks);
      CHECK(bad_ranges.load() == 0);
      CHECK(std::all_of(visits.begin(), visits.end(), [](const std::atomic<int>& v) { return v.load() == 1; }));
    }
    // parallel_max against the serial maximum: random values, one NaN (anywhere: the result is
    // NaN), all zeros of either sign (+0).
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> v(5000);
    for (auto& a : v) a = u(rng);
    const int32_t n = int32_t(v.size());
    CHECK(parallel_max(n, 0.0, [&](int32_t i) { return v[std::size_t(i)]; }) == *std::max_element(v.begin(), v.end()));
    CHECK(parallel_max(n, 2.0, [&](int32_t i) { return v[std::size_t(i)]; }) == 2.0);
    CHECK(parallel_max(0, -3.0, [&](int32_t i) { return v[std::size_t(i)]; }) == -3.0);
    for (const int32_t at : {0, 2499, 4999}) {
      auto w = v;
      w[std::size_t(at)] = std::numeric_limits<double>::quiet_NaN();
      CHECK(std::isnan(parallel_max(n, 0.0, [&](int32_t i) { return w[std::size_t(i)]; })));
    }
    const double zero = parallel_max(n, 0.0, [&](int32_t i) { return i % 2 ? -0.0 : 0.0; });
    CHECK(zero == 0.0);
    CHECK(!std::signbit(zero));
  }
  set_threads(threads_before);
}

TEST_CASE("aligned storage: SIMD-aligned when small, huge-page-aligned when large, and still a vector",
          "[foundation]") {
  // The kernels load 64-byte registers from field starts; the large arrays must start on a
  // 2 MiB boundary, or the kernel cannot back their first and last 2 MiB with huge pages.
  for (const std::size_t n : {std::size_t(1), std::size_t(7), std::size_t(1000), huge_page_bytes / sizeof(double) - 1,
                              huge_page_bytes / sizeof(double), std::size_t(300001)}) {
    aligned_vector<double> v(n);
    const auto address = reinterpret_cast<std::uintptr_t>(v.data());
    CHECK(address % simd_alignment == 0);
    if (n * sizeof(double) >= huge_page_bytes) {
      CHECK(address % huge_page_bytes == 0);
    }
    std::iota(v.begin(), v.end(), 0.0);
    v.resize(n + 5000, -1.0);  // a reallocation keeps the values
    const aligned_vector<double> copy = v;
    REQUIRE(copy.size() == n + 5000);
    CHECK(copy[n - 1] == double(n - 1));
    CHECK(copy[n] == -1.0);
  }
  aligned_vector<uint8_t> bytes(3 * huge_page_bytes + 1, uint8_t{7});  // not a multiple of the alignment
  CHECK(reinterpret_cast<std::uintptr_t>(bytes.data()) % huge_page_bytes == 0);
  CHECK(std::count(bytes.begin(), bytes.end(), uint8_t{7}) == std::ptrdiff_t(bytes.size()));
}
