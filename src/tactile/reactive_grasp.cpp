#include "decant/tactile/reactive_grasp.hpp"

#include "decant/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace decant {

namespace {
constexpr double kFramePeriod = 0.01;   // tactile frames arrive at ~100 Hz [s]
constexpr double kMaxGapPeriods = 5.0;  // the frame monitor's longest normal gap [periods]
SensorMonitorParameters tactileMonitor() {
  SensorMonitorParameters p;
  p.period = kFramePeriod;
  p.max_gap_periods = kMaxGapPeriods;
  p.stuck_count = 1000000;   // a frame that does not change is normal (no contact): no stuck check here
  p.range = {4095.0};
  p.saturation_fraction = 1.0;  // a saturated tactel means "pressure above P_ref": safe, not a fault
  return p;
}
}  // namespace

const char* toString(GraspPhase phase) {
  switch (phase) {
    case GraspPhase::MakeContactProximal: return "make_contact_proximal";
    case GraspPhase::MakeContactDistal: return "make_contact_distal";
    case GraspPhase::Load: return "load";
    case GraspPhase::LiftHold: return "lift_hold";
    case GraspPhase::Place: return "place";
    case GraspPhase::Unload: return "unload";
    case GraspPhase::Done: return "done";
  }
  return "unknown";
}

ReactiveGrasp::ReactiveGrasp(ReactiveGraspParameters parameters)
    : parameters_(parameters),
      monitors_{SensorMonitor(tactileMonitor()), SensorMonitor(tactileMonitor()), SensorMonitor(tactileMonitor()),
                SensorMonitor(tactileMonitor()), SensorMonitor(tactileMonitor()), SensorMonitor(tactileMonitor())} {
  auto in_range = [](int v) { return v > 0 && v <= 4095; };
  require(in_range(parameters_.contact_threshold), "contact_threshold", "must lie in (0, 4095]");
  require(in_range(parameters_.load_threshold), "load_threshold", "must lie in (0, 4095]");
  require(in_range(parameters_.max_load_threshold) && parameters_.max_load_threshold >= parameters_.load_threshold,
          "max_load_threshold", "must lie in [load_threshold, 4095]");
  require(parameters_.contact_speed > 0.0 && parameters_.load_speed > 0.0 && parameters_.open_speed > 0.0,
          "contact_speed", "speeds must be positive");
  require(parameters_.lift_speed > 0.0 && parameters_.lift_height > 0.0 && parameters_.place_speed > 0.0,
          "lift_speed", "arm speeds and the lift height must be positive");
  require(parameters_.load_increase > 1.0, "load_increase", "must exceed 1");
  require(parameters_.contact_force > 0.0 && parameters_.load_force > 0.0 &&
              parameters_.max_load_force >= parameters_.load_force,
          "load_force", "forces must be positive with max_load_force >= load_force");
  require(parameters_.load_travel > 0.0, "load_travel", "must be positive");
  require(std::isfinite(parameters_.effort_margin) && parameters_.effort_margin >= 0.0, "effort_margin",
          "must be finite and non-negative");
  require(std::isfinite(parameters_.slip_growth_per_ms) && parameters_.slip_growth_per_ms > 0.0, "slip_growth_per_ms",
          "must be positive and finite");
  load_threshold_ = parameters_.load_threshold;
  load_force_ = parameters_.load_force;
  load_travel_ = parameters_.load_travel;
}

void ReactiveGrasp::enter(GraspPhase phase, double time) {
  phase_ = phase;
  phase_start_ = time;
  stopped_since_ = -1.0;
  for (int i = 0; i < kPhalanges; ++i) {
    stall_since_[static_cast<std::size_t>(i)] = time;
    stopped_[static_cast<std::size_t>(i)] = false;
  }
  stall_reference_.fill(std::nan(""));
}

void ReactiveGrasp::growLoad(double elapsed) {
  // REFERENCE §4 (PR2 gripper controller): the force target grows 0.2 % per ms while slip persists,
  // up to a limit; here the limit is max_load_force / max_load_threshold for the measure in use.
  const double limit = parameters_.load_measure == LoadMeasure::PeakPressure
                           ? static_cast<double>(parameters_.max_load_threshold) / parameters_.load_threshold
                           : parameters_.max_load_force / parameters_.load_force;
  load_scale_ = std::min(limit, load_scale_ * std::pow(1.0 + parameters_.slip_growth_per_ms, 1000.0 * elapsed));
  load_threshold_ = std::min(parameters_.max_load_threshold,
                             static_cast<int>(std::lround(parameters_.load_threshold * load_scale_)));
  load_force_ = std::min(parameters_.max_load_force, parameters_.load_force * load_scale_);
  load_travel_ = parameters_.load_travel * load_scale_;
}

