#include "decant/sim/flow_model.hpp"

#include "decant/core/error.hpp"
#include "decant/core/pose.hpp"
#include "decant/core/units.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace decant {

namespace {

/// Smallest head used for the exit speed of a flowing stream [m] (a stream just spilling over).
constexpr double kMinExitHead = 1e-3;
/// Outflow below this per step counts as none [kg] (round-off of the level solve).
constexpr double kNegligibleMass = 1e-9;
/// Largest mouth aspect ratio used by the shaking model (a long slot).
constexpr double kMaxAspect = 10.0;

void requireParameter(bool condition, const char* field, const std::string& reason) {
  if (!condition) throw InvalidArgument(std::string("parameters.") + field, reason);
}

void validate(const FlowModelParameters& p) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto nonnegative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  requireParameter(positive(p.weir_discharge), "weir_discharge", "must be positive");
  requireParameter(positive(p.beverloo_c), "beverloo_c", "must be positive");
  requireParameter(nonnegative(p.beverloo_k), "beverloo_k", "must be non-negative");
  requireParameter(positive(p.clog_certain_ratio), "clog_certain_ratio", "must be positive");
  requireParameter(std::isfinite(p.clog_free_ratio) && p.clog_free_ratio > p.clog_certain_ratio, "clog_free_ratio",
                   "must exceed clog_certain_ratio");
  requireParameter(nonnegative(p.jam_rate), "jam_rate", "must be non-negative");
  requireParameter(positive(p.arch_break_acceleration), "arch_break_acceleration", "must be positive");
  requireParameter(positive(p.arch_break_exponent), "arch_break_exponent", "must be positive");
  requireParameter(positive(p.shake_selectivity), "shake_selectivity", "must be positive");
  requireParameter(nonnegative(p.shake_shear_ratio), "shake_shear_ratio", "must be non-negative");
  requireParameter(nonnegative(p.tilt_break_per_rad), "tilt_break_per_rad", "must be non-negative");
  requireParameter(std::isfinite(p.small_opening_trickle) && p.small_opening_trickle >= 0.0 &&
                       p.small_opening_trickle <= 1.0,
                   "small_opening_trickle", "must lie in [0, 1]");
  requireParameter(nonnegative(p.cohesion_head), "cohesion_head", "must be non-negative");
  requireParameter(nonnegative(p.repose_drop), "repose_drop", "must be non-negative");
  requireParameter(nonnegative(p.fluidizing_onset), "fluidizing_onset", "must be non-negative");
  requireParameter(std::isfinite(p.fluidizing_acceleration) && p.fluidizing_acceleration > p.fluidizing_onset,
                   "fluidizing_acceleration", "must exceed fluidizing_onset");
  requireParameter(positive(p.avalanche_time), "avalanche_time", "must be positive");
  requireParameter(positive(p.viscous_reference), "viscous_reference", "must be positive");
  requireParameter(nonnegative(p.viscous_exponent), "viscous_exponent", "must be non-negative");
  requireParameter(nonnegative(p.amount_noise), "amount_noise", "must be non-negative");
  requireParameter(nonnegative(p.flow_noise), "flow_noise", "must be non-negative");
  requireParameter(p.volume_cells >= 4, "volume_cells", "must be at least 4");
}

/// Aspect ratio (major / minor principal extent, >= 1) of a planar polygon, from its area moments.
double aspectRatio(const std::vector<Vec3>& polygon) {
  if (polygon.size() < 3) return 1.0;
  Vec3 normal = Vec3::Zero();
  for (std::size_t i = 0; i < polygon.size(); ++i) normal += polygon[i].cross(polygon[(i + 1) % polygon.size()]);
  if (normal.norm() < 1e-15) return kMaxAspect;  // a segment: as slot-like as we go
  normal.normalize();
  const Vec3 e1 = normal.unitOrthogonal(), e2 = normal.cross(e1);
  double area = 0.0, cx = 0.0, cy = 0.0, sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Vec3& p = polygon[i];
    const Vec3& q = polygon[(i + 1) % polygon.size()];
    const double x0 = e1.dot(p), y0 = e2.dot(p), x1 = e1.dot(q), y1 = e2.dot(q);
    const double cross = x0 * y1 - x1 * y0;
    area += 0.5 * cross;
    cx += (x0 + x1) * cross / 6.0;
    cy += (y0 + y1) * cross / 6.0;
    sxx += (x0 * x0 + x0 * x1 + x1 * x1) * cross / 12.0;
    syy += (y0 * y0 + y0 * y1 + y1 * y1) * cross / 12.0;
    sxy += (x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0) * cross / 24.0;
  }
  cx /= area;
  cy /= area;
  Eigen::Matrix2d covariance;
  covariance << sxx / area - cx * cx, sxy / area - cx * cy, sxy / area - cx * cy, syy / area - cy * cy;
  const Eigen::Vector2d eigen = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(covariance).eigenvalues();
  if (!(eigen(1) > 0.0)) return 1.0;
  if (!(eigen(0) > eigen(1) / (kMaxAspect * kMaxAspect))) return kMaxAspect;
  return std::sqrt(eigen(1) / eigen(0));
}

