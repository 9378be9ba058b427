#pragma once
// The random situations of the planner and success benchmarks, drawn around a robot's default
// scene from one seeded stream (the distribution is documented at the top of bench_planners.cpp
// and bench_success.cpp): graspable sources, receivers, positions and yaws on the table, the
// start state free, with the helpers that make a situation infeasible by construction.

#include "bench_common.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/core/units.hpp"
#include "decant/kinematics/kinematic_model.hpp"
#include "decant/model/model_library.hpp"
#include "decant/model/scene_model.hpp"
#include "decant/planners/grasp_planner.hpp"
#include "decant/planners/planner_context.hpp"
#include "decant/planners/pour_planner.hpp"
#include "decant/kinematics/situation_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace decant::bench {

inline constexpr double kSourceSpread = 0.08;    ///< [m] half-width of the source's position square.
inline constexpr double kReceiverSpread = 0.06;  ///< [m] half-width of the receiver's position square.
inline constexpr double kMinGap = 0.03;          ///< [m] between the containers' bounding circles.
inline constexpr int kInfeasibleEvery = 10;      ///< Every 10th situation is infeasible by construction.
inline constexpr double kBeyondReach = 1.5;      ///< [m] moved further from the base than any arm reaches.
inline constexpr double kWarmShift = 0.01;       ///< [m] perturbation of the warm pass.
inline constexpr double kWarmTurn = 0.02;        ///< [rad] perturbation of the warm pass.
inline constexpr int kMaxRedraws = 200;          ///< Redraws of one situation before giving up.

/// A situation with its label.
struct Labelled {
  Situation situation;
  bool feasible = true;
};

/// A container the generator cannot use, and why.
struct Exclusion {
  std::string name;   ///< The container.
  std::string reason; ///< Why it is left out.
};

/// Draws the situations of the distribution described at the top of this file.
class SituationGenerator {
public:
  /// A generator around `scene` for the robot of `model`, seeded, over `containers` (every
  /// container of `library` when empty). Throws InvalidArgument("models") when no source is usable,
  /// naming every source and why it was left out, or when there is no receiver.
  SituationGenerator(const ModelLibrary& library, const SceneModel& scene, const KinematicModel& model,
                     std::uint64_t seed, std::vector<ContainerModel> containers = {})
      : library_(library), scene_(scene), model_(model), random_(seed),
        base_(situationFromScene(scene, library, model)), probe_(std::make_shared<KinematicModel>(model)),
        table_top_(scene.table.pose.translation().z() + 0.5 * scene.table.shapes.front().shape.size.z()) {
    if (containers.empty()) containers = library.allContainers();
    for (const ContainerModel& c : containers) {
      if (c.role == ContainerRole::Receiver) {
        receivers_.push_back(c);
      } else if (std::string why = unusable(c); why.empty()) {
        sources_.push_back(c);
      } else {
        excluded_.push_back({c.name, why});
      }
    }
    if (sources_.empty()) {
      std::string reasons;
      for (const Exclusion& e : excluded_) reasons += (reasons.empty() ? "" : "; ") + e.name + ": " + e.reason;
      throw InvalidArgument("models", "no source container is usable (" + (reasons.empty() ? "none given" : reasons) + ")");
    }
    require(!receivers_.empty(), "models", "no receiver container among the models");
  }

  /// Keeps only the named sources (in that order) and receivers; throws InvalidArgument
  /// ("sources"/"receivers") for a name the generator does not hold or an empty result.
  void restrict(const std::vector<std::string>& sources, const std::vector<std::string>& receivers) {
    const auto keep = [](std::vector<ContainerModel>& pool, const std::vector<std::string>& names, const char* what) {
      if (names.empty()) return;
      std::vector<ContainerModel> kept;
      for (const std::string& name : names) {
        const auto it = std::find_if(pool.begin(), pool.end(), [&](const ContainerModel& c) { return c.name == name; });
        require(it != pool.end(), what, "'" + name + "' is not among the usable containers");
        kept.push_back(*it);
      }
      pool = std::move(kept);
    };
    keep(sources_, sources, "sources");
    keep(receivers_, receivers, "receivers");
  }
  /// The usable sources, in order.
  const std::vector<ContainerModel>& sources() const { return sources_; }
  /// The receivers, in order.
  const std::vector<ContainerModel>& receivers() const { return receivers_; }
  /// A free-standing situation with the given source (the receiver drawn as in draw()).
  Situation drawWith(const ContainerModel& source) {
    for (int attempt = 0; attempt < kMaxRedraws; ++attempt)
      if (std::optional<Situation> s = tryPlacing(source)) return *s;
    throw Error("bench: could not place the containers apart");
  }

  /// Sources left out, with why: no graspable part, too wide for the gripper, or too short to keep
  /// the seed's mouth margin above the fingers.
  const std::vector<Exclusion>& excluded() const { return excluded_; }

