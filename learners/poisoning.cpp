#include "decant/learners/poisoning.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>

namespace decant {

namespace {

constexpr double kTwoPi = 2.0 * kPi;

// Wraps an angle difference to (-pi, pi]: unchanged when it already lies there, a turn or two
// added or subtracted when it is near (the common case, and exact by Sterbenz's lemma for the
// first turn), std::remainder beyond.
inline double wrapAngle(double d) {
  if (d > kPi) {
    d -= kTwoPi;
    if (d > kPi) {
      d -= kTwoPi;
      if (d > kPi) d = std::remainder(d, kTwoPi);
    }
  } else if (d <= -kPi) {
    d += kTwoPi;
    if (d <= -kPi) {
      d += kTwoPi;
      if (d <= -kPi) d = std::remainder(d, kTwoPi);
    }
  }
  return d <= -kPi ? d + kTwoPi : d;  // std::remainder may return -pi.
}

// One term of the max-norm, weight * |a - b|_2 over the group (seed 001 eqs. (1)-(4)). The metric
// and the index both use this function, so they decide "distance < threshold" identically.
inline double groupTerm(const double* a, const double* b, const DistanceGroup& g) {
  if (g.size == 1) {  // The norm of one difference is its magnitude (no squaring: no overflow).
    const double d = a[g.offset] - b[g.offset];
    return g.weight * std::abs(g.wrap_angles ? wrapAngle(d) : d);
  }
  double sum = 0.0;
  for (int k = g.offset; k < g.offset + g.size; ++k) {
    double d = a[k] - b[k];
    if (g.wrap_angles) d = wrapAngle(d);
    sum += d * d;
  }
  return g.weight * std::sqrt(sum);
}

// Throws InvalidArgument naming `argument` unless size == expected (the message is built only then:
// these checks sit on hot paths).
inline void requireSize(Eigen::Index size, Eigen::Index expected, const char* argument) {
  if (size != expected)
    throw InvalidArgument(argument, "has size " + std::to_string(size) + ", expected " + std::to_string(expected));
}

template <class Impl>
inline void requireAlive(const Impl* impl) {
  if (!impl) throw InvalidArgument("this", "PoisonIndex used after a move");
}

}  // namespace

// ---- MaxNormMetric ----------------------------------------------------------------------------

MaxNormMetric MaxNormMetric::uniform(int dimension) {
  require(dimension >= 1, "dimension", "must be >= 1, got " + std::to_string(dimension));
  std::vector<DistanceGroup> groups;
  for (int i = 0; i < dimension; ++i) groups.push_back(DistanceGroup{i, 1, 1.0, false});
  return MaxNormMetric(dimension, std::move(groups));
}

MaxNormMetric::MaxNormMetric(int dimension, std::vector<DistanceGroup> groups)
    : dimension_(dimension), groups_(std::move(groups)) {
  require(dimension_ >= 1, "dimension", "must be >= 1, got " + std::to_string(dimension_));
  require(!groups_.empty(), "groups", "is empty");
  std::vector<int> cover(static_cast<std::size_t>(dimension_), 0);
  for (std::size_t i = 0; i < groups_.size(); ++i) {
    const DistanceGroup& g = groups_[i];
    const std::string which = "group " + std::to_string(i);
    require(g.size >= 1, "groups", which + " has size " + std::to_string(g.size) + " (must be >= 1)");
    require(g.offset >= 0 && g.offset <= dimension_ - g.size, "groups",
            which + " [" + std::to_string(g.offset) + ", " + std::to_string(g.offset + g.size) +
                ") leaves [0, " + std::to_string(dimension_) + ")");
    require(std::isfinite(g.weight) && g.weight > 0.0, "groups", which + " has weight " + std::to_string(g.weight) +
                                                                     " (must be finite and > 0)");
    for (int k = g.offset; k < g.offset + g.size; ++k) ++cover[static_cast<std::size_t>(k)];
  }
  for (int k = 0; k < dimension_; ++k) {
    require(cover[k] != 0, "groups", "coordinate " + std::to_string(k) + " is in no group");
    require(cover[k] == 1, "groups", "coordinate " + std::to_string(k) + " is in " + std::to_string(cover[k]) + " groups");
  }
}

double MaxNormMetric::distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  requireSize(a.size(), dimension_, "a");
  requireSize(b.size(), dimension_, "b");
  double d = 0.0;
  for (const DistanceGroup& g : groups_) d = std::max(d, groupTerm(a.data(), b.data(), g));
  return d;
}

