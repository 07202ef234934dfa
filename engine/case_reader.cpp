#include "engine/case_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "engine/case_schema.hpp"
#include "engine/geometry.hpp"

namespace ibsph {

namespace {

// ---- text ---------------------------------------------------------------------------------------

std::pair<int, int> line_and_column(std::string_view text, std::size_t byte) {
  int line = 1, column = 1;
  for (std::size_t k = 0; k < std::min(byte, text.size()); ++k) {
    if (text[k] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

// Levenshtein distance, for suggesting the nearest valid key.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// ---- keys ---------------------------------------------------------------------------------------

// The keys an object may hold: dotted leaves (read by a table) and opaque ones (read by their
// own reader, e.g. "walls").
struct KeySet {
  std::set<std::string, std::less<>> leaves;
  std::set<std::string, std::less<>> opaque;

  template <class S>
  void add(const std::vector<Parameter<S>>& table, std::string_view only_prefix = "") {
    for (const auto& p : table)
      if (only_prefix.empty() || std::string_view(p.key).substr(0, only_prefix.size()) == only_prefix)
        leaves.emplace(p.key);
  }
  [[nodiscard]] bool known(const std::string& dotted) const { return leaves.count(dotted) || opaque.count(dotted); }
  // Some leaf lies below `dotted`: it is an object of the format.
  [[nodiscard]] bool is_section(const std::string& dotted) const {
    const std::string prefix = dotted + ".";
    return std::any_of(leaves.begin(), leaves.end(), [&](const std::string& k) { return k.rfind(prefix, 0) == 0; });
  }
  // The names valid directly below `prefix` ("" or "fluid."), for suggestions.
  [[nodiscard]] std::vector<std::string> names_below(const std::string& prefix) const {
    std::set<std::string> names;
    for (const auto* set : {&leaves, &opaque}) {
      for (const auto& k : *set) {
        if (k.rfind(prefix, 0) != 0) continue;
        const std::string rest = k.substr(prefix.size());
        names.insert(rest.substr(0, rest.find('.')));
      }
    }
    return {names.begin(), names.end()};
  }
};

std::string join_path(const std::string& prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
}

// Refuses the first key of `object` (at `path`) that the format does not have, suggesting the
// nearest valid one; and a non-object where the format has a section.
void check_keys(const json& object, const std::string& path, const KeySet& keys, const std::string& below = "") {
  if (!object.is_object()) {
    throw ParameterError(path.empty() ? "(the case)" : path, format_value(object), "must be an object {...}");
  }
  for (const auto& [name, value] : object.items()) {
    const std::string dotted = below.empty() ? name : below + "." + name;
    if (keys.known(dotted)) continue;
    if (keys.is_section(dotted)) {
      check_keys(value, join_path(path, name), keys, dotted);
      continue;
    }
    const auto names = keys.names_below(below.empty() ? "" : below + ".");
    std::string rule = "unknown key";
    if (!names.empty()) {
      const auto nearest = std::min_element(names.begin(), names.end(), [&](const std::string& a, const std::string& b) {
        return edit_distance(name, a) < edit_distance(name, b);
      });
      rule += "; did you mean '" + *nearest + "'?";
    }
    throw ParameterError(join_path(path, name), format_value(value), rule);
  }
}

// Reads the rows of `table` from `object` (at `path`) into `out`; absent optional keys keep the
// defaults already in `out`.
template <class S>
void read_rows(const json& object, const std::string& path, const std::vector<Parameter<S>>& table, S& out,
               std::string_view given_otherwise = {}) {
  for (const auto& p : table) {
    const json* v = find_dotted(object, p.key);
    if (v == nullptr) {
      if (p.required && p.key != given_otherwise) throw ParameterError(join_path(path, p.key), "(missing)", "required: " + std::string(p.doc));
      continue;
    }
    require_valid(p, *v, join_path(path, p.key));
    p.set(out, *v);
  }
}

template <class S>
void write_rows(json& object, const std::vector<Parameter<S>>& table, const S& s, std::string_view only_prefix = "",
                bool strip = false) {
  for (const auto& p : table) {
    std::string_view key = p.key;
    if (!only_prefix.empty()) {
      if (key.substr(0, only_prefix.size()) != only_prefix) continue;
      if (strip) key.remove_prefix(only_prefix.size());
    }
    set_dotted(object, key, p.get(s));
  }
}

// The value of a "type" key: one of `names`; required.
template <class E>
E read_type(const json& object, const std::string& path) {
  if (!object.is_object()) throw ParameterError(path, format_value(object), "must be an object {\"type\": ...}");
  const auto names = choice_names(E{});
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + std::string(n);
  const auto it = object.find("type");
  if (it == object.end()) throw ParameterError(path + ".type", "(missing)", "required: one of " + list);
  if (it->is_string()) {
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] == it->get<std::string>()) return static_cast<E>(k);
  }
  throw ParameterError(path + ".type", format_value(*it), "unknown type; must be one of " + list);
}

const json& array_at(const json& root, const char* key) {
  static const json empty = json::array();
  const auto it = root.find(key);
  if (it == root.end()) return empty;
  if (!it->is_array()) throw ParameterError(key, format_value(*it), "must be a list [...]");
  return *it;
}

std::string indexed(const char* key, std::size_t k) { return std::string(key) + "[" + std::to_string(k) + "]"; }

}  // namespace

// ---- parsing ------------------------------------------------------------------------------------

json parse_case_text(std::string_view text, const std::string& source) {
  // Duplicate keys are refused (JSON leaves them undefined; nlohmann would keep one silently).
  std::vector<std::set<std::string>> open_objects;
  std::string duplicate;
  const json::parser_callback_t track = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) open_objects.emplace_back();
    if (event == json::parse_event_t::object_end && !open_objects.empty()) open_objects.pop_back();
    if (event == json::parse_event_t::key && !open_objects.empty() &&
        !open_objects.back().insert(parsed.get<std::string>()).second && duplicate.empty()) {
      duplicate = parsed.get<std::string>();
    }
    return true;
  };
  try {
    json root = json::parse(text.begin(), text.end(), track, /*allow_exceptions=*/true, /*ignore_comments=*/true);
    if (!duplicate.empty()) {
      throw CaseSyntaxError(source + ": the key '" + duplicate + "' appears twice in one object");
    }
    return root;
  } catch (const json::parse_error& e) {
    // e.byte: the position where the parser found the error (the end of the offending token).
    const auto [line, column] = line_and_column(text, e.byte > 0 ? e.byte - 1 : 0);
    std::string detail = e.what();
    if (const auto colon = detail.find(": "); colon != std::string::npos) detail = detail.substr(colon + 2);
    throw CaseSyntaxError(source + ": line " + std::to_string(line) + ", column " + std::to_string(column) +
                          ": not valid JSON: " + detail);
  } catch (const json::out_of_range& e) {  // a number beyond the range of a double, e.g. 1e999
    std::string detail = e.what();
    if (const auto at = detail.find("] "); at != std::string::npos) detail = detail.substr(at + 2);
    throw CaseSyntaxError(source + ": not valid JSON: " + detail + " (numbers must be finite doubles)");
  }
}

