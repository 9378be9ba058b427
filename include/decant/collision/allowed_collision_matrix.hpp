#pragma once
// Which pairs of bodies may touch. Bodies are named: robot links by link name, scene and
// attached objects by object name. Shared by the FCL planning world and the Bullet validation
// world so both apply the same rules.

#include "decant/model/robot_model.hpp"

#include <cstdint>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace decant {

/// A symmetric set of allowed body pairs.
class AllowedCollisionMatrix {
public:
  /// Allows (or forbids again) contact between bodies a and b.
  void setAllowed(const std::string& a, const std::string& b, bool allowed = true);
  /// True when contact between a and b is allowed.
  bool allowed(const std::string& a, const std::string& b) const;
  /// Removes every entry that names body.
  void removeBody(const std::string& body);
  /// Changes on every modification, so that worlds caching pair lists notice edits made through
  /// a reference kept from earlier.
  std::uint64_t version() const noexcept { return version_; }
  /// Every allowed pair, each once with first < second.
  std::vector<std::pair<std::string, std::string>> pairs() const;

  /// The robot's defaults: links joined by one joint (looking through links without geometry),
  /// links that are rigidly connected, and the description's allowed_pairs.
  static AllowedCollisionMatrix robotDefaults(const RobotModel& robot);

private:
  static std::pair<std::string, std::string> key(const std::string& a, const std::string& b);
  std::set<std::pair<std::string, std::string>> pairs_;
  std::uint64_t version_ = 0;
};

}  // namespace decant
