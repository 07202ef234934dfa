#pragma once
// The per-particle sums of the renormalisation tensors and their solve (eqs. 5 and 7, with the
// fallbacks of docs/method.md §3.2 and §4.3), shared by the renormalisation pass and the fused
// first pass of the stage pipeline. Formulas, flags and thresholds are documented in
// renormalisation.hpp.
#include <cmath>
#include <type_traits>

#include "kernels/renormalisation.hpp"

namespace ibsph::kernels::detail {

struct TensorSolveParams {
  double b_min_det_ratio;  // 4 K / (1 + K)^2 for K = b_max_condition
  double bh_max_condition;
  bool bh_require_positive;
  static TensorSolveParams from(const RenormalisationParams& p) {
    return {4 / (p.b_max_condition + 2 + 1 / p.b_max_condition), p.bh_max_condition, p.bh_require_positive};
  }
};

// A = sum omega F x_a x_b, T2 = sum omega F x_a x_b x_c, T1 = sum omega F x_a x_b x_c / r^2,
// Q = sum omega F x_a x_b x_c x_d / r^2 (all fully symmetric).
template <class T>
struct TensorSums {
  T axx, axy, ayy;
  T t2xxx, t2xxy, t2xyy, t2yyy;
  T t1xxx, t1xxy, t1xyy, t1yyy;
  T qxxxx, qxxxy, qxxyy, qxyyy, qyyyy;

