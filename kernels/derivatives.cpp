// Consistent first derivatives (paper eq. 4; eq. 9 as the divergence of G; G itself per
// docs/method.md §5.2) and Fatehi-Manzari second derivatives (eqs. 6 and 10), plus the fused
// stage-6 pass. Formulas in derivatives.hpp. Every pass is a struct with start / pair / finish run by
// detail::run_blocks, once with T = batch_d (one SIMD lane per particle of a block) and once with
// T = double (the scalar reference loop).
#include "kernels/derivatives.hpp"

namespace ibsph::kernels {

namespace {

using detail::load;
using detail::store;

// B or Bh of particle(s) i.
struct SymPtrs {
  const double* xx;
  const double* xy;
  const double* yy;
  explicit SymPtrs(SymTensorIn t) : xx(t.xx.data()), xy(t.xy.data()), yy(t.yy.data()) {}
};

// ---- eq. 4, scalar field -----------------------------------------------------------------------
struct GradientPass {
  detail::Geometry g;
  SymPtrs b;
  const double* u;
  double* gx;
  double* gy;

  template <class T>
  struct Acc {
    T xi, yi, ui, sx, sy;
  };
  template <class T>
  Acc<T> start(int32_t i) const {
    return {load<T>(g.x + i), load<T>(g.y + i), load<T>(u + i), T(0.0), T(0.0)};
  }
  template <class T, class J>
  void pair(Acc<T>& a, const J& j) const {
    const auto p = detail::pair_geometry(g, a.xi, a.yi, j);
    const T wd = p.w * (j(u) - a.ui);
    a.sx += wd * p.dx;
    a.sy += wd * p.dy;
  }
  template <class T>
  void finish(const Acc<T>& a, int32_t i) const {
    const T bxx = load<T>(b.xx + i), bxy = load<T>(b.xy + i), byy = load<T>(b.yy + i);
    store(gx + i, bxx * a.sx + bxy * a.sy);
    store(gy + i, bxy * a.sx + byy * a.sy);
  }
};

// ---- eq. 4, vector field -----------------------------------------------------------------------
struct VectorGradientPass {
  detail::Geometry g;
  SymPtrs b;
  const double* ux;
  const double* uy;
  double* dux_dx;
  double* dux_dy;
  double* duy_dx;
  double* duy_dy;

  template <class T>
  struct Acc {
    T xi, yi, uxi, uyi;
    T sxx, sxy, syx, syy;  // s_cb = sum omega F x_b (u_c,j - u_c,i)
  };
  template <class T>
  Acc<T> start(int32_t i) const {
    const T z(0.0);
    return {load<T>(g.x + i), load<T>(g.y + i), load<T>(ux + i), load<T>(uy + i), z, z, z, z};
  }
  template <class T, class J>
  void pair(Acc<T>& a, const J& j) const {
    const auto p = detail::pair_geometry(g, a.xi, a.yi, j);
    const T wdx = p.w * (j(ux) - a.uxi);
    const T wdy = p.w * (j(uy) - a.uyi);
    a.sxx += wdx * p.dx;
    a.sxy += wdx * p.dy;
    a.syx += wdy * p.dx;
    a.syy += wdy * p.dy;
  }
  template <class T>
  void finish(const Acc<T>& a, int32_t i) const {
    const T bxx = load<T>(b.xx + i), bxy = load<T>(b.xy + i), byy = load<T>(b.yy + i);
    store(dux_dx + i, bxx * a.sxx + bxy * a.sxy);
    store(dux_dy + i, bxy * a.sxx + byy * a.sxy);
    store(duy_dx + i, bxx * a.syx + bxy * a.syy);
    store(duy_dy + i, bxy * a.syx + byy * a.syy);
  }
};

// ---- trace of eq. 4 (eq. 9 when u = G) ---------------------------------------------------------
// div = B_ab s_ba with s_cb as above = Bxx s_xx + Bxy (s_xy + s_yx) + Byy s_yy.
template <class T>
struct DivergenceSums {
  T sxx, cross, syy;
};
template <class T>
inline void accumulate_divergence(DivergenceSums<T>& s, const detail::Pair<T>& p, const T& dux, const T& duy) {
  const T wdx = p.w * dux;
  const T wdy = p.w * duy;
  s.sxx += wdx * p.dx;
  s.cross += wdx * p.dy + wdy * p.dx;
  s.syy += wdy * p.dy;
}
template <class T>
inline T divergence_of(const DivergenceSums<T>& s, const T& bxx, const T& bxy, const T& byy) {
  return bxx * s.sxx + bxy * s.cross + byy * s.syy;
}

struct DivergencePass {
  detail::Geometry g;
  SymPtrs b;
  const double* ux;
  const double* uy;
  double* div;

