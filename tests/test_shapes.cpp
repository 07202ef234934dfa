// The body shapes (engine/shapes.hpp): exact mass properties, surface samples about dx0 apart
// whose sum n dS vanishes, and distance, closest point and normal equal to a brute-force
// evaluation from an independent description of each boundary, at 1e4 random points.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include "engine/shapes.hpp"

using namespace ibsph;

namespace {

constexpr double pi = std::numbers::pi;

bool close(double got, double want, double relative) { return std::abs(got - want) <= relative * std::abs(want); }

// An independent description of a boundary: dense points along it with their outward normals,
// and an inside test, written from the shape's definition (not from engine/shapes.cpp).
struct Boundary {
  std::vector<Vec2> points, normals;
  std::function<bool(Vec2)> inside;
};

Boundary ellipse_boundary(double a, double b, int n) {
  Boundary B;
  for (int k = 0; k < n; ++k) {
    const double t = 2 * pi * k / n;
    const Vec2 p{a * std::cos(t), b * std::sin(t)};
    const Vec2 g{p.x / (a * a), p.y / (b * b)};
    B.points.push_back(p);
    B.normals.push_back((1.0 / norm(g)) * g);
  }
  B.inside = [=](Vec2 p) { return (p.x / a) * (p.x / a) + (p.y / b) * (p.y / b) < 1; };
  return B;
}

Boundary polyline_boundary(const std::vector<Vec2>& v, int per_side) {
  Boundary B;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Vec2 a = v[k], b = v[(k + 1) % v.size()];
    const Vec2 d = b - a;
    const Vec2 n = (1.0 / norm(d)) * Vec2{d.y, -d.x};
    for (int j = 0; j < per_side; ++j) {
      B.points.push_back(a + (double(j) / per_side) * d);
      B.normals.push_back(n);
    }
  }
  B.inside = [v](Vec2 p) {
    for (std::size_t k = 0; k < v.size(); ++k)
      if (cross(v[(k + 1) % v.size()] - v[k], p - v[k]) <= 0) return false;
    return true;
  };
  return B;
}

Boundary rounded_rectangle_boundary(double hx, double hy, double rc, int n_side, int n_arc) {
  Boundary B;
  const double ex = hx - rc, ey = hy - rc;
  const auto side = [&](Vec2 a, Vec2 b, Vec2 normal) {
    for (int j = 0; j < n_side; ++j) {
      B.points.push_back(a + (double(j) / n_side) * (b - a));
      B.normals.push_back(normal);
    }
  };
  const auto arc = [&](Vec2 c, double a0) {
    for (int j = 0; j < n_arc; ++j) {
      const double t = a0 + 0.5 * pi * j / n_arc;
      const Vec2 n{std::cos(t), std::sin(t)};
      B.points.push_back(c + rc * n);
      B.normals.push_back(n);
    }
  };
  side({hx, -ey}, {hx, ey}, {1, 0});
  arc({ex, ey}, 0);
  side({ex, hy}, {-ex, hy}, {0, 1});
  arc({-ex, ey}, 0.5 * pi);
  side({-hx, ey}, {-hx, -ey}, {-1, 0});
  arc({-ex, -ey}, pi);
  side({-ex, -hy}, {ex, -hy}, {0, -1});
  arc({ex, -ey}, 1.5 * pi);
  B.inside = [=](Vec2 p) {
    const double x = std::abs(p.x), y = std::abs(p.y);
    if (x >= hx || y >= hy) return false;
    if (x <= ex || y <= ey) return true;
    return std::hypot(x - ex, y - ey) < rc;
  };
  return B;
}

