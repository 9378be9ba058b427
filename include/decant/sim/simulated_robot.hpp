#pragma once
// A simulated robot implementing the robot interface (tests and benchmarks only): joint
// trajectories run kinematically at a fixed control step, the source container follows the
// gripper once grasped, every state is checked in an FCL world of the scene (a collision stops
// the motion and fails it), the pouring edge is velocity-controlled by IK about the edge point,
// and the held material leaves the source by the FlowModel; the stream lands in the receiver or
// is spilled. Simulated time runs as fast as the computer allows.
//
// Approximations (ours):
// - Control steps: every motion is cut into steps of control_step (the last one shorter); each
//   step feeds the flow model the source's world rotation and its acceleration (second
//   difference of the source origin's world position over the last two steps), then draws the
//   sensor noise once. The flow model steps whether or not the source is held (upright and
//   standing, nothing flows).
// - Stream: the step's outflow leaves at the lip point (source pose * FlowModel::lipPoint()) and
//   flies ballistically at FlowModel::exitSpeed() along the mouth's normal: horizontally (the
//   normal's horizontal part) while the normal points up, as a stream over a weir; along the
//   normal once it points down, as from an inverted bottle; the lip's outward horizontal
//   direction (from the centre of the source's collision bounding box to the lip point) when the
//   normal is vertical. It falls freely to the height of the receiver's mouth (the mean height of
//   its mouth points); where that point lies inside the receiver's mouth polygon (world xy), the mass
//   lands in the receiver when its fall is over (the receiver's scale sees it then; until then it
//   is in flight), else it is spilled. The stream lands as a disc of diameter
//   max(min_stream_width, stream_width_share * the source's mouth opening) about that point; the
//   share of the disc inside the polygon (19 points: the centre and rings at 1/3 and 2/3 of the
//   radius, and the rim) lands, the rest is spilled. The source's own velocity, air drag and the
//   stream hitting a rim or the receiver's outside are ignored.
// - Scale: the receiver's scale follows the landed mass with a first-order lag of time constant
//   scale_lag (r += (1 - exp(-dt / lag)) (m - r) per control step) and reads r + scale_bias plus
//   the flow model's amount noise; flowRate() is the reading's change over the last control step
//   plus the flow noise. heldMaterialMass() is a tactile mass sensor: when held_mass_sensor is
//   false (a hand without fingertip sensors) it reports nothing.
// - Collisions: contacts between the source and the hand links never count (held, or with the
//   gripper around it at a grasp); nor does the source resting on the table (a contact of at
//   most 1 mm depth), so a source grasped where it stands can be lifted.
// - Grasping (moveGripper): a closing gripper holds the source when the tool's closing line (the
//   tool origin along GripperModel::opening_axis) passes within grasp_tolerance of the graspable
//   cylinder's axis segment between the fingers, the approach and the closing axis are within
//   options.max_grasp_tilt (45 deg) of orthogonal to the cylinder axis, and the cylinder's width
//   lies between the target and the current opening; the fingers stop at the width and the source
//   is held where it is (source_in_tool = tool^-1 * source). A source with a handle is held by the
//   handle's bar by the same rule, tried after its body's cylinder; last, by its rim
//   (containerRim), when the tool point lies within grasp_tolerance of the wall's middle below the
//   rim (no deeper than the wall is free), the fingers close across the wall and the approach is
//   within max_grasp_tilt of straight down, the wall's thickness between the two openings. Only moveGripper grasps and releases;
//   gripper openings inside a trajectory move the fingers (collision-checked) but are ignored
//   while holding.
// - Release: opening beyond the width lets the source go where it is; it must stand on the table
//   (frame origin over the table and within support_tolerance of its top, upright within 0.1 rad),
//   and is then set exactly onto the top; otherwise it stays where it was let go, detached, and
//   the motion reports "source not supported".
// - Grip (Coulomb friction): the two fingers press on the source with a normal force F and hold
//   it by friction at two contacts, so they carry at most 2 grip_friction F. F is gripWithForce's
//   force; a position grasp (moveGripper closing on the source, or a situation that starts held)
//   squeezes at max_grip_force, as a position-controlled gripper stalled on an object pushes at
//   its force limit. The load is m |a + g z|: m the container's empty mass plus the material it
//   holds now (the flow model's truth, which drops while pouring), a the acceleration the flow
//   model gets (the source origin's second difference), g kGravity. The whole load counts as
//   tangential (conservative: a part along the closing axis would be carried by a finger's normal
//   force); the torque of an off-centre centre of mass and the rotational acceleration of the
//   centre of mass are ignored. While the source rests on the table (frame origin over it, at most
//   1 mm above its top, upright within 0.1 rad) the table carries it. Every control step while
//   holding, and every gripWithForce on a held source, checks the load; when it exceeds the
//   capacity the source slips: it is let go as by a release (onto the table top when it stands
//   there, else detached where it was; there is no falling), truth().slipped is set, and the
//   motion stops after that step, not ok with "source slipped from the grip: load L N exceeds the
//   friction capacity 2 * mu * F N = C N".
// - Velocity control: the desired edge pose is integrated from the command (rotation about its own
//   x axis through the edge point, then translation) starting from the actual edge pose after
//   setPouringEdge or any other motion, so IK tolerances do not accumulate as drift; each step's IK
//   starts from the current joints.

