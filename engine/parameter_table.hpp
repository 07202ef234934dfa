#pragma once
// Parameters described once: key, unit, type, rule, whether required, meaning, and which member
// of a C++ struct holds the value. A table of these rows is all that the case reader, the
// validation, the scenario binaries' flags, run.json and the checkpoint's case identity need to
// know about a parameter: each is generated from the rows (engine/fluid_parameters.hpp,
// engine/case_schema.hpp). A row's default is the member's value in a default-constructed struct,
// so the struct's member initialiser is the one place a default is written.
//
// Keys may be dotted ("fluid.density_kg_m3"): the value sits in nested objects of the case file.
// Key names carry the SI unit of the value ("_m", "_kg_m3", "_Pa_s"; lengths counted in particle
// spacings end in "_dx0"); dimensionless values carry none.
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/vec2.hpp"

namespace ibsph {

// Case files keep their keys in the order written (a case reads top to bottom), and so does what
// the engine writes.
using json = nlohmann::ordered_json;

// A value that breaks a rule, named by the path of its key in the case ("bodies[0].density_kg_m3",
// "numerics.dx0_m"). `value` is the value as text, `rule` what it must satisfy.
class ParameterError : public std::invalid_argument {
 public:
  ParameterError(std::string path, std::string value, std::string rule)
      : std::invalid_argument(path + " = " + value + ": " + rule),
        path_(std::move(path)),
        value_(std::move(value)),
        rule_(std::move(rule)) {}
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const std::string& value() const { return value_; }
  [[nodiscard]] const std::string& rule() const { return rule_; }

 private:
  std::string path_, value_, rule_;
};

// Text of a number as messages show it (6 significant digits, like the scenario flags always did).
std::string format_number(double v);
// Text of a JSON value as messages show it: numbers as format_number, the rest as JSON.
std::string format_value(const json& v);

// What a number must satisfy. Every rule also requires a finite value.
struct Rule {
  enum class Kind : uint8_t { finite, positive, non_negative, open_interval, at_least };
  Kind kind = Kind::finite;
  double low = 0, high = 0;

  // Empty if v satisfies the rule; otherwise the rule as a sentence ("must be positive and finite").
  [[nodiscard]] std::string violation(double v) const;
  [[nodiscard]] std::string text() const;  // "finite", "> 0", "in (0, 1)", ">= 1"
};
inline constexpr Rule finite{Rule::Kind::finite};
inline constexpr Rule positive{Rule::Kind::positive};
inline constexpr Rule non_negative{Rule::Kind::non_negative};
constexpr Rule open_interval(double low, double high) { return {Rule::Kind::open_interval, low, high}; }
constexpr Rule at_least(double low) { return {Rule::Kind::at_least, low, 0}; }

// A closed range [min, max] of one coordinate (JSON [min, max]).
struct Interval {
  double min = 0, max = 0;
  [[nodiscard]] double length() const { return max - min; }
};

enum class ValueType : uint8_t { real, integer, boolean, vec2, interval, choice, text, numbers, points };
[[nodiscard]] std::string_view type_name(ValueType t);  // "number", "integer", "true or false", ...

// Names of an enum's values, in the order of the enum: found by ADL as `choice_names(E{})`.
template <class E>
concept NamedEnum = std::is_enum_v<E> && requires(E e) {
  { choice_names(e) } -> std::convertible_to<std::span<const std::string_view>>;
};

template <class S>
struct Parameter {
  std::string_view key;   // dotted path below the object the table describes
  std::string_view unit;  // "m", "kg/m^3", "dx0", "" (dimensionless)
  ValueType type = ValueType::real;
  Rule rule;               // for numbers; each component of a vec2
  bool required = false;   // no default: the case must give it
  std::string_view doc;    // what it is, one line
  std::string_view default_note;  // when the default is derived rather than a value: how
  json (*get)(const S&) = nullptr;
  void (*set)(S&, const json&) = nullptr;  // the value already checked by check_value()
  std::span<const std::string_view> choices{};  // ValueType::choice: the allowed names

