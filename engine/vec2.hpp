#pragma once
// A 2D vector for the engine's small geometric bookkeeping (bodies, walls, normals). The
// particle fields themselves are structure-of-arrays spans, not Vec2s.
#include <cmath>

namespace ibsph {

struct Vec2 {
  double x = 0, y = 0;
  friend Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
  friend Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
  friend Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
  Vec2& operator+=(Vec2 b) {
    x += b.x;
    y += b.y;
    return *this;
  }
};

inline double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }  // z component of a x b
inline double norm(Vec2 a) { return std::hypot(a.x, a.y); }
// A rotation by a fixed angle, its cosine and sine taken once: loops over a body's particles or
// markers rotate each by the body's angle, and a sin/cos pair per point was measurable there.
struct Rotation {
  double c = 1, s = 0;
  explicit Rotation(double angle) : c(std::cos(angle)), s(std::sin(angle)) {}
  Vec2 operator()(Vec2 a) const { return {c * a.x - s * a.y, s * a.x + c * a.y}; }
};
inline Vec2 rotate(Vec2 a, double angle) { return Rotation(angle)(a); }
// omega e_z x r
inline Vec2 cross_z(double omega, Vec2 r) { return {-omega * r.y, omega * r.x}; }

}  // namespace ibsph