#include "decant/core/units.hpp"
#include "decant/kinematics/kinematic_model.hpp"
#include "decant/model/material_model.hpp"
#include "decant/model/situation.hpp"
#include "decant/sim/flow_model.hpp"
#include "decant/skills/robot_interface.hpp"

#include <memory>
#include <optional>
#include <string>

namespace decant {

/// Named settings of the simulated robot (ours unless marked).
struct SimulatedRobotOptions {
  double control_step = 0.02;      ///< Control period [s] (REFERENCE §2: 0.02 s).
  double gripper_speed = 0.05;     ///< Finger opening speed [m/s].
  double grasp_tolerance = 0.015;  ///< A closing gripper holds the source when the tool's closing line passes within this of the graspable axis [m].
  double support_tolerance = 0.01; ///< A released source must stand within this of the table top [m], upright within 0.1 rad.
  double link_padding = 0.0;       ///< Robot-link padding of the collision world [m].
  double max_joint_step = 0.05;    ///< Pouring control: largest joint change per control step before it fails [rad].
  double max_grip_force = 100.0;   ///< Ours: the largest grip force gripWithForce accepts [N] (a parallel gripper's range); a position grasp squeezes at it.
  /// Coulomb friction coefficient of the finger pads on the source (the grip model in the header
  /// comment): rubber-like pads on plastic, glass or ceramic are commonly quoted at 0.5-1.0; 0.8 as
  /// TrxHandParameters::mu_static (docs/tactile.md).
  double grip_friction = 0.8;
  /// Largest tilt of the approach and closing axes from orthogonal to the graspable axis at which
  /// closing fingers hold the source [rad]: the grasp planner's rule (REFERENCE §1 "grasp": tilt
  /// within +-45 deg), stated here as the hand's physics, not read from the planner.
  double max_grasp_tilt = deg2rad(45.0);
  double scale_lag = 0.0;          ///< Time constant of the receiver scale's first-order lag [s] (0: none).
  double scale_bias = 0.0;         ///< Constant offset of the receiver scale's reading [kg].
  bool held_mass_sensor = true;    ///< heldMaterialMass() reports the held material (a tactile mass estimate) when true.
  double min_stream_width = 0.005; ///< Ours: the narrowest stream footprint at landing [m] (a few grains, a thin jet).
  double stream_width_share = 0.5; ///< Ours: the stream's footprint as a share of the source's mouth opening.
  FlowModelParameters flow;        ///< The flow model's constants.
  std::uint64_t seed = 0;          ///< Seeds the flow model and the sensor noise.
};

/// Ground truth of a simulated pour (what sensors cannot see).
struct SimulatedTruth {
  double in_receiver = 0.0;  ///< Material that landed in the receiver [kg].
  double spilled = 0.0;      ///< Material that missed it [kg].
  double held = 0.0;         ///< Material still in the source [kg].
  double in_flight = 0.0;    ///< Material falling towards the receiver, not landed yet [kg] (all of it lands in the receiver).
  double grip_force = 0.0;   ///< The force gripWithForce holds the source with [N]; 0 after a position grasp or while nothing is held.
  bool slipped = false;      ///< The held source slipped from the grip and was dropped (the grip model in the header comment).
  bool collided = false;     ///< A motion hit something.
  std::string collision_a, collision_b; ///< The first colliding pair.
};

/// The simulated robot.
class SimulatedRobot : public RobotInterface {
public:
  /// A robot of `model` standing at situation.base_pose at situation.joints with the scene's
  /// table, containers and obstacles; the source holds `fill_mass` [kg] of `material`, and is
  /// held from the start when situation.source_in_tool is set. Throws InvalidArgument naming the
  /// argument for a null model or one without a gripper, invalid options ("options.FIELD"), an
  /// invalid situation (an opening outside the gripper's range included), material or fill.
  SimulatedRobot(std::shared_ptr<const KinematicModel> model, const Situation& situation,
                 const MaterialModel& material, double fill_mass, SimulatedRobotOptions options = {});
  ~SimulatedRobot() override;
  SimulatedRobot(const SimulatedRobot&) = delete;
  SimulatedRobot& operator=(const SimulatedRobot&) = delete;

