// The cost of many bodies: a whole step of scenarios/sedimentation_box/case.json (100 bodies of
// four shapes, 2.3e4 particles) against the same box with only its first body (the lattice fills
// where the others were: with ib the particle count is the same, with the direct method, which
// leaves the fluid out of the bodies, 22 % larger), direct and ib, in nanoseconds per
// particle-step. What the bodies add per step is their surface passes (boundary pressure or the IB
// markers), the rigid-body update and the contact broad and narrow phases; the ratio of the two
// ns_per_particle_step figures is the measure (compare within one run: the machine drifts).
// With rebuild:1 every step sorts and rebuilds the neighbour lists (and the IB lists with them):
// the cost of a rebuilding step, which with the measured rebuilds_per_step splits a step's time
// into the held-list step and the rebuilds (the 100 bodies stir the fluid, so their box rebuilds
// more often than the one-body box).
// BM_bodies_pass times each pass of the stage pipeline alone, in ns per particle, to show where
// the difference goes; the passes run as in a corrector stage (after a whole step), so the body
// force pass keeps the step's contact forces (they are made in the predictor).
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "engine/case_builder.hpp"
#include "engine/case_reader.hpp"
#include "engine/parallel.hpp"
#include "engine/simulation.hpp"
#include "kernels/wendland.hpp"

namespace {

using namespace ibsph;

std::unique_ptr<Simulation> make_sedimentation(int bodies, const std::string& method) {
  json c = load_case_file(std::string(IBSPH_SOURCE_DIR) + "/scenarios/sedimentation_box/case.json");
  c["bodies"].erase(c["bodies"].begin() + bodies, c["bodies"].end());
  set_path(c, "solid.method", method);
  auto sim = build_simulation(read_case(c, "sedimentation_box"));
  for (int s = 0; s < 3; ++s) sim->step();  // sizes every buffer; the bodies start to move
  return sim;
}

void BM_bodies_step(benchmark::State& state) {
  set_threads(int(state.range(2)));
  const std::string method = state.range(1) ? "ib" : "direct";
  const bool rebuild_every_step = state.range(3) != 0;
  auto sim = make_sedimentation(int(state.range(0)), method);
  constexpr int steps_per_iteration = 10;
  const int64_t steps0 = sim->steps(), builds0 = sim->neighbour_builds();
  const int64_t ib_builds0 = sim->immersed_boundary().list_builds();
  for (auto _ : state) {
    for (int k = 0; k < steps_per_iteration; ++k) {
      if (rebuild_every_step) sim->invalidate_neighbour_lists();
      sim->step();
    }
  }
  const double steps = double(sim->steps() - steps0);
  state.counters["rebuilds_per_step"] = double(sim->neighbour_builds() - builds0) / steps;
  const double n = sim->store().size();
  state.SetLabel(method);
  state.counters["particles"] = n;
  // The same counters for both methods (the CSV reporter needs every counter in every run): 0
  // for the direct method.
  const auto& ib = sim->immersed_boundary();
  state.counters["markers"] = ib.marker_count();
  state.counters["forced"] = ib.forced_count();
  state.counters["ib_pairs"] = double(ib.interpolation_list().pairs());
  state.counters["ib_list_builds_per_step"] = double(ib.list_builds() - ib_builds0) / steps;
  state.SetItemsProcessed(int64_t(state.iterations() * steps_per_iteration * n));
  state.counters["ns_per_particle_step"] =
      benchmark::Counter(double(state.iterations()) * steps_per_iteration * n * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_bodies_step)
    ->ArgsProduct({{1, 100}, {0, 1}, {1, 2}, {0}})
    ->ArgsProduct({{1, 100}, {0, 1}, {2}, {1}})
    ->ArgNames({"bodies", "ib", "threads", "rebuild"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_bodies_pass(benchmark::State& state) {
  set_threads(int(state.range(3)));
  const std::string method = state.range(2) ? "ib" : "direct";
  auto sim = make_sedimentation(int(state.range(1)), method);
  sim->prepare_step();
  const auto passes = Simulation::pipeline_passes();
  const auto name = passes[std::size_t(state.range(0))];
  for (const auto pass : passes) sim->run_pass(pass);  // every input of every pass is computed
  for (auto _ : state) sim->run_pass(name);
  const double n = sim->store().size();
  state.SetLabel(method + " " + std::string(name));
  state.counters["ns_per_particle"] = benchmark::Counter(double(state.iterations()) * n * 1e-9,
                                                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_bodies_pass)
    ->ArgsProduct({benchmark::CreateDenseRange(0, int64_t(Simulation::pipeline_passes().size()) - 1, 1), {1, 100},
                   {0, 1}, {2}})
    ->ArgNames({"pass", "bodies", "ib", "threads"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

// The IB build of a step (markers, weights, inside particles) with 1 and 100 bodies; made 1: the
// pair lists made anew, as after a neighbour build; made 0: held, as on the other steps.
void BM_bodies_ib_build(benchmark::State& state) {
  set_threads(int(state.range(2)));
  const bool make = state.range(1) != 0;
  auto sim = make_sedimentation(int(state.range(0)), "ib");
  const auto& st = sim->store();
  const auto& f = sim->core_fields();
  const kernels::WendlandQuintic kernel(sim->support_radius());
  auto& ib = sim->immersed_boundary();
  int64_t build = sim->neighbour_builds();
  for (auto _ : state) {
    if (make) ++build;  // a new neighbour build number: the lists cannot be held
    ib.build(sim->search(), st[f.x], st[f.y], st[f.kind], st.size(), sim->bodies(), kernel, {build, 0.0});
  }
  state.counters["markers"] = ib.marker_count();
}
BENCHMARK(BM_bodies_ib_build)
    ->ArgsProduct({{1, 100}, {0, 1}, {2}})
    ->ArgNames({"bodies", "made", "threads"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
