#include "engine/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "engine/parameter_table.hpp"

namespace ibsph {

namespace {

constexpr double pi = std::numbers::pi;

void require_length(const char* what, double v) {
  if (!(v > 0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string(what) + " must be positive and finite, got " + format_number(v) + " m");
  }
}

Vec2 unit(Vec2 v) {
  const double n = norm(v);
  return n > 0 ? (1.0 / n) * v : Vec2{0, 1};
}

// The nearest point of the segment [a, b] to p.
Vec2 nearest_on_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double t = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
  return a + t * ab;
}

// Samples of a closed polyline: each side in round(L / spacing) intervals, the vertices
// included, a vertex carrying the half intervals on both sides (body_shape.hpp). `vertices`
// counterclockwise; the first sample is vertex `first`.
SurfaceSamples polygon_surface(const std::vector<Vec2>& vertices, double spacing, std::size_t first) {
  const std::size_t n = vertices.size();
  std::vector<int64_t> intervals(n);
  std::vector<Vec2> normal(n);
  std::vector<double> step(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = vertices[k], b = vertices[(k + 1) % n];
    const double length = norm(b - a);
    intervals[k] = std::max<int64_t>(1, std::llround(length / spacing));
    step[k] = length / double(intervals[k]);
    normal[k] = unit({b.y - a.y, a.x - b.x});  // outward for a counterclockwise polygon
  }
  SurfaceSamples s;
  for (std::size_t m = 0; m < n; ++m) {
    const std::size_t k = (first + m) % n, previous = (k + n - 1) % n;
    const Vec2 a = vertices[k], b = vertices[(k + 1) % n];
    // The vertex: half an interval of each side.
    const Vec2 weighted = 0.5 * step[previous] * normal[previous] + 0.5 * step[k] * normal[k];
    s.points.push_back(a);
    s.normals.push_back(unit(weighted));
    s.arc_lengths.push_back(norm(weighted));
    for (int64_t j = 1; j < intervals[k]; ++j) {
      s.points.push_back(a + (double(j) / double(intervals[k])) * (b - a));
      s.normals.push_back(normal[k]);
      s.arc_lengths.push_back(step[k]);
    }
  }
  return s;
}

// Normals and lengths of samples along a smooth closed curve (counterclockwise): n_k dS_k is the
// outward normal of the chord between the two neighbours, |p_{k+1} - p_{k-1}| / 2 long. The sums
// sum n dS and sum r x n dS then telescope to zero exactly, as they vanish for the surface itself
// (a body at rest under a uniform pressure feels no force or torque), and the normals differ from
// the exact ones by O(dS^2) of the curvature's change.
void close_surface(SurfaceSamples& s) {
  const std::size_t n = s.points.size();
  s.normals.assign(n, {});
  s.arc_lengths.assign(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 chord = 0.5 * (s.points[(k + 1) % n] - s.points[(k + n - 1) % n]);
    const Vec2 n_ds{chord.y, -chord.x};
    s.arc_lengths[k] = norm(n_ds);
    s.normals[k] = unit(n_ds);
  }
}

// Eberly, "Distance from a point to an ellipse, an ellipsoid, or a hyperellipsoid" (2013): the
// closest point (x0, x1) of the ellipse with semi-axes e0 >= e1 > 0 to (y0, y1), y0, y1 >= 0,
// by bisection on the root of the secular equation (robust to every configuration).
double ellipse_root(double r0, double z0, double z1, double g) {
  const double n0 = r0 * z0;
  double s0 = z1 - 1, s1 = g < 0 ? 0 : std::hypot(n0, z1) - 1, s = 0;
  for (int i = 0; i < 1100; ++i) {
    s = 0.5 * (s0 + s1);
    if (s == s0 || s == s1) break;
    const double ratio0 = n0 / (s + r0), ratio1 = z1 / (s + 1);
    const double value = ratio0 * ratio0 + ratio1 * ratio1 - 1;
    if (value > 0) {
      s0 = s;
    } else if (value < 0) {
      s1 = s;
    } else {
      break;
    }
  }
  return s;
}

Vec2 ellipse_closest_first_quadrant(double e0, double e1, double y0, double y1) {
  if (y1 > 0) {
    if (y0 > 0) {
      const double z0 = y0 / e0, z1 = y1 / e1, g = z0 * z0 + z1 * z1 - 1;
      if (g == 0) return {y0, y1};
      const double r0 = (e0 / e1) * (e0 / e1);
      const double s = ellipse_root(r0, z0, z1, g);
      return {r0 * y0 / (s + r0), y1 / (s + 1)};
    }
    return {0, e1};
  }
  const double numer0 = e0 * y0, denom0 = e0 * e0 - e1 * e1;
  if (numer0 < denom0) {
    const double xde0 = numer0 / denom0;
    return {e0 * xde0, e1 * std::sqrt(1 - xde0 * xde0)};
  }
  return {e0, 0};
}

}  // namespace

