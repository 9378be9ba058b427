#include "decant/sim/scripted_outflow.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"

#include <algorithm>
#include <cmath>

namespace decant {

namespace {
/// Below this excess over the retained mass the stream has stopped [kg] (a few grains).
constexpr double kStopExcess = 2e-4;
}  // namespace

GranularMaterial GranularMaterial::fromModel(const MaterialModel& material) {
  require(material.kind != MaterialKind::Liquid, "material",
          "'" + material.name + "' is a liquid; the scripted outflow pours granular material only");
  // The flow model's static angle of repose: tan(alpha_s) = mu (docs/flow_model.md).
  return {material.name, material.bulk_density, material.grain_diameter, staticReposeAngle(material)};
}

GranularMaterial GranularMaterial::redBeans() { return {"red_beans", 780.0, 6e-3, deg2rad(25.0)}; }

ScriptedOutflow::ScriptedOutflow(GranularMaterial material, ScriptedOutflowParameters parameters)
    : material_(std::move(material)), parameters_(parameters) {
  require(parameters_.radius > 0.0 && parameters_.height > 0.0, "radius", "container size must be positive");
  require(parameters_.strips >= 4, "strips", "must be at least 4");
  require(material_.bulk_density > 0.0 && material_.grain_size > 0.0, "material", "density and grain size must be positive");
  require(material_.repose >= 0.0 && material_.repose < kPi / 2.0, "material", "repose must lie in [0, pi/2)");
  require(parameters_.initial_mass >= 0.0, "initial_mass", "must be non-negative");
  const double capacity = kPi * parameters_.radius * parameters_.radius * parameters_.height * material_.bulk_density;
  require(parameters_.initial_mass <= capacity, "initial_mass", "does not fit in the container");
  require(parameters_.mouth_diameter > parameters_.beverloo_k * material_.grain_size, "mouth_diameter",
          "must exceed k d (the material would not flow)");
  reset();
}

double ScriptedOutflow::retainedVolume(double surface_tilt, Vec3* centroid) const {
  // Free surface through the lip (x = R, z = H): z(x) = H - (R - x) tan(tilt) in the container frame.
  const double r = parameters_.radius, h = parameters_.height;
  if (surface_tilt <= 0.0) {
    if (centroid) *centroid = Vec3(0.0, 0.0, h / 2.0);
    return kPi * r * r * h;
  }
  if (surface_tilt >= kPi / 2.0) {
    if (centroid) *centroid = Vec3(r, 0.0, h);
    return 0.0;
  }
  const double t = std::tan(surface_tilt);
  const int n = parameters_.strips;
  const double dx = 2.0 * r / n;
  double volume = 0.0, mx = 0.0, mz = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = -r + (i + 0.5) * dx;
    const double width = 2.0 * std::sqrt(std::max(0.0, r * r - x * x));
    const double z = std::clamp(h - (r - x) * t, 0.0, h);
    const double v = width * z * dx;
    volume += v;
    mx += x * v;
    mz += 0.5 * z * v;
  }
  if (centroid) *centroid = volume > 0.0 ? Vec3(mx / volume, 0.0, mz / volume) : Vec3(r, 0.0, 0.0);
  return volume;
}

double ScriptedOutflow::retainedMass(double tilt, Vec3* centroid) const {
  // A granular surface may stand steeper than horizontal by its repose angle.
  return material_.bulk_density * retainedVolume(tilt - material_.repose, centroid);
}

double ScriptedOutflow::dischargeLimit() const {
  // REFERENCE §5 (Beverloo): W = C rho_b sqrt(g) (D - k d)^(5/2).
  const double opening = parameters_.mouth_diameter - parameters_.beverloo_k * material_.grain_size;
  return parameters_.beverloo_c * material_.bulk_density * std::sqrt(kGravity) * std::pow(opening, 2.5);
}

double ScriptedOutflow::startTilt() const {
  double lo = 0.0, hi = kPi / 2.0 + material_.repose;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (retainedMass(mid) >= parameters_.initial_mass) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

void ScriptedOutflow::reset() {
  mass_ = parameters_.initial_mass;
  flowing_ = false;
  start_tilt_ = startTilt();
  // Upright: the material fills the bottom evenly.
  const double fill = mass_ / (material_.bulk_density * kPi * parameters_.radius * parameters_.radius);
  com_ = Vec3(0.0, 0.0, fill / 2.0);
}

void ScriptedOutflow::advance(double tilt, double dt) {
  require(std::isfinite(tilt), "tilt", "must be finite");
  require(std::isfinite(dt) && dt > 0.0, "dt", "must be positive");
  Vec3 centroid;
  const double kept = retainedMass(tilt, &centroid);
  const double excess = mass_ - kept;
  flowing_ = excess > kStopExcess && mass_ > 0.0;
  if (flowing_) {
    const double rate = std::min(dischargeLimit(), excess / parameters_.release_time);
    mass_ = std::max(0.0, mass_ - rate * dt);
    com_ = centroid;  // the material lies against the retaining plane
    if (mass_ - kept <= kStopExcess) mass_ = std::max(0.0, kept);  // the last grains settle
  } else if (tilt > 0.0 && mass_ > 0.0) {
    // Below the start tilt the material has not yet reached the plane: its centroid leans towards
    // the lip in proportion to how far the tilt has gone towards it (a scripted approximation).
    const double fill = mass_ / (material_.bulk_density * kPi * parameters_.radius * parameters_.radius);
    const Vec3 upright(0.0, 0.0, fill / 2.0);
    const double share = std::clamp(tilt / std::max(1e-6, start_tilt_), 0.0, 1.0);
    com_ = upright + share * (centroid - upright) * std::min(1.0, kept > 0.0 ? mass_ / kept : 1.0);
  }
}

}  // namespace decant
