#include "engine/rigid_body.hpp"

#include <algorithm>
#include <utility>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace ibsph {

namespace {

// The row k with table_t[k] <= t < table_t[k + 1] (clamped), and the weight of row k + 1.
std::pair<std::size_t, double> table_segment(const std::vector<double>& t_table, double t) {
  if (t <= t_table.front()) return {0, 0.0};
  if (t >= t_table.back()) return {t_table.size() - 1, 0.0};
  const auto it = std::upper_bound(t_table.begin(), t_table.end(), t);
  const std::size_t k = std::size_t(it - t_table.begin()) - 1;
  return {k, (t - t_table[k]) / (t_table[k + 1] - t_table[k])};
}

template <class T>
T table_value(const std::vector<double>& t_table, const std::vector<T>& values, double t) {
  const auto [k, w] = table_segment(t_table, t);
  if (w == 0) return values[k];
  return (1 - w) * values[k] + w * values[k + 1];
}

// The integral of the piecewise-linear table from 0 to t (the value before the first row held
// from 0, after the last held on).
template <class T>
T table_integral(const std::vector<double>& t_table, const std::vector<T>& values, double t) {
  T sum{};
  double from = 0;
  const auto add = [&](double a, double b, T va, T vb) { sum += (0.5 * (b - a)) * (va + vb); };
  if (t_table.front() > 0) {
    const double until = std::min(t, t_table.front());
    add(0, until, values.front(), values.front());
    from = until;
  }
  for (std::size_t k = 0; k + 1 < t_table.size() && from < t; ++k) {
    const double a = std::max(from, t_table[k]), b = std::min(t, t_table[k + 1]);
    if (b <= a) continue;
    add(a, b, table_value(t_table, values, a), table_value(t_table, values, b));
    from = b;
  }
  if (t > std::max(from, t_table.back())) add(std::max(from, t_table.back()), t, values.back(), values.back());
  return sum;
}

}  // namespace

Vec2 PrescribedMotion::velocity(double t) const {
  switch (kind) {
    case Kind::sinusoidal: return velocity_mean + std::sin(2 * std::numbers::pi * frequency * t + phase) * velocity_amplitude;
    case Kind::table: return table_value(table_t, table_velocity, t);
    default: return {};
  }
}

double PrescribedMotion::angular_velocity(double t) const {
  switch (kind) {
    case Kind::sinusoidal: return angular_mean + angular_amplitude * std::sin(2 * std::numbers::pi * frequency * t + phase);
    case Kind::table: return table_value(table_t, table_angular_velocity, t);
    default: return 0;
  }
}

Vec2 PrescribedMotion::acceleration(double t) const {
  if (kind == Kind::sinusoidal) {
    const double w = 2 * std::numbers::pi * frequency;
    return (w * std::cos(w * t + phase)) * velocity_amplitude;
  }
  if (kind == Kind::table) {
    const auto [k, weight] = table_segment(table_t, t);
    if (k + 1 >= table_t.size() || t < table_t.front()) return {};
    (void)weight;
    return (1.0 / (table_t[k + 1] - table_t[k])) * (table_velocity[k + 1] - table_velocity[k]);
  }
  return {};
}

double PrescribedMotion::angular_acceleration(double t) const {
  if (kind == Kind::sinusoidal) {
    const double w = 2 * std::numbers::pi * frequency;
    return angular_amplitude * w * std::cos(w * t + phase);
  }
  if (kind == Kind::table) {
    const auto [k, weight] = table_segment(table_t, t);
    if (k + 1 >= table_t.size() || t < table_t.front()) return 0;
    (void)weight;
    return (table_angular_velocity[k + 1] - table_angular_velocity[k]) / (table_t[k + 1] - table_t[k]);
  }
  return 0;
}

Vec2 PrescribedMotion::displacement(double t) const {
  if (kind == Kind::sinusoidal) {
    const double w = 2 * std::numbers::pi * frequency;
    return t * velocity_mean + ((std::cos(phase) - std::cos(w * t + phase)) / w) * velocity_amplitude;
  }
  if (kind == Kind::table) return table_integral(table_t, table_velocity, t);
  return {};
}

double PrescribedMotion::rotation(double t) const {
  if (kind == Kind::sinusoidal) {
    const double w = 2 * std::numbers::pi * frequency;
    return angular_mean * t + angular_amplitude * (std::cos(phase) - std::cos(w * t + phase)) / w;
  }
  if (kind == Kind::table) return table_integral(table_t, table_angular_velocity, t);
  return 0;
}


}  // namespace ibsph