json load_case_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("case file " + path.string() + ": cannot be read (no such file?)");
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  json root = parse_case_text(text, path.string());
  // A run.json holds its resolved case under "case".
  if (root.is_object() && root.contains("case") && root.value("engine", "") == "ibsph") return root["case"];
  return root;
}

namespace {

// One step of a path: a key, or an index [N].
struct PathStep {
  std::string key;
  long index = -1;
};

std::vector<PathStep> split_path(const std::string& path, const std::string& value_text) {
  std::vector<PathStep> steps;
  std::size_t pos = 0;
  while (pos < path.size()) {
    if (path[pos] == '[') {
      const auto close = path.find(']', pos);
      const std::string digits = close == std::string::npos ? "" : path.substr(pos + 1, close - pos - 1);
      if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) {
        throw ParameterError(path, value_text, "an index is written [N], N a whole number");
      }
      steps.push_back({"", std::stol(digits)});
      pos = close + 1;
      if (pos < path.size() && path[pos] == '.') ++pos;
      continue;
    }
    const auto end = path.find_first_of(".[", pos);
    std::string key = path.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    if (key.empty()) throw ParameterError(path, value_text, "empty key in the path");
    steps.push_back({std::move(key), -1});
    pos = end == std::string::npos ? path.size() : (path[end] == '.' ? end + 1 : end);
  }
  if (steps.empty()) throw ParameterError(path, value_text, "empty path");
  return steps;
}

}  // namespace

