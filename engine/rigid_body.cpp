#include "engine/rigid_body.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ibsph {

Circle::Circle(double radius) : radius_(radius) {
  if (!(radius > 0) || !std::isfinite(radius)) {
    throw std::invalid_argument("circle radius must be positive, got " + std::to_string(radius) + " m");
  }
}

double Circle::area() const { return std::numbers::pi * radius_ * radius_; }
double Circle::polar_moment_of_area() const { return 0.5 * std::numbers::pi * radius_ * radius_ * radius_ * radius_; }
double Circle::signed_distance(Vec2 local) const { return norm(local) - radius_; }

SurfaceSamples Circle::surface(double spacing) const {
  const double circumference = 2 * std::numbers::pi * radius_;
  const auto n = std::max<long>(3, std::lround(circumference / spacing));
  SurfaceSamples s;
  s.points.reserve(std::size_t(n));
  for (long k = 0; k < n; ++k) {
    // Starting at the top makes the set mirror-symmetric about the vertical axis for any n, so a
    // body falling in a symmetric box has no sideways bias from its own discretisation.
    const double phi = 0.5 * std::numbers::pi + 2 * std::numbers::pi * double(k) / double(n);
    const Vec2 normal{std::cos(phi), std::sin(phi)};
    s.points.push_back(radius_ * normal);
    s.normals.push_back(normal);
    s.arc_lengths.push_back(circumference / double(n));
  }
  return s;
}

Vec2 wall_contact_force(const RigidBody& body, const std::vector<ContactPlane>& walls, const ContactModel& model) {
  Vec2 f{};
  if (!(model.range > 0) || model.force_scale == 0) return f;
  for (const auto& w : walls) {
    const double gap = dot(body.state.position - w.point, w.normal) - body.shape->bounding_radius();
    if (gap < model.range) {
      const double depth = (model.range - gap) / model.range;  // 0 at the edge of the range, 1 at contact
      f += (model.force_scale * depth * depth) * w.normal;
    }
  }
  return f;
}

}  // namespace ibsph
