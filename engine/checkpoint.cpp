#include "engine/checkpoint.hpp"

#include <fstream>
#include <iterator>

#include "engine/atomic_file.hpp"

namespace ibsph {

namespace {

constexpr char magic[8] = {'I', 'B', 'S', 'P', 'H', 'C', 'K', 'P'};
constexpr uint32_t byte_order_mark = 0x01020304;
constexpr std::size_t header_size = 32;

uint64_t fnv1a(std::string_view bytes) {
  uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= uint64_t(static_cast<unsigned char>(c));
    h *= 1099511628211ull;
  }
  return h;
}

template <class T>
T read_at(const std::string& bytes, std::size_t offset) {
  T value;
  std::memcpy(&value, bytes.data() + offset, sizeof value);
  return value;
}

}  // namespace

void CheckpointReader::fail(const std::string& what) const {
  throw CheckpointError("checkpoint " + source_ + ": " + what);
}

void write_checkpoint_file(const std::filesystem::path& path, const CheckpointWriter& payload) {
  const std::string& body = payload.bytes();
  CheckpointWriter header;
  header.put_bytes(magic, sizeof magic);
  header.put(checkpoint_version);
  header.put(byte_order_mark);
  header.put(uint64_t(body.size()));
  header.put(fnv1a(body));
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(header.bytes().data(), std::streamsize(header.bytes().size()));
    out.write(body.data(), std::streamsize(body.size()));
  });
}

CheckpointReader read_checkpoint_file(const std::filesystem::path& path) {
  const std::string source = path.string();
  const auto fail = [&](const std::string& what) -> void { throw CheckpointError("checkpoint " + source + ": " + what); };
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail("no such file (nothing to resume)");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot be opened");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) fail("read error");
  if (bytes.size() < header_size || std::memcmp(bytes.data(), magic, sizeof magic) != 0) {
    fail("not a checkpoint file (bad magic)");
  }
  const auto version = read_at<uint32_t>(bytes, 8);
  if (version != checkpoint_version) {
    fail("format version " + std::to_string(version) + "; this engine reads version " +
         std::to_string(checkpoint_version));
  }
  if (read_at<uint32_t>(bytes, 12) != byte_order_mark) fail("written on a machine of another byte order");
  const auto length = read_at<uint64_t>(bytes, 16);
  if (length != bytes.size() - header_size) {
    fail("payload of " + std::to_string(bytes.size() - header_size) + " bytes, the header says " +
         std::to_string(length) + " (truncated?)");
  }
  std::string payload = bytes.substr(header_size);
  if (fnv1a(payload) != read_at<uint64_t>(bytes, 24)) fail("payload hash mismatch (corrupted file)");
  return CheckpointReader(std::move(payload), source);
}

}  // namespace ibsph
