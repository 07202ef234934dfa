#include "engine/immersed_boundary.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/parallel.hpp"

namespace ibsph {

namespace {

// Below this many markers (a few bodies) the markers' fluid search runs on one thread: a parallel
// region costs a few microseconds, more than the search of a few hundred markers.
constexpr std::size_t min_markers_per_parallel_search = 1024;
// Below this many bodies their inside searches run on one thread (same reason).
constexpr int32_t min_bodies_per_parallel_search = 8;

// Arrays the block passes write are sized to whole blocks, and never empty (a pass may gather
// index 0 of a padding lane).
std::size_t padded(std::size_t n) {
  const std::size_t lanes = kernels::block_lanes;
  return std::max(lanes, (n + lanes - 1) / lanes * lanes);
}

template <class V>
void resize_zero(V& v, std::size_t n) {
  v.assign(n, 0.0);
}

}  // namespace

// ---- IbBlockList ----------------------------------------------------------------------------

void IbBlockList::assign(std::span<const int32_t> lane_begin, std::span<const int32_t> entries) {
  constexpr int32_t lanes = kernels::block_lanes;
  lanes_ = lane_begin.empty() ? 0 : static_cast<int32_t>(lane_begin.size()) - 1;
  const int32_t n_blocks = (lanes_ + lanes - 1) / lanes;
  block_begin_.assign(std::size_t(n_blocks) + 1, 0);
  for (int32_t b = 0; b < n_blocks; ++b) {
    int32_t rows = 0;
    for (int32_t l = b * lanes; l < std::min(lanes_, (b + 1) * lanes); ++l)
      rows = std::max(rows, lane_begin[std::size_t(l) + 1] - lane_begin[std::size_t(l)]);
    block_begin_[std::size_t(b) + 1] = block_begin_[std::size_t(b)] + int64_t(rows) * lanes;
  }
  const auto total = std::size_t(block_begin_.back());
  neighbour_.assign(total, 0);
  weight_.assign(total, 0.0);
  count_.assign(padded(std::size_t(n_blocks) * lanes), 0);
  for (int32_t l = 0; l < lanes_; ++l) {
    const int32_t first = lane_begin[std::size_t(l)];
    const int32_t c = lane_begin[std::size_t(l) + 1] - first;
    count_[std::size_t(l)] = c;
    const int32_t pad = c > 0 ? entries[std::size_t(first)] : 0;
    const int32_t b = l / lanes;
    const int64_t rows = (block_begin_[std::size_t(b) + 1] - block_begin_[std::size_t(b)]) / lanes;
    for (int64_t k = 0; k < rows; ++k) {
      neighbour_[std::size_t(entry(l, int32_t(k)))] = k < c ? entries[std::size_t(first + k)] : pad;
    }
  }
  pairs_ = lanes_ > 0 ? lane_begin[std::size_t(lanes_)] - lane_begin[0] : 0;
}

kernels::IbPairList IbBlockList::view() const {
  return {kernels::NeighbourBlocksView{std::span<const int64_t>(block_begin_),
                                       std::span<const int32_t>(neighbour_.data(), neighbour_.size()), lanes_},
          std::span<const int32_t>(count_.data(), count_.size())};
}

// ---- ImmersedBoundary -----------------------------------------------------------------------

void ImmersedBoundary::add_markers(int32_t body, const SurfaceSamples& surface) {
  if (body < 0) throw std::invalid_argument("ImmersedBoundary::add_markers: negative body index");
  // Each body's markers are one contiguous range, in the order given (the force sums run over it).
  if (marker_range_.size() <= std::size_t(body)) marker_range_.resize(std::size_t(body) + 1, {0, 0});
  auto& range = marker_range_[std::size_t(body)];
  const auto first = static_cast<int32_t>(body_.size());
  if (range.end > range.begin && range.end != first) {
    throw std::invalid_argument("ImmersedBoundary::add_markers: body " + std::to_string(body) +
                                " already has markers that are not the last ones added");
  }
  if (range.end == range.begin) range.begin = first;
  range.end = first + static_cast<int32_t>(surface.points.size());
  for (std::size_t k = 0; k < surface.points.size(); ++k) {
    body_.push_back(body);
    local_x_.push_back(surface.points[k].x);
    local_y_.push_back(surface.points[k].y);
    ds_.push_back(surface.arc_lengths[k]);
  }
}

bool ImmersedBoundary::lists_hold(const NeighbourSearch& search, const std::vector<RigidBody>& bodies,
                                  const FluidDisplacement& fluid) const {
  if (!held_.valid || fluid.neighbour_build != held_.neighbour_build || held_.position.size() != bodies.size()) {
    return false;
  }
  // The farthest any marker has moved since the lists were made: the centre's displacement plus
  // the turn times the body's farthest marker (a chord is shorter than its arc).
  const auto box = search.periodic_box();
  double markers = 0;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    double dx = bodies[b].state.position.x - held_.position[b].x, dy = bodies[b].state.position.y - held_.position[b].y;
    box.minimum_image(dx, dy);
    const double moved = std::hypot(dx, dy) + std::abs(bodies[b].state.angle - held_.angle[b]) * marker_reach_[b];
    markers = std::max(markers, moved);
  }
  // A pair inside the support now was within h + markers + (the fluid's displacement since the
  // lists) when they were made; the fluid's is at most its displacement since the neighbour build
  // now plus that at the lists' making.
  return markers + fluid.since_neighbour_build + held_.fluid_at_build <= held_.slack;
}

