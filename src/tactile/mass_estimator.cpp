#include "decant/tactile/mass_estimator.hpp"

#include "decant/core/error.hpp"

#include <cmath>
#include <limits>

namespace decant {

namespace {
/// Severity order for combining the three fingers' statuses (Dropped is usable, the rest are not).
int severity(SensorStatus s) {
  switch (s) {
    case SensorStatus::Ok: return 0;
    case SensorStatus::Dropped: return 1;
    case SensorStatus::Saturated: return 2;
    case SensorStatus::Stuck: return 3;
    case SensorStatus::OutOfOrder: return 4;
    case SensorStatus::NotFinite: return 5;
  }
  return 5;
}
}  // namespace

MassEstimator::MassEstimator(MassEstimatorParameters parameters)
    : parameters_(std::move(parameters)),
      filter_(makeMassFilter(parameters_.filter)),
      monitors_{SensorMonitor(parameters_.monitor), SensorMonitor(parameters_.monitor), SensorMonitor(parameters_.monitor)} {
  require(std::isfinite(parameters_.container_mass) && parameters_.container_mass >= 0.0, "container_mass",
          "must be non-negative");
  require(std::isfinite(parameters_.calibration.a) && parameters_.calibration.a > 0.0 &&
              std::isfinite(parameters_.calibration.b),
          "calibration", "a must be positive and b finite");
  for (const auto& m : parameters_.calibration.fingertip.matrices)
    require(m.allFinite(), "calibration", "fingertip correction matrices must be finite");
  offsets_.fill(Vec3::Zero());
}

MassEstimator::MassEstimator(const MassEstimator& other)
    : parameters_(other.parameters_), filter_(other.filter_->clone()), monitors_(other.monitors_),
      offsets_(other.offsets_), pouring_(other.pouring_), pour_start_material_(other.pour_start_material_),
      last_(other.last_) {}

MassEstimator& MassEstimator::operator=(const MassEstimator& other) {
  if (this != &other) {
    MassEstimator copy(other);
    std::swap(parameters_, copy.parameters_);
    std::swap(filter_, copy.filter_);
    std::swap(monitors_, copy.monitors_);
    offsets_ = copy.offsets_;
    pouring_ = copy.pouring_;
    pour_start_material_ = copy.pour_start_material_;
    last_ = copy.last_;
  }
  return *this;
}

void MassEstimator::tare(const std::vector<std::array<FingertipSample, kHandFingers>>& unloaded) {
  std::array<Vec3, kHandFingers> sum;
  sum.fill(Vec3::Zero());
  std::array<int, kHandFingers> count{};
  for (const auto& tick : unloaded)
    for (int i = 0; i < kHandFingers; ++i)
      if (tick[static_cast<std::size_t>(i)].force.allFinite()) {
        sum[static_cast<std::size_t>(i)] += tick[static_cast<std::size_t>(i)].force;
        ++count[static_cast<std::size_t>(i)];
      }
  for (int i = 0; i < kHandFingers; ++i)
    require(count[static_cast<std::size_t>(i)] > 0, "unloaded", "needs at least one finite sample per finger");
  for (int i = 0; i < kHandFingers; ++i) offsets_[static_cast<std::size_t>(i)] = sum[static_cast<std::size_t>(i)] / count[static_cast<std::size_t>(i)];
}

void MassEstimator::prepare(const std::array<FingertipSample, kHandFingers>& samples, double pulse,
                            std::array<Vec3, kHandFingers>& tared, std::array<double, kHandFingers>& angle) const {
  for (int i = 0; i < kHandFingers; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const FingertipSample& s = samples[k];
    angle[k] = s.contact_angle ? *s.contact_angle : parameters_.contact_angles.angle(fingerRole(i), pulse);
    tared[k] = s.force - offsets_[k];
  }
}

double MassEstimator::rawMass(const std::array<FingertipSample, kHandFingers>& samples, double pulse,
                              const Eigen::Matrix3d& hand_to_world) const {
  std::array<Vec3, kHandFingers> tared;
  std::array<double, kHandFingers> angle{};
  prepare(samples, pulse, tared, angle);
  return correctedRawMass(parameters_.calibration.fingertip, tared, angle, hand_to_world);  // seed 000 eq. (2.1)
}

MassEstimate MassEstimator::update(const std::array<FingertipSample, kHandFingers>& samples, double pulse,
                                   const Eigen::Matrix3d& hand_to_world) {
  require(std::isfinite(pulse), "pulse", "must be finite");
  MassEstimate e;
  e.time = samples[0].time;
  for (int i = 0; i < kHandFingers; ++i) {
    const SensorStatus s = monitors_[static_cast<std::size_t>(i)].check(samples[static_cast<std::size_t>(i)]);
    if (severity(s) > severity(e.status)) e.status = s;
    e.time = std::max(e.time, samples[static_cast<std::size_t>(i)].time);
  }
  const bool usable = severity(e.status) <= severity(SensorStatus::Dropped);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (usable) {
    prepare(samples, pulse, e.tared_force, e.contact_angle);
    e.raw_mass = correctedRawMass(parameters_.calibration.fingertip, e.tared_force, e.contact_angle, hand_to_world);
    e.object_mass = parameters_.calibration.apply(e.raw_mass);  // seed 000 eq. (2.2)
    e.filtered_object_mass = filter_->update(e.time, e.object_mass);
  } else {
    e.raw_mass = e.object_mass = nan;
    e.tared_force.fill(Vec3::Constant(nan));
    e.contact_angle.fill(nan);
    // A faulty tick is never trusted: the filter only predicts, and the time stamp is not used
    // when it went backwards.
    e.filtered_object_mass = e.status == SensorStatus::OutOfOrder ? filter_->value() : filter_->skip(e.time);
  }
  e.material_mass = e.filtered_object_mass - parameters_.container_mass;  // seed 000 eq. (2.3)
  e.material_rate = filter_->rate();
  e.poured = pouring_ ? pour_start_material_ - e.material_mass : 0.0;
  last_ = e;
  return e;
}

void MassEstimator::startPour() {
  require(std::isfinite(last_.material_mass), "startPour", "needs at least one valid estimate first");
  pouring_ = true;
  pour_start_material_ = last_.material_mass;
}

void MassEstimator::resetFilter() {
  filter_->reset();
  pouring_ = false;
}

}  // namespace decant
