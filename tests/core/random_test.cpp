#include "decant/core/error.hpp"
#include "decant/core/random.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace decant {
namespace {

TEST(RandomStream, SameSeedSameSequence) {
  RandomStream a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    differs |= x != c.uniform();
  }
  EXPECT_TRUE(differs);
}

TEST(RandomStream, UniformAndNormalMoments) {
  RandomStream random(1);
  const int n = 200000;
  double sum = 0, sum_sq = 0, nsum = 0, nsum_sq = 0;
  for (int i = 0; i < n; ++i) {
    const double u = random.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum_sq += u * u;
    const double z = random.normal();
    nsum += z;
    nsum_sq += z * z;
  }
  // Standard errors: mean 1/sqrt(12 n) ~ 6.5e-4, normal mean 1/sqrt(n) ~ 2.2e-3; allow 5 sigma.
  EXPECT_NEAR(sum / n, 0.5, 3.3e-3);
  EXPECT_NEAR(sum_sq / n - std::pow(sum / n, 2), 1.0 / 12.0, 2e-3);
  EXPECT_NEAR(nsum / n, 0.0, 1.1e-2);
  EXPECT_NEAR(nsum_sq / n, 1.0, 1.6e-2);
}

TEST(RandomStream, ChildrenAreReproducibleAndDistinct) {
  const RandomStream parent(5);
  RandomStream a = parent.child(1), b = parent.child(1), c = parent.child(2);
  EXPECT_EQ(a.nextWord(), b.nextWord());
  EXPECT_NE(parent.child(1).nextWord(), c.nextWord());
}

TEST(RandomStream, UniformIndexCoversRangeAndRefusesZero) {
  RandomStream random(3);
  std::set<std::uint64_t> seen;
  for (int i = 0; i < 1000; ++i) {
    const auto k = random.uniformIndex(7);
    ASSERT_LT(k, 7u);
    seen.insert(k);
  }
  EXPECT_EQ(seen.size(), 7u);
  EXPECT_THROW(random.uniformIndex(0), InvalidArgument);
}

}  // namespace
}  // namespace decant
