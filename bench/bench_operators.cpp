// Google Benchmark of the SPH operator passes: each pass alone on a jittered lattice of
// 1.2e5 particles (346 x 346, +-0.25 dx, volumes +-10 %, periodic in x, walls in y, h = 2.6 dx):
// renormalisation B, Bh (eqs. 5, 7), gradient / vector gradient / divergence / G (eq. 4, eq. 9,
// docs/method.md §5.2), Laplacian / vector Laplacian / eq. 10 (eq. 6), and the stage-6 trio (vector
// Laplacian of V + eq. 10 + eq. 9) as three passes and as one fused pass.
//
// Args: threads (OpenMP, 1 or 2), simd (1 = xsimd loop, 0 = scalar loop). items = neighbour
// pairs (j != i within the search radius, padding entries excluded), so items_per_second is
// pairs/s; for the stage-6 benchmarks one item is one pair of the whole stage (three outputs).
#include <algorithm>
#include <cmath>
#include <random>

#include <benchmark/benchmark.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "bench/jittered_lattice.hpp"
#include "engine/aligned.hpp"
#include "engine/neighbour_search.hpp"
#include "engine/particle_store.hpp"
#include "kernels/derivatives.hpp"
#include "kernels/renormalised_velocity_derivatives.hpp"
#include "kernels/renormalisation.hpp"

namespace {

using namespace ibsph;
using namespace ibsph::kernels;
using Field = aligned_vector<double>;

// Blocks split into chunks run by an OpenMP static schedule (the engine's pattern).
template <class F>
void parallel_blocks(int32_t n_blocks, F&& f) {
  constexpr int32_t chunk = 64;
  const int32_t n_chunks = (n_blocks + chunk - 1) / chunk;
#pragma omp parallel for schedule(static)
  for (int32_t c = 0; c < n_chunks; ++c) f(BlockRange{c * chunk, std::min(n_blocks, (c + 1) * chunk)});
}

struct Fixture : bench::JitteredLattice {
  int32_t n_blocks = 0;
  int64_t pairs = 0;
  Field volume, bxx, bxy, byy, bhxx, bhxy, bhyy;
  aligned_vector<uint8_t> flags;
  Field u, ux, uy, p, rho;             // inputs
  Field gx, gy, g4[4], pgx, pgy;       // first-derivative outputs, also second-derivative inputs
  Field out1, out2, out3, out4, div;   // outputs