// ---- circle -------------------------------------------------------------------------------------

Circle::Circle(double radius) : radius_(radius) { require_length("circle radius", radius); }

double Circle::area() const { return pi * radius_ * radius_; }
double Circle::polar_moment_of_area() const { return 0.5 * pi * radius_ * radius_ * radius_ * radius_; }
double Circle::perimeter() const { return 2 * pi * radius_; }
double Circle::signed_distance(Vec2 local) const { return norm(local) - radius_; }

SurfacePoint Circle::closest_point(Vec2 local) const {
  const Vec2 n = unit(local);
  return {radius_ * n, n, norm(local) - radius_};
}

Vec2 Circle::support(Vec2 direction) const { return radius_ * unit(direction); }

SurfaceSamples Circle::surface(double spacing) const {
  const double circumference = 2 * pi * radius_;
  const auto n = std::max<long>(3, std::lround(circumference / spacing));
  SurfaceSamples s;
  s.points.reserve(std::size_t(n));
  for (long k = 0; k < n; ++k) {
    // Starting at the top makes the set mirror-symmetric about the vertical axis for any n, so a
    // body falling in a symmetric box has no sideways bias from its own discretisation.
    const double phi = 0.5 * pi + 2 * pi * double(k) / double(n);
    const Vec2 normal{std::cos(phi), std::sin(phi)};
    s.points.push_back(radius_ * normal);
    s.normals.push_back(normal);
    s.arc_lengths.push_back(circumference / double(n));
  }
  return s;
}

// ---- ellipse ------------------------------------------------------------------------------------

Ellipse::Ellipse(double semi_axis_x, double semi_axis_y) : a_(semi_axis_x), b_(semi_axis_y), perimeter_(0) {
  require_length("ellipse semi-axis", semi_axis_x);
  require_length("ellipse semi-axis", semi_axis_y);
  // The trapezoid rule on the periodic integrand |x'(t)| converges exponentially: 4096 points
  // give the perimeter to round-off for aspect ratios up to about 100.
  constexpr int points = 4096;
  double sum = 0;
  for (int k = 0; k < points; ++k) {
    const double t = 2 * pi * k / points;
    sum += std::hypot(a_ * std::sin(t), b_ * std::cos(t));
  }
  perimeter_ = sum * 2 * pi / points;
}

double Ellipse::area() const { return pi * a_ * b_; }
double Ellipse::polar_moment_of_area() const { return 0.25 * pi * a_ * b_ * (a_ * a_ + b_ * b_); }
double Ellipse::bounding_radius() const { return std::max(a_, b_); }
double Ellipse::feature_size() const { return std::min(a_, b_); }

