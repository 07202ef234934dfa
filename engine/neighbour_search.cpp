#include "engine/neighbour_search.hpp"

#include <algorithm>
#include <bit>
#include <limits>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "engine/morton.hpp"
#include "engine/parallel.hpp"
#include "kernels/simd.hpp"

namespace ibsph {

namespace {
using kernels::batch_d;
using kernels::lane_bits;
using kernels::simd_width;

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Cells along one direction: in a periodic direction the period must hold a whole number of
// cells no smaller than the radius; otherwise cells of exactly the radius cover the box.
int32_t cells_along(double length, double radius, bool periodic) {
  if (periodic) return static_cast<int32_t>(std::floor(length / radius));
  return std::max<int32_t>(1, static_cast<int32_t>(std::ceil(length / radius)));
}
}  // namespace

NeighbourSearch::NeighbourSearch(const SearchDomain& domain, double radius) : domain_(domain), radius_(radius) {
  const double lx = domain.x_max - domain.x_min;
  const double ly = domain.y_max - domain.y_min;
  if (!(radius > 0) || !std::isfinite(radius)) {
    throw std::invalid_argument("neighbour search: radius must be positive and finite, got " + num(radius));
  }
  if (!(lx > 0) || !(ly > 0) || !std::isfinite(lx) || !std::isfinite(ly)) {
    throw std::invalid_argument("neighbour search: empty or non-finite box [" + num(domain.x_min) + ", " +
                                num(domain.x_max) + "] x [" + num(domain.y_min) + ", " + num(domain.y_max) + "]");
  }
  if (domain.periodic_x && lx < 2 * radius) {
    throw std::invalid_argument("neighbour search: periodic length in x " + num(lx) +
                                " m is shorter than two search radii (" + num(2 * radius) + " m)");
  }
  if (domain.periodic_y && ly < 2 * radius) {
    throw std::invalid_argument("neighbour search: periodic length in y " + num(ly) +
                                " m is shorter than two search radii (" + num(2 * radius) + " m)");
  }
  box_ = kernels::PeriodicBox::make(domain.periodic_x ? lx : 0.0, domain.periodic_y ? ly : 0.0);
  nx_ = cells_along(lx, radius, domain.periodic_x);
  ny_ = cells_along(ly, radius, domain.periodic_y);
  if (int64_t(nx_) * ny_ > (int64_t(1) << 30)) {
    throw std::invalid_argument("neighbour search: " + std::to_string(int64_t(nx_) * ny_) +
                                " cells; the radius is too small for the box");
  }
  // Periodic: cells tile the period exactly (size >= radius). Open: cells of the radius.
  inv_cell_x_ = domain.periodic_x ? nx_ / lx : 1.0 / radius;
  inv_cell_y_ = domain.periodic_y ? ny_ / ly : 1.0 / radius;

  // Rank the cells by Morton code.
  const int32_t n_cells = nx_ * ny_;
  std::vector<uint64_t> code(static_cast<std::size_t>(n_cells));
  for (int32_t cy = 0; cy < ny_; ++cy)
    for (int32_t cx = 0; cx < nx_; ++cx) code[std::size_t(cy * nx_ + cx)] = morton_code(uint32_t(cx), uint32_t(cy));
  std::vector<int32_t> by_code(static_cast<std::size_t>(n_cells));
  std::iota(by_code.begin(), by_code.end(), 0);
  std::sort(by_code.begin(), by_code.end(), [&](int32_t a, int32_t b) { return code[a] < code[b]; });
  rank_of_cell_.assign(std::size_t(n_cells), 0);
  for (int32_t r = 0; r < n_cells; ++r) rank_of_cell_[std::size_t(by_code[r])] = r;

  // Distinct adjacent cells (a periodic direction with 2 cells would otherwise list one twice).
  adjacent_.assign(std::size_t(n_cells), {});
  for (int32_t cy = 0; cy < ny_; ++cy) {
    for (int32_t cx = 0; cx < nx_; ++cx) {
      std::array<int32_t, 9> adj;
      adj.fill(-1);
      int count = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          int32_t ncx = cx + dx, ncy = cy + dy;
          if (domain.periodic_x) ncx = (ncx + nx_) % nx_;
          if (domain.periodic_y) ncy = (ncy + ny_) % ny_;
          if (ncx < 0 || ncx >= nx_ || ncy < 0 || ncy >= ny_) continue;
          const int32_t r = rank_of_cell_[std::size_t(ncy * nx_ + ncx)];
          if (std::find(adj.begin(), adj.begin() + count, r) == adj.begin() + count) adj[std::size_t(count++)] = r;
        }
      }
      // Ascending rank = ascending memory (insertion sort: at most 9 entries).
      for (int a = 1; a < count; ++a)
        for (int b = a; b > 0 && adj[std::size_t(b - 1)] > adj[std::size_t(b)]; --b) std::swap(adj[std::size_t(b - 1)], adj[std::size_t(b)]);
      adjacent_[std::size_t(rank_of_cell_[std::size_t(cy * nx_ + cx)])] = adj;
    }
  }
  cell_begin_.assign(std::size_t(n_cells) + 1, 0);
}

