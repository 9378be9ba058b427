#include "decant/skills/onset_controller.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"

#include <algorithm>
#include <cmath>

namespace decant {

namespace {

/// Coarse tilt samples of the onset scan before its bisection (as InnerVolume::onsetTilt).
constexpr int kOnsetScan = 64;

}  // namespace

OnsetController::OnsetController(const ContainerModel& source, const MaterialModel& material, const Pose& edge_in_source,
                                 OnsetParameters parameters)
    : parameters_(parameters) {
  require(std::isfinite(material.bulk_density) && material.bulk_density > 0.0, "material",
          "bulk density must be finite and positive");
  requireValidPose(edge_in_source, "edge_in_source");
  requireNonNegative(parameters.margin, "parameters.margin");
  requireNonNegative(parameters.band, "parameters.band");
  requirePositive(parameters.slow_velocity, "parameters.slow_velocity");
  requireNonNegative(parameters.in_flight_share, "parameters.in_flight_share");
  requireNonNegative(parameters.command_delay, "parameters.command_delay");
  requireNonNegative(parameters.back_rotation_share, "parameters.back_rotation_share");
  requirePositive(parameters.tolerance, "parameters.tolerance");
  requirePositive(parameters.refresh_period, "parameters.refresh_period");
  requireNonNegative(parameters.mass_uncertainty, "parameters.mass_uncertainty");
  require(std::isfinite(parameters.friction_uncertainty) && parameters.friction_uncertainty >= 0.0 &&
              parameters.friction_uncertainty <= 1.0,
          "parameters.friction_uncertainty", "must lie in [0, 1]");
  try {
    volume_ = std::make_shared<InnerVolume>(source);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument("source", std::string("has no usable inner geometry (") + e.what() + ")");
  }
  density_ = material.bulk_density;
  if (parameters.use_repose && material.kind != MaterialKind::Liquid) {
    require(std::isfinite(material.friction) && material.friction >= 0.0, "material",
            "friction must be finite and non-negative");
    repose_ = staticReposeAngle(material);  // tan(alpha_s) = mu unless calibrated (model/material_model.hpp)
    low_repose_ = std::atan(std::tan(repose_) * (1.0 - parameters.friction_uncertainty));
  }
  axis_ = tippingFrame(edge_in_source).linear().col(0).normalized();
}

bool OnsetController::retains(double volume, double theta, double repose) const {
  Eigen::Matrix3d rotation = upright_ * Eigen::AngleAxisd(theta, axis_).toRotationMatrix();
  if (repose > 0.0) {
    // The surface turned with the container from upright up to the static angle of repose (it was
    // carried there without pouring), so it lies as a horizontal one would in the container turned
    // back by min(repose, tilt from vertical) about its tipping axis (horizontal, orthogonal to
    // the downhill direction).
    const Vec3 up = rotation.transpose() * Vec3::UnitZ();
    const Vec3 tip = Vec3::UnitZ().cross(up);
    if (tip.norm() > 1e-6) {
      const double tilt = std::acos(std::clamp(up.z(), -1.0, 1.0));
      rotation = rotation * Eigen::AngleAxisd(std::min(repose, tilt), tip.normalized()).toRotationMatrix();
    }
  }
  return volume_->retainedVolume(rotation) >= volume;
}

void OnsetController::start(const Eigen::Matrix3d& source_rotation_at_zero, std::optional<double> held_mass) {
  require(source_rotation_at_zero.allFinite(), "source_rotation_at_zero", "must be finite");
  upright_ = source_rotation_at_zero;
  started_ = true;
  onset_.reset();
  earliest_.reset();
  update(held_mass);
}

void OnsetController::update(std::optional<double> held_mass) {
  if (!started_ || !held_mass || !std::isfinite(*held_mass)) return;
  onset_ = onsetFor(*held_mass);
  const bool exact = parameters_.mass_uncertainty == 0.0 && parameters_.friction_uncertainty == 0.0;
  earliest_ = exact ? *onset_ : std::min(*onset_, onsetWith(*held_mass * (1.0 + parameters_.mass_uncertainty), low_repose_));
}

double OnsetController::earliestOnset() const {
  require(earliest_.has_value(), "onset", "no prediction (start() without a held mass)");
  return *earliest_;
}

double OnsetController::onset() const {
  require(onset_.has_value(), "onset", "no prediction (start() without a held mass)");
  return *onset_;
}

double OnsetController::onsetFor(double held_mass) const { return onsetWith(held_mass, repose_); }

double OnsetController::onsetWith(double held_mass, double repose) const {
  const double volume = std::max(0.0, held_mass) / density_;
  if (repose <= 0.0) return volume_->onsetTilt(volume, upright_, axis_, parameters_.tolerance);
  if (volume <= 0.0) return kPi;
  if (!retains(volume, 0.0, repose)) return 0.0;
  // A coarse scan for the first flowing tilt (the retained volume need not be monotone), then
  // bisection, as InnerVolume::onsetTilt.
  double lo = 0.0, hi = -1.0;
  for (int k = 1; k <= kOnsetScan; ++k) {
    const double theta = kPi * k / kOnsetScan;
    if (!retains(volume, theta, repose)) {
      hi = theta;
      break;
    }
    lo = theta;
  }
  if (hi < 0.0) return kPi;
  while (hi - lo > parameters_.tolerance) {
    const double mid = 0.5 * (lo + hi);
    (retains(volume, mid, repose) ? lo : hi) = mid;
  }
  return hi;
}

double OnsetController::findFlowVelocity(double theta, double max_velocity) const {
  if (!onset_) return max_velocity;
  // Slow only inside [onset - margin, onset + band]; a full-speed step overshoots the band's start
  // by at most max_velocity * control_step (0.006 rad at REFERENCE §2's values).
  const bool in_band = theta >= *earliest_ - parameters_.margin && theta < *onset_ + parameters_.band;
  return in_band ? std::min(max_velocity, parameters_.slow_velocity) : max_velocity;
}

double OnsetController::leadTime(double theta, double fall_height, double back_velocity) const {
  requirePositive(back_velocity, "back_velocity");
  const double in_flight = parameters_.in_flight_share * std::sqrt(2.0 * std::max(0.0, fall_height) / kGravity);
  double back = 0.0;
  if (onset_) back = parameters_.back_rotation_share * std::max(0.0, theta - *onset_) / back_velocity;
  return in_flight + parameters_.command_delay + back;
}

}  // namespace decant