  // The default: the member's value in S{}.
  [[nodiscard]] json default_value() const { return get(S{}); }
};

// What is wrong with a value: the rule it breaks (empty: nothing), and for a pair the component
// at fault (0 or 1; -1: the value as a whole).
struct Violation {
  std::string rule;
  int component = -1;
  explicit operator bool() const { return !rule.empty(); }
};
// Whether `v` has the parameter's type and satisfies its rule.
template <class S>
Violation check_value(const Parameter<S>& p, const json& v);
// Throws ParameterError for `v` at `path` (a pair's component as path[k]) if it breaks the row.
template <class S>
void require_valid(const Parameter<S>& p, const json& v, const std::string& path);

// ---- building rows ------------------------------------------------------------------------------

// s.*M0.*M1... : a member, or a member of a member.
template <auto First, auto... Rest, class S>
constexpr auto& member_of(S& s) {
  if constexpr (sizeof...(Rest) == 0) {
    return s.*First;
  } else {
    return member_of<Rest...>(s.*First);
  }
}

namespace detail {
template <class T>
constexpr ValueType value_type_of() {
  if constexpr (std::is_same_v<T, double>) return ValueType::real;
  else if constexpr (std::is_same_v<T, int>) return ValueType::integer;
  else if constexpr (std::is_same_v<T, bool>) return ValueType::boolean;
  else if constexpr (std::is_same_v<T, Vec2>) return ValueType::vec2;
  else if constexpr (std::is_same_v<T, Interval>) return ValueType::interval;
  else if constexpr (std::is_same_v<T, std::string>) return ValueType::text;
  else if constexpr (std::is_same_v<T, std::vector<double>>) return ValueType::numbers;
  else if constexpr (std::is_same_v<T, std::vector<Vec2>>) return ValueType::points;
  else {
    static_assert(NamedEnum<T>, "a parameter is a double, int, bool, Vec2, Interval, string or an enum with choice_names()");
    return ValueType::choice;
  }
}

template <class T>
json to_json(const T& v) {
  if constexpr (std::is_same_v<T, Vec2>) {
    return json::array({v.x, v.y});
  } else if constexpr (std::is_same_v<T, Interval>) {
    return json::array({v.min, v.max});
  } else if constexpr (std::is_same_v<T, std::vector<Vec2>>) {
    json out = json::array();
    for (const auto& p : v) out.push_back(json::array({p.x, p.y}));
    return out;
  } else if constexpr (std::is_enum_v<T>) {
    return std::string(choice_names(v)[std::size_t(v)]);
  } else {
    return v;
  }
}

template <class T>
void from_json(const json& j, T& out) {
  if constexpr (std::is_same_v<T, Vec2>) {
    out = {j[0].get<double>(), j[1].get<double>()};
  } else if constexpr (std::is_same_v<T, Interval>) {
    out = {j[0].get<double>(), j[1].get<double>()};
  } else if constexpr (std::is_same_v<T, std::vector<Vec2>>) {
    out.clear();
    for (const auto& p : j) out.push_back({p[0].get<double>(), p[1].get<double>()});
  } else if constexpr (std::is_enum_v<T>) {
    const auto names = choice_names(out);
    const auto name = j.get<std::string>();
    for (std::size_t k = 0; k < names.size(); ++k)
      if (names[k] == name) out = static_cast<T>(k);
  } else {
    out = j.get<T>();
  }
}
}  // namespace detail

// A row for the member s.*Members... of S. Example:
//   parameter<FluidParameters, &FluidParameters::rho0>("fluid.density_kg_m3", "kg/m^3", positive,
//                                                     "reference density of the fluid")
// `required`: a case file must give it (the C++ default stays for API users).
template <class S, auto... Members>
Parameter<S> parameter(std::string_view key, std::string_view unit, Rule rule, std::string_view doc,
                       bool required = false, std::string_view default_note = {}) {
  using T = std::remove_cvref_t<decltype(member_of<Members...>(std::declval<S&>()))>;
  Parameter<S> p;
  p.key = key;
  p.unit = unit;
  p.type = detail::value_type_of<T>();
  p.rule = rule;
  p.required = required;
  p.doc = doc;
  p.default_note = default_note;
  p.get = [](const S& s) -> json { return detail::to_json(member_of<Members...>(s)); };
  p.set = [](S& s, const json& j) { detail::from_json(j, member_of<Members...>(s)); };
  if constexpr (std::is_enum_v<T>) p.choices = choice_names(T{});
  return p;
}

// ---- using a table ------------------------------------------------------------------------------

// The value at a dotted key below `object`, or nullptr when some part of the path is absent.
const json* find_dotted(const json& object, std::string_view dotted_key);
// Sets the value at a dotted key, creating the objects on the way.
void set_dotted(json& object, std::string_view dotted_key, json value);

// JSON text indented by two spaces, with arrays of numbers, names and booleans on one line
// ("position_m": [0.01, 0.04]), for case files and run.json that people read.
std::string pretty_json(const json& value);

// Throws ParameterError (path = prefix + key) for the first member of `s` that breaks its rule.
template <class S>
void validate(const std::vector<Parameter<S>>& table, const S& s, std::string_view prefix = "") {
  for (const auto& p : table) require_valid(p, p.get(s), std::string(prefix) + std::string(p.key));
}

// Every member as a (dotted key, value) pair in table order, numbers as they are, booleans as
// 0/1, choices as their index, vectors as two entries key.x, key.y: the identity of a case for a
// checkpoint, compared bit for bit.
template <class S>
void append_numbers(const std::vector<Parameter<S>>& table, const S& s, std::string_view prefix,
                    std::vector<std::pair<std::string, double>>& out);

// The members as a JSON object with dotted keys expanded into nested objects.
template <class S>
json to_json(const std::vector<Parameter<S>>& table, const S& s) {
  json out = json::object();
  for (const auto& p : table) set_dotted(out, p.key, p.get(s));
  return out;
}

// ---- template definitions -----------------------------------------------------------------------

std::string check_number(ValueType type, const Rule& rule, const json& v);

template <class S>
Violation check_value(const Parameter<S>& p, const json& v) {
  switch (p.type) {
    case ValueType::boolean:
      return {v.is_boolean() ? "" : "must be true or false"};
    case ValueType::text:
      return {v.is_string() ? "" : "must be a string"};
    case ValueType::numbers:
    case ValueType::points: {
      const bool points = p.type == ValueType::points;
      if (!v.is_array() || v.empty()) return {points ? "must be a non-empty list of [x, y]" : "must be a non-empty list of numbers"};
      for (std::size_t k = 0; k < v.size(); ++k) {
        const json& e = v[k];
        if (points && (!e.is_array() || e.size() != 2 || !e[0].is_number() || !e[1].is_number())) {
          return {"entry " + std::to_string(k) + " must be a pair of numbers [x, y]"};
        }
        if (!points && !e.is_number()) return {"entry " + std::to_string(k) + " must be a number"};
        for (const json& x : points ? e : json::array({e})) {
          if (std::string broken = p.rule.violation(x.get<double>()); !broken.empty()) {
            return {"entry " + std::to_string(k) + " " + broken};
          }
        }
      }
      return {};
    }
    case ValueType::choice: {
      std::string list;
      for (const auto& c : p.choices) list += (list.empty() ? "" : ", ") + std::string(c);
      if (!v.is_string()) return {"must be one of " + list};
      for (const auto& c : p.choices)
        if (v.get<std::string>() == c) return {};
      return {"unknown value; must be one of " + list};
    }
    case ValueType::vec2:
    case ValueType::interval: {
      const bool vec = p.type == ValueType::vec2;
      if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
        return {vec ? "must be a pair of numbers [x, y]" : "must be a pair of numbers [min, max]"};
      }
      for (int k = 0; k < 2; ++k) {
        if (std::string broken = p.rule.violation(v[std::size_t(k)].get<double>()); !broken.empty()) return {broken, k};
      }
      if (!vec && !(v[0].get<double>() < v[1].get<double>())) {
        return {"must be greater than the minimum " + format_number(v[0].get<double>()), 1};
      }
      return {};
    }
    default:
      return {check_number(p.type, p.rule, v)};
  }
}

