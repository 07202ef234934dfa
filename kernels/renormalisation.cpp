// Renormalisation tensors B_i (paper eq. 5) and Bh_i (eq. 7, as written in DESIGN 3.3), with the
// singular / ill-conditioned fallbacks of DESIGN 3.12. See renormalisation.hpp for the
// formulas, the flags and the thresholds.
// GCC 12 false positive in its own AVX-512 headers (_mm512_undefined_* self-initialisation,
// GCC bug 105593, fixed in GCC 13) fires on every inlined xsimd AVX-512 call.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ < 13
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "kernels/renormalisation.hpp"

#include <cmath>

namespace ibsph::kernels {

namespace {

using detail::select;

struct RenormalisationPass {
  detail::Geometry g;
  double* bxx;
  double* bxy;
  double* byy;
  double* bhxx;
  double* bhxy;
  double* bhyy;
  uint8_t* flags;
  double b_min_det_ratio;  // 4 K / (1 + K)^2 for K = b_max_condition
  double bh_max_condition;
  bool bh_require_positive;

  template <class T>
  struct Acc {
    T xi, yi;
    T axx, axy, ayy;                // A = sum omega F x_a x_b
    T t2xxx, t2xxy, t2xyy, t2yyy;   // T2 = sum omega F x_a x_b x_c
    T t1xxx, t1xxy, t1xyy, t1yyy;   // T1 = sum omega F x_a x_b x_c / r^2
    T qxxxx, qxxxy, qxxyy, qxyyy, qyyyy;  // Q = sum omega F x_a x_b x_c x_d / r^2
  };

  template <class T>
  Acc<T> start(int32_t i) const {
    const T z(0.0);
    return Acc<T>{detail::load<T>(g.x + i), detail::load<T>(g.y + i), z, z, z, z, z, z, z, z, z, z, z, z, z, z, z, z};
  }

  template <class T, class J>
  void pair(Acc<T>& a, const J& j) const {
    const auto p = detail::pair_geometry(g, a.xi, a.yi, j);
    const T v = p.w * detail::inv_r2_masked(p.r2);
    const T xx = p.dx * p.dx, xy = p.dx * p.dy, yy = p.dy * p.dy;
    const T wxx = p.w * xx, wxy = p.w * xy, wyy = p.w * yy;
    a.axx += wxx;
    a.axy += wxy;
    a.ayy += wyy;
    a.t2xxx += wxx * p.dx;
    a.t2xxy += wxx * p.dy;
    a.t2xyy += wyy * p.dx;
    a.t2yyy += wyy * p.dy;
    const T vxx = v * xx, vxy = v * xy, vyy = v * yy;
    a.t1xxx += vxx * p.dx;
    a.t1xxy += vxx * p.dy;
    a.t1xyy += vyy * p.dx;
    a.t1yyy += vyy * p.dy;
    a.qxxxx += vxx * xx;
    a.qxxxy += vxx * xy;
    a.qxxyy += vxx * yy;
    a.qxyyy += vxy * yy;
    a.qyyyy += vyy * yy;
  }

  static uint8_t flag_bits(bool b_ok, bool bh_ok, bool indefinite) {
    return uint8_t((b_ok ? 0 : renormalisation_flags::b_singular) | (bh_ok ? 0 : renormalisation_flags::bh_fallback) |
                   (indefinite ? renormalisation_flags::bh_indefinite : 0));
  }

  template <class T>
  void finish(const Acc<T>& a, int32_t i) const {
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
    const auto b_ok = T(4.0) * det_a > T(b_min_det_ratio) * tr_a * tr_a;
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
    const T norm_k = max(max(abs(k00) + abs(k01) + abs(k02), abs(k10) + abs(k11) + abs(k12)),
                         abs(k20) + abs(k21) + abs(k22));
    const T norm_adj = max(max(abs(j00) + abs(j01) + abs(j02), abs(j10) + abs(j11) + abs(j12)),
                           abs(j20) + abs(j21) + abs(j22));
    // kappa_inf = |K| |adj K| / |det K| < max, written without the division (false for NaN).
    const auto well_posed = norm_k * norm_adj < T(bh_max_condition) * abs(det_k);
    const T inv_det_k = one / select(well_posed, det_k, one);
    const T sol_xx = -(j00 + j02) * inv_det_k, sol_xy = -(j10 + j12) * inv_det_k, sol_yy = -(j20 + j22) * inv_det_k;
    const auto positive = detail::both(sol_xx > zero, sol_xx * sol_yy - sol_xy * sol_xy > zero);
    const auto bh_ok = bh_require_positive ? detail::both(well_posed, positive) : well_posed;
    const auto indefinite = detail::both(well_posed, !positive);
    // Fallback b = -2 / M_aacc, with M_aacc capped at Q_aacc / 2 = tr A / 2 (see the header).
    const T m_aacc = min(m_xx_xx + m_xx_yy + m_yy_xx + m_yy_yy, T(0.5) * tr_a);
    const T iso_bh = select(m_aacc < zero, -two / select(m_aacc < zero, m_aacc, -one), zero);
    const T bh_xx = select(bh_ok, sol_xx, iso_bh);
    const T bh_xy = select(bh_ok, sol_xy, zero);
    const T bh_yy = select(bh_ok, sol_yy, iso_bh);

    detail::store(bxx + i, b_xx);
    detail::store(bxy + i, b_xy);
    detail::store(byy + i, b_yy);
    detail::store(bhxx + i, bh_xx);
    detail::store(bhxy + i, bh_xy);
    detail::store(bhyy + i, bh_yy);
    if constexpr (std::is_same_v<T, double>) {
      flags[i] = flag_bits(b_ok, bh_ok, indefinite);
    } else {
      alignas(64) bool b_good[simd_width];
      alignas(64) bool bh_good[simd_width];
      alignas(64) bool bh_indef[simd_width];
      b_ok.store_aligned(b_good);
      bh_ok.store_aligned(bh_good);
      indefinite.store_aligned(bh_indef);
      for (std::size_t l = 0; l < simd_width; ++l) flags[i + int32_t(l)] = flag_bits(b_good[l], bh_good[l], bh_indef[l]);
    }
  }
};

}  // namespace

void renormalisation(const PairContext& ctx, const RenormalisationOut& out, BlockRange range,
                     const RenormalisationParams& params, LoopKind loop) {
  const RenormalisationPass pass{detail::Geometry(ctx), out.b.xx.data(),  out.b.xy.data(),  out.b.yy.data(),
                                 out.bh.xx.data(),      out.bh.xy.data(), out.bh.yy.data(), out.flags.data(),
                                 4 / (params.b_max_condition + 2 + 1 / params.b_max_condition),
                                 params.bh_max_condition,
                                 params.bh_require_positive};
  detail::run_blocks(pass, ctx.blocks, range, loop);
}

}  // namespace ibsph::kernels
