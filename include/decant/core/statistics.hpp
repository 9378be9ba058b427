#pragma once
// Summary statistics of a sample, one definition each for the service's call statistics, the
// benchmarks and the tests: the mean, the median, the nearest-rank quantile and the Wilson interval
// of a rate.

#include <utility>
#include <vector>

namespace decant {

/// Arithmetic mean (0 for an empty sample).
double mean(const std::vector<double>& values);
/// Median: the middle value, or the mean of the two middle ones (0 for an empty sample).
double median(std::vector<double> values);
/// The q-quantile by the nearest-rank rule: the ceil(q n)-th smallest of n values (the smallest
/// for q <= 0, the largest for q >= 1; 0 for an empty sample). p50 and p99 in the service's stats
/// and the benchmarks' p90 and p99 are this.
double nearestRankQuantile(std::vector<double> values, double q);
/// The Wilson score interval [low, high] of a binomial rate with `successes` of `trials` at the
/// normal quantile `z` (1.959963984540054: 95 %); [0, 1] for no trials. Throws InvalidArgument
/// ("successes", "trials", "z") for negative counts, successes above trials or z <= 0.
std::pair<double, double> wilsonInterval(long successes, long trials, double z = 1.959963984540054);

}  // namespace decant