void set_path(json& root, const std::string& path, json value) {
  const std::string text = format_value(value);
  json* at = &root;
  std::string so_far;
  for (const auto& step : split_path(path, text)) {
    if (step.index >= 0) {
      if (!at->is_array() || std::size_t(step.index) >= at->size()) {
        throw ParameterError(path, text, "no entry [" + std::to_string(step.index) + "] at " + so_far + " (it has " +
                                             std::to_string(at->is_array() ? at->size() : 0) + ")");
      }
      at = &(*at)[std::size_t(step.index)];
      so_far.append(1, '[').append(std::to_string(step.index)).append(1, ']');
      continue;
    }
    if (at->is_null()) *at = json::object();
    if (!at->is_object()) throw ParameterError(path, text, (so_far.empty() ? "the case" : so_far) + " is not an object");
    at = &(*at)[step.key];
    so_far += (so_far.empty() ? "" : ".") + step.key;
  }
  *at = std::move(value);
}

const json* find_path(const json& root, const std::string& path) {
  const json* at = &root;
  for (const auto& step : split_path(path, "")) {
    if (step.index >= 0) {
      if (!at->is_array() || std::size_t(step.index) >= at->size()) return nullptr;
      at = &(*at)[std::size_t(step.index)];
    } else {
      if (!at->is_object() || !at->contains(step.key)) return nullptr;
      at = &at->at(step.key);
    }
  }
  return at;
}

void apply_override(json& root, std::string_view assignment) {
  const auto equals = assignment.find('=');
  if (equals == std::string_view::npos || equals == 0) {
    throw ParameterError(std::string(assignment), "(no value)",
                         "an override is PATH=VALUE, e.g. bodies[0].density_kg_m3=1500");
  }
  const std::string text(assignment.substr(equals + 1));
  json value;
  try {
    value = json::parse(text);
  } catch (const json::parse_error&) {
    value = text;  // a bare word: a name such as ib or fickian
  }
  set_path(root, std::string(assignment.substr(0, equals)), std::move(value));
}

// ---- the case -----------------------------------------------------------------------------------