bool ReactiveGrasp::stalled(int i, const ReactiveGraspInput& input) {
  const auto k = static_cast<std::size_t>(i);
  if (std::isnan(stall_reference_[k]) || std::abs(input.joints[k] - stall_reference_[k]) > parameters_.stall_motion) {
    stall_reference_[k] = input.joints[k];
    stall_since_[k] = input.time;
    return false;
  }
  return input.time - stall_since_[k] >= parameters_.stall_time;
}

void ReactiveGrasp::bangBang(const ReactiveGraspInput& input, int threshold, double force, double speed, bool proximal,
                             bool distal, ReactiveGraspCommand& command, bool& all_stopped) {
  // Seed 002 Fig. 4: P_err = P_ref - P; theta_dot = 0 when P_err <= 0 (per phalanx).
  std::array<bool, kPhalanges> over{};
  for (int i = 0; i < kPhalanges; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const int p = input.images[k].peak();
    bool reached = threshold > 0 && p >= threshold;
    if (!reached && force > 0.0 && p > 0) {
      const auto region = strongestRegion(input.images[k], 0);
      reached = region && region->force >= force;
    }
    // A contact on an uncovered pad end, or one too faint for the matrix, shows in the motor (ours).
    if (!reached && force > 0.0 && std::isfinite(input.joint_effort[k]))
      reached = input.joint_effort[k] >= force + parameters_.effort_margin;
    over[k] = reached;
  }
  all_stopped = true;
  for (int i = 0; i < kPhalanges; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const bool is_distal = i % 2 == 1;
    if ((is_distal && !distal) || (!is_distal && !proximal)) continue;
    // The distal phalanx rides on the proximal joint: a proximal joint also stops when its
    // finger's distal matrix has reached the reference (ours).
    bool reached = over[k] || (!is_distal && over[k + 1]) || input.at_limit[k];
    // While lift/hold follows a growing reference, only a commanded joint can stall: one held at the
    // reference starts its stall timing afresh when the reference moves past it.
    if (reached && phase_ == GraspPhase::LiftHold) stall_reference_[k] = std::nan("");
    reached = reached || stalled(i, input);
    if (!reached && (phase_ == GraspPhase::Load || phase_ == GraspPhase::LiftHold) && input.joints[k] - contact_joint_[k] >= load_travel_) reached = true;
    if (!reached) {
      command.joint_velocity[k] = speed;
      all_stopped = false;
    }
  }
}