  Fixture() {
    std::uniform_real_distribution<double> vol(0.9, 1.1), noise(-1, 1);
    const int32_t n = side * side;
    n_blocks = search.blocks().n_blocks();
    pairs = search.pairs();
    const auto padded = std::size_t(store.padded_size());
    for (Field* q : {&volume, &bxx, &bxy, &byy, &bhxx, &bhxy, &bhyy, &u, &ux, &uy, &p, &rho, &gx, &gy, &g4[0], &g4[1],
                     &g4[2], &g4[3], &pgx, &pgy, &out1, &out2, &out3, &out4, &div}) {
      q->assign(padded, 0.0);
    }
    flags.assign(padded, 0);
    const auto x = store[f.x];
    const auto y = store[f.y];
    for (int32_t i = 0; i < n; ++i) {
      volume[i] = dx * dx * vol(rng);
      u[i] = std::sin(6 * x[i]) * std::cos(5 * y[i]);
      ux[i] = std::cos(4 * y[i]);
      uy[i] = std::sin(3 * x[i]) * y[i];
      p[i] = 1e3 * std::cos(2 * x[i] + y[i]);
      rho[i] = 1000.0 * (1.0 + 0.01 * noise(rng));
    }
    for (std::size_t i = std::size_t(n); i < padded; ++i) rho[i] = 1000.0;
    const PairContext c = ctx();
    const BlockRange all{0, n_blocks};
    renormalisation(c, {{bxx, bxy, byy}, {bhxx, bhxy, bhyy}, flags}, all);
    gradient(c, b(), u, {gx, gy}, all);
    vector_gradient(c, b(), {ux, uy}, {g4[0], g4[1], g4[2], g4[3]}, all);
    pressure_gradient(c, b(), {p, rho}, {pgx, pgy}, all);
  }
  [[nodiscard]] PairContext ctx() const {
    return PairContext{search.blocks(), search.periodic_box(), kernel, store[f.x], store[f.y], volume};
  }
  [[nodiscard]] SymTensorIn b() const { return {bxx, bxy, byy}; }
  [[nodiscard]] SymTensorIn bh() const { return {bhxx, bhxy, bhyy}; }
  [[nodiscard]] VectorGradientIn grad_v() const { return {g4[0], g4[1], g4[2], g4[3]}; }
};

Fixture& fixture() {
  static Fixture fx;
  return fx;
}

// One benchmark: `pass(ctx, range, loop)` over all blocks, threads and loop kind from the args.
template <class Pass>
void run(benchmark::State& state, Pass&& pass) {
  Fixture& fx = fixture();
  const int threads = int(state.range(0));
  const LoopKind loop = state.range(1) ? LoopKind::simd : LoopKind::scalar;
#ifdef _OPENMP
  omp_set_num_threads(threads);
#else
  if (threads != 1) {
    state.SkipWithError("built without OpenMP");
    return;
  }
#endif
  const PairContext c = fx.ctx();
  for (auto _ : state) {
    parallel_blocks(fx.n_blocks, [&](BlockRange r) { pass(fx, c, r, loop); });
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * fx.pairs);
  state.counters["particles"] = double(fx.store.size());
  state.counters["pairs"] = double(fx.pairs);
}

void BM_renormalisation(benchmark::State& state) {
  run(state, [](Fixture& fx, const PairContext& c, BlockRange r, LoopKind loop) {
    renormalisation(c, {{fx.bxx, fx.bxy, fx.byy}, {fx.bhxx, fx.bhxy, fx.bhyy}, fx.flags}, r, {}, loop);
  });
}
void BM_gradient(benchmark::State& state) {
  run(state, [](Fixture& fx, const PairContext& c, BlockRange r, LoopKind loop) {
    gradient(c, fx.b(), fx.u, {fx.out1, fx.out2}, r, loop);
  });
}
void BM_vector_gradient(benchmark::State& state) {
  run(state, [](Fixture& fx, const PairContext& c, BlockRange r, LoopKind loop) {
    vector_gradient(c, fx.b(), {fx.ux, fx.uy}, {fx.out1, fx.out2, fx.out3, fx.out4}, r, loop);
  });
}
void BM_divergence(benchmark::State& state) {
  run(state, [](Fixture& fx, const PairContext& c, BlockRange r, LoopKind loop) {
    divergence(c, fx.b(), {fx.ux, fx.uy}, fx.div, r, loop);
  });
}
void BM_pressure_gradient(benchmark::State& state) {
  run(state, [](Fixture& fx, const PairContext& c, BlockRange r, LoopKind loop) {
    pressure_gradient(c, fx.b(), {fx.p, fx.rho}, {fx.out1, fx.out2}, r, loop);
  });
}
void BM_laplacian(benchmark::State& state) {
  run(state, [](Fixture& fx, const PairContext& c, BlockRange r, LoopKind loop) {
    laplacian(c, fx.bh(), fx.u, VectorIn{fx.gx, fx.gy}, fx.out1, r, loop);
  });
}
void BM_vector_laplacian(benchmark::State& state) {
  run(state, [](Fixture& fx, const PairContext& c, BlockRange r, LoopKind loop) {
    vector_laplacian(c, fx.bh(), {fx.ux, fx.uy}, fx.grad_v(), {fx.out1, fx.out2}, r, loop);
  });
}
void BM_pressure_laplacian(benchmark::State& state) {
  run(state, [](Fixture& fx, const PairContext& c, BlockRange r, LoopKind loop) {
    pressure_laplacian(c, fx.bh(), {fx.p, fx.rho}, VectorIn{fx.pgx, fx.pgy}, fx.out3, r, loop);
  });
}
void BM_stage6_separate(benchmark::State& state) {
  run(state, [](Fixture& fx, const PairContext& c, BlockRange r, LoopKind loop) {
    vector_laplacian(c, fx.bh(), {fx.ux, fx.uy}, fx.grad_v(), {fx.out1, fx.out2}, r, loop);
    pressure_laplacian(c, fx.bh(), {fx.p, fx.rho}, VectorIn{fx.pgx, fx.pgy}, fx.out3, r, loop);
    divergence(c, fx.b(), VectorIn{fx.pgx, fx.pgy}, fx.out4, r, loop);
  });
}
void BM_stage6_fused(benchmark::State& state) {
  run(state, [](Fixture& fx, const PairContext& c, BlockRange r, LoopKind loop) {
    second_derivatives_fused(c, {fx.b(), fx.bh(), {fx.ux, fx.uy}, fx.grad_v(), {fx.p, fx.rho}, {fx.pgx, fx.pgy}},
                             {{fx.out1, fx.out2}, fx.out3, fx.out4}, r, loop);
  });
}

// The engine's two fused stage passes (passes 3 and 6 of docs/method.md §12.2, as the pipeline runs them).
void BM_first_pass_fused(benchmark::State& state) {  // B, Bh, <grad V>, <lap V>
  static Field tb[8];  // its own outputs: B, Bh, <lap V> (the gradient goes to out1..4)
  static aligned_vector<uint8_t> tf;
  run(state, [](Fixture& fx, const PairContext& c, BlockRange r, LoopKind loop) {
    if (tf.size() != fx.flags.size()) {
      for (auto& t : tb) t.assign(fx.flags.size(), 0.0);
      tf.assign(fx.flags.size(), 0);
    }
    renormalised_velocity_derivatives(c, {fx.ux, fx.uy},
                                      {{{tb[0], tb[1], tb[2]}, {tb[3], tb[4], tb[5]}, tf},
                                       {fx.out1, fx.out2, fx.out3, fx.out4},
                                       {tb[6], tb[7]}},
                                      r, {}, loop);
  });
}
void BM_pressure_pass_fused(benchmark::State& state) {  // eqs. 10 and 9
  run(state, [](Fixture& fx, const PairContext& c, BlockRange r, LoopKind loop) {
    pressure_second_derivatives(c, fx.b(), fx.bh(), {fx.p, fx.rho}, VectorIn{fx.pgx, fx.pgy}, fx.out3, fx.out4, r,
                                loop);
  });
}

void args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"threads", "simd"});
  for (int simd : {1, 0})
    for (int threads : {1, 2}) b->Args({threads, simd});
  b->UseRealTime()->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_renormalisation)->Apply(args);
BENCHMARK(BM_gradient)->Apply(args);
BENCHMARK(BM_vector_gradient)->Apply(args);
BENCHMARK(BM_divergence)->Apply(args);
BENCHMARK(BM_pressure_gradient)->Apply(args);
BENCHMARK(BM_laplacian)->Apply(args);
BENCHMARK(BM_vector_laplacian)->Apply(args);
BENCHMARK(BM_pressure_laplacian)->Apply(args);
BENCHMARK(BM_stage6_separate)->Apply(args);
BENCHMARK(BM_stage6_fused)->Apply(args);
BENCHMARK(BM_first_pass_fused)->Apply(args);
BENCHMARK(BM_pressure_pass_fused)->Apply(args);

}  // namespace

BENCHMARK_MAIN();