SurfacePoint Ellipse::closest_point(Vec2 local) const {
  // Fold into the first quadrant and order the axes (e0 >= e1), solve, unfold.
  const bool swap = b_ > a_;
  const double e0 = swap ? b_ : a_, e1 = swap ? a_ : b_;
  const double y0 = std::abs(swap ? local.y : local.x), y1 = std::abs(swap ? local.x : local.y);
  const Vec2 q = ellipse_closest_first_quadrant(e0, e1, y0, y1);
  Vec2 point = swap ? Vec2{q.y, q.x} : q;
  point.x = std::copysign(point.x, local.x);
  point.y = std::copysign(point.y, local.y);
  const Vec2 normal = unit({point.x / (a_ * a_), point.y / (b_ * b_)});
  const double inside = (local.x / a_) * (local.x / a_) + (local.y / b_) * (local.y / b_) - 1;
  const double distance = norm(local - point);
  return {point, normal, inside < 0 ? -distance : distance};
}

double Ellipse::signed_distance(Vec2 local) const { return closest_point(local).signed_distance; }

// The sign closest_point gives, without the nearest point.
bool Ellipse::contains(Vec2 local) const {
  return (local.x / a_) * (local.x / a_) + (local.y / b_) * (local.y / b_) - 1 < 0;
}

Vec2 Ellipse::support(Vec2 d) const {
  const double scale = std::hypot(a_ * d.x, b_ * d.y);
  return scale > 0 ? Vec2{a_ * a_ * d.x / scale, b_ * b_ * d.y / scale} : Vec2{0, b_};
}

SurfaceSamples Ellipse::surface(double spacing) const {
  const auto n = std::max<long>(8, std::lround(perimeter_ / spacing));
  // Arc length from the top, t = pi/2 + tau, tau in [0, 2 pi) counterclockwise: a fine table of
  // s(tau) by the trapezoid rule, inverted by interpolation and refined by Newton's method.
  constexpr int fine = 16384;
  std::vector<double> s_of(std::size_t(fine) + 1, 0.0);
  const auto speed = [&](double tau) {
    const double t = 0.5 * pi + tau;
    return std::hypot(a_ * std::sin(t), b_ * std::cos(t));
  };
  const double h = 2 * pi / fine;
  for (int k = 0; k < fine; ++k) s_of[std::size_t(k) + 1] = s_of[std::size_t(k)] + 0.5 * h * (speed(k * h) + speed((k + 1) * h));
  const double total = s_of.back();
  SurfaceSamples s;
  for (long k = 0; k < n; ++k) {
    const double target = total * double(k) / double(n);
    const auto it = std::upper_bound(s_of.begin(), s_of.end(), target);
    const std::size_t j = std::min<std::size_t>(std::size_t(std::max<std::ptrdiff_t>(1, it - s_of.begin())), fine) - 1;
    double tau = (double(j) + (target - s_of[j]) / (s_of[j + 1] - s_of[j])) * h;
    for (int newton = 0; newton < 3; ++newton) {  // s(tau) - target, s measured from the table
      const double base = j * h;
      const double within = 0.5 * (tau - base) * (speed(base) + speed(tau));
      tau -= (s_of[j] + within - target) / speed(tau);
    }
    const double t = 0.5 * pi + tau;
    s.points.push_back({a_ * std::cos(t), b_ * std::sin(t)});
  }
  close_surface(s);
  return s;
}

// ---- convex polygon -----------------------------------------------------------------------------

