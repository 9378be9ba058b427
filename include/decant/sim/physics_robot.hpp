#pragma once
// The physics simulator as a robot (issue 20): the second implementation of the robot interface
// in the sim layer, on Bullet dynamics. The arm is a PhysicsArm (a multibody under its URDF's
// effort and velocity limits, PD joint motors); the fingers are driven joints that hold the
// source by friction only; the source and the receiver are open shells (physics_container.hpp);
// the material is particles (particle_set.hpp); the table and the obstacles are static bodies.
// Nothing is shared with the planners' models but the geometry they are given: flow is what the
// particles do, the grip what friction carries, the motion what the drives achieve.
//
// How each call runs (ours):
// - Control: the world steps at its fixed step (2 ms); the robot's control period is
//   control_step (20 ms, as the kinematic simulator's). Collisions, slips and the scale are
//   checked once per control period.
// - executeTrajectory: the arm tracks the trajectory (PhysicsArm::track: velocity limits checked
//   first, naming the joint; a saturated drive that lags fails naming it). While the source is
//   held the fingers keep squeezing and the trajectory's openings are ignored.
// - moveGripper / gripWithForce: the fingers move at gripper_speed and push with at most the given
//   force (a position grasp pushes with max_grip_force, as a position-controlled gripper stalled
//   on an object pushes at its force limit), until they reach the opening or stall on something.
//   The source is held while both finger links press on it with at least hold_force each.
// - Pouring (setPouringEdge, commandPouring, wait): each control period the desired edge pose is
//   integrated from the command (rotation about its own x axis through the edge point, then
//   translation), solved by IK from the last commanded joints, and the arm's reference moves there
//   linearly over the period; an IK failure or a joint step above max_joint_step fails with "ik".
// - Collisions: a contact deeper than collision_depth or pressing harder than touch_force between
//   a robot link and the table, an obstacle or the receiver, between a link outside the hand and
//   the source, or between the source and an obstacle or the receiver, stops the motion
//   ("collision", the pair named); the held source counts against the table only deeper than
//   collision_depth (it is put down on it). Fingers on the source, the standing source on the
//   table and particles never count.
// - Slip: while held, the source sliding more than slip_distance at the fingers (the point between
//   the pads at the grasp) from where it was gripped, or the fingers off it for lost_time without
//   being told to open, drops it ("source slipped from the grip"); truth().slipped is set. It may
//   turn about that point (a two-pad grip's torsional friction is small).
// - Sensors: the receiver's scale reads the particles in its inner volume through a first-order
//   lag (scale_lag), plus scale_bias and Gaussian noise (scale_noise); flowRate() is the
//   reading's change over the last control period. heldMaterialMass() is the particles in the
//   source plus noise (held_mass_sensor).
// - Truth: particles in the receiver's inner volume are poured, those in the source held, the
//   rest in flight while they move faster than flight_speed, else spilled.
//
// Limits (refused with InvalidArgument naming the argument): a situation starting with the source
// held; a spouted source (physics_container.hpp); a fill beyond what the particle lattice holds.

#include "decant/kinematics/kinematic_model.hpp"
#include "decant/model/material_model.hpp"
#include "decant/model/situation.hpp"
#include "decant/sim/particle_set.hpp"
#include "decant/sim/physics_arm.hpp"
#include "decant/sim/physics_container.hpp"
#include "decant/sim/physics_world.hpp"
#include "decant/sim/simulated_robot.hpp"
#include "decant/skills/robot_interface.hpp"

#include <cstdint>
#include <memory>

