#include "engine/fluid_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <cstring>
#include <sstream>
#include <type_traits>

#include "engine/checkpoint.hpp"
#include "engine/parallel.hpp"
#include "kernels/boundary_pressure.hpp"
#include "kernels/derivatives.hpp"
#include "kernels/pair_distance.hpp"
#include "kernels/renormalised_velocity_derivatives.hpp"
#include "kernels/shifting.hpp"

namespace ibsph {

namespace {

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void require_positive(double v, const char* name, const char* unit) {
  if (!(v > 0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string(name) + " must be positive and finite, got " + fmt(v) + " " + unit);
  }
}

const FluidParameters& validated(const FluidParameters& p) {
  require_positive(p.dx0, "particle spacing dx0", "m");
  require_positive(p.rho0, "reference density rho0", "kg/m^3");
  require_positive(p.c, "speed of sound c", "m/s");
  if (!(p.mu >= 0) || !std::isfinite(p.mu)) {
    throw std::invalid_argument("dynamic viscosity mu must be non-negative and finite, got " + fmt(p.mu) + " Pa s");
  }
  if (!(p.alpha > 0 && p.alpha < 1)) {
    throw std::invalid_argument("time-step factor alpha must lie in (0, 1), got " + fmt(p.alpha));
  }
  if (!(p.beta >= 0) || !std::isfinite(p.beta)) {
    throw std::invalid_argument("shifting coefficient beta must be non-negative, got " + fmt(p.beta));
  }
  if (!(p.fickian_a >= 0) || !std::isfinite(p.fickian_a)) {
    throw std::invalid_argument("Fickian shifting coefficient A must be non-negative, got " + fmt(p.fickian_a));
  }
  require_positive(p.dt_factor, "debug time-step factor", "");
  if (p.ib_sweeps < 1) {
    throw std::invalid_argument("IB forcing sweeps must be at least 1, got " + std::to_string(p.ib_sweeps));
  }
  if (!(p.ib_marker_spacing >= 0) || !std::isfinite(p.ib_marker_spacing)) {
    throw std::invalid_argument("IB marker spacing must be non-negative (0 = dx0), got " + fmt(p.ib_marker_spacing) +
                                " m");
  }
  if (!(p.neighbour_skin_dx0 >= 0) || !std::isfinite(p.neighbour_skin_dx0)) {
    throw std::invalid_argument("neighbour-list skin must be non-negative, got " + fmt(p.neighbour_skin_dx0) + " dx0");
  }
  if (!(p.ib_marker_retraction >= 0) || !std::isfinite(p.ib_marker_retraction)) {
    throw std::invalid_argument("IB marker retraction must be non-negative, got " + fmt(p.ib_marker_retraction) + " m");
  }
  return p;
}

// Fluid particles are those of kind 0; every pointwise loop goes over the real particles only.
bool is_fluid(uint8_t kind) { return kind == static_cast<uint8_t>(ParticleKind::fluid); }

}  // namespace

FluidSimulation::FluidSimulation(const FluidParameters& params, const SearchDomain& domain)
    : params_(validated(params)),
      domain_(domain),
      kernel_(kernels::WendlandQuintic::for_spacing(params.dx0)),
      f_(CoreFields::register_in(store_)),
      search_(domain, kernels::WendlandQuintic::for_spacing(params.dx0).h + params_.neighbour_skin_dx0 * params.dx0) {
  ref_x_ = store_.add_real("body_frame_x");
  ref_y_ = store_.add_real("body_frame_y");
  ref_nx_ = store_.add_real("body_frame_nx");
  ref_ny_ = store_.add_real("body_frame_ny");
  built_x_ = store_.add_real("neighbour_build_x");
  built_y_ = store_.add_real("neighbour_build_y");
  const auto scratch = [&](const char* name, double fill = 0.0) {
    return store_.add_real(name, FieldRole::scratch, fill);
  };
  volume_ = scratch("volume");
  bxx_ = scratch("b_xx");
  bxy_ = scratch("b_xy");
  byy_ = scratch("b_yy");
  bhxx_ = scratch("bh_xx");
  bhxy_ = scratch("bh_xy");
  bhyy_ = scratch("bh_yy");
  renorm_flags_ = store_.add_byte("renormalisation_flags", FieldRole::scratch);
  dvx_dx_ = scratch("dvx_dx");
  dvx_dy_ = scratch("dvx_dy");
  dvy_dx_ = scratch("dvy_dx");
  dvy_dy_ = scratch("dvy_dy");
  lap_vx_ = scratch("lap_vx");
  lap_vy_ = scratch("lap_vy");
  gx_ = scratch("grad_p_over_rho_x");
  gy_ = scratch("grad_p_over_rho_y");
  div_grad_p_ = scratch("div_grad_p_over_rho");
  div_g_ = scratch("div_grad_p_over_rho_renormalised");
  ax_ = scratch("ax");
  ay_ = scratch("ay");
  drho_dt_ = scratch("drho_dt");
  vx_n_ = scratch("vx_n");
  vy_n_ = scratch("vy_n");
  rho_n_ = scratch("rho_n", 1.0);
  bax_ = scratch("boundary_ax");
  bay_ = scratch("boundary_ay");
  p_lagged_ = scratch("p_lagged");
  shift_x_ = scratch("shift_x");
  shift_y_ = scratch("shift_y");
}

// ---- building -------------------------------------------------------------------------------

int32_t FluidSimulation::append_particle(ParticleKind kind, int32_t owner, Vec2 position, Vec2 velocity,
                                         double pressure) {
  if (prepared_) throw std::logic_error("particles and bodies must be added before the first step");
  const int32_t i = store_.size();
  store_.resize(i + 1);
  store_[f_.x][i] = position.x;
  store_[f_.y][i] = position.y;
  store_[f_.vx][i] = velocity.x;
  store_[f_.vy][i] = velocity.y;
  store_[f_.p][i] = pressure;
  store_[f_.rho][i] = params_.rho0 + (pressure - params_.p0) / (params_.c * params_.c);  // eq. 3
  store_[f_.mass][i] = params_.rho0 * params_.dx0 * params_.dx0;  // volume dx0^2 (DESIGN 3.11)
  store_[f_.kind][i] = static_cast<uint8_t>(kind);
  store_[f_.owner][i] = owner;
  store_[f_.id][i] = i;
  return i;
}

void FluidSimulation::add_fluid_particle(Vec2 position, Vec2 velocity, double pressure) {
  append_particle(ParticleKind::fluid, -1, position, velocity, pressure);
}

int32_t FluidSimulation::add_wall(const WallMotion& motion) {
  walls_.push_back(motion);
  return static_cast<int32_t>(walls_.size()) - 1;
}

void FluidSimulation::add_wall_particle(int32_t wall, Vec2 position, Vec2 normal) {
  if (wall < 0 || wall >= static_cast<int32_t>(walls_.size())) {
    throw std::invalid_argument("add_wall_particle: no wall " + std::to_string(wall));
  }
  const double norm = std::hypot(normal.x, normal.y);
  if (!(norm > 0)) throw std::invalid_argument("add_wall_particle: zero normal");
  const int32_t i =
      append_particle(ParticleKind::wall, wall, position, walls_[std::size_t(wall)].velocity, params_.p0);
  store_[f_.nx][i] = normal.x / norm;
  store_[f_.ny][i] = normal.y / norm;
  store_[f_.arc_length][i] = params_.dx0;
}

void FluidSimulation::add_wall_segment(int32_t wall, Vec2 a, Vec2 b, Vec2 normal) {
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  const auto intervals = static_cast<int64_t>(std::llround(length / params_.dx0));
  if (intervals == 0) {
    add_wall_particle(wall, a, normal);
    return;
  }
  for (int64_t k = 0; k <= intervals; ++k) {
    const double s = double(k) / double(intervals);
    add_wall_particle(wall, {a.x + s * (b.x - a.x), a.y + s * (b.y - a.y)}, normal);
  }
}

int32_t FluidSimulation::add_body(std::shared_ptr<const BodyShape> shape, double density, const BodyState& initial,
                                  bool fixed) {
  if (prepared_) throw std::logic_error("particles and bodies must be added before the first step");
  if (!shape) throw std::invalid_argument("add_body: no shape");
  require_positive(density, "body density", "kg/m^3");
  RigidBody body;
  body.shape = std::move(shape);
  body.density = density;
  body.state = initial;
  body.state_n = initial;
  body.fixed = fixed;
  bodies_.push_back(body);
  const auto index = static_cast<int32_t>(bodies_.size()) - 1;
  const auto& b = bodies_.back();
  if (params_.body_method == BodyMethod::immersed_boundary) {  // markers only; fluid fills the body
    const double spacing = params_.ib_marker_spacing > 0 ? params_.ib_marker_spacing : params_.dx0;
    SurfaceSamples markers = b.shape->surface(spacing);
    if (params_.ib_marker_retraction > 0) {
      if (params_.ib_marker_retraction >= 0.5 * b.shape->bounding_radius()) {
        throw std::invalid_argument("IB marker retraction " + fmt(params_.ib_marker_retraction) +
                                    " m is not small against the body (bounding radius " +
                                    fmt(b.shape->bounding_radius()) + " m)");
      }
      for (std::size_t k = 0; k < markers.points.size(); ++k)
        markers.points[k] = markers.points[k] - params_.ib_marker_retraction * markers.normals[k];
    }
    ib_.add_markers(index, markers);
    return index;
  }
  const SurfaceSamples surface = b.shape->surface(params_.dx0);
  for (std::size_t k = 0; k < surface.points.size(); ++k) {
    const Vec2 p = b.to_world(surface.points[k]);
    const Vec2 n = rotate(surface.normals[k], b.state.angle);
    const Vec2 v = b.state.velocity + cross_z(b.state.angular_velocity, p - b.state.position);
    const int32_t i = append_particle(ParticleKind::body, index, p, v, params_.p0);
    store_[f_.nx][i] = n.x;
    store_[f_.ny][i] = n.y;
    store_[f_.arc_length][i] = surface.arc_lengths[k];
    store_[ref_x_][i] = surface.points[k].x;
    store_[ref_y_][i] = surface.points[k].y;
    store_[ref_nx_][i] = surface.normals[k].x;
    store_[ref_ny_][i] = surface.normals[k].y;
  }
  return index;
}

bool FluidSimulation::inside_any_body(Vec2 p, double margin) const {
  const auto box = search_.periodic_box();
  for (const auto& b : bodies_) {
    double dx = p.x - b.state.position.x, dy = p.y - b.state.position.y;
    box.minimum_image(dx, dy);
    if (b.shape->signed_distance(rotate({dx, dy}, -b.state.angle)) < margin) return true;
  }
  return false;
}

int32_t FluidSimulation::fluid_count() const {
  const auto kind = store_[f_.kind];
  return static_cast<int32_t>(std::count_if(kind.begin(), kind.begin() + store_.size(), is_fluid));
}

// ---- the pipeline ---------------------------------------------------------------------------

std::vector<std::string_view> FluidSimulation::pipeline_passes() {
  return {"boundary_kinematics", "volumes",           "renormalised_velocity_derivatives",
          "boundary_pressure",   "pressure_gradient", "pressure_second_derivatives",
          "rates",               "immersed_boundary", "body_forces"};
}

void FluidSimulation::run_pass(std::string_view name) {
  if (!prepared_) prepare_step();
  if (name == "boundary_kinematics") return pass_boundary_kinematics();
  if (name == "volumes") return pass_volumes();
  if (name == "renormalised_velocity_derivatives") return pass_renormalised_velocity_derivatives();
  if (name == "boundary_pressure") return pass_boundary_pressure();
  if (name == "pressure_gradient") return pass_pressure_gradient();
  if (name == "pressure_second_derivatives") return pass_pressure_second_derivatives();
  if (name == "rates") return pass_rates();
  if (name == "immersed_boundary") return pass_immersed_boundary();
  if (name == "body_forces") return pass_body_forces();
  if (name == "shifting_displacements") {  // not a stage pass: after the step (bench hook)
    shifting_displacements(1.0);
    return;
  }
  throw std::invalid_argument("run_pass: unknown pass '" + std::string(name) + "'");
}

kernels::PairContext FluidSimulation::pair_context() const {
  return kernels::PairContext{search_.blocks(), search_.periodic_box(), kernel_, store_[f_.x], store_[f_.y],
                              store_[volume_]};
}

template <class Q>
kernels::PairContext FluidSimulation::pair_context_with_records(std::span<Q> q) {
  kernels::PairContext ctx = pair_context();
  const std::size_t size = 4 * std::size_t(ctx.blocks.n_blocks()) * kernels::block_lanes;
  if (pair_records_.size() < size) pair_records_.resize(size);  // only when the particle count grows
  for_each_block_range(ctx.blocks.n_blocks(),
                       [&](kernels::BlockRange r) { kernels::pack_pair_records(ctx, q, pair_records_, r); });
  ctx.records = std::span<const double>(pair_records_.data(), size);
  return ctx;
}

void FluidSimulation::prepare_step() {
  const bool built_here = prepare_lists();
  compute_time_step(built_here);
}

bool FluidSimulation::prepare_lists() {
  const bool built_here = refresh_neighbour_lists();
  if (!ib_.empty()) {  // marker-fluid pairs at r^n, held through both stages (DESIGN 3.9)
    ib_.build(search_, store_[f_.x], store_[f_.y], store_[f_.kind], store_.size(), bodies_, kernel_);
  }
  prepared_ = true;
  dt_pending_ = false;
  return built_here;
}

double FluidSimulation::max_displacement_since_build() const {
  const auto x = store_[f_.x], y = store_[f_.y], x0 = store_[built_x_], y0 = store_[built_y_];
  const auto box = search_.periodic_box();
  // Minimum image: a particle wrapped across a periodic side has not moved a period.
  const double d2 = parallel_max(store_.size(), 0.0, [&](int32_t i) {
    double dx = x[i] - x0[i], dy = y[i] - y0[i];
    box.minimum_image(dx, dy);
    return dx * dx + dy * dy;
  });
  return std::sqrt(d2);  // NaN if a position is NaN
}

bool FluidSimulation::refresh_neighbour_lists() {
  // A pair inside the support now was closer than support + skin at the build if neither
  // particle has moved more than half the skin since: the lists still hold every such pair.
  const double half_skin = 0.5 * params_.neighbour_skin_dx0 * params_.dx0;
  if (!force_rebuild_ && lists_ever_built_) {
    if (!lists_current_) {  // after load_state: the lists of the stored build, in the stored order
      search_.build(store_, built_x_, built_y_);
      lists_current_ = true;
    }
    if (max_displacement_since_build() <= half_skin) return false;
  }
  search_.sort_and_build(store_, f_.x, f_.y);
  const int32_t n = store_.size();
  const auto x = store_[f_.x], y = store_[f_.y];
  auto x0 = store_[built_x_], y0 = store_[built_y_];
  std::copy(x.begin(), x.begin() + n, x0.begin());
  std::copy(y.begin(), y.begin() + n, y0.begin());
  lists_current_ = lists_ever_built_ = true;
  force_rebuild_ = false;
  ++neighbour_builds_;
  return true;
}

void FluidSimulation::compute_time_step(bool lists_just_built) {
  // eq. 29's dx_min: the smallest distance over the pairs inside the support. The listing
  // measures it when it has just run at these positions (its pairs reach support + skin, so
  // one beyond the support means there is none inside); otherwise a pass over the lists does
  // (in step(), the predictor's first pair pass instead: pass_renormalised_velocity_derivatives).
  if (lists_just_built) {
    const double dmin = search_.min_pair_distance();
    set_time_step(dmin < kernel_.h ? dmin : std::numeric_limits<double>::infinity(), max_speed_squared());
    return;
  }
  const auto nb = search_.blocks();
  const auto box = search_.periodic_box();
  const auto x = store_[f_.x], y = store_[f_.y];
  const double r2 = min_over_block_ranges(nb.n_blocks(), [&](kernels::BlockRange range) {
    return kernels::min_pair_distance_squared(nb, box, x, y, kernel_.h, range);
  });
  set_time_step(std::sqrt(r2), max_speed_squared());
}

double FluidSimulation::max_speed_squared() const {
  // V_max over every particle (fluid, walls, bodies) at the start of the step, before the
  // boundary kinematics set the wall and body particles' stage velocities; the same bits on any
  // thread count.
  const auto vx = store_[f_.vx];
  const auto vy = store_[f_.vy];
  double vmax2 = parallel_max(store_.size(), 0.0, [&](int32_t i) { return vx[i] * vx[i] + vy[i] * vy[i]; });
  for (const auto& b : bodies_) {  // bodies too (DESIGN 3.11): with the IB method they have no particles
    const double v = norm(b.state.velocity) + std::abs(b.state.angular_velocity) * b.shape->bounding_radius();
    vmax2 = std::max(vmax2, v * v);
  }
  return vmax2;
}

void FluidSimulation::set_time_step(double dmin, double vmax2) {
  if (!std::isfinite(dmin)) dmin = params_.dx0;  // no pairs at all: a lone particle
  min_pair_distance_ = dmin;
  const double umax = params_.c + std::sqrt(vmax2);
  double dt = dmin / umax;  // eq. 29, acoustic limit
  if (params_.mu > 0) dt = std::min(dt, params_.rho0 * dmin * dmin / params_.mu);  // viscous limit
  dt_ = params_.alpha * dt * params_.dt_factor;  // dt_factor: debug, 1 unless forced
}

void FluidSimulation::pass_boundary_kinematics() {
  // Walls move with a constant prescribed velocity: velocity set, acceleration zero. Body
  // particles follow their body rigidly at the stage's velocity; their acceleration is the body's
  // predicted one (its last computed acceleration), linear + angular + centripetal (eq. 13).
  // Positions are held at r^n through the step (DESIGN 3.9).
  const int32_t n = store_.size();
  const auto kind = store_[f_.kind];
  const auto owner = store_[f_.owner];
  const auto x = store_[f_.x], y = store_[f_.y];
  auto vx = store_[f_.vx], vy = store_[f_.vy], ax = store_[bax_], ay = store_[bay_];
  const auto box = search_.periodic_box();
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
  for (int32_t i = 0; i < n; ++i) {
    if (kind[i] == static_cast<uint8_t>(ParticleKind::wall)) {
      const auto& w = walls_[std::size_t(owner[i])];
      vx[i] = w.velocity.x;
      vy[i] = w.velocity.y;
      ax[i] = 0;
      ay[i] = 0;
    } else if (kind[i] == static_cast<uint8_t>(ParticleKind::body)) {
      const auto& b = bodies_[std::size_t(owner[i])];
      double rx = x[i] - b.state.position.x, ry = y[i] - b.state.position.y;  // X^n: held in the stages
      box.minimum_image(rx, ry);
      const Vec2 r{rx, ry};
      const double omega = b.state.angular_velocity;
      const Vec2 v = b.state.velocity + cross_z(omega, r);
      const Vec2 a = b.acceleration + cross_z(b.angular_acceleration, r) - (omega * omega) * r;
      vx[i] = v.x;
      vy[i] = v.y;
      ax[i] = a.x;
      ay[i] = a.y;
    }
  }
}

void FluidSimulation::pass_body_forces() {
  // Force and torque: direct method here (eqs. 16-17); with the immersed boundary they come from
  // pass_immersed_boundary (eqs. 18-19). Then the body accelerations (eqs. 14-15).
  if (bodies_.empty()) return;
  if (params_.body_method == BodyMethod::direct) direct_body_forces();
  for (auto& b : bodies_) {
    const double mass = b.mass();
    b.contact_force = wall_contact_force(b, contact_planes_, params_.contact);
    if (b.fixed) {  // prescribed motion
      b.acceleration = {};
      b.angular_acceleration = 0;
      continue;
    }
    const Vec2 net_weight = (mass - params_.rho0 * b.shape->area()) * params_.gravity;  // DESIGN 3.5
    b.acceleration = (1.0 / mass) * (b.force + net_weight + b.contact_force);  // eq. 14
    b.angular_acceleration = b.torque / b.inertia();                            // eq. 15
  }
}

void FluidSimulation::direct_body_forces() {
  // Eqs. 16-17: f_b = sum_j (-P_j n_j + n_j . tau_j) dS_j, m_b = sum_j R_j x (...),
  // tau = mu (grad V + grad V^T) at the body particle. Serial, in particle order (deterministic).
  for (auto& b : bodies_) {
    b.force = {};
    b.torque = 0;
  }
  const int32_t n = store_.size();
  const auto kind = store_[f_.kind];
  const auto owner = store_[f_.owner];
  const auto x = store_[f_.x], y = store_[f_.y], p = store_[f_.p], nx = store_[f_.nx], ny = store_[f_.ny];
  const auto ds = store_[f_.arc_length];
  const auto dvx_dx = store_[dvx_dx_], dvx_dy = store_[dvx_dy_], dvy_dx = store_[dvy_dx_], dvy_dy = store_[dvy_dy_];
  const double mu = params_.mu;
  const auto box = search_.periodic_box();
  for (int32_t i = 0; i < n; ++i) {
    if (kind[i] != static_cast<uint8_t>(ParticleKind::body)) continue;
    auto& b = bodies_[std::size_t(owner[i])];
    const double txx = 2 * mu * dvx_dx[i], tyy = 2 * mu * dvy_dy[i], txy = mu * (dvx_dy[i] + dvy_dx[i]);
    const Vec2 traction{-p[i] * nx[i] + txx * nx[i] + txy * ny[i], -p[i] * ny[i] + txy * nx[i] + tyy * ny[i]};
    double rx = x[i] - b.state.position.x, ry = y[i] - b.state.position.y;  // X^n: held in the stages
    box.minimum_image(rx, ry);
    b.force += ds[i] * traction;
    b.torque += ds[i] * cross({rx, ry}, traction);
  }
}

void FluidSimulation::pass_immersed_boundary() {
  // DESIGN 3.10 step 8. The stage starts from V^n: the current velocity in the predictor, the
  // kept one in the corrector. [choice] The markers' target V^d is the body's predicted velocity
  // for this stage, V_b^n + dt a_b with a_b its last computed acceleration (the prediction eq. 13
  // uses), so that it is at the same time level as the fluid's stage velocity V*_j = V^n_j + dt a_j.
  if (ib_.empty()) return;
  const bool corrector = stage_ == 1;
  ib_targets_.resize(bodies_.size());
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    const auto& b = bodies_[k];
    const BodyState& base = corrector ? b.state_n : b.state;
    if (b.fixed) {
      ib_targets_[k] = {b.state.velocity, b.state.angular_velocity};
    } else {
      ib_targets_[k] = {base.velocity + dt_ * b.acceleration, base.angular_velocity + dt_ * b.angular_acceleration};
    }
  }
  const ImmersedBoundary::StageIn in{corrector ? store_[vx_n_] : store_[f_.vx],
                                     corrector ? store_[vy_n_] : store_[f_.vy],
                                     store_[volume_],
                                     store_[f_.mass],
                                     dt_,
                                     params_.ib_sweeps};
  ib_totals_[std::size_t(stage_)] = ib_.apply(in, store_[ax_], store_[ay_], ib_targets_, bodies_);
}

