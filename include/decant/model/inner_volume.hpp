#pragma once
// The inner geometry of a container as volumes (REFERENCE §5): how much material a container
// holds when tilted before it flows over the lowest point of its mouth (the retained volume
// V_s(theta)), where the free surface of a held volume lies, and the tilt at which flow starts.
// Used by the flow model of the simulator and by the onset controller of the skills, so both
// reason from the same geometry. The inner space is a prism (InnerGeometry's round radius or
// footprint polygon) from z = bottom to z = bottom + height, container frame, or the solid of a
// revolved inner profile (InnerGeometry::profile: each column at distance r from the axis spans
// the heights where the profile is at least r wide); integrals are numerical over a
// grid of the footprint (each cell a column whose length below a plane is analytic, averaged over
// the cell's width so volumes vary smoothly with the plane). "Up" in the container frame is
// u = R^T (0, 0, 1) for the container's world rotation R; a horizontal plane is {p : u.p = level}.
// Mouth points above the inner volume's top count as at its top (holes in a lid).
// See docs/flow_model.md.

#include "decant/core/pose.hpp"
#include "decant/model/container_model.hpp"

#include <Eigen/Core>

#include <limits>
#include <vector>

namespace decant {

/// Resolution of the footprint grid used by the volume integrals.
struct InnerVolumeOptions {
  int cells = 32;  ///< Grid cells across the footprint's bounding square (>= 4).
};

/// The volume side of a container's inner geometry, precomputed for repeated queries.
class InnerVolume {
public:
  /// Precomputes the footprint grid; throws InvalidArgument("container.inner", ...) when the
  /// container has no inner geometry (radius 0 and no footprint, or height <= 0), naming
  /// "container.mouth" for an empty mouth and "options.cells" for fewer than 4 cells.
  explicit InnerVolume(const ContainerModel& container, InnerVolumeOptions options = {});

  /// The inner capacity [m^3] (footprint area times height).
  double capacity() const;
  /// The mouth point lowest along the world vertical, container frame, for the container's world
  /// rotation `rotation` (the mouth polygon; upright and level: any of its lowest points).
  Vec3 lowestMouthPoint(const Eigen::Matrix3d& rotation) const;
  /// V_s: the inner volume below the horizontal plane through lowestMouthPoint [m^3] (what the
  /// container can hold at this rotation without flowing).
  double retainedVolume(const Eigen::Matrix3d& rotation) const;
  /// Height along the world vertical of the free surface of `volume` [m^3] held at `rotation`,
  /// measured from the lowest mouth point (negative: below the lip, no flow; positive: the head h
  /// of the weir law). volume is clamped to [0, capacity].
  double headAboveLip(double volume, const Eigen::Matrix3d& rotation) const;
  /// The weir's effective width b [m] for a surface `head` above the lowest mouth point: the b for
  /// which (2/3) C_d b sqrt(2 g) head^1.5 equals the discharge integrated over the wetted mouth
  /// chords w(y) (a notch weir, C_d sqrt(2 g) int w(y) sqrt(head - y) dy, while the mouth faces up;
  /// Torricelli through the wetted mouth area while it faces down). A rectangular notch of width w
  /// gives b = w; 0 for head <= 0. See docs/flow_model.md.
  double lipWidth(double head, const Eigen::Matrix3d& rotation) const;
  /// Centroid of `volume` held at `rotation`, container frame [m] (the material's centre of mass;
  /// for volume <= 0 the limit of a vanishing volume).
  Vec3 centroid(double volume, const Eigen::Matrix3d& rotation) const;
  /// The smallest tilt theta in [0, pi] about `axis` (container frame, unit, horizontal when
  /// upright), starting from `upright` (the container's rotation at theta = 0), at which
  /// retainedVolume < volume: where flow starts (seed 001 §8.1.1's missing onset estimate).
  /// Returns pi when the volume never flows (empty container). A scan in pi/64 steps finds the
  /// first flowing tilt (V_s need not be monotone), then bisection to `tolerance` [rad].
  double onsetTilt(double volume, const Eigen::Matrix3d& upright, const Vec3& axis, double tolerance = 1e-3) const;

  /// The level (u.p of the free surface, container frame [m]) at which `volume` [m^3] is held at
  /// `rotation`; `guess` (e.g. the previous step's level) only speeds up the safeguarded Newton solve.
  double surfaceLevel(double volume, const Eigen::Matrix3d& rotation,
                      double guess = std::numeric_limits<double>::quiet_NaN()) const;
  /// The inner volume below the plane u.p = level at `rotation` [m^3].
  double volumeBelow(double level, const Eigen::Matrix3d& rotation) const;
  /// Centroid of the inner volume below the plane u.p = level at `rotation`, container frame [m].
  Vec3 centroidBelow(double level, const Eigen::Matrix3d& rotation) const;
  /// The inner footprint's area [m^2].
  double footprintArea() const;
  /// The mouth polygon as used here (z clamped to the inner volume's top), container frame [m].
  const std::vector<Vec3>& mouth() const;

private:
  struct Cell {
    double x, y, area;  // centroid and covered area of the cell
    double z0, h;       // its column: z in [z0, z0 + h], container frame
  };
  struct Frame;
  static double columnOffset(double level, const Frame& f, const Cell& c);
  Frame frame(const Eigen::Matrix3d& rotation) const;
  void levelBounds(const Frame& f, double& lo, double& hi) const;
  void volumeAndArea(double level, const Frame& f, double& volume, double& area) const;
  double chord(double xi, const Vec3& along, const Vec3& across, const Vec3& origin) const;

  std::vector<Cell> cells_;
  std::vector<Vec3> mouth_;
  std::vector<Eigen::Vector2d> footprint_;  // empty for round bodies
  double radius_ = 0.0;                     // round bodies
  double cell_size_ = 0.0;
  double height_ = 0.0;
  double bottom_ = 0.0;                     // z of the inner bottom, container frame (the lowest column's)
  double capacity_ = 0.0;                   // the columns' total volume
  double area_ = 0.0;
  double mouth_opening_ = 0.0;
  double mouth_area_ = 0.0;
  Vec3 mouth_normal_ = Vec3::UnitZ();       // outward normal of the mouth's plane
};

}  // namespace decant