void ImmersedBoundary::build(const NeighbourSearch& search, std::span<const double> x, std::span<const double> y,
                             std::span<const uint8_t> kind, int32_t n, const std::vector<RigidBody>& bodies,
                             const kernels::WendlandQuintic& kernel, const FluidDisplacement& fluid) {
  const auto nm = std::size_t(marker_count());
  const std::size_t pm = padded(nm);
  for (auto* v : {&mx_, &my_, &rx_, &ry_, &dvx_, &dvy_, &vx_, &vy_, &inv_s_, &mu_, &gx_, &gy_, &fx_, &fy_, &fx_sum_,
                  &fy_sum_})
    resize_zero(*v, pm);
  if (marker_reach_.size() != bodies.size()) {
    marker_reach_.assign(bodies.size(), 0.0);
    for (std::size_t k = 0; k < nm; ++k) {
      auto& reach = marker_reach_[std::size_t(body_[k])];
      reach = std::max(reach, std::hypot(local_x_[k], local_y_[k]));
    }
  }
  // Markers at r^n, rigidly with their body.
  body_rotation_.clear();
  for (const auto& b : bodies) body_rotation_.emplace_back(b.state.angle);
  for (std::size_t k = 0; k < nm; ++k) {
    const auto& b = bodies[std::size_t(body_[k])];
    const Vec2 r = body_rotation_[std::size_t(body_[k])]({local_x_[k], local_y_[k]});
    rx_[k] = r.x;
    ry_[k] = r.y;
    mx_[k] = b.state.position.x + r.x;
    my_[k] = b.state.position.y + r.y;
  }
  if (!lists_hold(search, bodies, fluid)) make_lists(search, x, y, kind, n, kernel, bodies, fluid);
  // Every step: the rows' positions, the weights W_kj at r^n (zero for a held pair beyond the
  // support), and the inside particles.
  const std::size_t nr = row_fluid_.size();
#pragma omp parallel for schedule(static) if (int64_t(nr) >= min_particles_per_parallel_loop)
  for (std::size_t r = 0; r < nr; ++r) {
    row_x_[r] = x[std::size_t(row_fluid_[r])];
    row_y_[r] = y[std::size_t(row_fluid_[r])];
  }
  const std::size_t pr = row_x_.size();
  const kernels::VectorIn markers{{mx_.data(), pm}, {my_.data(), pm}};
  const kernels::VectorIn rows{{row_x_.data(), pr}, {row_y_.data(), pr}};
  const kernels::IbPairList pairs = interp_.view();
  const auto w_interp = interp_.weight();
  for_each_block_range(interp_.blocks(), [&](kernels::BlockRange range) {
    kernels::ib_pair_weights(pairs, search.periodic_box(), kernel, markers, rows, w_interp, range);
  });
  // The spreading list's weights are the same numbers: W of the negated separation, which IEEE
  // arithmetic gives to the bit (minimum image and distance are odd and even in it). Computing
  // them is cheaper than gathering them through the transpose.
  const kernels::IbPairList transposed = spread_.view();
  const auto w_spread = spread_.weight();
  for_each_block_range(spread_.blocks(), [&](kernels::BlockRange range) {
    kernels::ib_pair_weights(transposed, search.periodic_box(), kernel, rows, markers, w_spread, range);
  });
  find_inside(search.periodic_box(), x, y, bodies);
  rows_have_mass_ = false;
  last_sweep_pending_ = false;
}