void FluidSimulation::pass_volumes() {
  const int32_t n = store_.padded_size();
  const auto m = store_[f_.mass];
  const auto rho = store_[f_.rho];
  auto volume = store_[volume_];
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
  for (int32_t i = 0; i < n; ++i) volume[i] = m[i] / rho[i];  // omega = m / rho
}

void FluidSimulation::pass_renormalised_velocity_derivatives() {
  // DESIGN 3.10 steps 2, 3 and the velocity part of 6 in one pair loop: B, Bh (eqs. 5, 7),
  // <grad V> (eq. 4) and <lap V> (eq. 6). <lap V> does not depend on the pressure and is needed
  // before it, by the boundary pressure (eq. 13).
  const auto ctx = pair_context_with_records(store_[f_.vx]);
  const kernels::RenormalisedVelocityDerivativesOut out{
      {{store_[bxx_], store_[bxy_], store_[byy_]}, {store_[bhxx_], store_[bhxy_], store_[bhyy_]}, store_[renorm_flags_]},
      {store_[dvx_dx_], store_[dvx_dy_], store_[dvy_dx_], store_[dvy_dy_]},
      {store_[lap_vx_], store_[lap_vy_]}};
  const kernels::VectorIn v{store_[f_.vx], store_[f_.vy]};
  // With dt pending (step() with the lists reused), this loop also measures eq. 29's dx_min: it
  // has every pair's r^2 at r^n already, and dt is first needed by the rates after it.
  const auto run = [&](kernels::BlockRange r, double* min_r2) {
    kernels::renormalised_velocity_derivatives(ctx, v, out, r, params_.renormalisation, kernels::LoopKind::simd,
                                               min_r2);
  };
  if (!dt_pending_) {
    for_each_block_range(ctx.blocks.n_blocks(), [&](kernels::BlockRange r) { run(r, nullptr); });
    return;
  }
  const double r2 = min_over_block_ranges(ctx.blocks.n_blocks(), [&](kernels::BlockRange r) {
    double mine = 0;
    run(r, &mine);
    return mine;
  });
  dt_pending_ = false;
  set_time_step(std::sqrt(r2), pending_vmax2_);
}