// Distance, closest point and normal of `shape` against the brute-force nearest boundary point,
// at 1e4 random points in a box 1.5 bounding radii wide. The dense boundary has spacing ds, so
// the brute-force distance is exact to ds^2 / (8 R_curvature) + ds / 2 along a side: the bounds
// below are 2 ds (point), ds (distance) and 1e-3 (normal, away from corners).
void check_against_brute_force(const BodyShape& shape, const Boundary& brute, double ds) {
  std::mt19937_64 rng(7);
  const double r = 1.5 * shape.bounding_radius();
  std::uniform_real_distribution<double> u(-r, r);
  int normals_checked = 0;
  for (int k = 0; k < 10000; ++k) {
    const Vec2 p{u(rng), u(rng)};
    std::size_t nearest = 0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < brute.points.size(); ++j) {
      const double d = norm(p - brute.points[j]);
      if (d < best) {
        best = d;
        nearest = j;
      }
    }
    const SurfacePoint got = shape.closest_point(p);
    INFO("point (" << p.x << ", " << p.y << ")");
    const bool inside = brute.inside(p);
    REQUIRE(std::abs(std::abs(got.signed_distance) - best) <= ds);
    if (best > 2 * ds) REQUIRE((got.signed_distance < 0) == inside);
    REQUIRE(std::abs(shape.signed_distance(p) - got.signed_distance) <= 1e-12 * r);
    REQUIRE(shape.contains(p) == (got.signed_distance < 0));  // the cheap test, the same answer
    REQUIRE(norm(got.point - brute.points[nearest]) <= 2 * ds + 1e-9 * r);
    REQUIRE(std::abs(norm(p - got.point) - std::abs(got.signed_distance)) <= 1e-12 * r);
    // The normal: outside, the gradient of the distance, the direction from the nearest boundary
    // point (exact to ds / distance); inside, the boundary's normal there (away from corners,
    // where the brute-force sample's normal is one side's).
    if (!inside && best > 100 * ds) {
      REQUIRE(dot(got.normal, (1.0 / best) * (p - brute.points[nearest])) > 1 - 1e-3);
      ++normals_checked;
    } else if (inside && dot(got.normal, brute.normals[nearest]) > 0.9) {
      REQUIRE(dot(got.normal, brute.normals[nearest]) > 1 - 1e-3);
      ++normals_checked;
    }
    REQUIRE(std::abs(norm(got.normal) - 1) < 1e-12);
  }
  REQUIRE(normals_checked > 8000);
}

// Samples about `spacing` apart (within 10 %), normals of unit length, sum n dS = 0 and
// sum r x n dS = 0 (a closed surface), lengths adding up to about the perimeter.
void check_surface(const BodyShape& shape, double spacing) {
  const SurfaceSamples s = shape.surface(spacing);
  REQUIRE(s.points.size() >= 3);
  Vec2 n_ds{};
  double torque = 0, length = 0;
  for (std::size_t k = 0; k < s.points.size(); ++k) {
    const double gap = norm(s.points[(k + 1) % s.points.size()] - s.points[k]);
    INFO("sample " << k << " of " << s.points.size() << ", gap " << gap << ", spacing " << spacing);
    CHECK(std::abs(gap - spacing) <= 0.1 * spacing);
    CHECK(std::abs(shape.signed_distance(s.points[k])) <= 1e-12 * shape.bounding_radius());
    CHECK(std::abs(norm(s.normals[k]) - 1) < 1e-12);
    // Just inside and just outside: the cheap inside test agrees with the sign of the distance.
    for (const double off : {-1e-6, -1e-9, 1e-9, 1e-6}) {
      const Vec2 q = s.points[k] + (off * shape.bounding_radius()) * s.normals[k];
      CHECK(shape.contains(q) == (shape.signed_distance(q) < 0));
    }
    n_ds += s.arc_lengths[k] * s.normals[k];
    torque += s.arc_lengths[k] * cross(s.points[k], s.normals[k]);
    length += s.arc_lengths[k];
  }
  CHECK(norm(n_ds) <= 1e-12 * shape.perimeter());
  CHECK(std::abs(torque) <= 1e-12 * shape.perimeter() * shape.bounding_radius());
  CHECK(length == Approx(shape.perimeter()).epsilon(0.05));
}

}  // namespace