std::pair<int32_t, int32_t> NeighbourSearch::cell_of(double x, double y) const {
  double u = (x - domain_.x_min) * inv_cell_x_;
  double v = (y - domain_.y_min) * inv_cell_y_;
  if (domain_.periodic_x) u -= nx_ * std::floor(u / nx_);
  if (domain_.periodic_y) v -= ny_ * std::floor(v / ny_);
  // Open directions clamp to the edge cells: clamping never separates two particles closer than
  // a cell by more than one cell, so the search stays exact for particles outside the box.
  const auto cx = std::clamp<int64_t>(static_cast<int64_t>(std::floor(u)), 0, nx_ - 1);
  const auto cy = std::clamp<int64_t>(static_cast<int64_t>(std::floor(v)), 0, ny_ - 1);
  constexpr int32_t side = 4;  // sub-cells per cell side; sub_cells_per_cell = side * side
  static_assert(side * side == sub_cells_per_cell);
  const auto sx = std::clamp<int64_t>(static_cast<int64_t>((u - double(cx)) * side), 0, side - 1);
  const auto sy = std::clamp<int64_t>(static_cast<int64_t>((v - double(cy)) * side), 0, side - 1);
  return {rank_of_cell_[std::size_t(cy * nx_ + cx)], int32_t(morton_code(uint32_t(sx), uint32_t(sy)))};
}

void NeighbourSearch::bin(std::span<const double> x, std::span<const double> y, int32_t n, bool order_within_cells) {
  // Order: by cell rank, then (for sorting) by the Morton code of a 4 x 4 sub-cell inside the
  // cell, then by index: the order within a cell then follows space too, while each cell stays
  // one contiguous range.
  const std::size_t n_cells = cell_begin_.size() - 1;
  particle_cell_.resize(std::size_t(n));
  particle_bucket_.resize(std::size_t(n));
  order_.resize(std::size_t(n));
  // The first non-finite position is reported (found after the parallel loop, so the message
  // names the same particle on any thread count).
  int32_t first_bad = n;
#pragma omp parallel for schedule(static) reduction(min : first_bad) if (n >= min_particles_per_parallel_loop)
  for (int32_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      first_bad = std::min(first_bad, i);
      particle_cell_[std::size_t(i)] = 0;
      particle_bucket_[std::size_t(i)] = 0;
      continue;
    }
    const auto [c, s] = cell_of(x[i], y[i]);
    particle_cell_[std::size_t(i)] = c;
    particle_bucket_[std::size_t(i)] = s;  // the sub-cell code
  }
  if (first_bad < n) {
    const auto i = std::size_t(first_bad);
    throw std::runtime_error("neighbour search: particle " + std::to_string(first_bad) +
                             " has a non-finite position (" + num(x[i]) + ", " + num(y[i]) + ")");
  }
  // Stable counting sort by cell, order_[slot] = particle, on the threads: thread t counts its
  // contiguous range of particles into its own histogram; slot offsets run cell by cell and,
  // within a cell, thread by thread, so every particle lands in the slot the serial sort would
  // give it (the order does not depend on the thread count). Then, when sorting, each cell's
  // few particles (about 7) by sub-cell code, stably (insertion sort), so that ties keep the
  // index order.
  const int threads = n >= min_particles_per_parallel_loop ? max_threads() : 1;
  if (bucket_count_.size() < std::size_t(threads)) bucket_count_.resize(std::size_t(threads));
  bucket_total_.assign(std::size_t(threads) + 1, 0);
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const int t = this_thread(), nt = region_threads();
    const auto [i0, i1] = this_threads_share(n);
    auto& count = bucket_count_[std::size_t(t)];
    count.assign(n_cells, 0);
    for (int32_t i = i0; i < i1; ++i) ++count[std::size_t(particle_cell_[std::size_t(i)])];
