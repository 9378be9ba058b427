// `decant bench flow --cross-check` and `decant models calibrate-flow` (issue 20): the analytic
// flow model against the material as particles in the physics simulator.
//
// Every shipped source is filled to kFillFraction of its capacity with every shipped material and
// tilted on the rig (sim/tilt_run.hpp) at each angular speed, once with particles and once with the
// flow model on the same schedule. A source the physics world cannot build (a spout it refuses), or
// a fill its particles do not fit, is listed as unsupported with the reason, never dropped
// silently. The supported sources, sorted by name, alternate between the fit set (even places)
// and the held-out set (odd places). For each solid material, fitFlowCalibration
// (sim/flow_calibration_fit.hpp) fits its flow constants to its runs on the fit set; the errors
// on the held-out set are reported before (the uncalibrated model) and after (that fit). Liquids
// are compared and reported but not fitted: their particles (low-friction damped spheres,
// docs/physics_simulator.md) are the cruder of the two models, so the weir law is not bent to them.
//
// calibrate-flow makes the same runs over every supported source, fits every solid material on
// all of them and writes the constants to DIR/materials/NAME.yaml (its flow_calibration block).

#include "bench_common.hpp"
#include "benches.hpp"

#include "decant/core/error.hpp"
#include "decant/core/stopwatch.hpp"
#include "decant/core/units.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/model/model_library.hpp"
#include "decant/sim/flow_calibration_fit.hpp"
#include "decant/sim/physics_container.hpp"
#include "decant/sim/tilt_run.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <thread>