  template <class T>
  struct Acc {
    T xi, yi, uxi, uyi;
    DivergenceSums<T> s;
  };
  template <class T>
  Acc<T> start(int32_t i) const {
    const T z(0.0);
    return {load<T>(g.x + i), load<T>(g.y + i), load<T>(ux + i), load<T>(uy + i), {z, z, z}};
  }
  template <class T, class J>
  void pair(Acc<T>& a, const J& j) const {
    const auto p = detail::pair_geometry(g, a.xi, a.yi, j);
    accumulate_divergence(a.s, p, j(ux) - a.uxi, j(uy) - a.uyi);
  }
  template <class T>
  void finish(const Acc<T>& a, int32_t i) const {
    store(div + i, divergence_of(a.s, load<T>(b.xx + i), load<T>(b.xy + i), load<T>(b.yy + i)));
  }
};

// ---- G = <grad P / rho> (docs/method.md §5.2) --------------------------------------------------
struct PressureGradientPass {
  detail::Geometry g;
  SymPtrs b;
  const double* p;
  const double* rho;
  double* gx;
  double* gy;

  template <class T>
  struct Acc {
    T xi, yi, pi, rhoi, sx, sy;
  };
  template <class T>
  Acc<T> start(int32_t i) const {
    return {load<T>(g.x + i), load<T>(g.y + i), load<T>(p + i), load<T>(rho + i), T(0.0), T(0.0)};
  }
  template <class T, class J>
  void pair(Acc<T>& a, const J& j) const {
    T pj;  // the record field: P
    const auto q = detail::pair_geometry(g, a.xi, a.yi, j, p, pj);
    // (P_j - P_i) / rhobar_ij = 2 (P_j - P_i) / (rho_i + rho_j)
    const T wd = q.w * T(2.0) * (pj - a.pi) / (a.rhoi + j(rho));
    a.sx += wd * q.dx;
    a.sy += wd * q.dy;
  }
  template <class T>
  void finish(const Acc<T>& a, int32_t i) const {
    const T bxx = load<T>(b.xx + i), bxy = load<T>(b.xy + i), byy = load<T>(b.yy + i);
    store(gx + i, bxx * a.sx + bxy * a.sy);
    store(gy + i, bxy * a.sx + byy * a.sy);
  }
};

// ---- eq. 6 / eq. 10 building block -------------------------------------------------------------
// t_ab += omega F x_a x_b / r^2 * (du - r . grad_i); <lap> = 2 Bh : t.
template <class T>
struct LaplacianSums {
  T xx, xy, yy;
};
template <class T>
inline void accumulate_laplacian(LaplacianSums<T>& t, const detail::Pair<T>& p, const T& v, const T& du,
                                 const T& gxi, const T& gyi) {
  const T s = v * (du - p.dx * gxi - p.dy * gyi);
  const T sx = s * p.dx;
  t.xx += sx * p.dx;
  t.xy += sx * p.dy;
  t.yy += s * p.dy * p.dy;
}
template <class T>
inline T laplacian_of(const LaplacianSums<T>& t, const T& bhxx, const T& bhxy, const T& bhyy) {
  return T(2.0) * (bhxx * t.xx + T(2.0) * bhxy * t.xy + bhyy * t.yy);
}

struct LaplacianPass {
  detail::Geometry g;
  SymPtrs bh;
  const double* u;
  const double* ugx;
  const double* ugy;
  double* lap;

