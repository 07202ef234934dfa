// Symmetric pair evaluation against the engine's one-sided ELL passes (one of issue 23's
// candidates, docs/performance.md): each pair listed once, its geometry and kernel computed once
// and added to both particles, the i side in registers, the j side added into memory. Measured on
// the operators bench's cloud (1.2e5 particles, jittered lattice, periodic in x) with the pressure
// gradient G (docs/method.md §5.2): the pass with the fewest sums, so the one where adding into j
// costs least against the geometry it saves.
//
// The half list keeps the ELL layout (blocks of 8 lanes, rows of 8 indices) with two more rules:
// each pair is listed by one of its particles, and no index appears twice in a row (so the lanes'
// additions into j never collide); short lanes are padded with dummy particles beyond the support
// (one per lane, distinct), never with the particle itself. Which particle lists a pair: the
// parity rule ({a < b} by a when a + b is even) or an Euler orientation (each particle lists half
// its pairs to within one, so a block's rows are as few as they can be). One thread: this measures
// the arithmetic and the stores, not a reduction across threads.
//
// Benchmarks: BM_one_sided_pressure_gradient (the engine's pass; records 0 / 1: fields gathered,
// or the pair records as the pipeline runs it), BM_symmetric_pressure_gradient (euler 0 / 1; the
// j side by 128-bit loads and stores of (s_x, s_y); fails if G differs from the one-sided pass by
// more than rounding), BM_symmetric_hardware_scatter (the j side by AVX-512 gather and scatter),
// BM_probe_no_scatter (the symmetric loop with the j side left out: not a result, the cost of
// the half rows alone). Counters: entries (list slots, padding included), pairs_listed.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/jittered_lattice.hpp"
#include "engine/aligned.hpp"
#include "engine/neighbour_search.hpp"
#include "engine/particle_store.hpp"
#include "kernels/derivatives.hpp"
#include "kernels/renormalisation.hpp"

namespace {

using namespace ibsph;
using namespace ibsph::kernels;
using Field = aligned_vector<double>;

struct HalfList {
  std::vector<int64_t> block_begin;
  std::vector<int32_t> neighbour;
  int64_t entries = 0, pairs = 0;
};

struct Fixture : bench::JitteredLattice {
  int32_t n = 0, n_blocks = 0, padded = 0;
  Field volume, bxx, bxy, byy, p, rho, gx, gy, gx_ref, gy_ref;
  aligned_vector<uint8_t> flags;
  Field bhxx, bhxy, bhyy;
  // Symmetric pass: copies with 8 dummy particles after the padded ones, the records
  // (x, y, omega, P) of all of them, and the interleaved sums (s_x, s_y).
  Field xs, ys, vs, ps, rhos, records, sums;
  HalfList half;
  int half_balanced = -1;

  Fixture() {
    std::uniform_real_distribution<double> vol(0.9, 1.1), noise(-1, 1);
    n = side * side;
    n_blocks = search.blocks().n_blocks();
    padded = int32_t(store.padded_size());
    for (Field* q : {&volume, &bxx, &bxy, &byy, &bhxx, &bhxy, &bhyy, &p, &rho, &gx, &gy, &gx_ref, &gy_ref})
      q->assign(std::size_t(padded), 0.0);
    flags.assign(std::size_t(padded), 0);
    const auto x = store[f.x];
    const auto y = store[f.y];
    for (int32_t i = 0; i < n; ++i) {
      volume[i] = dx * dx * vol(rng);
      p[i] = 1e3 * std::cos(2 * x[i] + y[i]);
      rho[i] = 1000.0 * (1.0 + 0.01 * noise(rng));
    }
    for (int32_t i = n; i < padded; ++i) rho[i] = 1000.0;
    const PairContext c = ctx();
    renormalisation(c, {{bxx, bxy, byy}, {bhxx, bhxy, bhyy}, flags}, {0, n_blocks});
    pressure_gradient(c, b(), {p, rho}, {gx_ref, gy_ref}, {0, n_blocks});

    const int32_t total = padded + block_lanes;  // the dummies
    for (Field* q : {&xs, &ys, &vs, &ps, &rhos}) q->assign(std::size_t(total), 0.0);
    for (int32_t i = 0; i < padded; ++i) {
      xs[i] = x[i];
      ys[i] = y[i];
      vs[i] = volume[i];
      ps[i] = p[i];
      rhos[i] = rho[i];
    }
    for (int32_t l = 0; l < block_lanes; ++l) {  // far beyond the support in y (not periodic)
      xs[padded + l] = 0.5;
      ys[padded + l] = 1e6 + l;
      rhos[padded + l] = 1000.0;
    }
    records.assign(4 * std::size_t(total), 0.0);
    for (int32_t i = 0; i < total; ++i) {
      records[4 * i] = xs[i];
      records[4 * i + 1] = ys[i];
      records[4 * i + 2] = vs[i];
      records[4 * i + 3] = ps[i];
    }
    sums.assign(2 * std::size_t(total), 0.0);
    build_half_list(true);
  }

