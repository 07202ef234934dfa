// Immersed-boundary pair passes (eqs. 20-25); formulas in immersed_boundary.hpp. Each pass is a
// struct with start / pair / finish run by run_lists, once with T = batch_d (one SIMD lane per
// target of a block) and once with T = double (the scalar reference loop, same entries in the
// same order).
#include "kernels/immersed_boundary.hpp"

namespace ibsph::kernels {

namespace {

using detail::load;
using detail::store;

// The block loop over a pair list. A pass provides start<T>(i), pair(acc, j, entry, k) with
// `entry` the offset of the lane's (or the batch's first lane's) entry in the list arrays and k
// the row, and finish(acc, i).
template <class Pass>
void run_lists(const Pass& pass, const NeighbourBlocksView& nb, BlockRange range, LoopKind loop) {
  if (loop == LoopKind::simd) {
    for (int32_t b = range.begin; b < range.end; ++b) {
      const int64_t rows = nb.rows(b);
      for (int lane0 = 0; lane0 < block_lanes; lane0 += int(simd_width)) {
        const int32_t i0 = b * block_lanes + lane0;
        auto acc = pass.template start<batch_d>(i0);
        for (int64_t k = 0; k < rows; ++k) {
          const int64_t entry = nb.block_begin[std::size_t(b)] + k * block_lanes + lane0;
          pass.pair(acc, detail::load_index(nb.neighbour.data() + entry), entry, k);
        }
        pass.finish(acc, i0);
      }
    }
  } else {
    for (int32_t b = range.begin; b < range.end; ++b) {
      const int64_t rows = nb.rows(b);
      for (int lane = 0; lane < block_lanes; ++lane) {
        const int32_t i = b * block_lanes + lane;
        auto acc = pass.template start<double>(i);
        for (int64_t k = 0; k < rows; ++k) {
          const int64_t entry = nb.block_begin[std::size_t(b)] + k * block_lanes + lane;
          pass.pair(acc, detail::LaneIndex{nb.neighbour[std::size_t(entry)]}, entry, k);
        }
        pass.finish(acc, i);
      }
    }
  }
}

// The real-entry count of lanes i.. as T (a batch is filled once per block, not per pair).
template <class T>
T load_count(const int32_t* count) {
  if constexpr (std::is_same_v<T, double>) {
    return double(*count);
  } else {
    alignas(64) double c[simd_width];
    for (std::size_t l = 0; l < simd_width; ++l) c[l] = double(count[l]);
    return T::load_aligned(c);
  }
}

struct PairWeightsPass {
  const int32_t* count;
  PeriodicBox box;
  WendlandQuintic kernel;
  const double *tx, *ty, *sx, *sy;
  double* weight;

  template <class T>
  struct Acc {
    T xi, yi, count;
  };
  template <class T>
  Acc<T> start(int32_t i) const {
    return {load<T>(tx + i), load<T>(ty + i), load_count<T>(count + i)};
  }
  template <class T, class J>
  void pair(Acc<T>& a, const J& j, int64_t entry, int64_t k) const {
    using std::sqrt;
    using xsimd::sqrt;
    T dx = a.xi - j(sx), dy = a.yi - j(sy);
    box.minimum_image(dx, dy);
    const T w = kernel.value(sqrt(dx * dx + dy * dy));
    store(weight + entry, detail::select(T(double(k)) < a.count, w, T(0.0)));  // padding: 0
  }
  template <class T>
  void finish(const Acc<T>&, int32_t) const {}
};

struct InterpolatePass {
  const double* weight;
  const double *vx, *vy, *volume, *mass;
  double *out_vx, *out_vy, *inv_shepard, *mass_share;

