#pragma once
// Seeded random streams. Every random choice in decant draws from a RandomStream it was given,
// so the same seed gives the same plan. The sequence is defined here (mt19937_64 words turned
// into doubles by our own code), not by the standard library's distributions, whose output is
// implementation-defined.

#include <Eigen/Core>

#include <cstdint>
#include <random>

namespace decant {

/// A reproducible stream of random numbers.
class RandomStream {
public:
  /// A stream fully determined by seed.
  explicit RandomStream(std::uint64_t seed = 0);

  /// The seed this stream was created with.
  std::uint64_t seed() const noexcept { return seed_; }
  /// Next raw 64-bit word.
  std::uint64_t nextWord() { return engine_(); }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform();
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi);
  /// Uniform integer in [0, n); n must be positive.
  std::uint64_t uniformIndex(std::uint64_t n);
  /// Standard normal sample (Marsaglia polar method).
  double normal();
  /// Vector of independent uniform samples within [lo_i, hi_i).
  Eigen::VectorXd uniformVector(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi);
  /// An independent child stream: the same (seed, id) always gives the same child.
  RandomStream child(std::uint64_t id) const;

private:
  std::uint64_t seed_;
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace decant