void FluidSimulation::pass_boundary_pressure() {
  const auto ctx = pair_context();
  // The facing-surface terms of eq. 13 read the boundary pressures of the previous evaluation from
  // a copy, so that no block reads a value another block has already overwritten.
  {
    const int32_t n = store_.padded_size();
    const auto p = store_[f_.p];
    auto lagged = store_[p_lagged_];
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
    for (int32_t i = 0; i < n; ++i) lagged[i] = p[i];
  }
  const kernels::BoundaryPressureIn in{
      {store_[bxx_], store_[bxy_], store_[byy_]},
      store_[f_.rho],
      store_[f_.kind],
      {store_[f_.nx], store_[f_.ny]},
      {store_[bax_], store_[bay_]},
      {store_[lap_vx_], store_[lap_vy_]},
      store_[p_lagged_],
      params_.mu / params_.rho0,
      params_.body_force.x,
      params_.body_force.y,
      params_.p0};
  auto p = store_[f_.p];
  for_each_block_range(ctx.blocks.n_blocks(), [&](kernels::BlockRange r) { kernels::boundary_pressure(ctx, in, p, r); });
  // Boundary density from the EOS (eq. 3).
  const int32_t n = store_.size();
  const auto kind = store_[f_.kind];
  auto rho = store_[f_.rho];
  const double inv_c2 = 1.0 / (params_.c * params_.c);
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
  for (int32_t i = 0; i < n; ++i) {
    if (!is_fluid(kind[i])) rho[i] = params_.rho0 + (p[i] - params_.p0) * inv_c2;
  }
}