TEST_CASE("shapes: area, centroid and polar moment equal the closed forms to 1e-12", "[shapes]") {
  SECTION("circle and ellipse") {
    const Circle c(0.3);
    CHECK(close(c.area(), pi * 0.09, 1e-15));
    CHECK(close(c.polar_moment_of_area(), 0.5 * pi * std::pow(0.3, 4), 1e-15));
    const Ellipse e(2, 1);
    CHECK(close(e.area(), 2 * pi, 1e-15));
    CHECK(close(e.polar_moment_of_area(), 0.25 * pi * 2 * (4 + 1), 1e-15));
    // The perimeter of the 2:1 ellipse, 8 E(3/4) with E the complete elliptic integral of the
    // second kind: 9.688448220547676 (to 16 digits).
    CHECK(close(e.perimeter(), 9.688448220547676, 1e-12));
    CHECK(close(Ellipse(1, 1).perimeter(), 2 * pi, 1e-14));
  }
  SECTION("polygons: a right triangle, a regular hexagon, re-centred on the centroid") {
    const ConvexPolygon t({{0, 0}, {3, 0}, {0, 2}});
    CHECK(close(t.area(), 3, 1e-15));
    CHECK(close(t.offset().x, 1, 1e-15));
    CHECK(close(t.offset().y, 2.0 / 3, 1e-15));
    CHECK(close(t.polar_moment_of_area(), 3 * 2 * (9 + 4) / 36.0, 1e-14));  // pq (p^2 + q^2) / 36
    std::vector<Vec2> hexagon;
    const double side = 0.7;
    for (int k = 0; k < 6; ++k) hexagon.push_back({5 + side * std::cos(pi * k / 3), -2 + side * std::sin(pi * k / 3)});
    const ConvexPolygon h(hexagon);
    CHECK(close(h.area(), 1.5 * std::sqrt(3.0) * side * side, 1e-14));
    CHECK(close(h.polar_moment_of_area(), 5 * std::sqrt(3.0) / 8 * std::pow(side, 4), 1e-13));
    CHECK(close(h.offset().x, 5, 1e-14));
    CHECK(close(h.offset().y, -2, 1e-14));
    // Either orientation.
    const ConvexPolygon clockwise({{0, 0}, {0, 2}, {3, 0}});
    CHECK(close(clockwise.area(), 3, 1e-15));
  }
  SECTION("rectangles, sharp and rounded, against a decomposition of their own") {
    const double hx = 0.5, hy = 0.2;
    for (const double rc : {0.0, 0.05, 0.2}) {
      const Rectangle r(hx, hy, rc);
      const double ex = hx - rc, ey = hy - rc;
      // A central band, two side bands and four quarter disks (a different cut from the code's).
      const double area = 4 * ex * hy + 4 * rc * ey + pi * rc * rc;
      const double band = (2 * ex) * (2 * hy) * (ex * ex + hy * hy) / 3;
      const double sides = 2 * (2 * ey * (hx * hx * hx - ex * ex * ex) / 3 + (hx - ex) * 2 * ey * ey * ey / 3);
      const double quarters =
          4 * (pi * std::pow(rc, 4) / 8 + 2 * (ex + ey) * std::pow(rc, 3) / 3 + (ex * ex + ey * ey) * pi * rc * rc / 4);
      INFO("corner radius " << rc);
      CHECK(close(r.area(), area, 1e-14));
      CHECK(close(r.polar_moment_of_area(), band + sides + quarters, 1e-13));
    }
    CHECK(close(Rectangle(0.3, 0.3, 0.3).area(), pi * 0.09, 1e-14));  // the fully rounded square is a circle
    CHECK(close(Rectangle(0.3, 0.3, 0.3).polar_moment_of_area(), 0.5 * pi * std::pow(0.3, 4), 1e-13));
  }
  SECTION("bad shapes are refused") {
    REQUIRE_THROWS_WITH(Circle(-1.0), Catch::Contains("-1"));
    REQUIRE_THROWS_WITH(Ellipse(1, 0), Catch::Contains("semi-axis"));
    REQUIRE_THROWS_WITH(ConvexPolygon({{0, 0}, {1, 0}}), Catch::Contains("at least 3 vertices"));
    REQUIRE_THROWS_WITH(ConvexPolygon({{0, 0}, {1, 0}, {2, 0}, {1, 1}}), Catch::Contains("not strictly convex"));
    REQUIRE_THROWS_WITH(ConvexPolygon({{0, 0}, {2, 0}, {1, 0.2}, {2, 2}, {0, 2}}), Catch::Contains("not strictly convex"));
    REQUIRE_THROWS_WITH(Rectangle(1, 0.5, 0.6), Catch::Contains("corner radius"));
  }
}