void ImmersedBoundary::make_lists(const NeighbourSearch& search, std::span<const double> x, std::span<const double> y,
                                  std::span<const uint8_t> kind, int32_t n, const kernels::WendlandQuintic& kernel,
                                  const std::vector<RigidBody>& bodies, const FluidDisplacement& fluid) {
  const auto nm = std::size_t(marker_count());
  // The lists reach h + slack: the search is exact for particles within (radius - reach) / 2 of
  // their positions at the neighbour build, so the slack is the skin less twice their displacement.
  const double skin = search.radius() - kernel.h;
  const double slack = std::max(0.0, skin - 2 * fluid.since_neighbour_build);
  const double reach = std::min(search.radius(), kernel.h + slack);  // h + skin may round above the radius
  held_.valid = true;
  held_.neighbour_build = fluid.neighbour_build;
  held_.slack = slack;
  held_.fluid_at_build = fluid.since_neighbour_build;
  held_.position.resize(bodies.size());
  held_.angle.resize(bodies.size());
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    held_.position[b] = bodies[b].state.position;
    held_.angle[b] = bodies[b].state.angle;
  }
  ++list_builds_;
  // Each marker's fluid particles from the cell grid; the rows are their union, by index.
  if (row_of_.size() != std::size_t(n)) row_of_.assign(std::size_t(n), -1);
  // The markers' searches are independent: each thread takes a contiguous share of the markers and
  // keeps its entries in marker order; the shares joined in thread order are the serial list.
  const int threads = nm >= std::size_t(min_markers_per_parallel_search) ? max_threads() : 1;
  thread_entries_.resize(std::size_t(std::max(threads, 1)));
  lane_begin_.assign(nm + 1, 0);
  int team = 1;
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    if (this_thread() == 0) team = region_threads();
    const kernels::BlockRange share = this_threads_share(int32_t(nm));
    auto& mine = thread_entries_[std::size_t(this_thread())];
    mine.clear();
    std::vector<int32_t> near;
    for (int32_t k = share.begin; k < share.end; ++k) {
      near.clear();
      search.particles_near(mx_[std::size_t(k)], my_[std::size_t(k)], reach, x, y, near);
      for (const int32_t j : near) {
        if (kind[std::size_t(j)] == static_cast<uint8_t>(ParticleKind::fluid)) mine.push_back(j);
      }
      lane_begin_[std::size_t(k) + 1] = int32_t(mine.size());  // this share's count so far
    }
  }
  entries_.clear();
  {
    // Shares in order: the per-share counts become offsets into the joined list.
    int32_t offset = 0;
    for (int t = 0; t < team; ++t) {  // the shares this_threads_share gave the team
      const int32_t n_markers = int32_t(nm);
      const int32_t chunk = (n_markers + team - 1) / team;
      const int32_t begin = std::min(n_markers, t * chunk), end = std::min(n_markers, begin + chunk);
      for (int32_t k = begin; k < end; ++k) lane_begin_[std::size_t(k) + 1] += offset;
      const auto& part = thread_entries_[std::size_t(t)];
      entries_.insert(entries_.end(), part.begin(), part.end());
      offset += int32_t(part.size());
    }
  }
  row_fluid_.clear();
  for (const int32_t j : entries_) {
    if (row_of_[std::size_t(j)] == -1) {
      row_of_[std::size_t(j)] = -2;
      row_fluid_.push_back(j);
    }
  }
  // In ascending order: a scan of the marks when the rows are many (with many bodies more than
  // half the fluid; the sort took a quarter of the lists' making there), else a sort.
  if (row_fluid_.size() * 16 > std::size_t(n)) {
    row_fluid_.clear();
    for (int32_t j = 0; j < n; ++j) {
      if (row_of_[std::size_t(j)] == -2) row_fluid_.push_back(j);
    }
  } else {
    std::sort(row_fluid_.begin(), row_fluid_.end());
  }
  const auto nr = row_fluid_.size();
  for (std::size_t r = 0; r < nr; ++r) row_of_[std::size_t(row_fluid_[r])] = int32_t(r);
  for (auto& e : entries_) e = row_of_[std::size_t(e)];
  for (const int32_t j : row_fluid_) row_of_[std::size_t(j)] = -1;  // ready for the next build
  const std::size_t pr = padded(nr);
  for (auto* v : {&row_x_, &row_y_, &row_vx_, &row_vy_, &row_volume_, &row_mass_, &row_ax_, &row_ay_, &row_acc_x_,
                  &row_acc_y_})
    resize_zero(*v, pr);
  // The interpolation list (its weights are set by build() every step).
  interp_.assign(lane_begin_, entries_);
  // The spreading list: the transpose (each row's markers in ascending order).
  fill_.assign(nr + 1, 0);
  for (const int32_t r : entries_) ++fill_[std::size_t(r) + 1];
  for (std::size_t r = 0; r < nr; ++r) fill_[r + 1] += fill_[r];
  std::vector<int32_t> pos(fill_.begin(), fill_.end() - 1);  // small: one entry per row
  candidates_.assign(entries_.size(), 0);                   // transposed entries
  for (std::size_t k = 0; k < nm; ++k) {
    for (int32_t q = lane_begin_[k]; q < lane_begin_[k + 1]; ++q) {
      candidates_[std::size_t(pos[std::size_t(entries_[std::size_t(q)])]++)] = int32_t(k);
    }
  }
  spread_.assign(fill_, candidates_);
  hold_inside_candidates(search, x, y, kind, bodies, slack);
}

