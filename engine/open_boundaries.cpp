// Open boundaries (docs/method.md §15): the buffers' state in each stage, particles crossing the
// lines, and particles entering and leaving the store.
#include <cmath>
#include <sstream>
#include <string>

#include "engine/parallel.hpp"
#include "engine/parameter_table.hpp"
#include "engine/simulation.hpp"

namespace ibsph {

namespace {

bool is_fluid(uint8_t kind) { return kind == static_cast<uint8_t>(ParticleKind::fluid); }

std::string boundary_path(std::size_t k) { return "open_boundaries[" + std::to_string(k) + "]"; }

// p moved along boundary b's line to the coordinate s (its depth kept).
Vec2 on_row(const OpenBoundary& b, Vec2 p, double s) {
  const bool across_x = b.side == OpenBoundary::Side::x_min || b.side == OpenBoundary::Side::x_max;
  return across_x ? Vec2{p.x, s} : Vec2{s, p.y};
}

// A value at a point from the fluid around it, exact for a linear field (the moment matrix of the
// kernel-weighted neighbours; Shepard's zeroth-order average where that matrix is singular, as
// with neighbours along one line only).
struct LinearFit {
  double value = 0, grad_x = 0, grad_y = 0;
  bool ok = false;  // at least one neighbour
};

}  // namespace

int32_t Simulation::add_open_boundary(const OpenBoundary& boundary) {
  if (prepared_) throw std::logic_error("open boundaries must be added before the first step");
  const std::size_t k = open_boundaries_.size();
  const std::string path = boundary_path(k);
  validate(boundary, path, params_.dx0, kernel_.h, params_.neighbour_skin_dx0);
  const bool across_x = boundary.side == OpenBoundary::Side::x_min || boundary.side == OpenBoundary::Side::x_max;
  if ((across_x && domain_.periodic_x) || (!across_x && domain_.periodic_y)) {
    throw ParameterError(path + ".side", std::string(choice_names(boundary.side)[std::size_t(boundary.side)]),
                         std::string("the domain is periodic in ") + (across_x ? "x" : "y") +
                             ": an open boundary must close a non-periodic side");
  }
  if (params_.hold_fluid_volume) {
    throw ParameterError("numerics.hold_fluid_volume", "true",
                         "must be false with open boundaries: the fluid's volume changes as particles enter and leave");
  }
  if (!zone_.valid()) {
    zone_ = store_.add_byte("zone", FieldRole::state, uint8_t(Zone::interior));
    buffer_row_ = store_.add_real("buffer_row");
  }
  open_boundaries_.push_back(boundary);
  return static_cast<int32_t>(k);
}

void Simulation::classify_open_boundary_particles() {
  if (open_boundaries_.empty()) return;
  int inflows = 0, outflows = 0;
  for (const auto& b : open_boundaries_) (b.kind == OpenBoundary::Kind::inflow ? inflows : outflows) += 1;
  if (inflows == 0 || outflows == 0) {
    throw ParameterError("open_boundaries", std::to_string(inflows) + " inflow(s), " + std::to_string(outflows) + " outflow(s)",
                         "a through-flow needs at least one inflow and one outflow");
  }
  const int32_t n = store_.size();
  const auto kind = store_[core_.kind];
  const auto x = store_[core_.x], y = store_[core_.y];
  auto zone = store_[zone_];
  auto owner = store_[core_.owner];
  auto row = store_[buffer_row_];
  std::vector<int64_t> count(open_boundaries_.size(), 0);
  for (int32_t i = 0; i < n; ++i) {
    if (!is_fluid(kind[i])) continue;
    for (std::size_t k = 0; k < open_boundaries_.size(); ++k) {
      const auto& b = open_boundaries_[k];
      const double depth = b.depth({x[i], y[i]});
      if (depth <= 0) continue;
      if (depth > (b.layers + 1e-6) * params_.dx0) {  // the back column itself lies on the depth, up to round-off
        throw ParameterError(boundary_path(k) + ".layers", std::to_string(b.layers),
                             "fluid particle " + describe_particle(i) + " lies " + format_number(depth) +
                                 " m behind the line, beyond the buffer's back: lay out the fluid up to it only");
      }
      zone[i] = uint8_t(b.kind == OpenBoundary::Kind::inflow ? Zone::inflow : Zone::outflow);
      owner[i] = int32_t(k);
      row[i] = b.along({x[i], y[i]});
      ++count[k];
      break;
    }
  }
  for (std::size_t k = 0; k < open_boundaries_.size(); ++k) {
    if (count[k] == 0 && open_boundaries_[k].kind == OpenBoundary::Kind::inflow) {
      throw ParameterError(boundary_path(k) + ".layers", std::to_string(open_boundaries_[k].layers),
                           "the inflow buffer holds no fluid particle: lay out the fluid through it");
    }
  }
}

void Simulation::pass_open_boundaries() {
  // Stage time: t^n in the predictor, t^{n+1} in the corrector (the time level of V*, V**).
  if (open_boundaries_.empty()) return;
  const double t = current_stage_ == Stage::predictor ? time_ : time_ + dt_;
  const int32_t n = store_.size();
  const auto zone = store_[zone_];
  const auto owner = store_[core_.owner];
  const auto x = store_[core_.x], y = store_[core_.y], mass = store_[core_.mass];
  auto vx = store_[core_.vx], vy = store_[core_.vy], rho = store_[core_.rho], p = store_[core_.p];
  const double h = kernel_.h, inv_c2 = 1.0 / (params_.c * params_.c);
  const auto box = search_.periodic_box();
  // The fit at mirror point g of the field q over the fluid (not the buffers) within the support,
  // weights W(r) m / rho. Reads only fluid particles, which this pass does not write.
  const auto fit = [&](Vec2 g, const auto& q) {
    near_scratch_.clear();
    search_.particles_near(g.x, g.y, h, x, y, near_scratch_);
    double m00 = 0, m01 = 0, m02 = 0, m11 = 0, m12 = 0, m22 = 0, r0 = 0, r1 = 0, r2 = 0;
    for (const int32_t j : near_scratch_) {
      if (!is_fluid(store_[core_.kind][std::size_t(j)]) || !in_open_fluid(zone[j])) continue;
      double dx = x[j] - g.x, dy = y[j] - g.y;
      box.minimum_image(dx, dy);
      const double w = kernel_.value(std::sqrt(dx * dx + dy * dy)) * mass[j] / rho[j];
      const double f = q(j);
      m00 += w, m01 += w * dx, m02 += w * dy, m11 += w * dx * dx, m12 += w * dx * dy, m22 += w * dy * dy;
      r0 += w * f, r1 += w * f * dx, r2 += w * f * dy;
    }
    LinearFit out;
    if (!(m00 > 0)) return out;
    out.ok = true;
    // Cramer's rule on the symmetric 3 x 3 moment system [f, f_x, f_y].
    const double c00 = m11 * m22 - m12 * m12, c01 = m02 * m12 - m01 * m22, c02 = m01 * m12 - m02 * m11;
    const double det = m00 * c00 + m01 * c01 + m02 * c02;
    // Relative to the scale of a full support's moments (m00 h^2)^2 m00: a near-singular system
    // (one line of neighbours) falls back to Shepard's average.
    if (std::abs(det) > 1e-6 * m00 * m00 * m00 * h * h * h * h) {
      const double c11 = m00 * m22 - m02 * m02, c12 = m01 * m02 - m00 * m12, c22 = m00 * m11 - m01 * m01;
      out.value = (c00 * r0 + c01 * r1 + c02 * r2) / det;
      out.grad_x = (c01 * r0 + c11 * r1 + c12 * r2) / det;
      out.grad_y = (c02 * r0 + c12 * r1 + c22 * r2) / det;
    } else {
      out.value = r0 / m00;
    }
    return out;
  };
  // Serial: a few layers of particles across the channel, and the same bits on any thread count.
  for (int32_t i = 0; i < n; ++i) {
    const uint8_t z = zone[i];
    if (z != uint8_t(Zone::inflow) && z != uint8_t(Zone::outflow)) continue;
    const auto& b = open_boundaries_[std::size_t(owner[i])];
    const Vec2 r{x[i], y[i]}, nin = b.inward_normal();
    const Vec2 g = r + (2 * b.depth(r)) * nin;  // the mirror point across the line, in the fluid
    if (z == uint8_t(Zone::inflow)) {
      const Vec2 v = b.inflow_velocity(t, b.along(r));
      vx[i] = v.x;
      vy[i] = v.y;
      const LinearFit f = fit(g, [&](int32_t j) { return p[j]; });
      if (f.ok) p[i] = f.value + dot(r - g, Vec2{f.grad_x, f.grad_y});  // first order, through the line
    } else {
      p[i] = b.pressure;
      const LinearFit fu = fit(g, [&](int32_t j) { return vx[j]; });
      const LinearFit fv = fit(g, [&](int32_t j) { return vy[j]; });
      if (fu.ok) vx[i] = fu.value;  // zero normal gradient: the mirror point's velocity
      if (fv.ok) vy[i] = fv.value;
    }
    rho[i] = params_.rho0 + (p[i] - params_.p0) * inv_c2;  // eq. 3
  }
}

void Simulation::cross_open_boundaries() {
  if (open_boundaries_.empty()) return;
  const int32_t n = store_.size();
  const auto kind = store_[core_.kind];
  const auto x = store_[core_.x], y = store_[core_.y], mass = store_[core_.mass];
  auto zone = store_[zone_];
  auto owner = store_[core_.owner];
  const double dx0 = params_.dx0;
  auto& t = open_totals_;
  // Serial, in index order: the totals have the same bits on any thread count.
  for (int32_t i = 0; i < n; ++i) {
    if (!is_fluid(kind[i])) continue;
    const Vec2 r{x[i], y[i]};
    const uint8_t z = zone[i];
    if (z == uint8_t(Zone::inflow)) {
      if (open_boundaries_[std::size_t(owner[i])].depth(r) <= 0) {  // into the fluid; owner kept for the spawn
        zone[i] = uint8_t(Zone::entered);
        t.entered_mass += mass[i];
        ++t.entered;
      }
    } else if (z == uint8_t(Zone::outflow)) {
      const auto& b = open_boundaries_[std::size_t(owner[i])];
      const double depth = b.depth(r);
      if (depth <= 0) {  // back into the fluid
        zone[i] = uint8_t(Zone::interior);
        owner[i] = -1;
        t.left_mass -= mass[i];
        --t.left;
      } else if (depth > b.layers * dx0) {
        zone[i] = uint8_t(Zone::leaving);
      }
    } else if (in_open_fluid(z)) {
      for (std::size_t k = 0; k < open_boundaries_.size(); ++k) {
        const auto& b = open_boundaries_[k];
        if (b.depth(r) <= 0) continue;
        if (z == uint8_t(Zone::entered) && owner[i] == int32_t(k)) {
          // Back into the buffer it came from before its replacement entered: the entry is undone.
          zone[i] = uint8_t(Zone::inflow);
          t.entered_mass -= mass[i];
          --t.entered;
          break;
        }
        // (A particle that entered reaches another line before the next list build only when the
        // lines are less than a fraction of a spacing apart; its replacement is then not made.)
        t.left_mass += mass[i];
        ++t.left;
        if (b.kind == OpenBoundary::Kind::outflow) {
          zone[i] = uint8_t(Zone::outflow);
          owner[i] = int32_t(k);
        } else {
          zone[i] = uint8_t(Zone::leaving);  // backflow through an inflow: the buffer does not take it
        }
        break;
      }
    }
  }
}

void Simulation::exchange_open_boundary_particles() {
  if (open_boundaries_.empty()) return;
  const int32_t n = store_.size();
  int32_t spawns = 0, removals = 0;
  {
    const auto zone = store_[zone_];
    for (int32_t i = 0; i < n; ++i) {
      spawns += zone[i] == uint8_t(Zone::entered);
      removals += zone[i] == uint8_t(Zone::leaving);
    }
  }
  if (spawns == 0 && removals == 0) return;
  store_.resize(n + spawns);  // spans are taken after it: the arrays may have moved
  auto zone = store_[zone_];
  auto owner = store_[core_.owner], id = store_[core_.id];
  auto x = store_[core_.x], y = store_[core_.y], vx = store_[core_.vx], vy = store_[core_.vy];
  auto rho = store_[core_.rho], p = store_[core_.p], mass = store_[core_.mass];
  auto kind = store_[core_.kind];
  auto row = store_[buffer_row_];
  const double inv_c2 = 1.0 / (params_.c * params_.c);
  int32_t j = n;
  for (int32_t i = 0; i < n; ++i) {
    if (zone[i] == uint8_t(Zone::inflow)) {
      // Back on its row: a particle whose entry was undone moved with the fluid meanwhile (here,
      // where the lists are rebuilt next, a particle may move).
      const Vec2 r = on_row(open_boundaries_[std::size_t(owner[i])], {x[i], y[i]}, row[i]);
      x[i] = r.x;
      y[i] = r.y;
      continue;
    }
    if (zone[i] != uint8_t(Zone::entered)) continue;
    // The replacement enters one buffer depth behind the particle that left the buffer, on that
    // particle's row of the buffer (it may have moved across the rows since it entered): every
    // row keeps its lattice spacing and the rows stay apart.
    const auto& b = open_boundaries_[std::size_t(owner[i])];
    const Vec2 r = on_row(b, Vec2{x[i], y[i]} - (b.layers * params_.dx0) * b.inward_normal(), row[i]);
    const Vec2 v = b.inflow_velocity(time_, b.along(r));
    kind[j] = static_cast<uint8_t>(ParticleKind::fluid);
    x[j] = r.x;
    y[j] = r.y;
    vx[j] = v.x;
    vy[j] = v.y;
    p[j] = p[i];
    rho[j] = params_.rho0 + (p[j] - params_.p0) * inv_c2;  // eq. 3
    mass[j] = params_.rho0 * params_.dx0 * params_.dx0;
    owner[j] = owner[i];
    zone[j] = uint8_t(Zone::inflow);
    row[j] = row[i];
    id[j] = next_id_++;
    ++j;
    zone[i] = uint8_t(Zone::interior);
    owner[i] = -1;
  }
  keep_scratch_.assign(std::size_t(n + spawns), 1);
  for (int32_t i = 0; i < n; ++i) keep_scratch_[std::size_t(i)] = zone[i] != uint8_t(Zone::leaving);
  store_.remove_unkept(keep_scratch_);
}

}  // namespace ibsph
