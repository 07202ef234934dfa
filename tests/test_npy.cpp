// The .npy writer and atomic file output. Files are read back by numpy itself (IBSPH_PYTHON),
// an independent reader, and compared value by value (floats bit-exactly, via float.hex) and
// byte by byte.
#include "support/temp_dir.hpp"
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/atomic_file.hpp"
#include "engine/npy_writer.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using namespace ibsph;

namespace {

using ibsph::test_support::TempDir;

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string hex_of(const void* data, std::size_t n) {
  static const char digits[] = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    const auto b = static_cast<const unsigned char*>(data)[i];
    s += digits[b >> 4];
    s += digits[b & 15];
  }
  return s;
}

// Python literals, written independently of the writer's own header code.
std::string py(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%a", v);
  return "float.fromhex('" + std::string(text) + "')";
}
template <std::integral T>
std::string py(T v) {
  return std::to_string(v);
}
template <class T>
std::string py_list(std::span<const T> values) {
  std::string s = "[";
  for (const T& v : values) s += py(v) + ", ";
  return s + "]";
}
std::string py_tuple(const std::vector<std::size_t>& shape) {
  std::string s = "(";
  for (const std::size_t n : shape) s += std::to_string(n) + ",";
  return s + ")";
}

// Runs checks written in Python against numpy; true if every `expect` held.
bool numpy_check(const TempDir& dir, const std::string& body) {
  const std::string python = IBSPH_PYTHON;
  if (python.empty()) FAIL("numpy is required to read the .npy files back: configure with -DIBSPH_PYTHON=<python3 with numpy>");
  const fs::path script = dir / "check.py";
  std::ofstream(script) << R"(import sys
import numpy as np

def expect(ok, what):
    if not ok:
        sys.stderr.write('numpy check failed: ' + what + '\n')
        sys.exit(1)

def canon(values):  # floats as hex strings: bit-exact, -0.0 distinct, nan equal to nan
    return [v.hex() if isinstance(v, float) else v for v in values]

def check_array(path, dtype, shape, values, raw):
    a = np.load(path)
    expect(a.dtype.str == dtype, path + ': dtype ' + a.dtype.str)
    expect(a.shape == shape, path + ': shape ' + str(a.shape))
    expect(canon(a.ravel().tolist()) == canon(values), path + ': values ' + str(a.ravel().tolist()))
    expect(a.tobytes().hex() == raw, path + ': bytes')

)" << body << "\n";
  const std::string command = "'" + python + "' '" + script.string() + "'";
  return std::system(command.c_str()) == 0;
}

template <class T>
std::vector<T> sample_values();
template <>
std::vector<double> sample_values() {
  using L = std::numeric_limits<double>;
  return {1.0 / 3.0, -0.0, L::denorm_min(), L::max(), L::lowest(), L::infinity(), -L::infinity(),
          L::quiet_NaN(), 6.02214076e23, -1.602176634e-19, 0.1, 42.0};
}
template <>
std::vector<int32_t> sample_values() {
  return {INT32_MIN, INT32_MAX, 0, -1, 1, 123456789, -987654321, 7, 8, 9, 10, 11};
}
template <>
std::vector<int64_t> sample_values() {
  return {INT64_MIN, INT64_MAX, 0, -1, 1, int64_t{1} << 53, (int64_t{1} << 53) + 1, -(int64_t{1} << 40), 8, 9, 10, 11};
}
template <>
std::vector<uint8_t> sample_values() {
  return {0, 255, 1, 127, 128, 254, 7, 8, 9, 10, 11, 12};
}

}  // namespace