CaseDescription read_case(const json& root, const std::string& default_name) {
  CaseDescription c;
  KeySet top;
  top.add(case_header_table());
  top.add(fluid_parameter_table());
  top.leaves.emplace(nu_key);
  top.opaque = {"domain", "walls", "open_boundaries", "initial_velocity", "bodies", "output"};
  check_keys(root, "", top);

  read_rows(root, "", case_header_table(), c.header);
  if (c.header.format != case_format_version) {
    throw ParameterError("ibsph_case", std::to_string(c.header.format),
                         "this engine reads case format " + std::to_string(case_format_version));
  }
  if (c.header.dimension != 2) {
    throw ParameterError("dimension", std::to_string(c.header.dimension), "must be 2 (this engine is 2D)");
  }
  if (c.header.name.empty()) c.header.name = default_name;

  // The solver's parameters; the viscosity is fluid.mu_Pa_s or fluid.nu_m2_s, one of the two.
  const json* mu = find_dotted(root, "fluid.mu_Pa_s");
  const json* nu = find_dotted(root, nu_key);
  if (mu != nullptr && nu != nullptr) {
    throw ParameterError(std::string(nu_key), format_value(*nu), "give fluid.mu_Pa_s or fluid.nu_m2_s, not both");
  }
  read_rows(root, "", fluid_parameter_table(), c.fluid, nu != nullptr ? "fluid.mu_Pa_s" : "");
  if (nu != nullptr) {
    if (const std::string broken = check_number(ValueType::real, positive, *nu); !broken.empty()) {
      throw ParameterError(std::string(nu_key), format_value(*nu), broken);
    }
    c.viscosity_as_nu = true;
    c.nu = nu->get<double>();
    c.fluid.mu = c.nu * c.fluid.rho0;
  }

  // The domain.
  const auto domain = root.find("domain");
  if (domain == root.end()) throw ParameterError("domain", "(missing)", "required: {\"x_m\": [...], \"y_m\": [...]}");
  KeySet domain_keys;
  domain_keys.add(domain_table());
  check_keys(*domain, "domain", domain_keys);
  read_rows(*domain, "domain", domain_table(), c.domain);

  // The walls.
  const json& walls = array_at(root, "walls");
  for (std::size_t k = 0; k < walls.size(); ++k) {
    const std::string path = indexed("walls", k);
    WallSpec w;
    w.type = read_type<WallType>(walls[k], path);
    KeySet keys;
    keys.add(wall_table(w.type));
    check_keys(walls[k], path, keys);
    read_rows(walls[k], path, wall_table(w.type), w);
    if (w.type == WallType::box) {
      const auto side = [&](const char* name, bool periodic, const char* axis) {
        if (periodic && find_dotted(walls[k], std::string("velocity_m_s.") + name) != nullptr) {
          throw ParameterError(path + ".velocity_m_s." + name, format_value(*find_dotted(walls[k], std::string("velocity_m_s.") + name)),
                               std::string("the domain is periodic in ") + axis + ": the box has no " + name + " side");
        }
      };
      side("left", c.domain.periodic_x, "x");
      side("right", c.domain.periodic_x, "x");
      side("bottom", c.domain.periodic_y, "y");
      side("top", c.domain.periodic_y, "y");
    }
    c.walls.push_back(w);
  }

  // The open boundaries.
  const json& open = array_at(root, "open_boundaries");
  for (std::size_t k = 0; k < open.size(); ++k) {
    const std::string path = indexed("open_boundaries", k);
    OpenBoundary b;
    b.kind = read_type<OpenBoundary::Kind>(open[k], path);
    KeySet keys;
    keys.add(open_boundary_table(b.kind));
    check_keys(open[k], path, keys);
    read_rows(open[k], path, open_boundary_table(b.kind), b);
    c.open_boundaries.push_back(b);
  }

  // The fluid's initial velocity.
  if (const auto it = root.find("initial_velocity"); it != root.end()) {
    c.initial_velocity.type = read_type<InitialVelocityType>(*it, "initial_velocity");
    KeySet keys;
    keys.add(initial_velocity_table(c.initial_velocity.type));
    check_keys(*it, "initial_velocity", keys);
    read_rows(*it, "initial_velocity", initial_velocity_table(c.initial_velocity.type), c.initial_velocity);
  }

  // The bodies.
  const json& bodies = array_at(root, "bodies");
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    const std::string path = indexed("bodies", k);
    BodySpec b;
    KeySet keys;
    keys.add(body_table());
    keys.opaque = {"shape", "motion"};
    check_keys(bodies[k], path, keys);
    const auto shape = bodies[k].find("shape");
    if (shape == bodies[k].end()) throw ParameterError(path + ".shape", "(missing)", "required: {\"type\": \"circle\", ...}");
    b.shape.type = read_type<ShapeType>(*shape, path + ".shape");
    KeySet shape_keys;
    shape_keys.add(shape_table(b.shape.type));
    check_keys(*shape, path + ".shape", shape_keys);
    read_rows(*shape, path + ".shape", shape_table(b.shape.type), b.shape);
    read_rows(bodies[k], path, body_table(), b);
    // The motion: "free" or "fixed", or a prescribed motion as an object with a type.
    if (const auto m = bodies[k].find("motion"); m != bodies[k].end()) {
      const std::string mpath = path + ".motion";
      if (m->is_string()) {
        const std::string name = m->get<std::string>();
        if (name != "free" && name != "fixed") {
          throw ParameterError(mpath, format_value(*m), "must be free, fixed or an object {\"type\": \"sinusoidal\" or \"table\", ...}");
        }
        b.motion.type = name == "free" ? BodyMotion::free : BodyMotion::fixed;
      } else {
        b.motion.type = read_type<BodyMotion>(*m, mpath);
        if (b.motion.type != BodyMotion::sinusoidal && b.motion.type != BodyMotion::table) {
          throw ParameterError(mpath + ".type", format_value((*m)["type"]),
                               "an object motion is sinusoidal or table (\"free\" and \"fixed\" are written as names)");
        }
        KeySet motion_keys;
        motion_keys.add(motion_table(b.motion.type));
        check_keys(*m, mpath, motion_keys);
        read_rows(*m, mpath, motion_table(b.motion.type), b.motion);
      }
    }
    c.bodies.push_back(b);
  }

  // The default resolution, from the geometry (the row's documentation gives the rule).
  if (find_dotted(root, "numerics.dx0_m") == nullptr) {
    // A shape that cannot be built is refused by the checks, naming its key; it sets no default.
    double smallest = std::numeric_limits<double>::infinity();
    for (const auto& b : c.bodies) {
      try {
        smallest = std::min(smallest, make_shape(b.shape)->feature_size());
      } catch (const std::invalid_argument&) {
      }
    }
    c.fluid.dx0 = std::isfinite(smallest) ? smallest / 12.5 : std::min(c.domain.x.length(), c.domain.y.length()) / 50;
  }

  // The outputs.
  if (const auto it = root.find("output"); it != root.end()) {
    KeySet keys;
    keys.add(output_table());
    check_keys(*it, "output", keys);
    read_rows(*it, "output", output_table(), c.output);
  }
  return c;
}

