// FeatureIndex, the experience store's private nearest-situation index (learners/feature_index.hpp),
// against brute force: a sort of every point by ranksBefore. Seeded random data in several
// dimensions and sizes (tree only, tail only, both), exact ties (duplicate points, lattice
// distances) broken newest first then by larger id, the empty index, k = 0 and k beyond the size,
// and the tail's rebuild rule.

#include "../../learners/feature_index.hpp"

#include "decant/core/random.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace decant::detail {
namespace {

/// The points an index was given, kept for the brute-force answer.
struct Points {
  int dimension = 0;
  std::vector<std::int64_t> ids;
  std::vector<double> times;
  std::vector<double> coords;

  void add(FeatureIndex& index, std::int64_t id, double time, const std::vector<double>& x) {
    ids.push_back(id);
    times.push_back(time);
    coords.insert(coords.end(), x.begin(), x.end());
    index.add(id, time, x.data());
  }

  /// Every point ranked by ranksBefore; the first k.
  std::vector<FeatureHit> bruteForce(const std::vector<double>& query, std::size_t k) const {
    std::vector<FeatureHit> all;
    for (std::size_t i = 0; i < ids.size(); ++i)
      all.push_back({ids[i], times[i],
                     squaredDistance(query.data(), coords.data() + i * static_cast<std::size_t>(dimension), dimension)});
    std::sort(all.begin(), all.end(), ranksBefore);
    all.resize(std::min(k, all.size()));
    return all;
  }
};

std::vector<double> uniformPoint(RandomStream& rng, int dimension, double lo, double hi) {
  std::vector<double> x(static_cast<std::size_t>(dimension));
  for (double& v : x) v = rng.uniform(lo, hi);
  return x;
}

/// The index's answer equals brute force hit by hit: same ids, times and squared distances.
void expectSameAnswer(const FeatureIndex& index, const Points& points, const std::vector<double>& query,
                      std::size_t k) {
  const std::vector<FeatureHit> got = index.nearest(query.data(), k);
  const std::vector<FeatureHit> want = points.bruteForce(query, k);
  ASSERT_EQ(got.size(), want.size()) << "k = " << k;
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(got[i].id, want[i].id) << "rank " << i << " of k = " << k;
    EXPECT_EQ(got[i].time, want[i].time) << "rank " << i;
    EXPECT_EQ(got[i].distance2, want[i].distance2) << "rank " << i;
  }
}

TEST(FeatureIndex, SquaredDistanceAndRankOrder) {
  const double a[] = {1.0, 2.0, 3.0}, b[] = {2.0, 0.0, 3.0};
  EXPECT_EQ(squaredDistance(a, b, 3), 5.0);
  EXPECT_EQ(squaredDistance(a, b, 1), 1.0);  // only the first coordinate
  const FeatureHit near{1, 10.0, 1.0}, far{2, 20.0, 2.0}, near_newer{3, 11.0, 1.0}, near_same_time{4, 10.0, 1.0};
  EXPECT_TRUE(ranksBefore(near, far));             // nearer first
  EXPECT_FALSE(ranksBefore(far, near));
  EXPECT_TRUE(ranksBefore(near_newer, near));      // equally near: newer first
  EXPECT_TRUE(ranksBefore(near_same_time, near));  // same time: larger id first
  EXPECT_FALSE(ranksBefore(near, near));           // a strict order
}

TEST(FeatureIndex, EmptyIndexAndZeroKAnswerNothing) {
  FeatureIndex index(4);
  EXPECT_EQ(index.dimension(), 4);
  EXPECT_EQ(index.size(), 0u);
  const std::vector<double> query{0.0, 0.0, 0.0, 0.0};
  EXPECT_TRUE(index.nearest(query.data(), 5).empty());
  index.rebuild();  // a tree over nothing
  EXPECT_TRUE(index.nearest(query.data(), 5).empty());
  const std::vector<double> x{1.0, 2.0, 3.0, 4.0};
  index.add(7, 1.0, x.data());
  EXPECT_TRUE(index.nearest(query.data(), 0).empty());
  const std::vector<FeatureHit> one = index.nearest(query.data(), 5);  // k beyond the size
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].id, 7);
  EXPECT_EQ(one[0].distance2, 30.0);
}