  template <class T>
  struct Acc {
    T xi, yi, ui, gxi, gyi;
    LaplacianSums<T> t;
  };
  template <class T>
  Acc<T> start(int32_t i) const {
    const T z(0.0);
    return {load<T>(g.x + i), load<T>(g.y + i), load<T>(u + i), load<T>(ugx + i), load<T>(ugy + i), {z, z, z}};
  }
  template <class T, class J>
  void pair(Acc<T>& a, const J& j) const {
    const auto p = detail::pair_geometry(g, a.xi, a.yi, j);
    const T v = p.w * p.inv_r2;
    accumulate_laplacian(a.t, p, v, a.ui - j(u), a.gxi, a.gyi);
  }
  template <class T>
  void finish(const Acc<T>& a, int32_t i) const {
    store(lap + i, laplacian_of(a.t, load<T>(bh.xx + i), load<T>(bh.xy + i), load<T>(bh.yy + i)));
  }
};

struct VectorLaplacianPass {
  detail::Geometry g;
  SymPtrs bh;
  const double* ux;
  const double* uy;
  const double* dux_dx;
  const double* dux_dy;
  const double* duy_dx;
  const double* duy_dy;
  double* lap_x;
  double* lap_y;

  template <class T>
  struct Acc {
    T xi, yi, uxi, uyi, gxx, gxy, gyx, gyy;
    LaplacianSums<T> tx, ty;
  };
  template <class T>
  Acc<T> start(int32_t i) const {
    const T z(0.0);
    return {load<T>(g.x + i),      load<T>(g.y + i),      load<T>(ux + i),     load<T>(uy + i),
            load<T>(dux_dx + i),   load<T>(dux_dy + i),   load<T>(duy_dx + i), load<T>(duy_dy + i),
            {z, z, z},             {z, z, z}};
  }
  template <class T, class J>
  void pair(Acc<T>& a, const J& j) const {
    const auto p = detail::pair_geometry(g, a.xi, a.yi, j);
    const T v = p.w * p.inv_r2;
    accumulate_laplacian(a.tx, p, v, a.uxi - j(ux), a.gxx, a.gxy);
    accumulate_laplacian(a.ty, p, v, a.uyi - j(uy), a.gyx, a.gyy);
  }
  template <class T>
  void finish(const Acc<T>& a, int32_t i) const {
    const T bxx = load<T>(bh.xx + i), bxy = load<T>(bh.xy + i), byy = load<T>(bh.yy + i);
    store(lap_x + i, laplacian_of(a.tx, bxx, bxy, byy));
    store(lap_y + i, laplacian_of(a.ty, bxx, bxy, byy));
  }
};

struct PressureLaplacianPass {
  detail::Geometry g;
  SymPtrs bh;
  const double* p;
  const double* rho;
  const double* gx;
  const double* gy;
  double* out;

  template <class T>
  struct Acc {
    T xi, yi, pi, rhoi, gxi, gyi;
    LaplacianSums<T> t;
  };
  template <class T>
  Acc<T> start(int32_t i) const {
    const T z(0.0);
    return {load<T>(g.x + i), load<T>(g.y + i), load<T>(p + i), load<T>(rho + i),
            load<T>(gx + i),  load<T>(gy + i),  {z, z, z}};
  }
  template <class T, class J>
  void pair(Acc<T>& a, const J& j) const {
    const auto q = detail::pair_geometry(g, a.xi, a.yi, j);
    const T v = q.w * q.inv_r2;
    const T du = T(2.0) * (a.pi - j(p)) / (a.rhoi + j(rho));  // (P_i - P_j) / rhobar_ij
    accumulate_laplacian(a.t, q, v, du, a.gxi, a.gyi);
  }
  template <class T>
  void finish(const Acc<T>& a, int32_t i) const {
    store(out + i, laplacian_of(a.t, load<T>(bh.xx + i), load<T>(bh.xy + i), load<T>(bh.yy + i)));
  }
};

// ---- stage 6 fused: <lap V>, <div grad P/rho>, <div G> -----------------------------------------
struct SecondDerivativesPass {
  detail::Geometry g;
  SymPtrs b, bh;
  const double* vx;
  const double* vy;
  const double* dvx_dx;
  const double* dvx_dy;
  const double* dvy_dx;
  const double* dvy_dy;
  const double* p;
  const double* rho;
  const double* gx;
  const double* gy;
  double* lap_vx;
  double* lap_vy;
  double* lap_p;
  double* div_g;

