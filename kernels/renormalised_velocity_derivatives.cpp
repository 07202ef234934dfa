// B, Bh, <grad V> and <lap V> in one pair loop; see the header for why this is exact.
#include "kernels/renormalised_velocity_derivatives.hpp"

#include "kernels/renormalisation_solve.hpp"

#include <algorithm>
#include <limits>

namespace ibsph::kernels {

namespace {


struct RenormalisedVelocityDerivativesPass {
  detail::Geometry g;
  const double* vx;
  const double* vy;
  double *bxx, *bxy, *byy, *bhxx, *bhxy, *bhyy;
  uint8_t* flags;
  double *dvx_dx, *dvx_dy, *dvy_dx, *dvy_dy;
  double *lap_vx, *lap_vy;
  detail::TensorSolveParams solve;
  double min_r2_below;  // track min r^2 over the pairs j != i with r^2 < this (eq. 29's dx_min)

  // A particle's pair loop runs in three sweeps over each chunk of up to `chunk_rows` rows: the
  // first computes the pair geometry and the 7 omega F tensor sums (A, T2) and keeps, per row,
  // what the other sums need (r_ij, omega F, omega F / r^2, u_j - u_i) in a buffer that stays in
  // L1; the second adds the 9 omega F / r^2 tensor sums (T1, Q) from it, the third the 10
  // velocity sums. Each sum still runs over the rows in order, with the same arithmetic, so the
  // results are the bits of a one-sweep loop; but each sweep keeps at most 10 accumulators
  // live: the one-sweep loop kept 26 and 4 i-values and spilled (52 of its 183 instructions per
  // row touched the stack with AVX-512), and a sweep of all 16 tensor sums still spilled with
  // AVX2's 16 registers (docs/performance.md, "AVX2").
  static constexpr int chunk_rows = 32;

  template <class T>
  struct RowValues {  // what the second and third sweeps read of a row
    T dx, dy, w, v, dux, duy;
  };
  template <class T>
  struct VelocitySums {
    T gxx, gxy, gyx, gyy;     // s_cb = sum omega F x_b (u_c,j - u_c,i)
    T lxxx, lxxy, lxyy;       // L for V_x: sum omega F x_a x_b (u_i - u_j) / r^2, ab = xx, xy, yy
    T lyxx, lyxy, lyyy;       // L for V_y
  };

  // Lanes i0.. (T wide), over the rows index(0) .. index(rows - 1). With track_min, also the
  // smallest r^2 over the listed pairs j != i below min_r2_below, into `smallest`.
  template <class T, bool track_min, class Index, class NotSelf>
  void particle(int32_t i0, int64_t rows, const Index& index, const NotSelf& not_self, T& smallest) const {
    const T xi = detail::load<T>(g.x + i0), yi = detail::load<T>(g.y + i0);
    const T vxi = detail::load<T>(vx + i0), vyi = detail::load<T>(vy + i0);
    auto s = detail::TensorSums<T>::zero();
    const T z(0.0);
    VelocitySums<T> u{z, z, z, z, z, z, z, z, z, z};
    RowValues<T> buffer[chunk_rows];
    for (int64_t k0 = 0; k0 < rows; k0 += chunk_rows) {
      const int n = int(std::min<int64_t>(chunk_rows, rows - k0));
      for (int k = 0; k < n; ++k) {
        const auto j = index(k0 + k);
        T vxj;  // the record field: v_x
        const auto p = detail::pair_geometry(g, xi, yi, j, vx, vxj);
        const T v = p.w * p.inv_r2;
        s.add_w(p.dx, p.dy, p.w);
        buffer[k] = {p.dx, p.dy, p.w, v, vxj - vxi, j(vy) - vyi};  // u_j - u_i
      }
      for (int k = 0; k < n; ++k) s.add_v(buffer[k].dx, buffer[k].dy, buffer[k].v);
      for (int k = 0; k < n; ++k) {
        const RowValues<T>& r = buffer[k];
        if constexpr (track_min) {
          // r^2 as kernels::min_pair_distance_squared computes it, the padding left out by index.
          // Here rather than in the first sweep, where the extra use of p.r2 changed GCC's FMA
          // contraction of the sums (B, Bh, grad V and lap V then differed by an ulp).
          using detail::select;
          using std::min;
          using xsimd::min;
          const T r2 = r.dx * r.dx + r.dy * r.dy;
          smallest = select(detail::both(not_self(k0 + k), r2 < T(min_r2_below)), min(smallest, r2), smallest);
        }
        const T wdx = r.w * r.dux, wdy = r.w * r.duy;
        u.gxx += wdx * r.dx;
        u.gxy += wdx * r.dy;
        u.gyx += wdy * r.dx;
        u.gyy += wdy * r.dy;
        const T vxx = r.v * r.dx * r.dx, vxy = r.v * r.dx * r.dy, vyy = r.v * r.dy * r.dy;
        u.lxxx -= vxx * r.dux;  // (u_i - u_j) = -(u_j - u_i)
        u.lxxy -= vxy * r.dux;
        u.lxyy -= vyy * r.dux;
        u.lyxx -= vxx * r.duy;
        u.lyxy -= vxy * r.duy;
        u.lyyy -= vyy * r.duy;
      }
    }
    finish(s, u, i0);
  }