namespace decant::bench {
namespace {

constexpr double kFillFraction = 0.5;        ///< Ours: half the capacity (the lattice holds 70-75 %, particle_set.hpp).
constexpr double kMaxTiltDeg = 100.0;        ///< Ours: past horizontal, where a half-full cup of grains still keeps a wedge (below 90 deg + the angle of repose), so the total poured tells the models apart.
constexpr double kHoldSeconds = 2.0;         ///< Ours: the flow at the final tilt dies down (the avalanche time is 0.25 s).
constexpr double kOnsetToleranceDeg = 5.0;   ///< Issue 20's target.
constexpr double kTotalTolerance = 0.15;     ///< Issue 20's target (relative).
constexpr std::uint64_t kSeed = 1;           ///< Particle placement and the flow model's draws.

/// One rig case: a container, a material, a speed.
struct RigCase {
  std::string container, material;
  double speed_deg = 0.0;
  bool fit = false;  ///< In the fit set (else held out).
  TiltRunRequest request;
  TiltRunResult particles;
  std::string error;  ///< Why the particle run was refused (empty: it ran).
  double wall_seconds = 0.0;
};

/// The cases of `sources` x `materials` x speeds, and the sources refused with the reason.
struct RigPlan {
  std::vector<RigCase> cases;
  std::vector<std::pair<std::string, std::string>> unsupported;  ///< (container, reason)
  std::vector<std::string> fit_containers, held_out_containers;
};

RigPlan planCases(const ModelLibrary& library, const CrossCheckSettings& rig, bool split) {
  std::vector<std::string> sources, materials = library.materialNames();
  for (const ContainerModel& c : library.allContainers())
    if (c.role == ContainerRole::Source) sources.push_back(c.name);
  std::sort(sources.begin(), sources.end());
  std::vector<double> speeds = rig.speeds_deg;
  if (rig.quick) {
    sources = {"cup_wide", "mug"};
    materials = {"rice", "water"};
    speeds.resize(1);
  }
  RigPlan plan;
  std::vector<std::string> supported;
  for (const std::string& name : sources) {
    try {
      (void)containerShellShapes(library.container(name));
      supported.push_back(name);
    } catch (const InvalidArgument& e) {
      plan.unsupported.emplace_back(name, e.what());
    }
  }
  for (std::size_t i = 0; i < supported.size(); ++i) {
    const bool fit = !split || i % 2 == 0;
    (fit ? plan.fit_containers : plan.held_out_containers).push_back(supported[i]);
    const ContainerModel container = library.container(supported[i]);
    for (const std::string& m : materials) {
      const MaterialModel material = library.material(m);
      for (double speed : speeds) {
        RigCase c;
        c.container = supported[i];
        c.material = m;
        c.speed_deg = speed;
        c.fit = fit;
        c.request.container = container;
        c.request.material = material;
        c.request.fill_mass = kFillFraction * InnerVolume(container).capacity() * material.bulk_density;
        c.request.angular_speed = deg2rad(speed);
        c.request.max_tilt = deg2rad(kMaxTiltDeg);
        c.request.hold = kHoldSeconds;
        c.request.seed = kSeed;
        plan.cases.push_back(std::move(c));
      }
    }
  }
  return plan;
}

/// Runs every case's particles on `jobs` threads (each run alone on its thread, so the results do
/// not depend on jobs); a refused fill is recorded on its case.
void runParticles(std::vector<RigCase>& cases, const CrossCheckSettings& rig, std::ostream& progress) {
  TiltRigOptions options;
  options.particles.count = rig.quick ? std::min(rig.particles, 150) : rig.particles;
  std::atomic<std::size_t> next{0};
  std::mutex out_mutex;
  std::size_t done = 0;
  const auto worker = [&] {
    for (std::size_t i = next++; i < cases.size(); i = next++) {
      RigCase& c = cases[i];
      const Stopwatch clock;
      try {
        c.particles = particleTiltRun(c.request, options);
      } catch (const InvalidArgument& e) {
        c.error = e.what();
      }
      c.wall_seconds = clock.seconds();
      const std::lock_guard<std::mutex> lock(out_mutex);
      progress << "  [" << ++done << "/" << cases.size() << "] " << c.container << " " << c.material << " "
               << c.speed_deg << " deg/s: " << (c.error.empty() ? fixed(c.wall_seconds, 1) + " s" : c.error) << '\n'
               << std::flush;
    }
  };
  const int jobs = std::max(1, std::min<int>(rig.jobs, static_cast<int>(cases.size())));
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
}

/// The calibration runs of one material among the cases (those that ran, in `fit` or every set).
std::vector<CalibrationRun> runsOf(const std::vector<RigCase>& cases, const std::string& material, bool fit_only) {
  std::vector<CalibrationRun> runs;
  for (const RigCase& c : cases)
    if (c.material == material && c.error.empty() && (!fit_only || c.fit)) runs.push_back({c.request, c.particles});
  return runs;
}

/// One comparison row of the JSON.
Json errorRow(const RigCase& c, const TiltRunResult& model) {
  const TiltRunError e = compareTiltRuns(c.particles, model);
  Json row;
  row.set("container", c.container).set("material", c.material).set("speed_deg_s", c.speed_deg);
  row.set("onset_error_deg", rad2deg(e.onset_error)).setBool("onset_missing", e.onset_missing);
  row.set("total_error_rel", e.total_error_rel).set("curve_error_rel", e.curve_error_rel);
  row.set("particle_onset_deg", rad2deg(c.particles.onset_tilt)).set("model_onset_deg", rad2deg(model.onset_tilt));
  row.set("particle_total_g", 1000.0 * c.particles.total_poured).set("model_total_g", 1000.0 * model.total_poured);
  row.set("fill_g", 1000.0 * c.request.fill_mass);
  return row;
}

/// True when a comparison meets the targets: both onsets within 5 deg (or neither pours)
/// and the total within 15 %.
bool withinTargets(const TiltRunError& e) {
  const bool onset = !e.onset_missing && (std::isnan(e.onset_error) || std::abs(rad2deg(e.onset_error)) <= kOnsetToleranceDeg);
  return onset && std::abs(e.total_error_rel) <= kTotalTolerance;
}

Json rigJson(const CrossCheckSettings& rig, int particles) {
  Json j;
  j.set("speeds_deg_s", rig.quick ? std::vector<double>{rig.speeds_deg.front()} : rig.speeds_deg);
  j.set("particles", particles).set("fill_fraction", kFillFraction);
  j.set("max_tilt_deg", kMaxTiltDeg).set("hold_s", kHoldSeconds).set("seed", static_cast<long long>(kSeed));
  return j;
}

void checkRig(const CrossCheckSettings& rig) {
  require(!rig.speeds_deg.empty(), "--speeds", "needs at least one speed");
  for (double s : rig.speeds_deg)
    require(std::isfinite(s) && s > 0.0 && s <= 360.0, "--speeds", "each speed must lie in (0, 360] deg/s");
  require(rig.particles >= 10 && rig.particles <= 20000, "--particles", "must lie in 10..20000");
  require(rig.jobs >= 1 && rig.jobs <= 64, "--jobs", "must lie in 1..64");
}

}  // namespace

void addCrossCheckOptions(CLI::App& command, CrossCheckSettings& settings) {
  command.add_option("--speeds", settings.speeds_deg, "the rig's angular speeds [deg/s] (default 20 40)")
      ->type_name("DEG_S ...")
      ->expected(1, 8);
  command.add_option("--particles", settings.particles, "particles per run (default 600)")->type_name("N");
  command.add_option("--jobs", settings.jobs, "particle runs in parallel, one thread each (default 2)")->type_name("N");
  command.add_option("--dir", settings.dir, "the models directory (default: $DECANT_MODEL_DIR, else the shipped models)")
      ->type_name("DIR");
}

int runFlowCrossCheck(const FlowBenchSettings& settings, std::ostream& out) {
  const CrossCheckSettings& rig = settings.rig;
  checkRig(rig);
  const Stopwatch wall;
  const ModelLibrary library(rig.dir);
  RigPlan plan = planCases(library, rig, true);
  out << "flow cross-check: " << plan.cases.size() << " particle runs\n";
  runParticles(plan.cases, rig, out);
  const double particle_wall = wall.seconds();

  std::vector<Json> before, after, refused, unsupported;
  for (const auto& [name, reason] : plan.unsupported) {
    Json u;
    u.set("container", name).set("reason", reason);
    unsupported.push_back(u);
  }
  std::map<std::string, Json> calibrations;
  std::map<std::string, std::pair<long, long>> within;        // material -> (before, after) held-out runs within targets
  std::map<std::string, long> held_out_runs;
  std::map<std::string, std::pair<double, double>> worst_onset, worst_total;  // material -> (before, after) max |error|
  double particle_seconds = 0.0, run_wall = 0.0;
  FlowModelParameters raw;
  raw.use_calibration = false;
  std::vector<std::string> materials;
  for (const RigCase& c : plan.cases)
    if (std::find(materials.begin(), materials.end(), c.material) == materials.end()) materials.push_back(c.material);
  for (const std::string& name : materials) {
    const MaterialModel material = library.material(name);
    const bool solid = material.kind != MaterialKind::Liquid;
    MaterialModel fitted = material;
    fitted.flow_calibration = {};
    Json cal;
    const std::vector<CalibrationRun> fit_runs = runsOf(plan.cases, name, true);
    if (solid && !fit_runs.empty()) {
      const FlowFitResult fit = fitFlowCalibration(fit_runs, material);
      fitted.flow_calibration = fit.calibration;
      cal.set("static_repose_deg", rad2deg(*fit.calibration.static_repose));
      cal.set("repose_drop_deg", rad2deg(*fit.calibration.repose_drop));
      cal.set("discharge_scale", *fit.calibration.discharge_scale);
      cal.set("fit_cost_before", fit.cost_before).set("fit_cost_after", fit.cost_after);
      cal.set("fit_runs", static_cast<long>(fit_runs.size())).set("evaluations", fit.evaluations);
    }
    cal.setBool("calibrated", solid && !fit_runs.empty());
    calibrations[name] = cal;
    FlowModelParameters with_fit;
    with_fit.use_calibration = true;
    for (const RigCase& c : plan.cases) {
      if (c.material != name) continue;
      if (!c.error.empty()) {
        Json r;
        r.set("container", c.container).set("material", c.material).set("speed_deg_s", c.speed_deg).set("reason", c.error);
        refused.push_back(r);
        continue;
      }
      particle_seconds += c.particles.simulated_seconds * c.particles.particles;
      run_wall += c.wall_seconds;
      if (c.fit) continue;
      const TiltRunResult plain = modelTiltRun(c.request, raw);
      TiltRunRequest request = c.request;
      request.material = fitted;
      const TiltRunResult calibrated = modelTiltRun(request, with_fit);
      before.push_back(errorRow(c, plain));
      after.push_back(errorRow(c, calibrated));
      const TiltRunError eb = compareTiltRuns(c.particles, plain), ea = compareTiltRuns(c.particles, calibrated);
      ++held_out_runs[name];
      within[name].first += withinTargets(eb);
      within[name].second += withinTargets(ea);
      const auto worst = [](double& w, double v) { if (std::isfinite(v)) w = std::max(w, std::abs(v)); };
      worst(worst_onset[name].first, rad2deg(eb.onset_error));
      worst(worst_onset[name].second, rad2deg(ea.onset_error));
      worst(worst_total[name].first, eb.total_error_rel);
      worst(worst_total[name].second, ea.total_error_rel);
    }
  }

  // Summary per material and the target: every granular (solid) material within both tolerances
  // on every held-out run after calibration.
  std::vector<Json> summary;
  std::vector<std::vector<std::string>> rows;
  bool targets_met = true;
  for (const std::string& name : materials) {
    const bool solid = library.material(name).kind != MaterialKind::Liquid;
    const long n = held_out_runs[name];
    Json s;
    s.set("material", name).setBool("solid", solid).set("held_out_runs", n);
    s.set("within_targets_before", within[name].first).set("within_targets_after", within[name].second);
    s.set("max_abs_onset_error_deg_before", worst_onset[name].first).set("max_abs_onset_error_deg_after", worst_onset[name].second);
    s.set("max_abs_total_error_rel_before", worst_total[name].first).set("max_abs_total_error_rel_after", worst_total[name].second);
    s.set("calibration", calibrations[name]);
    summary.push_back(s);
    if (solid && (n == 0 || within[name].second < n)) targets_met = false;
    rows.push_back({name, std::to_string(n), std::to_string(within[name].first), std::to_string(within[name].second),
                    fixed(worst_onset[name].first, 1), fixed(worst_onset[name].second, 1),
                    fixed(worst_total[name].first, 2), fixed(worst_total[name].second, 2)});
  }
  out << "\nheld-out containers:";
  for (const std::string& c : plan.held_out_containers) out << ' ' << c;
  out << "\nper material, held-out runs within 5 deg and 15 % (before, after the fit), worst errors\n";
  printTable(out, {"material", "runs", "ok before", "ok after", "onset before", "onset after", "total before", "total after"}, rows);

  Json cross;
  cross.set("rig", rigJson(rig, plan.cases.empty() ? 0 : (rig.quick ? std::min(rig.particles, 150) : rig.particles)));
  Json sets;
  {
    std::vector<Json> f, h;
    for (const std::string& c : plan.fit_containers) f.push_back(Json().set("name", c));
    for (const std::string& c : plan.held_out_containers) h.push_back(Json().set("name", c));
    sets.set("fit", f).set("held_out", h);
  }
  cross.set("containers", sets);
  cross.set("unsupported", unsupported).set("refused_runs", refused);
  cross.set("before_calibration", before).set("held_out", after);
  cross.set("materials", summary);
  cross.setBool("targets_met", targets_met);
  cross.set("particle_runs", static_cast<long>(plan.cases.size()));
  cross.set("particle_seconds_per_wall_second", run_wall > 0.0 ? particle_seconds / run_wall : 0.0);
  cross.set("particle_wall_seconds", particle_wall);
  Json json;
  json.set("cross_check", cross).set("wall_seconds", wall.seconds());
  out << json.dump() << '\n';
  if (!settings.json.empty()) writeJsonFile(settings.json, json);
  return 0;
}

int runCalibrateFlow(const CalibrateFlowSettings& settings, std::ostream& out) {
  const CrossCheckSettings& rig = settings.rig;
  checkRig(rig);
  const ModelLibrary library(rig.dir);
  RigPlan plan = planCases(library, rig, false);
  out << "calibrate-flow: " << plan.cases.size() << " particle runs in " << library.directory() << '\n';
  for (const auto& [name, reason] : plan.unsupported) out << "  not used: " << name << ": " << reason << '\n';
  runParticles(plan.cases, rig, out);
  std::vector<std::string> done;
  for (const std::string& name : library.materialNames()) {
    const MaterialModel material = library.material(name);
    if (material.kind == MaterialKind::Liquid) {
      out << name << ": a liquid, not calibrated (docs/physics_simulator.md)\n";
      continue;
    }
    const std::vector<CalibrationRun> runs = runsOf(plan.cases, name, false);
    if (runs.empty()) continue;
    const FlowFitResult fit = fitFlowCalibration(runs, material);
    const FlowCalibration& c = fit.calibration;
    out << name << ": static repose " << fixed(rad2deg(*c.static_repose), 2) << " deg, drop " << fixed(rad2deg(*c.repose_drop), 2)
        << " deg, discharge x" << fixed(*c.discharge_scale, 3) << " (cost " << fixed(fit.cost_before, 3) << " -> "
        << fixed(fit.cost_after, 3) << ", " << runs.size() << " runs)\n";
    if (settings.write) {
      const std::string note = "decant models calibrate-flow: " + std::to_string(runs.size()) + " tilting runs of " +
                               std::to_string(rig.quick ? std::min(rig.particles, 150) : rig.particles) + " particles";
      writeFlowCalibration(material.source_file, c, note);
      done.push_back(material.source_file);
    }
  }
  for (const std::string& path : done) out << "wrote " << path << '\n';
  if (!settings.write) out << "(not written: add --write)\n";
  return 0;
}

}  // namespace decant::bench
