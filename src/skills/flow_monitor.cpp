#include "decant/skills/flow_monitor.hpp"

#include "decant/core/error.hpp"

#include <cmath>
#include <limits>

namespace decant {

namespace {

/// A detector decides only once its window is covered to this fraction (fewer readings are noisier).
constexpr double kWindowCoverage = 0.9;

}  // namespace

FlowMonitor::FlowMonitor(RobotInterface& robot, double capacity_mass, FlowMonitorParameters parameters)
    : robot_(robot), capacity_mass_(capacity_mass), parameters_(parameters) {
  requirePositive(capacity_mass, "capacity_mass");
  requirePositive(parameters.short_window, "parameters.short_window");
  requirePositive(parameters.short_threshold, "parameters.short_threshold");
  requirePositive(parameters.long_window, "parameters.long_window");
  requirePositive(parameters.long_threshold, "parameters.long_threshold");
  reset();
}

void FlowMonitor::reset() {
  readings_.clear();
  sampled_ = false;
  flow_now_ = false;
  any_flow_ = false;
  last_flow_time_ = -std::numeric_limits<double>::infinity();
  start_time_ = robot_.time();
  start_amount_ = robot_.pouredAmount();
}

double FlowMonitor::windowMean(double window) const {
  if (readings_.empty()) return 0.0;
  const double now = readings_.back().time;
  // The window must reach back (almost) to its start, or a few noisy readings would decide.
  if (now - readings_.front().time < kWindowCoverage * window - 1e-9) return 0.0;
  double sum = 0.0;
  int count = 0;
  for (auto it = readings_.rbegin(); it != readings_.rend() && it->time > now - window + 1e-9; ++it) {
    sum += it->rate;
    ++count;
  }
  return count ? sum / count : 0.0;
}

void FlowMonitor::sample() {
  const double now = robot_.time();
  if (sampled_ && now <= last_sample_time_) return;
  sampled_ = true;
  last_sample_time_ = now;
  readings_.push_back({now, robot_.flowRate()});
  const double keep = std::max(parameters_.long_window, parameters_.short_window) + 0.1;
  while (!readings_.empty() && readings_.front().time < now - keep) readings_.pop_front();
  flow_now_ = windowMean(parameters_.short_window) > parameters_.short_threshold ||
              windowMean(parameters_.long_window) > parameters_.long_threshold;
  if (flow_now_) {
    last_flow_time_ = now;
    any_flow_ = true;
  }
}

bool FlowMonitor::flow() {
  sample();
  return flow_now_;
}

bool FlowMonitor::noflowin(double dt) { return noflowin(dt, start_time_); }

bool FlowMonitor::noflowin(double dt, double since) {
  sample();
  const double reference = any_flow_ ? std::max(last_flow_time_, since) : since;
  return robot_.time() - reference >= dt - 1e-9;
}

double FlowMonitor::observedFlow() {
  sample();
  return windowMean(parameters_.short_window);
}

double FlowMonitor::lastFlowTime() {
  sample();
  return last_flow_time_;
}

double FlowMonitor::amount() {
  sample();
  return robot_.pouredAmount();
}

double FlowMonitor::poured() { return amount() - start_amount_; }

double FlowMonitor::elapsed() const { return robot_.time() - start_time_; }

double FlowMonitor::score(double amount, double seconds) const {
  if (!(seconds > 0.0)) return 0.0;
  return 100.0 * (amount / capacity_mass_) / seconds;
}

}  // namespace decant