void ImmersedBoundary::hold_inside_candidates(const NeighbourSearch& search, std::span<const double> x,
                                              std::span<const double> y, std::span<const uint8_t> kind,
                                              const std::vector<RigidBody>& bodies, double slack) {
  // Each body's fluid particles within its bounding circle grown by the slack, by index: while
  // the lists hold, every particle inside the body is among them (the argument of lists_hold).
  const auto nb = static_cast<int32_t>(bodies.size());
  if (inside_of_body_.size() < bodies.size()) inside_of_body_.resize(bodies.size());
#pragma omp parallel for schedule(dynamic, 1) if (nb >= min_bodies_per_parallel_search)
  for (int32_t k = 0; k < nb; ++k) {
    const RigidBody& b = bodies[std::size_t(k)];
    auto& candidates = inside_of_body_[std::size_t(k)].candidates;
    candidates.clear();
    search.particles_in_disc(b.state.position.x, b.state.position.y, b.shape->bounding_radius() + slack, x, y,
                             candidates);
    std::erase_if(candidates, [&](int32_t i) { return kind[std::size_t(i)] != static_cast<uint8_t>(ParticleKind::fluid); });
  }
}

void ImmersedBoundary::find_inside(const kernels::PeriodicBox& box, std::span<const double> x, std::span<const double> y,
                                   const std::vector<RigidBody>& bodies) {
  // Inside fluid particles (centre strictly inside the shape), by index, from the held
  // candidates. The bodies' lists are made apart (on the threads for many bodies) and joined in
  // body order, so the result is that of one serial loop.
  const auto nb = static_cast<int32_t>(bodies.size());
#pragma omp parallel for schedule(dynamic, 1) if (nb >= min_bodies_per_parallel_search)
  for (int32_t k = 0; k < nb; ++k) {
    const RigidBody& b = bodies[std::size_t(k)];
    InsideList& list = inside_of_body_[std::size_t(k)];
    list.index.clear();
    list.rx.clear();
    list.ry.clear();
    const Rotation to_body(-b.state.angle);
    for (const int32_t i : list.candidates) {
      double dx = x[std::size_t(i)] - b.state.position.x, dy = y[std::size_t(i)] - b.state.position.y;
      box.minimum_image(dx, dy);
      if (b.shape->contains(to_body({dx, dy}))) {
        list.index.push_back(i);
        list.rx.push_back(dx);
        list.ry.push_back(dy);
      }
    }
  }
  inside_begin_.assign(1, 0);
  inside_.clear();
  inside_rx_.clear();
  inside_ry_.clear();
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    const InsideList& list = inside_of_body_[k];
    inside_.insert(inside_.end(), list.index.begin(), list.index.end());
    inside_rx_.insert(inside_rx_.end(), list.rx.begin(), list.rx.end());
    inside_ry_.insert(inside_ry_.end(), list.ry.begin(), list.ry.end());
    inside_begin_.push_back(static_cast<int32_t>(inside_.size()));
  }
}

