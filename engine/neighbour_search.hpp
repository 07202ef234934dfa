#pragma once
// Cell grid in Morton order and the neighbour blocks built on it.
//
// The grid covers the domain box with square-ish cells no smaller than the search radius, so a
// particle's neighbours lie in its own and the 8 surrounding cells. sort() reorders the particle
// store by the Morton rank of each particle's cell (a counting sort: O(N + cells), buffers reused)
// so cells become contiguous index ranges; build() then writes the neighbour blocks
// (kernels/neighbour_blocks.hpp) for every particle: all j != i with |r_ij| < radius, with
// minimum-image distances across periodic directions.
#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "engine/aligned.hpp"
#include "engine/particle_store.hpp"
#include "kernels/neighbour_blocks.hpp"

namespace ibsph {

struct SearchDomain {
  double x_min = 0, x_max = 1;  // [m]; for a periodic direction the period is x_max - x_min
  double y_min = 0, y_max = 1;
  bool periodic_x = false;
  bool periodic_y = false;
};

class NeighbourSearch {
 public:
  // Throws std::invalid_argument if the box is empty, the radius is not positive, or a periodic
  // length is shorter than two radii (the minimum image would then be ambiguous).
  NeighbourSearch(const SearchDomain& domain, double radius);

  // Reorder every state field of `store` by the Morton rank of the particles' cells.
  void sort(ParticleStore& store, FieldId<double> x, FieldId<double> y);
  // Bin without reordering (the particles must already be sorted, e.g. right after sort()),
  // then list neighbours. Positions in a periodic direction may lie outside the box: they are
  // binned by their wrapped coordinate.
  void build(const ParticleStore& store, FieldId<double> x, FieldId<double> y);
  // sort() then build() in one: the same store order and the same blocks, without binning the
  // particles a second time (the sort's cells, permuted with the particles, are the build's).
  void sort_and_build(ParticleStore& store, FieldId<double> x, FieldId<double> y);

  [[nodiscard]] kernels::NeighbourBlocksView blocks() const;
  // After build(): appends to `out` every particle j with |p - r_j| < `within` (minimum image),
  // in a fixed order (adjacent cells by rank, then by slot), for points that are not particles
  // (the immersed-boundary markers). x, y are the current positions; they may differ from the
  // ones build() was given by up to (radius() - within) / 2 each (the lists' skin), and
  // `within` must not exceed radius(): the cells then still hold every such particle.
  void particles_near(double px, double py, double within, std::span<const double> x, std::span<const double> y,
                      std::vector<int32_t>& out) const;
  // After build(): appends to `out`, in increasing index order, every particle j with
  // |p - r_j| <= `within` (minimum image), for any `within` (a body's bounding circle), from the
  // cells that cover the disc grown by the search radius (more than the skin the particles may
  // have moved since the build).
  void particles_in_disc(double px, double py, double within, std::span<const double> x, std::span<const double> y,
                         std::vector<int32_t>& out) const;
  [[nodiscard]] kernels::PeriodicBox periodic_box() const { return box_; }
  [[nodiscard]] double radius() const { return radius_; }
  [[nodiscard]] int32_t cells_x() const { return nx_; }
  [[nodiscard]] int32_t cells_y() const { return ny_; }
  // Particles of the cell with Morton rank c: [cell_begin()[c], cell_begin()[c + 1]).
  [[nodiscard]] std::span<const int32_t> cell_begin() const { return cell_begin_; }
  // Total stored entries including padding, and real pairs.
  [[nodiscard]] int64_t entries() const { return block_begin_.empty() ? 0 : block_begin_.back(); }
  [[nodiscard]] int64_t pairs() const { return pairs_; }
  // Smallest |r_ij| over the listed pairs (infinity without pairs), for the time step (eq. 29).
  [[nodiscard]] double min_pair_distance() const { return min_pair_distance_; }
  // The listed pair i < j with the smallest distance at positions x, y (minimum image), found by a
  // scalar scan of the lists: for messages (coincident particles, a vanishing time step), not for
  // stepping. i = j = -1 when nothing is listed.
  struct ClosestPair {
    int32_t i = -1, j = -1;
    double distance = 0;
  };
  [[nodiscard]] ClosestPair closest_pair(std::span<const double> x, std::span<const double> y) const;

 private:
  static constexpr int32_t sub_cells_per_cell = 16;
  // Morton rank of the cell, and the Morton code of the 4 x 4 sub-cell within it.
  [[nodiscard]] std::pair<int32_t, int32_t> cell_of(double x, double y) const;
  void bin(std::span<const double> x, std::span<const double> y, int32_t n, bool order_within_cells);
  // Reorders by the bins of the last bin(order_within_cells = true) and leaves the bins as they
  // would be after binning the reordered particles again (order_ the identity).
  void permute_binned(ParticleStore& store);
  void copy_slot_positions(std::span<const double> x, std::span<const double> y, int32_t n);
  void list_neighbours(std::span<const double> x, std::span<const double> y, int32_t n);

  SearchDomain domain_;
  double radius_;
  kernels::PeriodicBox box_;
  int32_t nx_ = 1, ny_ = 1;
  double inv_cell_x_ = 1, inv_cell_y_ = 1;
  std::vector<int32_t> rank_of_cell_;                     // row-major cell -> Morton rank
  std::vector<std::array<int32_t, 9>> adjacent_;          // Morton rank -> distinct adjacent ranks (-1 = none)
  std::vector<int32_t> particle_cell_;                    // per particle: Morton rank of its cell
  std::vector<int32_t> particle_bucket_;                  // per particle: sub-cell code (scratch after a sort)
  std::vector<std::vector<int32_t>> bucket_count_;        // per thread and cell: counts, then next slots
  std::vector<int32_t> bucket_total_;                     // per thread: exclusive scan of range totals
  std::vector<int32_t> cell_begin_;                       // per cell rank, n_cells + 1
  std::vector<int32_t> order_;                            // sort permutation (old index per new slot)
  aligned_vector<double> slot_x_, slot_y_;                // positions by slot, NaN-padded (list_neighbours)
  std::vector<int32_t> block_rows_;                       // per block
  struct ThreadLists {                                    // one thread's share of a build
    // One block's lists: lane l's neighbours are lane[l][0, count[l]); each buffer keeps at
    // least simd_width spare entries, so a whole batch of hits can be stored at once.
    std::array<std::vector<int32_t>, kernels::block_lanes> lane;
    std::array<int32_t, kernels::block_lanes> count{};
    std::vector<int32_t> entries;  // [0, used): this build's blocks in the block layout
    std::size_t used = 0;
    int32_t first_block = 0;
    int64_t pairs = 0;
    double min_r2 = std::numeric_limits<double>::infinity();  // a thread that lists nothing adds no pair
  };
  std::vector<ThreadLists> per_thread_;
  std::vector<int64_t> block_begin_;
  aligned_vector<int32_t> neighbour_;
  int64_t pairs_ = 0;
  double min_pair_distance_ = 0;
  int32_t n_particles_ = 0;
};

}  // namespace ibsph
