#pragma once
// Where a container's rim can be gripped from above (issue 18 §4): a parallel gripper's fingers
// straddle the wall at the mouth, one inside and one outside, closing across it. Derived from the
// model alone: the mouth polygon is the wall's inner edge, the collision shapes give its outer
// face (solid bodies and hollow wall sets alike), and the inner geometry how deep a finger may
// reach inside. Short cups, wide bowls and handle-only jugs are held this way.

#include "decant/model/container_model.hpp"

#include <optional>
#include <string>
#include <vector>

namespace decant {

/// One place on the rim, container frame.
struct RimSite {
  double angle = 0.0;            ///< Direction from the mouth's centre, about the container's z [rad].
  Vec3 point = Vec3::Zero();     ///< The wall's middle at the rim's height [m].
  Vec3 outward = Vec3::UnitX();  ///< Horizontal unit normal of the wall, pointing out (the fingers close along it).
  double wall = 0.0;             ///< Wall thickness there [m].
  double depth = 0.0;            ///< How far below the rim both faces stay free for the fingers [m].
};

/// How the rim is probed; lengths in metres.
struct RimOptions {
  int samples = 72;              ///< Directions sampled around the mouth's centre.
  double max_wall = 0.012;       ///< A thicker wall is no rim a gripper straddles.
  double probe_depth = 0.003;    ///< The wall is measured this far below the mouth's edge.
  double step = 0.00025;         ///< Probe step outwards and downwards.
  double min_depth = 0.008;      ///< A site needs at least this much free wall below the rim.
  double max_depth = 0.06;       ///< Free depth is probed no further than this.
  double face_clearance = 0.002; ///< The fingers' side of each face must be free this far from it.
};

/// The grippable sites of a container's rim, in angle order.
struct ContainerRim {
  std::vector<RimSite> sites;    ///< Only the sites a gripper can straddle.
  double spacing = 0.0;          ///< Angle between neighbouring samples [rad].
  std::string why_none;          ///< When sites is empty: why no site qualified.

  /// The site at `angle`, interpolated between the two samples about it when both qualify; none
  /// when the rim cannot be gripped there.
  std::optional<RimSite> at(double angle) const;
};

/// The rim of `container` (a source or a receiver) probed as `options` says; throws
/// InvalidArgument naming the option when one is out of range.
ContainerRim containerRim(const ContainerModel& container, const RimOptions& options = {});

}  // namespace decant