ConvexPolygon::ConvexPolygon(std::vector<Vec2> vertices) : vertices_(std::move(vertices)) {
  const std::size_t n = vertices_.size();
  if (n < 3) throw std::invalid_argument("a polygon needs at least 3 vertices, got " + std::to_string(n));
  double twice_area = 0;
  for (std::size_t k = 0; k < n; ++k) twice_area += cross(vertices_[k], vertices_[(k + 1) % n]);
  const bool reversed = twice_area < 0;
  if (reversed) std::reverse(vertices_.begin(), vertices_.end());  // counterclockwise
  // A vertex's number as the caller gave it.
  const auto given = [&](std::size_t k) { return std::to_string(reversed ? n - 1 - k : k); };
  for (std::size_t k = 0; k < n; ++k) {
    if (!(norm(vertices_[(k + 1) % n] - vertices_[k]) > 0)) {
      throw std::invalid_argument("polygon vertices " + given(k) + " and " + given((k + 1) % n) + " coincide");
    }
  }
  // Strictly convex and simple: every turn to the left, and the turns adding up to one revolution.
  double turning = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = vertices_[k], b = vertices_[(k + 1) % n], c = vertices_[(k + 2) % n];
    const Vec2 u = b - a, v = c - b;
    const double turn = cross(u, v);
    if (!(turn > 1e-12 * norm(u) * norm(v))) {
      throw std::invalid_argument("polygon is not strictly convex at vertex " + given((k + 1) % n) +
                                  " (a straight or reflex angle)");
    }
    turning += std::atan2(turn, dot(u, v));
  }
  if (std::abs(turning - 2 * pi) > 1e-9) throw std::invalid_argument("polygon crosses itself");
  // Area, centroid and polar moment (shoelace sums), then the vertices relative to the centroid.
  double a2 = 0;
  Vec2 c{};
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 p = vertices_[k], q = vertices_[(k + 1) % n];
    const double w = cross(p, q);
    a2 += w;
    c += (w / 3) * (p + q);
  }
  area_ = 0.5 * a2;
  offset_ = (1.0 / a2) * c;
  for (auto& v : vertices_) v = v - offset_;
  double j = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 p = vertices_[k], q = vertices_[(k + 1) % n];
    j += cross(p, q) * (dot(p, p) + dot(p, q) + dot(q, q));
  }
  polar_moment_ = j / 12;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = vertices_[k], b = vertices_[(k + 1) % n];
    side_normals_.push_back(unit({b.y - a.y, a.x - b.x}));
    bounding_radius_ = std::max(bounding_radius_, norm(a));
  }
}

double ConvexPolygon::perimeter() const {
  double sum = 0;
  for (std::size_t k = 0; k < vertices_.size(); ++k) sum += norm(vertices_[(k + 1) % vertices_.size()] - vertices_[k]);
  return sum;
}

SurfacePoint ConvexPolygon::closest_point(Vec2 p) const {
  const std::size_t n = vertices_.size();
  double best = std::numeric_limits<double>::infinity();
  bool inside = true;
  SurfacePoint out;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = vertices_[k], b = vertices_[(k + 1) % n];
    const Vec2 edge_normal = side_normals_[k];
    if (dot(p - a, edge_normal) > 0) inside = false;
    const Vec2 q = nearest_on_segment(p, a, b);
    const double d = norm(p - q);
    if (d < best) {
      best = d;
      out.point = q;
      out.normal = edge_normal;
    }
  }
  // Outside, next to a vertex: the normal points from the vertex to the point.
  if (!inside && best > 0) {
    const Vec2 direction = unit(p - out.point);
    if (dot(direction, out.normal) < 1 - 1e-12) out.normal = direction;
  }
  out.signed_distance = inside ? -best : best;
  return out;
}

double ConvexPolygon::signed_distance(Vec2 local) const { return closest_point(local).signed_distance; }

// Strictly inside every edge's line (on a line, closest_point's distance is zero, not negative).
bool ConvexPolygon::contains(Vec2 p) const {
  const std::size_t n = vertices_.size();
  for (std::size_t k = 0; k < n; ++k) {
    if (!(dot(p - vertices_[k], side_normals_[k]) < 0)) return false;
  }
  return true;
}

Vec2 ConvexPolygon::support(Vec2 d) const {
  return *std::max_element(vertices_.begin(), vertices_.end(),
                           [&](Vec2 a, Vec2 b) { return dot(a, d) < dot(b, d); });
}

double ConvexPolygon::corners(std::vector<Vec2>& centres) const {
  centres.insert(centres.end(), vertices_.begin(), vertices_.end());
  return 0;
}

