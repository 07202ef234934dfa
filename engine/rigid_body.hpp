#pragma once
// Rigid bodies (docs/method.md §8): shape, mass properties, state, and the body-wall contact force.
//
// A body is a shape (behind the BodyShape interface: circles now; a polygon or a signed-distance
// shape can implement it later) with a density; its state is the centre position, angle and
// their rates. Bodies are advanced by the same predictor-corrector as the fluid (eqs. 14-15,
// §10.2): M dV/dt = f_b + (M - rho0 A) g + f_contact, I dOmega/dt = m_b.
#include <memory>
#include <vector>

#include "engine/vec2.hpp"

namespace ibsph {

// Points on a body surface in the body frame (centre at the origin, angle 0).
struct SurfaceSamples {
  std::vector<Vec2> points;
  std::vector<Vec2> normals;  // outward unit normals (pointing into the fluid)
  std::vector<double> arc_lengths;  // surface length each point represents [m]
};

class BodyShape {
 public:
  virtual ~BodyShape() = default;
  [[nodiscard]] virtual double area() const = 0;                     // [m^2]
  [[nodiscard]] virtual double polar_moment_of_area() const = 0;     // integral of |r|^2 dA about the centre [m^4]
  // Signed distance from the surface in the body frame: negative inside.
  [[nodiscard]] virtual double signed_distance(Vec2 local) const = 0;
  // Samples at a spacing close to `spacing`.
  [[nodiscard]] virtual SurfaceSamples surface(double spacing) const = 0;
  [[nodiscard]] virtual double bounding_radius() const = 0;
};

class Circle final : public BodyShape {
 public:
  explicit Circle(double radius);
  [[nodiscard]] double radius() const { return radius_; }
  [[nodiscard]] double area() const override;
  [[nodiscard]] double polar_moment_of_area() const override;
  [[nodiscard]] double signed_distance(Vec2 local) const override;
  // N = round(2 pi R / spacing) points, each with arc length 2 pi R / N and the exact normal.
  [[nodiscard]] SurfaceSamples surface(double spacing) const override;
  [[nodiscard]] double bounding_radius() const override { return radius_; }

 private:
  double radius_;
};

struct BodyState {
  Vec2 position{};          // centre [m]
  double angle = 0;         // [rad]
  Vec2 velocity{};          // [m/s]
  double angular_velocity = 0;  // [rad/s]
};

struct RigidBody {
  std::shared_ptr<const BodyShape> shape;
  double density = 0;       // [kg/m^3]
  BodyState state{};
  BodyState state_n{};      // state at t^n, kept through the stages of a step
  Vec2 acceleration{};      // last computed (the "predicted" acceleration of eq. 13) [m/s^2]
  double angular_acceleration = 0;  // [rad/s^2]
  Vec2 force{};             // hydrodynamic force of the last stage, per unit depth [N/m]
  double torque = 0;        // hydrodynamic torque of the last stage, per unit depth [N]
  Vec2 contact_force{};     // body-wall contact force of the last stage [N/m]
  bool fixed = false;       // prescribed motion: velocity and angular velocity stay at their initial values

  [[nodiscard]] double mass() const { return density * shape->area(); }                      // [kg/m]
  [[nodiscard]] double inertia() const { return density * shape->polar_moment_of_area(); }   // [kg m]
  // Position of a body-frame point in the world at the current state.
  [[nodiscard]] Vec2 to_world(Vec2 local) const { return state.position + rotate(local, state.angle); }
};

// A flat wall that bodies may not cross: points p with (p - point) . normal >= 0 are on the fluid side.
struct ContactPlane {
  Vec2 point{};
  Vec2 normal{};  // unit, pointing into the fluid
};

// Short-range repulsion between a body and a wall, in the style of Glowinski et al. 2001
// (J. Comput. Phys. 169, eq. for the particle-wall force): with the gap s between the body's
// surface and the wall (s = distance of the centre to the wall minus the bounding radius),
//   F = force_scale ((range - s) / range)^2 n   for s < range, 0 otherwise,
// n the wall normal. Glowinski's (1/eps)(2R + rho - d')^2 is the same law with d' = 2 (R + s) and
// rho = 2 range; force_scale plays the part of (2 range)^2 / eps.
struct ContactModel {
  double range = 0;        // [m] (the scenarios use 2 dx0)
  double force_scale = 0;  // [N/m] force per unit depth at contact (s = 0)
};

[[nodiscard]] Vec2 wall_contact_force(const RigidBody& body, const std::vector<ContactPlane>& walls,
                                      const ContactModel& model);

}  // namespace ibsph
