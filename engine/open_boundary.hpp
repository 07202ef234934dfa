#pragma once
// An open boundary: a straight line across a channel with a buffer of particles behind it, through
// which fluid enters (inflow) or leaves (outflow). docs/method.md §15.
//
// The buffer is `layers` spacings deep on the far side of the line from the fluid. Its particles
// are fluid particles to every pair pass, so that a fluid particle near the line has a full
// support, but their state is not integrated: it is set at the start of each stage,
//   * inflow:  the velocity prescribed (the profile, ramped up in time), the pressure extrapolated
//              from the fluid through the particle's mirror point (first order);
//   * outflow: the pressure prescribed, the velocity the fluid's at the mirror point (zero normal
//              gradient);
// after Tafuni, Dominguez, Vacondio & Crespo (2018), Comput. Methods Appl. Mech. Engrg. 342,
// 604-624. A buffer particle that crosses the line into the fluid becomes fluid, and a new one
// enters at the back of the inflow buffer; a fluid particle that crosses an outflow line joins
// that buffer and is removed once it has passed its back.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "engine/vec2.hpp"

namespace ibsph {

struct OpenBoundary {
  enum class Kind : uint8_t { inflow, outflow };
  // The side of the fluid region the boundary closes; the line is x = position (x_min, x_max) or
  // y = position (y_min, y_max), the buffer beyond it.
  enum class Side : uint8_t { x_min, x_max, y_min, y_max };
  enum class Profile : uint8_t { uniform, parabolic };

  Kind kind = Kind::inflow;
  Side side = Side::x_min;
  double position = 0;                // the line's coordinate [m]
  double span_min = 0, span_max = 0;  // the channel's extent along the line, wall to wall [m]
  Profile profile = Profile::uniform;
  // Inflow: the speed through the line into the fluid [m/s], uniform or the centre-line speed of
  // the parabola 4 U s (1 - s) over the span (mean 2/3 U); it rises as sin^2(pi t / (2 T)) over
  // the ramp time T (> 0).
  double speed = 0;
  double ramp_time = 0;  // [s] (no default)
  double pressure = 0;   // outflow: the buffer's pressure [Pa]
  int layers = 6;        // buffer depth [dx0]

  // Unit normal from the buffer into the fluid.
  [[nodiscard]] Vec2 inward_normal() const;
  // Distance of p behind the line, into the buffer side (negative on the fluid's side) [m].
  [[nodiscard]] double depth(Vec2 p) const { return -dot(p - point_on_line(), inward_normal()); }
  // Coordinate of p along the line [m].
  [[nodiscard]] double along(Vec2 p) const;
  [[nodiscard]] Vec2 point_on_line() const;
  // The inflow velocity at time t for a particle at coordinate s along the line [m/s].
  [[nodiscard]] Vec2 inflow_velocity(double t, double s) const;
  [[nodiscard]] double ramp_factor(double t) const;
};

std::span<const std::string_view> choice_names(OpenBoundary::Kind);
std::span<const std::string_view> choice_names(OpenBoundary::Side);
std::span<const std::string_view> choice_names(OpenBoundary::Profile);

// Throws ParameterError at `path` + ".<key>" (the case-file keys of docs/case-format.md) for a
// boundary that cannot work: a buffer thinner than the kernel support plus half the neighbour
// skin (a fluid particle would see past its back), an empty span, a non-finite or negative speed,
// a ramp time that is not positive.
void validate(const OpenBoundary& b, const std::string& path, double dx0, double support, double skin_dx0);

}  // namespace ibsph