void FluidSimulation::pass_pressure_gradient() {
  const auto ctx = pair_context_with_records(store_[f_.p]);
  const kernels::SymTensorIn b{store_[bxx_], store_[bxy_], store_[byy_]};
  const kernels::PressureIn pr{store_[f_.p], store_[f_.rho]};
  const kernels::VectorOut g{store_[gx_], store_[gy_]};
  for_each_block_range(ctx.blocks.n_blocks(),
                       [&](kernels::BlockRange r) { kernels::pressure_gradient(ctx, b, pr, g, r); });
}

void FluidSimulation::pass_pressure_second_derivatives() {
  const auto ctx = pair_context_with_records(store_[f_.p]);
  const kernels::SymTensorIn b{store_[bxx_], store_[bxy_], store_[byy_]};
  const kernels::SymTensorIn bh{store_[bhxx_], store_[bhxy_], store_[bhyy_]};
  const kernels::PressureIn pr{store_[f_.p], store_[f_.rho]};
  const kernels::VectorIn g{store_[gx_], store_[gy_]};
  const auto div_grad_p = store_[div_grad_p_];
  const auto div_g = store_[div_g_];
  for_each_block_range(ctx.blocks.n_blocks(), [&](kernels::BlockRange r) {
    kernels::pressure_second_derivatives(ctx, b, bh, pr, g, div_grad_p, div_g, r);  // eqs. 10 and 9
  });
}