// ---- PoisonIndex ------------------------------------------------------------------------------
//
// A k-d tree over the examples' coordinates (wrapped coordinates reduced to [-pi, pi]). A bad
// example x poisons y only if every group term is below the threshold t, hence only if
// |x_i - y_i| < t / weight(group of i) on every coordinate i (circularly for wrapped ones): the
// tree finds the examples in that box, and groupTerm decides exactly. The box is widened by a
// relative 1e-9 so rounding never hides a true hit; the tree therefore agrees exactly with a
// scan by MaxNormMetric::distance. Adds descend to a leaf (splitting it when it overflows); the
// whole tree is rebuilt, balanced, whenever the count doubles (amortized O(log n) per add) or a
// path grows far beyond a balanced depth (adds in sorted order).

struct PoisonIndex::Impl {
  static constexpr std::size_t kLeafSize = 8;  // Examples per leaf after a build.
  static constexpr double kBoxSlack = 1e-9;     // Relative widening of the search box.

  struct Node {
    int dim = -1;  // Split coordinate; -1 for a leaf.
    double split = 0.0;
    int child[2] = {-1, -1};
    std::vector<std::uint32_t> items;  // Example indices (leaves only).
    std::size_t retry_split_at = 0;    // A leaf that could not split (identical examples) retries at this size.
  };

  Impl(MaxNormMetric m, double t) : metric(std::move(m)), threshold(t), dim(metric.dimension()) {
    radius.resize(static_cast<std::size_t>(dim));
    wrapped.resize(static_cast<std::size_t>(dim));
    for (const DistanceGroup& g : metric.groups())
      for (int k = g.offset; k < g.offset + g.size; ++k) {
        radius[k] = threshold / g.weight * (1.0 + kBoxSlack) + 1e-12;
        wrapped[k] = g.wrap_angles;
      }
    check_order.resize(static_cast<std::size_t>(dim));
    std::iota(check_order.begin(), check_order.end(), 0);
    nodes.emplace_back();  // An empty leaf as the root.
  }

  const double* canonRow(std::uint32_t i) const { return canon.data() + std::size_t(i) * std::size_t(dim); }
  const double* rawRow(std::uint32_t i) const { return raw.data() + std::size_t(i) * std::size_t(dim); }
  std::size_t count() const { return raw.size() / std::size_t(dim); }

  double canonical(int k, double v) const { return wrapped[k] ? wrapAngle(v) : v; }

  void add(const Eigen::VectorXd& x) {
    const auto index = static_cast<std::uint32_t>(count());
    raw.insert(raw.end(), x.data(), x.data() + dim);
    for (int k = 0; k < dim; ++k) canon.push_back(canonical(k, x[k]));
    const std::size_t n = count();
    if (n >= 64 && n >= 2 * built_size) {
      rebuild();
      return;
    }
    int node = 0, depth = 0;
    while (nodes[node].dim >= 0) {
      const Node& nd = nodes[node];
      node = canonRow(index)[nd.dim] <= nd.split ? nd.child[0] : nd.child[1];
      ++depth;
    }
    // Adds in sorted order grow a chain of leaf splits: rebalance when a path gets much longer
    // than a balanced tree's (at most once per 32 adds).
    if (depth > 2 * std::log2(double(n) / kLeafSize + 1.0) + 8.0 && n >= built_size + 32) {
      rebuild();
      return;
    }
    Node& leaf = nodes[node];
    leaf.items.push_back(index);
    if (leaf.items.size() > 2 * kLeafSize && leaf.items.size() >= leaf.retry_split_at) {
      std::vector<std::uint32_t> items = std::move(leaf.items);
      buildInto(node, std::move(items));
    }
  }

