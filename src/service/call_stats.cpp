#include "call_stats.hpp"

#include <algorithm>
#include <cmath>

namespace decant::service_detail {

namespace {

/// The q-quantile of a sample by the nearest-rank rule (0 for an empty sample).
double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
  const std::size_t index = std::min(values.size() - 1, rank == 0 ? 0 : rank - 1);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(index), values.end());
  return values[index];
}

}  // namespace

void CallStats::record(const std::string& method, double milliseconds, bool error) {
  std::lock_guard lock(mutex_);
  Method& m = methods_[method];
  ++m.requests;
  if (error) ++m.errors;
  if (m.latencies.size() < kWindow) {
    m.latencies.push_back(milliseconds);
  } else {
    m.latencies[m.next] = milliseconds;
    m.next = (m.next + 1) % kWindow;
  }
}

void CallStats::write(v1::StatsResponse* out) const {
  std::lock_guard lock(mutex_);
  for (const auto& [name, m] : methods_) {
    v1::CallStats& stats = (*out->mutable_calls())[name];
    stats.set_requests(m.requests);
    stats.set_errors(m.errors);
    stats.set_p50_ms(quantile(m.latencies, 0.5));
    stats.set_p99_ms(quantile(m.latencies, 0.99));
  }
}

}  // namespace decant::service_detail