#pragma omp barrier
    // Exclusive offsets: thread t takes cells [k0, k1); first the total of its range, then
    // (after a scan over the threads' totals) the offsets of every (cell, thread) in it.
    const auto [cell0, cell1] = this_threads_share(int32_t(n_cells));
    const auto k0 = std::size_t(cell0), k1 = std::size_t(cell1);
    int32_t total = 0;
    for (int u = 0; u < nt; ++u)
      for (std::size_t k = k0; k < k1; ++k) total += bucket_count_[std::size_t(u)][k];
    bucket_total_[std::size_t(t) + 1] = total;
#pragma omp barrier
#pragma omp single
    for (int u = 0; u < nt; ++u) bucket_total_[std::size_t(u) + 1] += bucket_total_[std::size_t(u)];
    int32_t offset = bucket_total_[std::size_t(t)];
    for (std::size_t k = k0; k < k1; ++k) {
      cell_begin_[k] = offset;
      for (int u = 0; u < nt; ++u) {
        const int32_t c = bucket_count_[std::size_t(u)][k];
        bucket_count_[std::size_t(u)][k] = offset;  // becomes thread u's next slot in cell k
        offset += c;
      }
    }
    if (t == nt - 1) cell_begin_[n_cells] = n;
#pragma omp barrier
    for (int32_t i = i0; i < i1; ++i) order_[std::size_t(count[std::size_t(particle_cell_[std::size_t(i)])]++)] = i;
    if (order_within_cells) {
#pragma omp barrier
      for (std::size_t k = k0; k < k1; ++k) {
        int32_t* slot = order_.data() + cell_begin_[k];
        const int32_t m = cell_begin_[k + 1] - cell_begin_[k];
        if (m > 32) {  // a crowded cell (clustered particles): O(m log m)
          std::stable_sort(slot, slot + m, [&](int32_t p, int32_t q) {
            return particle_bucket_[std::size_t(p)] < particle_bucket_[std::size_t(q)];
          });
          continue;
        }
        for (int32_t a = 1; a < m; ++a) {
          const int32_t p = slot[a];
          const int32_t key = particle_bucket_[std::size_t(p)];
          int32_t b = a;
          for (; b > 0 && particle_bucket_[std::size_t(slot[b - 1])] > key; --b) slot[b] = slot[b - 1];
          slot[b] = p;
        }
      }
    }
  }
}

void NeighbourSearch::sort(ParticleStore& store, FieldId<double> x, FieldId<double> y) {
  bin(store[x], store[y], store.size(), true);
  permute_binned(store);
}

void NeighbourSearch::permute_binned(ParticleStore& store) {
  const int32_t n = store.size();
  store.permute(order_);
  // The cell of new slot s is the cell of the particle that moved there. Binning the sorted
  // particles again (by cell only, stable) would give these cells, the same cell_begin_ and the
  // identity order: the sort already ordered them by cell.
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
  for (int32_t s = 0; s < n; ++s) particle_bucket_[std::size_t(s)] = particle_cell_[std::size_t(order_[std::size_t(s)])];
  particle_cell_.swap(particle_bucket_);
  std::iota(order_.begin(), order_.begin() + n, 0);
}