void FluidSimulation::pass_rates() {
  const int32_t n = store_.size();
  const auto kind = store_[f_.kind];
  const auto rho = store_[f_.rho];
  const auto gx = store_[gx_], gy = store_[gy_], lx = store_[lap_vx_], ly = store_[lap_vy_];
  const auto dxx = store_[dvx_dx_], dyy = store_[dvy_dy_], dg = store_[div_g_], dgp = store_[div_grad_p_];
  auto ax = store_[ax_], ay = store_[ay_], drho = store_[drho_dt_];
  const double mu = params_.mu, bx = params_.body_force.x, by = params_.body_force.y, dt = dt_;
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
  for (int32_t i = 0; i < n; ++i) {
    if (!is_fluid(kind[i])) {
      ax[i] = ay[i] = drho[i] = 0;
      continue;
    }
    // Momentum (DESIGN 3.5): dV/dt = -G + (mu / rho) <lap V> + b.
    ax[i] = -gx[i] + mu / rho[i] * lx[i] + bx;
    ay[i] = -gy[i] + mu / rho[i] * ly[i] + by;
    // Modified continuity, eq. 8: drho/dt = -rho [div V + dt (<div <grad P/rho>> - <div grad P/rho>)].
    drho[i] = -rho[i] * (dxx[i] + dyy[i] + dt * (dg[i] - dgp[i]));
  }
}