namespace decant {

/// Named settings of the physics robot (ours unless marked).
struct PhysicsRobotOptions {
  PhysicsWorldOptions world = particleWorldOptions(); ///< The world (10 solver iterations, 2 ms).
  PhysicsArmOptions arm;                ///< The arm's control and defaults.
  PhysicsContainerOptions containers;   ///< The shells of the source and the receiver.
  ParticleOptions particles;            ///< The fill.
  double control_step = 0.02;           ///< Control period [s] (REFERENCE §2: 0.02 s, as SimulatedRobotOptions).
  double gripper_speed = 0.05;          ///< Finger opening speed [m/s] (as SimulatedRobotOptions).
  double max_grip_force = 100.0;        ///< A position grasp squeezes at this [N] (as SimulatedRobotOptions), capped by the finger joint's effort.
  double hold_force = 0.1;              ///< Each finger link pressing on the source with at least this [N] touches it (both: held).
  double collision_depth = 0.001;       ///< Contacts deeper than this count as collisions [m] (header comment).
  double touch_force = 1.0;             ///< Contacts pressing harder than this count as collisions too [N]: a driven arm does not sink into a table, it pushes on it.
  /// The source sliding this far at the fingers (the point between the pads at the grasp, in the
  /// tool frame) counts as lost [m]. A turn about that point does not move it and is not a loss:
  /// a two-pad grip's torsional friction is small, and what a turned container does (spill, hit,
  /// stand askew) the truth judges.
  double slip_distance = 0.01;
  /// Both fingers off the held source for this long, without being told to open, counts as lost
  /// [s]. Bullet's contact points come and go from one step to the next (a pad's point leaves the
  /// manifold and returns), so one control period without contact is not a loss; a source really
  /// let go falls slip_distance in 45 ms, so the slide catches a real drop before this does.
  double lost_time = 0.1;
  double flight_speed = 0.05;           ///< Particles outside both containers faster than this are in flight [m/s].
  double max_joint_step = 0.05;         ///< Pouring control: largest joint change per control period [rad] (as SimulatedRobotOptions).
  double scale_lag = 0.0;               ///< Time constant of the receiver scale's first-order lag [s].
  double scale_bias = 0.0;              ///< Constant offset of the scale's reading [kg].
  double scale_noise = 0.0002;          ///< Standard deviation of the scale's reading [kg] (a kitchen scale's 0.1-0.5 g).
  bool held_mass_sensor = false;        ///< heldMaterialMass() reports the held particles (plus scale_noise) when true.
  std::uint64_t seed = 0;               ///< Seeds the particle placement and the sensor noise.
};

/// The physics simulator.
class PhysicsRobot : public RobotInterface {
public:
  /// A robot of `model` at situation.base_pose and situation.joints, the fingers at
  /// situation.gripper_opening, with the scene's table, obstacles, receiver and the source holding
  /// `fill_mass` [kg] of `material` as particles, all at rest (header comment for what is refused).
  PhysicsRobot(std::shared_ptr<const KinematicModel> model, const Situation& situation, const MaterialModel& material,
               double fill_mass, PhysicsRobotOptions options = {});
  ~PhysicsRobot() override;
  PhysicsRobot(const PhysicsRobot&) = delete;
  PhysicsRobot& operator=(const PhysicsRobot&) = delete;

  int dof() const override;
  Eigen::VectorXd jointPositions() const override;
  Pose toolPose() const override;
  double gripperOpening() const override;
  /// From the grip until a release or a loss (the slip rule: a pad briefly off the source still holds).
  bool holding() const override;
  double time() const override;
  /// Runs ceil(seconds / control_step) control periods of the current command (header comment).
  MotionResult wait(double seconds) override;
  /// Tracks the trajectory (header comment); not ok with the joint named, "trajectory does not
  /// start at the current state", "collision" or "source slipped from the grip".
  MotionResult executeTrajectory(const JointTrajectory& trajectory) override;
  /// Moves the fingers (header comment); throws InvalidArgument("opening") outside the gripper's range.
  MotionResult moveGripper(double opening) override;
  /// Closes with at most `force` [N]; not ok with "nothing between the fingers" when it holds
  /// nothing. Throws InvalidArgument("force") unless 0 < force <= options.max_grip_force.
  MotionResult gripWithForce(double force) override;
  void setPouringEdge(const Pose& edge_in_tool) override;
  /// Throws std::logic_error before setPouringEdge, InvalidArgument("command.*") for non-finite values.
  void commandPouring(const PouringCommand& command) override;
  double pouringAngle() const override;  ///< Sum of the commanded tilt steps that IK reached.
  Pose edgePose() const override;        ///< The measured tool pose times the edge (the tool pose before setPouringEdge).
  double pouredAmount() const override;  ///< The scale's reading (header comment).
  double flowRate() const override;      ///< The reading's change over the last control period per second.
  std::optional<double> heldMaterialMass() const override; ///< The held particles plus noise, when holding and held_mass_sensor.

  /// What the sensors do not see (SimulatedTruth's meaning; in_flight as in the header comment).
  SimulatedTruth truth() const;
  /// The source container's world pose now.
  Pose sourcePose() const;
  /// The physics world (for inspection).
  const PhysicsWorld& world() const;
  /// The particles.
  const ParticleSet& particles() const;
  /// The options.
  const PhysicsRobotOptions& options() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace decant