bool hasInnerGeometry(const InnerGeometry& inner) {
  const bool footprint = inner.footprint.size() >= 3;
  return std::isfinite(inner.height) && inner.height > 0.0 &&
         (footprint || (std::isfinite(inner.radius) && inner.radius > 0.0));
}

}  // namespace

FlowModel::FlowModel(const ContainerModel& container, const MaterialModel& material, double fill_mass,
                     std::uint64_t seed, FlowModelParameters parameters)
    : container_(container),
      material_(material),
      parameters_(parameters),
      fill_mass_(fill_mass),
      seed_(seed),
      random_(seed),
      noise_(RandomStream(seed).child(1)) {
  validate(parameters_);
  require(std::isfinite(material_.bulk_density) && material_.bulk_density > 0.0, "material",
          "'" + material_.name + "' needs a positive bulk density");
  if (material_.kind == MaterialKind::Liquid) {
    require(std::isfinite(material_.viscosity) && material_.viscosity >= 0.0, "material",
            "'" + material_.name + "' needs a non-negative viscosity");
  } else {
    require(std::isfinite(material_.grain_diameter) && material_.grain_diameter > 0.0, "material",
            "'" + material_.name + "' needs a positive grain diameter");
    require(material_.cohesion >= 0 && material_.cohesion <= 3, "material",
            "'" + material_.name + "' cohesion class must be 0..3");
    require(std::isfinite(material_.friction) && material_.friction >= 0.0, "material",
            "'" + material_.name + "' needs a finite, non-negative friction coefficient");
    // The static angle of repose from Coulomb friction: a grain on the surface slides once the
    // slope's tangent exceeds the friction coefficient, tan(alpha_s) = mu (docs/flow_model.md),
    // unless the material carries a fitted angle.
    const FlowCalibration& fit = material_.flow_calibration;
    const bool calibrated = parameters_.use_calibration;
    static_repose_ = calibrated ? staticReposeAngle(material_) : std::atan(material_.friction);
    const double drop = calibrated && fit.repose_drop ? *fit.repose_drop : parameters_.repose_drop;
    dynamic_repose_ = std::max(0.0, static_repose_ - drop);
  }
  if (parameters_.use_calibration && material_.flow_calibration.discharge_scale)
    discharge_scale_ = *material_.flow_calibration.discharge_scale;
  require(hasInnerGeometry(container_.inner), "container",
          "'" + container_.name + "' has no inner geometry (radius or footprint, and height)");
  require(!container_.mouth.empty(), "container", "'" + container_.name + "' has no mouth");
  require(std::isfinite(container_.inner.mouth_opening) && container_.inner.mouth_opening > 0.0, "container",
          "'" + container_.name + "' needs a positive inner.mouth_opening");
  volume_ = std::make_shared<const InnerVolume>(container_, InnerVolumeOptions{parameters_.volume_cells});
  const double capacity = volume_->capacity() * material_.bulk_density;
  require(std::isfinite(fill_mass) && fill_mass >= 0.0, "fill_mass", "must be finite and non-negative");
  require(fill_mass <= capacity * (1.0 + 1e-9), "fill_mass",
          "exceeds the capacity of '" + container_.name + "' (" + std::to_string(capacity) + " kg of " +
              material_.name + ")");

  // Constants of the opening (docs/flow_model.md).
  const double opening = container_.inner.mouth_opening;
  ratio_ = material_.kind == MaterialKind::Liquid ? std::numeric_limits<double>::infinity()
                                                  : opening / material_.grain_diameter;
  const double aspect = std::clamp(aspectRatio(volume_->mouth()), 1.0, kMaxAspect);
  const double body = 2.0 * std::sqrt(volume_->footprintArea() / kPi);
  const double narrowing = 1.0 - std::clamp(opening / body, 0.0, 1.0);
  best_angle_ = std::atan(parameters_.shake_shear_ratio * narrowing / std::sqrt(aspect));
  selectivity_ = parameters_.shake_selectivity * std::sqrt(aspect);
  reset();
}

