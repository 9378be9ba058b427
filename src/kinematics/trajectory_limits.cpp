#include "decant/kinematics/trajectory_limits.hpp"

#include "decant/core/error.hpp"

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <limits>

namespace decant {

namespace {

/// Most pieces limitAccelerations cuts one segment into (ours: 400 rad of joint travel at 0.05 rad).
constexpr long kMaxPiecesPerSegment = 8000;

}  // namespace

std::string VelocityLimitViolation::message() const {
  char text[256];
  const char* unit = prismatic ? "m/s" : "rad/s";
  std::snprintf(text, sizeof text, "would move at %.3g %s from t = %.3f s, beyond its velocity limit %.3g %s",
                velocity, unit, time, limit, unit);
  return "joint '" + joint + "' " + text;
}

std::optional<VelocityLimitViolation> findVelocityLimitViolation(const KinematicModel& model,
                                                                 const JointTrajectory& trajectory, double tolerance) {
  trajectory.requireValid(model.dof(), "trajectory");
  require(std::isfinite(tolerance) && tolerance >= 0.0, "tolerance", "must be finite and >= 0");
  const RobotModel& robot = model.robot();
  const std::vector<int> arm = robot.armJoints();
  for (std::size_t k = 0; k + 1 < trajectory.size(); ++k) {
    const double dt = trajectory.times[k + 1] - trajectory.times[k];
    for (int j = 0; j < model.dof(); ++j) {
      const JointModel& joint = robot.joints[static_cast<std::size_t>(arm[static_cast<std::size_t>(j)])];
      if (!(joint.max_velocity > 0.0)) continue;
      const double speed = std::abs(trajectory.positions[k + 1][j] - trajectory.positions[k][j]) / dt;
      if (speed > joint.max_velocity * (1.0 + tolerance))
        return VelocityLimitViolation{joint.name, j, speed, joint.max_velocity, trajectory.times[k],
                                      joint.type == JointType::Prismatic};
    }
  }
  return std::nullopt;
}

JointTrajectory limitAccelerations(const JointTrajectory& trajectory, const Eigen::VectorXd& max_acceleration,
                                   double max_step) {
  const int dof = static_cast<int>(max_acceleration.size());
  require(dof > 0 && max_acceleration.allFinite() && (max_acceleration.array() > 0.0).all(), "max_acceleration",
          "must hold finite values > 0, one per arm joint");
  trajectory.requireValid(dof, "trajectory");
  require(max_step > 0.0, "max_step", "must be > 0 (infinity keeps the waypoints)");
  if (trajectory.size() < 2) return trajectory;

  // Pieces: every segment cut evenly into ceil(largest joint change / max_step) parts.
  const bool openings = !trajectory.gripper_openings.empty();
  JointTrajectory out;
  std::vector<double> piece_time;  // current duration of each piece
  out.positions.push_back(trajectory.positions.front());
  if (openings) out.gripper_openings.push_back(trajectory.gripper_openings.front());
  for (std::size_t k = 0; k + 1 < trajectory.size(); ++k) {
    const Eigen::VectorXd delta = trajectory.positions[k + 1] - trajectory.positions[k];
    // At most kMaxPiecesPerSegment pieces: a segment longer than that many steps ramps over
    // longer pieces (and stays within the limits, only slower), and no input grows unbounded.
    const double wanted = std::ceil(delta.cwiseAbs().maxCoeff() / max_step - 1e-9);
    const long parts = std::clamp(static_cast<long>(std::min(wanted, 1e9)), 1L, kMaxPiecesPerSegment);
    const double dt = (trajectory.times[k + 1] - trajectory.times[k]) / static_cast<double>(parts);
    for (long p = 1; p <= parts; ++p) {
      const double s = static_cast<double>(p) / static_cast<double>(parts);
      out.positions.push_back(p == parts ? trajectory.positions[k + 1] : Eigen::VectorXd(trajectory.positions[k] + s * delta));
      if (openings)
        out.gripper_openings.push_back(trajectory.gripper_openings[k] +
                                       s * (trajectory.gripper_openings[k + 1] - trajectory.gripper_openings[k]));
      piece_time.push_back(dt);
    }
  }
  const std::size_t pieces = piece_time.size();
  std::vector<Eigen::VectorXd> delta(pieces);
  for (std::size_t k = 0; k < pieces; ++k) delta[k] = out.positions[k + 1] - out.positions[k];

  // Each piece k runs at rate u_k = 1 / duration. At node i (0..pieces) the velocity changes from
  // piece i-1's to piece i's (rest outside) over the mean of their durations; excess > 1 means some
  // joint accelerates beyond its limit there.
  std::vector<double> rate(pieces);
  for (std::size_t k = 0; k < pieces; ++k) rate[k] = 1.0 / piece_time[k];
  const auto excess = [&](std::size_t i, double u_before, double u_after) {
    const bool before = i > 0, after = i < pieces;
    const double span = 0.5 * ((before ? 1.0 / u_before : 0.0) + (after ? 1.0 / u_after : 0.0));
    double worst = 0.0;
    for (int j = 0; j < dof; ++j) {
      const double v_before = before ? delta[i - 1][j] * u_before : 0.0;
      const double v_after = after ? delta[i][j] * u_after : 0.0;
      worst = std::max(worst, std::abs(v_after - v_before) / (max_acceleration[j] * span));
    }
    return worst;
  };
  const auto excessAt = [&](std::size_t i) {
    return excess(i, i > 0 ? rate[i - 1] : 0.0, i < pieces ? rate[i] : 0.0);
  };

  // Corners: where the direction turns, both pieces run at most at the path speed at which the
  // turn alone stays within the limits (equal speeds on both sides, the velocity change is the
  // turn of direction times the speed).
  std::vector<double> length(pieces);
  for (std::size_t k = 0; k < pieces; ++k) length[k] = std::max(delta[k].norm(), 1e-300);
  for (std::size_t i = 1; i < pieces; ++i) {
    double speed2 = std::numeric_limits<double>::infinity();
    for (int j = 0; j < dof; ++j) {
      const double turn = std::abs(delta[i][j] / length[i] - delta[i - 1][j] / length[i - 1]);
      if (turn > 1e-12) speed2 = std::min(speed2, max_acceleration[j] * 0.5 * (length[i - 1] + length[i]) / turn);
    }
    if (!std::isfinite(speed2)) continue;
    rate[i - 1] = std::min(rate[i - 1], std::sqrt(speed2) / length[i - 1]);
    rate[i] = std::min(rate[i], std::sqrt(speed2) / length[i]);
  }

  // The largest rate in (0, u_max] that keeps a node within its limits with its other piece fixed.
  // `matching` is the rate whose path speed equals the other piece's (the smallest velocity change).
  // A piece slower than that is a change the other pass makes (the forward pass ramps up, the
  // backward pass down), so it is left; a faster one is slowed towards the match. A very slow
  // piece would also pass (its long time dilutes the change) but would stall the motion, so the
  // search stays between the match and u_max.
  const auto largestRate = [&](double u_max, double matching, const auto& feasible) {
    if (u_max <= matching || feasible(u_max)) return u_max;
    double lo = matching, hi = u_max;
    if (!(lo > 0.0) || !feasible(lo)) {  // even the match fails (a turn): step down from u_max
      constexpr double kStep = 0.97;
      lo = u_max * kStep;
      for (int it = 0; it < 2000 && !feasible(lo); ++it) hi = lo, lo *= kStep;
    }
    for (int it = 0; it < 50; ++it) {
      const double mid = 0.5 * (lo + hi);
      (feasible(mid) ? lo : hi) = mid;
    }
    return lo;
  };
  constexpr double kSlack = 1.0 + 1e-9;
  // A forward pass ramps each piece up from the one before it (from rest at the start), a backward
  // pass ramps down towards the one after it (to rest at the end), as in time-optimal path
  // parametrization; both only slow pieces. Repeated while something is left; then a uniform
  // stretch settles any residue (it scales every excess by 1/s^2 at once).
  for (int round = 0; round < 8; ++round) {
    for (std::size_t i = 0; i < pieces; ++i) {
      const double match = i > 0 ? rate[i - 1] * length[i - 1] / length[i] : 0.0;
      rate[i] = largestRate(rate[i], match, [&](double u) { return excess(i, i > 0 ? rate[i - 1] : 0.0, u) <= 1.0; });
    }
    for (std::size_t i = pieces; i-- > 0;) {
      const double match = i + 1 < pieces ? rate[i + 1] * length[i + 1] / length[i] : 0.0;
      rate[i] = largestRate(rate[i], match,
                            [&](double u) { return excess(i + 1, u, i + 1 < pieces ? rate[i + 1] : 0.0) <= 1.0; });
    }
    bool ok = true;
    for (std::size_t i = 0; i <= pieces && ok; ++i) ok = excessAt(i) <= kSlack;
    if (ok) break;
  }
  double worst = 0.0;
  for (std::size_t i = 0; i <= pieces; ++i) worst = std::max(worst, excessAt(i));
  const double stretch = worst > kSlack ? std::sqrt(worst) * kSlack : 1.0;
  for (std::size_t k = 0; k < pieces; ++k) piece_time[k] = stretch / rate[k];

  out.times.push_back(trajectory.times.front());
  for (double t : piece_time) out.times.push_back(out.times.back() + t);
  return out;
}

}  // namespace decant