  [[nodiscard]] PairContext ctx() const {
    return PairContext{search.blocks(), search.periodic_box(), kernel, store[f.x], store[f.y], volume};
  }
  [[nodiscard]] SymTensorIn b() const { return {bxx, bxy, byy}; }

  // Which particle lists each pair: by the parity rule (balanced = false) or by an Euler
  // orientation (every particle lists half its pairs to within one: the odd-degree particles
  // joined to a virtual one, each closed trail of Hierholzer's walk oriented along the walk).
  std::vector<std::vector<int32_t>> owned_pairs(bool balanced) const {
    const NeighbourBlocksView nb = search.blocks();
    std::vector<int32_t> ea, eb;
    for (int32_t bk = 0; bk < n_blocks; ++bk)
      for (int l = 0; l < block_lanes; ++l) {
        const int32_t i = bk * block_lanes + l;
        if (i >= n) continue;
        for (int64_t k = 0; k < nb.rows(bk); ++k) {
          const int32_t j = nb.row(bk, k)[l];
          if (j > i && j < n) {
            ea.push_back(i);
            eb.push_back(j);
          }
        }
      }
    std::vector<std::vector<int32_t>> owned(static_cast<std::size_t>(n));
    const auto n_edges = std::size_t(ea.size());
    if (!balanced) {
      for (std::size_t e = 0; e < n_edges; ++e) {
        const bool even = (ea[e] + eb[e]) % 2 == 0;  // {a < b} listed by a when a + b is even
        owned[std::size_t(even ? ea[e] : eb[e])].push_back(even ? eb[e] : ea[e]);
      }
    } else {
      std::vector<int32_t> deg(std::size_t(n) + 1, 0);
      for (std::size_t e = 0; e < n_edges; ++e) ++deg[ea[e]], ++deg[eb[e]];
      for (int32_t v = 0; v < n; ++v)
        if (deg[v] % 2) {
          ea.push_back(v);
          eb.push_back(n);  // the virtual particle
        }
      std::fill(deg.begin(), deg.end(), 0);
      for (std::size_t e = 0; e < ea.size(); ++e) ++deg[ea[e]], ++deg[eb[e]];
      std::vector<int64_t> start(std::size_t(n) + 2, 0);
      for (int32_t v = 0; v <= n; ++v) start[v + 1] = start[v] + deg[v];
      std::vector<int32_t> inc(std::size_t(start[n + 1]));
      std::vector<int64_t> fill(start.begin(), start.end() - 1);
      for (std::size_t e = 0; e < ea.size(); ++e) {
        inc[std::size_t(fill[ea[e]]++)] = int32_t(e);
        inc[std::size_t(fill[eb[e]]++)] = int32_t(e);
      }
      std::vector<char> used(ea.size(), 0);
      std::vector<int64_t> next(start.begin(), start.end() - 1);
      std::vector<int32_t> stack;
      for (int32_t s0 = 0; s0 <= n; ++s0) {
        stack.push_back(s0);
        while (!stack.empty()) {
          const int32_t v = stack.back();
          while (next[v] < start[v + 1] && used[inc[next[v]]]) ++next[v];
          if (next[v] == start[v + 1]) {
            stack.pop_back();
            continue;
          }
          const int32_t e = inc[next[v]];
          used[e] = 1;
          const int32_t u = ea[e] == v ? eb[e] : ea[e];
          if (v < n && u < n) owned[v].push_back(u);  // oriented v -> u: v lists it
          stack.push_back(u);
        }
      }
    }
    for (auto& o : owned) std::sort(o.begin(), o.end());
    return owned;
  }

