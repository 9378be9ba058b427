#include "decant/kinematics/joint_trajectory.hpp"

#include "decant/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace decant {

namespace {

/// "ARGUMENT.FIELD[INDEX]" (index omitted when negative), the name every validation error uses.
std::string field(const char* argument, const char* member, long index = -1) {
  std::string name = std::string(argument) + "." + member;
  if (index >= 0) name += "[" + std::to_string(index) + "]";
  return name;
}

/// The segment [k, k+1] holding t (already clamped into [times.front(), times.back()]) and the
/// interpolation fraction within it.
std::size_t segment(const std::vector<double>& times, double t, double& fraction) {
  const auto upper = std::upper_bound(times.begin(), times.end(), t);
  std::size_t k = upper == times.begin() ? 0 : static_cast<std::size_t>(upper - times.begin()) - 1;
  if (k + 1 >= times.size()) k = times.size() - 2;
  const double span = times[k + 1] - times[k];
  fraction = span > 0.0 ? std::clamp((t - times[k]) / span, 0.0, 1.0) : 0.0;
  return k;
}

}  // namespace

double JointTrajectory::duration() const { return times.size() < 2 ? 0.0 : times.back() - times.front(); }

JointTrajectory JointTrajectory::reversed() const {
  JointTrajectory out;
  const std::size_t n = times.size();
  out.times.reserve(n);
  out.positions.reserve(positions.size());
  for (std::size_t i = n; i-- > 0;) out.times.push_back(times.front() + (times.back() - times[i]));
  out.positions.assign(positions.rbegin(), positions.rend());
  out.gripper_openings.assign(gripper_openings.rbegin(), gripper_openings.rend());
  return out;
}

Eigen::VectorXd JointTrajectory::positionAt(double t) const {
  require(!times.empty() && positions.size() == times.size(), "trajectory",
          "needs at least one waypoint and one position per time");
  require(!std::isnan(t), "t", "is NaN");
  if (times.size() == 1 || t <= times.front()) return positions.front();
  if (t >= times.back()) return positions.back();
  double fraction = 0.0;
  const std::size_t k = segment(times, t, fraction);
  return (1.0 - fraction) * positions[k] + fraction * positions[k + 1];
}

double JointTrajectory::openingAt(double t, double fallback) const {
  if (gripper_openings.empty()) return fallback;
  require(gripper_openings.size() == times.size(), "trajectory.gripper_openings", "needs one opening per time");
  require(!std::isnan(t), "t", "is NaN");
  if (times.size() == 1 || t <= times.front()) return gripper_openings.front();
  if (t >= times.back()) return gripper_openings.back();
  double fraction = 0.0;
  const std::size_t k = segment(times, t, fraction);
  return (1.0 - fraction) * gripper_openings[k] + fraction * gripper_openings[k + 1];
}

void JointTrajectory::requireValid(int dof, const char* argument) const {
  if (times.empty()) throw InvalidArgument(field(argument, "times"), "is empty; a trajectory needs a waypoint");
  if (positions.size() != times.size())
    throw InvalidArgument(field(argument, "positions"), "has " + std::to_string(positions.size()) +
                                                            " entries, times has " + std::to_string(times.size()));
  if (!gripper_openings.empty() && gripper_openings.size() != times.size())
    throw InvalidArgument(field(argument, "gripper_openings"),
                          "has " + std::to_string(gripper_openings.size()) + " entries, times has " +
                              std::to_string(times.size()) + " (leave it empty for a constant opening)");
  for (std::size_t i = 0; i < times.size(); ++i) {
    const long index = static_cast<long>(i);
    if (!std::isfinite(times[i])) throw InvalidArgument(field(argument, "times", index), "is not finite");
    if (i == 0 && times[i] < 0.0)
      throw InvalidArgument(field(argument, "times", index), "is negative; times start at 0 or later");
    if (i > 0 && !(times[i] > times[i - 1]))
      throw InvalidArgument(field(argument, "times", index),
                            "is " + std::to_string(times[i]) + ", not greater than the previous time " +
                                std::to_string(times[i - 1]));
    if (positions[i].size() != dof)
      throw InvalidArgument(field(argument, "positions", index),
                            "has " + std::to_string(positions[i].size()) + " entries, expected " + std::to_string(dof));
    if (!positions[i].allFinite()) throw InvalidArgument(field(argument, "positions", index), "is not finite");
    if (!gripper_openings.empty() && !std::isfinite(gripper_openings[i]))
      throw InvalidArgument(field(argument, "gripper_openings", index), "is not finite");
  }
}

}  // namespace decant
