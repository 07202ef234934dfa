#pragma once
// What the tests that run scenario binaries and analysis scripts share: a temporary folder,
// shell quoting, running a command with its output captured, the numpy interpreter.
#include "temp_dir.hpp"
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

namespace ibsph::test_support {

namespace fs = std::filesystem;



// Built by appending: "'" + std::string trips a GCC 12 -Wrestrict false positive.
inline std::string quoted(const std::string& s) {
  std::string q(1, '\'');
  q += s;
  q += '\'';
  return q;
}
inline std::string quoted(const fs::path& p) { return quoted(p.string()); }

inline std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Result {
  int status = -1;  // exit status, -1 if killed
  std::string out;  // stdout and stderr
};

// Runs a shell command with stdout and stderr captured into `log`.
inline Result run(const std::string& command, const fs::path& log) {
  const int rc = std::system((command + " > " + quoted(log) + " 2>&1").c_str());
  Result r;
  r.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  r.out = read_text(log);
  return r;
}

inline std::string python() {
  const std::string py = IBSPH_PYTHON;
  if (py.empty()) FAIL("the analysis scripts need a python3 with numpy: configure with -DIBSPH_PYTHON=...");
  return quoted(py);
}

inline std::string script(const std::string& scenario) {
  return python() + " " + quoted(std::string(IBSPH_SOURCE_DIR) + "/scenarios/" + scenario + "/analyse.py");
}

// Runs a Python script against numpy (with json, sys, np and expect(ok, what) defined) in `dir`;
// true if it exits 0. A failed expect() prints what failed to stderr.
inline bool numpy_check(const TempDir& dir, const std::string& body) {
  const fs::path file = dir / "check.py";
  std::ofstream(file) << "import json, sys\nimport numpy as np\n\n"
                         "def expect(ok, what):\n"
                         "    if not ok:\n"
                         "        sys.stderr.write('numpy check failed: ' + what + '\\n')\n"
                         "        sys.exit(1)\n\n"
                      << body << "\n";
  return std::system((python() + " " + quoted(file)).c_str()) == 0;
}

inline bool is_png(const fs::path& path) {
  return fs::is_regular_file(path) && read_text(path).substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8);
}

}  // namespace ibsph::test_support