// Tree only (after rebuild), tail only (no rebuild) and both (a tree, then more in the tail), in
// 1, 3 and 12 dimensions, for k from 1 to beyond the size; queries inside and outside the data.
TEST(FeatureIndex, MatchesBruteForceOnSeededRandomData) {
  RandomStream rng(20240517);
  for (const int dimension : {1, 3, 12}) {
    for (const std::size_t count : {std::size_t{5}, std::size_t{40}, std::size_t{1500}}) {
      FeatureIndex index(dimension);
      Points points{dimension, {}, {}, {}};
      std::int64_t id = 0;
      for (std::size_t i = 0; i < count; ++i) points.add(index, ++id, rng.uniform(0.0, 1e6), uniformPoint(rng, dimension, -1.0, 1.0));
      SCOPED_TRACE(testing::Message() << "dimension " << dimension << ", " << count << " points");
      // Tail only.
      ASSERT_EQ(index.tailSize(), count);
      for (int q = 0; q < 10; ++q)
        for (const std::size_t k : {std::size_t{1}, std::size_t{5}, std::size_t{17}, count + 3})
          expectSameAnswer(index, points, uniformPoint(rng, dimension, -1.5, 1.5), k);
      // Tree only.
      index.rebuild();
      ASSERT_EQ(index.tailSize(), 0u);
      ASSERT_EQ(index.size(), count);
      for (int q = 0; q < 20; ++q)
        for (const std::size_t k : {std::size_t{1}, std::size_t{5}, std::size_t{17}, count + 3})
          expectSameAnswer(index, points, uniformPoint(rng, dimension, -1.5, 1.5), k);
      // Tree and tail: new points, some near the queries, stay in the tail below the rebuild share.
      for (std::size_t i = 0; i < 60; ++i) points.add(index, ++id, rng.uniform(0.0, 1e6), uniformPoint(rng, dimension, -0.2, 0.2));
      index.settle();
      ASSERT_EQ(index.tailSize(), 60u);
      for (int q = 0; q < 20; ++q)
        for (const std::size_t k : {std::size_t{1}, std::size_t{5}, std::size_t{17}})
          expectSameAnswer(index, points, uniformPoint(rng, dimension, -0.3, 0.3), k);
    }
  }
}

// Exact ties: many copies of the same point (more than a leaf holds, so no plane separates them)
// with equal and different times, and a lattice whose distances tie exactly across tree cells.
TEST(FeatureIndex, TiesRankNewestFirstThenLargerIdAsBruteForce) {
  RandomStream rng(7);
  FeatureIndex index(2);
  Points points{2, {}, {}, {}};
  std::int64_t id = 0;
  for (int i = 0; i < 3 * static_cast<int>(FeatureIndex::kLeafSize); ++i)
    points.add(index, ++id, static_cast<double>(rng.uniformIndex(5)), {0.25, -0.5});  // times 0..4: ties in time too
  for (int x = -6; x <= 6; ++x)
    for (int y = -6; y <= 6; ++y) points.add(index, ++id, static_cast<double>(rng.uniformIndex(3)), {0.5 * x, 0.5 * y});
  for (const bool tree : {false, true}) {
    if (tree) index.rebuild();
    SCOPED_TRACE(tree ? "tree" : "tail");
    for (const std::vector<double>& query :
         {std::vector<double>{0.25, -0.5}, std::vector<double>{0.0, 0.0}, std::vector<double>{0.25, 0.25},
          std::vector<double>{3.0, 3.0}, std::vector<double>{-0.25, 1.75}})
      for (const std::size_t k : {std::size_t{1}, std::size_t{4}, std::size_t{10}, std::size_t{49}, std::size_t{60}})
        expectSameAnswer(index, points, query, k);
  }
  // The copies themselves: nearest to their own point, newest first, larger id among equal times.
  const std::vector<double> at{0.25, -0.5};
  const std::vector<FeatureHit> hits = index.nearest(at.data(), 3 * FeatureIndex::kLeafSize);
  ASSERT_EQ(hits.size(), 3 * FeatureIndex::kLeafSize);
  for (std::size_t i = 0; i < hits.size(); ++i) {
    EXPECT_EQ(hits[i].distance2, 0.0);
    EXPECT_LE(hits[i].id, static_cast<std::int64_t>(3 * FeatureIndex::kLeafSize));
    if (i > 0) {
      EXPECT_TRUE(ranksBefore(hits[i - 1], hits[i])) << i;
    }
  }
}

