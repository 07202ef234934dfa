// Particle shifting after the advection (docs/method.md §11): the Fickian law or eq. 30, at
// r^{n+1}, over lists that cover r^{n+1}.
#include <cmath>

#include "engine/parallel.hpp"
#include "engine/simulation.hpp"
#include "kernels/shifting.hpp"

namespace ibsph {

bool Simulation::shifting_enabled(double vmax2) const {
  const bool shifting_on = params_.shifting == ShiftingLaw::xu        ? params_.beta > 0
                           : params_.shifting == ShiftingLaw::fickian ? params_.fickian_a > 0
                                                                      : false;
  return shifting_on && vmax2 > 0;
}

bool Simulation::shifting_displacements(double vmax2) {
  // The shifting displacements dr of the fluid particles at r^{n+1} into shift_x_, shift_y_;
  // false when shifting is off (or nothing moves), and then dr is not computed.
  if (!shifting_enabled(vmax2)) return false;
  // Shifting at r^{n+1}, over lists that cover these positions (shift_fluid refreshes
  // them first; pairs beyond the support are dropped by the r < h test or by W = 0).
  const auto kind = store_[core_.kind];
  const double dt = dt_;
  const kernels::VectorOut dr{store_[shift_x_], store_[shift_y_]};
  const kernels::VectorIn normal{store_[core_.nx], store_[core_.ny]};
  if (params_.shifting == ShiftingLaw::xu) {
    const auto ctx = pair_context();
    const kernels::ShiftingIn in{kind, normal, params_.beta * std::sqrt(vmax2) * dt, params_.dx0};
    for_each_block_range(ctx.blocks.n_blocks(),
                         [&](kernels::BlockRange r) { kernels::shifting_displacement(ctx, in, dr, r); });
  } else {
    // omega_j from the end-of-step density (the volumes pass of the corrector is one stage old).
    pass_volumes();
    const auto ctx = pair_context_with_records(kind);
    const kernels::FickianShiftingIn in{kind, normal, params_.fickian_a * 0.5 * kernel_.h * std::sqrt(vmax2) * dt,
                                        kernel_.value(params_.dx0), 0.2, params_.dx0};
    for_each_block_range(ctx.blocks.n_blocks(),
                         [&](kernels::BlockRange r) { kernels::fickian_shifting_displacement(ctx, in, dr, r); });
  }
  return true;
}

void Simulation::shift_fluid(double vmax2) {
  if (!shifting_enabled(vmax2)) return;
  // The shifting sums run over the lists at the advected positions, so the lists must cover
  // them: this may sort the particles and rebuild (the spans are taken after it).
  refresh_neighbour_lists();
  shifting_displacements(vmax2);
  const int32_t n = store_.size();
  auto x = store_[core_.x], y = store_[core_.y];
  const auto sx = store_[shift_x_], sy = store_[shift_y_];
  const uint8_t* zone = zone_.valid() ? store_[zone_].data() : nullptr;  // buffers hold their lattice
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
  for (int32_t i = 0; i < n; ++i) {
    if (zone && !in_open_fluid(zone[i])) continue;
    x[i] += sx[i];
    y[i] += sy[i];
  }
}

}  // namespace ibsph
