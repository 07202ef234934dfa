#include "engine/case_schema.hpp"

#include <array>
#include <string>

namespace ibsph {

std::span<const std::string_view> choice_names(WallType) {
  static constexpr std::array<std::string_view, 2> names{"box", "segment"};
  return names;
}
std::span<const std::string_view> choice_names(ShapeType) {
  static constexpr std::array<std::string_view, 4> names{"circle", "ellipse", "rectangle", "polygon"};
  return names;
}
std::span<const std::string_view> choice_names(BodyMotion) {
  static constexpr std::array<std::string_view, 4> names{"free", "fixed", "sinusoidal", "table"};
  return names;
}
std::span<const std::string_view> choice_names(InitialVelocityType) {
  static constexpr std::array<std::string_view, 4> names{"rest", "uniform", "linear_in_y", "taylor_green"};
  return names;
}

const std::vector<Parameter<CaseHeader>>& case_header_table() {
  using S = CaseHeader;
  static const std::vector<Parameter<S>> table{
      parameter<S, &S::format>("ibsph_case", "", at_least(1), "version of the case format (this engine reads 1)"),
      parameter<S, &S::name>("name", "", finite, "name of the case (default: the file name without .json)"),
      parameter<S, &S::description>("description", "", finite, "free text: what the case is, its source"),
      parameter<S, &S::dimension>("dimension", "", at_least(2), "number of space dimensions (2)"),
      parameter<S, &S::t_end>("t_end_s", "s", positive, "simulated end time", true),
  };
  return table;
}

const std::vector<Parameter<DomainSpec>>& domain_table() {
  using S = DomainSpec;
  static const std::vector<Parameter<S>> table{
      parameter<S, &S::x>("x_m", "m", finite, "x range of the fluid region: box walls stand on its ends", true),
      parameter<S, &S::y>("y_m", "m", finite, "y range of the fluid region", true),
      parameter<S, &S::periodic_x>("periodic_x", "", finite,
                                   "periodic in x (the length is rounded to a whole number of dx0)"),
      parameter<S, &S::periodic_y>("periodic_y", "", finite, "periodic in y"),
  };
  return table;
}

const std::vector<Parameter<WallSpec>>& wall_table(WallType type) {
  using S = WallSpec;
  static const std::vector<Parameter<S>> box{
      parameter<S, &S::type>("type", "", finite, "box: walls on the domain's non-periodic sides"),
      parameter<S, &S::bottom_velocity>("velocity_m_s.bottom", "m/s", finite, "velocity of the bottom side (y min)"),
      parameter<S, &S::top_velocity>("velocity_m_s.top", "m/s", finite, "velocity of the top side (y max)"),
      parameter<S, &S::left_velocity>("velocity_m_s.left", "m/s", finite, "velocity of the left side (x min)"),
      parameter<S, &S::right_velocity>("velocity_m_s.right", "m/s", finite, "velocity of the right side (x max)"),
  };
  static const std::vector<Parameter<S>> segment{
      parameter<S, &S::type>("type", "", finite, "segment: a straight wall from one point to another"),
      parameter<S, &S::from>("from_m", "m", finite, "first end (a particle sits on it)", true),
      parameter<S, &S::to>("to_m", "m", finite, "last end (a particle sits on it)", true),
      parameter<S, &S::normal>("normal", "", finite, "normal pointing into the fluid (any length but 0)", true),
      parameter<S, &S::velocity>("velocity_m_s", "m/s", finite, "velocity of the wall"),
  };
  return type == WallType::box ? box : segment;
}

const std::vector<Parameter<ShapeSpec>>& shape_table(ShapeType type) {
  using S = ShapeSpec;
  static const std::vector<Parameter<S>> circle{
      parameter<S, &S::type>("type", "", finite, "circle"),
      parameter<S, &S::radius>("radius_m", "m", positive, "radius", true),
  };
  static const std::vector<Parameter<S>> ellipse{
      parameter<S, &S::type>("type", "", finite, "ellipse"),
      parameter<S, &S::semi_axes>("semi_axes_m", "m", positive,
                                  "semi-axes along the body's x and y (angle_rad turns them)", true),
  };
  static const std::vector<Parameter<S>> rectangle{
      parameter<S, &S::type>("type", "", finite, "rectangle"),
      parameter<S, &S::size>("size_m", "m", positive, "width (along the body's x) and height", true),
      parameter<S, &S::corner_radius>("corner_radius_m", "m", non_negative,
                                      "radius of the rounded corners (0: sharp), at most half the smaller side"),
  };
  static const std::vector<Parameter<S>> polygon{
      parameter<S, &S::type>("type", "", finite,
                             "polygon: convex, vertices in either order; the body's position is its centroid"),
      parameter<S, &S::vertices>("vertices_m", "m", finite, "the vertices in the body frame (at least 3)", true),
  };
  switch (type) {
    case ShapeType::circle: return circle;
    case ShapeType::ellipse: return ellipse;
    case ShapeType::rectangle: return rectangle;
    case ShapeType::polygon: return polygon;
  }
  return circle;
}

const std::vector<Parameter<MotionSpec>>& motion_table(BodyMotion type) {
  using S = MotionSpec;
  static const std::vector<Parameter<S>> sinusoidal{
      parameter<S, &S::type>("type", "", finite,
                             "sinusoidal: V = mean + amplitude sin(2 pi f t + phase), Omega likewise"),
      parameter<S, &S::mean_velocity>("mean_velocity_m_s", "m/s", finite, "mean velocity"),
      parameter<S, &S::velocity_amplitude>("velocity_amplitude_m_s", "m/s", finite, "velocity amplitude"),
      parameter<S, &S::mean_angular_velocity>("mean_angular_velocity_rad_s", "rad/s", finite, "mean angular velocity"),
      parameter<S, &S::angular_amplitude>("angular_amplitude_rad_s", "rad/s", finite, "angular velocity amplitude"),
      parameter<S, &S::frequency>("frequency_Hz", "Hz", positive, "frequency f", true),
      parameter<S, &S::phase>("phase_rad", "rad", finite, "phase"),
  };
  static const std::vector<Parameter<S>> table{
      parameter<S, &S::type>("type", "", finite,
                             "table: V and Omega linear between rows, held before the first and after the last"),
      parameter<S, &S::t>("t_s", "s", non_negative, "the rows' times, increasing", true),
      parameter<S, &S::velocity>("velocity_m_s", "m/s", finite, "the velocity at each row", true),
      parameter<S, &S::angular_velocity>("angular_velocity_rad_s", "rad/s", finite,
                                         "the angular velocity at each row", true),
  };
  return type == BodyMotion::table ? table : sinusoidal;
}

const std::vector<Parameter<BodySpec>>& body_table() {
  using S = BodySpec;
  static const std::vector<Parameter<S>> table{
      parameter<S, &S::density>("density_kg_m3", "kg/m^3", positive, "density of the body", true),
      parameter<S, &S::position>("position_m", "m", finite, "initial position of the centroid", true),
      parameter<S, &S::angle>("angle_rad", "rad", finite, "initial angle"),
      parameter<S, &S::velocity>("velocity_m_s", "m/s", finite, "initial velocity of the centre"),
      parameter<S, &S::angular_velocity>("angular_velocity_rad_s", "rad/s", finite,
                                         "initial angular velocity (a sinusoidal or table motion starts at its own)"),
  };
  return table;
}

const std::vector<Parameter<InitialVelocitySpec>>& initial_velocity_table(InitialVelocityType type) {
  using S = InitialVelocitySpec;
  static const std::vector<Parameter<S>> rest{
      parameter<S, &S::type>("type", "", finite, "rest: the fluid starts at rest"),
  };
  static const std::vector<Parameter<S>> uniform{
      parameter<S, &S::type>("type", "", finite, "uniform: one velocity everywhere"),
      parameter<S, &S::velocity>("velocity_m_s", "m/s", finite, "the velocity", true),
  };
  static const std::vector<Parameter<S>> linear{
      parameter<S, &S::type>("type", "", finite, "linear_in_y: linear in y across the domain (Couette flow)"),
      parameter<S, &S::bottom>("bottom_m_s", "m/s", finite, "velocity at the domain's lowest y", true),
      parameter<S, &S::top>("top_m_s", "m/s", finite, "velocity at the domain's highest y", true),
  };
  static const std::vector<Parameter<S>> taylor_green{
      parameter<S, &S::type>("type", "", finite,
                             "taylor_green: u = U sin(kx) cos(ky), v = -U cos(kx) sin(ky), k = 2 pi / L, with its "
                             "pressure; needs a square domain periodic in x and y"),
      parameter<S, &S::amplitude>("amplitude_m_s", "m/s", finite, "U", true),
  };
  switch (type) {
    case InitialVelocityType::rest: return rest;
    case InitialVelocityType::uniform: return uniform;
    case InitialVelocityType::linear_in_y: return linear;
    case InitialVelocityType::taylor_green: return taylor_green;
  }
  return rest;
}

const std::vector<Parameter<OpenBoundary>>& open_boundary_table(OpenBoundary::Kind kind) {
  using S = OpenBoundary;
  static const std::vector<Parameter<S>> inflow{
      parameter<S, &S::kind>("type", "", finite, "inflow: fluid enters through this side at a prescribed velocity"),
      parameter<S, &S::side>("side", "", finite, "the side of the domain it opens; its walls run on through the buffer",
                             true),
      parameter<S, &S::profile>("profile", "", finite,
                                "uniform, or parabolic across the side from wall to wall (mean 2/3 of the speed)"),
      parameter<S, &S::speed>("speed_m_s", "m/s", non_negative,
                              "speed into the domain, normal to the side; the centre-line speed of a parabolic profile",
                              true),
      parameter<S, &S::ramp_time>("ramp_time_s", "s", positive,
                                  "the speed rises as sin^2(pi t / (2 T)) over this time T", true),
      parameter<S, &S::layers>("layers", "", at_least(1),
                               "depth of the buffer of particles beyond the side [dx0]; at least the kernel support "
                               "plus half the neighbour skin (2.7 with the defaults)"),
  };
  static const std::vector<Parameter<S>> outflow{
      parameter<S, &S::kind>("type", "", finite,
                             "outflow: fluid leaves through this side at a prescribed pressure, velocity extrapolated"),
      parameter<S, &S::side>("side", "", finite, "the side of the domain it opens; its walls run on through the buffer",
                             true),
      parameter<S, &S::pressure>("pressure_Pa", "Pa", finite, "pressure of the buffer"),
      parameter<S, &S::layers>("layers", "", at_least(1),
                               "depth of the buffer of particles beyond the side [dx0]; at least the kernel support "
                               "plus half the neighbour skin (2.7 with the defaults)"),
  };
  return kind == OpenBoundary::Kind::inflow ? inflow : outflow;
}

const std::vector<Parameter<OutputSpec>>& output_table() {
  using S = OutputSpec;
  static const std::vector<Parameter<S>> table{
      parameter<S, &S::record_interval>("record_interval_s", "s", non_negative,
                                        "interval of the body records in bodies.npy (0: every step)"),
      parameter<S, &S::snapshot_interval>("snapshot_interval_s", "s", non_negative,
                                          "interval of the particle snapshots (0: the first and the last only)"),
      parameter<S, &S::vtk>("vtk", "", finite, "also write the snapshots as VTK files for ParaView (OUT/vtk/)"),
  };
  return table;
}

namespace {

template <class S>
void add_rows(std::vector<KeyReference>& out, const std::string& section, const std::vector<Parameter<S>>& table,
              std::string_view only_prefix = "", bool strip_prefix = false) {
  for (const auto& p : table) {
    std::string key(p.key);
    if (!only_prefix.empty()) {
      if (key.rfind(only_prefix, 0) != 0) continue;
      if (strip_prefix) key = key.substr(only_prefix.size());
    }
    std::string type(type_name(p.type));
    if (p.type == ValueType::choice) {
      type.clear();
      for (const auto& c : p.choices) type += (type.empty() ? "" : ", ") + std::string(c);
    }
    std::string rule;
    if (p.type == ValueType::real || p.type == ValueType::integer || p.type == ValueType::vec2 ||
        p.type == ValueType::interval || p.type == ValueType::numbers || p.type == ValueType::points) {
      rule = p.rule.text();
      if (p.type == ValueType::interval) rule += ", min < max";
    }
    std::string default_text = p.required ? "required" : !p.default_note.empty() ? std::string(p.default_note)
                                                                                     : pretty_json(p.default_value());
    if (!default_text.empty() && default_text.back() == '\n') default_text.pop_back();
    // The "type" of a typed object: the table is the one of that type.
    if (const auto at = section.find("(type "); key == "type" && at != std::string::npos) {
      type = "\"" + section.substr(at + 6, section.size() - at - 7) + "\"";
      default_text = section.rfind("initial_velocity", 0) == 0 ? "\"rest\" (the whole object)" : "required";
    }
    out.push_back({section, key, std::string(p.unit), type, default_text, rule, std::string(p.doc)});
  }
}

}  // namespace

std::vector<KeyReference> case_key_reference() {
  std::vector<KeyReference> rows;
  const auto& fluid = fluid_parameter_table();
  add_rows(rows, "", case_header_table());
  add_rows(rows, "", fluid, "gravity_m_s2");
  add_rows(rows, "fluid", fluid, "fluid.", true);
  rows.push_back({"fluid", "nu_m2_s", "m^2/s", "number", "required, or fluid.mu_Pa_s", "> 0",
                  "kinematic viscosity nu, instead of fluid.mu_Pa_s (mu = nu rho0); give one of the two"});
  add_rows(rows, "domain", domain_table());
  add_rows(rows, "walls[] (type box)", wall_table(WallType::box));
  add_rows(rows, "walls[] (type segment)", wall_table(WallType::segment));
  add_rows(rows, "open_boundaries[] (type inflow)", open_boundary_table(OpenBoundary::Kind::inflow));
  add_rows(rows, "open_boundaries[] (type outflow)", open_boundary_table(OpenBoundary::Kind::outflow));
  for (const auto type : {InitialVelocityType::rest, InitialVelocityType::uniform, InitialVelocityType::linear_in_y,
                          InitialVelocityType::taylor_green}) {
    add_rows(rows, "initial_velocity (type " + std::string(choice_names(type)[std::size_t(type)]) + ")",
             initial_velocity_table(type));
  }
  rows.push_back({"bodies[]", "shape", "", "object", "required", "",
                  "the body's shape, an object with a type (bodies[].shape below)"});
  add_rows(rows, "bodies[]", body_table());
  rows.push_back({"bodies[]", "motion", "", "free, fixed, or an object", "\"free\"", "",
                  "free: moved by the fluid, gravity and contact; fixed: keeps its initial velocities; an "
                  "object {\"type\": \"sinusoidal\" or \"table\", ...}: prescribed (bodies[].motion below); "
                  "a prescribed body's force and torque are still recorded"});
  for (const auto type : {ShapeType::circle, ShapeType::ellipse, ShapeType::rectangle, ShapeType::polygon}) {
    add_rows(rows, "bodies[].shape (type " + std::string(choice_names(type)[std::size_t(type)]) + ")", shape_table(type));
  }
  add_rows(rows, "bodies[].motion (type sinusoidal)", motion_table(BodyMotion::sinusoidal));
  add_rows(rows, "bodies[].motion (type table)", motion_table(BodyMotion::table));
  add_rows(rows, "solid", fluid, "solid.", true);
  add_rows(rows, "contact", fluid, "contact.", true);
  add_rows(rows, "numerics", fluid, "numerics.", true);
  add_rows(rows, "output", output_table());
  return rows;
}

}  // namespace ibsph
