// The one mean, median and nearest-rank quantile the service and the benchmarks report.

#include "decant/core/statistics.hpp"
#include "decant/core/error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace decant {
namespace {

TEST(Statistics, EmptySamplesGiveZero) {
  EXPECT_EQ(mean({}), 0.0);
  EXPECT_EQ(median({}), 0.0);
  EXPECT_EQ(nearestRankQuantile({}, 0.5), 0.0);
}

TEST(Statistics, MedianAndMeanByHand) {
  EXPECT_DOUBLE_EQ(mean({1.0, 2.0, 6.0}), 3.0);
  EXPECT_DOUBLE_EQ(median({5.0, 1.0, 3.0}), 3.0);
  EXPECT_DOUBLE_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);  // the two middle values' mean
  EXPECT_DOUBLE_EQ(median({7.0}), 7.0);
}

TEST(Statistics, NearestRankQuantileByHand) {
  // Ten values 1..10: the q-quantile is the ceil(10 q)-th smallest.
  const std::vector<double> v{10, 3, 7, 1, 9, 2, 8, 4, 6, 5};
  EXPECT_DOUBLE_EQ(nearestRankQuantile(v, 0.5), 5.0);
  EXPECT_DOUBLE_EQ(nearestRankQuantile(v, 0.9), 9.0);
  EXPECT_DOUBLE_EQ(nearestRankQuantile(v, 0.91), 10.0);
  EXPECT_DOUBLE_EQ(nearestRankQuantile(v, 0.99), 10.0);
  EXPECT_DOUBLE_EQ(nearestRankQuantile(v, 0.1), 1.0);
  EXPECT_DOUBLE_EQ(nearestRankQuantile(v, 0.11), 2.0);
  // Outside (0, 1]: the extremes; NaN as 0.
  EXPECT_DOUBLE_EQ(nearestRankQuantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(nearestRankQuantile(v, -3.0), 1.0);
  EXPECT_DOUBLE_EQ(nearestRankQuantile(v, 1.0), 10.0);
  EXPECT_DOUBLE_EQ(nearestRankQuantile(v, 7.0), 10.0);
  EXPECT_DOUBLE_EQ(nearestRankQuantile(v, std::nan("")), 1.0);
}

TEST(Statistics, NearestRankQuantileAgreesWithSortingOnRandomSamples) {
  std::mt19937_64 random(5);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  for (std::size_t n : {1u, 2u, 3u, 17u, 100u, 1001u}) {
    std::vector<double> v(n);
    for (double& x : v) x = value(random);
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    for (const double q : {0.01, 0.25, 0.5, 0.9, 0.99}) {
      const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(n)));
      EXPECT_EQ(nearestRankQuantile(v, q), sorted[std::max<std::size_t>(rank, 1) - 1]) << n << " " << q;
    }
    EXPECT_EQ(median(v), n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2])) << n;
  }
}

TEST(Statistics, WilsonIntervalMatchesPublishedValues) {
  // Newcombe 1998, Table I: 81 of 263 gives 0.2553-0.3662 (95 %); 15 of 148 gives 0.0624-0.1605.
  const auto [low, high] = wilsonInterval(81, 263);
  EXPECT_NEAR(low, 0.2553, 5e-5);
  EXPECT_NEAR(high, 0.3662, 5e-5);
  const auto [low2, high2] = wilsonInterval(15, 148);
  EXPECT_NEAR(low2, 0.0624, 5e-5);
  EXPECT_NEAR(high2, 0.1605, 5e-5);
  // All or nothing stays inside [0, 1] and is not a point.
  const auto all = wilsonInterval(30, 30);
  EXPECT_DOUBLE_EQ(all.second, 1.0);
  EXPECT_LT(all.first, 1.0);
  EXPECT_GT(all.first, 0.85);
  const auto none = wilsonInterval(0, 30);
  EXPECT_DOUBLE_EQ(none.first, 0.0);
  EXPECT_GT(none.second, 0.0);
  EXPECT_EQ(wilsonInterval(0, 0), std::make_pair(0.0, 1.0));
}

TEST(Statistics, WilsonIntervalRefusesImpossibleCounts) {
  EXPECT_THROW(wilsonInterval(5, 4), InvalidArgument);
  EXPECT_THROW(wilsonInterval(-1, 4), InvalidArgument);
  EXPECT_THROW(wilsonInterval(1, -4), InvalidArgument);
  EXPECT_THROW(wilsonInterval(1, 4, 0.0), InvalidArgument);
}

}  // namespace
}  // namespace decant
