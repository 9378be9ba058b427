#pragma once
// Tactile mass estimation from fingertip forces (seed 000 §2.4, §4.2): per sample, f_z of each
// fingertip from its 3-D force and contact angle, the weight |sum f_z| (eq. 2.1), the calibrated
// object mass (eq. 2.2), the material mass (eq. 2.3), filtered, and the amount poured since the
// start of a pour. The executive feeds it one set of three samples per 1 kHz tick.

#include "decant/tactile/fingertip_geometry.hpp"
#include "decant/tactile/mass_calibration.hpp"
#include "decant/tactile/mass_filter.hpp"
#include "decant/tactile/sensor_monitor.hpp"

#include <array>
#include <memory>

namespace decant {

/// Configuration of MassEstimator.
struct MassEstimatorParameters {
  /// Seed 000 eq. (2.2) coefficients from a calibration run.
  MassCalibration calibration;
  /// Mass of the empty source container m^sc [kg] (seed 000 eq. 2.3; the rigid bottle: 60 g).
  double container_mass = 0.0;
  /// Contact angle regressions used when a sample carries no angle (seed 000 eqs. 4.1, 4.2).
  ContactAngleModel contact_angles;
  /// Which filter smooths the 1 kHz signal.
  MassFilterKind filter = MassFilterKind::Kalman;
  /// Limits of the per-finger sensor monitors.
  SensorMonitorParameters monitor;
};

/// One tick's result.
struct MassEstimate {
  /// Time of the tick [s].
  double time = 0.0;
  /// Worst sensor status of the three samples; the raw values are NaN unless it is Ok or Dropped.
  SensorStatus status = SensorStatus::Ok;
  /// Seed 000 eq. (2.1): |sum f_z| / g [kg] of this tick.
  double raw_mass = 0.0;
  /// Seed 000 eq. (2.2) of this tick's raw mass [kg].
  double object_mass = 0.0;
  /// Filtered object mass [kg].
  double filtered_object_mass = 0.0;
  /// Seed 000 eq. (2.3) on the filtered mass: material in the container [kg].
  double material_mass = 0.0;
  /// Material poured since startPour() [kg] (0 before it).
  double poured = 0.0;
  /// Rate of change of the material mass [kg/s] (0 for the moving average).
  double material_rate = 0.0;
  /// Tared fingertip forces before the fingertip correction [N] (NaN on a faulty tick).
  std::array<Vec3, kHandFingers> tared_force{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  /// Contact angles used for this tick [rad] (from the samples or the pulse regressions).
  std::array<double, kHandFingers> contact_angle{};
};

/// Streams fingertip samples into mass estimates; one instance per grasp.
class MassEstimator {
public:
  /// An estimator with the given configuration; throws InvalidArgument for a negative container mass.
  explicit MassEstimator(MassEstimatorParameters parameters = {});
  MassEstimator(const MassEstimator& other);
  MassEstimator& operator=(const MassEstimator& other);

  /// Records fingertip offsets from samples taken with the hand open and nothing touched (the
  /// zeroing every optical force sensor needs before use); faulty samples are ignored.
  void tare(const std::vector<std::array<FingertipSample, kHandFingers>>& unloaded);
  /// One tick: thumb, index, middle samples at hand position `pulse` and hand orientation.
  MassEstimate update(const std::array<FingertipSample, kHandFingers>& samples, double pulse,
                      const Eigen::Matrix3d& hand_to_world = Eigen::Matrix3d::Identity());
  /// Marks the start of a pour: poured amounts are counted from the current material estimate.
  void startPour();
  /// Restarts the filter (e.g. after a regrasp); keeps calibration and tare.
  void resetFilter();

  /// Seed 000 eq. (2.1), with the calibration's fingertip correction, for one set of samples
  /// without filtering or monitoring [kg].
  double rawMass(const std::array<FingertipSample, kHandFingers>& samples, double pulse,
                 const Eigen::Matrix3d& hand_to_world = Eigen::Matrix3d::Identity()) const;
  /// The last estimate.
  const MassEstimate& last() const noexcept { return last_; }
  /// The configuration.
  const MassEstimatorParameters& parameters() const noexcept { return parameters_; }
  /// Per-finger tare offsets [N] in the fingertip frames.
  const std::array<Vec3, kHandFingers>& offsets() const noexcept { return offsets_; }

private:
  /// The tared forces and the contact angles (from the samples, else the regressions) of a tick.
  void prepare(const std::array<FingertipSample, kHandFingers>& samples, double pulse,
               std::array<Vec3, kHandFingers>& tared, std::array<double, kHandFingers>& angle) const;

  MassEstimatorParameters parameters_;
  std::unique_ptr<MassFilter> filter_;
  std::array<SensorMonitor, kHandFingers> monitors_;
  std::array<Vec3, kHandFingers> offsets_;
  bool pouring_ = false;
  double pour_start_material_ = 0.0;
  MassEstimate last_;
};

}  // namespace decant
