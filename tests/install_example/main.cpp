// A lid-driven cavity written against the engine's C++ API, built against the installed package
// (find_package(ibsph)): the walls and the fluid laid out by the geometry helpers, the validated
// defaults, a short run into an output folder.
//   cavity_against_the_api OUT          runs 0.2 s of a 20 x 20 cavity into OUT, exit 0
//   cavity_against_the_api OUT corners  the walls drawn as four segments corner to corner: two
//                                       particles on each corner, refused with exit 2
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "engine/case_builder.hpp"
#include "engine/case_checks.hpp"
#include "engine/case_reader.hpp"
#include "engine/run_driver.hpp"
#include "engine/simulation.hpp"

using namespace ibsph;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s OUT [corners]\n", argv[0]);
    return 2;
  }
  const bool corner_to_corner = argc > 2 && std::strcmp(argv[2], "corners") == 0;
  try {
    // ---- the fluid and the numerics: U = 1 m/s, L = 1 m, Re = 100; the rest the defaults ----
    FluidParameters p;
    p.dx0 = 0.05;
    p.rho0 = 1;
    p.mu = 0.01;
    p.c = 10;
    // ---- geometry: the unit square, its lid moving ----
    const DomainSpec square{{0, 1}, {0, 1}};
    Simulation sim(p, search_domain_for(square, p.dx0));
    std::vector<WallSpec> walls;
    if (!corner_to_corner) {
      WallSpec box;
      box.top_velocity = {1, 0};
      walls.push_back(box);
      add_box_walls(sim, square, box);
    } else {
      const Vec2 corner[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      for (int k = 0; k < 4; ++k) {
        WallSpec side;
        side.type = WallType::segment;
        side.from = corner[k];
        side.to = corner[(k + 1) % 4];
        side.normal = {-(side.to.y - side.from.y), side.to.x - side.from.x};  // left of the direction: inward
        side.velocity = k == 2 ? Vec2{1, 0} : Vec2{};  // the lid
        walls.push_back(side);
        add_segment_wall(sim, square, side);
      }
    }
    fill_fluid(sim, square, {}, walls);
    check_particle_layout(sim);
    // ---- the run ----
    RunSettings run;
    run.out = argv[1];
    run.t_end = 0.2;
    run.output_interval = 0.05;
    run.quiet = true;
    run.overwrite = true;
    const int status = run_to_end(sim, run, json{{"name", "cavity_against_the_api"}});
    std::printf("%d particles, %lld steps to t = %g s, mean density %.6f\n", sim.store().size(),
                static_cast<long long>(sim.steps()), sim.time(), sim.monitor().mean_density);
    return status;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