// settle() leaves a tail up to max(kMinTail, size of the tree / kTailFraction) and rebuilds
// beyond it; the answers are the same before and after.
TEST(FeatureIndex, SettleRebuildsOnlyWhenTheTailOutgrowsItsShare) {
  RandomStream rng(99);
  FeatureIndex index(3);
  Points points{3, {}, {}, {}};
  std::int64_t id = 0;
  for (std::size_t i = 0; i < FeatureIndex::kMinTail; ++i) {
    ++id;
    points.add(index, id, static_cast<double>(id), uniformPoint(rng, 3, 0.0, 1.0));
  }
  index.settle();
  EXPECT_EQ(index.tailSize(), FeatureIndex::kMinTail);  // not beyond kMinTail yet
  ++id;
  points.add(index, id, static_cast<double>(id), uniformPoint(rng, 3, 0.0, 1.0));
  index.settle();
  EXPECT_EQ(index.tailSize(), 0u);  // kMinTail + 1 > kMinTail: rebuilt
  const std::size_t tree = index.size();
  ASSERT_EQ(tree, FeatureIndex::kMinTail + 1);
  for (std::size_t i = 0; i < FeatureIndex::kMinTail; ++i) {
    ++id;
    points.add(index, id, static_cast<double>(id), uniformPoint(rng, 3, 0.0, 1.0));
  }
  index.settle();
  EXPECT_EQ(index.tailSize(), FeatureIndex::kMinTail);  // kMinTail > tree / kTailFraction, but not beyond kMinTail
  for (int q = 0; q < 20; ++q) expectSameAnswer(index, points, uniformPoint(rng, 3, 0.0, 1.0), 8);
  ++id;
  points.add(index, id, static_cast<double>(id), uniformPoint(rng, 3, 0.0, 1.0));
  index.settle();
  EXPECT_EQ(index.tailSize(), 0u);
  EXPECT_EQ(index.size(), points.ids.size());
  for (int q = 0; q < 20; ++q) expectSameAnswer(index, points, uniformPoint(rng, 3, 0.0, 1.0), 8);

  // A tree large enough that its share, not kMinTail, sets the limit.
  while (index.size() < FeatureIndex::kTailFraction * (FeatureIndex::kMinTail + 100)) {
    ++id;
    points.add(index, id, static_cast<double>(id), uniformPoint(rng, 3, 0.0, 1.0));
  }
  index.rebuild();
  const std::size_t share = index.size() / FeatureIndex::kTailFraction;
  ASSERT_GT(share, FeatureIndex::kMinTail);
  for (std::size_t i = 0; i < share; ++i) {
    ++id;
    points.add(index, id, static_cast<double>(id), uniformPoint(rng, 3, 0.0, 1.0));
  }
  index.settle();
  EXPECT_EQ(index.tailSize(), share);
  ++id;
  points.add(index, id, static_cast<double>(id), uniformPoint(rng, 3, 0.0, 1.0));
  index.settle();
  EXPECT_EQ(index.tailSize(), 0u);
  for (int q = 0; q < 20; ++q) expectSameAnswer(index, points, uniformPoint(rng, 3, 0.0, 1.0), 8);
}

}  // namespace
}  // namespace decant::detail
