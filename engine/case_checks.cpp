#include "engine/case_checks.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "engine/case_builder.hpp"
#include "engine/contact.hpp"
#include "engine/geometry.hpp"
#include "kernels/wendland.hpp"

namespace ibsph {

namespace {

// At least this many spacings per body radius, for the surface layer and the fluid around it to
// resolve the body.
constexpr double min_spacings_per_radius = 4;
// Output counts above these would fill the disk or the memory long before the run ends; they
// also keep every interval far above the round-off of the time (the schedules add intervals).
constexpr double max_body_records = 1e7;
constexpr double max_snapshots = 1e5;

std::string num(double v) { return format_number(v); }
std::string approx(double v) {  // 3 significant digits, for estimates
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}
std::string range_text(const Interval& r) { return std::string(1, '[') + num(r.min) + ", " + num(r.max) + "]"; }
std::string body_path(std::size_t k) { return "bodies[" + std::to_string(k) + "]"; }

// The bodies' shapes, built once for the checks; a shape that cannot be built (a polygon that is
// not convex, a corner radius larger than the rectangle) is refused naming its key.
std::vector<RigidBody> shaped_bodies(const CaseDescription& c) {
  std::vector<RigidBody> out;
  for (std::size_t k = 0; k < c.bodies.size(); ++k) {
    const auto& b = c.bodies[k];
    RigidBody r;
    try {
      r.shape = make_shape(b.shape);
    } catch (const std::invalid_argument& e) {
      std::string key = ".shape", value = "(the shape)";
      if (b.shape.type == ShapeType::polygon) {
        key = ".shape.vertices_m";
        value = "[";
        for (std::size_t v = 0; v < b.shape.vertices.size(); ++v) {
          value += (v ? ", [" : "[") + num(b.shape.vertices[v].x) + ", " + num(b.shape.vertices[v].y) + "]";
        }
        value += "]";
      } else if (b.shape.type == ShapeType::rectangle) {
        key = ".shape.corner_radius_m";
        value = num(b.shape.corner_radius);
      }
      throw ParameterError(body_path(k) + key, value, e.what());
    }
    r.density = b.density;
    r.state.position = b.position;
    r.state.angle = b.angle;
    out.push_back(r);
  }
  return out;
}

// "the body (radius R m)" for a circle, "the body (extent E m toward it)" for the others.
std::string body_words(const RigidBody& b, double extent) {
  if (const auto* circle = dynamic_cast<const Circle*>(b.shape.get())) return "the body (radius " + num(circle->radius()) + " m)";
  return "the body (reaching " + num(extent) + " m from its centroid toward it)";
}

// Segment walls' particle count: both ends included, dx0 apart (a full periodic span: n).
int64_t segment_particles(double length, double dx0) { return std::llround(length / dx0) + 1; }

void check_body_placement(const CaseDescription& c, const DomainSpec& d, const std::vector<RigidBody>& shaped) {
  const double dx0 = c.fluid.dx0;
  const std::string domain = range_text(d.x) + " x " + range_text(d.y) + " m";
  const auto box = search_domain_for(c.domain, dx0);
  const kernels::PeriodicBox periodic = kernels::PeriodicBox::make(
      box.periodic_x ? box.x_max - box.x_min : 0.0, box.periodic_y ? box.y_max - box.y_min : 0.0);
  bool has_box = false;
  for (const auto& w : c.walls) has_box = has_box || w.type == WallType::box;
  for (std::size_t k = 0; k < c.bodies.size(); ++k) {
    const auto& b = c.bodies[k];
    const RigidBody& body = shaped[k];
    const std::string px = body_path(k) + ".position_m[0]", py = body_path(k) + ".position_m[1]";
    const auto inside = [](double v, const Interval& range, bool periodic) {
      return periodic ? (v >= range.min && v < range.max) : (v > range.min && v < range.max);
    };
    if (!inside(b.position.x, d.x, d.periodic_x)) {
      throw ParameterError(px, num(b.position.x), "the body's centre lies outside the domain " + domain);
    }
    if (!inside(b.position.y, d.y, d.periodic_y)) {
      throw ParameterError(py, num(b.position.y), "the body's centre lies outside the domain " + domain);
    }
    const std::string rule = "; its surface must be at least dx0 = " + num(dx0) + " m from every wall";
    // A box side: the body's extent toward it (for a circle its radius).
    const auto clear_of = [&](const std::string& path, double centre, double wall, const char* axis, Vec2 toward) {
      const double extent = body.shape->support_extent(rotate(toward, -b.angle));
      const double gap = std::abs(centre - wall) - extent;
      if (gap < dx0) {
        throw ParameterError(path, num(centre),
                             body_words(body, extent) + " " + (gap < 0 ? "overlaps" : "is closer than dx0 to") +
                                 " the wall at " + axis + " = " + num(wall) + " m" + rule);
      }
    };
    if (has_box && !d.periodic_x) {
      clear_of(px, b.position.x, d.x.min, "x", {-1, 0});
      clear_of(px, b.position.x, d.x.max, "x", {1, 0});
    }
    if (has_box && !d.periodic_y) {
      clear_of(py, b.position.y, d.y.min, "y", {0, -1});
      clear_of(py, b.position.y, d.y.max, "y", {0, 1});
    }
    for (std::size_t j = 0; j < c.walls.size(); ++j) {
      const auto& w = c.walls[j];
      if (w.type != WallType::segment) continue;
      // The segment as a convex set against the body (GJK), under the minimum image.
      double dx = b.position.x - w.from.x, dy = b.position.y - w.from.y;
      const double cx = dx, cy = dy;
      periodic.minimum_image(dx, dy);
      const Vec2 shift{dx - cx, dy - cy};
      const Vec2 a = w.from - shift, e = w.to - shift;
      const auto segment = [&](Vec2 dir) { return dot(a, dir) >= dot(e, dir) ? a : e; };
      const auto shape = [&](Vec2 dir) { return body.to_world(body.shape->support(rotate(dir, -b.angle))); };
      const double distance = gjk_closest_points(shape, segment, b.position, 0.5 * (a + e)).distance;
      const double gap = distance > 0 ? distance : -1.0;  // 0: touching or crossing
      if (gap < dx0) {
        throw ParameterError(body_path(k) + ".position_m", "[" + num(b.position.x) + ", " + num(b.position.y) + "]",
                             body_words(body, body.shape->bounding_radius()) + " " +
                                 (gap < 0 ? "overlaps" : "is closer than dx0 to") + " the wall walls[" +
                                 std::to_string(j) + "]" + rule);
      }
    }
    // Bodies against bodies: every pair once (set-up only).
    for (std::size_t j = 0; j < k; ++j) {
      double dx = b.position.x - c.bodies[j].position.x, dy = b.position.y - c.bodies[j].position.y;
      const double cx = dx, cy = dy;
      periodic.minimum_image(dx, dy);
      if (std::hypot(dx, dy) > body.shape->bounding_radius() + shaped[j].shape->bounding_radius() + dx0) continue;
      const double gap = body_body_contact(shaped[j], body, {dx - cx, dy - cy}).gap;
      if (gap < dx0) {
        throw ParameterError(body_path(k) + ".position_m", "[" + num(b.position.x) + ", " + num(b.position.y) + "]",
                             std::string(gap <= 0 ? "overlaps" : "is closer than dx0 = " + num(dx0) + " m to") +
                                 " bodies[" + std::to_string(j) + "]: the surfaces must be at least dx0 apart");
      }
    }
  }
}

// A prescribed motion that can be evaluated: a table with rows of the same length, times increasing.
void check_motion(const MotionSpec& m, const std::string& path) {
  if (m.type != BodyMotion::table) return;
  if (m.velocity.size() != m.t.size()) {
    throw ParameterError(path + ".velocity_m_s", std::to_string(m.velocity.size()) + " rows",
                         "must have as many rows as t_s (" + std::to_string(m.t.size()) + ")");
  }
  if (m.angular_velocity.size() != m.t.size()) {
    throw ParameterError(path + ".angular_velocity_rad_s", std::to_string(m.angular_velocity.size()) + " rows",
                         "must have as many rows as t_s (" + std::to_string(m.t.size()) + ")");
  }
  for (std::size_t k = 1; k < m.t.size(); ++k) {
    if (!(m.t[k] > m.t[k - 1])) {
      throw ParameterError(path + ".t_s[" + std::to_string(k) + "]", num(m.t[k]), "the times must increase");
    }
  }
}

}  // namespace

double available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit) {
    if (key == "MemAvailable:") return kb * 1024;
  }
  return 0;
}

