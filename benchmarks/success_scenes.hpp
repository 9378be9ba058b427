#pragma once
// The scenes of `decant bench success` (the distribution is documented at the top of
// bench_success.cpp): containers placed anywhere on the robot's reachable table area, 0-4 random
// obstacles, and the classes of scenes infeasible by construction.

#include "situation_generator.hpp"

#include "decant/core/random.hpp"
#include "decant/kinematics/inverse_kinematics.hpp"
#include "decant/model/situation.hpp"

#include <string>
#include <vector>

namespace decant::bench {

/// Named constants of the scene distribution (ours; bench_success.cpp's header explains them).
struct SceneDistribution {
  double edge_margin = 0.02;        ///< Containers keep this far inside the table's edge [m].
  double grasp_height_share = 0.5;  ///< Reachability: the tool at this share of the container's height.
  double raised_height = 0.25;      ///< Reachability: and this far above the table [m] (carrying, pouring).
  int reach_attempts = 8;           ///< IK restarts per reachability pose.
  int max_obstacles = 4;            ///< Obstacles per scene: uniform in 0 .. this.
  double obstacle_min_side = 0.04;  ///< Box sides and cylinder diameters, lowest [m].
  double obstacle_max_side = 0.15;  ///< ... highest [m].
  double obstacle_min_height = 0.05;///< Obstacle heights, lowest [m].
  double obstacle_max_height = 0.30;///< ... highest [m].
  double obstacle_gap = 0.03;       ///< Obstacles keep this far from both containers' bounding circles [m].
  double pinhole_radius = 0.001;    ///< The mouth of a receiver too small for any stream [m].
  double too_wide_excess = 0.01;    ///< A too-wide source's graspable width exceeds the gripper's opening by this [m].
};

/// The classes of scenes infeasible by construction, in the order trials cycle through them.
inline const std::vector<std::string>& infeasibleClasses() {
  static const std::vector<std::string> classes{"out_of_reach", "enclosed_by_obstacles", "receiver_mouth_too_small",
                                                "source_too_wide_for_gripper"};
  return classes;
}

/// Draws the success bench's situations for one robot and scene.
class SuccessScenes {
public:
  /// Scenes of `scene` (robot, table, start joints; its own obstacles as shapes to place) for
  /// `model`; `generator` (of the same scene) moves sources out of reach.
  SuccessScenes(const ModelLibrary& library, const SceneModel& scene, const KinematicModel& model,
                const SituationGenerator& generator, SceneDistribution distribution = {});

  /// A free-standing situation with `source` and `receiver` placed independently on the reachable
  /// table area and 0..max_obstacles obstacles (the scene's own obstacles among the shapes they
  /// take; one that finds no free place in kMaxRedraws draws is left out), the robot's start state
  /// free; throws Error after kMaxRedraws failed placements.
  Situation draw(const ContainerModel& source, const ContainerModel& receiver, RandomStream& random);

  /// Makes `s` infeasible by construction in class `name` (one of infeasibleClasses()); the
  /// changed scene is not re-checked for overlaps (a widened source may touch its neighbours): any
  /// outcome but success is right for it.
  void makeInfeasible(Situation& s, const std::string& name) const;

  /// True when the tool can reach `position` (world) at the grasp height of `container` and
  /// raised_height above the table, approaching horizontally away from the base.
  bool reachable(const Vec3& position, const ContainerModel& container);

private:
  bool reaches(const Vec3& tool_position, const Vec3& approach);
  std::vector<SceneObject> drawObstacles(const Situation& s, RandomStream& random);
  bool freeOf(const Situation& s, const Vec3& at, double radius) const;

  const SituationGenerator& generator_;
  const SceneModel& scene_;
  SceneDistribution distribution_;
  Situation base_;
  IkSolver ik_;
  PlannerContext probe_;
  Eigen::AlignedBox3d table_;  ///< World bounding box of the table.
};

}  // namespace decant::bench