  void rebuild() {
    const std::size_t n = count();
    // Coordinates most spread relative to their box are checked first in the leaves.
    std::vector<double> spread(static_cast<std::size_t>(dim));
    for (int k = 0; k < dim; ++k) {
      double lo = HUGE_VAL, hi = -HUGE_VAL;
      for (std::size_t i = 0; i < n; ++i) {
        lo = std::min(lo, canon[i * dim + k]);
        hi = std::max(hi, canon[i * dim + k]);
      }
      spread[k] = (hi - lo) / radius[k];
    }
    std::stable_sort(check_order.begin(), check_order.end(), [&](int a, int b) { return spread[a] > spread[b]; });
    nodes.clear();
    nodes.emplace_back();
    std::vector<std::uint32_t> all(n);
    std::iota(all.begin(), all.end(), 0u);
    buildInto(0, std::move(all));
    built_size = n;
  }

  // Makes nodes[node] the root of a balanced subtree over items (median splits on the coordinate
  // most spread relative to its box half-width).
  void buildInto(int node, std::vector<std::uint32_t> items) {
    int best = -1;
    double best_spread = 0.0;
    if (items.size() > kLeafSize) {
      for (int k = 0; k < dim; ++k) {
        double lo = HUGE_VAL, hi = -HUGE_VAL;
        for (const std::uint32_t i : items) {
          lo = std::min(lo, canonRow(i)[k]);
          hi = std::max(hi, canonRow(i)[k]);
        }
        const double s = (hi - lo) / radius[k];
        if (s > best_spread) best_spread = s, best = k;
      }
    }
    if (best < 0) {  // Small, or all examples identical: a leaf.
      nodes[node] = Node{};
      nodes[node].retry_split_at = 2 * items.size();
      nodes[node].items = std::move(items);
      return;
    }
    const auto mid = items.begin() + static_cast<std::ptrdiff_t>(items.size() / 2);
    std::nth_element(items.begin(), mid, items.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return canonRow(a)[best] < canonRow(b)[best]; });
    const double split = canonRow(*mid)[best];
    std::vector<std::uint32_t> left(items.begin(), mid), right(mid, items.end());
    items = {};
    const int l = static_cast<int>(nodes.size());
    nodes.emplace_back();
    nodes.emplace_back();
    Node& nd = nodes[node];
    nd.dim = best;
    nd.split = split;
    nd.child[0] = l;
    nd.child[1] = l + 1;
    nd.items.clear();
    nd.items.shrink_to_fit();
    buildInto(l, std::move(left));
    buildInto(l + 1, std::move(right));
  }

  // The exact decision for one example: every group term below the threshold.
  bool within(std::uint32_t i, const double* q) const {
    const double* x = rawRow(i);
    for (const DistanceGroup& g : metric.groups())
      if (!(groupTerm(x, q, g) < threshold)) return false;
    return true;
  }

  // The box test on canonical coordinates (qc: the query's canonical coordinates).
  bool inBox(std::uint32_t i, const double* qc) const {
    const double* c = canonRow(i);
    for (const int k : check_order) {
      double d = c[k] - qc[k];
      if (wrapped[k]) {
        if (d > kPi) d -= kTwoPi;
        else if (d < -kPi) d += kTwoPi;
      }
      if (std::abs(d) > radius[k]) return false;
    }
    return true;
  }

  bool search(int node, const double* q, const double* qc) const {
    while (true) {
      const Node& nd = nodes[node];
      if (nd.dim < 0) {
        for (const std::uint32_t i : nd.items)
          if (inBox(i, qc) && within(i, q)) return true;
        return false;
      }
      const int k = nd.dim;
      const double v = nd.split, lo = qc[k] - radius[k], hi = qc[k] + radius[k];
      bool left = lo <= v, right = hi >= v;
      if (wrapped[k]) {
        if (radius[k] >= kPi) {
          left = right = true;
        } else {
          // The circular interval also reaches across -pi (lo < -pi) or across pi (hi > pi).
          if (lo < -kPi) {  // The part [lo + 2 pi, pi].
            left = left || lo + kTwoPi <= v;
            right = true;
          }
          if (hi > kPi) {  // The part [-pi, hi - 2 pi].
            left = true;
            right = right || hi - kTwoPi >= v;
          }
        }
      }
      if (left && right) {
        if (search(nd.child[0], q, qc)) return true;
        node = nd.child[1];
      } else if (left) {
        node = nd.child[0];
      } else if (right) {
        node = nd.child[1];
      } else {
        return false;
      }
    }
  }

  bool poisoned(const Eigen::VectorXd& q) const {
    if (raw.empty()) return false;
    constexpr int kStack = 64;
    double stack_buffer[kStack];
    std::vector<double> heap_buffer;
    double* qc = stack_buffer;
    if (dim > kStack) {
      heap_buffer.resize(static_cast<std::size_t>(dim));
      qc = heap_buffer.data();
    }
    for (int k = 0; k < dim; ++k) qc[k] = canonical(k, q[k]);
    return search(0, q.data(), qc);
  }

  MaxNormMetric metric;
  double threshold;
  int dim;
  std::vector<double> radius;     // Box half-width per coordinate (threshold / weight, widened).
  std::vector<char> wrapped;      // Whether the coordinate's group wraps angles.
  std::vector<int> check_order;   // Coordinates in leaf-test order.
  std::vector<double> raw;        // Examples as added, row-major.
  std::vector<double> canon;      // Examples with wrapped coordinates reduced to [-pi, pi].
  std::vector<Node> nodes;        // nodes[0] is the root.
  std::size_t built_size = 0;     // Examples at the last full rebuild.
};