CaseSize estimate_size(const CaseDescription& c) {
  const double dx0 = c.fluid.dx0;
  const DomainSpec d = rounded_domain(with_open_sides(c), dx0);
  CaseSize s;
  const auto [lx, ly] = fluid_lattice(d, dx0);
  s.fluid = lx.count * ly.count;  // the buffers included; the walls' run through them is not counted
  for (const auto& w : c.walls) {
    if (w.type == WallType::box) {
      if (!d.periodic_y) s.wall += 2 * (d.periodic_x ? lx.count : std::llround(d.x.length() / dx0) + 1);
      if (!d.periodic_x) s.wall += 2 * (d.periodic_y ? ly.count : std::max<int64_t>(0, std::llround(d.y.length() / dx0) - 1));
    } else {
      s.wall += segment_particles(norm(w.to - w.from), dx0);
    }
  }
  const bool ib = c.fluid.body_method == BodyMethod::immersed_boundary;
  for (const auto& b : shaped_bodies(c)) {
    const auto surface = std::max<int64_t>(3, std::llround(b.shape->perimeter() / dx0));
    if (ib) {
      s.markers += surface;
    } else {
      s.body += surface;
      const double excluded = (b.shape->area() + 0.5 * dx0 * b.shape->perimeter()) / (dx0 * dx0);
      s.fluid -= std::min<int64_t>(s.fluid, std::llround(excluded));
    }
  }
  // Memory per particle: the particle store's fields (counted on an empty simulation of this
  // engine), the neighbour lists (pairs out to the support plus the skin, 8-lane blocks padded to
  // their busiest lane, 4 bytes an entry, listed once and held once), the pair records (32 bytes)
  // and the search's sort and cell scratch (about 40 bytes).
  FluidParameters probe = c.fluid;
  const Simulation empty(probe, SearchDomain{0, 64 * dx0, 0, 64 * dx0, false, false});
  double field_bytes = 0;
  for (const auto& f : empty.store().fields()) field_bytes += f.type == 'f' ? 8 : f.type == 'i' ? 4 : 1;
  const double reach = kernels::support_over_spacing + c.fluid.neighbour_skin_dx0;
  const double entries = 1.3 * std::numbers::pi * reach * reach;
  s.bytes_per_particle = field_bytes + 2 * 4 * entries + 32 + 40;
  return s;
}