  template <class T>
  void finish(const detail::TensorSums<T>& s, const VelocitySums<T>& a, int32_t i) const {
    using detail::store;
    const auto t = detail::solve_tensors(s, solve);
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
    const auto lap = [&](const T& lxx, const T& lxy, const T& lyy, const T& gx, const T& gy) {
      const T txx = lxx - (s.t1xxx * gx + s.t1xxy * gy);
      const T txy = lxy - (s.t1xxy * gx + s.t1xyy * gy);
      const T tyy = lyy - (s.t1xyy * gx + s.t1yyy * gy);
      return T(2.0) * (t.bhxx * txx + T(2.0) * t.bhxy * txy + t.bhyy * tyy);
    };
    store(lap_vx + i, lap(a.lxxx, a.lxxy, a.lxyy, gxx, gxy));
    store(lap_vy + i, lap(a.lyxx, a.lyxy, a.lyyy, gyx, gyy));
  }

  // The block loop of detail::run_blocks (the same blocks, lanes and rows in the same order).
  // Returns the smallest tracked r^2 (infinity if none or not tracked).
  template <bool track_min>
  double run(const NeighbourBlocksView& nb, BlockRange range, LoopKind loop) const {
    constexpr double none = std::numeric_limits<double>::infinity();
    double smallest = none;
    for (int32_t b = range.begin; b < range.end; ++b) {
      const int64_t rows = nb.rows(b);
      if (loop == LoopKind::simd) {
        for (int lane0 = 0; lane0 < block_lanes; lane0 += int(simd_width)) {
          const int32_t i0 = b * block_lanes + lane0;
          batch_d lanes(none);
          // The lanes' column of row 0, captured by value: rows are block_lanes apart, so the
          // index of row k is one add, not a reload of the block offsets through references.
          const int32_t* const column = nb.row(b, 0) + lane0;
          particle<batch_d, track_min>(
              i0, rows, [column](int64_t k) { return detail::load_index(column + k * block_lanes); },
              [column, i0](int64_t k) { return lanes_not_equal(column + k * block_lanes, i0); }, lanes);
          if constexpr (track_min) smallest = std::min(smallest, lanes_min(lanes));
        }
      } else {
        for (int lane = 0; lane < block_lanes; ++lane) {
          const int32_t i = b * block_lanes + lane;
          double one = none;
          particle<double, track_min>(
              i, rows, [&](int64_t k) { return detail::LaneIndex{nb.row(b, k)[lane]}; },
              [&](int64_t k) { return nb.row(b, k)[lane] != i; }, one);
          if constexpr (track_min) smallest = std::min(smallest, one);
        }
      }
    }
    return smallest;
  }
};

}  // namespace

void renormalised_velocity_derivatives(const PairContext& ctx, VectorIn v,
                                       const RenormalisedVelocityDerivativesOut& out, BlockRange range,
                                       const RenormalisationParams& params, LoopKind loop,
                                       double* min_r2_below_support) {
  const RenormalisedVelocityDerivativesPass pass{
      detail::Geometry(ctx),     v.x.data(),                 v.y.data(),
      out.tensors.b.xx.data(),   out.tensors.b.xy.data(),    out.tensors.b.yy.data(),
      out.tensors.bh.xx.data(),  out.tensors.bh.xy.data(),   out.tensors.bh.yy.data(),
      out.tensors.flags.data(),  out.grad_v.dux_dx.data(),   out.grad_v.dux_dy.data(),
      out.grad_v.duy_dx.data(),  out.grad_v.duy_dy.data(),   out.lap_v.x.data(),
      out.lap_v.y.data(),        detail::TensorSolveParams::from(params),
      ctx.kernel.h * ctx.kernel.h};
  if (min_r2_below_support == nullptr) {
    pass.run<false>(ctx.blocks, range, loop);
  } else {
    *min_r2_below_support = pass.run<true>(ctx.blocks, range, loop);
  }
}

}  // namespace ibsph::kernels
