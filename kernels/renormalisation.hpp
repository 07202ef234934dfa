#pragma once
// Renormalisation tensors of the consistent SPH operators (paper eqs. 5 and 7; docs/method.md §3,
// §4, fallbacks §3.2, §4.3), and the pieces every operator pass shares (inputs, field views, the
// block pair loop).
//
//   B_i  = -[ sum_j omega_j r_ij (x) grad W_ij ]^-1                               (eq. 5)
//   Bh_i solves Bh_i : M_i = -I, M_abcd = Q_abcd + T1_abg B_gh T2_hcd               (eq. 7)
//        Q  = sum_j omega_j r W' e e e e,   T1 = sum_j omega_j W' e e e,
//        T2 = sum_j omega_j r^2 W' e e e    (r = |r_ij|, e = r_ij / r, W' = dW/dr).
//
// With F = W'/r (kernels/wendland.hpp), grad W = F r_ij, and every sum is a polynomial in the
// components of r_ij with weight omega F (A, T2) or omega F / r^2 (Q, T1):
//   A_ab    = sum omega F x_a x_b,            T2_hcd = sum omega F x_h x_c x_d,
//   T1_abg  = sum omega F x_a x_b x_g / r^2,  Q_abcd = sum omega F x_a x_b x_c x_d / r^2,
// so no square root or division enters the sums except 1/r^2, which is masked to 0 for the
// self/padding pairs (r = 0) branch-free. All four tensors are fully symmetric, so 3 + 4 + 4 + 5
// accumulators per particle.
//
// Eq. 7 for the symmetric unknowns (Bh_xx, Bh_xy, Bh_yy) is a 3x3 linear system per particle,
//   Bh_xx M_xxcd + 2 Bh_xy M_xycd + Bh_yy M_yycd = -delta_cd,   cd in {xx, xy, yy},
// solved in closed form (cofactors). Derivation of M (why the Laplacian is then exact for
// quadratics): for u = u_i + g.(x - x_i) + (1/2) H:(x - x_i)(x - x_i), eq. 4 gives
// <grad u>_i = g + (1/2) B.T2:H; inserting into eq. 6 the sum becomes -(Q + T1.B.T2):H, and
// Bh:M = -I turns it into tr H.
//
// Flags and fallbacks (one uint8 per particle, bits of `renormalisation_flags`):
//   * b_singular: A is singular or ill-conditioned, i.e. the neighbours span fewer than two
//     independent directions: cond_2(A) = l_max / l_min >= b_max_condition, tested without a
//     division as 4 det A <= r (tr A)^2 with r = 4 K / (1 + K)^2 (4 det / tr^2 = 4 k / (1 + k)^2
//     for A's eigenvalues, 1 for an isotropic support, -> 0 when one direction is missing; NaN
//     fails the test). Then B = -(2 / tr A) I, the isotropic tensor with the same trace as the
//     exact -A^-1 on a full support; B = 0 when tr A >= 0 (no neighbour inside the support), so
//     gradients are 0 there.
//   * bh_fallback: the eq. 7 system K is ill-conditioned, kappa_inf = |K|_inf |K^-1|_inf >=
//     bh_max_condition (also when det K = 0 or anything is not finite), or, only if
//     bh_require_positive is set, the solved Bh is not positive definite. Then Bh = b I with
//     b = -2 / M_aacc (the trace of eq. 7; §4.3: a prototype's Taylor-Green blow-up was traced to
//     this system). [choice] M_aacc is capped at Q_aacc / 2 = tr A / 2 (Q_aacc = sum omega F r^2 =
//     tr A < 0): b = -2 / min(M_aacc, tr A / 2), so b is at most twice the uncorrected isotropic
//     value -2 / tr A, and b = 0 only without neighbours. Why: M_aacc = Q_aacc + T1_aag B_gh
//     T2_hcc, and where eq. 7 is ill-conditioned the correction term can cancel Q_aacc: on the
//     outermost row of a cloud -2 / M_aacc was measured up to 240, and M_aacc >= 0 (no
//     positive b at all) in box corners; the cap acts on about 40 % of that row (b then 1.7-6).
//     In the interior and on the rows next to a wall -2 / M_aacc is 0.85-1.4 and the cap was
//     never seen to act, so there this is the uncapped trace fallback (§4.3).
//   * bh_indefinite: diagnostic only, the exact-path Bh is not positive definite (set whether or
//     not bh_require_positive makes it a fallback).
// Neither fallback divides by zero, so it never produces a NaN or an infinity.
// Thresholds (measured by tests/test_operators.cpp and reported there): on jittered lattices
// (+-0.25 dx, volumes +-10 %) kappa_inf is about 5-8 in the interior and on every row but the
// outermost of a cut support (a wall row, a corner, next to a layer of wall particles); on the
// outermost row of a particle cloud (where the wall particles sit) it is about 1e2 to 3e4 and
// the exact-path Bh is indefinite for nearly every particle (eigenvalues down to about -2e4):
// exact for quadratics there, but anti-diffusive for anything else (this matches the finding of
// §7.5 that the one-sided Laplacian at boundary particles was unstable). The default 1e3
// leaves every fluid row next to a wall on the exact path with a margin of about 100 and sends
// the worst outermost-row (and clustered) particles to the isotropic fallback;
// bh_require_positive = true sends every indefinite Bh there too.
#include <cstdint>
#include <span>
#include <type_traits>

