#pragma once
// The shape of a rigid body (docs/method.md §8.1), in the body frame: the centroid at the origin,
// angle 0. Everything the engine asks of a shape goes through this interface: mass properties,
// inside test and signed distance (laying out the fluid, the IB inside lists), closest surface
// point and normal, support points (contact), and the surface sampled at about dx0 (body
// particles of the direct method, markers of the immersed boundary). engine/shapes.hpp has the
// shapes: circle, ellipse, rectangle with optionally rounded corners, convex polygon.
#include <vector>

#include "engine/vec2.hpp"

namespace ibsph {

// Points on a body surface in the body frame.
struct SurfaceSamples {
  std::vector<Vec2> points;
  std::vector<Vec2> normals;        // outward unit normals (pointing into the fluid)
  std::vector<double> arc_lengths;  // surface length each point represents [m]; they sum to the perimeter
};

// The nearest point of the surface to a point, with the outward normal there.
struct SurfacePoint {
  Vec2 point;
  Vec2 normal;
  double signed_distance = 0;  // from the surface to the query point: negative inside
};

class BodyShape {
 public:
  virtual ~BodyShape() = default;
  [[nodiscard]] virtual double area() const = 0;                  // [m^2]
  [[nodiscard]] virtual double polar_moment_of_area() const = 0;  // integral of |r|^2 dA about the centroid [m^4]
  [[nodiscard]] virtual double perimeter() const = 0;             // [m]
  // Signed distance from the surface: negative inside.
  [[nodiscard]] virtual double signed_distance(Vec2 local) const = 0;
  // Whether the point lies strictly inside: signed_distance(local) < 0, by a cheaper test where the
  // shape has one (an ellipse's quadratic form, a polygon's half-planes) instead of the nearest point.
  [[nodiscard]] virtual bool contains(Vec2 local) const { return signed_distance(local) < 0; }
  [[nodiscard]] virtual SurfacePoint closest_point(Vec2 local) const = 0;
  // The point of the shape farthest along `direction` (any length but zero), and how far along
  // the unit `direction` it lies (exact: a circle's radius, not a product of rounded components).
  [[nodiscard]] virtual Vec2 support(Vec2 direction) const = 0;
  [[nodiscard]] virtual double support_extent(Vec2 unit_direction) const { return dot(support(unit_direction), unit_direction); }
  // The centres of the shape's corners, appended to `centres`, and their radius: a polygon's
  // vertices (radius 0), a rectangle's four corners (the centres of its corner arcs when
  // rounded); none for a smooth shape. A flat side then touches a wall or another flat side at
  // both its ends, instead of at whichever end the one support point picks (engine/contact.cpp).
  virtual double corners(std::vector<Vec2>& /*centres*/) const { return 0; }
  // Samples about `spacing` apart along the surface, each with its normal and the surface length
  // it stands for. Where the surface has a corner the corner's sample carries the two half
  // intervals it stands for: its normal is the mean of the two sides' normals weighted by them
  // (docs/method.md §7.3), so that sum n dS over the samples is zero, as it is for the surface.
  [[nodiscard]] virtual SurfaceSamples surface(double spacing) const = 0;
  [[nodiscard]] virtual double bounding_radius() const = 0;  // largest |r| of the shape
  // The smallest length that has to be resolved: the radius of a circle, the half-thickness of the
  // others (a spacing must be at most a quarter of it).
  [[nodiscard]] virtual double feature_size() const = 0;
};

}  // namespace ibsph
