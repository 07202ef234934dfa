#pragma once
// Small geometric helpers of the case layer: distances to wall segments (periodic-aware), which
// body holds a point, and the shapes of the case format.
#include <memory>

#include "engine/case_description.hpp"
#include "engine/rigid_body.hpp"
#include "engine/simulation.hpp"
#include "kernels/neighbour_blocks.hpp"

namespace ibsph {

// Distance from q to the segment [a, b], under the minimum image of `box`.
double distance_to_segment(Vec2 q, Vec2 a, Vec2 b, const kernels::PeriodicBox& box);
// The segment from a to b (one coordinate) covers the whole interval (to 1e-9 of its length).
bool spans(double a, double b, const Interval& range);
// The first body of `sim` whose shape holds q (signed distance < 0), or nullptr.
const RigidBody* body_containing(const Simulation& sim, Vec2 q);
// The shape a case describes (throws std::invalid_argument for a shape that cannot be, e.g. a
// polygon that is not convex).
std::shared_ptr<const BodyShape> make_shape(const ShapeSpec& shape);
// The motion a case describes.
PrescribedMotion make_motion(const MotionSpec& motion);

}  // namespace ibsph
