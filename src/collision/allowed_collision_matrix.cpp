#include "decant/collision/allowed_collision_matrix.hpp"

#include "decant/core/error.hpp"

#include <numeric>

namespace decant {

namespace {

/// Union-find root of link i (path halving).
int findRoot(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    i = parent[static_cast<std::size_t>(i)];
  }
  return i;
}

}  // namespace

std::pair<std::string, std::string> AllowedCollisionMatrix::key(const std::string& a, const std::string& b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

void AllowedCollisionMatrix::setAllowed(const std::string& a, const std::string& b, bool allowed) {
  require(!a.empty(), "a", "body name is empty");
  require(!b.empty(), "b", "body name is empty");
  const bool changed = allowed ? pairs_.insert(key(a, b)).second : pairs_.erase(key(a, b)) > 0;
  if (changed) ++version_;
}

bool AllowedCollisionMatrix::allowed(const std::string& a, const std::string& b) const {
  return pairs_.count(key(a, b)) > 0;
}

void AllowedCollisionMatrix::removeBody(const std::string& body) {
  for (auto it = pairs_.begin(); it != pairs_.end();) {
    if (it->first == body || it->second == body) {
      it = pairs_.erase(it);
      ++version_;
    } else {
      ++it;
    }
  }
}

std::vector<std::pair<std::string, std::string>> AllowedCollisionMatrix::pairs() const {
  return {pairs_.begin(), pairs_.end()};
}

AllowedCollisionMatrix AllowedCollisionMatrix::robotDefaults(const RobotModel& robot) {
  AllowedCollisionMatrix acm;
  const auto& links = robot.links;
  const auto& joints = robot.joints;
  const int link_count = static_cast<int>(links.size());
  const auto parentOf = [&](int link) -> int {
    const int joint = links[static_cast<std::size_t>(link)].parent_joint;
    return joint < 0 ? -1 : joints[static_cast<std::size_t>(joint)].parent_link;
  };
  const auto hasGeometry = [&](int link) { return !links[static_cast<std::size_t>(link)].collision.empty(); };
  const auto nameOf = [&](int link) -> const std::string& { return links[static_cast<std::size_t>(link)].name; };

  // Links joined by one joint; and, contracting links without geometry into their parents,
  // each link with geometry and its nearest ancestor with geometry (A-B-C with B bare: A, C).
  for (int link = 0; link < link_count; ++link) {
    const int parent = parentOf(link);
    if (parent < 0) continue;
    acm.setAllowed(nameOf(link), nameOf(parent));
    if (!hasGeometry(link)) continue;
    int ancestor = parent;
    while (ancestor >= 0 && !hasGeometry(ancestor)) ancestor = parentOf(ancestor);
    if (ancestor >= 0) acm.setAllowed(nameOf(link), nameOf(ancestor));
  }

  // Rigidly connected links: every pair within a group joined by fixed joints only.
  std::vector<int> root(static_cast<std::size_t>(link_count));
  std::iota(root.begin(), root.end(), 0);
  for (const JointModel& joint : joints) {
    if (joint.movable() || joint.parent_link < 0 || joint.child_link < 0) continue;
    root[static_cast<std::size_t>(findRoot(root, joint.child_link))] = findRoot(root, joint.parent_link);
  }
  for (int a = 0; a < link_count; ++a) {
    for (int b = a + 1; b < link_count; ++b) {
      if (findRoot(root, a) == findRoot(root, b)) acm.setAllowed(nameOf(a), nameOf(b));
    }
  }

  for (const auto& [a, b] : robot.allowed_pairs) {
    require(robot.findLink(a) >= 0, "robot.allowed_pairs", "unknown link '" + a + "'");
    require(robot.findLink(b) >= 0, "robot.allowed_pairs", "unknown link '" + b + "'");
    acm.setAllowed(a, b);
  }
  return acm;
}

}  // namespace decant
