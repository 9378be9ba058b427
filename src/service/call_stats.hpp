#pragma once
// Per-method request counts, error counts and latency percentiles of the service (Stats call).
// Latencies are kept over a bounded window of the latest requests per method.

#include "decant/v1/planning.pb.h"

#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace decant::service_detail {

/// Thread-safe call statistics.
class CallStats {
public:
  /// Latencies kept per method (the latest ones).
  static constexpr std::size_t kWindow = 4096;
  /// Records one call of `method` that took `milliseconds`; `error` when it did not end OK.
  void record(const std::string& method, double milliseconds, bool error);
  /// Writes every method's counts and percentiles.
  void write(v1::StatsResponse* out) const;

private:
  struct Method {
    long requests = 0, errors = 0;
    std::vector<double> latencies;  ///< Ring buffer of the latest kWindow.
    std::size_t next = 0;
  };
  mutable std::mutex mutex_;
  std::map<std::string, Method> methods_;
};

}  // namespace decant::service_detail