void FluidSimulation::stage_update(int which) {
  const int32_t n = store_.size();
  const auto kind = store_[f_.kind];
  auto vx = store_[f_.vx], vy = store_[f_.vy], rho = store_[f_.rho], p = store_[f_.p];
  auto vxn = store_[vx_n_], vyn = store_[vy_n_], rhon = store_[rho_n_];
  const auto ax = store_[ax_], ay = store_[ay_], drho = store_[drho_dt_];
  const double dt = dt_, c2 = params_.c * params_.c, rho0 = params_.rho0, p0 = params_.p0;
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
  for (int32_t i = 0; i < n; ++i) {
    if (!is_fluid(kind[i])) continue;
    if (which == 0) {
      // Predictor: X* = X^n + dt rate(n); keep X^n for the corrector.
      vxn[i] = vx[i];
      vyn[i] = vy[i];
      rhon[i] = rho[i];
      vx[i] = vxn[i] + dt * ax[i];
      vy[i] = vyn[i] + dt * ay[i];
      rho[i] = rhon[i] + dt * drho[i];
    } else {
      // Corrector X** = X^n + dt rate(*), then X^{n+1} = (X* + X**) / 2 (eqs. 26-27).
      vx[i] = 0.5 * (vx[i] + vxn[i] + dt * ax[i]);
      vy[i] = 0.5 * (vy[i] + vyn[i] + dt * ay[i]);
      rho[i] = 0.5 * (rho[i] + rhon[i] + dt * drho[i]);
    }
    p[i] = p0 + c2 * (rho[i] - rho0);  // eq. 3
  }
  // Bodies, the same predictor-corrector on velocities (DESIGN 3.9).
  for (auto& b : bodies_) {
    if (b.fixed) {  // prescribed motion: velocities stay as given
      b.state_n = b.state;
      continue;
    }
    if (which == 0) {
      b.state_n = b.state;
      b.state.velocity = b.state_n.velocity + dt * b.acceleration;
      b.state.angular_velocity = b.state_n.angular_velocity + dt * b.angular_acceleration;
    } else {
      b.state.velocity = 0.5 * (b.state.velocity + b.state_n.velocity + dt * b.acceleration);
      b.state.angular_velocity =
          0.5 * (b.state.angular_velocity + b.state_n.angular_velocity + dt * b.angular_acceleration);
    }
  }
}

void FluidSimulation::stage(int which) {
  stage_ = which;
  pass_boundary_kinematics();
  pass_volumes();
  pass_renormalised_velocity_derivatives();
  pass_boundary_pressure();
  pass_pressure_gradient();
  pass_pressure_second_derivatives();
  pass_rates();
  pass_immersed_boundary();
  pass_body_forces();
  stage_update(which);
}

bool FluidSimulation::shifting_enabled(double vmax2) const {
  const bool shifting_on = params_.shifting == ShiftingLaw::xu_eq30 ? params_.beta > 0 : params_.fickian_a > 0;
  return shifting_on && vmax2 > 0;
}

