// The tilting rig (tilt_run.hpp): one schedule, run with particles or with the flow model.

#include "decant/sim/tilt_run.hpp"

#include "decant/core/error.hpp"
#include "decant/core/units.hpp"
#include "decant/sim/particle_set.hpp"
#include "decant/sim/physics_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace decant {

namespace {

void validate(const TiltRunRequest& r) {
  require(std::isfinite(r.fill_mass) && r.fill_mass > 0.0, "request.fill_mass", "must be finite and positive");
  require(std::isfinite(r.angular_speed) && r.angular_speed > 0.0, "request.angular_speed", "must be finite and positive");
  require(std::isfinite(r.max_tilt) && r.max_tilt > 0.0 && r.max_tilt <= kPi, "request.max_tilt", "must lie in (0, pi]");
  require(std::isfinite(r.settle) && r.settle >= 0.0, "request.settle", "must be finite and non-negative");
  require(std::isfinite(r.hold) && r.hold >= 0.0, "request.hold", "must be finite and non-negative");
  require(std::isfinite(r.sample_period) && r.sample_period > 0.0, "request.sample_period", "must be finite and positive");
  require(std::isfinite(r.onset_fraction) && r.onset_fraction > 0.0 && r.onset_fraction < 1.0, "request.onset_fraction",
          "must lie in (0, 1)");
  require(!r.container.mouth.empty(), "request.container", "'" + r.container.name + "' has no mouth");
}

/// Runs the schedule in steps of `time_step` (stepTo(t) advances to time t), sampling poured()
/// every sample_period, and derives onset and total.
template <typename StepTo, typename Poured>
TiltRunResult runSchedule(const TiltRunRequest& request, double time_step, StepTo&& stepTo, Poured&& poured) {
  TiltRunResult out;
  out.fill_mass = request.fill_mass;
  out.threshold = request.onset_fraction * request.fill_mass;
  out.onset_tilt = std::numeric_limits<double>::quiet_NaN();
  out.simulated_seconds = tiltRunDuration(request);
  const long samples = static_cast<long>(std::ceil(out.simulated_seconds / request.sample_period - 1e-9));
  double t = 0.0;
  for (long k = 0; k <= samples; ++k) {
    const double sample_time = std::min(static_cast<double>(k) * request.sample_period, out.simulated_seconds);
    // Whole steps up to the sample time (the last one may end a fraction of a step late).
    while (t + 1e-12 < sample_time) {
      t += time_step;
      stepTo(t);
    }
    TiltSample s;
    s.time = sample_time;
    s.tilt = tiltAt(request, sample_time);
    s.poured = poured();
    if (std::isnan(out.onset_tilt) && s.poured >= out.threshold) out.onset_tilt = s.tilt;
    out.curve.push_back(s);
  }
  out.total_poured = out.curve.back().poured;
  return out;
}

}  // namespace

double tiltAt(const TiltRunRequest& request, double t) {
  const double ramp = t - request.settle;
  if (ramp <= 0.0) return 0.0;
  return std::min(request.max_tilt, request.angular_speed * ramp);
}

double tiltRunDuration(const TiltRunRequest& request) {
  return request.settle + request.max_tilt / request.angular_speed + request.hold;
}

TiltRunResult particleTiltRun(const TiltRunRequest& request, const TiltRigOptions& options) {
  validate(request);
  const ContainerModel& c = request.container;
  // The pivot: the mouth's farthest +x point at the inner top (header comment).
  Vec3 pivot = c.mouth.front();
  for (const Vec3& m : c.mouth)
    if (m.x() > pivot.x()) pivot = m;
  pivot.z() = c.inner.bottom + c.inner.height;
  const Vec3 pivot_world(0.0, 0.0, 1.0);
  const auto poseAt = [&](double tilt) {
    Pose pose = Pose::Identity();
    pose.linear() = Eigen::AngleAxisd(tilt, Vec3::UnitY()).toRotationMatrix();
    pose.translation() = pivot_world - pose.linear() * pivot;
    return pose;
  };
  PhysicsWorld world(particleWorldOptions());
  const int body = addContainerBody(world, "source", c, poseAt(0.0), ContainerBodyKind::Kinematic, options.container);
  ParticleSet particles(world, body, c, request.material, request.fill_mass, request.seed, options.particles);
  const double dt = world.options().time_step;
  TiltRunResult out = runSchedule(
      request, dt,
      [&](double t) {
        world.moveKinematicBody(body, poseAt(tiltAt(request, t)));
        particles.step();
      },
      [&] { return particles.massOutside(body, c); });
  out.particles = particles.count();
  return out;
}

TiltRunResult modelTiltRun(const TiltRunRequest& request, const FlowModelParameters& parameters, double time_step) {
  validate(request);
  require(std::isfinite(time_step) && time_step > 0.0 && time_step <= 0.1, "time_step", "must lie in (0, 0.1] s");
  FlowModel model(request.container, request.material, request.fill_mass, request.seed, parameters);
  return runSchedule(
      request, time_step, [&](double t) { model.advance(tiltAt(request, t), time_step); },
      [&] { return model.totalOutflow(); });
}

TiltRunError compareTiltRuns(const TiltRunResult& particles, const TiltRunResult& model) {
  require(particles.curve.size() == model.curve.size(), "model", "the runs do not share their sample times");
  TiltRunError e;
  const bool p = !std::isnan(particles.onset_tilt), m = !std::isnan(model.onset_tilt);
  e.onset_error = p && m ? model.onset_tilt - particles.onset_tilt : std::numeric_limits<double>::quiet_NaN();
  e.onset_missing = p != m;
  const double fill = particles.fill_mass;
  e.total_error_rel = (model.total_poured - particles.total_poured) / std::max(particles.total_poured, 0.05 * fill);
  double sum = 0.0;
  for (std::size_t k = 0; k < particles.curve.size(); ++k) {
    require(std::abs(particles.curve[k].time - model.curve[k].time) < 1e-9, "model",
            "the runs do not share their sample times");
    const double d = (model.curve[k].poured - particles.curve[k].poured) / fill;
    sum += d * d;
  }
  e.curve_error_rel = particles.curve.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(particles.curve.size()));
  return e;
}

}  // namespace decant