  template <class T>
  struct Acc {
    T xi, yi, vxi, vyi, gvxx, gvxy, gvyx, gvyy, pi, rhoi, gxi, gyi;
    LaplacianSums<T> tvx, tvy, tp;
    DivergenceSums<T> sg;
  };
  template <class T>
  Acc<T> start(int32_t i) const {
    const T z(0.0);
    return {load<T>(g.x + i),    load<T>(g.y + i),    load<T>(vx + i),     load<T>(vy + i),
            load<T>(dvx_dx + i), load<T>(dvx_dy + i), load<T>(dvy_dx + i), load<T>(dvy_dy + i),
            load<T>(p + i),      load<T>(rho + i),    load<T>(gx + i),     load<T>(gy + i),
            {z, z, z},           {z, z, z},           {z, z, z},           {z, z, z}};
  }
  template <class T, class J>
  void pair(Acc<T>& a, const J& j) const {
    const auto q = detail::pair_geometry(g, a.xi, a.yi, j);
    const T v = q.w * q.inv_r2;
    accumulate_laplacian(a.tvx, q, v, a.vxi - j(vx), a.gvxx, a.gvxy);
    accumulate_laplacian(a.tvy, q, v, a.vyi - j(vy), a.gvyx, a.gvyy);
    const T du = T(2.0) * (a.pi - j(p)) / (a.rhoi + j(rho));
    accumulate_laplacian(a.tp, q, v, du, a.gxi, a.gyi);
    accumulate_divergence(a.sg, q, j(gx) - a.gxi, j(gy) - a.gyi);
  }
  template <class T>
  void finish(const Acc<T>& a, int32_t i) const {
    const T bhxx = load<T>(bh.xx + i), bhxy = load<T>(bh.xy + i), bhyy = load<T>(bh.yy + i);
    store(lap_vx + i, laplacian_of(a.tvx, bhxx, bhxy, bhyy));
    store(lap_vy + i, laplacian_of(a.tvy, bhxx, bhxy, bhyy));
    store(lap_p + i, laplacian_of(a.tp, bhxx, bhxy, bhyy));
    store(div_g + i, divergence_of(a.sg, load<T>(b.xx + i), load<T>(b.xy + i), load<T>(b.yy + i)));
  }
};

// ---- eqs. 10 and 9 fused: <div grad P/rho>, <div G> (the pressure terms of eq. 8) ---------------
struct PressureSecondDerivativesPass {
  detail::Geometry g;
  SymPtrs b, bh;
  const double* p;
  const double* rho;
  const double* gx;
  const double* gy;
  double* lap_p;
  double* div_g;

