#include "success_scenes.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/kinematics/situation_kinematics.hpp"
#include "decant/model/container_rim.hpp"
#include "decant/sim/world_perturbation.hpp"

#include <algorithm>
#include <cmath>

namespace decant::bench {
namespace {

/// Radius of a scene object's bounding circle about its frame's origin [m].
double footprintRadius(const SceneObject& o) {
  const Eigen::AlignedBox3d b = boundingBox(o.shapes);
  return std::max({b.min().head<2>().norm(), b.max().head<2>().norm(), Eigen::Vector2d(b.min().x(), b.max().y()).norm(),
                   Eigen::Vector2d(b.max().x(), b.min().y()).norm()});
}

}  // namespace

SuccessScenes::SuccessScenes(const ModelLibrary& library, const SceneModel& scene, const KinematicModel& model,
                             const SituationGenerator& generator, SceneDistribution distribution)
    : generator_(generator), scene_(scene), distribution_(distribution),
      base_(situationFromScene(scene, library, model)), ik_(model), probe_(std::make_shared<KinematicModel>(model)) {
  table_.setEmpty();
  for (const CollisionShape& s : base_.table.shapes) table_.extend(s.shape.boundingBox(base_.table.pose * s.origin));
}

bool SuccessScenes::reaches(const Vec3& tool_position, const Vec3& approach) {
  const GripperModel& gripper = *probe_.model().robot().gripper;
  const Vec3 a = approach.normalized();
  const Vec3 o = Vec3::UnitZ().cross(a).normalized();
  Eigen::Matrix3d world, tool;
  world << a, o, a.cross(o);
  tool << gripper.approach_axis, gripper.opening_axis, gripper.approach_axis.cross(gripper.opening_axis);
  Pose target = Pose::Identity();
  target.linear() = world * tool.transpose();
  target.translation() = tool_position;
  IkSettings settings;
  settings.max_attempts = distribution_.reach_attempts;
  const IkResult result = ik_.solve(worldIkRequest(base_.base_pose, target, base_.joints, 1, settings));
  return result.ok();
}

bool SuccessScenes::reachable(const Vec3& position, const ContainerModel& container) {
  Vec3 away = position - base_.base_pose.translation();
  away.z() = 0.0;
  if (away.norm() < 1e-6) return false;
  const double top = table_.max().z();
  const Vec3 grasp(position.x(), position.y(), top + distribution_.grasp_height_share * container.bounding_box.max().z());
  const Vec3 raised(position.x(), position.y(), top + distribution_.raised_height);
  return reaches(grasp, away) && reaches(raised, away);
}

bool SuccessScenes::freeOf(const Situation& s, const Vec3& at, double radius) const {
  const auto apart = [&](const Pose& pose, double r) {
    return (pose.translation() - at).head<2>().norm() >= r + radius + distribution_.obstacle_gap;
  };
  return apart(s.source_pose, SituationGenerator::radius(s.source)) && apart(s.receiver_pose, SituationGenerator::radius(s.receiver));
}

std::vector<SceneObject> SuccessScenes::drawObstacles(const Situation& s, RandomStream& random) {
  const SceneDistribution& d = distribution_;
  const auto count = static_cast<int>(random.uniformIndex(static_cast<std::uint64_t>(d.max_obstacles) + 1));
  std::vector<SceneObject> out;
  const double top = table_.max().z();
  for (int k = 0; k < count; ++k) {
    SceneObject o;
    o.name = "obstacle_" + std::to_string(k);
    // Its shape: one of the scene's own obstacles, or a random box or cylinder standing on the table.
    const std::uint64_t kinds = 2 + (scene_.obstacles.empty() ? 0 : 1);
    const std::uint64_t kind = random.uniformIndex(kinds);
    if (kind == 2) {
      const SceneObject& own = scene_.obstacles[random.uniformIndex(scene_.obstacles.size())];
      o.shapes = own.shapes;
      const Eigen::AlignedBox3d b = boundingBox(own.shapes);
      for (CollisionShape& c : o.shapes) c.origin.translation().z() -= b.min().z();  // stands on its bottom
    } else {
      const double h = random.uniform(d.obstacle_min_height, d.obstacle_max_height);
      CollisionShape c;
      c.name = kind == 0 ? "box" : "cylinder";
      if (kind == 0)
        c.shape = Shape::box(random.uniform(d.obstacle_min_side, d.obstacle_max_side),
                             random.uniform(d.obstacle_min_side, d.obstacle_max_side), h);
      else
        c.shape = Shape::cylinder(0.5 * random.uniform(d.obstacle_min_side, d.obstacle_max_side), h);
      c.origin.translation() = Vec3(0.0, 0.0, 0.5 * h);
      o.shapes = {c};
    }
    const double radius = footprintRadius(o);
    bool placed = false;
    for (int attempt = 0; attempt < kMaxRedraws && !placed; ++attempt) {
      const Vec3 at(random.uniform(table_.min().x() + radius, table_.max().x() - radius),
                    random.uniform(table_.min().y() + radius, table_.max().y() - radius), top);
      const double yaw = random.uniform(-kPi, kPi);
      if (!freeOf(s, at, radius)) continue;
      o.pose = Pose::Identity();
      o.pose.translation() = at;
      o.pose.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
      placed = true;
    }
    if (placed) out.push_back(o);
  }
  return out;
}

Situation SuccessScenes::draw(const ContainerModel& source, const ContainerModel& receiver, RandomStream& random) {
  const double top = table_.max().z();
  const auto place = [&](const ContainerModel& c, Pose& pose) {
    const double r = SituationGenerator::radius(c) + distribution_.edge_margin;
    for (int attempt = 0; attempt < kMaxRedraws; ++attempt) {
      const Vec3 at(random.uniform(table_.min().x() + r, table_.max().x() - r),
                    random.uniform(table_.min().y() + r, table_.max().y() - r), top);
      const double yaw = random.uniform(-kPi, kPi);
      if (!reachable(at, c)) continue;
      pose = Pose::Identity();
      pose.translation() = at;
      pose.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
      return true;
    }
    return false;
  };
  for (int attempt = 0; attempt < kMaxRedraws; ++attempt) {
    Situation s = base_;
    s.source = source;
    s.receiver = receiver;
    s.obstacles.clear();
    if (!place(source, s.source_pose) || !place(receiver, s.receiver_pose))
      throw Error("bench success: no reachable place on the table for " + source.name + " or " + receiver.name);
    const double gap = (s.source_pose.translation() - s.receiver_pose.translation()).head<2>().norm() -
                       SituationGenerator::radius(source) - SituationGenerator::radius(receiver);
    if (gap < kMinGap) continue;
    s.obstacles = drawObstacles(s, random);
    probe_.setSituation(s);  // the robot's start state must be free in the drawn scene
    if (!probe_.stateValid(s.joints, s.gripper_opening)) continue;
    return s;
  }
  throw Error("bench success: could not place " + source.name + " and " + receiver.name + " apart with a free start");
}

void SuccessScenes::makeInfeasible(Situation& s, const std::string& name) const {
  if (name == "out_of_reach") {
    s.source_pose.translation() = generator_.beyondReach(s.source_pose.translation());
  } else if (name == "enclosed_by_obstacles") {
    for (SceneObject& wall : SituationGenerator::enclosure(s)) s.obstacles.push_back(std::move(wall));
  } else if (name == "receiver_mouth_too_small") {
    // A lid with a pinhole: the mouth a circle far narrower than any stream (the simulator's
    // narrowest stream footprint is 5 mm; SimulatedRobotOptions::min_stream_width).
    const Vec3 centre = s.receiver.mouthCentre();
    s.receiver.mouth.clear();
    constexpr int kSegments = 12;
    for (int k = 0; k < kSegments; ++k) {
      const double a = 2.0 * kPi * k / kSegments;
      s.receiver.mouth.push_back(centre + distribution_.pinhole_radius * Vec3(std::cos(a), std::sin(a), 0.0));
    }
    s.receiver.inner.mouth_opening = 2.0 * distribution_.pinhole_radius;
    s.receiver.name += "_pinhole";
  } else if (name == "source_too_wide_for_gripper") {
    const GripperModel& gripper = *probe_.model().robot().gripper;
    const double width = s.source.graspable->width;
    const double wanted = gripper.max_opening + distribution_.too_wide_excess;
    const Eigen::AlignedBox3d& b = s.source.bounding_box;
    const double reach = std::max({std::abs(b.min().x()), std::abs(b.max().x()), std::abs(b.min().y()), std::abs(b.max().y())});
    if (width < wanted) s.source = resizedContainer(s.source, (wanted / width - 1.0) * reach, 0.0);
    // A wide body may still be held at its rim (issue 18 §4): the mouth narrows until its wall is
    // thicker than fingers straddle, so that no grasp family holds the source.
    const RimOptions rim_options;
    for (int step = 0; step < 8 && !containerRim(s.source, rim_options).sites.empty(); ++step) {
      const Vec3 centre = s.source.mouthCentre();
      double mouth = 0.0;
      for (const Vec3& m : s.source.mouth) mouth = std::max(mouth, (m - centre).head<2>().norm());
      const double shrink = std::max(0.1, 1.0 - (rim_options.max_wall + 0.004) / std::max(mouth, 1e-6));
      for (Vec3& m : s.source.mouth) m.head<2>() = centre.head<2>() + shrink * (m - centre).head<2>();
      s.source.inner.mouth_opening *= shrink;
    }
    s.source.name += "_widened";
  } else {
    throw InvalidArgument("name", "'" + name + "' is not an infeasible class");
  }
}

}  // namespace decant::bench
