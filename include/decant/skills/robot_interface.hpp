#pragma once
// The robot interface (DESIGN.md "Interfaces"): everything the skills read from and command to a
// robot. The skills never touch a robot otherwise, so a robot executive embeds decant by
// implementing this class over its hardware; the simulator (SimulatedRobot) is another
// implementation. Motions block until done or failed; flow control commands velocities at the
// pouring edge that hold while the clock runs (wait).

#include "decant/core/pose.hpp"
#include "decant/kinematics/joint_trajectory.hpp"
#include "decant/tactile/fingertip_sample.hpp"
#include "decant/tactile/tactile_image.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace decant {

/// How a commanded motion (or a period of velocity control) ended.
struct MotionResult {
  bool ok = true;             ///< False when the robot could not complete it.
  std::string reason;         ///< Why not, for people ("collision", "ik", "gripper", "not holding").
  std::string body_a, body_b; ///< The colliding pair when a collision stopped the motion.
  double seconds = 0.0;       ///< Robot time the motion took [s].
};

/// A velocity command at the pouring edge (seed 001 §5.2.1, Fig. 6): the edge point is the centre
/// of rotation; it holds until the next command.
struct PouringCommand {
  double tilt_velocity = 0.0;          ///< d theta / dt about the edge's x axis [rad/s]; positive pours more.
  Vec3 edge_velocity = Vec3::Zero();   ///< Velocity of the edge point in the world [m/s] (shaking, height, spreading).
};

/// The robot as the skills see it.
class RobotInterface {
public:
  virtual ~RobotInterface() = default;

  /// Arm degrees of freedom.
  virtual int dof() const = 0;
  /// Current arm configuration.
  virtual Eigen::VectorXd jointPositions() const = 0;
  /// Current world pose of the tool frame.
  virtual Pose toolPose() const = 0;
  /// Current distance between the fingers [m].
  virtual double gripperOpening() const = 0;
  /// True while the gripper holds the source container.
  virtual bool holding() const = 0;

  /// The robot's clock [s]; monotonic.
  virtual double time() const = 0;
  /// Lets `seconds` (> 0) pass under the current velocity command (a real robot sleeps, the
  /// simulator advances); not ok when the robot had to stop (collision, no IK for the command).
  virtual MotionResult wait(double seconds) = 0;

  /// Executes a timed joint trajectory from the current configuration; blocks until done or failed.
  virtual MotionResult executeTrajectory(const JointTrajectory& trajectory) = 0;
  /// Moves the fingers to `opening` [m] (closing on an object stops at the object); blocks.
  virtual MotionResult moveGripper(double opening) = 0;
  /// Closes the fingers on what lies between them until they press it with `force` [N], the grip
  /// force along the closing line; blocks. Not ok when nothing was gripped, and, in this default
  /// for hands without force control, always not ok with reason "no gripper force control".
  /// Throws InvalidArgument("force") unless force is finite and positive.
  virtual MotionResult gripWithForce(double force);

  /// Sets the pouring edge for velocity control: its pose in the tool frame, x the tipping axis
  /// (positive rotation pours more). Resets pouringAngle() to 0 and the command to zero.
  virtual void setPouringEdge(const Pose& edge_in_tool) = 0;
  /// The velocity command applied from now on (requires setPouringEdge).
  virtual void commandPouring(const PouringCommand& command) = 0;
  /// theta: rotation about the edge's x axis since setPouringEdge [rad].
  virtual double pouringAngle() const = 0;
  /// World pose of the pouring edge (tool pose times the edge in the tool).
  virtual Pose edgePose() const = 0;

  /// Material in the receiver [kg], as the robot's sensor (scale, vision) reports it.
  virtual double pouredAmount() const = 0;
  /// Observed flow into the receiver [kg/s].
  virtual double flowRate() const = 0;
  /// Material mass held in the source [kg] when the robot can weigh it (tactile mass estimate).
  virtual std::optional<double> heldMaterialMass() const { return std::nullopt; }
  /// Latest fingertip force samples, one per fingertip; empty when the hand has no such sensors.
  virtual std::vector<FingertipSample> fingertips() const { return {}; }
  /// Latest tactile-array frames, one per pad (seed 002's matrices); empty when the hand has none.
  virtual std::vector<TactileImage> tactileImages() const { return {}; }
};

}  // namespace decant
