#include "engine/open_boundary.hpp"

#include <array>
#include <cmath>
#include <numbers>

#include "engine/parameter_table.hpp"

namespace ibsph {

std::span<const std::string_view> choice_names(OpenBoundary::Kind) {
  static constexpr std::array<std::string_view, 2> names{"inflow", "outflow"};
  return names;
}
std::span<const std::string_view> choice_names(OpenBoundary::Side) {
  static constexpr std::array<std::string_view, 4> names{"x_min", "x_max", "y_min", "y_max"};
  return names;
}
std::span<const std::string_view> choice_names(OpenBoundary::Profile) {
  static constexpr std::array<std::string_view, 2> names{"uniform", "parabolic"};
  return names;
}

Vec2 OpenBoundary::inward_normal() const {
  switch (side) {
    case Side::x_min: return {1, 0};
    case Side::x_max: return {-1, 0};
    case Side::y_min: return {0, 1};
    case Side::y_max: return {0, -1};
  }
  return {1, 0};
}

Vec2 OpenBoundary::point_on_line() const {
  const bool across_x = side == Side::x_min || side == Side::x_max;
  return across_x ? Vec2{position, 0} : Vec2{0, position};
}

double OpenBoundary::along(Vec2 p) const {
  const bool across_x = side == Side::x_min || side == Side::x_max;
  return across_x ? p.y : p.x;
}

double OpenBoundary::ramp_factor(double t) const {
  if (!(ramp_time > 0) || t >= ramp_time) return 1;
  if (t <= 0) return 0;
  const double s = std::sin(0.5 * std::numbers::pi * t / ramp_time);
  return s * s;  // smooth at both ends: no acceleration jump at the start or at t = T
}

Vec2 OpenBoundary::inflow_velocity(double t, double s) const {
  double u = speed * ramp_factor(t);
  if (profile == Profile::parabolic) {
    const double xi = (s - span_min) / (span_max - span_min);
    u *= xi > 0 && xi < 1 ? 4 * xi * (1 - xi) : 0;
  }
  return u * inward_normal();
}

void validate(const OpenBoundary& b, const std::string& path, double dx0, double support, double skin_dx0) {
  // A fluid particle at the line sees one support deep into the buffer; the back of an inflow
  // buffer trails by up to half the skin between neighbour-list builds, when new particles enter
  // (docs/method.md §15.3).
  const double needed = support + 0.5 * skin_dx0 * dx0;
  if (!(b.layers * dx0 >= needed)) {
    throw ParameterError(path + ".layers", std::to_string(b.layers),
                         "the buffer (" + format_number(b.layers * dx0) +
                             " m) must be at least the kernel support plus half the neighbour skin, " +
                             format_number(needed) + " m = " + format_number(needed / dx0) + " dx0");
  }
  if (!std::isfinite(b.position)) throw ParameterError(path + ".position_m", format_number(b.position), "must be finite");
  if (!(b.span_max > b.span_min) || !std::isfinite(b.span_min) || !std::isfinite(b.span_max)) {
    throw ParameterError(path + ".span_m", "[" + format_number(b.span_min) + ", " + format_number(b.span_max) + "]",
                         "must be a finite interval with the maximum greater than the minimum");
  }
  if (b.kind == OpenBoundary::Kind::inflow) {
    if (!(b.speed >= 0) || !std::isfinite(b.speed))
      throw ParameterError(path + ".speed_m_s", format_number(b.speed), "must be finite and not negative");
    // A speed switched on at once sends a pressure wave of rho c U down the channel.
    if (!(b.ramp_time > 0) || !std::isfinite(b.ramp_time))
      throw ParameterError(path + ".ramp_time_s", format_number(b.ramp_time), "must be positive and finite");
  } else if (!std::isfinite(b.pressure)) {
    throw ParameterError(path + ".pressure_Pa", format_number(b.pressure), "must be finite");
  }
}

}  // namespace ibsph