void FlowModel::reset() {
  mass_ = fill_mass_;
  last_outflow_ = total_outflow_ = exit_speed_ = 0.0;
  jammed_ = flowing_ = releasing_ = false;
  avalanche_ = excess_left_ = 0.0;
  rotation_ = Eigen::Matrix3d::Identity();
  tilt_ = 0.0;
  surface_angle_ = 0.0;
  tip_axis_ = -Vec3::UnitY();  // advance()'s tilt about +y lowers +x: u turns from z about -y
  surface_rotation_ = rotation_;
  random_ = RandomStream(seed_);
  noise_ = RandomStream(seed_).child(1);
  lip_ = volume_->lowestMouthPoint(rotation_);
  level_ = volume_->surfaceLevel(mass_ / material_.bulk_density, surface_rotation_);
  level_valid_ = true;
  com_valid_ = false;
}

void FlowModel::advance(double tilt, double dt) {
  require(std::isfinite(tilt), "tilt", "must be finite");
  FlowInput input;
  input.rotation = Eigen::AngleAxisd(tilt, Vec3::UnitY()).toRotationMatrix();
  step(input, dt);
}

double FlowModel::beverlooRate() const {
  if (material_.kind == MaterialKind::Liquid) return 0.0;
  const double d = material_.grain_diameter, opening = container_.inner.mouth_opening;
  if (opening <= d) return 0.0;  // grains larger than the opening cannot pass
  const double scale = discharge_scale_ * parameters_.beverloo_c * material_.bulk_density * std::sqrt(kGravity);
  const double effective = opening - parameters_.beverloo_k * d;
  // REFERENCE §5 (Beverloo): W = C rho_b sqrt(g) (D - k d)^(5/2); below D - k d = d the grains
  // pass one or two at a time, a trickle of the rate at D - k d = d (ours).
  if (effective > d) return scale * std::pow(effective, 2.5);
  return parameters_.small_opening_trickle * scale * std::pow(d, 2.5);
}

double FlowModel::dischargeSpeed() const {
  if (material_.kind == MaterialKind::Liquid) return std::numeric_limits<double>::infinity();
  const double d = material_.grain_diameter;
  const double effective = std::max(container_.inner.mouth_opening - parameters_.beverloo_k * d, d);
  // W = C rho_b sqrt(g) D_eff^2.5 through the area pi D_eff^2 / 4 at bulk density rho_b.
  return 4.0 * parameters_.beverloo_c / kPi * std::sqrt(kGravity * effective);
}

double FlowModel::jamRate() const {
  const FlowModelParameters& p = parameters_;
  if (!(ratio_ < p.clog_free_ratio)) return 0.0;
  if (ratio_ >= p.clog_certain_ratio) {
    const double s = (p.clog_free_ratio - ratio_) / (p.clog_free_ratio - p.clog_certain_ratio);
    return p.jam_rate * s * s;
  }
  return p.jam_rate * p.clog_certain_ratio / ratio_;
}

double FlowModel::shakeEfficiency(const Vec3& direction) const {
  require(direction.allFinite(), "direction", "is not finite");
  const double norm = direction.norm();
  if (norm <= 0.0) return 0.0;
  // The best line: [sin phi, 0, -cos phi] with x the container's downhill side at this rotation.
  const Vec3 u = rotation_.transpose() * Vec3::UnitZ();
  Vec3 downhill(-u.x(), -u.y(), 0.0);
  downhill = downhill.norm() > 1e-9 ? Vec3(downhill.normalized()) : Vec3::UnitX();
  const Vec3 best = std::sin(best_angle_) * downhill - std::cos(best_angle_) * Vec3::UnitZ();
  const double alpha = std::acos(std::min(1.0, std::abs(best.dot(direction) / norm)));
  return std::exp(-(alpha / selectivity_) * (alpha / selectivity_));
}

double FlowModel::archBreakRate(const Vec3& acceleration) const {
  require(acceleration.allFinite(), "acceleration", "is not finite");
  const double magnitude = acceleration.norm();
  if (magnitude <= 0.0) return 0.0;
  const double effective = magnitude * shakeEfficiency(rotation_.transpose() * acceleration);
  return std::log(2.0) * std::pow(effective / parameters_.arch_break_acceleration, parameters_.arch_break_exponent);
}