bool FluidSimulation::shifting_displacements(double vmax2) {
  // The shifting displacements dr of the fluid particles at r^{n+1} into shift_x_, shift_y_;
  // false when shifting is off (or nothing moves), and then dr is not computed.
  if (!shifting_enabled(vmax2)) return false;
  // Shifting at r^{n+1}, over lists that cover these positions (advect_and_shift refreshes
  // them first; pairs beyond the support are dropped by the r < h test or by W = 0).
  const auto kind = store_[f_.kind];
  const double dt = dt_;
  const kernels::VectorOut dr{store_[shift_x_], store_[shift_y_]};
  const kernels::VectorIn normal{store_[f_.nx], store_[f_.ny]};
  if (params_.shifting == ShiftingLaw::xu_eq30) {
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

void FluidSimulation::advect_and_shift() {
  const int32_t n = store_.size();
  const double dt = dt_;
  const auto box = search_.periodic_box();
  double vmax2 = 0;
  {
    const auto kind = store_[f_.kind];
    auto x = store_[f_.x], y = store_[f_.y];
    const auto vx = store_[f_.vx], vy = store_[f_.vy];
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
    for (int32_t i = 0; i < n; ++i) {
      if (!is_fluid(kind[i])) continue;
      x[i] += dt * vx[i];  // eq. 28
      y[i] += dt * vy[i];
    }
    // V_max over fluid particles, the same bits on any thread count (NaN if a velocity is NaN).
    vmax2 = parallel_max(n, 0.0, [&](int32_t i) { return is_fluid(kind[i]) ? vx[i] * vx[i] + vy[i] * vy[i] : 0.0; });
  }
  if (shifting_enabled(vmax2)) {
    // The shifting sums run over the lists at the advected positions, so the lists must cover
    // them: this may sort the particles and rebuild (the spans are taken after it).
    refresh_neighbour_lists();
    shifting_displacements(vmax2);
    auto x = store_[f_.x], y = store_[f_.y];
    const auto sx = store_[shift_x_], sy = store_[shift_y_];
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
    for (int32_t i = 0; i < n; ++i) {
      x[i] += sx[i];
      y[i] += sy[i];
    }
  }
  // Bodies: X^{n+1} = X^n + dt V^{n+1}, theta likewise; their particles follow rigidly.
  for (auto& b : bodies_) {
    b.state.position += dt * b.state.velocity;
    b.state.angle += dt * b.state.angular_velocity;
    if (box.lx > 0) b.state.position.x -= box.lx * std::floor((b.state.position.x - domain_.x_min) * box.inv_lx);
    if (box.ly > 0) b.state.position.y -= box.ly * std::floor((b.state.position.y - domain_.y_min) * box.inv_ly);
  }
  const auto kind = store_[f_.kind];
  auto x = store_[f_.x], y = store_[f_.y];
  const auto wrap = [&](int32_t i) {
    if (box.lx > 0) x[i] -= box.lx * std::floor((x[i] - domain_.x_min) * box.inv_lx);
    if (box.ly > 0) y[i] -= box.ly * std::floor((y[i] - domain_.y_min) * box.inv_ly);
  };
  const auto owner = store_[f_.owner];
  const auto rx = store_[ref_x_], ry = store_[ref_y_], rnx = store_[ref_nx_], rny = store_[ref_ny_];
  auto nx = store_[f_.nx], ny = store_[f_.ny];
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
  for (int32_t i = 0; i < n; ++i) {
    if (kind[i] == static_cast<uint8_t>(ParticleKind::body)) {
      const auto& b = bodies_[std::size_t(owner[i])];
      const Vec2 p = b.to_world({rx[i], ry[i]});
      const Vec2 normal = rotate({rnx[i], rny[i]}, b.state.angle);
      x[i] = p.x;
      y[i] = p.y;
      nx[i] = normal.x;
      ny[i] = normal.y;
    }
    if (is_fluid(kind[i]) || kind[i] == static_cast<uint8_t>(ParticleKind::body)) wrap(i);
  }
}

void FluidSimulation::check_state() const {
  const int32_t n = store_.size();
  const auto kind = store_[f_.kind];
  const auto x = store_[f_.x], y = store_[f_.y], vx = store_[f_.vx], vy = store_[f_.vy], rho = store_[f_.rho];
  const auto id = store_[f_.id];
  const double bound = params_.max_density_ratio;
  const auto finite = [&](int32_t i) {
    return std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(vx[i]) && std::isfinite(vy[i]) &&
           std::isfinite(rho[i]);
  };
  const auto ratio = [&](int32_t i) { return std::abs(rho[i] / params_.rho0 - 1.0); };
  // The first bad particle (the lowest index, on any thread count) is the one reported.
  int32_t first_bad = n;
#pragma omp parallel for schedule(static) reduction(min : first_bad) if (n >= min_particles_per_parallel_loop)
  for (int32_t i = 0; i < n; ++i) {
    if (!finite(i) || ratio(i) > bound) first_bad = std::min(first_bad, i);
  }
  if (first_bad == n) return;
  const int32_t i = first_bad;
  std::ostringstream msg;
  msg << "blow-up at step " << steps_ << ", t = " << time_ << " s: particle id " << id[i] << " ("
      << (is_fluid(kind[i]) ? "fluid" : "boundary") << ") at (" << x[i] << ", " << y[i] << ") m has v = (" << vx[i]
      << ", " << vy[i] << ") m/s, rho = " << rho[i] << " kg/m^3";
  if (finite(i)) msg << " (|rho/rho0 - 1| = " << ratio(i) << " > " << bound << ")";
  throw BlowUpError(msg.str());
}

void FluidSimulation::step() {
  // prepare_step(), except that with the lists reused dt is set in the predictor's first pair
  // pass (the same dx_min, one pass over the lists fewer).
  const bool built_here = prepare_lists();
  if (built_here) {
    compute_time_step(true);
  } else {
    pending_vmax2_ = max_speed_squared();  // now: the boundary kinematics change the velocities
    dt_pending_ = true;
  }
  stage(0);
  stage(1);
  advect_and_shift();
  time_ += dt_;
  ++steps_;
  check_state();
}

void FluidSimulation::run_until(double t_end) {
  while (time_ < t_end) step();
}

FluidMonitor FluidSimulation::monitor() const {
  FluidMonitor m;
  m.time = time_;
  m.min_density = std::numeric_limits<double>::infinity();
  m.max_density = -std::numeric_limits<double>::infinity();
  const int32_t n = store_.size();
  const auto kind = store_[f_.kind];
  const auto mass = store_[f_.mass], vx = store_[f_.vx], vy = store_[f_.vy], rho = store_[f_.rho];
  // Serial, in particle order: the same sums on any thread count.
  for (int32_t i = 0; i < n; ++i) {
    if (!is_fluid(kind[i])) continue;
    m.mass += mass[i];
    m.momentum.x += mass[i] * vx[i];
    m.momentum.y += mass[i] * vy[i];
    const double v2 = vx[i] * vx[i] + vy[i] * vy[i];
    m.kinetic_energy += 0.5 * mass[i] * v2;
    m.max_speed = std::max(m.max_speed, std::sqrt(v2));
    m.min_density = std::min(m.min_density, rho[i]);
    m.max_density = std::max(m.max_density, rho[i]);
  }
  return m;
}

// ---- checkpoints ----------------------------------------------------------------------------

// A field added to FluidParameters, RigidBody or RenormalisationParams must be added to the
// checkpoint too (to describe_case for a parameter, to put_body / get_body for body state); these
// trip when the sizes change so that it is not forgotten.
static_assert(sizeof(FluidParameters) == 192, "FluidParameters changed: update describe_case()");
static_assert(sizeof(kernels::RenormalisationParams) == 24, "RenormalisationParams changed: update describe_case()");
static_assert(sizeof(RigidBody) == 192, "RigidBody changed: update put_body() / get_body()");
// (RigidBody: `fixed` is part of the case, compared through describe_case(), not carried state.)

std::vector<std::pair<std::string, double>> FluidSimulation::describe_case() const {
  const auto& p = params_;
  std::vector<std::pair<std::string, double>> d{
      {"dx0", p.dx0},
      {"rho0", p.rho0},
      {"mu", p.mu},
      {"c", p.c},
      {"p0", p.p0},
      {"alpha", p.alpha},
      {"beta", p.beta},
      {"shifting", double(static_cast<int>(p.shifting))},
      {"fickian_a", p.fickian_a},
      {"body_method", double(static_cast<int>(p.body_method))},
      {"ib_sweeps", double(p.ib_sweeps)},
      {"ib_marker_spacing", p.ib_marker_spacing},
      {"ib_marker_retraction", p.ib_marker_retraction},
      {"neighbour_skin_dx0", p.neighbour_skin_dx0},
      {"body_force.x", p.body_force.x},
      {"body_force.y", p.body_force.y},
      {"max_density_ratio", p.max_density_ratio},
      {"dt_factor", p.dt_factor},
      {"gravity.x", p.gravity.x},
      {"gravity.y", p.gravity.y},
      {"contact.range", p.contact.range},
      {"contact.force_scale", p.contact.force_scale},
      {"renormalisation.b_max_condition", p.renormalisation.b_max_condition},
      {"renormalisation.bh_max_condition", p.renormalisation.bh_max_condition},
      {"renormalisation.bh_require_positive", p.renormalisation.bh_require_positive ? 1.0 : 0.0},
      {"domain.x_min", domain_.x_min},
      {"domain.x_max", domain_.x_max},
      {"domain.y_min", domain_.y_min},
      {"domain.y_max", domain_.y_max},
      {"domain.periodic_x", domain_.periodic_x ? 1.0 : 0.0},
      {"domain.periodic_y", domain_.periodic_y ? 1.0 : 0.0},
      {"walls", double(walls_.size())},
      {"contact_planes", double(contact_planes_.size())},
      {"bodies", double(bodies_.size())},
  };
  for (std::size_t k = 0; k < walls_.size(); ++k) {
    d.emplace_back("wall " + std::to_string(k) + " velocity.x", walls_[k].velocity.x);
    d.emplace_back("wall " + std::to_string(k) + " velocity.y", walls_[k].velocity.y);
  }
  for (std::size_t k = 0; k < contact_planes_.size(); ++k) {
    const auto& c = contact_planes_[k];
    const std::string name = "contact plane " + std::to_string(k);
    d.emplace_back(name + " point.x", c.point.x);
    d.emplace_back(name + " point.y", c.point.y);
    d.emplace_back(name + " normal.x", c.normal.x);
    d.emplace_back(name + " normal.y", c.normal.y);
  }
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    const auto& b = bodies_[k];
    const std::string name = "body " + std::to_string(k);
    d.emplace_back(name + " density", b.density);
    d.emplace_back(name + " area", b.shape->area());
    d.emplace_back(name + " polar moment of area", b.shape->polar_moment_of_area());
    d.emplace_back(name + " fixed", b.fixed ? 1.0 : 0.0);
  }
  return d;
}

namespace {

// The per-body values carried between steps, in checkpoint order.
void put_body(CheckpointWriter& out, const RigidBody& b) {
  static_assert(std::is_trivially_copyable_v<BodyState> && sizeof(BodyState) == 6 * sizeof(double));
  out.put(b.state);
  out.put(b.state_n);
  out.put(b.acceleration);
  out.put(b.angular_acceleration);
  out.put(b.force);
  out.put(b.torque);
  out.put(b.contact_force);
}

void get_body(CheckpointReader& in, RigidBody& b) {
  b.state = in.get<BodyState>();
  b.state_n = in.get<BodyState>();
  b.acceleration = in.get<Vec2>();
  b.angular_acceleration = in.get<double>();
  b.force = in.get<Vec2>();
  b.torque = in.get<double>();
  b.contact_force = in.get<Vec2>();
}

}  // namespace

void FluidSimulation::save_state(CheckpointWriter& out) const {
  const auto description = describe_case();
  out.put(uint64_t(description.size()));
  for (const auto& [name, value] : description) {
    out.put_string(name);
    out.put(value);
  }
  out.put(store_.size());
  out.put(store_.padded_size());
  const auto fields = store_.fields();
  out.put(uint64_t(std::count_if(fields.begin(), fields.end(), [](const auto& f) { return f.role == FieldRole::state; })));
  for (const auto& f : fields) {
    if (f.role != FieldRole::state) continue;
    out.put_string(f.name);
    out.put(f.type);
    switch (f.type) {
      case 'f': out.put_array(store_[FieldId<double>{f.index}]); break;
      case 'i': out.put_array(store_[FieldId<int32_t>{f.index}]); break;
      case 'u': out.put_array(store_[FieldId<uint8_t>{f.index}]); break;
      default: throw std::logic_error("save_state: field '" + f.name + "' of unknown type");
    }
  }
  for (const auto& b : bodies_) put_body(out, b);
  out.put(time_);
  out.put(dt_);
  out.put(min_pair_distance_);
  out.put(steps_);
  out.put(uint8_t(prepared_ ? 1 : 0));
  out.put(uint8_t(lists_ever_built_ ? 1 : 0));
  out.put(neighbour_builds_);
}

void FluidSimulation::load_state(CheckpointReader& in) {
  // Everything is read and checked into copies first: a mismatch leaves the simulation unchanged.
  const auto description = describe_case();
  const auto entries = in.get<uint64_t>();
  if (entries != description.size()) {
    in.fail("describes a case with " + std::to_string(entries) + " parameters; this one has " +
            std::to_string(description.size()) + " (another scenario or engine version?)");
  }
  for (const auto& [name, value] : description) {
    const std::string stored_name = in.get_string();
    const auto stored = in.get<double>();
    if (stored_name != name) in.fail("parameter '" + stored_name + "' where this case has '" + name + "'");
    if (std::memcmp(&stored, &value, sizeof value) != 0) {
      in.fail("was written with " + name + " = " + fmt(stored) + "; this case has " + fmt(value));
    }
  }
  const auto n = in.get<int32_t>();
  const auto padded = in.get<int32_t>();
  if (n != store_.size() || padded != store_.padded_size()) {
    in.fail("holds " + std::to_string(n) + " particles; this case has " + std::to_string(store_.size()));
  }
  ParticleStore restored = store_;
  const auto fields = restored.fields();
  const auto state_fields =
      uint64_t(std::count_if(fields.begin(), fields.end(), [](const auto& f) { return f.role == FieldRole::state; }));
  if (const auto stored = in.get<uint64_t>(); stored != state_fields) {
    in.fail("holds " + std::to_string(stored) + " particle state fields; this engine has " +
            std::to_string(state_fields));
  }
  for (const auto& f : fields) {
    if (f.role != FieldRole::state) continue;
    const std::string name = in.get_string();
    const char type = in.get<char>();
    if (name != f.name || type != f.type) {
      in.fail("particle field '" + name + "' (" + type + ") where this engine has '" + f.name + "' (" + f.type + ")");
    }
    const std::string what = "particle field '" + f.name + "'";
    switch (f.type) {
      case 'f': in.get_array(restored[FieldId<double>{f.index}], what); break;
      case 'i': in.get_array(restored[FieldId<int32_t>{f.index}], what); break;
      case 'u': in.get_array(restored[FieldId<uint8_t>{f.index}], what); break;
      default: throw std::logic_error("load_state: field '" + f.name + "' of unknown type");
    }
  }
  std::vector<RigidBody> bodies = bodies_;
  for (auto& b : bodies) get_body(in, b);
  const auto time = in.get<double>();
  const auto dt = in.get<double>();
  const auto min_pair_distance = in.get<double>();
  const auto steps = in.get<int64_t>();
  const auto prepared = in.get<uint8_t>();
  const auto lists_ever_built = in.get<uint8_t>();
  const auto neighbour_builds = in.get<int64_t>();
  store_ = std::move(restored);
  bodies_ = std::move(bodies);
  time_ = time;
  dt_ = dt;
  min_pair_distance_ = min_pair_distance;
  steps_ = steps;
  prepared_ = prepared != 0;
  lists_ever_built_ = lists_ever_built != 0;
  lists_current_ = false;  // the next step lists again from the restored build positions
  force_rebuild_ = false;
  neighbour_builds_ = neighbour_builds;
}

}  // namespace ibsph