TEST_CASE("shapes: distance, closest point and normal equal a brute-force evaluation at 1e4 points", "[shapes]") {
  SECTION("circle") {
    check_against_brute_force(Circle(0.4), ellipse_boundary(0.4, 0.4, 20000), 2 * pi * 0.4 / 20000);
  }
  SECTION("ellipse, aspect 2 and 5") {
    check_against_brute_force(Ellipse(0.5, 0.25), ellipse_boundary(0.5, 0.25, 40000), 0.5 * 2 * pi / 40000);
    check_against_brute_force(Ellipse(0.1, 0.5), ellipse_boundary(0.1, 0.5, 60000), 0.5 * 2 * pi / 60000);
  }
  SECTION("convex polygon") {
    const std::vector<Vec2> v{{-0.3, -0.2}, {0.4, -0.25}, {0.5, 0.1}, {0.1, 0.45}, {-0.35, 0.2}};
    const ConvexPolygon p(v);
    std::vector<Vec2> centred;
    for (const auto& q : v) centred.push_back(q - p.offset());
    check_against_brute_force(p, polyline_boundary(centred, 4000), 0.7 / 4000);
  }
  SECTION("rectangles, sharp and rounded") {
    check_against_brute_force(Rectangle(0.5, 0.2), polyline_boundary({{0.5, -0.2}, {0.5, 0.2}, {-0.5, 0.2}, {-0.5, -0.2}}, 8000),
                              1.0 / 8000);
    check_against_brute_force(Rectangle(0.5, 0.2, 0.08), rounded_rectangle_boundary(0.5, 0.2, 0.08, 8000, 2000),
                              1.0 / 8000);
  }
}

TEST_CASE("shapes: surfaces are sampled about dx0 apart, and sum n dS = 0", "[shapes]") {
  const double dx = 0.02;
  check_surface(Circle(0.25), dx);
  check_surface(Ellipse(0.25, 0.125), dx);
  check_surface(Ellipse(0.1, 0.5), dx);
  check_surface(Rectangle(0.3, 0.1), dx);
  check_surface(Rectangle(0.3, 0.1, 0.04), dx);
  check_surface(ConvexPolygon({{-0.3, -0.2}, {0.4, -0.25}, {0.5, 0.1}, {0.1, 0.45}, {-0.35, 0.2}}), dx);
  // A sharp corner's sample: the mean of the two sides' normals weighted by the half intervals.
  const SurfaceSamples square = Rectangle(0.1, 0.1).surface(0.02);
  REQUIRE(square.points[0].x == Approx(-0.1));
  REQUIRE(square.points[0].y == Approx(0.1));
  CHECK(square.normals[0].x == Approx(-std::sqrt(0.5)));
  CHECK(square.normals[0].y == Approx(std::sqrt(0.5)));
  CHECK(square.arc_lengths[0] == Approx(0.02 * std::sqrt(0.5)));
}