void ImmersedBoundary::interpolate(kernels::LoopKind loop) {
  const std::size_t pm = mx_.size(), pr = row_x_.size();
  const kernels::IbInterpolateIn in{interp_.view(),
                                    interp_.weight(),
                                    {{row_vx_.data(), pr}, {row_vy_.data(), pr}},
                                    {row_volume_.data(), pr},
                                    {row_mass_.data(), pr}};
  const kernels::IbInterpolateOut out{
      {{vx_.data(), pm}, {vy_.data(), pm}}, {inv_s_.data(), pm}, {mu_.data(), pm}};
  // Each block of markers sums its own pairs: on the threads in chunks, the same bits on any count.
  for_each_block_range(interp_.blocks(), [&](kernels::BlockRange range) { kernels::ib_interpolate(in, out, range, loop); });
}

void ImmersedBoundary::spread(kernels::LoopKind loop) {
  const std::size_t pm = mx_.size(), pr = row_x_.size();
  const kernels::IbSpreadIn in{spread_.view(), spread_.weight(), {row_volume_.data(), pr},
                               {{gx_.data(), pm}, {gy_.data(), pm}}};
  const kernels::VectorOut acceleration{{row_ax_.data(), pr}, {row_ay_.data(), pr}};
  // Each block of rows gathers its own markers (the transposed list): as for interpolation.
  for_each_block_range(spread_.blocks(), [&](kernels::BlockRange range) { kernels::ib_spread(in, acceleration, range, loop); });
}

void ImmersedBoundary::run_interpolation_pass(kernels::LoopKind loop) { interpolate(loop); }
void ImmersedBoundary::run_spreading_pass(kernels::LoopKind loop) { spread(loop); }

ImmersedBoundary::Slip ImmersedBoundary::last_stage_slip() {
  // The forced stage velocity: row_vx_, row_vy_ plus the last sweep's update (apply() leaves it
  // to here); dvx_, dvy_ are the targets of the last apply().
  if (last_sweep_pending_) {
    for (std::size_t r = 0; r < row_fluid_.size(); ++r) {
      row_vx_[r] += dt_ * row_ax_[r];
      row_vy_[r] += dt_ * row_ay_[r];
    }
    last_sweep_pending_ = false;
  }
  interpolate();
  const auto nm = std::size_t(marker_count());
  Slip slip;
  double slip2 = 0;
  for (std::size_t k = 0; k < nm; ++k) {
    const double s2 = (vx_[k] - dvx_[k]) * (vx_[k] - dvx_[k]) + (vy_[k] - dvy_[k]) * (vy_[k] - dvy_[k]);
    slip2 += s2;
    slip.max = std::max(slip.max, std::sqrt(s2));
  }
  slip.rms = nm > 0 ? std::sqrt(slip2 / double(nm)) : 0.0;
  return slip;
}