void NeighbourSearch::build(const ParticleStore& store, FieldId<double> x, FieldId<double> y) {
  const int32_t n = store.size();
  bin(store[x], store[y], n, false);
  copy_slot_positions(store[x], store[y], n);
  list_neighbours(store[x], store[y], n);
}

void NeighbourSearch::sort_and_build(ParticleStore& store, FieldId<double> x, FieldId<double> y) {
  sort(store, x, y);  // leaves the bins of the sorted particles
  copy_slot_positions(store[x], store[y], store.size());
  list_neighbours(store[x], store[y], store.size());
}

void NeighbourSearch::copy_slot_positions(std::span<const double> xs, std::span<const double> ys, int32_t n) {
  // Positions in slot order, padded by one SIMD batch (the padding is NaN: its
  // distance test is false), so that list_neighbours reads each cell's candidates contiguously.
  // order_ gets the same padding (-1, never read as an index: those lanes never hit).
  const std::size_t padded = (std::size_t(n) + simd_width - 1) / simd_width * simd_width + simd_width;
  slot_x_.resize(padded);
  slot_y_.resize(padded);
  order_.resize(padded, -1);
  std::fill(order_.begin() + n, order_.end(), -1);
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
  for (int32_t s = 0; s < n; ++s) {
    slot_x_[std::size_t(s)] = xs[std::size_t(order_[std::size_t(s)])];
    slot_y_[std::size_t(s)] = ys[std::size_t(order_[std::size_t(s)])];
  }
  std::fill(slot_x_.begin() + n, slot_x_.end(), std::numeric_limits<double>::quiet_NaN());
  std::fill(slot_y_.begin() + n, slot_y_.end(), std::numeric_limits<double>::quiet_NaN());
}

#if !(defined(__AVX512F__) && defined(__AVX512VL__)) && defined(__AVX2__)
namespace {
// AVX2 has no compress: for each 4-bit hit mask, the byte shuffle that moves the hit lanes' 32-bit
// indices to the front, in lane order (the order of the scalar scan).
struct CompressTable {
  alignas(16) uint8_t shuffle[16][16];
  constexpr CompressTable() : shuffle{} {
    for (int m = 0; m < 16; ++m) {
      int out = 0;
      for (int lane = 0; lane < 4; ++lane) {
        if ((m & (1 << lane)) == 0) continue;
        for (int byte = 0; byte < 4; ++byte) shuffle[m][4 * out + byte] = uint8_t(4 * lane + byte);
        ++out;
      }
      for (int k = 4 * out; k < 16; ++k) shuffle[m][k] = 0x80;  // zero the rest
    }
  }
};
constexpr CompressTable compress_table{};
}  // namespace
#endif