PoisonIndex::PoisonIndex(MaxNormMetric metric, double threshold) {
  require(std::isfinite(threshold) && threshold > 0.0, "threshold", "must be finite and > 0");
  impl_ = std::make_unique<Impl>(std::move(metric), threshold);
}

PoisonIndex::~PoisonIndex() = default;
PoisonIndex::PoisonIndex(PoisonIndex&&) noexcept = default;
PoisonIndex& PoisonIndex::operator=(PoisonIndex&&) noexcept = default;

void PoisonIndex::add(const Eigen::VectorXd& point) {
  requireAlive(impl_.get());
  requireSize(point.size(), impl_->dim, "point");
  if (!point.allFinite()) throw InvalidArgument("point", "has a non-finite value");
  impl_->add(point);
}

bool PoisonIndex::poisoned(const Eigen::VectorXd& point) const {
  requireAlive(impl_.get());
  requireSize(point.size(), impl_->dim, "point");
  if (!point.allFinite()) throw InvalidArgument("point", "has a non-finite value");
  return impl_->poisoned(point);
}

std::size_t PoisonIndex::size() const { return impl_ ? impl_->count() : 0; }

double PoisonIndex::threshold() const {
  requireAlive(impl_.get());
  return impl_->threshold;
}

const MaxNormMetric& PoisonIndex::metric() const {
  requireAlive(impl_.get());
  return impl_->metric;
}

// ---- poisonedObjective ------------------------------------------------------------------------

Objective poisonedObjective(Objective inner, const PoisonIndex& index, const Eigen::VectorXd& features) {
  require(static_cast<bool>(inner), "inner", "is empty");
  const int dim = index.metric().dimension();
  require(features.size() < dim, "features",
          "has size " + std::to_string(features.size()) + ", leaving no parameters in the metric's " +
              std::to_string(dim));
  require(features.allFinite(), "features", "has a non-finite value");
  const Eigen::Index p_size = dim - features.size();
  static const char* const kPoisoned = "poisoned";
  return [inner = std::move(inner), &index, features, p_size](const Eigen::VectorXd& p) -> Evaluation {
    requireSize(p.size(), p_size, "p");
    if (index.size() > 0 && p.allFinite()) {
      // [p; features] in a per-thread buffer: no allocation per call once it has grown, and safe
      // when several threads evaluate copies (or the same copy) of this objective.
      thread_local Eigen::VectorXd joint;
      joint.resize(p_size + features.size());
      joint.head(p_size) = p;
      joint.tail(features.size()) = features;
      if (index.poisoned(joint)) return Evaluation::invalid(kPoisoned);
    }
    return inner(p);
  };
}

}  // namespace decant