double FlowModel::dischargeRate(double head) const {
  const FlowModelParameters& p = parameters_;
  const double width = volume_->lipWidth(head, surface_rotation_);
  // REFERENCE §5 (weir): q = (2/3) C_d b sqrt(2 g) h^(3/2) [m^3/s].
  const double weir =
      discharge_scale_ * 2.0 / 3.0 * p.weir_discharge * width * std::sqrt(2.0 * kGravity) * std::pow(head, 1.5);
  if (material_.kind == MaterialKind::Liquid) {
    const double slow = material_.viscosity > p.viscous_reference
                            ? std::pow(p.viscous_reference / material_.viscosity, p.viscous_exponent)
                            : 1.0;
    return weir * slow * material_.bulk_density;
  }
  // Solids: Beverloo through the opening, but never more than the head over the lip can feed.
  return std::min(beverlooRate(), weir * material_.bulk_density);
}

void FlowModel::step(const FlowInput& input, double dt) {
  require(std::isfinite(dt) && dt > 0.0, "dt", "must be positive and finite");
  requireRotation(input.rotation, "input.rotation");
  require(input.acceleration.allFinite(), "input.acceleration", "is not finite");
  const FlowModelParameters& p = parameters_;
  const bool solid = material_.kind != MaterialKind::Liquid;
  const bool cohesive = solid && material_.cohesion > 0;

  const bool turned = !(input.rotation == rotation_);
  rotation_ = input.rotation;
  const Vec3 u = rotation_.transpose() * Vec3::UnitZ();
  const double tilt = std::acos(std::clamp(u.z(), -1.0, 1.0));
  const double tilt_increase = std::max(0.0, tilt - tilt_);
  tilt_ = tilt;

  // The granular surface (docs/flow_model.md, "Angle of repose"): at rest it may stand inclined
  // up to the static angle of repose before it avalanches; while the material flows it slides down
  // to the dynamic angle (releasing what lay between the two: the initial burst, seed 001 §8.1.1);
  // once the flow stops the static angle holds it again; shaking and tapping flatten it towards
  // horizontal (ours: fluidizing_onset .. fluidizing_acceleration). It never leans more than the container does (it
  // was horizontal upright). The volumes are taken at the rotation for which a horizontal surface
  // lies where the inclined one does: the container turned back by that angle about the tipping
  // axis (horizontal, orthogonal to the downhill direction; kept when upright or upside down,
  // where it is undefined).
  const double previous_angle = surface_angle_;
  double surface_angle = 0.0;
  if (solid) {
    const Vec3 axis = Vec3::UnitZ().cross(u);
    if (axis.norm() > 1e-6) tip_axis_ = axis.normalized();
    const double fluidized = std::clamp((input.acceleration.norm() - p.fluidizing_onset) /
                                            (p.fluidizing_acceleration - p.fluidizing_onset),
                                        0.0, 1.0);
    surface_angle = std::min((flowing_ ? dynamic_repose_ : static_repose_) * (1.0 - fluidized), tilt);
  }
  if (turned || surface_angle != surface_angle_) {
    surface_angle_ = surface_angle;
    surface_rotation_ = surface_angle_ == 0.0 ? rotation_
                                              : Eigen::Matrix3d(rotation_ * Eigen::AngleAxisd(surface_angle_, tip_axis_));
    level_valid_ = false;
    com_valid_ = false;
  }
  const Vec3 normal = surface_rotation_.transpose() * Vec3::UnitZ();  // the surface's, container frame

  const double volume = mass_ / material_.bulk_density;
  if (!level_valid_) {
    level_ = volume_->surfaceLevel(volume, surface_rotation_, level_);
    level_valid_ = true;
  }
  lip_ = volume_->lowestMouthPoint(surface_rotation_);
  const double lip_level = normal.dot(lip_);
  const double head = level_ - lip_level;

  // Arches break under shaking (and collapse now and then when the tilt grows).
  if (jammed_) {
    const double hazard = archBreakRate(input.acceleration) * dt + p.tilt_break_per_rad * tilt_increase;
    if (hazard > 0.0 && random_.uniform() < 1.0 - std::exp(-hazard)) jammed_ = false;
  }

  // What lies above the lip (the excess), and of it what an avalanche released: when the granular
  // surface drops (the flow starts and the surface slides to the dynamic angle, or vibration
  // flattens it), what the drop brought above the lip runs out within about avalanche_time, faster
  // than the weir over the lip would let it, limited by Beverloo's rate through the opening (ours).
  double excess = 0.0;
  if (head > 0.0 && mass_ > 0.0)
    excess = std::max(0.0, volume - volume_->volumeBelow(lip_level, surface_rotation_)) * material_.bulk_density;
  if (solid) {
    if (surface_angle_ < previous_angle - 1e-12) avalanche_ += std::max(0.0, excess - excess_left_);
    avalanche_ = std::min(avalanche_, excess);
  }
  double outflow = 0.0;
  if (!jammed_ && excess > 0.0) {
    double rate = 0.0;
    if (cohesive) {
      // A cohesive solid stands above the lip until the head exceeds its cohesion head (lowered by
      // vibration), then a clump breaks off and slides out at the opening's rate (ours).
      const double threshold = p.cohesion_head * material_.cohesion / (1.0 + input.acceleration.norm() / kGravity);
      if (head > threshold) releasing_ = true;
      rate = releasing_ ? beverlooRate() : 0.0;
    } else {
      rate = dischargeRate(head);
    }
    double avalanche = 0.0;
    if (avalanche_ > 0.0) {
      avalanche = avalanche_ * (1.0 - std::exp(-dt / p.avalanche_time));
      avalanche = std::min(avalanche, beverlooRate() * dt);
    }
    // The rest of the excess leaves at the table's rate; a solid's whole step at most at W.
    double steady = std::min(rate * dt, excess - avalanche_);
    if (solid) steady = std::min(steady, std::max(0.0, beverlooRate() * dt - avalanche));
    outflow = std::min({avalanche + steady, excess, mass_});
    if (outflow < kNegligibleMass) outflow = 0.0;
    avalanche_ = std::max(0.0, avalanche_ - std::min(avalanche, outflow));
    if (releasing_ && outflow >= excess - kNegligibleMass) releasing_ = false;  // the clump is out
  }
  if (head <= 0.0) releasing_ = false;
  excess_left_ = excess - outflow;

  // Clogging (REFERENCE §5): arches form while grains flow when D/d < clog_free_ratio, and a stop
  // leaves one with a probability rising to 1 at clog_certain_ratio.
  if (solid && ratio_ < p.clog_free_ratio) {
    if (outflow > 0.0) {
      if (random_.uniform() < 1.0 - std::exp(-jamRate() * dt)) jammed_ = true;
    } else if (flowing_ && !jammed_) {
      const double s = std::clamp((p.clog_free_ratio - ratio_) / (p.clog_free_ratio - p.clog_certain_ratio), 0.0, 1.0);
      if (random_.uniform() < s * s) jammed_ = true;
    }
  }

  if (outflow > 0.0) {
    mass_ = std::max(0.0, mass_ - outflow);
    total_outflow_ += outflow;
    level_valid_ = false;  // level_ stays as the next solve's starting guess
    com_valid_ = false;
  }
  last_outflow_ = outflow;
  flowing_ = outflow > 0.0;
  // Torricelli's speed of the head; a solid's stream leaves no faster than Beverloo's discharge
  // speed through the opening (a grain stream is not accelerated by the head above it).
  exit_speed_ = flowing_ ? std::min(std::sqrt(2.0 * kGravity * std::max(head, kMinExitHead)), dischargeSpeed()) : 0.0;
}

