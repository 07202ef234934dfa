#include "engine/npy_writer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <ostream>
#include <set>

#include "engine/atomic_file.hpp"

namespace ibsph::npy {

// The data are the in-memory bytes; the header promises little-endian.
static_assert(std::endian::native == std::endian::little, "the .npy writer assumes a little-endian host");

namespace {

namespace fs = std::filesystem;

constexpr std::size_t kAlignment = 64;  // NumPy aligns the data start to 64 bytes since 1.14
constexpr std::string_view kMagic = "\x93NUMPY";

std::string shape_literal(std::span<const std::size_t> shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";  // (n,) — without the comma Python reads a plain integer
  return s + ")";
}

std::size_t element_count(std::span<const std::size_t> shape) {
  std::size_t n = 1;
  for (const std::size_t extent : shape) {
    if (extent != 0 && n > std::numeric_limits<std::size_t>::max() / extent) {
      throw std::invalid_argument("npy::write_array: shape " + shape_literal(shape) + " overflows size_t");
    }
    n *= extent;
  }
  return n;
}

void append_le(std::string& out, uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out += char((value >> (8 * i)) & 0xff);
}

// Names are pasted into a Python literal between single quotes, and NumPy decodes a 1.0/2.0
// header as latin-1; printable ASCII minus quote and backslash needs no escaping at all.
void check_name(const std::string& name, std::size_t index) {
  if (name.empty()) throw std::invalid_argument("npy::write_records: column " + std::to_string(index) + " has an empty name");
  for (const char c : name) {
    if (c < 0x20 || c > 0x7e || c == '\'' || c == '\\') {
      throw std::invalid_argument("npy::write_records: column name '" + name +
                                  "' may only contain printable ASCII other than ' and \\");
    }
  }
}

std::string_view dtype_of(const ColumnValues& values) {
  return std::visit([](auto span) { return dtype_string<typename decltype(span)::value_type>(); }, values);
}

std::size_t size_of(const ColumnValues& values) {
  return std::visit([](auto span) { return span.size(); }, values);
}

std::size_t item_size_of(const ColumnValues& values) {
  return std::visit([](auto span) { return sizeof(typename decltype(span)::value_type); }, values);
}

}  // namespace

std::string encode_header(std::string_view descr, std::span<const std::size_t> shape) {
  std::string dict = "{'descr': ";
  dict += descr;
  dict += ", 'fortran_order': False, 'shape': ";
  dict += shape_literal(shape);
  dict += ", }";

  // Version 1.0 stores the header length in 2 bytes, 2.0 in 4; the prefix is magic + version + length.
  auto padded_length = [&](std::size_t prefix) {
    const std::size_t unpadded = prefix + dict.size() + 1;  // + the closing '\n'
    return (unpadded + kAlignment - 1) / kAlignment * kAlignment - prefix;
  };
  const bool v1 = padded_length(10) <= std::numeric_limits<uint16_t>::max();
  const std::size_t header_length = v1 ? padded_length(10) : padded_length(12);
  if (header_length > std::numeric_limits<uint32_t>::max()) throw std::invalid_argument("npy: header too long");

  std::string out(kMagic);
  out += char(v1 ? 1 : 2);
  out += char(0);
  append_le(out, header_length, v1 ? 2 : 4);
  out += dict;
  out.append(header_length - dict.size() - 1, ' ');
  out += '\n';
  return out;
}

namespace detail {

void throw_value_out_of_range(std::string_view value) {
  throw std::invalid_argument("npy::RecordTable: value " + std::string(value) + " does not fit in int64");
}

void write_array_bytes(const fs::path& path, std::string_view dtype, std::span<const std::size_t> shape,
                       std::size_t count, std::span<const std::byte> bytes) {
  const std::size_t expected = element_count(shape);
  if (expected != count) {
    throw std::invalid_argument("npy::write_array: shape " + shape_literal(shape) + " holds " +
                                std::to_string(expected) + " elements but the data have " + std::to_string(count) +
                                " (" + path.string() + ")");
  }
  std::string quoted(1, '\'');
  quoted += dtype;
  quoted += '\'';
  const std::string header = encode_header(quoted, shape);
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(header.data(), std::streamsize(header.size()));
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  });
}

}  // namespace detail

void write_records(const fs::path& path, std::span<const Column> columns) {
  if (columns.empty()) throw std::invalid_argument("npy::write_records: no columns (" + path.string() + ")");
  const std::size_t rows = size_of(columns[0].values);
  std::set<std::string_view> names;
  std::string descr = "[";
  std::size_t row_bytes = 0;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const Column& c = columns[i];
    check_name(c.name, i);
    if (!names.insert(c.name).second) throw std::invalid_argument("npy::write_records: duplicate column name '" + c.name + "'");
    if (size_of(c.values) != rows) {
      throw std::invalid_argument("npy::write_records: column '" + c.name + "' has " + std::to_string(size_of(c.values)) +
                                  " values but column '" + columns[0].name + "' has " + std::to_string(rows));
    }
    if (i > 0) descr += ", ";
    descr += "('" + c.name + "', '" + std::string(dtype_of(c.values)) + "')";
    row_bytes += item_size_of(c.values);
  }
  descr += "]";
  const std::size_t shape[] = {rows};
  const std::string header = encode_header(descr, shape);

  // The file is row-major (one record after another) while the data are column-major, so rows
  // are interleaved through a buffer of about 1 MiB at a time.
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(header.data(), std::streamsize(header.size()));
    const std::size_t chunk_rows = std::max<std::size_t>(1, (std::size_t{1} << 20) / row_bytes);
    std::vector<char> buffer(std::min(rows, chunk_rows) * row_bytes);
    for (std::size_t first = 0; first < rows; first += chunk_rows) {
      const std::size_t n = std::min(chunk_rows, rows - first);
      std::size_t offset = 0;  // of the current field within a record
      for (const Column& c : columns) {
        std::visit(
            [&](auto span) {
              constexpr std::size_t size = sizeof(typename decltype(span)::value_type);
              for (std::size_t r = 0; r < n; ++r) std::memcpy(&buffer[r * row_bytes + offset], &span[first + r], size);
              offset += size;
            },
            c.values);
      }
      out.write(buffer.data(), std::streamsize(n * row_bytes));
    }
  });
}