IbStageTotals ImmersedBoundary::apply(const StageIn& in, std::span<double> ax, std::span<double> ay,
                                      std::span<const IbTarget> targets, std::vector<RigidBody>& bodies) {
  if (in.sweeps < 1) throw std::invalid_argument("ImmersedBoundary::apply: sweeps must be >= 1");
  IbStageTotals totals;
  totals.sweeps = in.sweeps;
  totals.pairs = interp_.pairs();
  const auto nm = std::size_t(marker_count());
  const std::size_t nr = row_fluid_.size(), pm = mx_.size();
  const bool rows_parallel = int64_t(nr) >= min_particles_per_parallel_loop;
  const bool rows_have_mass = rows_have_mass_;  // the masses are the same in both stages of a step
  rows_have_mass_ = true;
  dt_ = in.dt;
  // V*_j: the stage velocity without the body.
#pragma omp parallel for if (rows_parallel)
  for (std::size_t r = 0; r < nr; ++r) {
    const auto j = std::size_t(row_fluid_[r]);
    row_vx_[r] = in.base_vx[j] + in.dt * ax[j];
    row_vy_[r] = in.base_vy[j] + in.dt * ay[j];
    row_volume_[r] = in.volume[j];
    if (!rows_have_mass) row_mass_[r] = in.mass[j];
    row_acc_x_[r] = 0;
    row_acc_y_[r] = 0;
  }
  // V^d_k = V_b + Omega_b x R_k.
  for (std::size_t k = 0; k < nm; ++k) {
    const IbTarget& t = targets[std::size_t(body_[k])];
    dvx_[k] = t.velocity.x - t.angular_velocity * ry_[k];
    dvy_[k] = t.velocity.y + t.angular_velocity * rx_[k];
    fx_sum_[k] = 0;
    fy_sum_[k] = 0;
  }
  const kernels::IbMarkerForcesIn forces_in{{{dvx_.data(), pm}, {dvy_.data(), pm}},
                                            {{vx_.data(), pm}, {vy_.data(), pm}},
                                            {inv_s_.data(), pm},
                                            {mu_.data(), pm},
                                            in.dt};
  const kernels::IbMarkerForcesOut forces_out{{{gx_.data(), pm}, {gy_.data(), pm}}, {{fx_.data(), pm}, {fy_.data(), pm}}};
  for (int sweep = 0; sweep < in.sweeps; ++sweep) {
    interpolate();                                                      // eq. 20
    kernels::ib_marker_forces(forces_in, forces_out, 0, int32_t(nm));  // eqs. 21, 25
    for (std::size_t k = 0; k < nm; ++k) {
      fx_sum_[k] += fx_[k];
      fy_sum_[k] += fy_[k];
      totals.magnitude += std::sqrt(fx_[k] * fx_[k] + fy_[k] * fy_[k]);  // a scale only: no hypot
    }
    spread();  // eqs. 22-23
    if (sweep + 1 == in.sweeps) break;  // the last sweep's rows are finished below
#pragma omp parallel for if (rows_parallel)
    for (std::size_t r = 0; r < nr; ++r) {  // eq. 24 on the stage velocity, for the next sweep
      row_acc_x_[r] += row_ax_[r];
      row_acc_y_[r] += row_ay_[r];
      row_vx_[r] += in.dt * row_ax_[r];
      row_vy_[r] += in.dt * row_ay_[r];
    }
  }
  // The forcing (with the last sweep's) joins the fluid acceleration (the stage update then gives
  // eq. 24); the total on the fluid is summed in fixed chunks of rows, in order. The stage
  // velocity's last update is left to last_stage_slip(), its only reader.
  const auto chunks = int32_t((nr + sum_chunk - 1) / sum_chunk);
  on_fluid_chunk_.assign(std::size_t(chunks), Vec2{});
#pragma omp parallel for schedule(static) if (rows_parallel)
  for (int32_t c = 0; c < chunks; ++c) {
    Vec2 on_fluid{};
    const std::size_t end = std::min(nr, std::size_t(c + 1) * sum_chunk);
    for (std::size_t r = std::size_t(c) * sum_chunk; r < end; ++r) {
      const auto j = std::size_t(row_fluid_[r]);
      row_acc_x_[r] += row_ax_[r];
      row_acc_y_[r] += row_ay_[r];
      ax[j] += row_acc_x_[r];
      ay[j] += row_acc_y_[r];
      on_fluid += row_mass_[r] * Vec2{row_acc_x_[r], row_acc_y_[r]};
    }
    on_fluid_chunk_[std::size_t(c)] = on_fluid;
  }
  for (const Vec2 f : on_fluid_chunk_) totals.on_fluid += f;  // fixed chunks: the same on any thread count
  last_sweep_pending_ = true;
  // Bodies, eqs. 18-19: each body's markers in order, then its confined fluid with its total
  // acceleration; the bodies apart (on the threads when they are many).
  const auto nb = static_cast<int32_t>(std::min(bodies.size(), marker_range_.size()));
  on_bodies_of_.assign(std::size_t(nb), Vec2{});
#pragma omp parallel for schedule(dynamic, 4) if (nb >= min_bodies_per_parallel_search)
  for (int32_t b = 0; b < nb; ++b) {
    const kernels::BlockRange markers = marker_range_[std::size_t(b)];
    if (markers.end == markers.begin) continue;
    auto& body = bodies[std::size_t(b)];
    body.force = {};
    body.torque = 0;
    for (auto k = std::size_t(markers.begin); k < std::size_t(markers.end); ++k) {
      const Vec2 f{fx_sum_[k], fy_sum_[k]};
      body.force += f;
      body.torque += cross({rx_[k], ry_[k]}, f);
    }
    on_bodies_of_[std::size_t(b)] = body.force;
    for (int32_t q = inside_begin_[std::size_t(b)]; q < inside_begin_[std::size_t(b) + 1]; ++q) {
      const auto i = std::size_t(inside_[std::size_t(q)]);
      const Vec2 f = in.mass[i] * Vec2{ax[i], ay[i]};
      body.force += f;
      body.torque += cross({inside_rx_[std::size_t(q)], inside_ry_[std::size_t(q)]}, f);
    }
  }
  for (const Vec2 f : on_bodies_of_) totals.on_bodies += f;
  return totals;
}

}  // namespace ibsph
