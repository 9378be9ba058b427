#pragma once
// Monotonic time measurement and deadlines for budgets.

#include <chrono>
#include <ctime>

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

/// Seconds of CPU time the calling thread has used (CLOCK_THREAD_CPUTIME_ID): time the thread
/// spends descheduled on a busy machine does not count.
inline double threadCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

/// Measures the CPU time of the thread that constructed it (use it on that thread only).
class ThreadCpuStopwatch {
public:
  /// Starts timing now.
  ThreadCpuStopwatch() : start_(threadCpuSeconds()) {}
  /// Restarts timing now.
  void reset() { start_ = threadCpuSeconds(); }
  /// CPU seconds of this thread since construction or the last reset.
  double seconds() const { return threadCpuSeconds() - start_; }

private:
  double start_;
};

}  // namespace decant
