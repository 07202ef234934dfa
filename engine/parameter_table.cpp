#include "engine/parameter_table.hpp"

#include <algorithm>
#include <cstdio>

namespace ibsph {

std::string format_number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string format_value(const json& v) {
  if (v.is_number()) return format_number(v.get<double>());
  return v.dump();
}

std::string Rule::violation(double v) const {
  switch (kind) {
    case Kind::finite:
      return std::isfinite(v) ? "" : "must be finite";
    case Kind::positive:
      return v > 0 && std::isfinite(v) ? "" : "must be positive and finite";
    case Kind::non_negative:
      return v >= 0 && std::isfinite(v) ? "" : "must be >= 0 and finite";
    case Kind::open_interval:
      return v > low && v < high ? "" : "must lie in (" + format_number(low) + ", " + format_number(high) + ")";
    case Kind::at_least:
      return v >= low && std::isfinite(v) ? "" : "must be >= " + format_number(low);
  }
  return "";
}

std::string Rule::text() const {
  switch (kind) {
    case Kind::finite: return "finite";
    case Kind::positive: return "> 0";
    case Kind::non_negative: return ">= 0";
    case Kind::open_interval: return "in (" + format_number(low) + ", " + format_number(high) + ")";
    case Kind::at_least: return ">= " + format_number(low);
  }
  return "";
}

std::string_view type_name(ValueType t) {
  switch (t) {
    case ValueType::real: return "number";
    case ValueType::integer: return "integer";
    case ValueType::boolean: return "true or false";
    case ValueType::vec2: return "[x, y]";
    case ValueType::interval: return "[min, max]";
    case ValueType::choice: return "name";
    case ValueType::text: return "string";
    case ValueType::numbers: return "[numbers]";
    case ValueType::points: return "[[x, y], ...]";
  }
  return "";
}

std::string check_number(ValueType type, const Rule& rule, const json& v) {
  if (!v.is_number()) return type == ValueType::integer ? "must be an integer" : "must be a number";
  if (type == ValueType::integer) {
    if (!v.is_number_integer()) return "must be an integer";
    const auto n = v.get<int64_t>();
    if (n < INT32_MIN || n > INT32_MAX) return "must be an integer of at most 9 digits";
  }
  return rule.violation(v.get<double>());
}

const json* find_dotted(const json& object, std::string_view dotted_key) {
  const json* at = &object;
  while (true) {
    const auto dot = dotted_key.find('.');
    const std::string part(dotted_key.substr(0, dot));
    if (!at->is_object()) return nullptr;
    const auto it = at->find(part);
    if (it == at->end()) return nullptr;
    at = &*it;
    if (dot == std::string_view::npos) return at;
    dotted_key.remove_prefix(dot + 1);
  }
}

void set_dotted(json& object, std::string_view dotted_key, json value) {
  json* at = &object;
  while (true) {
    const auto dot = dotted_key.find('.');
    const std::string part(dotted_key.substr(0, dot));
    if (dot == std::string_view::npos) {
      (*at)[part] = std::move(value);
      return;
    }
    at = &(*at)[part];
    dotted_key.remove_prefix(dot + 1);
  }
}

namespace {

void write_pretty(const json& v, int indent, std::string& out) {
  const std::string pad(std::size_t(indent), ' '), inner(std::size_t(indent + 2), ' ');
  if (v.is_object()) {
    if (v.empty()) {
      out += "{}";
      return;
    }
    out += "{\n";
    bool first = true;
    for (const auto& [key, value] : v.items()) {
      if (!first) out += ",\n";
      first = false;
      out += inner + json(key).dump() + ": ";
      write_pretty(value, indent + 2, out);
    }
    out += "\n" + pad + "}";
    return;
  }
  if (v.is_array()) {
    const bool flat = std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_primitive(); });
    if (flat) {
      out += "[";
      for (std::size_t k = 0; k < v.size(); ++k) out += (k ? ", " : "") + v[k].dump();
      out += "]";
      return;
    }
    out += "[\n";
    for (std::size_t k = 0; k < v.size(); ++k) {
      out += inner;
      write_pretty(v[k], indent + 2, out);
      out += k + 1 < v.size() ? ",\n" : "\n";
    }
    out += pad + "]";
    return;
  }
  out += v.dump();
}

}  // namespace

std::string pretty_json(const json& value) {
  std::string out;
  write_pretty(value, 0, out);
  return out + "\n";
}

}  // namespace ibsph
