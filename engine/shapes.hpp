#pragma once
// The body shapes (engine/body_shape.hpp): circle, ellipse, rectangle with optionally rounded
// corners, convex polygon. Each is defined about its centroid; mass properties are exact
// (closed forms; the ellipse's perimeter by the trapezoid rule on its periodic integrand, which
// converges exponentially), distances and closest points exact (the ellipse's by Eberly's robust
// bisection), surfaces sampled at about the requested spacing (docs/method.md §7.2-§7.3).
#include <vector>

#include "engine/body_shape.hpp"

namespace ibsph {

class Circle final : public BodyShape {
 public:
  explicit Circle(double radius);
  [[nodiscard]] double radius() const { return radius_; }
  [[nodiscard]] double area() const override;
  [[nodiscard]] double polar_moment_of_area() const override;
  [[nodiscard]] double perimeter() const override;
  [[nodiscard]] double signed_distance(Vec2 local) const override;
  [[nodiscard]] SurfacePoint closest_point(Vec2 local) const override;
  [[nodiscard]] Vec2 support(Vec2 direction) const override;
  [[nodiscard]] double support_extent(Vec2) const override { return radius_; }
  // N = round(2 pi R / spacing) points (at least 3), each with arc length 2 pi R / N and the exact
  // normal, the first at the top.
  [[nodiscard]] SurfaceSamples surface(double spacing) const override;
  [[nodiscard]] double bounding_radius() const override { return radius_; }
  [[nodiscard]] double feature_size() const override { return radius_; }

 private:
  double radius_;
};

// Semi-axes a along the body's x and b along its y.
class Ellipse final : public BodyShape {
 public:
  Ellipse(double semi_axis_x, double semi_axis_y);
  [[nodiscard]] double area() const override;
  [[nodiscard]] double polar_moment_of_area() const override;
  [[nodiscard]] double perimeter() const override { return perimeter_; }
  [[nodiscard]] double signed_distance(Vec2 local) const override;
  [[nodiscard]] bool contains(Vec2 local) const override;
  [[nodiscard]] SurfacePoint closest_point(Vec2 local) const override;
  [[nodiscard]] Vec2 support(Vec2 direction) const override;
  // N = round(perimeter / spacing) points (at least 8) equally spaced in arc length, the first at
  // the top; normals and lengths from the neighbouring samples (shapes.cpp, close_surface), so
  // that sum n dS = 0 exactly.
  [[nodiscard]] SurfaceSamples surface(double spacing) const override;
  [[nodiscard]] double bounding_radius() const override;
  [[nodiscard]] double feature_size() const override;

 private:
  double a_, b_, perimeter_;
};

// A convex polygon. The vertices may be given in either orientation, relative to any point: the
// polygon is re-centred on its centroid (offset() is the centroid of the vertices as given).
// Refused: fewer than 3 vertices, a vertex repeated, three in a row on a line, a polygon that is
// not strictly convex or that crosses itself.
class ConvexPolygon final : public BodyShape {
 public:
  explicit ConvexPolygon(std::vector<Vec2> vertices);
  [[nodiscard]] const std::vector<Vec2>& vertices() const { return vertices_; }  // centroid-relative, counterclockwise
  [[nodiscard]] Vec2 offset() const { return offset_; }
  [[nodiscard]] double area() const override { return area_; }
  [[nodiscard]] double polar_moment_of_area() const override { return polar_moment_; }
  [[nodiscard]] double perimeter() const override;
  [[nodiscard]] double signed_distance(Vec2 local) const override;
  [[nodiscard]] bool contains(Vec2 local) const override;
  [[nodiscard]] SurfacePoint closest_point(Vec2 local) const override;
  [[nodiscard]] Vec2 support(Vec2 direction) const override;
  double corners(std::vector<Vec2>& centres) const override;
  // Each side in round(length / spacing) equal intervals (at least 1), the vertices included; a
  // vertex's sample carries the half intervals on both sides (body_shape.hpp).
  [[nodiscard]] SurfaceSamples surface(double spacing) const override;
  [[nodiscard]] double bounding_radius() const override { return bounding_radius_; }
  [[nodiscard]] double feature_size() const override;  // the distance from the centroid to the nearest side

 private:
  std::vector<Vec2> vertices_;
  // Outward unit normal of side k (from vertex k to k + 1), and the largest |vertex|: kept, since
  // the IB inside test and the set-up's fill ask for them at every particle.
  std::vector<Vec2> side_normals_;
  Vec2 offset_{};
  double area_ = 0, polar_moment_ = 0, bounding_radius_ = 0;
};

// A rectangle of half-widths hx (along the body's x) and hy, its corners rounded with radius
// corner_radius (0: sharp corners, then it is a ConvexPolygon's square-cornered rectangle).
class Rectangle final : public BodyShape {
 public:
  Rectangle(double half_width, double half_height, double corner_radius = 0);
  [[nodiscard]] double area() const override;
  [[nodiscard]] double polar_moment_of_area() const override;
  [[nodiscard]] double perimeter() const override;
  [[nodiscard]] double signed_distance(Vec2 local) const override;
  [[nodiscard]] SurfacePoint closest_point(Vec2 local) const override;
  [[nodiscard]] Vec2 support(Vec2 direction) const override;
  double corners(std::vector<Vec2>& centres) const override;
  // Sharp corners: as a polygon. Rounded: N = round(perimeter / spacing) points equally spaced in
  // arc length, the first at the top centre, normals and lengths as the ellipse's.
  [[nodiscard]] SurfaceSamples surface(double spacing) const override;
  [[nodiscard]] double bounding_radius() const override { return bounding_radius_; }
  [[nodiscard]] double feature_size() const override { return hx_ < hy_ ? hx_ : hy_; }

 private:
  double hx_, hy_, rc_, bounding_radius_;
};

}  // namespace ibsph