ReactiveGraspCommand ReactiveGrasp::update(const ReactiveGraspInput& input) {
  require(std::isfinite(input.time), "time", "must be finite");
  for (int i = 0; i < kPhalanges; ++i) require(std::isfinite(input.joints[static_cast<std::size_t>(i)]), "joints", "must be finite");
  for (double e : input.joint_effort) require(!std::isinf(e), "joint_effort", "must be finite, or NaN where not reported");
  if (!started_) {
    started_ = true;
    last_tick_time_ = input.time;
    enter(GraspPhase::MakeContactProximal, input.time);
  }
  // Time since the previous tick, good or not, and at most the monitor's longest normal gap: slip
  // growth never makes up for frames that were faulty or missing.
  const double elapsed = std::clamp(input.time - last_tick_time_, 0.0, kMaxGapPeriods * kFramePeriod);
  last_tick_time_ = std::max(last_tick_time_, input.time);
  ReactiveGraspCommand command;
  for (int i = 0; i < kPhalanges; ++i) {
    const auto k = static_cast<std::size_t>(i);
    input.images[k].validate("images");
    const double stats[2] = {static_cast<double>(input.images[k].peak()), 0.0};
    const SensorStatus s = monitors_[k].check(input.time, stats, 1);
    if (s != SensorStatus::Ok && s != SensorStatus::Dropped) command.status = s;
  }
  if (command.status != SensorStatus::Ok) {
    // A bad frame: no joint closes and the arm holds still until frames are good again.
    command.phase = phase_;
    return command;
  }
  bool all_stopped = false;
  switch (phase_) {
    case GraspPhase::MakeContactProximal:
      bangBang(input, parameters_.contact_threshold, parameters_.contact_force, parameters_.contact_speed, true, false,
               command, all_stopped);
      if (all_stopped) enter(GraspPhase::MakeContactDistal, input.time);
      break;
    case GraspPhase::MakeContactDistal:
      bangBang(input, parameters_.contact_threshold, parameters_.contact_force, parameters_.contact_speed, false, true,
               command, all_stopped);
      if (all_stopped) {
        contact_joint_ = input.joints;
        enter(GraspPhase::Load, input.time);
      }
      break;
    case GraspPhase::Load:
      if (parameters_.load_measure == LoadMeasure::PeakPressure)
        bangBang(input, load_threshold_, 0.0, parameters_.load_speed, true, true, command, all_stopped);
      else
        bangBang(input, 0, load_force_, parameters_.load_speed, true, true, command, all_stopped);
      if (!all_stopped) {
        stopped_since_ = -1.0;
      } else {
        if (stopped_since_ < 0.0) stopped_since_ = input.time;
        if (input.time - stopped_since_ >= parameters_.settle_time) {
          enter(GraspPhase::LiftHold, input.time);
          for (int i = 0; i < kPhalanges; ++i) {
            const auto& image = input.images[static_cast<std::size_t>(i)];
            lift_centroid_[static_cast<std::size_t>(i)] =
                image.peak() >= parameters_.contact_threshold ? std::optional<std::pair<double, double>>(centroid(image)) : std::nullopt;
          }
          hold_since_ = -1.0;
          slip_frames_ = 0;
          lift_base_ = input.arm_height;
        }
      }
      break;
    case GraspPhase::LiftHold: {
      // Slip: a contact's pressure centroid (raw moments of the whole matrix, seed 002 eq. 2) moved
      // since the lift started, or the contact vanished, on slip_confirm consecutive frames.
      bool shifted = false;
      for (int i = 0; i < kPhalanges; ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (!lift_centroid_[k]) continue;
        if (input.images[k].peak() == 0) {
          shifted = true;
          continue;
        }
        const auto [cx, cy] = centroid(input.images[k]);
        if (std::hypot(cx - lift_centroid_[k]->first, cy - lift_centroid_[k]->second) >= parameters_.slip_shift) shifted = true;
      }
      slip_frames_ = shifted ? slip_frames_ + 1 : 0;
      const bool slip = slip_frames_ >= parameters_.slip_confirm;
      if (parameters_.slip_response == SlipResponse::ForceGrowth) {
        if (slip) {
          if (!slipping_) {
            ++slip_reactions_;
            lift_base_ = input.arm_height;
            hold_since_ = -1.0;
          }
          growLoad(elapsed);
        }
        slipping_ = slip;
        command.slip = slip;
        // Once slip has raised the reference, the hand follows it while the arm lifts and holds.
        if (load_scale_ > 1.0) {
          if (parameters_.load_measure == LoadMeasure::PeakPressure)
            bangBang(input, load_threshold_, 0.0, parameters_.load_speed, true, true, command, all_stopped);
          else
            bangBang(input, 0, load_force_, parameters_.load_speed, true, true, command, all_stopped);
        }
      }
      const bool can_raise = parameters_.load_measure == LoadMeasure::PeakPressure
                                 ? load_threshold_ < parameters_.max_load_threshold
                                 : load_force_ < parameters_.max_load_force;
      if (parameters_.slip_response == SlipResponse::Reload && slip && can_raise) {
        command.slip = true;
        ++slip_reactions_;
        load_threshold_ = std::min(parameters_.max_load_threshold,
                                   static_cast<int>(std::lround(load_threshold_ * parameters_.load_increase)));
        load_force_ = std::min(parameters_.max_load_force, load_force_ * parameters_.load_increase);
        load_travel_ *= parameters_.load_increase;
        enter(GraspPhase::Load, input.time);  // the arm stops; load regulates to the new reference
        break;
      }
      command.slip = slip;
      if (input.arm_height - lift_base_ < parameters_.lift_height) {
        command.arm_velocity = parameters_.lift_speed;
      } else {
        if (hold_since_ < 0.0) hold_since_ = input.time;
        if (input.time - hold_since_ >= parameters_.hold_time) {
          if (parameters_.place_and_unload) {
            enter(GraspPhase::Place, input.time);
            place_reference_load_ = input.wrist_load;
          } else {
            enter(GraspPhase::Done, input.time);
          }
        }
      }
      break;
    }
    case GraspPhase::Place:
      // Force monitor: the support takes the object's weight off the wrist.
      if (place_reference_load_ - input.wrist_load >= parameters_.place_force_drop) {
        enter(GraspPhase::Unload, input.time);
      } else {
        command.arm_velocity = -parameters_.place_speed;
      }
      break;
    case GraspPhase::Unload: {
      bool open = true;
      for (int i = 0; i < kPhalanges; ++i) {
        const auto k = static_cast<std::size_t>(i);
        if (input.images[k].peak() > 0 || input.joints[k] > 0.0) {
          command.joint_velocity[k] = -parameters_.open_speed;
          open = false;
        }
      }
      if (open) enter(GraspPhase::Done, input.time);
      break;
    }
    case GraspPhase::Done: break;
  }
  command.phase = phase_;
  return command;
}

}  // namespace decant
