#pragma once
// Structure-of-arrays particle store with one registry of named fields.
//
// Every per-particle array lives here, registered by name, so a Morton re-sort permutes all of
// them and a field added later cannot be left out (the SPH-EXA / SPHinXsys rule). A field is
//   * `state`   : carried from step to step (positions, velocities, density, ...), permuted by
//                 every sort;
//   * `scratch` : recomputed inside a step from the state (tensors, derivatives, rates); sized
//                 with the store but not permuted, since a sort only happens between steps.
// Arrays hold `padded_size()` = a whole number of neighbour blocks of elements; the entries past
// `size()` are padding that passes may compute on but nothing reads.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/aligned.hpp"
#include "kernels/neighbour_blocks.hpp"

namespace ibsph {

enum class FieldRole : uint8_t { state, scratch };

// What a particle is. Stored as uint8 in the `kind` field.
enum class ParticleKind : uint8_t {
  fluid = 0,
  wall = 1,  // boundary particle on a channel wall
  body = 2,  // boundary particle on a rigid body surface (direct method)
};

template <class T>
struct FieldId {
  int32_t index = -1;
  [[nodiscard]] bool valid() const { return index >= 0; }
};

class ParticleStore {
 public:
  FieldId<double> add_real(std::string name, FieldRole role = FieldRole::state, double fill = 0.0);
  FieldId<int32_t> add_int(std::string name, FieldRole role = FieldRole::state, int32_t fill = 0);
  FieldId<uint8_t> add_byte(std::string name, FieldRole role = FieldRole::state, uint8_t fill = 0);

  // Number of particles; resizing keeps existing values and fills new ones with the field's fill.
  [[nodiscard]] int32_t size() const { return size_; }
  [[nodiscard]] int32_t padded_size() const { return padded_; }
  void resize(int32_t n);
  // Removes every particle whose keep[i] is 0 and closes the gaps, keeping the survivors in
  // their order (a Morton order stays one), for every field, state and scratch; keep must have
  // size() entries. Returns the new size. Serial and in index order: the same result on any
  // thread count. Indices change, so neighbour lists built before are void.
  int32_t remove_unkept(std::span<const uint8_t> keep);

  std::span<double> operator[](FieldId<double> f) { return {reals_[f.index].data.data(), std::size_t(padded_)}; }
  std::span<int32_t> operator[](FieldId<int32_t> f) { return {ints_[f.index].data.data(), std::size_t(padded_)}; }
  std::span<uint8_t> operator[](FieldId<uint8_t> f) { return {bytes_[f.index].data.data(), std::size_t(padded_)}; }
  std::span<const double> operator[](FieldId<double> f) const { return {reals_[f.index].data.data(), std::size_t(padded_)}; }
  std::span<const int32_t> operator[](FieldId<int32_t> f) const { return {ints_[f.index].data.data(), std::size_t(padded_)}; }
  std::span<const uint8_t> operator[](FieldId<uint8_t> f) const { return {bytes_[f.index].data.data(), std::size_t(padded_)}; }

  // Reorder: the particle now at position k is the one that was at old_index[k], for every state
  // field. old_index must be a permutation of [0, size()). Reuses one scratch buffer per type,
  // so once sized it allocates nothing.
  void permute(std::span<const int32_t> old_index);

  // Registry queries (output writers, checkpoints and tests walk the fields through these).
  struct FieldInfo {
    std::string name;
    char type;  // 'f' double, 'i' int32, 'u' uint8
    FieldRole role;
    int32_t index;
  };
  [[nodiscard]] std::vector<FieldInfo> fields() const;
  [[nodiscard]] FieldId<double> find_real(std::string_view name) const;
  [[nodiscard]] FieldId<int32_t> find_int(std::string_view name) const;
  [[nodiscard]] FieldId<uint8_t> find_byte(std::string_view name) const;

 private:
  template <class T>
  struct Column {
    std::string name;
    FieldRole role;
    T fill;
    aligned_vector<T> data;
  };
  template <class T>
  static void permute_columns(std::vector<Column<T>>& columns, aligned_vector<T>& spare,
                              std::span<const int32_t> old_index, int32_t n);
  template <class T>
  FieldId<T> add(std::vector<Column<T>>& columns, std::string name, FieldRole role, T fill);
  void check_new_name(const std::string& name) const;

  int32_t size_ = 0;
  int32_t padded_ = 0;
  std::vector<Column<double>> reals_;
  std::vector<Column<int32_t>> ints_;
  std::vector<Column<uint8_t>> bytes_;
  aligned_vector<double> spare_real_;
  aligned_vector<int32_t> spare_int_;
  aligned_vector<uint8_t> spare_byte_;
};

// The fields every simulation has, registered in one place. Scratch fields that only some
// passes need are registered by those passes' owners through the same store.
struct CoreFields {
  FieldId<double> x, y;          // position [m]
  FieldId<double> vx, vy;        // velocity [m/s]
  FieldId<double> rho;           // density [kg/m^3]
  FieldId<double> p;             // pressure [Pa]
  FieldId<double> mass;          // mass per unit depth [kg/m]
  FieldId<uint8_t> kind;         // ParticleKind
  FieldId<int32_t> owner;        // body index for body particles, wall index for walls, -1 for fluid
  FieldId<int32_t> id;           // permanent particle id (survives sorting)
  FieldId<double> nx, ny;        // outward unit normal of boundary particles (0 for fluid)
  FieldId<double> arc_length;    // surface length a boundary particle represents [m]

  static CoreFields register_in(ParticleStore& store);
};

}  // namespace ibsph
