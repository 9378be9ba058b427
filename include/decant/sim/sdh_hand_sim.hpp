#pragma once
// A simulated 3-finger, 2-phalanx hand like the Schunk SDH-2 (seed 002 §3.1) with a Weiss tactile
// matrix per phalanx (6x14 proximal, 6x13 distal, 12-bit, 3.4 mm tactels) grasping one object of the
// seed 002 set on a table: joint-space closing with a torque limit, per-phalanx contact from the
// object's shape, size and position, series pad-object compliance, a Hertz-like contact-patch
// pressure rendered into tactels (noise, dead band, saturation, uncovered pad ends), the object
// pushed on the table by one-sided contact, squeezed out when a contact normal leaves the friction
// cone, and lift/hold with Coulomb slip and rotation. Parameters: docs/tactile.md.

#include "decant/core/random.hpp"
#include "decant/sim/tactile_objects.hpp"
#include "decant/tactile/reactive_grasp.hpp"

#include <array>
#include <string>

namespace decant {

/// Constants of the simulated hand.
struct SdhHandSimParameters {
  /// Distance between the opposing proximal pads with the hand open [m].
  double aperture = 0.17;
  /// Closing travel per radian of the proximal and distal joints at the pad [m/rad].
  double proximal_lever = 0.065;
  /// See proximal_lever.
  double distal_lever = 0.045;
  /// Joint closing limit [rad].
  double joint_limit = 1.4;
  /// Largest normal force a phalanx's motor can apply [N] (torque limit over the lever).
  double proximal_force_limit = 12.0;
  /// See proximal_force_limit.
  double distal_force_limit = 8.0;
  /// Pad elastomer stiffness [N/m] in series with the object.
  double pad_stiffness = 8000.0;
  /// Height of the distal pad's centre above the proximal pad's centre [m].
  double distal_height = 0.055;
  /// Length of each pad's sensor along the phalanx [m]: rows x 3.4 mm.
  double proximal_sensor_length = 14 * 3.4e-3;
  /// See proximal_sensor_length.
  double distal_sensor_length = 13 * 3.4e-3;
  /// Tactel noise [counts] and dead band [counts] (values below read zero).
  double tactel_noise = 6.0;
  /// See tactel_noise.
  double dead_band = 25.0;
  /// Table friction coefficient for pushing the object.
  double table_friction = 0.4;
  /// Tactile frame period [s].
  double frame_period = 0.01;
  /// Peak acceleration of the arm during the lift and transport [m/s^2].
  double lift_acceleration = 1.0;
  /// Noise of the pad force each phalanx's motor current gives (ReactiveGraspInput::joint_effort)
  /// [N, one standard deviation]. Ours: current-based force estimates on small hand motors resolve a
  /// few tenths of a newton; gear friction is taken as calibrated out.
  double effort_noise = 0.25;
  /// When false the hand reports no motor force (joint_effort NaN), as a hand without current sensing.
  bool report_effort = true;
};

/// A grasp position of seed 002 Fig. 7b: offset of the object's centre towards the fingers (+) or
/// the thumb (-) [m] and its height above the proximal pads' centre (away from the wrist) [m].
struct GraspPosition {
  /// Offset along the closing axis [m].
  double across = 0.0;
  /// Offset along the fingers [m].
  double along = 0.0;
};

/// The six positions (close/away from the wrist x towards thumb / centred / towards the fingers).
std::array<GraspPosition, 6> seed002Positions();

/// Outcome classes of seed 002 Table 3, plus success.
enum class GraspOutcome { Success, NoGrasp, NoLift, Rotated, Slip };
/// Lower-case name of an outcome.
const char* toString(GraspOutcome outcome);

/// The result of one simulated grasp trial.
struct GraspTrialResult {
  /// Outcome.
  GraspOutcome outcome = GraspOutcome::NoGrasp;
  /// Largest normal force on any phalanx during the trial [N].
  double peak_phalanx_force = 0.0;
  /// True if a deformable object's damage threshold was exceeded.
  bool damaged = false;
  /// Grasp force while held: the sum over the tactile matrices of the strongest region's F = P * A
  /// (seed 002 §3.2, offline processing) [N].
  double grasp_force = 0.0;
  /// True total normal force while held [N].
  double true_force = 0.0;
  /// Slip reactions of the reactive grasp.
  int slip_reactions = 0;
  /// Simulated duration [s].
  double duration = 0.0;
};

/// The simulated hand and one object; a trial runs either controller to the end of lift/hold.
class SdhHandSim {
public:
  /// A hand grasping `object` at `position`, perturbed per trial from `seed` (object placement
  /// +-3 mm, friction and mass +-10 %).
  SdhHandSim(SdhHandSimParameters parameters, GraspObject object, GraspPosition position, std::uint64_t seed);

  /// Runs the reactive grasp (seed 002) through make_contact, load and lift/hold.
  GraspTrialResult runReactive(const ReactiveGraspParameters& parameters);
  /// Runs the open-loop baseline: every joint closes to its limit under the torque limit, then lifts.
  GraspTrialResult runOpenLoop(double close_speed = 0.4);

  /// One tick of the simulation with the given joint and arm velocities; returns the sensor input.
  ReactiveGraspInput step(const std::array<double, kPhalanges>& joint_velocity, double arm_velocity);
  /// True normal force on each phalanx [N].
  const std::array<double, kPhalanges>& normalForces() const noexcept { return normal_; }
  /// The object's height above the table [m] (0 until lifted).
  double objectHeight() const noexcept { return object_height_; }
  /// The configuration.
  const SdhHandSimParameters& parameters() const noexcept { return parameters_; }

private:
  void contacts();
  TactileImage render(int phalanx) const;
  GraspTrialResult finish(double time, bool squeezed_out, bool ever_lifted, double rotation_torque, double slip);
  bool opposingContact() const;
  double frictionCapacity() const;

  SdhHandSimParameters parameters_;
  GraspObject object_;
  GraspPosition position_;
  RandomStream random_;
  RandomStream effort_random_;  // its own stream: the tactile noise is the same with or without it
  double time_ = 0.0;
  std::array<double, kPhalanges> q_{};
  std::array<double, kPhalanges> normal_{};
  std::array<double, kPhalanges> gap_{};
  std::array<double, kPhalanges> contact_row_{};
  std::array<bool, kPhalanges> sensed_{};
  std::array<double, kPhalanges> incline_{};
  double shift_ = 0.0;           // object displacement along the closing axis [m]
  double arm_height_ = 0.0, arm_velocity_ = 0.0;
  double object_height_ = 0.0, slip_ = 0.0, peak_force_ = 0.0;
  bool squeezed_out_ = false;
  double slip_at_lift_ = -1.0;  // slip when the object first left the table
};

}  // namespace decant