  template <class T>
  struct Acc {
    T xi, yi, pi, rhoi, gxi, gyi;
    LaplacianSums<T> tp;
    DivergenceSums<T> sg;
  };
  template <class T>
  Acc<T> start(int32_t i) const {
    const T z(0.0);
    return {load<T>(g.x + i), load<T>(g.y + i), load<T>(p + i), load<T>(rho + i),
            load<T>(gx + i),  load<T>(gy + i),  {z, z, z},      {z, z, z}};
  }
  template <class T, class J>
  void pair(Acc<T>& a, const J& j) const {
    T pj;  // the record field: P
    const auto q = detail::pair_geometry(g, a.xi, a.yi, j, p, pj);
    const T v = q.w * q.inv_r2;
    const T gxj = j(gx), gyj = j(gy);
    const T du = T(2.0) * (a.pi - pj) / (a.rhoi + j(rho));  // (P_i - P_j) / rhobar_ij
    accumulate_laplacian(a.tp, q, v, du, a.gxi, a.gyi);
    accumulate_divergence(a.sg, q, gxj - a.gxi, gyj - a.gyi);
  }
  template <class T>
  void finish(const Acc<T>& a, int32_t i) const {
    store(lap_p + i, laplacian_of(a.tp, load<T>(bh.xx + i), load<T>(bh.xy + i), load<T>(bh.yy + i)));
    store(div_g + i, divergence_of(a.sg, load<T>(b.xx + i), load<T>(b.xy + i), load<T>(b.yy + i)));
  }
};

}  // namespace

void pressure_second_derivatives(const PairContext& ctx, SymTensorIn b, SymTensorIn bh, PressureIn pr, VectorIn g,
                                 ScalarOut div_grad_p_over_rho, ScalarOut div_g, BlockRange range, LoopKind loop) {
  const PressureSecondDerivativesPass pass{detail::Geometry(ctx), SymPtrs(b),     SymPtrs(bh),
                                           pr.p.data(),           pr.rho.data(), g.x.data(),
                                           g.y.data(),            div_grad_p_over_rho.data(), div_g.data()};
  detail::run_blocks(pass, ctx.blocks, range, loop);
}

void gradient(const PairContext& ctx, SymTensorIn b, ScalarIn u, VectorOut grad_u, BlockRange range, LoopKind loop) {
  const GradientPass pass{detail::Geometry(ctx), SymPtrs(b), u.data(), grad_u.x.data(), grad_u.y.data()};
  detail::run_blocks(pass, ctx.blocks, range, loop);
}

void vector_gradient(const PairContext& ctx, SymTensorIn b, VectorIn u, VectorGradientOut grad_u, BlockRange range,
                     LoopKind loop) {
  const VectorGradientPass pass{detail::Geometry(ctx), SymPtrs(b),         u.x.data(),
                                u.y.data(),            grad_u.dux_dx.data(), grad_u.dux_dy.data(),
                                grad_u.duy_dx.data(),  grad_u.duy_dy.data()};
  detail::run_blocks(pass, ctx.blocks, range, loop);
}

void divergence(const PairContext& ctx, SymTensorIn b, VectorIn u, ScalarOut div_u, BlockRange range,
                LoopKind loop) {
  const DivergencePass pass{detail::Geometry(ctx), SymPtrs(b), u.x.data(), u.y.data(), div_u.data()};
  detail::run_blocks(pass, ctx.blocks, range, loop);
}

void pressure_gradient(const PairContext& ctx, SymTensorIn b, PressureIn pr, VectorOut g, BlockRange range,
                       LoopKind loop) {
  const PressureGradientPass pass{detail::Geometry(ctx), SymPtrs(b), pr.p.data(), pr.rho.data(), g.x.data(),
                                  g.y.data()};
  detail::run_blocks(pass, ctx.blocks, range, loop);
}

void laplacian(const PairContext& ctx, SymTensorIn bh, ScalarIn u, VectorIn grad_u, ScalarOut lap_u,
               BlockRange range, LoopKind loop) {
  const LaplacianPass pass{detail::Geometry(ctx), SymPtrs(bh),  u.data(),
                           grad_u.x.data(),       grad_u.y.data(), lap_u.data()};
  detail::run_blocks(pass, ctx.blocks, range, loop);
}

void vector_laplacian(const PairContext& ctx, SymTensorIn bh, VectorIn u, VectorGradientIn grad_u,
                      VectorOut lap_u, BlockRange range, LoopKind loop) {
  const VectorLaplacianPass pass{detail::Geometry(ctx), SymPtrs(bh),          u.x.data(),
                                 u.y.data(),            grad_u.dux_dx.data(), grad_u.dux_dy.data(),
                                 grad_u.duy_dx.data(),  grad_u.duy_dy.data(), lap_u.x.data(),
                                 lap_u.y.data()};
  detail::run_blocks(pass, ctx.blocks, range, loop);
}

void pressure_laplacian(const PairContext& ctx, SymTensorIn bh, PressureIn pr, VectorIn g, ScalarOut out,
                        BlockRange range, LoopKind loop) {
  const PressureLaplacianPass pass{detail::Geometry(ctx), SymPtrs(bh), pr.p.data(), pr.rho.data(),
                                   g.x.data(),            g.y.data(),  out.data()};
  detail::run_blocks(pass, ctx.blocks, range, loop);
}

void second_derivatives_fused(const PairContext& ctx, const SecondDerivativesIn& in, const SecondDerivativesOut& out,
                              BlockRange range, LoopKind loop) {
  const SecondDerivativesPass pass{detail::Geometry(ctx),
                                   SymPtrs(in.b),
                                   SymPtrs(in.bh),
                                   in.v.x.data(),
                                   in.v.y.data(),
                                   in.grad_v.dux_dx.data(),
                                   in.grad_v.dux_dy.data(),
                                   in.grad_v.duy_dx.data(),
                                   in.grad_v.duy_dy.data(),
                                   in.pr.p.data(),
                                   in.pr.rho.data(),
                                   in.g.x.data(),
                                   in.g.y.data(),
                                   out.lap_v.x.data(),
                                   out.lap_v.y.data(),
                                   out.div_grad_p_over_rho.data(),
                                   out.div_g.data()};
  detail::run_blocks(pass, ctx.blocks, range, loop);
}

}  // namespace ibsph::kernels