  /// A free-standing situation (source on the table), the source redrawn with every attempt.
  Situation draw() {
    for (int attempt = 0; attempt < kMaxRedraws; ++attempt)
      if (std::optional<Situation> s = tryPlacing(sources_[random_.uniformIndex(sources_.size())])) return *s;
    throw Error("bench: could not place the containers apart");
  }

  /// Geometry only: the source, tilted by its initial pouring angle about a lip at the four sides of
  /// its mouth, with the lip the pour planner's raise above the receiver's mouth, keeps its lowest
  /// bounding-box corner above the table for at least one side.
  bool pourable(const Situation& s) const {
    const PourParameters k;
    double mouth_top = -1e9;
    for (const Vec3& m : s.receiver.mouth) mouth_top = std::max(mouth_top, (s.receiver_pose * m).z());
    const Eigen::AlignedBox3d& box = s.source.bounding_box;
    double mouth_z = 0.0, reach = 0.0;
    for (const Vec3& m : s.source.mouth) mouth_z = std::max(mouth_z, m.z()), reach = std::max(reach, m.head<2>().norm());
    double best_drop = 1e9;
    for (int side = 0; side < 4; ++side) {
      const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.5 * kPi * side, Vec3::UnitZ()).toRotationMatrix();
      const Vec3 lip = turn * Vec3(reach, 0.0, mouth_z);
      // The top tilts towards the lip side: about the axis orthogonal to the lip direction.
      const Eigen::Matrix3d tilt =
          Eigen::AngleAxisd(s.source.initial_pouring_angle, turn * Vec3::UnitY()).toRotationMatrix();
      double drop = 0.0;
      for (int c = 0; c < 8; ++c) {
        const Vec3 v = tilt * (box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)) - lip);
        drop = std::max(drop, -v.z());
      }
      best_drop = std::min(best_drop, drop);
    }
    return mouth_top + k.raise - best_drop > table_top_;
  }

  /// Moves a world position kBeyondReach further from the robot base, horizontally.
  Vec3 beyondReach(const Vec3& p) const {
    Vec3 out = p - base_.base_pose.translation();
    out.z() = 0.0;
    out = out.norm() > 1e-6 ? Vec3(out.normalized()) : Vec3::UnitX();
    return p + kBeyondReach * out;
  }

  /// A tight closed box around the receiver whose lid is a block filling every height a pouring
  /// location can take (the planner's raise plus its largest extra raise, with room to spare).
  static std::vector<SceneObject> enclosure(const Situation& s) {
    const PourParameters k;
    const Eigen::AlignedBox3d box = s.receiver.bounding_box;
    const Vec3 half = 0.5 * box.sizes() + Vec3::Constant(0.01);
    const Vec3 centre = box.center();
    const double wall = 0.01, top = box.max().z() + 0.01;
    const double height = top - box.min().z();
    const double lid = 2.0 * (k.raise + k.max_extra_raise) + 0.05;
    std::vector<SceneObject> walls;
    const auto add = [&](const std::string& name, const Vec3& size, const Vec3& at) {
      SceneObject o;
      o.name = name;
      o.pose = s.receiver_pose * Eigen::Translation3d(at);
      o.shapes = {{"wall", Shape::box(size.x(), size.y(), size.z())}};
      walls.push_back(o);
    };
    const double z = box.min().z() + 0.5 * height + 0.001;
    add("enclosure_px", {wall, 2 * half.y() + 2 * wall, height}, {centre.x() + half.x() + 0.5 * wall, centre.y(), z});
    add("enclosure_nx", {wall, 2 * half.y() + 2 * wall, height}, {centre.x() - half.x() - 0.5 * wall, centre.y(), z});
    add("enclosure_py", {2 * half.x(), wall, height}, {centre.x(), centre.y() + half.y() + 0.5 * wall, z});
    add("enclosure_ny", {2 * half.x(), wall, height}, {centre.x(), centre.y() - half.y() - 0.5 * wall, z});
    add("enclosure_lid", {2 * half.x() + 2 * wall, 2 * half.y() + 2 * wall, lid},
        {centre.x(), centre.y(), top + 0.5 * lid});
    return walls;
  }

  /// Perturbs a situation for the warm pass (the held source stays in the hand).
  Situation perturb(Situation s) {
    const auto nudge = [&](Pose& pose) {
      pose.translation() += Vec3(random_.uniform(-kWarmShift, kWarmShift), random_.uniform(-kWarmShift, kWarmShift), 0.0);
      pose.linear() = Eigen::AngleAxisd(random_.uniform(-kWarmTurn, kWarmTurn), Vec3::UnitZ()) * pose.linear();
    };
    if (!s.source_in_tool) nudge(s.source_pose);
    nudge(s.receiver_pose);
    return s;
  }

  RandomStream& random() { return random_; }

  /// Radius of a container's bounding circle about its frame's vertical axis [m].
  static double radius(const ContainerModel& c) {
    const Eigen::AlignedBox3d& b = c.bounding_box;
    return std::max({b.min().head<2>().norm(), b.max().head<2>().norm(),
                     Eigen::Vector2d(b.min().x(), b.max().y()).norm(), Eigen::Vector2d(b.max().x(), b.min().y()).norm()});
  }


