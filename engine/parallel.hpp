#pragma once
// The thin threading wrapper every pass runs under: OpenMP threads over chunks of neighbour
// blocks, so a particle's sums are always done by one thread in one order and results do not
// depend on the thread count (nor on which thread takes which chunk).
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "kernels/neighbour_blocks.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace ibsph {

// Below this many blocks (a few thousand particles) a pass runs on one thread: a parallel
// region costs a few microseconds, and on a loaded machine one descheduled thread stalls the
// barrier, which made small cases (the channel tests) ten times slower with two threads.
inline constexpr int32_t min_blocks_per_parallel_pass = 256;

inline int max_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

// Inside a parallel region: this thread's number and the region's thread count (0 and 1 outside).
inline int this_thread() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}
inline int region_threads() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

// Inside a parallel region: this thread's contiguous share [begin, end) of n items (static split).
inline kernels::BlockRange this_threads_share(int32_t n) {
  const int32_t threads = region_threads(), me = this_thread();
  const int32_t chunk = (n + threads - 1) / threads;
  const int32_t begin = std::min(n, me * chunk);
  return {begin, std::min(n, begin + chunk)};
}
// The same for neighbour blocks.
inline kernels::BlockRange this_threads_blocks(int32_t n_blocks) { return this_threads_share(n_blocks); }

// The pair passes split their blocks into chunks of blocks_per_chunk (256 particles). Each
// thread owns a contiguous territory of chunks, about the share of the particles that the
// static particle loops give it (to within a chunk), and works through it from the front; a thread that has
// finished its own takes what is left of the others' (from their fronts), so that a thread the
// (shared, virtual) machine stalls does not hold the other at the pass's closing barrier.
// A chunk's sums are done by one thread in one order whichever thread takes it, so results stay
// the same on any thread count.
// [measured, Couette case, 2 threads, per-chunk timers] With guided chunks the threads took the
// halves of the particle order at random from pass to pass (each did 48-52 % of its chunks in
// either half); a chunk last touched by the other core took 7.1-7.5 us against 5.7 us for one in
// the thread's usual half (4.8 us on 1 thread): its data had to come from the other core's
// cache. Dynamic chunks of 32 blocks, which alternate the threads along the Morton order, were
// 25 % slower than static halves on the falling step.
inline constexpr int32_t blocks_per_chunk = 32;

namespace detail {
// One territory's next unclaimed chunk, on a cache line of its own.
struct alignas(64) ChunkCursor {
  std::atomic<int32_t> next{0};
  int32_t end = 0;
};
// Territories beyond this many threads are not kept: larger teams fall back to guided chunks.
inline constexpr int max_territories = 64;
}  // namespace detail

// fn(range) over [0, n_blocks) in chunks on the threads, as described above; fn must only write
// what belongs to the range's particles.
template <class Fn>
void for_each_block_range(int32_t n_blocks, Fn&& fn) {
  const int32_t chunks = (n_blocks + blocks_per_chunk - 1) / blocks_per_chunk;
  const auto run_chunk = [&](int32_t c) {
    const int32_t begin = c * blocks_per_chunk;
    fn(kernels::BlockRange{begin, std::min(n_blocks, begin + blocks_per_chunk)});
  };
  const int team = max_threads();
  if (n_blocks < min_blocks_per_parallel_pass || team == 1) {
    for (int32_t c = 0; c < chunks; ++c) run_chunk(c);
    return;
  }
  if (team > detail::max_territories) {
#pragma omp parallel for schedule(guided, 1)
    for (int32_t c = 0; c < chunks; ++c) run_chunk(c);
    return;
  }
  // Territory t: chunks [t * chunks / team, (t + 1) * chunks / team). Every chunk is claimed
  // exactly once (one fetch_add per claim), even if the team that runs is smaller than `team`:
  // each thread goes on to the other territories until all are drained.
  std::array<detail::ChunkCursor, detail::max_territories> cursor;
  for (int t = 0; t < team; ++t) {
    cursor[std::size_t(t)].next.store(int32_t(int64_t(chunks) * t / team), std::memory_order_relaxed);
    cursor[std::size_t(t)].end = int32_t(int64_t(chunks) * (t + 1) / team);
  }
#pragma omp parallel num_threads(team)
  {
    const int me = this_thread();
    for (int k = 0; k < team; ++k) {
      auto& territory = cursor[std::size_t((me + k) % team)];
      for (;;) {
        const int32_t c = territory.next.fetch_add(1, std::memory_order_relaxed);
        if (c >= territory.end) break;
        run_chunk(c);
      }
    }
  }
}

