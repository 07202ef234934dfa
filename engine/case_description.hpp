#pragma once
// A case: everything that defines a run, as read from a case file (docs/case-format.md) or built
// in C++. engine/case_schema.hpp describes every member once; engine/case_reader.hpp reads and
// writes the file; engine/case_builder.hpp turns a case into a Simulation.
//
// The format is versioned (`ibsph_case`) and keyed by name, so that shapes, boundary types and
// a third dimension can be added as new keys and new `type` values without changing what an
// existing file means.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/fluid_parameters.hpp"
#include "engine/open_boundary.hpp"
#include "engine/parameter_table.hpp"
#include "engine/vec2.hpp"

namespace ibsph {

inline constexpr int case_format_version = 1;

struct CaseHeader {
  int format = case_format_version;  // key ibsph_case
  std::string name;                  // names the run (default: the file's stem)
  std::string description;           // free text
  int dimension = 2;
  double t_end = 0;                  // [s] (no default)
};

// The region that holds the fluid and the walls. Non-periodic sides are where a box wall
// stands; a periodic direction has its length rounded to a whole number of spacings.
struct DomainSpec {
  Interval x{}, y{};  // [m]
  bool periodic_x = false, periodic_y = false;
  // Buffer depth [dx0] of the open boundary on each side (indexed by OpenBoundary::Side: x_min,
  // x_max, y_min, y_max), 0 for a closed side. Not a key: set from open_boundaries by
  // with_open_sides() (engine/case_builder.hpp). An open side has no box wall, the walls along
  // it run on through the buffer, and the fluid lattice fills the buffer.
  std::array<int, 4> open_layers{};
  [[nodiscard]] bool open(OpenBoundary::Side s) const { return open_layers[std::size_t(s)] > 0; }
};

enum class WallType : uint8_t { box, segment };
std::span<const std::string_view> choice_names(WallType);

// One entry of `walls`. A box stands on the domain's non-periodic sides, one layer of particles
// dx0 apart, the corners on the bottom and top sides (docs/case-format.md, "walls"). A segment is
// a straight layer from `from` to `to` (both ends included); a segment that spans a periodic
// direction's whole length is laid out at the half-spacing offsets of the fluid lattice instead.
struct WallSpec {
  WallType type = WallType::box;
  Vec2 bottom_velocity{}, top_velocity{}, left_velocity{}, right_velocity{};  // box [m/s]
  Vec2 from{}, to{};   // segment ends [m]
  Vec2 normal{};       // segment normal, pointing into the fluid (normalised when built)
  Vec2 velocity{};     // segment velocity [m/s]
};

enum class ShapeType : uint8_t { circle, ellipse, rectangle, polygon };
std::span<const std::string_view> choice_names(ShapeType);

struct ShapeSpec {
  ShapeType type = ShapeType::circle;
  double radius = 0;         // circle [m]
  Vec2 semi_axes{};          // ellipse: along the body's x and y [m]
  Vec2 size{};               // rectangle: width and height [m]
  double corner_radius = 0;  // rectangle [m]
  std::vector<Vec2> vertices;  // polygon, convex, in the body frame (re-centred on its centroid) [m]
};

// free: moved by the fluid, gravity and contact; fixed: keeps its initial velocities; sinusoidal
// and table: prescribed (engine/rigid_body.hpp, PrescribedMotion).
enum class BodyMotion : uint8_t { free, fixed, sinusoidal, table };
std::span<const std::string_view> choice_names(BodyMotion);

struct MotionSpec {
  BodyMotion type = BodyMotion::free;
  Vec2 mean_velocity{}, velocity_amplitude{};         // sinusoidal [m/s]
  double mean_angular_velocity = 0, angular_amplitude = 0;  // sinusoidal [rad/s]
  double frequency = 0, phase = 0;                    // sinusoidal [Hz], [rad]
  std::vector<double> t;                              // table [s]
  std::vector<Vec2> velocity;                         // table [m/s]
  std::vector<double> angular_velocity;               // table [rad/s]
};

struct BodySpec {
  ShapeSpec shape;
  double density = 0;      // [kg/m^3] (no default)
  Vec2 position{};         // centre [m] (no default)
  double angle = 0;        // [rad]
  Vec2 velocity{};         // [m/s]
  double angular_velocity = 0;  // [rad/s]
  MotionSpec motion;            // "free", "fixed", or an object {"type": "sinusoidal" | "table", ...}
};

enum class InitialVelocityType : uint8_t { rest, uniform, linear_in_y, taylor_green };
std::span<const std::string_view> choice_names(InitialVelocityType);

// The fluid's velocity (and, for the Taylor-Green vortex, pressure) at t = 0. With the immersed
// boundary, fluid inside a body starts at the body's rigid velocity instead.
struct InitialVelocitySpec {
  InitialVelocityType type = InitialVelocityType::rest;
  Vec2 velocity{};                 // uniform [m/s]
  Vec2 bottom{}, top{};            // linear_in_y: at the domain's lowest and highest y [m/s]
  double amplitude = 0;            // taylor_green: U [m/s]
};

struct OutputSpec {
  double record_interval = 0;    // bodies.npy rows every this many seconds [s] (0: every step)
  double snapshot_interval = 0;  // particle snapshots [s] (0: the first and the last only)
  bool vtk = false;              // also write the snapshots for ParaView
};

struct CaseDescription {
  CaseHeader header;
  FluidParameters fluid;          // the fluid, numerics, gravity, contact and solid sections
  bool viscosity_as_nu = false;   // the file gave fluid.nu_m2_s (mu = nu rho0), not fluid.mu_Pa_s
  double nu = 0;                  // that nu [m^2/s]
  DomainSpec domain;
  std::vector<WallSpec> walls;
  InitialVelocitySpec initial_velocity;
  std::vector<BodySpec> bodies;
  // Inflows and outflows, each on one side of the domain (its line on the domain's edge, its
  // span the domain's extent along it: set by the builder, not keys).
  std::vector<OpenBoundary> open_boundaries;
  OutputSpec output;
};

}  // namespace ibsph