  void build_half_list(bool balanced) {
    half = {};
    half_balanced = balanced ? 1 : 0;
    const auto owned = owned_pairs(balanced);
    half.block_begin.assign(std::size_t(n_blocks) + 1, 0);
    std::vector<std::vector<int32_t>> lane(block_lanes);
    std::vector<int32_t> row(block_lanes);
    for (int32_t bk = 0; bk < n_blocks; ++bk) {
      for (int l = 0; l < block_lanes; ++l) {
        lane[l].clear();
        const int32_t i = bk * block_lanes + l;
        if (i < n) lane[l] = owned[std::size_t(i)];
        half.pairs += int64_t(lane[l].size());
        std::reverse(lane[l].begin(), lane[l].end());  // taken from the back
      }
      // Rows: each lane takes its next neighbour not already in the row, else a dummy.
      for (;;) {
        bool any = false;
        for (int l = 0; l < block_lanes; ++l) any = any || !lane[l].empty();
        if (!any) break;
        for (int l = 0; l < block_lanes; ++l) {
          row[l] = padded + l;
          auto& L = lane[l];
          for (auto it = L.rbegin(); it != L.rend(); ++it) {
            if (std::find(row.begin(), row.begin() + l, *it) != row.begin() + l) continue;
            row[l] = *it;
            L.erase(std::next(it).base());
            break;
          }
        }
        half.neighbour.insert(half.neighbour.end(), row.begin(), row.end());
      }
      half.block_begin[bk + 1] = int64_t(half.neighbour.size());
    }
    half.entries = int64_t(half.neighbour.size());
  }
};

Fixture& fixture() {
  static Fixture fx;
  return fx;
}

// The symmetric pressure gradient: s_i = sum_j omega_j c_ij r_ij and s_j = sum_i omega_i c_ij r_ij
// with c_ij = F (P_j - P_i) / rhobar_ij (the pair term of eq. 4 for G is antisymmetric in both
// r_ij and P_j - P_i, so both particles add the same c_ij r_ij, each with the other's volume);
// then G = B . s.
// scatter: 0 none (a probe), 1 the 8 lanes' (s_x, s_y) added by 128-bit loads and stores,
// 2 AVX-512 gather, add and scatter.
template <int scatter = 1>
void symmetric_pressure_gradient(Fixture& fx) {
  using detail::BatchIndex;
  const PeriodicBox box = fx.search.periodic_box();
  const WendlandQuintic kern = fx.kernel;
  double* const sums = fx.sums.data();
  std::fill(fx.sums.begin(), fx.sums.end(), 0.0);
  const double* const rec = fx.records.data();
  const double* const rho = fx.rhos.data();
  for (int32_t bk = 0; bk < fx.n_blocks; ++bk) {
    const int32_t i0 = bk * block_lanes;
    const batch_d xi = batch_d::load_unaligned(fx.xs.data() + i0);
    const batch_d yi = batch_d::load_unaligned(fx.ys.data() + i0);
    const batch_d vi = batch_d::load_unaligned(fx.vs.data() + i0);
    const batch_d pi = batch_d::load_unaligned(fx.ps.data() + i0);
    const batch_d rhoi = batch_d::load_unaligned(fx.rhos.data() + i0);
    batch_d sx(0.0), sy(0.0);
    const int32_t* row = fx.half.neighbour.data() + fx.half.block_begin[bk];
    const int32_t* const end = fx.half.neighbour.data() + fx.half.block_begin[bk + 1];
    for (; row != end; row += block_lanes) {
      const BatchIndex j{row};
      batch_d xj, yj, vj, pj;
      j.load_record(rec, xj, yj, vj, pj);
      batch_d ddx = xi - xj, ddy = yi - yj;
      box.minimum_image(ddx, ddy);
      const batch_d r = xsimd::sqrt(ddx * ddx + ddy * ddy);
      const batch_d c = kern.derivative_over_r(r) * batch_d(2.0) * (pj - pi) / (rhoi + j(rho));
      const batch_d cx = c * ddx, cy = c * ddy;
      sx += vj * cx;
      sy += vj * cy;
      const batch_d tx = vi * cx, ty = vi * cy;
      if constexpr (scatter == 0) {
        sx += tx;
        sy += ty;
        continue;
      }
#if defined(__AVX512F__)
      if constexpr (scatter == 2) {
        const __m256i idx = _mm256_slli_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(row)), 1);
        const __m512d ax = _mm512_i32gather_pd(idx, sums, 8), ay = _mm512_i32gather_pd(idx, sums + 1, 8);
        _mm512_i32scatter_pd(sums, idx, _mm512_add_pd(ax, tx), 8);
        _mm512_i32scatter_pd(sums + 1, idx, _mm512_add_pd(ay, ty), 8);
        continue;
      }
      const __m512d lo = _mm512_unpacklo_pd(tx, ty);  // (tx ty) of lanes 0 2 4 6
      const __m512d hi = _mm512_unpackhi_pd(tx, ty);  // lanes 1 3 5 7
      const auto add = [&](int32_t jj, __m128d v) {
        double* s = sums + 2 * std::size_t(jj);
        _mm_storeu_pd(s, _mm_add_pd(_mm_loadu_pd(s), v));
      };
      add(row[0], _mm512_castpd512_pd128(lo));
      add(row[1], _mm512_castpd512_pd128(hi));
      add(row[2], _mm512_extractf64x2_pd(lo, 1));
      add(row[3], _mm512_extractf64x2_pd(hi, 1));
      add(row[4], _mm512_extractf64x2_pd(lo, 2));
      add(row[5], _mm512_extractf64x2_pd(hi, 2));
      add(row[6], _mm512_extractf64x2_pd(lo, 3));
      add(row[7], _mm512_extractf64x2_pd(hi, 3));
#else
      alignas(64) double ax[simd_width], ay[simd_width];
      tx.store_aligned(ax);
      ty.store_aligned(ay);
      for (std::size_t l = 0; l < simd_width; ++l) {
        sums[2 * std::size_t(row[l])] += ax[l];
        sums[2 * std::size_t(row[l]) + 1] += ay[l];
      }
#endif
    }
    alignas(64) double ax[simd_width], ay[simd_width];
    sx.store_aligned(ax);
    sy.store_aligned(ay);
    for (int l = 0; l < block_lanes; ++l) {
      sums[2 * std::size_t(i0 + l)] += ax[l];
      sums[2 * std::size_t(i0 + l) + 1] += ay[l];
    }
  }
  for (int32_t i = 0; i < fx.padded; ++i) {
    const double s_x = sums[2 * std::size_t(i)], s_y = sums[2 * std::size_t(i) + 1];
    fx.gx[i] = fx.bxx[i] * s_x + fx.bxy[i] * s_y;
    fx.gy[i] = fx.bxy[i] * s_x + fx.byy[i] * s_y;
  }
}