  static TensorSums zero() {
    const T z(0.0);
    return {z, z, z, z, z, z, z, z, z, z, z, z, z, z, z, z};
  }
  // The sums in two halves: the omega F sums (A, T2) and the omega F / r^2 sums (T1, Q), so that
  // a pair loop can run them in separate sweeps and neither keeps all 16 accumulators live (AVX2
  // has 16 registers).
  void add_w(const T& dx, const T& dy, const T& w) {
    const T xx = dx * dx, xy = dx * dy, yy = dy * dy;
    const T wxx = w * xx, wxy = w * xy, wyy = w * yy;
    axx += wxx;
    axy += wxy;
    ayy += wyy;
    t2xxx += wxx * dx;
    t2xxy += wxx * dy;
    t2xyy += wyy * dx;
    t2yyy += wyy * dy;
  }
  void add_v(const T& dx, const T& dy, const T& v) {
    const T xx = dx * dx, xy = dx * dy, yy = dy * dy;
    const T vxx = v * xx, vxy = v * xy, vyy = v * yy;
    t1xxx += vxx * dx;
    t1xxy += vxx * dy;
    t1xyy += vyy * dx;
    t1yyy += vyy * dy;
    qxxxx += vxx * xx;
    qxxxy += vxx * xy;
    qxxyy += vxx * yy;
    qxyyy += vxy * yy;
    qyyyy += vyy * yy;
  }
  // p.w = omega_j F(r_ij); v = p.w / r^2 (0 for the self pair).
  void add(const Pair<T>& p, const T& v) {
    add_w(p.dx, p.dy, p.w);
    add_v(p.dx, p.dy, v);
  }
};

template <class T>
struct SolvedTensors {
  T bxx, bxy, byy, bhxx, bhxy, bhyy;
  decltype(T() > T()) b_ok, bh_ok, indefinite;
};

template <class T>
inline SolvedTensors<T> solve_tensors(const TensorSums<T>& a, const TensorSolveParams& prm) {
  using std::abs;
  using std::max;
  using std::min;
  using xsimd::abs;
  using xsimd::max;
  using xsimd::min;
  const T zero(0.0), one(1.0), two(2.0);

  // B = -A^-1, or the isotropic fallback -(2 / tr A) I.
  const T det_a = a.axx * a.ayy - a.axy * a.axy;
  const T tr_a = a.axx + a.ayy;
  const auto b_ok = T(4.0) * det_a > T(prm.b_min_det_ratio) * tr_a * tr_a;
  const T inv_det_a = one / select(b_ok, det_a, one);
  const T iso_b = select(tr_a < zero, -two / select(tr_a < zero, tr_a, -one), zero);
  const T b_xx = select(b_ok, -a.ayy * inv_det_a, iso_b);
  const T b_xy = select(b_ok, a.axy * inv_det_a, zero);
  const T b_yy = select(b_ok, -a.axx * inv_det_a, iso_b);

  // C_ab,h = T1_abg B_gh for ab in {xx, xy, yy} (T1 fully symmetric).
  const T c_xx_x = a.t1xxx * b_xx + a.t1xxy * b_xy, c_xx_y = a.t1xxx * b_xy + a.t1xxy * b_yy;
  const T c_xy_x = a.t1xxy * b_xx + a.t1xyy * b_xy, c_xy_y = a.t1xxy * b_xy + a.t1xyy * b_yy;
  const T c_yy_x = a.t1xyy * b_xx + a.t1yyy * b_xy, c_yy_y = a.t1xyy * b_xy + a.t1yyy * b_yy;
  // M_ab,cd = Q_abcd + C_ab,x T2_x,cd + C_ab,y T2_y,cd, with T2_x,(xx,xy,yy) = (xxx, xxy, xyy)
  // and T2_y,(xx,xy,yy) = (xxy, xyy, yyy); Q_xx,yy = Q_xy,xy = qxxyy.
  const T m_xx_xx = a.qxxxx + c_xx_x * a.t2xxx + c_xx_y * a.t2xxy;
  const T m_xx_xy = a.qxxxy + c_xx_x * a.t2xxy + c_xx_y * a.t2xyy;
  const T m_xx_yy = a.qxxyy + c_xx_x * a.t2xyy + c_xx_y * a.t2yyy;
  const T m_xy_xx = a.qxxxy + c_xy_x * a.t2xxx + c_xy_y * a.t2xxy;
  const T m_xy_xy = a.qxxyy + c_xy_x * a.t2xxy + c_xy_y * a.t2xyy;
  const T m_xy_yy = a.qxyyy + c_xy_x * a.t2xyy + c_xy_y * a.t2yyy;
  const T m_yy_xx = a.qxxyy + c_yy_x * a.t2xxx + c_yy_y * a.t2xxy;
  const T m_yy_xy = a.qxyyy + c_yy_x * a.t2xxy + c_yy_y * a.t2xyy;
  const T m_yy_yy = a.qyyyy + c_yy_x * a.t2xyy + c_yy_y * a.t2yyy;

  // K u = rhs, rows cd = xx, xy, yy; columns Bh_xx, Bh_xy, Bh_yy; rhs = (-1, 0, -1).
  const T k00 = m_xx_xx, k01 = two * m_xy_xx, k02 = m_yy_xx;
  const T k10 = m_xx_xy, k11 = two * m_xy_xy, k12 = m_yy_xy;
  const T k20 = m_xx_yy, k21 = two * m_xy_yy, k22 = m_yy_yy;
  // adj(K) = cofactor matrix transposed.
  const T j00 = k11 * k22 - k12 * k21, j01 = k02 * k21 - k01 * k22, j02 = k01 * k12 - k02 * k11;
  const T j10 = k12 * k20 - k10 * k22, j11 = k00 * k22 - k02 * k20, j12 = k02 * k10 - k00 * k12;
  const T j20 = k10 * k21 - k11 * k20, j21 = k01 * k20 - k00 * k21, j22 = k00 * k11 - k01 * k10;
  const T det_k = k00 * j00 + k01 * j10 + k02 * j20;
  const T norm_k =
      max(max(abs(k00) + abs(k01) + abs(k02), abs(k10) + abs(k11) + abs(k12)), abs(k20) + abs(k21) + abs(k22));
  const T norm_adj =
      max(max(abs(j00) + abs(j01) + abs(j02), abs(j10) + abs(j11) + abs(j12)), abs(j20) + abs(j21) + abs(j22));
  // kappa_inf = |K| |adj K| / |det K| < max, written without the division (false for NaN).
  const auto well_posed = norm_k * norm_adj < T(prm.bh_max_condition) * abs(det_k);
  const T inv_det_k = one / select(well_posed, det_k, one);
  const T sol_xx = -(j00 + j02) * inv_det_k, sol_xy = -(j10 + j12) * inv_det_k, sol_yy = -(j20 + j22) * inv_det_k;
  const auto positive = both(sol_xx > zero, sol_xx * sol_yy - sol_xy * sol_xy > zero);
  const auto bh_ok = prm.bh_require_positive ? both(well_posed, positive) : well_posed;
  const auto indefinite = both(well_posed, !positive);
  // Fallback b = -2 / M_aacc, with M_aacc capped at Q_aacc / 2 = tr A / 2 (see the header).
  const T m_aacc = min(m_xx_xx + m_xx_yy + m_yy_xx + m_yy_yy, T(0.5) * tr_a);
  const T iso_bh = select(m_aacc < zero, -two / select(m_aacc < zero, m_aacc, -one), zero);
  return {b_xx,
          b_xy,
          b_yy,
          select(bh_ok, sol_xx, iso_bh),
          select(bh_ok, sol_xy, zero),
          select(bh_ok, sol_yy, iso_bh),
          b_ok,
          bh_ok,
          indefinite};
}

inline uint8_t flag_bits(bool b_ok, bool bh_ok, bool indefinite) {
  return uint8_t((b_ok ? 0 : renormalisation_flags::b_singular) | (bh_ok ? 0 : renormalisation_flags::bh_fallback) |
                 (indefinite ? renormalisation_flags::bh_indefinite : 0));
}

template <class T>
inline void store_flags(uint8_t* flags, const SolvedTensors<T>& t) {
  if constexpr (std::is_same_v<T, double>) {
    *flags = flag_bits(t.b_ok, t.bh_ok, t.indefinite);
  } else {
    alignas(64) bool b_good[simd_width];
    alignas(64) bool bh_good[simd_width];
    alignas(64) bool bh_indef[simd_width];
    t.b_ok.store_aligned(b_good);
    t.bh_ok.store_aligned(bh_good);
    t.indefinite.store_aligned(bh_indef);
    for (std::size_t l = 0; l < simd_width; ++l) flags[l] = flag_bits(b_good[l], bh_good[l], bh_indef[l]);
  }
}

}  // namespace ibsph::kernels::detail