TEST_CASE("npy header is a padded, terminated dict of a 64-byte multiple", "[npy]") {
  for (const std::vector<std::size_t>& shape :
       std::vector<std::vector<std::size_t>>{{}, {0}, {7}, {2, 3}, {4, 1, 5}, {123456789012, 3}}) {
    const std::string header = npy::encode_header("'<f8'", shape);
    INFO("shape " << py_tuple(shape) << ", header " << header);
    REQUIRE(header.size() % 64 == 0);
    CHECK(header.substr(0, 8) == std::string("\x93NUMPY\x01\x00", 8));
    const std::size_t length = std::size_t(uint8_t(header[8])) | std::size_t(uint8_t(header[9])) << 8;
    CHECK(length + 10 == header.size());
    CHECK(header.back() == '\n');
    const std::string dict = header.substr(10, header.find('}') - 10 + 1);
    std::string shape_text = "(";
    for (std::size_t i = 0; i < shape.size(); ++i) shape_text += (i ? ", " : "") + std::to_string(shape[i]);
    shape_text += shape.size() == 1 ? ",)" : ")";
    CHECK(dict == "{'descr': '<f8', 'fortran_order': False, 'shape': " + shape_text + ", }");
    // Only spaces between the dict and the newline.
    CHECK(header.find_first_not_of(' ', 10 + dict.size()) == header.size() - 1);
  }

  TempDir dir;
  const std::vector<double> values{1.5, -2.25};
  npy::write_array<double>(dir / "a.npy", values, {2});
  const std::string file = read_bytes(dir / "a.npy");
  // The 1-D '<f8' dict is 58 bytes, so with the 10-byte prefix and '\n' the data start at 128.
  REQUIRE(file.size() == 128 + 16);
  CHECK(file.substr(128) == std::string(reinterpret_cast<const char*>(values.data()), 16));
  CHECK(numpy_check(dir, "a = np.load('" + (dir / "a.npy").string() + "')\nexpect(a.tolist() == [1.5, -2.25], 'values')"));
}

TEMPLATE_TEST_CASE("npy arrays of each dtype round-trip through numpy byte-exactly", "[npy]", double, int32_t, int64_t,
                   uint8_t) {
  TempDir dir;
  const std::vector<TestType> all = sample_values<TestType>();
  const std::vector<std::vector<std::size_t>> shapes{{12}, {3, 4}, {4, 3}, {2, 3, 2}, {0}, {0, 5}, {}};
  std::string checks;
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    std::size_t n = 1;
    for (const std::size_t extent : shapes[k]) n *= extent;
    const std::span<const TestType> values(all.data(), n);
    const fs::path path = dir / (std::to_string(k) + ".npy");
    npy::write_array(path, values, shapes[k]);
    checks += "check_array('" + path.string() + "', '" + std::string(npy::dtype_string<TestType>()) + "', " +
              py_tuple(shapes[k]) + ", " + py_list(values) + ", '" + hex_of(values.data(), values.size_bytes()) +
              "')\n";
  }
  CHECK(numpy_check(dir, checks));
}

TEST_CASE("npy structured records load with their field names, dtypes and values", "[npy]") {
  TempDir dir;
  const std::vector<double> t{0.0, 0.5, 1.0 / 3.0};
  const std::vector<int32_t> body{0, -7, INT32_MAX};
  const std::vector<int64_t> step{INT64_MIN, 1, INT64_MAX};
  const std::vector<uint8_t> flag{0, 1, 255};
  const std::vector<double> x{-0.0, std::numeric_limits<double>::denorm_min(), std::nan("")};
  const std::vector<npy::Column> columns{{"t", t}, {"body", body}, {"step", step}, {"flag", flag}, {"x", x}};
  const fs::path path = dir / "r.npy";
  npy::write_records(path, columns);

  // The packed record layout, built by hand.
  std::string raw;
  for (std::size_t i = 0; i < 3; ++i) {
    raw += hex_of(&t[i], 8) + hex_of(&body[i], 4) + hex_of(&step[i], 8) + hex_of(&flag[i], 1) + hex_of(&x[i], 8);
  }
  CHECK(numpy_check(dir, "a = np.load('" + path.string() + "')\n" +
                             "expect(a.shape == (3,), 'shape')\n"
                             "expect(a.dtype.descr == [('t', '<f8'), ('body', '<i4'), ('step', '<i8'), ('flag', '|u1'), "
                             "('x', '<f8')], str(a.dtype.descr))\n"
                             "expect(a.dtype.itemsize == 29, 'packed itemsize')\n"
                             "expect(canon(a['t'].tolist()) == canon(" + py_list<double>(t) + "), 't')\n"
                             "expect(a['body'].tolist() == " + py_list<int32_t>(body) + ", 'body')\n"
                             "expect(a['step'].tolist() == " + py_list<int64_t>(step) + ", 'step')\n"
                             "expect(a['flag'].tolist() == " + py_list<uint8_t>(flag) + ", 'flag')\n"
                             "expect(canon(a['x'].tolist()) == canon(" + py_list<double>(x) + "), 'x')\n"
                             "expect(a.tobytes().hex() == '" + raw + "', 'bytes')\n"));

  SECTION("zero rows") {
    const std::vector<npy::Column> empty{{"t", std::span<const double>{}}, {"n", std::span<const uint8_t>{}}};
    npy::write_records(dir / "e.npy", empty);
    CHECK(numpy_check(dir, "a = np.load('" + (dir / "e.npy").string() + "')\n" +
                               "expect(a.shape == (0,) and a.dtype.names == ('t', 'n'), str(a.dtype))\n"));
  }
}

