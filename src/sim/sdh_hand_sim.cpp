#include "decant/sim/sdh_hand_sim.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"

#include <algorithm>
#include <cmath>

namespace decant {

namespace {
constexpr double kUncoveredEnd = 0.008;  // pad length beyond each end of the sensor [m]
constexpr double kHuge = 1e9;
constexpr double kTactel = 3.4e-3;
constexpr double kFaceRadius = 0.15;  // effective curvature radius of a prism face [m]
bool isDistal(int p) { return p % 2 == 1; }
bool isThumb(int p) { return p / 2 == 0; }
}  // namespace

std::array<GraspPosition, 6> seed002Positions() {
  return {{{-0.01, 0.0}, {0.0, 0.0}, {0.01, 0.0}, {-0.01, 0.02}, {0.0, 0.02}, {0.01, 0.02}}};
}

const char* toString(GraspOutcome outcome) {
  switch (outcome) {
    case GraspOutcome::Success: return "success";
    case GraspOutcome::NoGrasp: return "no_grasp";
    case GraspOutcome::NoLift: return "no_lift";
    case GraspOutcome::Rotated: return "rotated";
    case GraspOutcome::Slip: return "slip";
  }
  return "unknown";
}

SdhHandSim::SdhHandSim(SdhHandSimParameters parameters, GraspObject object, GraspPosition position, std::uint64_t seed)
    : parameters_(parameters),
      object_(std::move(object)),
      position_(position),
      random_(seed),
      effort_random_(seed ^ 0x6566666f7274ULL) {
  require(object_.width > 0.0 && object_.width < parameters_.aperture, "object", "must fit in the open hand");
  require(object_.mass > 0.0 && object_.stiffness > 0.0 && object_.friction > 0.0, "object",
          "needs positive mass, stiffness and friction");
  require(std::isfinite(parameters_.effort_noise) && parameters_.effort_noise >= 0.0, "effort_noise",
          "must be finite and non-negative");
  position_.across += 0.003 * (2.0 * random_.uniform() - 1.0);
  position_.along += 0.003 * (2.0 * random_.uniform() - 1.0);
  object_.friction *= 1.0 + 0.1 * (2.0 * random_.uniform() - 1.0);
  object_.mass *= 1.0 + 0.1 * (2.0 * random_.uniform() - 1.0);
  contacts();
}

void SdhHandSim::contacts() {
  const SdhHandSimParameters& p = parameters_;
  const double k = 1.0 / (1.0 / p.pad_stiffness + 1.0 / object_.stiffness);
  const double r = object_.width / 2.0;
  const double x_o = position_.across + shift_;
  for (int i = 0; i < kPhalanges; ++i) {
    const auto n = static_cast<std::size_t>(i);
    const double sensor = isDistal(i) ? p.distal_sensor_length : p.proximal_sensor_length;
    const double pad_centre = isDistal(i) ? p.distal_height : 0.0;
    const double pad_lo = pad_centre - sensor / 2.0 - kUncoveredEnd, pad_hi = pad_centre + sensor / 2.0 + kUncoveredEnd;
    const double z_o = position_.along - slip_;  // the object slides down the pads when it slips
    double inset = 0.0, contact_height = 0.0;
    incline_[n] = 0.0;
    if (object_.shape == ObjectShape::Spherical) {
      contact_height = std::clamp(z_o, pad_lo, pad_hi);
      const double dz = contact_height - z_o;
      inset = std::abs(dz) < r ? r - std::sqrt(r * r - dz * dz) : kHuge;
      incline_[n] = std::abs(dz) < r ? std::asin(std::clamp(-dz / r, -1.0, 1.0)) : 0.0;
    } else {
      const double lo = std::max(pad_lo, z_o - object_.height / 2.0), hi = std::min(pad_hi, z_o + object_.height / 2.0);
      if (hi <= lo) inset = kHuge;
      contact_height = 0.5 * (lo + hi);
    }
    const double side = isThumb(i) ? 1.0 : -1.0;  // thumb pads push +x
    const double gap = p.aperture / 2.0 + side * x_o - r + inset;
    gap_[n] = gap;
    const double closure = isDistal(i) ? p.proximal_lever * q_[n - 1] + p.distal_lever * q_[n] : p.proximal_lever * q_[n];
    normal_[n] = squeezed_out_ ? 0.0 : std::max(0.0, k * (closure - gap));
    const double sensor_lo = pad_centre - sensor / 2.0;
    contact_row_[n] = (contact_height - sensor_lo) / kTactel - 0.5;
    sensed_[n] = contact_height >= sensor_lo && contact_height <= sensor_lo + sensor;
    peak_force_ = std::max(peak_force_, normal_[n]);
  }
}

bool SdhHandSim::opposingContact() const {
  bool thumb = false, finger = false;
  for (int i = 0; i < kPhalanges; ++i)
    if (normal_[static_cast<std::size_t>(i)] > 0.05) (isThumb(i) ? thumb : finger) = true;
  return thumb && finger && !squeezed_out_;
}

double SdhHandSim::frictionCapacity() const {
  double c = 0.0;
  for (int i = 0; i < kPhalanges; ++i) c += object_.friction * normal_[static_cast<std::size_t>(i)] * std::cos(incline_[static_cast<std::size_t>(i)]);
  return c;
}

TactileImage SdhHandSim::render(int i) const {
  const auto n = static_cast<std::size_t>(i);
  const int rows = isDistal(i) ? 13 : 14;
  TactileImage image = TactileImage::zeros(rows, 6, time_);
  const double force = normal_[n];
  if (force > 0.0) {
    const double r = object_.width / 2.0;
    const double k = 1.0 / (1.0 / parameters_.pad_stiffness + 1.0 / object_.stiffness);
    const double depth = force / k;
    // Patch half-axes [m] along the rows (u) and across (v).
    double au = 0.0, av = 0.0;
    bool flat = false;
    const double hertz = std::sqrt(std::max(1e-8, r * depth)) + 1.5e-3;
    const double sensor = isDistal(i) ? parameters_.distal_sensor_length : parameters_.proximal_sensor_length;
    if (object_.shape == ObjectShape::Spherical) {
      au = av = hertz;
    } else if (object_.shape == ObjectShape::Cylindrical) {
      au = std::min(object_.height, sensor + 2.0 * kUncoveredEnd) / 2.0;
      av = hertz;
    } else {
      // Real faces bulge and their edges meet the pad first: a shallow Hertz patch of a large
      // effective radius, bounded by the face.
      const double face = std::sqrt(std::max(1e-8, kFaceRadius * depth)) + 1.5e-3;
      au = std::min(face, object_.height / 2.0);
      av = std::min(face, 3.0 * kTactel);
    }
    // Peak pressure so that the whole patch carries the force: Hertz ellipse (2/3) p0 pi a b, flat 4 p0 a b.
    const double p0 = flat ? force / (4.0 * au * av) : force / (2.0 / 3.0 * kPi * au * av);
    const double u0 = contact_row_[n] * kTactel, v0 = 2.5 * kTactel;
    for (int row = 0; row < rows; ++row)
      for (int col = 0; col < 6; ++col) {
        const double du = (row * kTactel - u0) / au, dv = (col * kTactel - v0) / av;
        double pressure = 0.0;
        if (flat) pressure = (std::abs(du) <= 1.0 && std::abs(dv) <= 1.0) ? p0 : 0.0;
        else if (du * du + dv * dv < 1.0) pressure = p0 * std::sqrt(1.0 - du * du - dv * dv);
        image.at(row, col) = static_cast<std::uint16_t>(std::clamp(pressure / 250e3 * 4095.0, 0.0, 4095.0));
      }
  }
  // Sensor noise and dead band (the Weiss matrices read zero below a few kPa).
  for (auto& v : image.values) {
    const double noisy = v + parameters_.tactel_noise * const_cast<RandomStream&>(random_).normal();
    v = noisy < parameters_.dead_band ? 0 : static_cast<std::uint16_t>(std::min(4095.0, std::round(noisy)));
  }
  return image;
}

ReactiveGraspInput SdhHandSim::step(const std::array<double, kPhalanges>& joint_velocity, double arm_velocity) {
  const SdhHandSimParameters& p = parameters_;
  const double dt = p.frame_period;
  time_ += dt;
  // Joints move; a motor whose phalanx force exceeds its torque limit is back-driven to the limit
  // (the distal rides on the proximal, so the distal backs off first, then the proximal).
  for (int i = 0; i < kPhalanges; ++i) {
    const auto n = static_cast<std::size_t>(i);
    q_[n] = std::clamp(q_[n] + joint_velocity[n] * dt, 0.0, p.joint_limit);
  }
  contacts();
  const double k = 1.0 / (1.0 / p.pad_stiffness + 1.0 / object_.stiffness);
  for (int f = 0; f < 3; ++f) {
    const auto prox = static_cast<std::size_t>(2 * f), dist = prox + 1;
    if (normal_[dist] > p.distal_force_limit) {
      const double back = (normal_[dist] - p.distal_force_limit) / k;
      const double by_distal = std::min(back, p.distal_lever * q_[dist]);
      q_[dist] -= by_distal / p.distal_lever;
      q_[prox] = std::max(0.0, q_[prox] - (back - by_distal) / p.proximal_lever);
      contacts();
    }
    if (normal_[prox] > p.proximal_force_limit) {
      q_[prox] = std::max(0.0, q_[prox] - (normal_[prox] - p.proximal_force_limit) / k / p.proximal_lever);
      contacts();
    }
  }
  // One-sided pushing moves the object on the table until the net force falls to table friction.
  if (object_height_ <= 0.0) {
    for (int it = 0; it < 4; ++it) {
      double net = 0.0, stiff = 0.0;
      for (int i = 0; i < kPhalanges; ++i) {
        const auto n = static_cast<std::size_t>(i);
        net += (isThumb(i) ? 1.0 : -1.0) * normal_[n] * std::cos(incline_[n]);
        if (normal_[n] > 0.0) stiff += k;
      }
      const double friction = p.table_friction * object_.mass * kGravity;
      if (std::abs(net) <= friction || stiff <= 0.0) break;
      shift_ += (net > 0.0 ? 1.0 : -1.0) * (std::abs(net) - friction) / (2.0 * stiff);
      contacts();
    }
  }
  // Squeeze-out: contact normals pushing the object away from the palm beyond what friction holds.
  if (object_.shape == ObjectShape::Spherical && !squeezed_out_) {
    double push = 0.0, hold = 0.0;
    for (int i = 0; i < kPhalanges; ++i) {
      const auto n = static_cast<std::size_t>(i);
      push += normal_[n] * std::sin(incline_[n]);
      hold += object_.friction * normal_[n] * std::cos(incline_[n]);
    }
    if (push > hold + 0.5) squeezed_out_ = true;
  }
  // Lift and hold with Coulomb slip at the pads.
  const double capacity = frictionCapacity();
  const double accel = std::abs(arm_velocity - arm_velocity_) > 1e-9 || arm_velocity > 0.0 ? p.lift_acceleration : 0.0;
  arm_velocity_ = arm_velocity;
  arm_height_ = std::max(0.0, arm_height_ + arm_velocity * dt);
  const bool grasped = opposingContact();
  if (arm_velocity > 0.0) {
    if (!grasped || capacity < object_.mass * (kGravity + accel)) slip_ += arm_velocity * dt;
  } else if (object_height_ > 0.0 && (!grasped || capacity < object_.mass * kGravity)) {
    slip_ += 0.05 * dt;  // sliding down under its weight
  }
  slip_ = std::min(slip_, arm_height_);
  object_height_ = arm_height_ - slip_;
  if (slip_at_lift_ < 0.0 && object_height_ > 0.005) slip_at_lift_ = slip_;
  contacts();
  ReactiveGraspInput input;
  input.time = time_;
  for (int i = 0; i < kPhalanges; ++i) {
    const auto n = static_cast<std::size_t>(i);
    input.images[n] = render(i);
    input.joints[n] = q_[n];
    input.at_limit[n] = q_[n] >= p.joint_limit - 1e-9;
    input.joint_effort[n] = p.report_effort ? normal_[n] + p.effort_noise * effort_random_.normal() : kNoEffort;
  }
  input.arm_height = arm_height_;
  input.wrist_load = object_height_ > 0.0 ? object_.mass * kGravity : 0.0;
  return input;
}

GraspTrialResult SdhHandSim::finish(double time, bool squeezed_out, bool ever_lifted, double torque, double slip) {
  GraspTrialResult r;
  r.duration = time;
  r.peak_phalanx_force = peak_force_;
  r.damaged = object_.deformable && peak_force_ > object_.damage_force;
  for (int i = 0; i < kPhalanges; ++i) {
    r.true_force += normal_[static_cast<std::size_t>(i)];
    // Noise-free frame for the offline measurement (seed 002 averages over the hold).
    const TactileImage image = render(i);
    if (const auto region = strongestRegion(image, 0)) r.grasp_force += region->force;
  }
  double finger_force = 0.0, thumb_force = 0.0;
  for (int i = 0; i < kPhalanges; ++i) (isThumb(i) ? thumb_force : finger_force) += normal_[static_cast<std::size_t>(i)];
  const double torque_capacity = object_.friction * (finger_force * 0.033 + thumb_force * 0.006);
  if (squeezed_out || !opposingContact()) r.outcome = ever_lifted ? GraspOutcome::Slip : GraspOutcome::NoGrasp;
  else if (!ever_lifted) r.outcome = GraspOutcome::NoLift;
  else if (torque > torque_capacity) r.outcome = GraspOutcome::Rotated;
  else if (slip - std::max(0.0, slip_at_lift_) > 0.02 || object_height_ < 0.5 * arm_height_) r.outcome = GraspOutcome::Slip;
  else r.outcome = GraspOutcome::Success;
  return r;
}

GraspTrialResult SdhHandSim::runReactive(const ReactiveGraspParameters& parameters) {
  ReactiveGraspParameters rp = parameters;
  rp.place_and_unload = false;  // seed 002 §4.2: make contact, load and lift were executed
  ReactiveGrasp grasp(rp);
  ReactiveGraspInput input = step({}, 0.0);
  bool ever_lifted = false, load_done = false, no_grasp = false;
  const double max_time = 20.0;
  while (time_ < max_time) {
    const ReactiveGraspCommand command = grasp.update(input);
    if (command.phase == GraspPhase::Done) break;
    if (command.phase == GraspPhase::LiftHold && !load_done) {
      load_done = true;
      if (!opposingContact() || squeezed_out_) {
        no_grasp = true;
        break;
      }
    }
    input = step(command.joint_velocity, command.arm_velocity);
    ever_lifted = ever_lifted || object_height_ > 0.005;
    if (squeezed_out_) {
      no_grasp = !ever_lifted;
      break;
    }
  }
  const double torque = object_.mass * kGravity * object_.com_offset;
  GraspTrialResult r = finish(time_, squeezed_out_ || no_grasp, ever_lifted, torque, slip_);
  if (time_ >= max_time && r.outcome == GraspOutcome::Success) r.outcome = GraspOutcome::NoLift;
  r.slip_reactions = grasp.slipReactions();
  return r;
}

GraspTrialResult SdhHandSim::runOpenLoop(double close_speed) {
  require(close_speed > 0.0, "close_speed", "must be positive");
  std::array<double, kPhalanges> closing;
  closing.fill(close_speed);
  ReactiveGraspInput input = step({}, 0.0);
  // Close every joint until it stalls on its torque limit or reaches its joint limit.
  std::array<double, kPhalanges> previous = input.joints;
  int still = 0;
  while (time_ < 10.0 && still < 10 && !squeezed_out_) {
    input = step(closing, 0.0);
    bool moved = false;
    for (int i = 0; i < kPhalanges; ++i)
      moved = moved || std::abs(input.joints[static_cast<std::size_t>(i)] - previous[static_cast<std::size_t>(i)]) > 1e-6;
    previous = input.joints;
    still = moved ? 0 : still + 1;
  }
  bool ever_lifted = false;
  const double lift_height = 0.05, lift_speed = 0.05;
  while (!squeezed_out_ && arm_height_ < lift_height && time_ < 20.0) {
    step(closing, lift_speed);
    ever_lifted = ever_lifted || object_height_ > 0.005;
  }
  for (int i = 0; i < 50 && !squeezed_out_; ++i) step(closing, 0.0);  // hold 0.5 s
  const double torque = object_.mass * kGravity * object_.com_offset;
  return finish(time_, squeezed_out_, ever_lifted, torque, slip_);
}

}  // namespace decant
