#pragma once
// The smallest pair distance over the neighbour blocks, for the time step (eq. 29: dt is set by
// the current smallest pair distance). The neighbour search measures it while it lists; when the
// lists are reused from an earlier step (a skin, engine/simulation.hpp), the particles have
// moved since, and this pass measures it again at the current positions.
#include <cstdint>
#include <span>

#include "kernels/neighbour_blocks.hpp"

namespace ibsph::kernels {

// min |r_ij|^2 over the listed pairs of the blocks in `range` with |r_ij| < `below` (minimum
// image), i != j; infinity when there is none. The self pairs that pad the blocks are left out
// by index, so two distinct particles at the same position give 0, as the listing does.
[[nodiscard]] double min_pair_distance_squared(const NeighbourBlocksView& blocks, const PeriodicBox& box,
                                               std::span<const double> x, std::span<const double> y,
                                               double below, BlockRange range);

// The same over the pairs of which at least one particle has excluded = 0 (excluded is 0 or 1 per
// particle, padded like x): with open boundaries, two buffer particles, whose state is prescribed
// rather than integrated, do not set eq. 29's step.
[[nodiscard]] double min_pair_distance_squared_excluding(const NeighbourBlocksView& blocks, const PeriodicBox& box,
                                                         std::span<const double> x, std::span<const double> y,
                                                         std::span<const double> excluded, double below,
                                                         BlockRange range);

}  // namespace ibsph::kernels