TEST_CASE("npy RecordTable writes a body time series", "[npy]") {
  TempDir dir;
  npy::RecordTable series({{"t", 'f'}, {"body", 'i'}, {"x", 'f'}, {"y", 'f'}, {"theta", 'f'}, {"vx", 'f'},
                           {"vy", 'f'}, {"omega", 'f'}, {"fx", 'f'}, {"fy", 'f'}, {"torque", 'f'}});
  for (int step = 0; step < 1000; ++step) {
    for (int b = 0; b < 2; ++b) {
      const double t = step * 1e-3;
      series.append({t, b, 0.1 * b + t, 0.2, t / 7, 1, 2, 3, -t, std::sin(t), 1e-300 * step});
    }
  }
  REQUIRE(series.rows() == 2000);
  REQUIRE(series.field_count() == 11);
  CHECK(series.column<int32_t>("body")[3] == 1);
  CHECK_THROWS_WITH(series.column<double>("body"), Contains("body") && Contains("<f8"));
  const fs::path path = dir / "bodies.npy";
  series.write(path);

  const auto t = series.column<double>("t");
  const auto fy = series.column<double>("fy");
  const auto torque = series.column<double>("torque");
  CHECK(numpy_check(dir, "a = np.load('" + path.string() + "')\n" +
                             "expect(a.dtype.names == ('t', 'body', 'x', 'y', 'theta', 'vx', 'vy', 'omega', 'fx', "
                             "'fy', 'torque'), str(a.dtype.names))\n"
                             "expect(a.dtype['body'].str == '<i4' and a.dtype['t'].str == '<f8', str(a.dtype))\n"
                             "expect(a.shape == (2000,), 'shape')\n"
                             "expect(a['body'].tolist() == [0, 1] * 1000, 'body')\n"
                             "expect(canon(a['t'].tolist()) == canon(" + py_list(t) + "), 't')\n"
                             "expect(canon(a['fy'].tolist()) == canon(" + py_list(fy) + "), 'fy')\n"
                             "expect(canon(a['torque'].tolist()) == canon(" + py_list(torque) + "), 'torque')\n"
                             "expect((a['omega'] == 3.0).all(), 'omega')\n"));
}