void NeighbourSearch::list_neighbours(std::span<const double> x, std::span<const double> y, int32_t n) {
  constexpr int32_t lanes = kernels::block_lanes;
  const int32_t n_blocks = (n + lanes - 1) / lanes;
  const double r2max = radius_ * radius_;
  n_particles_ = n;
  block_begin_.resize(std::size_t(n_blocks) + 1);
  block_rows_.resize(std::size_t(n_blocks));
  if (per_thread_.size() < std::size_t(max_threads())) per_thread_.resize(std::size_t(max_threads()));

  // One sweep over the candidates: each thread lists a contiguous range of blocks into its own
  // buffer (already in the block layout), then the buffers are concatenated. Candidates are
  // visited in a fixed order (adjacent cells by rank, then by slot), so the lists, and every sum
  // over them, are the same on any thread count.
#pragma omp parallel if (n_blocks >= min_blocks_per_parallel_pass)
  {
    const auto [b0, b1] = this_threads_blocks(n_blocks);
#ifdef _OPENMP
    ThreadLists& mine = per_thread_[std::size_t(omp_get_thread_num())];
#else
    ThreadLists& mine = per_thread_[0];
#endif
    mine.used = 0;
    mine.first_block = b0;
    mine.pairs = 0;
    mine.min_r2 = std::numeric_limits<double>::infinity();
    for (auto& lane : mine.lane) {
      if (lane.size() < 64) lane.resize(64);
    }
#if defined(__AVX512F__) && defined(__AVX512VL__)
    __m512d min_r2 = _mm512_set1_pd(std::numeric_limits<double>::infinity());
#elif defined(__AVX2__)
    __m256d min_r2 = _mm256_set1_pd(std::numeric_limits<double>::infinity());
#endif
    // Locals, so that the compiler need not reload them after each store into the lists.
    const double* const sx = slot_x_.data();
    const double* const sy = slot_y_.data();
    const int32_t* const slot_particle = order_.data();
    const int32_t* const cell_begin = cell_begin_.data();
    const kernels::PeriodicBox box = box_;
    for (int32_t b = b0; b < b1; ++b) {
      int32_t rows = 0;
      for (int32_t l = 0; l < lanes; ++l) {
        auto& list = mine.lane[std::size_t(l)];
        int32_t count = 0;
        const int32_t i = b * lanes + l;
        if (i < n) {
          const batch_d xi(x[i]), yi(y[i]);
#if defined(__AVX512F__) && defined(__AVX512VL__)
          const __m256i self = _mm256_set1_epi32(i);
#elif defined(__AVX2__)
          const __m128i self = _mm_set1_epi32(i);
#endif
          for (int32_t c : adjacent_[std::size_t(particle_cell_[std::size_t(i)])]) {
            if (c < 0) break;
            const int32_t end = cell_begin[c + 1];
            // A cell's candidates are contiguous slots of the slot-ordered copies: one SIMD
            // distance test per simd_width candidates, then the hits appended in slot order (the
            // order of the scalar scan this replaces, so the lists are unchanged).
            for (int32_t s = cell_begin[c]; s < end; s += int32_t(simd_width)) {
              batch_d dx = xi - batch_d::load_unaligned(sx + s);
              batch_d dy = yi - batch_d::load_unaligned(sy + s);
              box.minimum_image(dx, dy);
              const batch_d r2 = dx * dx + dy * dy;
              // Lanes past the cell's end masked without a branch (a cell holds about 7 particles,
              // so whether a batch is partial is unpredictable).
              const int32_t left = end - s;
              const uint32_t valid = left >= int32_t(simd_width) ? (1u << simd_width) - 1u : (1u << uint32_t(left)) - 1u;
              uint32_t hits = lane_bits(r2 < batch_d(r2max)) & valid;
              if (std::size_t(count) + simd_width > list.size()) list.resize(2 * list.size());
#if defined(__AVX512F__) && defined(__AVX512VL__)
              // The hits' particle indices, i itself left out, appended by one compress and one
              // store (no branch, also when nothing hits); the smallest distance over them by one
              // masked min.
              const __m256i j = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(slot_particle + s));
              const __mmask8 m = static_cast<__mmask8>(hits) & _mm256_cmpneq_epi32_mask(j, self);
              // Compressed in a register and stored whole (the lanes past the hits are
              // overwritten by the next store or ignored): the masked compress-store to memory
              // is microcoded and slow on AMD Zen 4.
              _mm256_storeu_si256(reinterpret_cast<__m256i*>(list.data() + count), _mm256_maskz_compress_epi32(m, j));
              count += std::popcount(static_cast<uint32_t>(m));
              min_r2 = _mm512_mask_min_pd(min_r2, m, min_r2, r2);
#elif defined(__AVX2__)
              // The same with a byte shuffle from compress_table for the compress, and a blend
              // for the masked min.
              static_assert(simd_width == 4);
              const __m128i j = _mm_loadu_si128(reinterpret_cast<const __m128i*>(slot_particle + s));
              const uint32_t not_self = ~uint32_t(_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(j, self)))) & 0xFu;
              const uint32_t m = hits & not_self;
              const __m128i order = _mm_load_si128(reinterpret_cast<const __m128i*>(compress_table.shuffle[m]));
              _mm_storeu_si128(reinterpret_cast<__m128i*>(list.data() + count), _mm_shuffle_epi8(j, order));
              count += std::popcount(m);
              const __m256d lanes_hit = _mm256_castsi256_pd(_mm256_set_epi64x(-int64_t((m >> 3) & 1u), -int64_t((m >> 2) & 1u),
                                                                             -int64_t((m >> 1) & 1u), -int64_t(m & 1u)));
              min_r2 = _mm256_blendv_pd(min_r2, _mm256_min_pd(min_r2, r2), lanes_hit);
#else
              alignas(simd_alignment) double r2_lane[simd_width];
              r2.store_aligned(r2_lane);
              for (; hits != 0; hits &= hits - 1) {
                const int k = std::countr_zero(hits);
                const int32_t j = slot_particle[s + k];
                if (j == i) continue;
                list[std::size_t(count++)] = j;
                mine.min_r2 = std::min(mine.min_r2, r2_lane[k]);
              }
#endif
            }
          }
        }
        mine.count[std::size_t(l)] = count;
        rows = std::max(rows, count);
        mine.pairs += count;
      }
      block_rows_[std::size_t(b)] = rows;
      // The thread's buffer keeps its size from build to build and is written, never cleared
      // (a value-initialising resize per block wrote every entry twice).
      const std::size_t base = mine.used;
      mine.used += std::size_t(rows) * lanes;
      if (mine.entries.size() < mine.used) mine.entries.resize(std::max(mine.used, 2 * mine.entries.size()));
      for (int32_t l = 0; l < lanes; ++l) {
        const int32_t* list = mine.lane[std::size_t(l)].data();
        const int32_t count = mine.count[std::size_t(l)];
        const int32_t self = b * lanes + l;  // padding: the self pair, masked by r = 0
        int32_t* column = mine.entries.data() + base + std::size_t(l);
        for (int32_t k = 0; k < rows; ++k) column[std::size_t(k) * lanes] = k < count ? list[k] : self;
      }
    }
