#pragma once
// Rigid bodies (docs/method.md §8): shape, mass properties, state, prescribed motion. The contact
// forces between bodies and walls are in engine/contact.hpp.
//
// A body is a shape (behind the BodyShape interface, engine/body_shape.hpp; the shapes are in
// engine/shapes.hpp) with a density; its state is the centroid's position, the angle and their
// rates. Bodies are advanced by the same predictor-corrector as the fluid (eqs. 14-15,
// §10.2): M dV/dt = f_b + (M - rho0 A) g + f_contact, I dOmega/dt = m_b.
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/shapes.hpp"
#include "engine/vec2.hpp"

namespace ibsph {

struct BodyState {
  Vec2 position{};          // centre [m]
  double angle = 0;         // [rad]
  Vec2 velocity{};          // [m/s]
  double angular_velocity = 0;  // [rad/s]
};

// A motion prescribed as a function of time (docs/method.md §8.5): the body then moves as told,
// whatever the fluid does, and its force and torque are still computed and recorded.
//   constant:   V = V0, Omega = Omega0 (the initial velocities; at rest if they are zero)
//   sinusoidal: V(t) = V_mean + V_amp sin(2 pi f t + phase), Omega likewise (one frequency)
//   table:      V and Omega linear between the rows of a table (t_k, V_k, Omega_k), constant
//               before the first and after the last row
// Positions follow exactly: X(t) = X(0) + the integral of V (for a table, of the piecewise-linear
// V); the constant motion is stepped as X += dt V0, which is exact for it.
struct PrescribedMotion {
  enum class Kind : uint8_t { none, constant, sinusoidal, table };
  Kind kind = Kind::none;
  Vec2 velocity_mean{}, velocity_amplitude{};  // sinusoidal [m/s]
  double angular_mean = 0, angular_amplitude = 0;  // sinusoidal [rad/s]
  double frequency = 0, phase = 0;  // sinusoidal [Hz], [rad]
  std::vector<double> table_t;      // table [s], increasing
  std::vector<Vec2> table_velocity;
  std::vector<double> table_angular_velocity;

  [[nodiscard]] bool active() const { return kind != Kind::none; }
  [[nodiscard]] Vec2 velocity(double t) const;
  [[nodiscard]] double angular_velocity(double t) const;
  [[nodiscard]] Vec2 acceleration(double t) const;
  [[nodiscard]] double angular_acceleration(double t) const;
  // The displacement and the rotation from t = 0 to t (constant: not used, see above).
  [[nodiscard]] Vec2 displacement(double t) const;
  [[nodiscard]] double rotation(double t) const;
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
  Vec2 contact_force{};     // contact force of the last stage, from walls and bodies [N/m]
  double contact_torque = 0;  // its torque about the centroid [N]
  PrescribedMotion motion;  // none: free; else the body moves as prescribed
  BodyState start{};        // the state at t = 0, from which a prescribed motion's position follows

  [[nodiscard]] bool prescribed() const { return motion.active(); }
  [[nodiscard]] double mass() const { return density * shape->area(); }                      // [kg/m]
  [[nodiscard]] double inertia() const { return density * shape->polar_moment_of_area(); }   // [kg m]
  // Position of a body-frame point in the world at the current state.
  [[nodiscard]] Vec2 to_world(Vec2 local) const { return state.position + rotate(local, state.angle); }
};

// A flat wall that bodies may not cross: points p with (p - point) . normal >= 0 are on the fluid side.
struct ContactPlane {
  Vec2 point{};
  Vec2 normal{};  // unit, pointing into the fluid
  Vec2 velocity{};  // the wall's velocity along itself (a moving wall drags a body by friction) [m/s]
};

}  // namespace ibsph