double FlowModel::materialMass() const { return mass_; }

Vec3 FlowModel::centreOfMass() const {
  if (!com_valid_) {
    const double volume = mass_ / material_.bulk_density;
    if (!level_valid_) {
      level_ = volume_->surfaceLevel(volume, surface_rotation_, level_);
      level_valid_ = true;
    }
    com_ = volume > 0.0 ? volume_->centroidBelow(level_, surface_rotation_) : volume_->centroid(0.0, surface_rotation_);
    com_valid_ = true;
  }
  return com_;
}

bool FlowModel::flowing() const { return flowing_; }
std::unique_ptr<OutflowModel> FlowModel::clone() const { return std::make_unique<FlowModel>(*this); }
double FlowModel::lastOutflow() const { return last_outflow_; }
double FlowModel::totalOutflow() const { return total_outflow_; }
bool FlowModel::jammed() const { return jammed_; }
Vec3 FlowModel::lipPoint() const { return lip_; }
double FlowModel::exitSpeed() const { return exit_speed_; }
double FlowModel::bestShakeAngle() const { return best_angle_; }
double FlowModel::staticRepose() const { return static_repose_; }
double FlowModel::dynamicRepose() const { return dynamic_repose_; }
double FlowModel::surfaceAngle() const { return surface_angle_; }
const InnerVolume& FlowModel::volume() const { return *volume_; }
const FlowModelParameters& FlowModel::parameters() const { return parameters_; }
double FlowModel::amountNoise() { return parameters_.amount_noise * noise_.normal(); }
double FlowModel::flowNoise() { return parameters_.flow_noise * noise_.normal(); }

}  // namespace decant
