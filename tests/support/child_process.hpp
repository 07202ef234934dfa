#pragma once
// Child processes for the tests that drive the binaries: spawned with an argument vector (no
// shell), their stderr captured, waited for; and the byte contents of output folders.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "temp_dir.hpp"

extern char** environ;

namespace ibsph::test_support::child {

namespace fs = std::filesystem;

inline std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in.good());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every entry below `root` (relative path -> bytes; folders map to "<dir>"): a folder's whole content.
inline std::map<std::string, std::string> tree(const fs::path& root) {
  std::map<std::string, std::string> out;
  if (!fs::exists(root)) return out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    out[fs::relative(e.path(), root).string()] = e.is_directory() ? "<dir>" : read_bytes(e.path());
  }
  return out;
}

// A child process running `binary args...`, stdout to /dev/null, stderr to `stderr_path`.
inline pid_t spawn(const std::string& binary, const std::vector<std::string>& args, const fs::path& stderr_path) {
  std::vector<std::string> all{binary};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, binary.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  REQUIRE(rc == 0);
  return pid;
}

struct Outcome {
  int exit_code = -1;  // -1 if killed by a signal
  int signal = 0;      // the signal that killed it, 0 if it exited
  std::string stderr_text;
};

inline Outcome wait_for(pid_t pid, const fs::path& stderr_path) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) REQUIRE(errno == EINTR);
  Outcome o;
  if (WIFEXITED(status)) o.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) o.signal = WTERMSIG(status);
  o.stderr_text = read_bytes(stderr_path);
  return o;
}

inline Outcome run(const std::string& binary, const std::vector<std::string>& args, const TempDir& scratch) {
  static std::atomic<int> counter{0};
  const fs::path err = scratch / ("stderr_" + std::to_string(counter++) + ".txt");
  return wait_for(spawn(binary, args, err), err);
}

inline std::vector<std::string> operator+(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

inline nlohmann::json read_json(const fs::path& path) { return nlohmann::json::parse(read_bytes(path)); }

// Waits (polling) until `path` exists or the child has exited; false if it exited first.
inline bool wait_for_file(const fs::path& path, pid_t child) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(path)) return true;
    siginfo_t info{};
    if (waitid(P_PID, id_t(child), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == child) {
      return false;  // exited (and still waitable)
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  FAIL("timed out waiting for " << path);
  return false;
}

// The outputs that must be the same bytes as an uninterrupted run: the body series, the snapshot
// index and every particle snapshot.
inline void require_same_outputs(const fs::path& got, const fs::path& reference) {
  REQUIRE(read_bytes(got / "bodies.npy") == read_bytes(reference / "bodies.npy"));
  REQUIRE(read_bytes(got / "snapshots.npy") == read_bytes(reference / "snapshots.npy"));
  REQUIRE(tree(got / "snapshots") == tree(reference / "snapshots"));
}


}  // namespace ibsph::test_support::child
