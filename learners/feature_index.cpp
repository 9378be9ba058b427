#include "feature_index.hpp"

#include <algorithm>
#include <limits>

namespace decant::detail {

double squaredDistance(const double* a, const double* b, int dimension) {
  double sum = 0.0;
  for (int i = 0; i < dimension; ++i) {
    const double d = a[i] - b[i];
    sum += d * d;
  }
  return sum;
}

bool ranksBefore(const FeatureHit& a, const FeatureHit& b) {
  if (a.distance2 != b.distance2) return a.distance2 < b.distance2;
  if (a.time != b.time) return a.time > b.time;
  return a.id > b.id;
}

/// The k best hits so far, as a max-heap whose front is the worst of them.
class FeatureIndex::Best {
public:
  explicit Best(std::size_t k) : k_(k) { hits_.reserve(k); }
  /// Squared distance a point must not exceed to possibly enter (infinite until k are held).
  double bound() const {
    return hits_.size() < k_ ? std::numeric_limits<double>::infinity() : hits_.front().distance2;
  }
  void offer(const FeatureHit& hit) {
    if (hits_.size() < k_) {
      hits_.push_back(hit);
      std::push_heap(hits_.begin(), hits_.end(), ranksBefore);
    } else if (ranksBefore(hit, hits_.front())) {
      std::pop_heap(hits_.begin(), hits_.end(), ranksBefore);
      hits_.back() = hit;
      std::push_heap(hits_.begin(), hits_.end(), ranksBefore);
    }
  }
  std::vector<FeatureHit> sorted() && {
    std::sort_heap(hits_.begin(), hits_.end(), ranksBefore);
    return std::move(hits_);
  }

private:
  std::size_t k_;
  std::vector<FeatureHit> hits_;
};

FeatureIndex::FeatureIndex(int dimension) : dimension_(dimension) {}

void FeatureIndex::add(std::int64_t id, double time, const double* features) {
  tail_coords_.insert(tail_coords_.end(), features, features + dimension_);
  tail_ids_.push_back(id);
  tail_times_.push_back(time);
}

void FeatureIndex::settle() {
  if (tail_ids_.size() > std::max(kMinTail, tree_ids_.size() / kTailFraction)) rebuild();
}

void FeatureIndex::rebuild() {
  std::vector<double> coords = std::move(tree_coords_);
  coords.insert(coords.end(), tail_coords_.begin(), tail_coords_.end());
  std::vector<std::int64_t> ids = std::move(tree_ids_);
  ids.insert(ids.end(), tail_ids_.begin(), tail_ids_.end());
  std::vector<double> times = std::move(tree_times_);
  times.insert(times.end(), tail_times_.begin(), tail_times_.end());
  tail_coords_.clear();
  tail_ids_.clear();
  tail_times_.clear();

  const auto count = static_cast<std::uint32_t>(ids.size());
  std::vector<std::uint32_t> order(count);
  for (std::uint32_t i = 0; i < count; ++i) order[i] = i;
  nodes_.clear();
  if (count > 0) build(order, 0, count, coords);

  const auto d = static_cast<std::size_t>(dimension_);
  tree_coords_.resize(coords.size());
  tree_ids_.resize(count);
  tree_times_.resize(count);
  for (std::uint32_t pos = 0; pos < count; ++pos) {
    const std::uint32_t from = order[pos];
    std::copy_n(coords.begin() + static_cast<std::ptrdiff_t>(from * d), d,
                tree_coords_.begin() + static_cast<std::ptrdiff_t>(pos * d));
    tree_ids_[pos] = ids[from];
    tree_times_[pos] = times[from];
  }
}

// Splits at the median of the coordinate with the largest spread; a range whose points all
// coincide stays one leaf however large, since no plane separates them.
std::int32_t FeatureIndex::build(std::vector<std::uint32_t>& order, std::uint32_t begin, std::uint32_t end,
                                 const std::vector<double>& coords) {
  const auto index = static_cast<std::int32_t>(nodes_.size());
  nodes_.push_back(Node{begin, end, -1, -1, 0, 0.0});
  if (end - begin <= kLeafSize) return index;
  const auto d = static_cast<std::size_t>(dimension_);
  int axis = -1;
  double widest = 0.0;
  for (int a = 0; a < dimension_; ++a) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::uint32_t i = begin; i < end; ++i) {
      const double x = coords[order[i] * d + static_cast<std::size_t>(a)];
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    if (hi - lo > widest) {
      widest = hi - lo;
      axis = a;
    }
  }
  if (axis < 0) return index;
  const std::uint32_t middle = begin + (end - begin) / 2;
  const auto key = [&](std::uint32_t point) { return coords[point * d + static_cast<std::size_t>(axis)]; };
  std::nth_element(order.begin() + begin, order.begin() + middle, order.begin() + end,
                   [&](std::uint32_t a, std::uint32_t b) { return key(a) < key(b); });
  const double split = key(order[middle]);
  const std::int32_t left = build(order, begin, middle, coords);
  const std::int32_t right = build(order, middle, end, coords);
  Node& node = nodes_[static_cast<std::size_t>(index)];
  node.left = left;
  node.right = right;
  node.axis = axis;
  node.split = split;
  return index;
}

// Arya and Mount's incremental distance: `cell2` is the squared distance from the query to the
// node's cell, summed over the per-axis gaps in `gaps`. Points left of a split are <= split and
// points right of it >= split, so cell2 is a lower bound of every point's distance in the cell. A
// cell is skipped only when that bound exceeds the current worst by a relative slack far above the
// rounding of the running sum, so points tying the worst exactly are never skipped.
void FeatureIndex::searchNode(std::int32_t index, const double* query, double cell2, double* gaps, Best& best) const {
  const Node& node = nodes_[static_cast<std::size_t>(index)];
  if (node.left < 0) {
    const auto d = static_cast<std::size_t>(dimension_);
    for (std::uint32_t pos = node.begin; pos < node.end; ++pos) {
      const double distance2 = squaredDistance(query, tree_coords_.data() + pos * d, dimension_);
      if (distance2 <= best.bound()) best.offer({tree_ids_[pos], tree_times_[pos], distance2});
    }
    return;
  }
  const double gap = query[node.axis] - node.split;
  const std::int32_t near = gap < 0.0 ? node.left : node.right;
  const std::int32_t far = gap < 0.0 ? node.right : node.left;
  searchNode(near, query, cell2, gaps, best);
  const double old_gap = gaps[node.axis];
  const double far_cell2 = cell2 - old_gap * old_gap + gap * gap;
  if (far_cell2 * (1.0 - kBoundSlack) <= best.bound()) {
    gaps[node.axis] = gap;
    searchNode(far, query, far_cell2, gaps, best);
    gaps[node.axis] = old_gap;
  }
}

std::vector<FeatureHit> FeatureIndex::nearest(const double* query, std::size_t k) const {
  if (k == 0 || size() == 0) return {};
  Best best(std::min(k, size()));
  if (!nodes_.empty()) {
    std::vector<double> gaps(static_cast<std::size_t>(dimension_), 0.0);
    searchNode(0, query, 0.0, gaps.data(), best);
  }
  const auto d = static_cast<std::size_t>(dimension_);
  for (std::size_t i = 0; i < tail_ids_.size(); ++i) {
    const double distance2 = squaredDistance(query, tail_coords_.data() + i * d, dimension_);
    if (distance2 <= best.bound()) best.offer({tail_ids_[i], tail_times_[i], distance2});
  }
  return std::move(best).sorted();
}

}  // namespace decant::detail
