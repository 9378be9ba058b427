#pragma once
// What the two collision worlds share (DESIGN.md: every plan is checked in two independent worlds):
// the planning world on FCL (CollisionWorld) and the validation world on Bullet (ValidationWorld)
// hold the same robot, the same named objects and the same allowed-collision rules, and answer the
// same queries. Code that builds a world or asks it a question takes a CollisionScene&, so that one
// piece serves both, and a third world (another checker, a distance field) plugs in here.

#include "decant/collision/allowed_collision_matrix.hpp"
#include "decant/collision/collision_request.hpp"
#include "decant/kinematics/kinematic_model.hpp"
#include "decant/model/model_library.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace decant {

/// A collision world of one robot and named objects. Not thread-safe: one per thread. Every shape
/// and pose given to a world (the robot's links, objects, attachments, the base pose) is held to
/// collision_limits.hpp's bounds and refused with InvalidArgument beyond them.
class CollisionScene {
public:
  virtual ~CollisionScene() = default;

  /// The kinematic model of the robot.
  virtual const KinematicModel& model() const = 0;
  /// The robot's base link pose in the world.
  virtual void setBasePose(const Pose& base_pose) = 0;
  /// Adds the table, receiver, source ("source") and obstacles of a scene, and sets the base pose;
  /// a scene whose names repeat or clash, or whose shapes a world refuses, adds nothing (throws
  /// InvalidArgument). The same for every world: it is built from addObject and setBasePose.
  void addScene(const SceneModel& scene, const ModelLibrary& library, double padding = 0.0);
  /// Adds a static object of named shapes at a world pose; throws InvalidArgument on a duplicate
  /// name, or a shape (padded and scaled) or pose beyond the worlds' bounds.
  virtual void addObject(const std::string& name, const std::vector<CollisionShape>& shapes, const Pose& pose,
                         double padding = 0.0, double scale = 1.0) = 0;
  /// Moves a static object.
  virtual void setObjectPose(const std::string& name, const Pose& pose) = 0;
  /// Removes an object (static or attached) and its allowed-matrix entries.
  virtual void removeObject(const std::string& name) = 0;
  /// True when an object (static or attached) has this name.
  virtual bool hasObject(const std::string& name) const = 0;
  /// Attaches a static object to a robot link, keeping its world pose relative to the link at the
  /// current state; touch_links may touch it (the fingers at the grasp).
  virtual void attachObject(const std::string& name, const std::string& link,
                            const std::vector<std::string>& touch_links) = 0;
  /// Attaches new shapes to a link at a fixed pose in the link frame.
  virtual void attachObject(const std::string& name, const std::vector<CollisionShape>& shapes, const std::string& link,
                            const Pose& pose_in_link, const std::vector<std::string>& touch_links,
                            double padding = 0.0) = 0;
  /// Detaches an object and leaves it in the scene at its current world pose.
  virtual void detachObject(const std::string& name) = 0;
  /// The allowed-collision matrix (robot defaults plus whatever callers add).
  virtual AllowedCollisionMatrix& allowed() = 0;
  /// Read-only allowed-collision matrix.
  virtual const AllowedCollisionMatrix& allowed() const = 0;

  /// Sets the arm configuration and the gripper opening; moves links and attached objects.
  virtual void setState(const Eigen::VectorXd& q, double gripper_opening = 0.0) = 0;
  /// Runs a query at the current state.
  virtual CollisionResult check(const CollisionRequest& request) const = 0;
  /// True when any non-allowed pair touches at the current state (stops at the first contact).
  virtual bool inCollision() const = 0;
  /// Sets the state, then inCollision(); the same for every world.
  bool inCollision(const Eigen::VectorXd& q, double gripper_opening = 0.0);

protected:
  CollisionScene() = default;
  CollisionScene(const CollisionScene&) = default;
  CollisionScene& operator=(const CollisionScene&) = default;
  CollisionScene(CollisionScene&&) = default;
  CollisionScene& operator=(CollisionScene&&) = default;
};

}  // namespace decant