// The engine's pass, with the pair records (x, y, omega, P) as the pipeline runs it (arg 1) or
// with every field gathered (arg 0).
void BM_one_sided_pressure_gradient(benchmark::State& state) {
  Fixture& fx = fixture();
  PairContext c = fx.ctx();
  Field records;
  if (state.range(0) == 1) {
    records.assign(4 * std::size_t(fx.padded), 0.0);
    pack_pair_records(c, fx.p, records, {0, fx.n_blocks});
    c.records = records;
  }
  for (auto _ : state) {
    pressure_gradient(c, fx.b(), {fx.p, fx.rho}, {fx.gx, fx.gy}, {0, fx.n_blocks});
    benchmark::ClobberMemory();
  }
  const NeighbourBlocksView nb = fx.search.blocks();
  state.counters["entries"] = double(nb.block_begin[std::size_t(fx.n_blocks)]);
  state.counters["pairs_listed"] = double(fx.search.pairs());
}

// Arg euler: the half list by the Euler orientation (1) or the parity rule (0).
void BM_symmetric_pressure_gradient(benchmark::State& state) {
  Fixture& fx = fixture();
  if (fx.half_balanced != int(state.range(0))) fx.build_half_list(state.range(0) == 1);
  symmetric_pressure_gradient(fx);
  double worst = 0, scale = 0;
  for (int32_t i = 0; i < fx.n; ++i) {
    worst = std::max({worst, std::abs(fx.gx[i] - fx.gx_ref[i]), std::abs(fx.gy[i] - fx.gy_ref[i])});
    scale = std::max({scale, std::abs(fx.gx_ref[i]), std::abs(fx.gy_ref[i])});
  }
  // Sums in another order: rounding only (a few ulps of the largest term).
  if (!(worst <= 1e-12 * scale)) {
    state.SkipWithError("symmetric G differs from the one-sided pass");
    return;
  }
  for (auto _ : state) {
    symmetric_pressure_gradient(fx);
    benchmark::ClobberMemory();
  }
  state.counters["entries"] = double(fx.half.entries);
  state.counters["pairs_listed"] = double(fx.half.pairs);
  state.counters["max_diff_rel"] = worst / scale;
}

void BM_probe_no_scatter(benchmark::State& state) {
  Fixture& fx = fixture();
  if (fx.half_balanced != int(state.range(0))) fx.build_half_list(state.range(0) == 1);
  for (auto _ : state) {
    symmetric_pressure_gradient<0>(fx);
    benchmark::ClobberMemory();
  }
}
void BM_symmetric_hardware_scatter(benchmark::State& state) {
  Fixture& fx = fixture();
  if (fx.half_balanced != 1) fx.build_half_list(true);
  for (auto _ : state) {
    symmetric_pressure_gradient<2>(fx);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_symmetric_hardware_scatter)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_probe_no_scatter)->ArgName("euler")->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_one_sided_pressure_gradient)->ArgName("records")->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_symmetric_pressure_gradient)->ArgName("euler")->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
