// B, Bh, <grad V> and <lap V> in one pair loop; see the header for why this is exact.
// GCC 12 false positive in its AVX-512 headers (GCC bug 105593), see derivatives.cpp.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ < 13
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include "kernels/renormalised_velocity_derivatives.hpp"

#include "kernels/renormalisation_solve.hpp"

namespace ibsph::kernels {

namespace {

using detail::load;
using detail::store;

struct RenormalisedVelocityDerivativesPass {
  detail::Geometry g;
  const double* vx;
  const double* vy;
  double *bxx, *bxy, *byy, *bhxx, *bhxy, *bhyy;
  uint8_t* flags;
  double *dvx_dx, *dvx_dy, *dvy_dx, *dvy_dy;
  double *lap_vx, *lap_vy;
  detail::TensorSolveParams solve;

  template <class T>
  struct Acc {
    T xi, yi, vxi, vyi;
    detail::TensorSums<T> s;
    T gxx, gxy, gyx, gyy;     // s_cb = sum omega F x_b (u_c,j - u_c,i)
    T lxxx, lxxy, lxyy;       // L for V_x: sum omega F x_a x_b (u_i - u_j) / r^2, ab = xx, xy, yy
    T lyxx, lyxy, lyyy;       // L for V_y
  };
  template <class T>
  Acc<T> start(int32_t i) const {
    const T z(0.0);
    return {load<T>(g.x + i), load<T>(g.y + i), load<T>(vx + i), load<T>(vy + i), detail::TensorSums<T>::zero(),
            z, z, z, z, z, z, z, z, z, z};
  }
  template <class T, class J>
  void pair(Acc<T>& a, const J& j) const {
    T vxj;  // the record field: v_x
    const auto p = detail::pair_geometry(g, a.xi, a.yi, j, vx, vxj);
    const T v = p.w * p.inv_r2;
    a.s.add(p, v);
    const T dux = vxj - a.vxi, duy = j(vy) - a.vyi;  // u_j - u_i
    const T wdx = p.w * dux, wdy = p.w * duy;
    a.gxx += wdx * p.dx;
    a.gxy += wdx * p.dy;
    a.gyx += wdy * p.dx;
    a.gyy += wdy * p.dy;
    const T vxx = v * p.dx * p.dx, vxy = v * p.dx * p.dy, vyy = v * p.dy * p.dy;
    a.lxxx -= vxx * dux;  // (u_i - u_j) = -(u_j - u_i)
    a.lxxy -= vxy * dux;
    a.lxyy -= vyy * dux;
    a.lyxx -= vxx * duy;
    a.lyxy -= vxy * duy;
    a.lyyy -= vyy * duy;
  }
  template <class T>
  void finish(const Acc<T>& a, int32_t i) const {
    const auto t = detail::solve_tensors(a.s, solve);
    store(bxx + i, t.bxx);
    store(bxy + i, t.bxy);
    store(byy + i, t.byy);
    store(bhxx + i, t.bhxx);
    store(bhxy + i, t.bhxy);
    store(bhyy + i, t.bhyy);
    detail::store_flags(flags + i, t);
    // eq. 4: (grad V)_ab = B_ac s_b,c
    const T gxx = t.bxx * a.gxx + t.bxy * a.gxy, gxy = t.bxy * a.gxx + t.byy * a.gxy;  // d vx/dx, d vx/dy
    const T gyx = t.bxx * a.gyx + t.bxy * a.gyy, gyy = t.bxy * a.gyx + t.byy * a.gyy;  // d vy/dx, d vy/dy
    store(dvx_dx + i, gxx);
    store(dvx_dy + i, gxy);
    store(dvy_dx + i, gyx);
    store(dvy_dy + i, gyy);
    // eq. 6: <lap u> = 2 Bh : (L - T1 . g), (T1 . g)_ab = T1_abx g_x + T1_aby g_y.
    const auto& s = a.s;
    const auto lap = [&](const T& lxx, const T& lxy, const T& lyy, const T& gx, const T& gy) {
      const T txx = lxx - (s.t1xxx * gx + s.t1xxy * gy);
      const T txy = lxy - (s.t1xxy * gx + s.t1xyy * gy);
      const T tyy = lyy - (s.t1xyy * gx + s.t1yyy * gy);
      return T(2.0) * (t.bhxx * txx + T(2.0) * t.bhxy * txy + t.bhyy * tyy);
    };
    store(lap_vx + i, lap(a.lxxx, a.lxxy, a.lxyy, gxx, gxy));
    store(lap_vy + i, lap(a.lyxx, a.lyxy, a.lyyy, gyx, gyy));
  }
};

}  // namespace

void renormalised_velocity_derivatives(const PairContext& ctx, VectorIn v,
                                       const RenormalisedVelocityDerivativesOut& out, BlockRange range,
                                       const RenormalisationParams& params, LoopKind loop) {
  const RenormalisedVelocityDerivativesPass pass{
      detail::Geometry(ctx),     v.x.data(),                 v.y.data(),
      out.tensors.b.xx.data(),   out.tensors.b.xy.data(),    out.tensors.b.yy.data(),
      out.tensors.bh.xx.data(),  out.tensors.bh.xy.data(),   out.tensors.bh.yy.data(),
      out.tensors.flags.data(),  out.grad_v.dux_dx.data(),   out.grad_v.dux_dy.data(),
      out.grad_v.duy_dx.data(),  out.grad_v.duy_dy.data(),   out.lap_v.x.data(),
      out.lap_v.y.data(),        detail::TensorSolveParams::from(params)};
  detail::run_blocks(pass, ctx.blocks, range, loop);
}

}  // namespace ibsph::kernels
