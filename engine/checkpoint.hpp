#pragma once
// Checkpoint files: everything a run needs to continue bit-exactly after an interruption.
//
// A checkpoint is one binary file, written atomically (engine/atomic_file): a fixed header, then
// a payload the run driver and the solver fill in order through CheckpointWriter and read back in
// the same order through CheckpointReader.
//
//   offset  size  content
//        0     8  magic "IBSPHCKP"
//        8     4  format version (checkpoint_version), little-endian uint32
//       12     4  byte-order mark 0x01020304 as written by the host
//       16     8  payload length in bytes, uint64
//       24     8  FNV-1a 64 hash of the payload, uint64
//       32     n  payload
//
// Values are stored in host byte order (little-endian: the .npy writer requires it too); the
// byte-order mark refuses a file from another byte order. Any problem reading a checkpoint (missing,
// truncated, another format version, a corrupted payload, or a payload that does not fit the case it
// is loaded into) is a CheckpointError, an std::invalid_argument: bad input, exit code 2.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace ibsph {

inline constexpr uint32_t checkpoint_version = 1;

struct CheckpointError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Appends values to an in-memory payload.
class CheckpointWriter {
 public:
  template <class T>
    requires std::is_trivially_copyable_v<T>
  void put(const T& value) {
    put_bytes(&value, sizeof value);
  }
  void put_bytes(const void* data, std::size_t n) { bytes_.append(static_cast<const char*>(data), n); }
  void put_string(std::string_view s) {
    put(uint64_t(s.size()));
    put_bytes(s.data(), s.size());
  }
  template <class T>
  void put_array(std::span<const T> values) {
    put(uint64_t(values.size()));
    put_bytes(values.data(), values.size_bytes());
  }
  [[nodiscard]] const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

// Reads values back in the order they were put; a read past the end is a CheckpointError.
class CheckpointReader {
 public:
  CheckpointReader(std::string payload, std::string source) : bytes_(std::move(payload)), source_(std::move(source)) {}

  template <class T>
    requires std::is_trivially_copyable_v<T>
  T get() {
    T value;
    get_bytes(&value, sizeof value);
    return value;
  }
  void get_bytes(void* data, std::size_t n) {
    if (n > bytes_.size() - pos_) fail("ends early (truncated or from another engine version)");
    std::memcpy(data, bytes_.data() + pos_, n);
    pos_ += n;
  }
  std::string get_string() {
    const auto n = get<uint64_t>();
    if (n > bytes_.size() - pos_) fail("ends early (truncated or from another engine version)");
    std::string s(bytes_.data() + pos_, std::size_t(n));
    pos_ += std::size_t(n);
    return s;
  }
  // Reads an array written by put_array into `out`, which must have exactly the stored length.
  template <class T>
  void get_array(std::span<T> out, std::string_view what) {
    const auto n = get<uint64_t>();
    if (n != out.size()) {
      fail(std::string(what) + " has " + std::to_string(n) + " values; this case has " + std::to_string(out.size()));
    }
    get_bytes(out.data(), out.size_bytes());
  }
  [[nodiscard]] bool at_end() const { return pos_ == bytes_.size(); }
  [[nodiscard]] const std::string& source() const { return source_; }
  // Throws CheckpointError("checkpoint <source>: <what>").
  [[noreturn]] void fail(const std::string& what) const;

 private:
  std::string bytes_;
  std::size_t pos_ = 0;
  std::string source_;
};

// Writes header + payload to `path` atomically.
void write_checkpoint_file(const std::filesystem::path& path, const CheckpointWriter& payload);

// Reads and checks the header (magic, version, byte order, length, hash); returns a reader on
// the payload. Throws CheckpointError naming the path and what is wrong.
[[nodiscard]] CheckpointReader read_checkpoint_file(const std::filesystem::path& path);

}  // namespace ibsph
