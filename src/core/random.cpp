#include "decant/core/random.hpp"

#include "decant/core/error.hpp"

#include <cmath>

namespace decant {

namespace {
// SplitMix64 finaliser: decorrelates nearby seeds and derives child seeds.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
}  // namespace

RandomStream::RandomStream(std::uint64_t seed) : seed_(seed), engine_(mix(seed)) {}

double RandomStream::uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

double RandomStream::uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

std::uint64_t RandomStream::uniformIndex(std::uint64_t n) {
  require(n > 0, "n", "must be positive");
  // Rejection sampling keeps the result exactly uniform.
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  std::uint64_t word;
  do word = engine_();
  while (word >= limit);
  return word % n;
}

double RandomStream::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u, v, s;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double factor = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * factor;
  has_spare_ = true;
  return u * factor;
}

Eigen::VectorXd RandomStream::uniformVector(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  require(lo.size() == hi.size(), "hi", "size differs from lo");
  Eigen::VectorXd x(lo.size());
  for (Eigen::Index i = 0; i < lo.size(); ++i) x[i] = uniform(lo[i], hi[i]);
  return x;
}

RandomStream RandomStream::child(std::uint64_t id) const { return RandomStream(mix(seed_ ^ mix(id + 1))); }

}  // namespace decant