  template <class T>
  struct Acc {
    T s, svx, svy, sm;
  };
  template <class T>
  Acc<T> start(int32_t) const {
    const T z(0.0);
    return {z, z, z, z};
  }
  template <class T, class J>
  void pair(Acc<T>& a, const J& j, int64_t entry, int64_t) const {
    const T ow = load<T>(weight + entry) * j(volume);  // omega_j W_kj
    a.s += ow;
    a.svx += ow * j(vx);
    a.svy += ow * j(vy);
    a.sm += ow * j(mass);
  }
  template <class T>
  void finish(const Acc<T>& a, int32_t i) const {
    const T inv = detail::select(a.s > T(0.0), T(1.0) / a.s, T(0.0));
    store(out_vx + i, a.svx * inv);
    store(out_vy + i, a.svy * inv);
    store(inv_shepard + i, inv);
    store(mass_share + i, a.sm * inv);
  }
};

struct SpreadPass {
  const double* weight;
  const double *volume, *gx, *gy;
  double *ax, *ay;

  template <class T>
  struct Acc {
    T sx, sy;
  };
  template <class T>
  Acc<T> start(int32_t) const {
    return {T(0.0), T(0.0)};
  }
  template <class T, class J>
  void pair(Acc<T>& a, const J& j, int64_t entry, int64_t) const {
    const T w = load<T>(weight + entry);
    a.sx += w * j(gx);
    a.sy += w * j(gy);
  }
  template <class T>
  void finish(const Acc<T>& a, int32_t i) const {
    const T omega = load<T>(volume + i);
    store(ax + i, omega * a.sx);
    store(ay + i, omega * a.sy);
  }
};

template <class T>
void marker_forces_at(const IbMarkerForcesIn& in, const IbMarkerForcesOut& out, int32_t i) {
  const T dt(in.dt);
  const T fx = (load<T>(in.desired.x.data() + i) - load<T>(in.interpolated.x.data() + i)) / dt;  // eq. 21
  const T fy = (load<T>(in.desired.y.data() + i) - load<T>(in.interpolated.y.data() + i)) / dt;
  const T inv = load<T>(in.inv_shepard.data() + i), mu = load<T>(in.mass_share.data() + i);
  store(out.spread.x.data() + i, fx * inv);
  store(out.spread.y.data() + i, fy * inv);
  store(out.reaction.x.data() + i, -(mu * fx));  // eq. 25
  store(out.reaction.y.data() + i, -(mu * fy));
}

}  // namespace

void ib_pair_weights(const IbPairList& list, const PeriodicBox& box, const WendlandQuintic& kernel, VectorIn target,
                     VectorIn source, std::span<double> weight, BlockRange range, LoopKind loop) {
  const PairWeightsPass pass{list.count.data(), box,           kernel,       target.x.data(), target.y.data(),
                             source.x.data(),   source.y.data(), weight.data()};
  run_lists(pass, list.blocks, range, loop);
}

void ib_interpolate(const IbInterpolateIn& in, const IbInterpolateOut& out, BlockRange range, LoopKind loop) {
  const InterpolatePass pass{in.weight.data(),      in.velocity.x.data(),   in.velocity.y.data(),
                             in.volume.data(),      in.mass.data(),         out.velocity.x.data(),
                             out.velocity.y.data(), out.inv_shepard.data(), out.mass_share.data()};
  run_lists(pass, in.pairs.blocks, range, loop);
}

void ib_marker_forces(const IbMarkerForcesIn& in, const IbMarkerForcesOut& out, int32_t begin, int32_t end,
                      LoopKind loop) {
  int32_t i = begin;
  if (loop == LoopKind::simd) {
    for (; i + int32_t(simd_width) <= end; i += int32_t(simd_width)) marker_forces_at<batch_d>(in, out, i);
  }
  for (; i < end; ++i) marker_forces_at<double>(in, out, i);
}

void ib_spread(const IbSpreadIn& in, VectorOut acceleration, BlockRange range, LoopKind loop) {
  const SpreadPass pass{in.weight.data(), in.volume.data(), in.spread.x.data(), in.spread.y.data(),
                        acceleration.x.data(), acceleration.y.data()};
  run_lists(pass, in.pairs.blocks, range, loop);
}

}  // namespace ibsph::kernels