void check_case(const CaseDescription& c) {
  const double dx0 = c.fluid.dx0;
  const DomainSpec d = rounded_domain(c.domain, dx0);

  // Shapes and motions that can be built; each body resolved by at least 4 spacings per radius
  // (per half-thickness for the other shapes).
  const std::vector<RigidBody> shaped = shaped_bodies(c);
  for (std::size_t k = 0; k < c.bodies.size(); ++k) check_motion(c.bodies[k].motion, body_path(k) + ".motion");
  for (std::size_t k = 0; k < c.bodies.size(); ++k) {
    const double r = shaped[k].shape->feature_size();
    const bool circle = c.bodies[k].shape.type == ShapeType::circle;
    if (r / dx0 < min_spacings_per_radius) {
      throw ParameterError("numerics.dx0_m", num(dx0),
                           "only " + num(r / dx0) + (circle ? " particles per radius " : " spacings per half-thickness ") +
                               num(r) + " m of " + body_path(k) + "; at least " + num(min_spacings_per_radius) +
                               " are needed");
    }
    const double retraction = c.fluid.ib_marker_retraction_dx0 * dx0;
    if (c.fluid.body_method == BodyMethod::immersed_boundary && retraction >= 0.5 * r) {
      throw ParameterError("solid.ib.marker_retraction_dx0", num(c.fluid.ib_marker_retraction_dx0),
                           "the retraction " + num(retraction) + " m must be less than half the radius of " +
                               body_path(k) + " (" + num(r) + " m)");
    }
  }

  // The domain: room for the lattice; periodic lengths longer than the bodies and than two
  // search radii (the minimum image needs it).
  const double search_radius = (kernels::support_over_spacing + c.fluid.neighbour_skin_dx0) * dx0;
  const struct {
    const char* key;
    const Interval& range;
    bool periodic;
    const char* axis;
  } directions[] = {{"domain.x_m", d.x, d.periodic_x, "x"}, {"domain.y_m", d.y, d.periodic_y, "y"}};
  for (const auto& dir : directions) {
    const Interval& given = std::string(dir.axis) == "x" ? c.domain.x : c.domain.y;
    const double spacings = given.length() / dx0;
    if (spacings < 2) {
      throw ParameterError(dir.key, "[" + num(given.min) + ", " + num(given.max) + "]",
                           "the domain must be at least 2 dx0 = " + num(2 * dx0) + " m long in " + dir.axis);
    }
    if (!dir.periodic) continue;
    for (std::size_t k = 0; k < c.bodies.size(); ++k) {
      const double size = 2 * shaped[k].shape->bounding_radius();
      if (!(dir.range.length() >= size + dx0)) {
        throw ParameterError(dir.key, "[" + num(given.min) + ", " + num(given.max) + "]",
                             "the periodic length " + num(dir.range.length()) + " m must exceed the body's size " +
                                 num(size) + " m by at least dx0 = " + num(dx0) + " m");
      }
    }
    if (dir.range.length() < 2 * search_radius) {
      throw ParameterError(dir.key, "[" + num(given.min) + ", " + num(given.max) + "]",
                           std::string("the periodic length in ") + dir.axis + " (" + num(dir.range.length()) +
                               " m) must be at least two search radii 2 (h + skin) = " + num(2 * search_radius) + " m");
    }
  }

  // Open boundaries: each on its own non-periodic side, a buffer the kernel cannot see past, at
  // least one inflow and one outflow, and the fluid volume free to change.
  {
    int inflows = 0, outflows = 0;
    std::array<int, 4> taken{-1, -1, -1, -1};
    for (std::size_t k = 0; k < c.open_boundaries.size(); ++k) {
      const OpenBoundary& b = c.open_boundaries[k];
      const std::string path = "open_boundaries[" + std::to_string(k) + "]";
      const std::string side(choice_names(b.side)[std::size_t(b.side)]);
      const bool across_x = b.side == OpenBoundary::Side::x_min || b.side == OpenBoundary::Side::x_max;
      if (across_x ? d.periodic_x : d.periodic_y) {
        throw ParameterError(path + ".side", "\"" + side + "\"",
                             std::string("the domain is periodic in ") + (across_x ? "x" : "y") +
                                 ": an open boundary must open a non-periodic side");
      }
      if (const int other = taken[std::size_t(b.side)]; other >= 0) {
        throw ParameterError(path + ".side", "\"" + side + "\"",
                             "open_boundaries[" + std::to_string(other) + "] already opens this side");
      }
      taken[std::size_t(b.side)] = int(k);
      validate(placed_open_boundary(c, k), path, dx0, kernels::support_over_spacing * dx0, c.fluid.neighbour_skin_dx0);
      (b.kind == OpenBoundary::Kind::inflow ? inflows : outflows) += 1;
    }
    if (!c.open_boundaries.empty() && (inflows == 0 || outflows == 0)) {
      throw ParameterError("open_boundaries", std::to_string(inflows) + " inflow(s), " + std::to_string(outflows) + " outflow(s)",
                           "a through-flow needs at least one inflow and one outflow");
    }
    if (!c.open_boundaries.empty() && c.fluid.hold_fluid_volume) {
      throw ParameterError("numerics.hold_fluid_volume", "true",
                           "must be false with open boundaries: the fluid's volume changes as particles enter and leave");
    }
  }

  // Walls.
  for (std::size_t j = 0; j < c.walls.size(); ++j) {
    const auto& w = c.walls[j];
    const std::string path = "walls[" + std::to_string(j) + "]";
    if (w.type == WallType::box) {
      if (d.periodic_x && d.periodic_y) {
        throw ParameterError(path + ".type", "\"box\"", "the domain is periodic in x and y: a box has no side");
      }
      continue;
    }
    if (norm(w.to - w.from) < 0.5 * dx0) {
      throw ParameterError(path + ".to_m", "[" + num(w.to.x) + ", " + num(w.to.y) + "]",
                           "the segment must be at least dx0 / 2 long (from_m is [" + num(w.from.x) + ", " +
                               num(w.from.y) + "])");
    }
    if (!(norm(w.normal) > 0)) throw ParameterError(path + ".normal", "[0, 0]", "must not be zero");
    for (const auto& [key, point] : {std::pair{".from_m", w.from}, std::pair{".to_m", w.to}}) {
      const double slack = 1e-9 * std::max(d.x.length(), d.y.length());
      if (point.x < d.x.min - slack || point.x > d.x.max + slack || point.y < d.y.min - slack ||
          point.y > d.y.max + slack) {
        throw ParameterError(path + key, "[" + num(point.x) + ", " + num(point.y) + "]",
                             "lies outside the domain " + range_text(d.x) + " x " + range_text(d.y) + " m");
      }
    }
  }

  // The initial velocity.
  if (c.initial_velocity.type == InitialVelocityType::taylor_green) {
    if (!d.periodic_x || !d.periodic_y || std::abs(d.x.length() - d.y.length()) > 1e-9 * d.x.length()) {
      throw ParameterError("initial_velocity.type", "\"taylor_green\"",
                           "needs a square domain periodic in x and in y");
    }
  }

  check_body_placement(c, d, shaped);

  // Outputs: a schedule that can be written.
  const auto check_count = [&](const char* key, double interval, double most, const char* what) {
    if (interval > 0 && c.header.t_end / interval > most) {
      throw ParameterError(key, num(interval),
                           "gives " + num(c.header.t_end / interval) + " " + what + " to t_end_s = " +
                               num(c.header.t_end) + " s; at most " + num(most) + " (0 writes " +
                               (std::string(what) == "snapshots" ? "the first and the last only" : "every step") + ")");
    }
  };
  check_count("output.record_interval_s", c.output.record_interval, max_body_records, "body records");
  check_count("output.snapshot_interval_s", c.output.snapshot_interval, max_snapshots, "snapshots");

  // Size: particle indices are 32-bit, and the case must fit in memory.
  const CaseSize size = estimate_size(c);
  if (double(size.particles()) > double(INT32_MAX)) {
    throw ParameterError("numerics.dx0_m", num(dx0),
                         "gives " + num(double(size.particles())) + " particles; at most " + num(double(INT32_MAX)));
  }
  const double available = available_memory_bytes();
  if (available > 0 && size.bytes() > available) {
    throw ParameterError("numerics.dx0_m", num(dx0),
                         "the case needs about " + approx(double(size.particles())) + " particles and " +
                             approx(size.bytes() / 1e9) + " GB of memory; this machine has " + approx(available / 1e9) +
                             " GB available");
  }
}

double check_particle_layout(const Simulation& sim) {
  NeighbourSearch search(sim.domain(), sim.support_radius());
  const auto& f = sim.core_fields();
  search.build(sim.store(), f.x, f.y);
  const auto pair = search.closest_pair(sim.store()[f.x], sim.store()[f.y]);
  if (pair.i < 0) return std::numeric_limits<double>::infinity();
  if (pair.distance < 1e-3 * sim.parameters().dx0) {
    throw std::invalid_argument("particles coincide: " + sim.describe_particle(pair.i) + " and " +
                                sim.describe_particle(pair.j) + " are " + format_number(pair.distance) +
                                " m apart (less than dx0 / 1000), which makes the time step of eq. 29 vanish");
  }
  return pair.distance;
}

}  // namespace ibsph
