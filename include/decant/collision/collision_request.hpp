#pragma once
// Request and result structs of collision queries (FCL's vocabulary), shared by both worlds.

#include "decant/core/pose.hpp"

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace decant {

/// What a collision query computes.
struct CollisionRequest {
  bool self = true;              ///< Robot (and attached objects) against themselves.
  bool environment = true;       ///< Robot and attached objects against the scene.
  bool contacts = false;         ///< Fill CollisionResult::contacts (else stop at the first contact).
  std::size_t max_contacts = 64; ///< Cap on the contacts reported when `contacts` is set.
  bool distance = false;         ///< Compute the minimum distance and the closest pair.
};

/// One contact between two bodies.
struct Contact {
  std::string body_a, body_b;    ///< Body names (link or object).
  std::string shape_a, shape_b;  ///< Shape names within the bodies.
  Vec3 position = Vec3::Zero();  ///< Contact point, world frame [m].
  Vec3 normal = Vec3::Zero();    ///< From a to b, world frame.
  double depth = 0.0;            ///< Penetration depth [m], >= 0.
};

/// The answer to a collision query.
struct CollisionResult {
  bool in_collision = false;
  std::vector<Contact> contacts;  ///< The first contact only, unless contacts were requested.
  /// Minimum distance between non-allowed pairs when requested and not in collision [m];
  /// negative (minus the largest depth) when in collision; +inf when not computed or no pairs.
  double min_distance = std::numeric_limits<double>::infinity();
  std::string closest_a, closest_b;   ///< The pair realising min_distance.
  Vec3 nearest_a = Vec3::Zero();      ///< Nearest point on closest_a, world frame.
  Vec3 nearest_b = Vec3::Zero();      ///< Nearest point on closest_b, world frame.
  std::size_t pairs_tested = 0;       ///< Narrow-phase pair tests run (for statistics).
};

}  // namespace decant
