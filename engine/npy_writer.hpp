#pragma once
// NumPy .npy output (format 1.0, 2.0 only when the header outgrows 1.0's 16-bit length), so that
// snapshots and time series load with a bare `numpy.load` and no reader code of ours.
//
//   * write_array   : one homogeneous n-D array, C order.
//   * write_records : a 1-D structured array, one named field per column, packed (no padding),
//                     e.g. dtype [('t', '<f8'), ('body', '<i4'), ...].
//   * RecordTable   : an appendable owner of such columns, for time series built row by row.
//
// Data are written in host byte order, which must be little-endian (checked at compile time).
// Every file goes through write_file_atomically, so it is whole or absent.
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

namespace ibsph::npy {

// The element types .npy files are written with, and their NumPy type strings.
template <class T>
concept Scalar = std::same_as<T, double> || std::same_as<T, int32_t> || std::same_as<T, int64_t> ||
                 std::same_as<T, uint8_t>;

template <Scalar T>
constexpr std::string_view dtype_string() {
  if constexpr (std::same_as<T, double>) return "<f8";
  if constexpr (std::same_as<T, int32_t>) return "<i4";
  if constexpr (std::same_as<T, int64_t>) return "<i8";
  if constexpr (std::same_as<T, uint8_t>) return "|u1";
}

// Everything before the data: magic, version, header length and the header dict, padded with
// spaces and ended by '\n' so that the data start at a multiple of 64 bytes. `descr` is the
// Python literal of the dtype, quotes included: "'<f8'" or "[('t', '<f8'), ('body', '<i4')]".
[[nodiscard]] std::string encode_header(std::string_view descr, std::span<const std::size_t> shape);

namespace detail {
[[noreturn]] void throw_value_out_of_range(std::string_view value);
void write_array_bytes(const std::filesystem::path& path, std::string_view dtype,
                       std::span<const std::size_t> shape, std::size_t count, std::span<const std::byte> bytes);
}  // namespace detail

// Writes `data` as an array of the given shape (C order; {} is a 0-d scalar, which needs one
// value). Throws std::invalid_argument if the shape's product differs from data.size().
// Spell T when passing a container: write_array<double>(path, values, {rows, 3}).
template <Scalar T>
void write_array(const std::filesystem::path& path, std::span<const T> data, std::vector<std::size_t> shape) {
  detail::write_array_bytes(path, dtype_string<T>(), shape, data.size(), std::as_bytes(data));
}

using ColumnValues = std::variant<std::span<const double>, std::span<const int32_t>, std::span<const int64_t>,
                                  std::span<const uint8_t>>;

// One field of a structured array; the values are viewed, not copied.
struct Column {
  std::string name;
  ColumnValues values;
};

// Writes a 1-D structured array with one field per column, in column order. Throws
// std::invalid_argument if there are no columns, if columns differ in length, or if a name is
// empty, repeated, or not printable ASCII without quotes or backslashes (names go verbatim into
// the Python literal of the header).
void write_records(const std::filesystem::path& path, std::span<const Column> columns);

// A structured table grown one row at a time, each field stored in its own typed column.
//
//   npy::RecordTable series({{"t", 'f'}, {"body", 'i'}, {"x", 'f'}});
//   series.append({t, body_index, x});
//   series.write(dir / "bodies.npy");
//
// Type codes are the ParticleStore's plus one: 'f' double, 'i' int32, 'l' int64, 'u' uint8.
class RecordTable {
 public:
  // One cell of a row. Integers convert implicitly (so `{t, i, x}` compiles without casts and
  // without narrowing errors) and are kept exact up to int64.
  class Value {
   public:
    Value(double v) : value_(v) {}  // NOLINT(google-explicit-constructor): rows are brace lists
    template <std::integral I>
    Value(I v) : value_(to_int64(v)) {}  // NOLINT(google-explicit-constructor)
    [[nodiscard]] const std::variant<double, int64_t>& get() const { return value_; }

   private:
    template <std::integral I>
    static int64_t to_int64(I v);
    std::variant<double, int64_t> value_;
  };

  explicit RecordTable(std::vector<std::pair<std::string, char>> fields);

  // Appends one row, values in field order. A value goes into a double field as is (integers
  // converted); into an integer field it must be an integer, or a double with an integral value,
  // within the field type's range. On std::invalid_argument (wrong count, inexact or out of
  // range) the table is unchanged.
  void append(std::initializer_list<Value> row) { append(std::span<const Value>(row.begin(), row.size())); }
  void append(std::span<const Value> row);

  void reserve(std::size_t rows);
  void clear();  // drops the rows, keeps the fields

  [[nodiscard]] std::size_t rows() const { return rows_; }
  [[nodiscard]] std::size_t field_count() const { return fields_.size(); }
  [[nodiscard]] const std::string& field_name(std::size_t i) const { return fields_.at(i).name; }

  // The values of one field; std::invalid_argument if there is no such field or it is not a T.
  template <Scalar T>
  [[nodiscard]] std::span<const T> column(std::string_view name) const;

  // Views of all fields, valid until the next append/clear, in the form write_records takes.
  [[nodiscard]] std::vector<Column> columns() const;

  void write(const std::filesystem::path& path) const { write_records(path, columns()); }

 private:
  using Storage = std::variant<std::vector<double>, std::vector<int32_t>, std::vector<int64_t>, std::vector<uint8_t>>;
  struct Field {
    std::string name;
    Storage values;
  };
  [[nodiscard]] const Field& find(std::string_view name) const;

  std::vector<Field> fields_;
  std::size_t rows_ = 0;
};

template <std::integral I>
int64_t RecordTable::Value::to_int64(I v) {
  if constexpr (std::is_unsigned_v<I> && sizeof(I) >= sizeof(int64_t)) {
    if (v > static_cast<uint64_t>(INT64_MAX)) detail::throw_value_out_of_range(std::to_string(v));
  }
  return static_cast<int64_t>(v);
}

template <Scalar T>
std::span<const T> RecordTable::column(std::string_view name) const {
  const auto* values = std::get_if<std::vector<T>>(&find(name).values);
  if (values == nullptr) {
    throw std::invalid_argument("npy::RecordTable: field '" + std::string(name) + "' is not of type " +
                                std::string(dtype_string<T>()));
  }
  return *values;
}

}  // namespace ibsph::npy
