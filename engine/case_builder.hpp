#pragma once
// From a case to a Simulation ready to step, and the layout helpers it is made of, for C++
// users who build a case against the API (docs/case-format.md gives the rules in words).
//
//   DomainSpec d{{0, 1}, {0, 1}};                         // a unit square
//   auto sim = std::make_unique<Simulation>(p, search_domain_for(d, p.dx0));
//   add_box_walls(*sim, d, lid_driven);                    // four walls, corners once
//   fill_fluid(*sim, d, {}, {});                           // the lattice, dx0 from the walls
//
// The order of building is part of a case's identity (particle order, wall indices): walls in
// the order given, then the bodies, then the fluid.
#include <memory>
#include <span>

#include "engine/case_description.hpp"
#include "engine/neighbour_search.hpp"
#include "engine/simulation.hpp"

namespace ibsph {

// The domain with every periodic length rounded to a whole number of spacings (its maximum
// moved), so that the lattice and the walls tile the period.
DomainSpec rounded_domain(const DomainSpec& d, double dx0);
// The neighbour search's box: the rounded domain, widened by dx0 on its non-periodic sides so
// that the wall layers lie inside it, and by the buffer on an open side.
SearchDomain search_domain_for(const DomainSpec& d, double dx0);
// The case's domain with its open sides marked (DomainSpec::open_layers) from open_boundaries.
DomainSpec with_open_sides(const CaseDescription& c);
// Open boundary k of the case placed on the rounded domain: its line on the domain's edge, its
// span the domain's extent along that edge.
OpenBoundary placed_open_boundary(const CaseDescription& c, std::size_t k);

// Lattice sites of the fluid along one direction of the rounded domain: min + k dx0 for k = 1 ..
// n - 1 between walls (n = round(length / dx0)), min + (k + 1/2) dx0 for k = 0 .. n - 1 when
// periodic.
struct LatticeLine {
  double min = 0, dx0 = 0;
  int64_t first = 0, count = 0;  // k = first .. first + count - 1
  double offset = 0;             // 0, or 1/2 when periodic
  [[nodiscard]] double site(int64_t k) const { return min + (double(k) + offset) * dx0; }
};
LatticeLine lattice_line(const Interval& range, double dx0, bool periodic);
// The fluid lattice of the domain in x and in y: lattice_line, run on through the buffers of the
// open sides (min + k dx0 for k = -layers .. n + layers: the lattice crosses the line at a site).
std::pair<LatticeLine, LatticeLine> fluid_lattice(const DomainSpec& d, double dx0);

// The box of the case format on domain `d` (rounded): a layer of wall particles dx0 apart on each
// non-periodic side, the corners on the bottom and top sides; along a periodic direction the
// layer sits at the lattice's half-spacing offsets. Sides with the same velocity share one wall
// (walls are numbered in the order bottom, top, left, right of their first side). Adds a contact
// plane per side. An open side (DomainSpec::open_layers) has no wall and no plane; the walls
// along it run on through its buffer, and no corner is marked. Returns the number of walls added.
int add_box_walls(Simulation& sim, const DomainSpec& d, const WallSpec& box);
// A straight wall of the case format (one wall, its contact plane along the segment's line).
void add_segment_wall(Simulation& sim, const DomainSpec& d, const WallSpec& segment);
// The fluid on the lattice of `d`: sites inside a body or closer than dx0 / 2 to its surface are
// left out (direct method; with the immersed boundary the fluid fills the bodies, starting at
// their rigid velocity), and so are sites closer than dx0 to a segment wall. Velocity and
// pressure from `initial` (pressure P0 but for the Taylor-Green vortex). Returns the sites filled.
int64_t fill_fluid(Simulation& sim, const DomainSpec& d, const InitialVelocitySpec& initial,
                   std::span<const WallSpec> walls);

// The whole case, built in the order walls, bodies, fluid. The case should have passed
// check_case() (engine/case_checks.hpp): this only refuses what the Simulation itself refuses.
std::unique_ptr<Simulation> build_simulation(const CaseDescription& c);

}  // namespace ibsph
