// Whole-step benchmark: one predictor-corrector step (both stages, Morton sort,
// neighbour search, Fickian shifting as in the scenarios) of a closed box of fluid with one wall
// layer, in particle-steps per second, from 3e4 to 2e6 particles, on 1 and 2 threads. Each pair
// pass of the pipeline is also timed alone, in pairs per second and as a flop rate against the
// machine's peak (counter peak_share: the rate over the FMA peak of as many threads, measured in
// the same process; BM_machine_peak shows the peak itself; flops_per_pair below gives the counting).
// GCC 12 false positive in its AVX-512 headers (GCC bug 105593), see kernels/derivatives.cpp.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ < 13
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include <xsimd/xsimd.hpp>

#include "engine/case_builder.hpp"
#include "engine/simulation.hpp"
#include "engine/parallel.hpp"

namespace {

using namespace ibsph;

// A square box of side n_side * dx0 with walls, filled with a Taylor-Green-like velocity field so
// that every term (pressure, viscosity, shifting) is active.
std::unique_ptr<Simulation> make_box(int32_t total_particles) {
  const auto n_side = static_cast<int32_t>(std::lround(std::sqrt(double(total_particles))));
  const double dx = 1.0 / n_side, side = n_side * dx;
  FluidParameters p;
  p.dx0 = dx;
  p.rho0 = 1000;
  p.mu = 1e-2;
  p.c = 1.0;
  p.shifting = ShiftingLaw::fickian;  // the scenarios' default law, A = 2
  p.fickian_a = 2;
  auto sim = std::make_unique<Simulation>(p, SearchDomain{-dx, side + dx, -dx, side + dx, false, false});
  add_box_walls(*sim, DomainSpec{{0, side}, {0, side}}, WallSpec{});  // closed, corners on bottom and top
  const double u = 0.05;
  for (int32_t a = 1; a < n_side; ++a)
    for (int32_t b = 1; b < n_side; ++b) {
      const double x = a * dx, y = b * dx;
      sim->add_fluid_particle({x, y}, {u * std::sin(M_PI * x) * std::cos(M_PI * y), -u * std::cos(M_PI * x) * std::sin(M_PI * y)});
    }
  return sim;
}

// ---- the machine's peak -----------------------------------------------------------------------
// Double-precision FMA throughput of one core with the build's SIMD width: 16 independent chains
// of batch FMAs (more than the FMA latency times the FMA ports, so the chains never wait), 2
// flops per lane per FMA. With 2 threads every thread runs its own chains: the peak of 2 cores.
double fma_chains(int64_t iterations) {
  using batch = xsimd::batch<double>;
  constexpr int chains = 16;
  batch acc[chains];
  for (int c = 0; c < chains; ++c) acc[c] = batch(1.0 + 1e-3 * c);
  const batch m(0.999999), a(1e-6);  // acc -> 1: no overflow, no denormals
  for (int64_t k = 0; k < iterations; ++k)
    for (int c = 0; c < chains; ++c) acc[c] = xsimd::fma(acc[c], m, a);
  batch sum(0.0);
  for (int c = 0; c < chains; ++c) sum += acc[c];
  return xsimd::hadd(sum);
}
constexpr double flops_per_fma_iteration = 16.0 * double(xsimd::batch<double>::size) * 2.0;

void BM_machine_peak(benchmark::State& state) {
  set_threads(int(state.range(0)));
  constexpr int64_t iterations = 1 << 22;
  double sink = 0;
  for (auto _ : state) {
#pragma omp parallel reduction(+ : sink)
    sink += fma_chains(iterations);
  }
  benchmark::DoNotOptimize(sink);
  state.counters["flops"] = benchmark::Counter(double(state.iterations()) * max_threads() * iterations *
                                                   flops_per_fma_iteration,
                                               benchmark::Counter::kIsRate);
}
BENCHMARK(BM_machine_peak)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

// The same peak measured once per thread count inside the process (the best of 5 runs of the
// chains), for the pass benchmarks' share of it: the share comes from the same run as the pass.
double machine_peak_flops(int threads) {
  static std::map<int, double> measured;
  if (const auto m = measured.find(threads); m != measured.end()) return m->second;
  set_threads(threads);
  constexpr int64_t iterations = 1 << 22;
  double best = 0, sink = 0;
  for (int k = 0; k < 5; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel reduction(+ : sink)
    sink += fma_chains(iterations);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::max(best, double(max_threads()) * iterations * flops_per_fma_iteration / seconds);
  }
  benchmark::DoNotOptimize(sink);
  return measured[threads] = best;
}

// Flops per listed pair of each pair pass, counted by hand from the pair functions in kernels/
// (add, subtract, multiply, divide and square root 1 each, an FMA 2; min/max/select/rounding 0),
// for the SIMD loop. Common to all: the pair geometry of renormalisation.hpp's pair_geometry
// (r_ij 2, minimum image 6, r^2 3, sqrt 1, F(r) 5, omega_j F 1) = 18.
//   renormalised_velocity_derivatives: geometry 18, v = w / r^2 2, the B/Bh moments 38,
//     grad V sums 12, the three v r r products 6, the Laplacian sums 12            = 88
//   pressure_gradient: geometry 18, 2 (P_j - P_i) / (rho_i + rho_j) w 5, sums 4   = 27
//   pressure_second_derivatives: geometry 18, v 2, G_j - G_i 2, pressure term 4,
//     eq. 10 sums 13, eq. 9 divergence sums 10                                     = 49
//   shifting_displacements (Fickian): geometry 18, sqrt 1, W(r) 9, (W/W0)^4 term 6,
//     sums 4                                                                        = 38
// Only real pairs are counted, not the padding entries of the blocks (which the loops also
// compute), so the rates are the useful flops.
const std::map<std::string, double, std::less<>> flops_per_pair = {
    {"renormalised_velocity_derivatives", 88},
    {"pressure_gradient", 27},
    {"pressure_second_derivatives", 49},
    {"shifting_displacements", 38},
};

void BM_whole_step(benchmark::State& state) {
  set_threads(int(state.range(1)));
  auto sim = make_box(int32_t(state.range(0)));
  sim->step();  // warm up: sizes every buffer
  const int64_t builds_before = sim->neighbour_builds();
  // Several steps per iteration, so that even the 2e6 case (one iteration per repetition) times
  // the lists' rebuilds at the rate the motion requires (about one in 5-7 steps here), not only
  // steps that reuse them.
  constexpr int steps_per_iteration = 10;
  for (auto _ : state)
    for (int k = 0; k < steps_per_iteration; ++k) sim->step();
  const double n = sim->store().size();
  // The vortex moves at up to 0.05 m/s = c / 20, the falling cylinder's Mach number: the lists
  // are rebuilt about as often as in that case (builds per step, docs/performance.md, "Whole runs at the paper's resolution").
  state.counters["builds_per_step"] =
      double(sim->neighbour_builds() - builds_before) / double(state.iterations() * steps_per_iteration);
  state.SetItemsProcessed(int64_t(state.iterations() * steps_per_iteration * n));  // particle-steps
  state.counters["particles"] = n;
  state.counters["pairs_per_particle"] = double(sim->search().pairs()) / n;
  state.counters["entries_per_particle"] = double(sim->search().entries()) / n;  // with the block padding
  // Cost per particle-step (the size sweep's flatness measure).
  state.counters["ns_per_particle_step"] =
      benchmark::Counter(double(state.iterations()) * steps_per_iteration * n * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_whole_step)
    ->ArgsProduct({{30000, 120000, 480000, 2000000}, {1, 2}})
    ->ArgNames({"particles", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_pipeline_pass(benchmark::State& state) {
  set_threads(int(state.range(1)));
  auto sim = make_box(120000);
  sim->step();
  sim->prepare_step();
  auto passes = Simulation::pipeline_passes();
  passes.push_back("shifting_displacements");
  const auto name = passes[std::size_t(state.range(0))];
  for (const auto pass : passes) sim->run_pass(pass);  // every input of every pass is computed
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) sim->run_pass(name);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  state.SetLabel(std::string(name));
  const double pairs = double(state.iterations()) * double(sim->search().pairs());
  state.SetItemsProcessed(int64_t(pairs));  // pairs per second
  if (const auto f = flops_per_pair.find(name); f != flops_per_pair.end()) {
    state.counters["flops"] = benchmark::Counter(pairs * f->second, benchmark::Counter::kIsRate);
    // the flop rate over the machine's peak on as many threads, measured in this process
    state.counters["peak_share"] = pairs * f->second / seconds / machine_peak_flops(int(state.range(1)));
  }
}
BENCHMARK(BM_pipeline_pass)
    // Every pass of the table, then the shifting's displacements.
    ->ArgsProduct({benchmark::CreateDenseRange(0, int64_t(Simulation::pipeline_passes().size()), 1), {1, 2}})
    ->ArgNames({"pass", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The start of a step: rebuild 1 = Morton sort + neighbour blocks + dt from the listing (a step
// that rebuilds); rebuild 0 = the lists reused: the displacement test + dt from a pass over them.
// (step() with the lists reused skips that pass: the predictor's first pair pass measures dx_min.)
void BM_prepare_step(benchmark::State& state) {
  set_threads(int(state.range(0)));
  const bool rebuild = state.range(1) != 0;
  auto sim = make_box(120000);
  sim->step();
  for (auto _ : state) {
    if (rebuild) sim->invalidate_neighbour_lists();
    sim->prepare_step();
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * sim->store().size());
}
BENCHMARK(BM_prepare_step)
    ->ArgsProduct({{1, 2}, {1, 0}})
    ->ArgNames({"threads", "rebuild"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
