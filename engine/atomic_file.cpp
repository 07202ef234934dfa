#include "engine/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <system_error>
#include <vector>

namespace ibsph {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const fs::path& path, const std::string& what, int err) {
  std::string message = "write_file_atomically: " + what + " for '" + path.string() + "'";
  if (err != 0) message += ": " + std::generic_category().message(err);
  throw std::runtime_error(message);
}

// Writes every byte, retrying short writes and EINTR. Returns 0 or the errno of the failure.
int write_all(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t written = ::write(fd, data, n);
    if (written < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (written == 0) return EIO;  // cannot happen for regular files; avoid spinning if it does
    data += written;
    n -= std::size_t(written);
  }
  return 0;
}

// A streambuf straight onto a POSIX file descriptor. std::ofstream would do the buffering too,
// but it gives no access to the descriptor (needed for fsync) and drops errno, which is the one
// thing that tells a full disk from a missing directory.
class FdStreamBuf final : public std::streambuf {
 public:
  explicit FdStreamBuf(int fd) : fd_(fd), buffer_(std::size_t{1} << 16) {
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  // errno of the first failed write, 0 if none failed.
  [[nodiscard]] int error() const { return error_; }

 protected:
  int_type overflow(int_type ch) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }

  std::streamsize xsputn(const char* s, std::streamsize n) override {
    // Large blocks (particle arrays) skip the copy into the buffer.
    if (std::size_t(n) < buffer_.size()) return std::streambuf::xsputn(s, n);
    if (!drain() || !put(s, std::size_t(n))) return 0;
    return n;
  }

  int sync() override { return drain() ? 0 : -1; }

 private:
  bool put(const char* data, std::size_t n) {
    if (error_ == 0) error_ = write_all(fd_, data, n);
    return error_ == 0;
  }
  bool drain() {
    const bool ok = put(pbase(), std::size_t(pptr() - pbase()));
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return ok;
  }

  int fd_;
  int error_ = 0;
  std::vector<char> buffer_;
};

// Owns the temporary until it has been renamed: closes the descriptor and unlinks the file on
// every exit path that does not reach commit().
class Temporary {
 public:
  Temporary(int fd, fs::path path) : fd_(fd), path_(std::move(path)) {}
  Temporary(const Temporary&) = delete;
  Temporary& operator=(const Temporary&) = delete;
  ~Temporary() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) ::unlink(path_.c_str());
  }
  [[nodiscard]] int fd() const { return fd_; }
  [[nodiscard]] const fs::path& path() const { return path_; }
  // close() can report a deferred write error (NFS, quota), so it is checked, not left to ~.
  int close() {
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc == 0 ? 0 : errno;
  }
  void commit() { committed_ = true; }

 private:
  int fd_;
  fs::path path_;
  bool committed_ = false;
};

// `.<name>.tmp.<pid>.<n>`: hidden, recognisably ours, and unique per process and call, so two
// threads writing the same path do not share a temporary (the last rename wins, both whole).
// Built by appending: `"." + std::string` trips a GCC 12 -Wrestrict false positive.
fs::path temporary_for(const fs::path& path) {
  static std::atomic<unsigned long> sequence{0};
  std::string name(".");
  name += path.filename().string();
  name += ".tmp.";
  name += std::to_string(::getpid());
  name += '.';
  name += std::to_string(sequence.fetch_add(1, std::memory_order_relaxed));
  return path.parent_path() / name;
}

// Makes the rename itself durable. Best effort: the data is already safe and in place, and some
// filesystems refuse fsync on directories, so a failure here is not worth failing the write.
void sync_directory(const fs::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_file_atomically(const fs::path& path, const std::function<void(std::ostream&)>& fill) {
  if (path.filename().empty()) fail(path, "no file name", 0);
  const fs::path temp_path = temporary_for(path);
  const int fd = ::open(temp_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int err = errno;  // captured before building the message can disturb it
    fail(path, "cannot create temporary '" + temp_path.string() + "'", err);
  }
  Temporary temp(fd, temp_path);

  {
    FdStreamBuf buffer(temp.fd());
    std::ostream out(&buffer);
    fill(out);
    out.flush();
    if (!out) fail(path, "write failed", buffer.error());
  }
  if (::fsync(temp.fd()) != 0) {
    const int err = errno;
    fail(path, "fsync failed", err);
  }
  if (const int err = temp.close(); err != 0) fail(path, "close failed", err);
  if (::rename(temp.path().c_str(), path.c_str()) != 0) {
    const int err = errno;
    fail(path, "rename failed", err);
  }
  temp.commit();
  sync_directory(path.parent_path());
}

void write_file_atomically(const fs::path& path, std::string_view bytes) {
  write_file_atomically(path, [bytes](std::ostream& out) { out.write(bytes.data(), std::streamsize(bytes.size())); });
}

}  // namespace ibsph