template <class S>
void require_valid(const Parameter<S>& p, const json& v, const std::string& path) {
  const Violation bad = check_value(p, v);
  if (!bad) return;
  if (bad.component >= 0) {
    throw ParameterError(path + "[" + std::to_string(bad.component) + "]", format_value(v[std::size_t(bad.component)]),
                         bad.rule);
  }
  throw ParameterError(path, format_value(v), bad.rule);
}

template <class S>
void append_numbers(const std::vector<Parameter<S>>& table, const S& s, std::string_view prefix,
                    std::vector<std::pair<std::string, double>>& out) {
  for (const auto& p : table) {
    const std::string key = std::string(prefix) + std::string(p.key);
    const json v = p.get(s);
    switch (p.type) {
      case ValueType::vec2:
        out.emplace_back(key + ".x", v[0].get<double>());
        out.emplace_back(key + ".y", v[1].get<double>());
        break;
      case ValueType::interval:
        out.emplace_back(key + ".min", v[0].get<double>());
        out.emplace_back(key + ".max", v[1].get<double>());
        break;
      case ValueType::text:
        break;  // names and descriptions do not identify the physics
      case ValueType::numbers:
      case ValueType::points: {
        int k = 0;
        for (const json& e : v) {
          if (e.is_array()) {
            out.emplace_back(key + "[" + std::to_string(k) + "].x", e[0].get<double>());
            out.emplace_back(key + "[" + std::to_string(k) + "].y", e[1].get<double>());
          } else {
            out.emplace_back(key + "[" + std::to_string(k) + "]", e.get<double>());
          }
          ++k;
        }
        break;
      }
      case ValueType::boolean:
        out.emplace_back(key, v.get<bool>() ? 1.0 : 0.0);
        break;
      case ValueType::choice: {
        double index = -1;
        for (std::size_t k = 0; k < p.choices.size(); ++k)
          if (p.choices[k] == v.get<std::string>()) index = double(k);
        out.emplace_back(key, index);
        break;
      }
      default:
        out.emplace_back(key, v.get<double>());
    }
  }
}

}  // namespace ibsph