#if defined(__AVX512F__) && defined(__AVX512VL__)
    mine.min_r2 = _mm512_reduce_min_pd(min_r2);
#elif defined(__AVX2__)
    mine.min_r2 = kernels::lanes_min(batch_d(min_r2));
#endif
    // Block offsets once every thread's rows are known, then each thread copies its own share.
#pragma omp barrier
#pragma omp single
    {
      block_begin_[0] = 0;
      for (int32_t b = 0; b < n_blocks; ++b)
        block_begin_[std::size_t(b) + 1] = block_begin_[std::size_t(b)] + int64_t(block_rows_[std::size_t(b)]) * lanes;
      neighbour_.resize(std::size_t(block_begin_.back()));
    }
    if (mine.used > 0) {
      std::copy(mine.entries.begin(), mine.entries.begin() + std::ptrdiff_t(mine.used),
                neighbour_.begin() + block_begin_[std::size_t(mine.first_block)]);
    }
  }
  pairs_ = 0;
  double min_r2 = std::numeric_limits<double>::infinity();
  for (auto& t : per_thread_) {
    pairs_ += t.pairs;
    min_r2 = std::min(min_r2, t.min_r2);
    t.pairs = 0;
    t.min_r2 = std::numeric_limits<double>::infinity();
    t.used = 0;
  }
  min_pair_distance_ = std::sqrt(min_r2);
}

void NeighbourSearch::particles_near(double px, double py, double within, std::span<const double> x,
                                     std::span<const double> y, std::vector<int32_t>& out) const {
  if (!(within <= radius_)) {
    throw std::invalid_argument("particles_near: distance " + num(within) + " m exceeds the search radius " +
                                num(radius_) + " m");
  }
  const double r2max = within * within;
  for (int32_t c : adjacent_[std::size_t(cell_of(px, py).first)]) {
    if (c < 0) break;
    for (int32_t slot = cell_begin_[std::size_t(c)]; slot < cell_begin_[std::size_t(c) + 1]; ++slot) {
      const int32_t j = order_[std::size_t(slot)];
      double dx = px - x[std::size_t(j)], dy = py - y[std::size_t(j)];
      box_.minimum_image(dx, dy);
      if (dx * dx + dy * dy < r2max) out.push_back(j);
    }
  }
}

