// The stage pipeline (docs/method.md §12): the table of passes, each pass, and the stage update.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "engine/contact.hpp"
#include "engine/parallel.hpp"
#include "engine/simulation.hpp"
#include "kernels/boundary_pressure.hpp"
#include "kernels/derivatives.hpp"
#include "kernels/renormalised_velocity_derivatives.hpp"
#include "kernels/wall_shear.hpp"

namespace ibsph {

namespace {

// Fluid particles are those of kind 0; every pointwise loop goes over the real particles only.
bool is_fluid(uint8_t kind) { return kind == static_cast<uint8_t>(ParticleKind::fluid); }

}  // namespace

std::span<const Simulation::Pass> Simulation::stage_pipeline() {
  // The order of docs/method.md §12. <lap V> (in the first pair pass) comes before the boundary
  // pressure because eq. 13's viscous term needs it; it does not depend on the pressure.
  static constexpr std::array<Pass, 10> passes{{
      {"boundary_kinematics", &Simulation::pass_boundary_kinematics},
      {"open_boundaries", &Simulation::pass_open_boundaries},
      {"volumes", &Simulation::pass_volumes},
      {"renormalised_velocity_derivatives", &Simulation::pass_renormalised_velocity_derivatives},
      {"boundary_pressure", &Simulation::pass_boundary_pressure},
      {"pressure_gradient", &Simulation::pass_pressure_gradient},
      {"pressure_second_derivatives", &Simulation::pass_pressure_second_derivatives},
      {"rates", &Simulation::pass_rates},
      {"immersed_boundary", &Simulation::pass_immersed_boundary},
      {"body_forces", &Simulation::pass_body_forces},
  }};
  return passes;
}

std::vector<std::string_view> Simulation::pipeline_passes() {
  std::vector<std::string_view> names;
  for (const auto& pass : stage_pipeline()) names.push_back(pass.name);
  return names;
}

void Simulation::run_pass(std::string_view name) {
  if (!prepared_) prepare_step();
  ++stage_runs_;  // a pass alone packs its own records
  for (const auto& pass : stage_pipeline()) {
    if (pass.name == name) return (this->*pass.run)();
  }
  if (name == "shifting_displacements") {  // not a stage pass: after the step (bench hook)
    shifting_displacements(1.0);
    return;
  }
  throw std::invalid_argument("run_pass: unknown pass '" + std::string(name) + "'");
}

void Simulation::run_stage(Stage stage) {
  current_stage_ = stage;
  ++stage_runs_;
  for (const auto& pass : stage_pipeline()) (this->*pass.run)();
  update_stage(stage);
}

kernels::PairContext Simulation::pair_context() const {
  return kernels::PairContext{search_.blocks(), search_.periodic_box(), kernel_, store_[core_.x], store_[core_.y],
                              store_[volume_]};
}

template <class Q>
kernels::PairContext Simulation::pair_context_with_records(std::span<Q> q) {
  kernels::PairContext ctx = pair_context();
  const std::size_t size = 4 * std::size_t(ctx.blocks.n_blocks()) * kernels::block_lanes;
  if (pair_records_.size() < size) pair_records_.resize(size);  // only when the particle count grows
  for_each_block_range(ctx.blocks.n_blocks(),
                       [&](kernels::BlockRange r) { kernels::pack_pair_records(ctx, q, pair_records_, r); });
  ctx.records = std::span<const double>(pair_records_.data(), size);
  return ctx;
}
// The shifting step packs the particle kind.
template kernels::PairContext Simulation::pair_context_with_records<uint8_t>(std::span<uint8_t>);

kernels::PairContext Simulation::pair_context_with_packed_records() const {
  kernels::PairContext ctx = pair_context();
  ctx.records = std::span<const double>(pair_records_.data(), 4 * std::size_t(ctx.blocks.n_blocks()) * kernels::block_lanes);
  return ctx;
}

void Simulation::pass_boundary_kinematics() {
  // Walls move with a constant prescribed velocity: velocity set, acceleration zero. Body
  // particles follow their body rigidly at the stage's velocity; their acceleration is the body's
  // predicted one (its last computed acceleration), linear + angular + centripetal (eq. 13).
  // Positions are held at r^n through the step (docs/method.md §10.3).
  const int32_t n = store_.size();
  const auto kind = store_[core_.kind];
  const auto owner = store_[core_.owner];
  const auto x = store_[core_.x], y = store_[core_.y];
  auto vx = store_[core_.vx], vy = store_[core_.vy], ax = store_[bax_], ay = store_[bay_];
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

void Simulation::pass_body_forces() {
  // Force and torque: direct method here (eqs. 16-17); with the immersed boundary they come from
  // pass_immersed_boundary (eqs. 18-19). The contact forces from the walls and between bodies
  // (docs/method.md §8.4). Then the body accelerations (eqs. 14-15).
  if (bodies_.empty()) return;
  if (params_.body_method == BodyMethod::direct) direct_body_forces();
  // The contact forces depend on the bodies' positions alone, held at r^n through both stages
  // (§10.3): the corrector keeps those of its step's predictor.
  if (current_stage_ == Stage::predictor || contact_step_ != steps_) {
    for (auto& b : bodies_) {
      b.contact_force = {};
      b.contact_torque = 0;
    }
    const ContactParameters contact{params_.contact_range_dx0 * params_.dx0, params_.contact_force_net_weights,
                                    params_.contact_force_N_m, params_.gravity, params_.rho0,
                                    {domain_.x_min, domain_.y_min}, params_.contact_friction,
                                    params_.contact_wall_force_factor};
    // The friction's springs: this step's from the last step's, kept when the step is done.
    add_contact_forces(bodies_, contact_planes_, contact, search_.periodic_box(), &tangential_springs_,
                       &tangential_springs_next_, dt_);
    contact_step_ = steps_;
  }
  const double t_next = time_ + dt_;
  for (auto& b : bodies_) {
    if (b.prescribed()) {  // the motion's own acceleration at t^{n+1} (docs/method.md §8.5)
      b.acceleration = b.motion.acceleration(t_next);
      b.angular_acceleration = b.motion.angular_acceleration(t_next);
      continue;
    }
    const double mass = b.mass();
    const Vec2 net_weight = (mass - params_.rho0 * b.shape->area()) * params_.gravity;  // §8.2, §6.2
    b.acceleration = (1.0 / mass) * (b.force + net_weight + b.contact_force);  // eq. 14
    b.angular_acceleration = (b.torque + b.contact_torque) / b.inertia();    // eq. 15
  }
}

void Simulation::direct_body_forces() {
  // Eqs. 16-17: f_b = sum_j (-P_j n_j + n_j . tau_j) dS_j, m_b = sum_j R_j x (...), with
  // n . tau = mu (grad V + grad V^T) . n at the body particle (gradient, the paper) or the
  // tangential mu dU_t/dn t of kernels/wall_shear.hpp (wall_fit; docs/method.md §7.8). The sums are
  // serial, in particle order (deterministic).
  for (auto& b : bodies_) {
    b.force = {};
    b.torque = 0;
  }
  const bool wall_fit = params_.direct_viscous_traction == DirectViscousTraction::wall_fit;
  if (wall_fit) {
    body_angular_velocity_.resize(bodies_.size());
    for (std::size_t k = 0; k < bodies_.size(); ++k) body_angular_velocity_[k] = bodies_[k].state.angular_velocity;
    const auto ctx = pair_context();
    const kernels::WallShearIn in{store_[core_.kind],
                                  store_[core_.owner],
                                  {store_[core_.nx], store_[core_.ny]},
                                  {store_[core_.vx], store_[core_.vy]},
                                  body_angular_velocity_,
                                  {store_[dvx_dx_], store_[dvx_dy_], store_[dvy_dx_], store_[dvy_dy_]},
                                  params_.mu};
    auto shear = store_[wall_shear_];
    for_each_block_range(ctx.blocks.n_blocks(), [&](kernels::BlockRange r) { kernels::wall_shear(ctx, in, shear, r); });
  }
  const int32_t n = store_.size();
  const auto kind = store_[core_.kind];
  const auto owner = store_[core_.owner];
  const auto x = store_[core_.x], y = store_[core_.y], p = store_[core_.p], nx = store_[core_.nx], ny = store_[core_.ny];
  const auto ds = store_[core_.arc_length];
  const auto dvx_dx = store_[dvx_dx_], dvx_dy = store_[dvx_dy_], dvy_dx = store_[dvy_dx_], dvy_dy = store_[dvy_dy_];
  const auto wall_shear = store_[wall_shear_];
  const double mu = params_.mu;
  const auto box = search_.periodic_box();
  for (int32_t i = 0; i < n; ++i) {
    if (kind[i] != static_cast<uint8_t>(ParticleKind::body)) continue;
    auto& b = bodies_[std::size_t(owner[i])];
    Vec2 traction;
    if (wall_fit) {  // tangential only, along t = (-n_y, n_x)
      traction = {-p[i] * nx[i] - wall_shear[i] * ny[i], -p[i] * ny[i] + wall_shear[i] * nx[i]};
    } else {
      const double txx = 2 * mu * dvx_dx[i], tyy = 2 * mu * dvy_dy[i], txy = mu * (dvx_dy[i] + dvy_dx[i]);
      traction = {-p[i] * nx[i] + txx * nx[i] + txy * ny[i], -p[i] * ny[i] + txy * nx[i] + tyy * ny[i]};
    }
    double rx = x[i] - b.state.position.x, ry = y[i] - b.state.position.y;  // X^n: held in the stages
    box.minimum_image(rx, ry);
    b.force += ds[i] * traction;
    b.torque += ds[i] * cross({rx, ry}, traction);
  }
}

void Simulation::pass_immersed_boundary() {
  // Pass 8 of docs/method.md §12.2, the forcing of §9.4. The stage starts from V^n: the current
  // velocity in the predictor, the kept one in the corrector. [choice] The markers' target V^d is
  // the body's predicted velocity for this stage, V_b^n + dt a_b with a_b its last computed
  // acceleration (the prediction eq. 13 uses), so that it is at the same time level as the fluid's
  // stage velocity V*_j = V^n_j + dt a_j.
  if (ib_.empty()) return;
  const bool corrector = current_stage_ == Stage::corrector;
  ib_targets_.resize(bodies_.size());
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    const auto& b = bodies_[k];
    const BodyState& base = corrector ? b.state_n : b.state;
    if (b.prescribed()) {  // the prescribed velocity at t^{n+1}, the time level of V*_j
      ib_targets_[k] = {b.state.velocity, b.state.angular_velocity};
    } else {
      ib_targets_[k] = {base.velocity + dt_ * b.acceleration, base.angular_velocity + dt_ * b.angular_acceleration};
    }
  }
  const ImmersedBoundary::StageIn in{corrector ? store_[vx_n_] : store_[core_.vx],
                                     corrector ? store_[vy_n_] : store_[core_.vy],
                                     store_[volume_],
                                     store_[core_.mass],
                                     dt_,
                                     params_.ib_sweeps};
  ib_totals_[std::size_t(current_stage_)] = ib_.apply(in, store_[ax_], store_[ay_], ib_targets_, bodies_);
}

void Simulation::pass_volumes() {
  const int32_t n = store_.padded_size();
  const auto m = store_[core_.mass];
  const auto rho = store_[core_.rho];
  auto volume = store_[volume_];
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
  for (int32_t i = 0; i < n; ++i) volume[i] = m[i] / rho[i];  // omega = m / rho
}

void Simulation::pass_renormalised_velocity_derivatives() {
  // Pass 3 of docs/method.md §12.2, one pair loop (§4.5): B, Bh (eqs. 5, 7), <grad V> (eq. 4)
  // and <lap V> (eq. 6). <lap V> does not depend on the pressure and is needed before it, by the
  // boundary pressure (eq. 13; §12.3).
  const auto ctx = pair_context_with_records(store_[core_.vx]);
  const kernels::RenormalisedVelocityDerivativesOut out{
      {{store_[bxx_], store_[bxy_], store_[byy_]}, {store_[bhxx_], store_[bhxy_], store_[bhyy_]}, store_[renorm_flags_]},
      {store_[dvx_dx_], store_[dvx_dy_], store_[dvy_dx_], store_[dvy_dy_]},
      {store_[lap_vx_], store_[lap_vy_]}};
  const kernels::VectorIn v{store_[core_.vx], store_[core_.vy]};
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

void Simulation::pass_boundary_pressure() {
  const auto ctx = pair_context();
  // The facing-surface terms of eq. 13 read the boundary pressures of the previous evaluation from
  // a copy, so that no block reads a value another block has already overwritten.
  {
    const int32_t n = store_.padded_size();
    const auto p = store_[core_.p];
    auto lagged = store_[p_lagged_];
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
    for (int32_t i = 0; i < n; ++i) lagged[i] = p[i];
  }
  const kernels::BoundaryPressureIn in{
      {store_[bxx_], store_[bxy_], store_[byy_]},
      store_[core_.rho],
      store_[core_.kind],
      store_[core_.owner],
      {store_[core_.nx], store_[core_.ny]},
      {store_[bax_], store_[bay_]},
      {store_[lap_vx_], store_[lap_vy_]},
      store_[p_lagged_],
      params_.mu / params_.rho0,
      params_.body_force.x,
      params_.body_force.y,
      params_.p0,
      store_[wall_corner_],
      params_.corner_viscous_term};
  auto p = store_[core_.p];
  for_each_block_range(ctx.blocks.n_blocks(), [&](kernels::BlockRange r) { kernels::boundary_pressure(ctx, in, p, r); });
  // Boundary density from the EOS (eq. 3).
  const int32_t n = store_.size();
  const auto kind = store_[core_.kind];
  auto rho = store_[core_.rho];
  const double inv_c2 = 1.0 / (params_.c * params_.c);
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
  for (int32_t i = 0; i < n; ++i) {
    if (!is_fluid(kind[i])) rho[i] = params_.rho0 + (p[i] - params_.p0) * inv_c2;
  }
}

void Simulation::pass_pressure_gradient() {
  const auto ctx = pair_context_with_records(store_[core_.p]);
  pressure_records_run_ = stage_runs_;
  const kernels::SymTensorIn b{store_[bxx_], store_[bxy_], store_[byy_]};
  const kernels::PressureIn pr{store_[core_.p], store_[core_.rho]};
  const kernels::VectorOut g{store_[gx_], store_[gy_]};
  for_each_block_range(ctx.blocks.n_blocks(),
                       [&](kernels::BlockRange r) { kernels::pressure_gradient(ctx, b, pr, g, r); });
}

void Simulation::pass_pressure_second_derivatives() {
  const auto ctx = pressure_records_run_ == stage_runs_ ? pair_context_with_packed_records()
                                                        : pair_context_with_records(store_[core_.p]);
  const kernels::SymTensorIn b{store_[bxx_], store_[bxy_], store_[byy_]};
  const kernels::SymTensorIn bh{store_[bhxx_], store_[bhxy_], store_[bhyy_]};
  const kernels::PressureIn pr{store_[core_.p], store_[core_.rho]};
  const kernels::VectorIn g{store_[gx_], store_[gy_]};
  const auto div_grad_p = store_[div_grad_p_];
  const auto div_g = store_[div_g_];
  for_each_block_range(ctx.blocks.n_blocks(), [&](kernels::BlockRange r) {
    kernels::pressure_second_derivatives(ctx, b, bh, pr, g, div_grad_p, div_g, r);  // eqs. 10 and 9
  });
}

void Simulation::pass_rates() {
  const int32_t n = store_.size();
  const auto kind = store_[core_.kind];
  const auto rho = store_[core_.rho];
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
    // Momentum (docs/method.md §6.1): dV/dt = -G + (mu / rho) <lap V> + b.
    ax[i] = -gx[i] + mu / rho[i] * lx[i] + bx;
    ay[i] = -gy[i] + mu / rho[i] * ly[i] + by;
    // Modified continuity, eq. 8: drho/dt = -rho [div V + dt (<div <grad P/rho>> - <div grad P/rho>)].
    drho[i] = -rho[i] * (dxx[i] + dyy[i] + dt * (dg[i] - dgp[i]));
  }
}

void Simulation::update_stage(Stage stage) {
  const int32_t n = store_.size();
  const auto kind = store_[core_.kind];
  auto vx = store_[core_.vx], vy = store_[core_.vy], rho = store_[core_.rho], p = store_[core_.p];
  auto vxn = store_[vx_n_], vyn = store_[vy_n_], rhon = store_[rho_n_];
  const auto ax = store_[ax_], ay = store_[ay_], drho = store_[drho_dt_];
  const double dt = dt_, c2 = params_.c * params_.c, rho0 = params_.rho0, p0 = params_.p0;
  // Buffer particles keep the state pass_open_boundaries gave them (docs/method.md §15.2).
  const uint8_t* zone = zone_.valid() ? store_[zone_].data() : nullptr;
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
  for (int32_t i = 0; i < n; ++i) {
    if (!is_fluid(kind[i]) || (zone && !in_open_fluid(zone[i]))) continue;
    if (stage == Stage::predictor) {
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
  // Bodies, the same predictor-corrector on velocities (§10.2).
  for (auto& b : bodies_) {
    if (b.prescribed()) {  // the velocities at t^{n+1} (constant: as given)
      b.state_n = b.state;
      if (b.motion.kind != PrescribedMotion::Kind::constant) {
        b.state.velocity = b.motion.velocity(time_ + dt);
        b.state.angular_velocity = b.motion.angular_velocity(time_ + dt);
      }
      continue;
    }
    if (stage == Stage::predictor) {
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



}  // namespace ibsph
