// Construction and building the case: field registration, particles, walls, bodies.
#include "engine/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace ibsph {

namespace {

// Fluid particles are those of kind 0.
bool is_fluid(uint8_t kind) { return kind == static_cast<uint8_t>(ParticleKind::fluid); }

const FluidParameters& validated(const FluidParameters& p) {
  validate(p);
  return p;
}

}  // namespace

Simulation::Simulation(const FluidParameters& params, const SearchDomain& domain)
    : params_(validated(params)),
      domain_(domain),
      kernel_(kernels::WendlandQuintic::for_spacing(params.dx0)),
      core_(CoreFields::register_in(store_)),
      search_(domain, kernels::WendlandQuintic::for_spacing(params.dx0).h + params_.neighbour_skin_dx0 * params.dx0) {
  ref_x_ = store_.add_real("body_frame_x");
  ref_y_ = store_.add_real("body_frame_y");
  ref_nx_ = store_.add_real("body_frame_nx");
  ref_ny_ = store_.add_real("body_frame_ny");
  built_x_ = store_.add_real("neighbour_build_x");
  built_y_ = store_.add_real("neighbour_build_y");
  wall_corner_ = store_.add_byte("wall_corner");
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
  wall_shear_ = scratch("wall_shear");
  shift_x_ = scratch("shift_x");
  shift_y_ = scratch("shift_y");
}

int32_t Simulation::append_particle(ParticleKind kind, int32_t owner, Vec2 position, Vec2 velocity,
                                         double pressure) {
  if (prepared_) throw std::logic_error("particles and bodies must be added before the first step");
  const int32_t i = store_.size();
  store_.resize(i + 1);
  store_[core_.x][i] = position.x;
  store_[core_.y][i] = position.y;
  store_[core_.vx][i] = velocity.x;
  store_[core_.vy][i] = velocity.y;
  store_[core_.p][i] = pressure;
  store_[core_.rho][i] = params_.rho0 + (pressure - params_.p0) / (params_.c * params_.c);  // eq. 3
  store_[core_.mass][i] = params_.rho0 * params_.dx0 * params_.dx0;  // volume dx0^2 (docs/method.md §13.1)
  store_[core_.kind][i] = static_cast<uint8_t>(kind);
  store_[core_.owner][i] = owner;
  store_[core_.id][i] = next_id_++;
  return i;
}

void Simulation::add_fluid_particle(Vec2 position, Vec2 velocity, double pressure) {
  append_particle(ParticleKind::fluid, -1, position, velocity, pressure);
}

int32_t Simulation::add_wall(const Wall& wall) {
  walls_.push_back(wall);
  return static_cast<int32_t>(walls_.size()) - 1;
}

void Simulation::add_wall_particle(int32_t wall, Vec2 position, Vec2 normal) {
  if (wall < 0 || wall >= static_cast<int32_t>(walls_.size())) {
    throw std::invalid_argument("add_wall_particle: no wall " + std::to_string(wall));
  }
  const double norm = std::hypot(normal.x, normal.y);
  if (!(norm > 0)) throw std::invalid_argument("add_wall_particle: zero normal");
  const int32_t i =
      append_particle(ParticleKind::wall, wall, position, walls_[std::size_t(wall)].velocity, params_.p0);
  store_[core_.nx][i] = normal.x / norm;
  store_[core_.ny][i] = normal.y / norm;
  store_[core_.arc_length][i] = params_.dx0;
}

void Simulation::add_wall_segment(int32_t wall, Vec2 a, Vec2 b, Vec2 normal) {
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

void Simulation::mark_wall_corner(int32_t i) {
  if (steps_ > 0 || i < 0 || i >= store_.size() || store_[core_.kind][std::size_t(i)] != static_cast<uint8_t>(ParticleKind::wall))
    throw std::invalid_argument("mark_wall_corner: particle " + std::to_string(i) +
                                " is not a wall particle of a simulation that has not started");
  store_[wall_corner_][std::size_t(i)] = 1;
}

int32_t Simulation::add_body(std::shared_ptr<const BodyShape> shape, double density, const BodyState& initial,
                             bool fixed) {
  PrescribedMotion motion;
  if (fixed) motion.kind = PrescribedMotion::Kind::constant;
  return add_body(std::move(shape), density, initial, motion);
}

int32_t Simulation::add_body(std::shared_ptr<const BodyShape> shape, double density, const BodyState& initial,
                             const PrescribedMotion& motion) {
  if (prepared_) throw std::logic_error("particles and bodies must be added before the first step");
  if (!shape) throw std::invalid_argument("add_body: no shape");
  if (!(density > 0) || !std::isfinite(density)) {
    throw ParameterError("body density", format_number(density), "must be positive and finite");
  }
  RigidBody body;
  body.shape = std::move(shape);
  body.density = density;
  body.state = initial;
  body.motion = motion;
  if (motion.active() && motion.kind != PrescribedMotion::Kind::constant) {  // the motion's own start
    body.state.velocity = motion.velocity(0);
    body.state.angular_velocity = motion.angular_velocity(0);
    body.acceleration = motion.acceleration(0);
    body.angular_acceleration = motion.angular_acceleration(0);
  }
  body.state_n = body.state;
  body.start = body.state;
  bodies_.push_back(body);
  const auto index = static_cast<int32_t>(bodies_.size()) - 1;
  const auto& b = bodies_.back();
  if (params_.body_method == BodyMethod::immersed_boundary) {  // markers only; fluid fills the body
    SurfaceSamples markers = b.shape->surface(params_.ib_marker_spacing_dx0 * params_.dx0);
    const double retraction = params_.ib_marker_retraction_dx0 * params_.dx0;
    if (retraction > 0) {
      if (retraction >= 0.5 * b.shape->feature_size()) {
        const double size = b.shape->feature_size();
        bodies_.pop_back();
        throw ParameterError("solid.ib.marker_retraction_dx0", format_number(params_.ib_marker_retraction_dx0),
                             "the retraction " + format_number(retraction) +
                                 " m must be less than half the body's radius (half-thickness) " +
                                 format_number(size) + " m");
      }
      for (std::size_t k = 0; k < markers.points.size(); ++k)
        markers.points[k] = markers.points[k] - retraction * markers.normals[k];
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
    store_[core_.nx][i] = n.x;
    store_[core_.ny][i] = n.y;
    store_[core_.arc_length][i] = surface.arc_lengths[k];
    store_[ref_x_][i] = surface.points[k].x;
    store_[ref_y_][i] = surface.points[k].y;
    store_[ref_nx_][i] = surface.normals[k].x;
    store_[ref_ny_][i] = surface.normals[k].y;
  }
  return index;
}

bool Simulation::inside_any_body(Vec2 p, double margin) const {
  const auto box = search_.periodic_box();
  for (const auto& b : bodies_) {
    double dx = p.x - b.state.position.x, dy = p.y - b.state.position.y;
    box.minimum_image(dx, dy);
    // A point at distance d >= R + margin from the centre (R the bounding radius) has a signed
    // distance of at least d - R >= margin: skip the shape's own (iterative) test there.
    const double reach = b.shape->bounding_radius() + margin;
    if (margin >= 0 && dx * dx + dy * dy >= reach * reach) continue;
    if (b.shape->signed_distance(rotate({dx, dy}, -b.state.angle)) < margin) return true;
  }
  return false;
}

int32_t Simulation::fluid_count() const {
  const auto kind = store_[core_.kind];
  return static_cast<int32_t>(std::count_if(kind.begin(), kind.begin() + store_.size(), is_fluid));
}

}  // namespace ibsph