// The same threshold for loops over particles.
inline constexpr int32_t min_particles_per_parallel_loop = min_blocks_per_parallel_pass * kernels::block_lanes;

// max(a, b) that is commutative and associative on every input, so a reduction with it gives the
// same bits whatever the thread count and the order of combination: NaN if either is NaN (one
// canonical quiet NaN, whatever the payloads), +0 over -0.
inline double nan_max(double a, double b) {
  if (a != a || b != b) return std::numeric_limits<double>::quiet_NaN();
  if (a == b) return std::signbit(a) ? b : a;
  return a < b ? b : a;
}

// The smallest fn(range) over the chunks of for_each_block_range (infinity if none). A min is
// exact whatever the order, so the result is the same bits on any thread count.
template <class Fn>
double min_over_block_ranges(int32_t n_blocks, Fn&& fn) {
  double result = std::numeric_limits<double>::infinity();
  for_each_block_range(n_blocks, [&](kernels::BlockRange range) {
    const double mine = fn(range);
#pragma omp critical(ibsph_min_over_block_ranges)
    result = std::min(result, mine);
  });
  return result;
}

// The largest value(i) over [0, n) (init if n = 0), NaN if any is NaN, on the threads of the
// particle loops. A largest value of zero is returned as +0. Reductions in the engine are either
// exact like this one (max, min) or sums in a fixed order (ordered_sum below, or serial loops):
// none depends on the thread count. Each thread's share is a SIMD max reduction, with NaNs
// tracked apart (the comparison that vectorises drops them); nan_max, which does not vectorise,
// only combines the threads' results. [measured, perf on the Couette case] The three per-step
// uses took 2.5 % of a step with nan_max in the loop.
template <class Fn>
double parallel_max(int32_t n, double init, Fn&& value) {
  double result = init;
#pragma omp parallel if (n >= min_particles_per_parallel_loop)
  {
    const auto [begin, end] = this_threads_share(n);
    double mine = init;
    bool any_nan = init != init;
#pragma omp simd reduction(max : mine) reduction(|| : any_nan)
    for (int32_t i = begin; i < end; ++i) {
      const double v = value(i);
      any_nan = any_nan || v != v;
      mine = v > mine ? v : mine;
    }
    mine = any_nan ? std::numeric_limits<double>::quiet_NaN() : mine + 0.0;  // -0 + 0 = +0
#pragma omp critical(ibsph_parallel_max)
    result = nan_max(result, mine);
  }
  return result + 0.0;
}

// The sum of value(i) over [0, n), the same bits on any thread count: fixed chunks of
// sum_chunk particles (the split does not depend on the team), each summed in index order on
// whichever thread, then the chunks' sums added in chunk order.
inline constexpr int32_t sum_chunk = 4096;
template <class Fn>
double ordered_sum(int32_t n, Fn&& value) {
  const int32_t chunks = (n + sum_chunk - 1) / sum_chunk;
  std::vector<double> partial(std::size_t(std::max(chunks, 1)), 0.0);
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
  for (int32_t c = 0; c < chunks; ++c) {
    double sum = 0;
    const int32_t end = std::min(n, (c + 1) * sum_chunk);
    for (int32_t i = c * sum_chunk; i < end; ++i) sum += value(i);
    partial[std::size_t(c)] = sum;
  }
  double total = 0;
  for (int32_t c = 0; c < chunks; ++c) total += partial[std::size_t(c)];
  return total;
}

inline void set_threads(int n) {
#ifdef _OPENMP
  if (n > 0) omp_set_num_threads(n);
#else
  (void)n;
#endif
}

}  // namespace ibsph
