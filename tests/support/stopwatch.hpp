#pragma once
// Wall seconds since construction: the long physics tests print how long they took, so that a
// slow machine or a slow change shows in the log (never a pass mark).
#include <chrono>

class Stopwatch {
 public:
  [[nodiscard]] double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};
