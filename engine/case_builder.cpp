#include "engine/case_builder.hpp"

#include <cmath>
#include <numbers>

#include "engine/geometry.hpp"

namespace ibsph {

DomainSpec rounded_domain(const DomainSpec& d, double dx0) {
  DomainSpec r = d;
  if (d.periodic_x) r.x.max = d.x.min + double(std::llround(d.x.length() / dx0)) * dx0;
  if (d.periodic_y) r.y.max = d.y.min + double(std::llround(d.y.length() / dx0)) * dx0;
  return r;
}

SearchDomain search_domain_for(const DomainSpec& d, double dx0) {
  const DomainSpec r = rounded_domain(d, dx0);
  SearchDomain s;
  s.x_min = r.periodic_x ? r.x.min : r.x.min - dx0;
  s.x_max = r.periodic_x ? r.x.max : r.x.max + dx0;
  s.y_min = r.periodic_y ? r.y.min : r.y.min - dx0;
  s.y_max = r.periodic_y ? r.y.max : r.y.max + dx0;
  s.periodic_x = r.periodic_x;
  s.periodic_y = r.periodic_y;
  using Side = OpenBoundary::Side;
  s.x_min -= d.open_layers[std::size_t(Side::x_min)] * dx0;
  s.x_max += d.open_layers[std::size_t(Side::x_max)] * dx0;
  s.y_min -= d.open_layers[std::size_t(Side::y_min)] * dx0;
  s.y_max += d.open_layers[std::size_t(Side::y_max)] * dx0;
  return s;
}

DomainSpec with_open_sides(const CaseDescription& c) {
  DomainSpec d = c.domain;
  for (const auto& b : c.open_boundaries) d.open_layers[std::size_t(b.side)] = b.layers;
  return d;
}

OpenBoundary placed_open_boundary(const CaseDescription& c, std::size_t k) {
  const DomainSpec d = rounded_domain(c.domain, c.fluid.dx0);
  OpenBoundary b = c.open_boundaries[k];
  using Side = OpenBoundary::Side;
  const bool across_x = b.side == Side::x_min || b.side == Side::x_max;
  // A line on the far edge sits on the lattice site nearest to it (min + round(length / dx0) dx0),
  // so that the buffer holds whole columns of the lattice.
  const double dx0 = c.fluid.dx0;
  const double x_far = d.x.min + double(std::llround(d.x.length() / dx0)) * dx0;
  const double y_far = d.y.min + double(std::llround(d.y.length() / dx0)) * dx0;
  b.position = b.side == Side::x_min ? d.x.min : b.side == Side::x_max ? x_far : b.side == Side::y_min ? d.y.min : y_far;
  b.span_min = across_x ? d.y.min : d.x.min;
  b.span_max = across_x ? d.y.max : d.x.max;
  return b;
}

LatticeLine lattice_line(const Interval& range, double dx0, bool periodic) {
  const int64_t n = std::llround(range.length() / dx0);
  if (periodic) return {range.min, dx0, 0, n, 0.5};
  return {range.min, dx0, 1, std::max<int64_t>(0, n - 1), 0.0};
}

std::pair<LatticeLine, LatticeLine> fluid_lattice(const DomainSpec& domain, double dx0) {
  const DomainSpec d = rounded_domain(domain, dx0);
  LatticeLine lx = lattice_line(d.x, dx0, d.periodic_x), ly = lattice_line(d.y, dx0, d.periodic_y);
  using Side = OpenBoundary::Side;
  const auto extend = [](LatticeLine& l, int low, int high) {
    // An open end: the site on the line itself and `layers` sites beyond it.
    if (low > 0) l.first -= low + 1, l.count += low + 1;
    if (high > 0) l.count += high + 1;
  };
  extend(lx, d.open_layers[std::size_t(Side::x_min)], d.open_layers[std::size_t(Side::x_max)]);
  extend(ly, d.open_layers[std::size_t(Side::y_min)], d.open_layers[std::size_t(Side::y_max)]);
  return {lx, ly};
}

int add_box_walls(Simulation& sim, const DomainSpec& domain, const WallSpec& box) {
  const double dx0 = sim.parameters().dx0;
  const DomainSpec d = rounded_domain(domain, dx0);
  const double x0 = d.x.min, x1 = d.x.max, y0 = d.y.min, y1 = d.y.max;
  using Open = OpenBoundary::Side;
  // How far the walls along an open side run on: through its buffer.
  const double run_x0 = d.open_layers[std::size_t(Open::x_min)] * dx0, run_x1 = d.open_layers[std::size_t(Open::x_max)] * dx0;
  const double run_y0 = d.open_layers[std::size_t(Open::y_min)] * dx0, run_y1 = d.open_layers[std::size_t(Open::y_max)] * dx0;
  const bool any_open = run_x0 > 0 || run_x1 > 0 || run_y0 > 0 || run_y1 > 0;
  struct Side {
    Vec2 velocity, from, to, normal, plane_point;
  };
  std::vector<Side> sides;
  // Along a periodic direction the layer sits at the half-spacing offsets and does not meet
  // itself across the seam; between walls the bottom and top sides own the corners.
  if (!d.periodic_y) {
    const Vec2 a = d.periodic_x ? Vec2{x0 + 0.5 * dx0, 0} : Vec2{x0 - run_x0, 0};
    const Vec2 b = d.periodic_x ? Vec2{x1 - 0.5 * dx0, 0} : Vec2{x1 + run_x1, 0};
    if (!d.open(Open::y_min)) sides.push_back({box.bottom_velocity, {a.x, y0}, {b.x, y0}, {0, 1}, {x0, y0}});
    if (!d.open(Open::y_max)) sides.push_back({box.top_velocity, {a.x, y1}, {b.x, y1}, {0, -1}, {x0, y1}});
  }
  if (!d.periodic_x) {
    // Between a bottom and a top wall the side starts a spacing off them; along an open bottom or
    // top it runs through the buffer.
    const double a = d.periodic_y ? y0 + 0.5 * dx0 : d.open(Open::y_min) ? y0 - run_y0 : y0 + dx0;
    const double b = d.periodic_y ? y1 - 0.5 * dx0 : d.open(Open::y_max) ? y1 + run_y1 : y1 - dx0;
    if (!d.open(Open::x_min)) sides.push_back({box.left_velocity, {x0, a}, {x0, b}, {1, 0}, {x0, y0}});
    if (!d.open(Open::x_max)) sides.push_back({box.right_velocity, {x1, a}, {x1, b}, {-1, 0}, {x1, y0}});
  }
  std::vector<std::pair<Vec2, int32_t>> walls;  // one wall per distinct velocity
  for (const auto& s : sides) {
    int32_t wall = -1;
    for (const auto& [v, index] : walls)
      if (v.x == s.velocity.x && v.y == s.velocity.y) wall = index;
    if (wall < 0) {
      wall = sim.add_wall({s.velocity});
      walls.emplace_back(s.velocity, wall);
    }
    const int32_t first = sim.store().size();
    sim.add_wall_segment(wall, s.from, s.to, s.normal);
    if (!d.periodic_x && !d.periodic_y && !any_open && s.normal.x == 0) {  // the bottom and top sides hold the corners
      sim.mark_wall_corner(first);
      sim.mark_wall_corner(sim.store().size() - 1);
    }
  }
  for (const auto& s : sides) sim.add_contact_plane({s.plane_point, s.normal, s.velocity});
  return int(walls.size());
}

void add_segment_wall(Simulation& sim, const DomainSpec& domain, const WallSpec& w) {
  const double dx0 = sim.parameters().dx0;
  const DomainSpec d = rounded_domain(domain, dx0);
  const Vec2 n = (1.0 / norm(w.normal)) * w.normal;
  Vec2 from = w.from, to = w.to;
  // A segment across a whole periodic length is laid out at the half-spacing offsets.
  if (d.periodic_x && from.y == to.y && spans(from.x, to.x, d.x)) {
    from.x = d.x.min + 0.5 * dx0;
    to.x = d.x.max - 0.5 * dx0;
  }
  if (d.periodic_y && from.x == to.x && spans(from.y, to.y, d.y)) {
    from.y = d.y.min + 0.5 * dx0;
    to.y = d.y.max - 0.5 * dx0;
  }
  const int32_t wall = sim.add_wall({w.velocity});
  sim.add_wall_segment(wall, from, to, n);
  sim.add_contact_plane({w.from, n, w.velocity});
}

int64_t fill_fluid(Simulation& sim, const DomainSpec& domain, const InitialVelocitySpec& initial,
                   std::span<const WallSpec> walls) {
  const auto& p = sim.parameters();
  const double dx0 = p.dx0;
  const DomainSpec d = rounded_domain(domain, dx0);
  const auto [lx, ly] = fluid_lattice(d, dx0);
  const bool ib = p.body_method == BodyMethod::immersed_boundary;
  const auto box = sim.search().periodic_box();
  std::vector<const WallSpec*> segments;
  for (const auto& w : walls)
    if (w.type == WallType::segment) segments.push_back(&w);
  const double k = 2 * std::numbers::pi / d.x.length();
  const auto velocity_at = [&](Vec2 q) -> Vec2 {
    switch (initial.type) {
      case InitialVelocityType::rest: return {};
      case InitialVelocityType::uniform: return initial.velocity;
      case InitialVelocityType::linear_in_y: {
        const double s = 2 * (q.y - d.y.min) / (d.y.max - d.y.min) - 1;  // -1 at the bottom, 1 at the top
        const Vec2 mid = 0.5 * (initial.bottom + initial.top), half = 0.5 * (initial.top - initial.bottom);
        return {mid.x + half.x * s, mid.y + half.y * s};
      }
      case InitialVelocityType::taylor_green:
        return {initial.amplitude * std::sin(k * q.x) * std::cos(k * q.y),
                -initial.amplitude * std::cos(k * q.x) * std::sin(k * q.y)};
    }
    return {};
  };
  const auto pressure_at = [&](Vec2 q) {
    if (initial.type != InitialVelocityType::taylor_green) return p.p0;
    const double u = initial.amplitude;
    return p.p0 + p.rho0 * u * u / 4 * (std::cos(2 * k * q.x) + std::cos(2 * k * q.y));
  };
  int64_t filled = 0;
  for (int64_t a = lx.first; a < lx.first + lx.count; ++a) {
    for (int64_t b = ly.first; b < ly.first + ly.count; ++b) {
      const Vec2 q{lx.site(a), ly.site(b)};
      bool near_segment = false;
      for (const auto* w : segments)
        near_segment = near_segment || distance_to_segment(q, w->from, w->to, box) < (1 - 1e-9) * dx0;
      if (near_segment) continue;
      Vec2 v = velocity_at(q);
      if (!ib) {
        if (sim.inside_any_body(q, 0.5 * dx0)) continue;
      } else if (const RigidBody* body = body_containing(sim, q)) {
        double rx = q.x - body->state.position.x, ry = q.y - body->state.position.y;
        box.minimum_image(rx, ry);
        v = body->state.velocity + cross_z(body->state.angular_velocity, {rx, ry});
      }
      sim.add_fluid_particle(q, v, pressure_at(q));
      ++filled;
    }
  }
  return filled;
}

std::unique_ptr<Simulation> build_simulation(const CaseDescription& c) {
  const DomainSpec domain = with_open_sides(c);
  auto sim = std::make_unique<Simulation>(c.fluid, search_domain_for(domain, c.fluid.dx0));
  for (std::size_t k = 0; k < c.open_boundaries.size(); ++k) sim->add_open_boundary(placed_open_boundary(c, k));
  for (const auto& w : c.walls) {
    if (w.type == WallType::box) {
      add_box_walls(*sim, domain, w);
    } else {
      add_segment_wall(*sim, domain, w);
    }
  }
  for (const auto& b : c.bodies) {
    sim->add_body(make_shape(b.shape), b.density, BodyState{b.position, b.angle, b.velocity, b.angular_velocity},
                  make_motion(b.motion));
  }
  fill_fluid(*sim, domain, c.initial_velocity, c.walls);
  return sim;
}

}  // namespace ibsph
