#pragma once
// The operator benchmarks' particle cloud (bench_operators, bench_symmetric_pairs): 346 x 346
// particles on a lattice of spacing dx = 1 / 346, each moved by up to +-0.25 dx, periodic in x,
// closed in y without wall particles (so supports are cut there), Morton-sorted and listed for
// the support h = 2.6 dx. `rng` has drawn the positions; a benchmark draws its fields from it next.
#include <random>

#include "engine/neighbour_search.hpp"
#include "engine/particle_store.hpp"
#include "kernels/wendland.hpp"

namespace ibsph::bench {

struct JitteredLattice {
  static constexpr int side = 346;
  static constexpr double dx = 1.0 / side;
  std::mt19937_64 rng{2024};
  ParticleStore store;
  CoreFields f;
  NeighbourSearch search;
  kernels::WendlandQuintic kernel;

  static SearchDomain domain() {
    SearchDomain d;
    d.x_max = side * dx;
    d.y_max = side * dx;
    d.periodic_x = true;
    return d;
  }

  JitteredLattice()
      : f(CoreFields::register_in(store)),
        search(domain(), kernels::support_over_spacing * dx),
        kernel(kernels::WendlandQuintic::for_spacing(dx)) {
    std::uniform_real_distribution<double> jit(-0.25 * dx, 0.25 * dx);
    const int32_t n = side * side;
    store.resize(n);
    auto x = store[f.x];
    auto y = store[f.y];
    for (int32_t k = 0; k < n; ++k) {
      x[k] = (k % side + 0.5) * dx + jit(rng);
      y[k] = (k / side + 0.5) * dx + jit(rng);
    }
    search.sort(store, f.x, f.y);
    search.build(store, f.x, f.y);
  }
};

}  // namespace ibsph::bench