// simd.hpp first: neighbour_blocks.hpp uses xsimd::round without including xsimd itself.
#include "kernels/simd.hpp"
#include "kernels/neighbour_blocks.hpp"
#include "kernels/wendland.hpp"

namespace ibsph::kernels {

// Which implementation of a pass runs: the xsimd loop (production) or the plain scalar loop over
// the same blocks in the same order (the tests' reference).
enum class LoopKind : uint8_t { simd, scalar };

// The inputs every pair pass reads.
struct PairContext {
  NeighbourBlocksView blocks;
  PeriodicBox box;
  WendlandQuintic kernel;
  std::span<const double> x, y;    // positions [m], padded arrays
  std::span<const double> volume;  // omega_j = m_j / rho_j [m^2], computed by the caller
  // Optional, for the passes that document a record field q (renormalised_velocity_derivatives:
  // q = v_x; pressure_gradient, pressure_second_derivatives: q = P; fickian_shifting_displacement:
  // q = the particle kind): the same x, y, omega and q
  // packed as 4 doubles per particle (pack_pair_records; any alignment). A pass then reads a
  // neighbour's four values with one load and a transpose instead of four gathers (measured:
  // bench_step). Same values, same arithmetic: the results are the same bits either way.
  std::span<const double> records{};
};

// records[4 i .. 4 i + 3] = (x_i, y_i, omega_i, q_i) for the padded particles of ctx's blocks in
// `range` (records holds 4 entries per padded particle).
void pack_pair_records(const PairContext& ctx, std::span<const double> q, std::span<double> records, BlockRange range);
// The same with an integer field as q (the particle kind of the shifting pass), stored as a double.
void pack_pair_records(const PairContext& ctx, std::span<const uint8_t> q, std::span<double> records, BlockRange range);

// Views of per-particle fields. T = double for outputs, const double for inputs; a mutable view
// converts to the const one.
template <class T>
struct VectorSpans {
  std::span<T> x, y;
  operator VectorSpans<const T>() const requires(!std::is_const_v<T>) { return {x, y}; }
};
template <class T>
struct SymTensorSpans {  // symmetric 2x2 tensor
  std::span<T> xx, xy, yy;
  operator SymTensorSpans<const T>() const requires(!std::is_const_v<T>) { return {xx, xy, yy}; }
};
template <class T>
struct VectorGradientSpans {  // (grad u)_ab = d u_b / d x_a, stored by name
  std::span<T> dux_dx, dux_dy, duy_dx, duy_dy;
  operator VectorGradientSpans<const T>() const requires(!std::is_const_v<T>) {
    return {dux_dx, dux_dy, duy_dx, duy_dy};
  }
};

namespace renormalisation_flags {
inline constexpr uint8_t b_singular = 1;     // B from the isotropic fallback
inline constexpr uint8_t bh_fallback = 2;    // Bh from the isotropic fallback
inline constexpr uint8_t bh_indefinite = 4;  // diagnostic: eq. 7 solution not positive definite
}  // namespace renormalisation_flags

struct RenormalisationParams {
  double b_max_condition = 1e3;      // B fallback when cond_2(A) >= this (A symmetric 2x2)
  double bh_max_condition = 1e3;     // Bh fallback when kappa_inf of the eq. 7 system >= this
  bool bh_require_positive = false;  // also fall back when the eq. 7 Bh is not positive definite
};

struct RenormalisationOut {
  SymTensorSpans<double> b;   // B_i (eq. 5)
  SymTensorSpans<double> bh;  // Bh_i (eq. 7)
  std::span<uint8_t> flags;   // renormalisation_flags bits
};

// B and Bh for the particles of the blocks in `range`.
void renormalisation(const PairContext& ctx, const RenormalisationOut& out, BlockRange range,
                     const RenormalisationParams& params = {}, LoopKind loop = LoopKind::simd);

// ---------------------------------------------------------------------------------------------
// Shared machinery of the operator passes (renormalisation.cpp, derivatives.cpp). Not API.
namespace detail {

using xsimd::select;
inline double select(bool c, double a, double b) { return c ? a : b; }
inline bool both(bool a, bool b) { return a && b; }
inline batch_bool_d both(const batch_bool_d& a, const batch_bool_d& b) { return a & b; }

template <class T>
inline T load(const double* p) {
  if constexpr (std::is_same_v<T, double>) {
    return *p;
  } else {
    return T::load_unaligned(p);
  }
}
inline void store(double* p, double v) { *p = v; }
inline void store(double* p, const batch_d& v) { v.store_unaligned(p); }

// The j index of a pair: one int (scalar loop) or a batch of widened indices (SIMD loop).
struct LaneIndex {
  int32_t j;
  double operator()(const double* base) const { return base[j]; }
  // The four fields of j's pair record (PairContext::records).
  void load_record(const double* records, double& a, double& b, double& c, double& d) const {
    const double* r = records + 4 * std::size_t(j);
    a = r[0];
    b = r[1];
    c = r[2];
    d = r[3];
  }
};
struct BatchIndex {
  const int32_t* row;  // simd_width consecutive int32 indices
  // base[row[l]] for every lane, loaded inline by scalar loads and lane inserts. Measured on the
  // AVX-512 development host (bench_step, whole step at 1.2e5 particles): xsimd 8.1's
  // batch::gather is an out-of-line element-by-element insert (12 % of a step in perf), and the
  // vgatherqpd instruction was slower still for most passes (kernels/simd.hpp); so is vgatherdpd
  // straight from the 32-bit row (first pass 9.8 -> 12.8 ms, pressure gradient 4.3 -> 5.6 ms).
  // Passes that read 4 fields of j use load_record instead (PairContext::records).
  // The four fields of the lanes' pair records (PairContext::records): with AVX-512, 8
  // 32-byte loads and a 4 x 8 transpose (4 lane inserts, 4 unpacks, 4 two-source permutes)
  // instead of 4 gathers of 8 scalar loads and 7 inserts each.
  [[gnu::always_inline]] void load_record(const double* records, batch_d& a, batch_d& b, batch_d& c,
                                          batch_d& d) const {
#if defined(__AVX512F__)
    const auto rec = [&](int l) { return _mm256_loadu_pd(records + 4 * std::size_t(row[l])); };
    const __m512d z0 = _mm512_insertf64x4(_mm512_castpd256_pd512(rec(0)), rec(4), 1);  // a0 b0 c0 d0 a4 b4 c4 d4
    const __m512d z1 = _mm512_insertf64x4(_mm512_castpd256_pd512(rec(1)), rec(5), 1);
    const __m512d z2 = _mm512_insertf64x4(_mm512_castpd256_pd512(rec(2)), rec(6), 1);
    const __m512d z3 = _mm512_insertf64x4(_mm512_castpd256_pd512(rec(3)), rec(7), 1);
    const __m512d t0 = _mm512_unpacklo_pd(z0, z1);  // a0 a1 c0 c1 a4 a5 c4 c5
    const __m512d t1 = _mm512_unpackhi_pd(z0, z1);  // b0 b1 d0 d1 b4 b5 d4 d5
    const __m512d t2 = _mm512_unpacklo_pd(z2, z3);  // a2 a3 c2 c3 a6 a7 c6 c7
    const __m512d t3 = _mm512_unpackhi_pd(z2, z3);  // b2 b3 d2 d3 b6 b7 d6 d7
    const __m512i first = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);   // lanes 0 1 of each pair
    const __m512i second = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
    a = batch_d(_mm512_permutex2var_pd(t0, first, t2));
    c = batch_d(_mm512_permutex2var_pd(t0, second, t2));
    b = batch_d(_mm512_permutex2var_pd(t1, first, t3));
    d = batch_d(_mm512_permutex2var_pd(t1, second, t3));
#elif defined(__AVX__)
    // AVX2 (4 lanes): 4 32-byte loads and a 4 x 4 transpose (4 unpacks, 4 lane permutes)
    // instead of 16 scalar loads and 12 inserts.
    static_assert(simd_width == 4);
    const auto rec = [&](int l) { return _mm256_loadu_pd(records + 4 * std::size_t(row[l])); };
    const __m256d r0 = rec(0), r1 = rec(1), r2 = rec(2), r3 = rec(3);  // a_l b_l c_l d_l
    const __m256d t0 = _mm256_unpacklo_pd(r0, r1);                      // a0 a1 c0 c1
    const __m256d t1 = _mm256_unpackhi_pd(r0, r1);                      // b0 b1 d0 d1
    const __m256d t2 = _mm256_unpacklo_pd(r2, r3);                      // a2 a3 c2 c3
    const __m256d t3 = _mm256_unpackhi_pd(r2, r3);                      // b2 b3 d2 d3
    a = batch_d(_mm256_permute2f128_pd(t0, t2, 0x20));
    c = batch_d(_mm256_permute2f128_pd(t0, t2, 0x31));
    b = batch_d(_mm256_permute2f128_pd(t1, t3, 0x20));
    d = batch_d(_mm256_permute2f128_pd(t1, t3, 0x31));
#else
    alignas(64) double v[4][simd_width];
    for (std::size_t l = 0; l < simd_width; ++l)
      for (std::size_t f = 0; f < 4; ++f) v[f][l] = records[4 * std::size_t(row[l]) + f];
    a = batch_d::load_aligned(v[0]);
    b = batch_d::load_aligned(v[1]);
    c = batch_d::load_aligned(v[2]);
    d = batch_d::load_aligned(v[3]);
#endif
  }
  [[gnu::always_inline]] batch_d operator()(const double* base) const {
#if defined(__AVX512F__)
    {
      static_assert(simd_width == 8);
      const __m128d v01 = _mm_loadh_pd(_mm_load_sd(base + row[0]), base + row[1]);
      const __m128d v23 = _mm_loadh_pd(_mm_load_sd(base + row[2]), base + row[3]);
      const __m128d v45 = _mm_loadh_pd(_mm_load_sd(base + row[4]), base + row[5]);
      const __m128d v67 = _mm_loadh_pd(_mm_load_sd(base + row[6]), base + row[7]);
      const __m256d lo = _mm256_insertf128_pd(_mm256_zextpd128_pd256(v01), v23, 1);
      const __m256d hi = _mm256_insertf128_pd(_mm256_zextpd128_pd256(v45), v67, 1);
      return batch_d(_mm512_insertf64x4(_mm512_zextpd256_pd512(lo), hi, 1));
    }
#elif defined(__AVX__)
    {
      static_assert(simd_width == 4);
      const __m128d v01 = _mm_loadh_pd(_mm_load_sd(base + row[0]), base + row[1]);
      const __m128d v23 = _mm_loadh_pd(_mm_load_sd(base + row[2]), base + row[3]);
      return batch_d(_mm256_insertf128_pd(_mm256_zextpd128_pd256(v01), v23, 1));
    }
#else
    alignas(64) double v[simd_width];
    for (std::size_t l = 0; l < simd_width; ++l) v[l] = base[row[l]];
    return batch_d::load_aligned(v);
#endif
  }
};

// One row of a block: simd_width consecutive int32 indices.
inline BatchIndex load_index(const int32_t* row) { return {row}; }

// Raw pointers of the geometry every pair needs.
struct Geometry {
  const double* x;
  const double* y;
  const double* volume;
  const double* records;  // PairContext::records, or null
  PeriodicBox box;
  WendlandQuintic kernel;
  explicit Geometry(const PairContext& c)
      : x(c.x.data()),
        y(c.y.data()),
        volume(c.volume.data()),
        records(c.records.empty() ? nullptr : c.records.data()),
        box(c.box),
        kernel(c.kernel) {}
};

// r_ij = r_i - r_j (minimum image), r^2, r, 1 / r^2 (0 for the self/padding pairs, r = 0,
// branch-free) and omega_j F(r_ij). A pass that does not use a member leaves its arithmetic to
// dead-code elimination, since everything here is inlined. [measured] The exact vsqrtpd and
// vdivpd are faster here than the AVX-512 estimates refined by Newton steps (vrsqrt14pd +
// 2 steps, 1 / r^2 from its square: first pass 13 %, pressure second derivatives 7 % slower,
// scripts/ab_bench.sh), so the pair passes use them: they are bound by their loads.
template <class T>
struct Pair {
  T dx, dy, r2, r, inv_r2, w;
};
template <class T>
inline Pair<T> pair_from(const Geometry& g, const T& xi, const T& yi, const T& xj, const T& yj, const T& omega_j) {
  using std::sqrt;
  using xsimd::sqrt;
  Pair<T> p;
  p.dx = xi - xj;
  p.dy = yi - yj;
  g.box.minimum_image(p.dx, p.dy);
  p.r2 = p.dx * p.dx + p.dy * p.dy;
  p.r = sqrt(p.r2);
  p.inv_r2 = select(p.r2 > T(0.0), T(1.0) / p.r2, T(0.0));
  p.w = omega_j * g.kernel.derivative_over_r(p.r);
  return p;
}
template <class T, class J>
inline Pair<T> pair_geometry(const Geometry& g, const T& xi, const T& yi, const J& j) {
  return pair_from(g, xi, yi, j(g.x), j(g.y), j(g.volume));
}
// The same and q_j, the pass's record field (PairContext::records): read from the records when
// the context has them (a branch the same for every pair of a pass), else gathered from q.
template <class T, class J, class GatherQ>
inline Pair<T> pair_geometry(const Geometry& g, const T& xi, const T& yi, const J& j, T& qj, GatherQ&& gather_q) {
  if (g.records != nullptr) {
    T xj, yj, omega_j;
    j.load_record(g.records, xj, yj, omega_j, qj);
    return pair_from(g, xi, yi, xj, yj, omega_j);
  }
  qj = gather_q();
  return pair_geometry(g, xi, yi, j);
}
template <class T, class J>
inline Pair<T> pair_geometry(const Geometry& g, const T& xi, const T& yi, const J& j, const double* q, T& qj) {
  return pair_geometry(g, xi, yi, j, qj, [&] { return T(j(q)); });
}

// The block pair loop. A pass provides
//   template <class T> struct Acc;                        i-values and accumulators
//   template <class T> Acc<T> start(int32_t i) const;     load the i-fields of lanes i.. (T wide)
//   template <class T, class J> void pair(Acc<T>&, const J&) const;
//   template <class T> void finish(const Acc<T>&, int32_t i) const;  write the outputs
// SIMD: each SIMD lane is one particle of the block, rows are walked in order and the j-fields
// gathered; with AVX-512 one batch covers the block, with AVX2 two. Scalar: the same rows in the
// same order, one particle at a time, so both give the same sums up to FMA contraction.
template <class Pass>
inline void run_blocks(const Pass& pass, const NeighbourBlocksView& nb, BlockRange range, LoopKind loop) {
  if (loop == LoopKind::simd) {
    for (int32_t b = range.begin; b < range.end; ++b) {
      const int64_t rows = nb.rows(b);
      for (int lane0 = 0; lane0 < block_lanes; lane0 += int(simd_width)) {
        const int32_t i0 = b * block_lanes + lane0;
        auto acc = pass.template start<batch_d>(i0);
        const int32_t* const column = nb.row(b, 0) + lane0;  // rows are block_lanes apart
        for (int64_t k = 0; k < rows; ++k) pass.pair(acc, load_index(column + k * block_lanes));
        pass.finish(acc, i0);
      }
    }
  } else {
    for (int32_t b = range.begin; b < range.end; ++b) {
      const int64_t rows = nb.rows(b);
      for (int lane = 0; lane < block_lanes; ++lane) {
        const int32_t i = b * block_lanes + lane;
        auto acc = pass.template start<double>(i);
        for (int64_t k = 0; k < rows; ++k) pass.pair(acc, LaneIndex{nb.row(b, k)[lane]});
        pass.finish(acc, i);
      }
    }
  }
}

}  // namespace detail
}  // namespace ibsph::kernels