  int dof() const override;
  Eigen::VectorXd jointPositions() const override;
  Pose toolPose() const override;
  double gripperOpening() const override;
  bool holding() const override;
  double time() const override;
  /// Runs ceil(seconds / control_step) control steps (at least one) of the current command; with a
  /// non-zero command each step solves IK for the next edge pose. Stops after the failing step
  /// with "not holding", "ik" (no solution or a joint would move more than max_joint_step),
  /// "collision" or "source slipped from the grip: ..."; the robot then stands where it was, and
  /// may be commanded further.
  MotionResult wait(double seconds) override;
  /// Runs the trajectory at the control step, checking its dense states (5 mm / 1 deg); not ok
  /// with "trajectory does not start at the current state" (first waypoint more than 1e-3 rad off;
  /// nothing moves), with the joint named when a segment is faster than its velocity limit
  /// (findVelocityLimitViolation; nothing moves), "collision" (stopped at the last free state, the clock advanced to it) or
  /// "source slipped from the grip: ..." (stopped after the control step at which it slipped).
  MotionResult executeTrajectory(const JointTrajectory& trajectory) override;
  /// Moves the fingers at gripper_speed (grasping and releasing as in the header comment); throws
  /// InvalidArgument("opening") outside the gripper's range.
  MotionResult moveGripper(double opening) override;
  /// Closes at gripper_speed; holds the source (as a closing moveGripper would) and records the
  /// force in truth().grip_force, else closes fully and is not ok with "nothing between the
  /// fingers". The grasp is kinematic (the fingers stop at the graspable width), but the force sets
  /// what the grip carries by friction: too weak a grip lets the source slip once the table no
  /// longer carries it (header comment), at once when it is already lifted. Throws
  /// InvalidArgument("force") unless 0 < force <= options.max_grip_force.
  MotionResult gripWithForce(double force) override;
  void setPouringEdge(const Pose& edge_in_tool) override;
  /// Throws std::logic_error before setPouringEdge, InvalidArgument("command.*") for non-finite values.
  void commandPouring(const PouringCommand& command) override;
  double pouringAngle() const override;  ///< Sum of the tilt steps achieved (within the IK tolerance).
  Pose edgePose() const override;  ///< The tool pose itself before setPouringEdge.
  double pouredAmount() const override;  ///< The scale's lagged reading of the landed mass, its bias and the amount noise.
  double flowRate() const override;      ///< The scale reading's change over the last control step per second, plus noise.
  std::optional<double> heldMaterialMass() const override; ///< The held material plus amount noise, when holding and held_mass_sensor.

  /// What the sensors do not see.
  SimulatedTruth truth() const;
  /// The source container's world pose now (held or standing).
  Pose sourcePose() const;
  /// The situation a perception system would report now: joints, gripper, the source's pose (or
  /// source_in_tool while held), the receiver, table and obstacles.
  Situation currentSituation() const;
  /// The flow model of the source.
  const FlowModel& flow() const;
  /// The options.
  const SimulatedRobotOptions& options() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace decant