json write_case(const CaseDescription& c) {
  json root = json::object();
  for (const auto& p : case_header_table())
    if (p.key != "t_end_s") set_dotted(root, p.key, p.get(c.header));
  // fluid: mu or nu, as the file gave it, at mu's place.
  root["fluid"] = json::object();
  for (const auto& p : fluid_parameter_table()) {
    if (std::string_view(p.key).substr(0, 6) != "fluid.") continue;
    if (p.key == "fluid.mu_Pa_s" && c.viscosity_as_nu) {
      set_dotted(root, nu_key, c.nu);
    } else {
      set_dotted(root, p.key, p.get(c.fluid));
    }
  }
  root["domain"] = json::object();
  write_rows(root["domain"], domain_table(), c.domain);
  root["walls"] = json::array();
  for (const auto& w : c.walls) {
    json entry = json::object();
    write_rows(entry, wall_table(w.type), w);
    if (w.type == WallType::box) {  // only the sides the box has
      if (c.domain.periodic_x) entry["velocity_m_s"].erase("left"), entry["velocity_m_s"].erase("right");
      if (c.domain.periodic_y) entry["velocity_m_s"].erase("bottom"), entry["velocity_m_s"].erase("top");
    }
    root["walls"].push_back(entry);
  }
  if (!c.open_boundaries.empty()) {
    root["open_boundaries"] = json::array();
    for (const auto& b : c.open_boundaries) {
      json entry = json::object();
      write_rows(entry, open_boundary_table(b.kind), b);
      root["open_boundaries"].push_back(entry);
    }
  }
  root["initial_velocity"] = json::object();
  write_rows(root["initial_velocity"], initial_velocity_table(c.initial_velocity.type), c.initial_velocity);
  write_rows(root, fluid_parameter_table(), c.fluid, "gravity_m_s2");
  root["bodies"] = json::array();
  for (const auto& b : c.bodies) {
    json entry = json::object();
    entry["shape"] = json::object();
    write_rows(entry["shape"], shape_table(b.shape.type), b.shape);
    write_rows(entry, body_table(), b);
    if (b.motion.type == BodyMotion::free || b.motion.type == BodyMotion::fixed) {
      entry["motion"] = std::string(choice_names(b.motion.type)[std::size_t(b.motion.type)]);
    } else {
      entry["motion"] = json::object();
      write_rows(entry["motion"], motion_table(b.motion.type), b.motion);
    }
    root["bodies"].push_back(entry);
  }
  for (const char* section : {"solid.", "contact.", "numerics."}) write_rows(root, fluid_parameter_table(), c.fluid, section);
  root["output"] = json::object();
  write_rows(root["output"], output_table(), c.output);
  root["t_end_s"] = c.header.t_end;
  return root;
}

}  // namespace ibsph
