#pragma once
// Wendland quintic (C2) kernel in 2D, docs/method.md §2: support radius h = 2.6 dx0, q = r / h,
//   W(r) = (7 / (pi h^2)) (1 - q)^4 (1 + 4 q),   W'(r) = dW/dr = -(140 / (pi h^3)) q (1 - q)^3.
// Passes use F(r) = W'(r) / r = -(140 / (pi h^4)) (1 - q)^3, so that grad_i W_ij = F r_ij needs
// no division by r and stays finite (and exact) at r = 0. (1 - q) is clamped at 0, so W, W' and
// F vanish at and beyond the support without a branch.
#include <numbers>

#include <xsimd/xsimd.hpp>

namespace ibsph::kernels {

inline constexpr double support_over_spacing = 2.6;  // the paper's cut-off h / dx0 (section 6)

struct WendlandQuintic {
  double h = 1.0;
  double inv_h = 1.0;
  double w_norm = 0.0;  // 7 / (pi h^2)
  double f_norm = 0.0;  // -140 / (pi h^4)

  explicit WendlandQuintic(double support_radius)
      : h(support_radius),
        inv_h(1.0 / support_radius),
        w_norm(7.0 / (std::numbers::pi * support_radius * support_radius)),
        f_norm(-140.0 / (std::numbers::pi * support_radius * support_radius * support_radius * support_radius)) {}

  static WendlandQuintic for_spacing(double dx0) { return WendlandQuintic(support_over_spacing * dx0); }

  template <class T>
  T one_minus_q(T r) const {
    using std::max;
    using xsimd::max;
    return max(T(1.0) - r * T(inv_h), T(0.0));
  }
  template <class T>
  T value(T r) const {  // W(r)
    const T s = one_minus_q(r);
    const T s2 = s * s;
    return T(w_norm) * s2 * s2 * (T(1.0) + T(4.0) * r * T(inv_h));
  }
  template <class T>
  T derivative(T r) const {  // W'(r)
    const T s = one_minus_q(r);
    return T(f_norm) * r * s * s * s;
  }
  template <class T>
  T derivative_over_r(T r) const {  // F(r) = W'(r) / r
    const T s = one_minus_q(r);
    return T(f_norm) * s * s * s;
  }
};

}  // namespace ibsph::kernels
