// Renormalisation tensors B_i (paper eq. 5) and Bh_i (eq. 7, as written in docs/method.md §4.2),
// with the singular / ill-conditioned fallbacks of §3.2 and §4.3. See renormalisation.hpp for the
// formulas, the flags and the thresholds.
#include "kernels/renormalisation.hpp"
#include "kernels/renormalisation_solve.hpp"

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
  detail::TensorSolveParams solve;

  template <class T>
  struct Acc {
    T xi, yi;
    detail::TensorSums<T> s;
  };

  template <class T>
  Acc<T> start(int32_t i) const {
    return Acc<T>{detail::load<T>(g.x + i), detail::load<T>(g.y + i), detail::TensorSums<T>::zero()};
  }

  template <class T, class J>
  void pair(Acc<T>& a, const J& j) const {
    const auto p = detail::pair_geometry(g, a.xi, a.yi, j);
    a.s.add(p, p.w * p.inv_r2);
  }

  template <class T>
  void finish(const Acc<T>& a, int32_t i) const {
    const auto t = detail::solve_tensors(a.s, solve);
    detail::store(bxx + i, t.bxx);
    detail::store(bxy + i, t.bxy);
    detail::store(byy + i, t.byy);
    detail::store(bhxx + i, t.bhxx);
    detail::store(bhxy + i, t.bhxy);
    detail::store(bhyy + i, t.bhyy);
    detail::store_flags(flags + i, t);
  }
};

}  // namespace

void renormalisation(const PairContext& ctx, const RenormalisationOut& out, BlockRange range,
                     const RenormalisationParams& params, LoopKind loop) {
  const RenormalisationPass pass{detail::Geometry(ctx), out.b.xx.data(),  out.b.xy.data(),  out.b.yy.data(),
                                 out.bh.xx.data(),      out.bh.xy.data(), out.bh.yy.data(), out.flags.data(),
                                 detail::TensorSolveParams::from(params)};
  detail::run_blocks(pass, ctx.blocks, range, loop);
}

namespace {
template <class Q>
void pack_records(const PairContext& ctx, std::span<const Q> q, std::span<double> records, BlockRange range) {
  const int32_t begin = range.begin * block_lanes, end = range.end * block_lanes;
  for (int32_t i = begin; i < end; ++i) {
    double* r = records.data() + 4 * std::size_t(i);
    r[0] = ctx.x[std::size_t(i)];
    r[1] = ctx.y[std::size_t(i)];
    r[2] = ctx.volume[std::size_t(i)];
    r[3] = double(q[std::size_t(i)]);
  }
}
}  // namespace

void pack_pair_records(const PairContext& ctx, std::span<const double> q, std::span<double> records, BlockRange range) {
  pack_records(ctx, q, records, range);
}
void pack_pair_records(const PairContext& ctx, std::span<const uint8_t> q, std::span<double> records, BlockRange range) {
  pack_records(ctx, q, records, range);
}

}  // namespace ibsph::kernels
