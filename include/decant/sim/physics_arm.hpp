#pragma once
// The robot as a Bullet Featherstone multibody in a PhysicsWorld (issue 20 "The arm"): one link
// per link of the kinematic tree below base_link, with the URDF's masses and inertias, a fixed
// base at the robot's base pose, and a joint motor on every movable joint.
//
// The control law (ours), per joint and physics step: the motor is a velocity constraint whose
// impulse is bounded by the joint's effort limit times the step, driven to
//   v_cmd = clamp(qd_ref + position_gain * (q_ref - q), -max_velocity, max_velocity),
// a PD law in the constraint solver's implicit form (the proportional term on position, the
// derivative term the solver's velocity target): stable at any gain the step allows, it holds the
// arm against gravity and load as long as the effort suffices, and saturates at the URDF's limits
// as a real drive does. Arm joints follow the reference; the gripper's finger joints follow the
// commanded opening (mimic joints their leader); joints off the arm chain hold their value.
//
// Defaults where the URDF is silent (ours): a link without <inertial> gets the mass of its
// collision shapes' volume at default_density (at least min_link_mass) and the inertia of a
// solid box of their bounding box, about its centre; a joint without an effort limit gets
// default_effort; one without a velocity limit default_velocity.
//
// Not modelled: joint friction and damping, motor dynamics and current limits, self-collision
// between the robot's own links (the planners' FCL world checks it), the links above base_link.
//
// The PhysicsWorld must outlive the arm.

#include "decant/kinematics/joint_trajectory.hpp"
#include "decant/kinematics/kinematic_model.hpp"
#include "decant/sim/physics_world.hpp"

#include <Eigen/Core>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace decant {

/// Named settings of the physics arm (ours unless marked).
struct PhysicsArmOptions {
  double position_gain = 40.0;      ///< Proportional gain of the PD law [1/s] (header comment): a 25 ms time constant.
  double default_density = 1000.0;  ///< Link density where the URDF gives no <inertial> [kg/m^3] (water; plastic is 900-1400).
  double min_link_mass = 0.01;      ///< Smallest default link mass [kg].
  double default_effort = 50.0;     ///< Effort limit of a joint whose URDF gives none [N m or N].
  double default_velocity = 1.0;    ///< Velocity limit of a joint whose URDF gives none [rad/s or m/s].
  double max_tracking_error = 0.05; ///< A trajectory fails when a saturated joint lags its reference by more [rad or m].
  SurfaceProperties surface{0.8, 0.0, 0.0, 0.0}; ///< Links' surfaces: 0.8 as SimulatedRobotOptions::grip_friction (rubber-like pads).
};

/// How tracking a trajectory ended.
struct TrackingResult {
  bool ok = true;                  ///< False when the trajectory could not be followed.
  std::string reason;              ///< Why not, naming the joint.
  std::string joint;               ///< The joint that failed.
  double max_tracking_error = 0.0; ///< Largest |q_ref - q| over the arm joints and steps [rad or m].
  double final_error = 0.0;        ///< Largest |q_ref - q| at the end [rad or m].
  double seconds = 0.0;            ///< Simulated time taken [s].
};

/// The robot in a physics world.
class PhysicsArm {
public:
  /// Builds the multibody of `model` with its base link at `base_pose`, its arm at `joints` (dof
  /// entries) and the fingers at `gripper_opening` (ignored without a gripper), all at rest, and
  /// adds it to `world` (its links named as the robot's links). Throws InvalidArgument naming the
  /// argument for a null model, a wrong-sized or non-finite configuration, an invalid pose or
  /// options ("options.FIELD"), and ("model") when a link's name is already a body of the world.
  PhysicsArm(PhysicsWorld& world, std::shared_ptr<const KinematicModel> model, const Pose& base_pose,
             const Eigen::VectorXd& joints, double gripper_opening, PhysicsArmOptions options = {});
  ~PhysicsArm();
  PhysicsArm(const PhysicsArm&) = delete;
  PhysicsArm& operator=(const PhysicsArm&) = delete;

  /// Number of arm joints.
  int dof() const;
  /// Arm joint positions now [rad or m].
  Eigen::VectorXd jointPositions() const;
  /// Arm joint velocities now.
  Eigen::VectorXd jointVelocities() const;
  /// The arm joints' motor efforts over the last step [N m or N] (signed).
  Eigen::VectorXd jointEfforts() const;
  /// Effort limits of the arm joints in force (the URDF's or default_effort).
  Eigen::VectorXd effortLimits() const;
  /// Velocity limits of the arm joints in force (the URDF's or default_velocity).
  Eigen::VectorXd velocityLimits() const;
  /// Distance between the fingers now [m], from the driving joint (0 without a gripper).
  double gripperOpening() const;
  /// The fingers' driving joint's motor force over the last step [N] (the squeeze; 0 without a gripper).
  double gripperForce() const;

  /// Sets the arm's reference (q_ref, qd_ref) for the following steps; throws InvalidArgument naming
  /// the argument for wrong sizes or non-finite values.
  void setArmReference(const Eigen::VectorXd& position, const Eigen::VectorXd& velocity);
  /// Drives the fingers towards `opening` [m] (clamped to the gripper's range) at `speed` [m/s]
  /// pushing with at most `max_force` [N] at the driving joint (within its effort limit). Throws
  /// InvalidArgument("speed") / ("max_force") unless finite and > 0.
  void setGripperReference(double opening, double speed, double max_force);
  /// Applies the references to the motors and steps the world once.
  void step();
  /// Follows `trajectory` from the current state: the reference is its linear interpolation at the
  /// world's step, its segment velocity the velocity reference, and the fingers follow its openings
  /// when it has them; after its end the arm settles for `settle` seconds. Not ok, before anything
  /// moves, with the joint named when a segment exceeds a velocity limit (findVelocityLimitViolation),
  /// with "trajectory does not start at the current state" when its first waypoint is more than
  /// 1e-3 rad from the joints, and during the motion when a joint at its effort limit lags its
  /// reference by more than max_tracking_error ("joint 'J' cannot follow: ..."). `monitor`, when
  /// given, runs after every step; a non-empty answer stops the motion there (the arm then holds
  /// where it is) and becomes the reason.
  TrackingResult track(const JointTrajectory& trajectory, double settle = 0.1,
                       const std::function<std::string()>& monitor = {});
  /// Holds the arm where it is now (reference = the measured joints, at rest).
  void hold();

  /// World body id of a link's collider, or -1 for a link without collision shapes.
  int linkBody(const std::string& link) const;
  /// World pose of a link's frame now (FK of the simulated joints).
  Pose linkPose(const std::string& link) const;
  /// The tool frame's world pose now.
  Pose toolPose() const;
  /// The kinematic model.
  const KinematicModel& model() const;
  /// The options.
  const PhysicsArmOptions& options() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace decant