// ---------------------------------------------------------------------------------------------
// RecordTable

RecordTable::RecordTable(std::vector<std::pair<std::string, char>> fields) {
  std::set<std::string> names;
  fields_.reserve(fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    auto& [name, type] = fields[i];
    check_name(name, i);
    Storage values;
    switch (type) {
      case 'f': values = std::vector<double>{}; break;
      case 'i': values = std::vector<int32_t>{}; break;
      case 'l': values = std::vector<int64_t>{}; break;
      case 'u': values = std::vector<uint8_t>{}; break;
      default:
        throw std::invalid_argument("npy::RecordTable: field '" + name + "' has unknown type code '" +
                                    std::string(1, type) + "' (expected f, i, l or u)");
    }
    if (!names.insert(name).second) throw std::invalid_argument("npy::RecordTable: duplicate field name '" + name + "'");
    fields_.push_back({std::move(name), std::move(values)});
  }
  if (fields_.empty()) throw std::invalid_argument("npy::RecordTable: no fields");
}

namespace {

// The value a cell takes in a column of type T, or a reason why it cannot.
template <class T>
T convert(const RecordTable::Value& cell, const std::string& field) {
  if constexpr (std::same_as<T, double>) {
    return std::visit([](auto v) { return double(v); }, cell.get());
  } else {
    auto reject = [&](const std::string& value) -> T {
      throw std::invalid_argument("npy::RecordTable: value " + value + " for field '" + field + "' is not an exact " +
                                  std::string(dtype_string<T>()));
    };
    constexpr auto lo = std::numeric_limits<T>::min();
    constexpr auto hi = std::numeric_limits<T>::max();
    if (const auto* i = std::get_if<int64_t>(&cell.get())) {
      if (*i < int64_t{lo} || *i > int64_t{hi}) return reject(std::to_string(*i));
      return T(*i);
    }
    const double d = std::get<double>(cell.get());
    // -2^63 is exact in double; 2^63 is the first double above the int64 range.
    const bool in_range = d >= double(lo) && (std::same_as<T, int64_t> ? d < 0x1p63 : d <= double(hi));
    if (!(in_range && std::trunc(d) == d)) {
      char text[32];
      std::snprintf(text, sizeof text, "%.17g", d);
      return reject(text);
    }
    return T(d);
  }
}

}  // namespace

void RecordTable::append(std::span<const Value> row) {
  if (row.size() != fields_.size()) {
    throw std::invalid_argument("npy::RecordTable::append: row has " + std::to_string(row.size()) +
                                " values but the table has " + std::to_string(fields_.size()) + " fields");
  }
  // Convert everything before touching a column, so a bad value leaves the table as it was.
  // push_back can still throw bad_alloc; then the columns are trimmed back to rows_.
  std::vector<std::variant<double, int32_t, int64_t, uint8_t>> converted;
  converted.reserve(row.size());
  for (std::size_t i = 0; i < row.size(); ++i) {
    std::visit(
        [&](const auto& column) {
          using T = typename std::decay_t<decltype(column)>::value_type;
          converted.emplace_back(convert<T>(row[i], fields_[i].name));
        },
        fields_[i].values);
  }
  try {
    for (std::size_t i = 0; i < row.size(); ++i) {
      std::visit(
          [&](auto& column) {
            using T = typename std::decay_t<decltype(column)>::value_type;
            column.push_back(std::get<T>(converted[i]));
          },
          fields_[i].values);
    }
  } catch (...) {
    for (Field& f : fields_) std::visit([&](auto& column) { column.resize(rows_); }, f.values);
    throw;
  }
  ++rows_;
}

void RecordTable::reserve(std::size_t rows) {
  for (Field& f : fields_) std::visit([&](auto& column) { column.reserve(rows); }, f.values);
}

void RecordTable::clear() {
  for (Field& f : fields_) std::visit([](auto& column) { column.clear(); }, f.values);
  rows_ = 0;
}

const RecordTable::Field& RecordTable::find(std::string_view name) const {
  for (const Field& f : fields_) {
    if (f.name == name) return f;
  }
  throw std::invalid_argument("npy::RecordTable: no field '" + std::string(name) + "'");
}

std::vector<Column> RecordTable::columns() const {
  std::vector<Column> out;
  out.reserve(fields_.size());
  for (const Field& f : fields_) {
    out.push_back({f.name, std::visit([](const auto& column) { return ColumnValues(std::span(column)); }, f.values)});
  }
  return out;
}

}  // namespace ibsph::npy