void NeighbourSearch::particles_in_disc(double px, double py, double within, std::span<const double> x,
                                        std::span<const double> y, std::vector<int32_t>& out) const {
  const std::size_t first = out.size();
  const double reach = within + radius_, r2max = within * within;
  // Cell columns (rows) lo..hi covering [p - reach, p + reach]: wrapped in a periodic direction
  // (every cell once when the range is a period or more), clamped to the edge cells in an open one
  // (which hold the particles beyond the box).
  const auto cells = [&](double p, double edge, double inv, int32_t n, bool periodic) {
    int64_t lo = int64_t(std::floor((p - reach - edge) * inv)), hi = int64_t(std::floor((p + reach - edge) * inv));
    if (periodic) {
      if (hi - lo + 1 >= n) lo = 0, hi = n - 1;
    } else {
      lo = std::clamp<int64_t>(lo, 0, n - 1);
      hi = std::clamp<int64_t>(hi, 0, n - 1);
    }
    return std::pair<int64_t, int64_t>{lo, hi};
  };
  const auto wrap = [](int64_t c, int32_t n) { return int32_t(((c % n) + n) % n); };
  const auto [x_lo, x_hi] = cells(px, domain_.x_min, inv_cell_x_, nx_, domain_.periodic_x);
  const auto [y_lo, y_hi] = cells(py, domain_.y_min, inv_cell_y_, ny_, domain_.periodic_y);
  for (int64_t cy = y_lo; cy <= y_hi; ++cy) {
    for (int64_t cx = x_lo; cx <= x_hi; ++cx) {
      const int32_t c = rank_of_cell_[std::size_t(int64_t(wrap(cy, ny_)) * nx_ + wrap(cx, nx_))];
      for (int32_t slot = cell_begin_[std::size_t(c)]; slot < cell_begin_[std::size_t(c) + 1]; ++slot) {
        const int32_t j = order_[std::size_t(slot)];
        double dx = px - x[std::size_t(j)], dy = py - y[std::size_t(j)];
        box_.minimum_image(dx, dy);
        if (dx * dx + dy * dy <= r2max) out.push_back(j);
      }
    }
  }
  std::sort(out.begin() + std::ptrdiff_t(first), out.end());
}

kernels::NeighbourBlocksView NeighbourSearch::blocks() const {
  return kernels::NeighbourBlocksView{std::span<const int64_t>(block_begin_),
                                      std::span<const int32_t>(neighbour_.data(), neighbour_.size()), n_particles_};
}

NeighbourSearch::ClosestPair NeighbourSearch::closest_pair(std::span<const double> x, std::span<const double> y) const {
  ClosestPair best;
  double best_r2 = std::numeric_limits<double>::infinity();
  const auto nb = blocks();
  for (int32_t b = 0; b < nb.n_blocks(); ++b) {
    for (int64_t k = 0; k < nb.rows(b); ++k) {
      const int32_t* row = nb.row(b, k);
      for (int32_t lane = 0; lane < kernels::block_lanes; ++lane) {
        const int32_t i = b * kernels::block_lanes + lane, j = row[lane];
        if (i >= nb.n_particles || j == i || j < i) continue;
        double dx = x[std::size_t(i)] - x[std::size_t(j)], dy = y[std::size_t(i)] - y[std::size_t(j)];
        box_.minimum_image(dx, dy);
        const double r2 = dx * dx + dy * dy;
        if (r2 < best_r2) {
          best_r2 = r2;
          best = {i, j, std::sqrt(r2)};
        }
      }
    }
  }
  return best;
}

}  // namespace ibsph