SurfaceSamples ConvexPolygon::surface(double spacing) const {
  // Start at the highest vertex (the leftmost of equals), as the circle starts at its top.
  std::size_t first = 0;
  for (std::size_t k = 1; k < vertices_.size(); ++k) {
    const Vec2 v = vertices_[k], w = vertices_[first];
    if (v.y > w.y + 1e-12 * bounding_radius() || (std::abs(v.y - w.y) <= 1e-12 * bounding_radius() && v.x < w.x)) first = k;
  }
  return polygon_surface(vertices_, spacing, first);
}

double ConvexPolygon::feature_size() const { return -signed_distance({0, 0}); }

// ---- rectangle ----------------------------------------------------------------------------------

Rectangle::Rectangle(double half_width, double half_height, double corner_radius)
    : hx_(half_width), hy_(half_height), rc_(corner_radius),
      bounding_radius_(std::hypot(half_width - corner_radius, half_height - corner_radius) + corner_radius) {
  require_length("rectangle half-width", half_width);
  require_length("rectangle half-height", half_height);
  if (!(corner_radius >= 0) || !(corner_radius <= std::min(half_width, half_height))) {
    throw std::invalid_argument("rectangle corner radius must lie in [0, the smaller half-width " +
                                format_number(std::min(half_width, half_height)) + " m], got " +
                                format_number(corner_radius) + " m");
  }
}

double Rectangle::area() const { return 4 * hx_ * hy_ - (4 - pi) * rc_ * rc_; }

double Rectangle::polar_moment_of_area() const {
  // The full rectangle less four corner pieces (a square rc x rc less a quarter disk), each about
  // the quarter disk's centre (cx, cy) = (hx - rc, hy - rc), shifted to the centroid:
  //   J_piece = rc^4 (2/3 - pi/8) + 2 (cx + cy) rc^3 / 6 + (cx^2 + cy^2) rc^2 (1 - pi/4).
  const double cx = hx_ - rc_, cy = hy_ - rc_, r2 = rc_ * rc_;
  const double piece = r2 * r2 * (2.0 / 3 - pi / 8) + (cx + cy) * r2 * rc_ / 3 + (cx * cx + cy * cy) * r2 * (1 - pi / 4);
  return 4 * hx_ * hy_ * (hx_ * hx_ + hy_ * hy_) / 3 - 4 * piece;
}

double Rectangle::perimeter() const { return 4 * (hx_ - rc_) + 4 * (hy_ - rc_) + 2 * pi * rc_; }

SurfacePoint Rectangle::closest_point(Vec2 p) const {
  // Fold into the first quadrant: the right side (x = hx, |y| <= ey), the top side (y = hy,
  // |x| <= ex) and the corner arc about (ex, ey) are the candidates.
  const double ex = hx_ - rc_, ey = hy_ - rc_;
  const Vec2 q{std::abs(p.x), std::abs(p.y)};
  struct Candidate {
    Vec2 point, normal;
  };
  Candidate best{};
  double best_distance = std::numeric_limits<double>::infinity();
  const auto consider = [&](Vec2 point, Vec2 normal) {
    const double d = norm(q - point);
    if (d < best_distance) {
      best_distance = d;
      best = {point, normal};
    }
  };
  consider({hx_, std::min(q.y, ey)}, {1, 0});
  consider({std::min(q.x, ex), hy_}, {0, 1});
  const Vec2 centre{ex, ey}, out = q - centre;
  if (out.x >= 0 && out.y >= 0 && norm(out) > 0) {
    const Vec2 n = unit(out);
    consider(centre + rc_ * n, n);
  }
  const bool inside = q.x < hx_ && q.y < hy_ && (q.x <= ex || q.y <= ey || norm(out) < rc_);
  // Outside a sharp corner the normal points from the corner to the point (also on the lines of
  // the two sides beyond it, where both sides' ends are equally near).
  if (!inside && rc_ == 0 && q.x >= hx_ && q.y >= hy_ && (q.x > hx_ || q.y > hy_)) best.normal = unit(q - Vec2{hx_, hy_});
  const double sx = p.x < 0 ? -1 : 1, sy = p.y < 0 ? -1 : 1;
  return {{sx * best.point.x, sy * best.point.y}, {sx * best.normal.x, sy * best.normal.y},
          inside ? -best_distance : best_distance};
}

