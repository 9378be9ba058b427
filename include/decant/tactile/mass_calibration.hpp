#pragma once
// The linear calibration of seed 000 eq. (2.2), m~ = a m + b, fitted by least squares from lifts of
// known masses (seed 000 §4.2: 100, 200, 250, 300 g, three trials each), saved once and loaded by
// the executive at start-up (a small YAML file). Ours beyond the seed: a per-finger 3x3 correction
// of the tared fingertip forces, fitted from the same lifts held at several tilts, which removes the
// sensors' gain and cross-talk errors and a fixed contact-angle error that eq. (2.2)'s two numbers
// cannot (see docs/tactile.md).

#include "decant/tactile/fingertip_geometry.hpp"

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace decant {

/// Per-finger linear corrections of tared fingertip forces: corrected_i = matrices[i] * tared_i.
struct FingertipCorrection {
  /// Thumb, index, middle; identity means no correction.
  std::array<Eigen::Matrix3d, kHandFingers> matrices{Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity(),
                                                     Eigen::Matrix3d::Identity()};
  /// True when every matrix is exactly the identity.
  bool isIdentity() const;
};

/// Seed 000 eq. (2.2) coefficients. SI: b in kilograms.
struct MassCalibration {
  /// Slope a (seed 000 eq. 4.3 fit: 1.22).
  double a = 1.0;
  /// Intercept b [kg] (seed 000 eq. 4.3 fit: 9.25 g).
  double b = 0.0;
  /// Coefficient of determination of the fit (1 for an uncalibrated identity).
  double r_squared = 1.0;
  /// Lifts the fit used (0: not fitted).
  int lifts = 0;
  /// Applied to the tared fingertip forces before eq. (2.1) (identity: the seed's calibration only).
  FingertipCorrection fingertip;

  /// Seed 000 eq. (2.2): the calibrated mass [kg] of a raw mass m = |sum f_z| / g [kg].
  double apply(double raw_mass) const { return a * raw_mass + b; }
  /// The thesis' fit (seed 000 eq. 4.3): a = 1.22, b = 9.25 g, R^2 = 0.998.
  static MassCalibration seedThesis();

  /// YAML text with a, b_kg, r_squared, lifts and, unless it is the identity, fingertip_correction
  /// (three row-major 3x3 matrices).
  std::string toYaml() const;
  /// Parses toYaml() text; throws Error naming the bad field.
  static MassCalibration fromYaml(const std::string& text);
  /// Writes toYaml() to path; throws Error naming the path on failure.
  void save(const std::string& path) const;
  /// Reads a file written by save(); throws Error naming the path or field.
  static MassCalibration load(const std::string& path);
};

/// What a hold recorded per finger, for the fingertip correction.
struct HoldForces {
  /// Mean tared, uncorrected fingertip forces [N] (fingertip frames).
  std::array<Vec3, kHandFingers> force{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  /// Mean contact angles the estimator used [rad].
  std::array<double, kHandFingers> contact_angle{};
  /// Hand orientation in the world during the hold.
  Eigen::Matrix3d hand_to_world = Eigen::Matrix3d::Identity();
};

/// One calibration lift: a known mass and the mean raw mass |sum f_z| / g measured while it was held.
struct CalibrationLift {
  /// An empty lift.
  CalibrationLift() = default;
  /// A lift of `known` [kg] that read `raw` [kg], with the hold's forces when recorded.
  CalibrationLift(double known, double raw, std::optional<HoldForces> hold = std::nullopt)
      : known_mass(known), raw_mass(raw), forces(std::move(hold)) {}

  /// Known mass of container plus contents [kg].
  double known_mass = 0.0;
  /// Mean raw mass over the steady hold [kg].
  double raw_mass = 0.0;
  /// The per-finger forces of the hold, when they were recorded (needed by the fingertip correction).
  std::optional<HoldForces> forces;
};

/// Which calibration fitMassCalibration fits.
enum class CalibrationMethod {
  /// Seed 000 eq. (2.2) only: ordinary least squares of known on raw mass.
  SeedLinear,
  /// Ours: the per-finger fingertip correction, then eq. (2.2) on the corrected raw masses.
  FingertipCorrection,
};

/// Options of fitMassCalibration.
struct CalibrationFitParameters {
  /// Which calibration to fit.
  CalibrationMethod method = CalibrationMethod::SeedLinear;
  /// Prior standard deviation of each correction entry about the identity (relative): the sensors'
  /// gain error (2 %) and a contact-angle error of a few tenths of a degree, with room to spare.
  double prior_std = 0.05;
  /// Standard deviation of one hold's mean force balance [N] (noise, drift since the tare and
  /// quasi-static error of a 1 s hold).
  double residual_std = 0.01;
};

/// Fits the calibration to the lifts: for SeedLinear, least squares of known = a raw + b (needs at
/// least two distinct raw masses); for FingertipCorrection every lift must carry forces, and the
/// corrections are the ridge least-squares solution of sum_i R F_i C_i f_i = m g e_z over the holds
/// (all three world components) with the identity as prior, after which a and b are fitted on the
/// corrected raw masses. Throws InvalidArgument naming `lifts` or `parameters`.
MassCalibration fitMassCalibration(const std::vector<CalibrationLift>& lifts, const CalibrationFitParameters& parameters = {});

/// One lift as a line of JSON: {"known_mass_kg", "raw_mass_kg"} and, when recorded, "forces_n"
/// (three [fx, fy, fz] in the fingertip frames), "contact_angles_rad" (three) and "hand_to_world"
/// (three rows of three), so that an executive can log its calibration holds and fit them later.
std::string toJsonLine(const CalibrationLift& lift);
/// Parses toJsonLine() text; throws Error naming the missing or bad field.
CalibrationLift calibrationLiftFromJson(const std::string& line);
/// Writes one JSON line per lift to path; throws Error naming the path on failure.
void saveCalibrationLifts(const std::string& path, const std::vector<CalibrationLift>& lifts);
/// Reads a file of JSON lines (blank lines and lines starting with # are skipped); throws Error
/// naming "path:line" and the field.
std::vector<CalibrationLift> loadCalibrationLifts(const std::string& path);

/// Seed 000 eq. (2.1) with the correction: |e_z . sum_i R F_i(phi_i) C_i f_i| / g [kg] of tared forces.
double correctedRawMass(const FingertipCorrection& correction, const std::array<Vec3, kHandFingers>& tared,
                        const std::array<double, kHandFingers>& contact_angle, const Eigen::Matrix3d& hand_to_world);
/// A lift's raw mass under the correction: from its recorded forces, else its raw_mass [kg].
double correctedRawMass(const FingertipCorrection& correction, const CalibrationLift& lift);

struct MassEstimate;

/// The calibration routine a user runs once: lift each known mass, hold it steady (for the fingertip
/// correction: at several tilts, one lift per tilt), and feed the estimates; fit() gives the
/// calibration to save.
class MassCalibrator {
public:
  /// Starts a lift of known mass [kg] (> 0), held at hand orientation `hand_to_world`.
  void beginLift(double known_mass, const Eigen::Matrix3d& hand_to_world = Eigen::Matrix3d::Identity());
  /// Adds a raw mass sample [kg] of the current lift (non-finite samples are ignored and counted);
  /// a lift fed only this way records no forces.
  void addSample(double raw_mass);
  /// Adds an estimator tick of the current lift: its raw mass and its tared forces and contact
  /// angles (ticks with a sensor fault are ignored and counted).
  void addSample(const MassEstimate& estimate);
  /// Ends the current lift; throws InvalidArgument if it had no valid sample.
  void endLift();
  /// The lifts recorded so far.
  const std::vector<CalibrationLift>& lifts() const noexcept { return lifts_; }
  /// Samples ignored because they were not finite.
  long rejectedSamples() const noexcept { return rejected_; }
  /// The least-squares calibration of the recorded lifts.
  MassCalibration fit(const CalibrationFitParameters& parameters = {}) const {
    return fitMassCalibration(lifts_, parameters);
  }

private:
  bool active_ = false;
  double known_ = 0.0, sum_ = 0.0;
  long count_ = 0, force_count_ = 0, rejected_ = 0;
  HoldForces forces_;
  std::vector<CalibrationLift> lifts_;
};

}  // namespace decant
