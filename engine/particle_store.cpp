#include "engine/particle_store.hpp"

#include <algorithm>
#include <stdexcept>

#include "engine/parallel.hpp"

namespace ibsph {

namespace {
int32_t round_up_to_block(int32_t n) {
  return (n + kernels::block_lanes - 1) / kernels::block_lanes * kernels::block_lanes;
}
}  // namespace

void ParticleStore::check_new_name(const std::string& name) const {
  for (const auto& f : fields()) {
    if (f.name == name) throw std::invalid_argument("ParticleStore: field '" + name + "' registered twice");
  }
}

template <class T>
FieldId<T> ParticleStore::add(std::vector<Column<T>>& columns, std::string name, FieldRole role, T fill) {
  check_new_name(name);
  Column<T> c{std::move(name), role, fill, {}};
  c.data.assign(std::size_t(padded_), fill);
  columns.push_back(std::move(c));
  return FieldId<T>{static_cast<int32_t>(columns.size()) - 1};
}

FieldId<double> ParticleStore::add_real(std::string name, FieldRole role, double fill) {
  return add(reals_, std::move(name), role, fill);
}
FieldId<int32_t> ParticleStore::add_int(std::string name, FieldRole role, int32_t fill) {
  return add(ints_, std::move(name), role, fill);
}
FieldId<uint8_t> ParticleStore::add_byte(std::string name, FieldRole role, uint8_t fill) {
  return add(bytes_, std::move(name), role, fill);
}

void ParticleStore::resize(int32_t n) {
  if (n < 0) throw std::invalid_argument("ParticleStore::resize: negative size " + std::to_string(n));
  const int32_t padded = round_up_to_block(n);
  auto grow = [&](auto& columns) {
    for (auto& c : columns) {
      c.data.resize(std::size_t(padded), c.fill);
      // Shrinking then growing must not resurrect old values in the padding.
      std::fill(c.data.begin() + std::min(n, size_), c.data.end(), c.fill);
    }
  };
  // Values of particles [0, min(n, size)) are kept.
  grow(reals_);
  grow(ints_);
  grow(bytes_);
  size_ = n;
  padded_ = padded;
}

int32_t ParticleStore::remove_unkept(std::span<const uint8_t> keep) {
  if (static_cast<int32_t>(keep.size()) != size_) {
    throw std::invalid_argument("ParticleStore::remove_unkept: mask has " + std::to_string(keep.size()) +
                                " entries for " + std::to_string(size_) + " particles");
  }
  int32_t kept = 0;
  for (int32_t i = 0; i < size_; ++i) kept += keep[std::size_t(i)] != 0;
  if (kept == size_) return size_;
  auto compact = [&](auto& columns) {
    for (auto& c : columns) {
      int32_t to = 0;
      for (int32_t i = 0; i < size_; ++i) {
        if (keep[std::size_t(i)] != 0) c.data[std::size_t(to++)] = c.data[std::size_t(i)];
      }
    }
  };
  compact(reals_);
  compact(ints_);
  compact(bytes_);
  resize(kept);  // the freed tail becomes padding with the fields' fills
  return kept;
}

template <class T>
void ParticleStore::permute_columns(std::vector<Column<T>>& columns, aligned_vector<T>& spare,
                                    std::span<const int32_t> old_index, int32_t n) {
  for (auto& c : columns) {
    if (c.role != FieldRole::state) continue;
    if (spare.size() != c.data.size()) spare.resize(c.data.size());
    const T* src = c.data.data();
    T* dst = spare.data();
    const int32_t* from = old_index.data();
#pragma omp parallel for schedule(static) if (n >= min_particles_per_parallel_loop)
    for (int32_t k = 0; k < n; ++k) dst[k] = src[from[k]];
    std::copy(c.data.begin() + n, c.data.end(), spare.begin() + n);  // padding unchanged
    c.data.swap(spare);  // the old buffer becomes the next column's spare: no allocation
  }
}

void ParticleStore::permute(std::span<const int32_t> old_index) {
  if (static_cast<int32_t>(old_index.size()) != size_) {
    throw std::invalid_argument("ParticleStore::permute: permutation has " + std::to_string(old_index.size()) +
                                " entries for " + std::to_string(size_) + " particles");
  }
  permute_columns(reals_, spare_real_, old_index, size_);
  permute_columns(ints_, spare_int_, old_index, size_);
  permute_columns(bytes_, spare_byte_, old_index, size_);
}

std::vector<ParticleStore::FieldInfo> ParticleStore::fields() const {
  std::vector<FieldInfo> out;
  for (std::size_t k = 0; k < reals_.size(); ++k) out.push_back({reals_[k].name, 'f', reals_[k].role, int32_t(k)});
  for (std::size_t k = 0; k < ints_.size(); ++k) out.push_back({ints_[k].name, 'i', ints_[k].role, int32_t(k)});
  for (std::size_t k = 0; k < bytes_.size(); ++k) out.push_back({bytes_[k].name, 'u', bytes_[k].role, int32_t(k)});
  return out;
}

namespace {
template <class T, class Columns>
FieldId<T> find_in(const Columns& columns, std::string_view name) {
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (columns[k].name == name) return FieldId<T>{int32_t(k)};
  }
  return FieldId<T>{};
}
}  // namespace

FieldId<double> ParticleStore::find_real(std::string_view name) const { return find_in<double>(reals_, name); }
FieldId<int32_t> ParticleStore::find_int(std::string_view name) const { return find_in<int32_t>(ints_, name); }
FieldId<uint8_t> ParticleStore::find_byte(std::string_view name) const { return find_in<uint8_t>(bytes_, name); }

CoreFields CoreFields::register_in(ParticleStore& store) {
  CoreFields f;
  f.x = store.add_real("x");
  f.y = store.add_real("y");
  f.vx = store.add_real("vx");
  f.vy = store.add_real("vy");
  f.rho = store.add_real("rho", FieldRole::state, 1.0);
  f.p = store.add_real("p");
  f.mass = store.add_real("mass");
  f.kind = store.add_byte("kind");
  f.owner = store.add_int("owner", FieldRole::state, -1);
  f.id = store.add_int("id", FieldRole::state, -1);
  f.nx = store.add_real("nx");
  f.ny = store.add_real("ny");
  f.arc_length = store.add_real("arc_length");
  return f;
}

}  // namespace ibsph