double Rectangle::signed_distance(Vec2 local) const {
  const double qx = std::abs(local.x) - (hx_ - rc_), qy = std::abs(local.y) - (hy_ - rc_);
  return std::hypot(std::max(qx, 0.0), std::max(qy, 0.0)) + std::min(std::max(qx, qy), 0.0) - rc_;
}

Vec2 Rectangle::support(Vec2 d) const {
  const Vec2 core{(d.x < 0 ? -1 : 1) * (hx_ - rc_), (d.y < 0 ? -1 : 1) * (hy_ - rc_)};
  return core + rc_ * unit(d);
}

double Rectangle::corners(std::vector<Vec2>& centres) const {
  for (const Vec2 corner : {Vec2{-1, -1}, Vec2{1, -1}, Vec2{1, 1}, Vec2{-1, 1}})
    centres.push_back(Vec2{corner.x * (hx_ - rc_), corner.y * (hy_ - rc_)});
  return rc_;
}

SurfaceSamples Rectangle::surface(double spacing) const {
  if (rc_ == 0) {
    // As a polygon, counterclockwise from the top-left corner (the highest, leftmost vertex).
    return polygon_surface({{-hx_, hy_}, {-hx_, -hy_}, {hx_, -hy_}, {hx_, hy_}}, spacing, 0);
  }
  // Rounded: the boundary from the top centre, counterclockwise, as straight pieces and quarter
  // arcs; N points equally spaced along it.
  const double ex = hx_ - rc_, ey = hy_ - rc_, total = perimeter();
  const auto n = std::max<long>(8, std::lround(total / spacing));
  struct Piece {
    double length;
    bool arc;
    Vec2 a, b;  // a straight piece from a to b
    Vec2 centre;
    double angle0;  // an arc from angle0, counterclockwise by pi/2
  };
  const std::vector<Piece> pieces{
      {ex, false, {0, hy_}, {-ex, hy_}, {}, 0},
      {0.5 * pi * rc_, true, {}, {}, {-ex, ey}, 0.5 * pi},
      {2 * ey, false, {-hx_, ey}, {-hx_, -ey}, {}, 0},
      {0.5 * pi * rc_, true, {}, {}, {-ex, -ey}, pi},
      {2 * ex, false, {-ex, -hy_}, {ex, -hy_}, {}, 0},
      {0.5 * pi * rc_, true, {}, {}, {ex, -ey}, 1.5 * pi},
      {2 * ey, false, {hx_, -ey}, {hx_, ey}, {}, 0},
      {0.5 * pi * rc_, true, {}, {}, {ex, ey}, 0},
      {ex, false, {ex, hy_}, {0, hy_}, {}, 0},
  };
  SurfaceSamples s;
  for (long k = 0; k < n; ++k) {
    double along = total * double(k) / double(n);
    for (const auto& piece : pieces) {
      if (along > piece.length && &piece != &pieces.back()) {
        along -= piece.length;
        continue;
      }
      if (piece.arc) {
        const double angle = piece.angle0 + along / rc_;
        const Vec2 n_out{std::cos(angle), std::sin(angle)};
        s.points.push_back(piece.centre + rc_ * n_out);
      } else {
        const double t = piece.length > 0 ? along / piece.length : 0;
        s.points.push_back(piece.a + t * (piece.b - piece.a));
      }
      break;
    }
  }
  close_surface(s);
  return s;
}

}  // namespace ibsph