TEST_CASE("npy RecordTable stores values exactly or refuses them", "[npy]") {
  npy::RecordTable table({{"f", 'f'}, {"i", 'i'}, {"l", 'l'}, {"u", 'u'}});
  table.append({1, 2.0, INT64_MAX, uint8_t{255}});  // integer into double, integral double into int32
  table.append({0.5, INT32_MIN, -3.0, 0});
  REQUIRE(table.rows() == 2);
  CHECK(table.column<double>("f")[0] == 1.0);
  CHECK(table.column<int32_t>("i")[1] == INT32_MIN);
  CHECK(table.column<int64_t>("l")[0] == INT64_MAX);
  CHECK(table.column<int64_t>("l")[1] == -3);

  CHECK_THROWS_WITH(table.append({0.0, 2.5, 0, 0}), Contains("2.5") && Contains("'i'"));
  CHECK_THROWS_WITH(table.append({0.0, 0, 0, 256}), Contains("256") && Contains("'u'"));
  CHECK_THROWS_WITH(table.append({0.0, int64_t{INT32_MAX} + 1, 0, 0}), Contains("2147483648"));
  CHECK_THROWS_WITH(table.append({0.0, 0, 0x1p63, 0}), Contains("'l'"));
  CHECK_THROWS_WITH(table.append({0.0, 0, 0, std::nan("")}), Contains("'u'"));
  CHECK_THROWS_WITH(table.append({0.0, 0, 0, uint64_t{1} << 63}), Contains("9223372036854775808"));
  CHECK_THROWS_WITH(table.append({0.0, 0, 0}), Contains("3 values") && Contains("4 fields"));
  // A refused row leaves no partial row behind.
  CHECK(table.rows() == 2);
  for (std::size_t i = 0; i < table.field_count(); ++i) CHECK(table.columns()[i].values.index() == i);
  CHECK(table.column<uint8_t>("u").size() == 2);

  CHECK_THROWS_WITH(npy::RecordTable({{"a", 'f'}, {"b", 'd'}}), Contains("'b'") && Contains("'d'"));
  CHECK_THROWS_WITH(npy::RecordTable({{"a", 'f'}, {"a", 'i'}}), Contains("duplicate") && Contains("'a'"));
  CHECK_THROWS_AS(npy::RecordTable({}), std::invalid_argument);

  table.clear();
  CHECK(table.rows() == 0);
  CHECK(table.column<double>("f").empty());
}

TEST_CASE("npy header longer than 65535 bytes switches to format 2.0", "[npy]") {
  TempDir dir;
  constexpr int fields = 5000;  // ~19 header bytes each
  std::vector<uint8_t> values(fields);
  std::vector<npy::Column> columns;
  for (int i = 0; i < fields; ++i) {
    values[std::size_t(i)] = uint8_t(i % 251);
    std::string name(1, 'c');  // appended, not "c" + ..., which trips a GCC 12 -Wrestrict false positive
    name += std::to_string(i);
    columns.push_back({std::move(name), std::span<const uint8_t>(&values[std::size_t(i)], 1)});
  }
  const fs::path path = dir / "wide.npy";
  npy::write_records(path, columns);
  const std::string file = read_bytes(path);
  REQUIRE(file.size() > 65536);
  CHECK(file[6] == 2);
  CHECK(file[7] == 0);
  const std::size_t length = std::size_t(uint8_t(file[8])) | std::size_t(uint8_t(file[9])) << 8 |
                             std::size_t(uint8_t(file[10])) << 16 | std::size_t(uint8_t(file[11])) << 24;
  CHECK((12 + length) % 64 == 0);
  CHECK(file.size() == 12 + length + fields);
  // numpy >= 1.24 refuses headers over 10000 bytes unless told the file is trusted.
  CHECK(numpy_check(dir, "a = np.load('" + path.string() + "', max_header_size=200000)\n" +
                             "expect(len(a.dtype.names) == 5000 and a.dtype.names[4999] == 'c4999', 'names')\n"
                             "expect([int(a[0][i]) for i in range(5000)] == [i % 251 for i in range(5000)], 'values')\n"));
}

TEST_CASE("npy rejects a shape that does not match the data", "[npy]") {
  TempDir dir;
  const std::vector<double> five(5, 1.0);
  CHECK_THROWS_AS(npy::write_array<double>(dir / "bad.npy", five, {2, 3}), std::invalid_argument);
  CHECK_THROWS_WITH(npy::write_array<double>(dir / "bad.npy", five, {2, 3}), Contains("6") && Contains("5"));
  CHECK_THROWS_WITH(npy::write_array<double>(dir / "bad.npy", five, {}), Contains("1 elements") && Contains("5"));
  const std::size_t huge = std::size_t{1} << 40;
  CHECK_THROWS_WITH(npy::write_array<double>(dir / "bad.npy", five, {huge, huge}), Contains("overflow"));
  CHECK(dir.entries() == std::vector<std::string>{});
}

