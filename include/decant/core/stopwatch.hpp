#pragma once
// Monotonic time measurement and deadlines for budgets.

#include <chrono>

namespace decant {

/// Measures elapsed wall time on the steady clock.
class Stopwatch {
public:
  /// Starts timing now.
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  /// Restarts timing now.
  void reset() { start_ = std::chrono::steady_clock::now(); }
  /// Seconds since construction or the last reset.
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace decant
