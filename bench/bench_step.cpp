// Whole-step benchmark (issue 4): one predictor-corrector step (both stages, Morton sort,
// neighbour search, shifting) of a closed box of fluid with one wall layer, in particle-steps per
// second, at three sizes and 1 and 2 threads. Each pass of the stage pipeline is also timed alone.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "engine/fluid_simulation.hpp"
#include "engine/parallel.hpp"

namespace {

using namespace ibsph;

// A square box of side n_side * dx0 with walls, filled with a Taylor-Green-like velocity field so
// that every term (pressure, viscosity, shifting) is active.
std::unique_ptr<FluidSimulation> make_box(int32_t total_particles) {
  const auto n_side = static_cast<int32_t>(std::lround(std::sqrt(double(total_particles))));
  const double dx = 1.0 / n_side, side = n_side * dx;
  FluidParameters p;
  p.dx0 = dx;
  p.rho0 = 1000;
  p.mu = 1e-2;
  p.c = 1.0;
  p.beta = 0.02;
  auto sim = std::make_unique<FluidSimulation>(p, SearchDomain{-dx, side + dx, -dx, side + dx, false, false});
  const int32_t wall = sim->add_wall({});
  sim->add_wall_segment(wall, {0, 0}, {side, 0}, {0, 1});
  sim->add_wall_segment(wall, {0, side}, {side, side}, {0, -1});
  sim->add_wall_segment(wall, {0, dx}, {0, side - dx}, {1, 0});
  sim->add_wall_segment(wall, {side, dx}, {side, side - dx}, {-1, 0});
  const double u = 0.05;
  for (int32_t a = 1; a < n_side; ++a)
    for (int32_t b = 1; b < n_side; ++b) {
      const double x = a * dx, y = b * dx;
      sim->add_fluid_particle({x, y}, {u * std::sin(M_PI * x) * std::cos(M_PI * y), -u * std::cos(M_PI * x) * std::sin(M_PI * y)});
    }
  return sim;
}

void BM_whole_step(benchmark::State& state) {
  set_threads(int(state.range(1)));
  auto sim = make_box(int32_t(state.range(0)));
  sim->step();  // warm up: sizes every buffer
  for (auto _ : state) sim->step();
  const double n = sim->store().size();
  state.SetItemsProcessed(int64_t(state.iterations() * n));
  state.counters["particles"] = n;
  state.counters["pairs_per_particle"] = double(sim->search().pairs()) / n;
}
BENCHMARK(BM_whole_step)
    ->ArgsProduct({{30000, 120000, 480000}, {1, 2}})
    ->ArgNames({"particles", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_pipeline_pass(benchmark::State& state) {
  set_threads(int(state.range(1)));
  auto sim = make_box(120000);
  sim->step();
  sim->prepare_step();
  const auto passes = FluidSimulation::pipeline_passes();
  const auto name = passes[std::size_t(state.range(0))];
  for (const auto pass : passes) sim->run_pass(pass);  // every input of every pass is computed
  for (auto _ : state) sim->run_pass(name);
  state.SetLabel(std::string(name));
  state.SetItemsProcessed(int64_t(state.iterations()) * sim->search().pairs());  // pairs per second
}
BENCHMARK(BM_pipeline_pass)
    ->ArgsProduct({benchmark::CreateDenseRange(0, 8, 1), {1, 2}})
    ->ArgNames({"pass", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_prepare_step(benchmark::State& state) {  // Morton sort + neighbour blocks + dt
  set_threads(int(state.range(0)));
  auto sim = make_box(120000);
  sim->step();
  for (auto _ : state) sim->prepare_step();
  state.SetItemsProcessed(int64_t(state.iterations()) * sim->store().size());
}
BENCHMARK(BM_prepare_step)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