TEST_CASE("npy rejects columns of different lengths or with bad names", "[npy]") {
  TempDir dir;
  const std::vector<double> three(3), two(2);
  const std::vector<int32_t> ints(3);
  const fs::path path = dir / "bad.npy";
  auto write = [&](std::vector<npy::Column> columns) { npy::write_records(path, columns); };

  CHECK_THROWS_AS(write({{"t", three}, {"x", two}}), std::invalid_argument);
  CHECK_THROWS_WITH(write({{"t", three}, {"body", ints}, {"x", two}}),
                    Contains("'x'") && Contains("2 values") && Contains("'t' has 3"));
  CHECK_THROWS_WITH(write({{"t", three}, {"", ints}}), Contains("column 1") && Contains("empty"));
  CHECK_THROWS_WITH(write({{"t", three}, {"t", ints}}), Contains("duplicate") && Contains("'t'"));
  CHECK_THROWS_WITH(write({{"it's", three}}), Contains("it's"));
  CHECK_THROWS_WITH(write({{"a\nb", three}}), Contains("printable"));
  CHECK_THROWS_WITH(write({}), Contains("no columns"));
  CHECK(dir.entries() == std::vector<std::string>{});
}

TEST_CASE("atomic write into a missing directory throws and leaves nothing", "[npy]") {
  TempDir dir;
  const fs::path path = dir / "missing" / "out.npy";
  CHECK_THROWS_WITH(write_file_atomically(path, "bytes"),
                    Contains(path.string()) && Contains("No such file or directory"));
  const std::vector<int32_t> values{1, 2, 3};
  CHECK_THROWS_AS(npy::write_array<int32_t>(path, values, {3}), std::runtime_error);
  CHECK_FALSE(fs::exists(dir / "missing"));
  CHECK(dir.entries() == std::vector<std::string>{});
}

TEST_CASE("atomic write keeps the old file when the fill fails midway", "[npy]") {
  TempDir dir;
  const fs::path path = dir / "out.bin";
  const std::string old_bytes = "old contents\n";
  write_file_atomically(path, old_bytes);
  REQUIRE(read_bytes(path) == old_bytes);
  const std::string block(100000, 'x');  // larger than the stream buffer, so bytes reach the temporary

  SECTION("the callback throws") {
    struct Interrupted : std::exception {};
    CHECK_THROWS_AS(write_file_atomically(path,
                                          [&](std::ostream& out) {
                                            out << "new";
                                            out.write(block.data(), std::streamsize(block.size()));
                                            throw Interrupted{};
                                          }),
                    Interrupted);
  }
  SECTION("the callback leaves the stream failed") {
    CHECK_THROWS_WITH(write_file_atomically(path,
                                            [&](std::ostream& out) {
                                              out.write(block.data(), std::streamsize(block.size()));
                                              out.setstate(std::ios::badbit);
                                            }),
                      Contains(path.string()) && Contains("write failed"));
  }
  SECTION("the target is a directory") {
    const fs::path target = dir / "sub";
    fs::create_directory(target);
    CHECK_THROWS_WITH(write_file_atomically(target, block), Contains(target.string()) && Contains("rename failed"));
    CHECK(fs::is_empty(target));
    fs::remove(target);
  }
  CHECK(read_bytes(path) == old_bytes);
  CHECK(dir.entries() == std::vector<std::string>{"out.bin"});
}

TEST_CASE("atomic write replaces a file whole and leaves no temporary", "[npy]") {
  TempDir dir;
  const fs::path path = dir / "out.bin";
  write_file_atomically(path, "a much longer old file that the new one must not inherit a tail from");

  // Small and large writes mixed, crossing the stream buffer in both ways.
  std::string expected;
  std::mt19937 rng(7);
  write_file_atomically(path, [&](std::ostream& out) {
    for (int i = 0; i < 200; ++i) {
      const std::string chunk(rng() % 20000, char('a' + i % 26));
      out << i << ' ';
      out.write(chunk.data(), std::streamsize(chunk.size()));
      expected += std::to_string(i) + ' ' + chunk;
    }
  });
  CHECK(read_bytes(path) == expected);
  CHECK(dir.entries() == std::vector<std::string>{"out.bin"});

  write_file_atomically(path, std::string_view{});
  CHECK(fs::file_size(path) == 0);
  CHECK(dir.entries() == std::vector<std::string>{"out.bin"});
}