private:
  /// One placement of `source` and a drawn receiver: apart, with the robot's start state free.
  std::optional<Situation> tryPlacing(const ContainerModel& source) {
    Situation s = base_;
    s.source = source;
    s.receiver = receivers_[random_.uniformIndex(receivers_.size())];
    s.source_pose = place(scene_.source.pose, kSourceSpread);
    s.receiver_pose = place(scene_.receiver.pose, kReceiverSpread);
    const double gap = (s.source_pose.translation() - s.receiver_pose.translation()).head<2>().norm() -
                       radius(s.source) - radius(s.receiver);
    if (gap < kMinGap) return std::nullopt;
    probe_.setSituation(s);  // the robot's start state must be free with the new containers
    if (!probe_.stateValid(s.joints, s.gripper_opening)) return std::nullopt;
    return s;
  }

  /// Geometry only, before any planner runs: why `c` cannot be grasped ("" when it can) by its body,
  /// its handle or its rim: the part must fit the gripper (graspFamilyRefusal), and for the body and
  /// the handle some level grasp keep the margin between fingers and mouth (seed 001 §7.2.1 (4)).
  std::string unusable(const ContainerModel& c) {
    if (!c.graspable) return "no graspable part";
    std::string why;
    for (GraspFamily family : {GraspFamily::Body, GraspFamily::Handle, GraspFamily::Rim}) {
      if (family == GraspFamily::Handle && !c.handle) continue;
      const std::string family_why = unusable(c, family);
      if (family_why.empty()) return "";
      why += std::string(why.empty() ? "" : "; ") + toString(family) + ": " + family_why;
    }
    return why;
  }

  /// Why `family` cannot grasp `c` ("" when it can).
  std::string unusable(const ContainerModel& c, GraspFamily family) {
    const GraspParameters k;
    const std::string refusal = graspFamilyRefusal(model_, c, family, k);
    if (!refusal.empty() || family == GraspFamily::Rim) return refusal;
    GraspRequest request;
    request.situation = base_;
    request.situation.source = c;
    request.parameters = k;
    request.family = family;
    const GraspProblem problem(probe_, request);
    const ProblemDescription& box = problem.description();
    // Some level grasp height must keep both the mouth margin and the fingers above the base.
    for (double ratio = box.lower[2]; ratio <= box.upper[2]; ratio += 0.01) {
      const GraspGeometry g = problem.geometry(Eigen::Vector3d(0.0, 0.0, ratio));
      if (g.margin >= k.min_margin && g.base_clearance >= k.min_base_clearance) return "";
    }
    return "no level grasp keeps min_margin " + fixed(k.min_margin, 3) +
           " m between the fingers and the mouth with the fingers above the base (shorter than the fingers' depth)";
  }

  Pose place(const Pose& around, double spread) {
    Pose p = around;
    p.translation() += Vec3(random_.uniform(-spread, spread), random_.uniform(-spread, spread), 0.0);
    p.linear() = Eigen::AngleAxisd(random_.uniform(-kPi, kPi), Vec3::UnitZ()) * around.linear();
    return p;
  }

  const ModelLibrary& library_;
  const SceneModel& scene_;
  const KinematicModel& model_;
  RandomStream random_;
  Situation base_;
  PlannerContext probe_;    ///< The generator's own context for geometric checks.
  double table_top_ = 0.0;  ///< [m], world z of the table's top face.
  std::vector<ContainerModel> sources_, receivers_;
  std::vector<Exclusion> excluded_;
};


/// The containers a bench run uses: `--models DIR`'s folder when given, else every shipped one.
inline std::vector<ContainerModel> benchContainers(const ModelLibrary& library, const std::string& models) {
  return models.empty() ? library.allContainers() : loadContainerFolder(models);
}

/// The `containers` key of a bench's JSON: every source and receiver the generator uses, with its
/// role and the feasible scenes it was in (`feasible_scenes`, by name), then the excluded sources
/// with `excluded` set to why.
inline std::vector<Json> containerUsage(const SituationGenerator& generator, const std::map<std::string, long>& feasible_scenes) {
  std::vector<Json> out;
  const auto add = [&](const ContainerModel& c) {
    Json row;
    row.set("name", c.name);
    row.set("role", c.role == ContainerRole::Source ? "source" : "receiver");
    const auto it = feasible_scenes.find(c.name);
    row.set("feasible_scenes", it == feasible_scenes.end() ? 0L : it->second);
    out.push_back(row);
  };
  for (const ContainerModel& c : generator.sources()) add(c);
  for (const ContainerModel& c : generator.receivers()) add(c);
  for (const Exclusion& e : generator.excluded()) {
    Json row;
    row.set("name", e.name);
    row.set("role", "source");
    row.set("feasible_scenes", 0L);
    row.set("excluded", e.reason);
    out.push_back(row);
  }
  return out;
}

}  // namespace decant::bench
