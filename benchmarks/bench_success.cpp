// `decant bench success`: the whole pouring procedure (seed 001 §5.3, Fig. 7) on random scenes in
// the simulator, like seed 001 §8.2.1 / Table 3, judged from the simulator's truth in a world that
// differs from what the robot is told (issue 19).
//
// Scenes (per robot, on its default scene's table; every draw from one seeded stream, all drawn
// before anything runs; success_scenes.hpp):
// - sources: every graspable source of models/ or of --models DIR (a cylinder within the gripper's
//   range and a level grasp that keeps the seed's mouth margin above the fingers;
//   SituationGenerator; the others are listed in the JSON with why, and a run with none refuses
//   naming each); the feasible scenes take the sources in turn, and so do the infeasible ones, so
//   every source is in feasible scenes;
// - receivers: every receiver, uniform; those shallower than kMinReceiverDepth (the plate, the
//   bread) are spread onto (seed 001 §5.4), the others poured into;
// - poses: source and receiver each uniform over the table top (kept edge_margin inside its edge)
//   where the arm reaches the container's mid-height and raised_height above the table with a
//   horizontal approach away from its base (IK, SceneDistribution), yaws uniform, the two at least
//   kMinGap apart; nothing is redrawn for the pouring geometry (a tall bottle over a low receiver
//   is the planners' problem);
// - obstacles: uniform 0-4 per scene, each the scene's own obstacle (the cereal box), a box or a
//   cylinder (sides 4-15 cm, heights 5-30 cm) standing anywhere on the table at least 3 cm from
//   both containers; the robot's start state is free;
// - material: uniform over every shipped material whose grains are narrower than the source's
//   opening (jam-prone solids, the cohesive powder and the viscous sauce included); a material
//   whose grains cannot pass the opening at all is not drawn for that source;
// - fill: the robot is told uniform kFillLow-kFillHigh of the source's capacity; the target is
//   uniform kTargetLow-kTargetHigh of the receiver's capacity, at most kTargetOfFill of the fill;
// - every kInfeasibleEvery-th scene is infeasible by construction, labelled before anything runs,
//   the classes taken in turn (infeasibleClasses()): the source out of reach (kBeyondReach further
//   from the base), the receiver enclosed by obstacles up to beyond every pouring height, the
//   receiver's mouth a pinhole narrower than any stream, the source widened beyond the gripper.
//
// The world unlike the belief (world_perturbation.hpp): the simulator runs a truth drawn from what
// the robot is told: poses (5 mm, 2 deg), dimensions (+-2 mm), the fill (+-25 %), the material
// (+-30 %), the flow constants (+-30 %), a scale bias (+-10 g) and a 0.2 s scale lag. The robot
// is told the nominal fill (known_fill) and has no held-mass sensor (the shipped parallel grippers
// carry no fingertip sensors), so what it holds it knows only from that and the flow; it knows its
// scale's time constant (0.2 s, as a datasheet gives it; FlowSkillParameters::sensor_lag) and the
// spreads of its fill and material estimates (+-25 %, +-30 %: the onset controller slows from the
// earliest onset they allow; OnsetParameters::mass_uncertainty, friction_uncertainty). With
// --oracle the robot is told the truth (the same truth as without it, so the cost of not knowing
// is the difference of the two rates).
//
// Success, from the simulator's truth: the mass in the receiver (landed or still falling into it)
// within max(kToleranceMass, kToleranceShare x target) of the target, spill at most kSpillLimit x
// target, no collision, the source never dropped and back upright within kPlaceTolerance of where
// it stood (plus the re-grasp's largest move per re-grasp: the procedure puts a re-grasped source
// back where the re-grasp put it). The robot's own belief (its sensor's poured amount) is reported beside the truth.
// Accuracy is over the feasible scenes whose flow control ran. With --episodes E > 1 the same
// scenes are replayed with the experience store (a real SQLite file) and its poison kept, and the
// skill-selection state per (container, material) carried over; each trial's simulator and planner
// draws are the same in every episode, so an episode differs from the last only by what the robot
// learnt; regressions (solved in episode e - 1, failed in e) are counted beside repairs.
//
// --sim physics (issue 20) runs the same scenes, the same truth and the same criterion in the
// physics simulator (PhysicsRobot: the arm under its drives' limits, the grip by friction, the
// material as particles; docs/physics_simulator.md) instead of the kinematic one. There the flow
// constants of the truth play no part (the particles flow as they do); the truth's material,
// fill, poses, scale bias and lag do. A scene the physics simulator cannot build (a spouted
// source, a fill beyond what its particle lattice holds) is not run: it is counted in
// `physics_unsupported` with why, and left out of the rate, which says over how many scenes it is.

#include "bench_common.hpp"
#include "benches.hpp"
#include "option_checks.hpp"
#include "situation_generator.hpp"
#include "success_scenes.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/core/statistics.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/learners/skill_selection.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/model/model_library.hpp"
#include "decant/planners/planner_context.hpp"
#include "decant/planners/regrasp_parameters.hpp"
#include "decant/sim/physics_robot.hpp"
#include "decant/sim/simulated_robot.hpp"
#include "decant/sim/world_perturbation.hpp"
#include "decant/skills/pouring_procedure.hpp"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace decant::bench {
namespace {

constexpr long kDefaultTrials = 200;
constexpr long kQuickTrials = 20;
constexpr double kToleranceMass = 0.005;  ///< Success: within this of the target [kg] (issue 19 §1: 5 g) ...
constexpr double kToleranceShare = 0.10;  ///< ... or this share of the target, whichever is larger (issue 19 §1: 10 %).
constexpr double kSpillLimit = 0.05;      ///< Success: true spill at most this share of the target (issue 19 §1: 5 %).
constexpr double kPlaceTolerance = 0.03;  ///< Ours: the source back within this of where it stood, horizontally [m] ...
/// ... plus, per re-grasp (which puts the source down elsewhere and the procedure then puts it back
/// there), the re-grasp's largest move (RegraspParameters::max_shift in x and in y) [m].
const double kRegraspPlaceShift = std::sqrt(2.0) * RegraspParameters{}.max_shift;
constexpr double kUprightTolerance = 0.1; ///< Ours: and upright within this [rad] (the simulator's standing test).
constexpr double kFillLow = 0.3;          ///< Told fill as a share of the source's inner capacity, lowest.
constexpr double kFillHigh = 0.6;         ///< ... highest.
constexpr double kTargetLow = 0.1;        ///< Target as a share of the receiver's capacity, lowest.
constexpr double kTargetHigh = 0.3;       ///< ... highest.
constexpr double kTargetOfFill = 0.5;     ///< The target is at most this share of the told fill.
constexpr double kMaxFlowDuration = 120.0;///< t_max of flow control [s]: two minutes, time for a trickle through a small opening.
constexpr std::uint64_t kTrialStreams = 0x747269616cULL; ///< Child id of the trials' streams.
constexpr double kMinReceiverDepth = 0.03;///< Receivers at least this deep are poured into [m]; shallower ones spread onto.

/// One scene of the run: what the robot is told and the simulator's truth.
struct Scene {
  Situation told;             ///< What the robot perceives.
  MaterialModel material;     ///< What the robot is told it holds.
  double fill = 0.0;          ///< The fill the robot is told [kg].
  double target = 0.0;        ///< [kg].
  bool spreading = false;     ///< Spread onto the receiver rather than pour into it.
  bool feasible = true;
  std::string infeasible_class;  ///< One of infeasibleClasses() when not feasible.
  TrueWorld truth;            ///< What the simulator runs.
};

/// A trial's outcome, judged from the truth.
struct Outcome {
  bool success = false;
  std::string failure;        ///< Failure class ("" on success).
  bool poured = false;        ///< Flow control ran (the accuracy counts it).
  double truth_poured = 0.0;  ///< True mass in the receiver at the end [kg].
  double belief_poured = 0.0; ///< What the robot's sensor said it poured [kg].
  double spilled = 0.0;       ///< [kg].
  std::string collision;      ///< The first colliding pair ("a / b"), when a motion collided.
};

/// Per-state totals of one episode (a row of seed 001 Table 3).
struct StateRow {
  long executions = 0, failures = 0;
  double seconds = 0.0, plan_ms = 0.0;
};

/// A count of scenes and their successes.
struct Tally {
  long scenes = 0, successes = 0;
};

/// Materials whose grains can pass `source`'s opening (every liquid).
std::vector<MaterialModel> passing(const ModelLibrary& library, const ContainerModel& source) {
  std::vector<MaterialModel> out;
  for (const std::string& name : library.materialNames()) {
    const MaterialModel m = library.material(name);
    if (m.kind == MaterialKind::Liquid || m.grain_diameter < source.inner.mouth_opening) out.push_back(m);
  }
  return out;
}

void progress(long done, long total, long successes) {
  if (!isatty(fileno(stderr))) return;
  constexpr int kWidth = 40;
  const int filled = static_cast<int>(kWidth * done / std::max(1L, total));
  std::fprintf(stderr, "\r[%s%s] %ld/%ld  successes %ld", std::string(filled, '=').c_str(),
               std::string(kWidth - filled, ' ').c_str(), done, total, successes);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

/// The trace's rows for the procedure's own states (not flow control's inner states); a flow
/// control that ended without the target counts as a failure of its state, as a failed motion does.
void addTrace(std::map<std::string, StateRow>& rows, std::vector<std::string>& order, const PouringResult& result) {
  const Trace& trace = result.trace;
  for (const TraceEntry& e : trace.entries()) {
    std::string key;
    if (e.machine == "pouring") key = e.state;
    else if (e.machine == "pouring/preparation" || e.machine == "pouring/post_proc") key = e.state;
    else continue;
    if (key == "preparation" || key == "post_proc") continue;  // the sums of their children
    if (!rows.count(key)) order.push_back(key);
    StateRow& row = rows[key];
    ++row.executions;
    row.failures += e.failed || (key == "flow_ctrl" && result.failure == PouringFailure::FlowControl);
    row.seconds += e.duration();
    row.plan_ms += e.plan_ms;
  }
}

/// The allowed error of a pour of `target` [kg].
double tolerance(double target) { return std::max(kToleranceMass, kToleranceShare * target); }

/// Draws every scene of the run (the distribution at the top of this file).
std::vector<Scene> drawScenes(const ModelLibrary& library, SituationGenerator& generator, const SceneModel& scene,
                              const KinematicModel& model, std::uint64_t seed, long trials, bool oracle) {
  SuccessScenes placer(library, scene, model, generator);
  RandomStream& random = generator.random();
  RandomStream truths = RandomStream(seed).child(0x7275746855ULL);  // the truth's own stream
  const std::vector<ContainerModel>& sources = generator.sources();
  const std::vector<ContainerModel>& receivers = generator.receivers();
  const std::vector<std::string>& classes = infeasibleClasses();
  std::vector<Scene> scenes;
  std::size_t feasible_drawn = 0, infeasible_drawn = 0;
  for (long i = 0; i < trials; ++i) {
    // The feasible scenes take the sources in turn, and so do the infeasible ones, each on a count
    // of its own: every source is in feasible scenes whatever the number of sources.
    const bool feasible = i % kInfeasibleEvery != kInfeasibleEvery - 1;
    const std::size_t turn = feasible ? feasible_drawn++ : infeasible_drawn++;
    const ContainerModel& source = sources[turn % sources.size()];
    const ContainerModel& receiver = receivers[random.uniformIndex(receivers.size())];
    Scene sc;
    sc.told = placer.draw(source, receiver, random);
    sc.spreading = receiver.inner.height < kMinReceiverDepth;
    const std::vector<MaterialModel> materials = passing(library, source);
    if (materials.empty()) throw Error("bench success: no material passes the opening of " + source.name);
    sc.material = materials[random.uniformIndex(materials.size())];
    const double source_capacity = InnerVolume(source).capacity() * sc.material.bulk_density;
    const double receiver_capacity = InnerVolume(receiver).capacity() * sc.material.bulk_density;
    sc.fill = random.uniform(kFillLow, kFillHigh) * source_capacity;
    sc.target = std::min(random.uniform(kTargetLow, kTargetHigh) * receiver_capacity, kTargetOfFill * sc.fill);
    sc.feasible = feasible;
    if (!sc.feasible) {
      sc.infeasible_class = classes[static_cast<std::size_t>(i / kInfeasibleEvery) % classes.size()];
      placer.makeInfeasible(sc.told, sc.infeasible_class);
    }
    RandomStream trial = truths.child(static_cast<std::uint64_t>(i));
    sc.truth = perturbWorld(sc.told, sc.material, sc.fill, FlowModelParameters{}, PerturbationParameters{}, trial);
    if (oracle) {  // the robot is told the truth
      sc.told = sc.truth.situation;
      sc.material = sc.truth.material;
      sc.fill = sc.truth.fill;
    }
    scenes.push_back(std::move(sc));
  }
  return scenes;
}

/// Which simulator runs the trials.
enum class SimKind { Kinematic, Physics };

/// Judges a finished trial from the simulator's truth (either simulator).
template <class Robot>
Outcome judge(const Scene& sc, const Robot& robot, const PouringResult& result) {
  const SimulatedTruth truth = robot.truth();
  Outcome o;
  o.poured = result.flow.duration > 0.0;
  o.truth_poured = truth.in_receiver + truth.in_flight;
  o.belief_poured = result.poured;
  o.spilled = truth.spilled;
  if (truth.collided) o.collision = truth.collision_a + " / " + truth.collision_b;
  const Pose start = sc.truth.situation.source_pose;
  const Pose end = robot.sourcePose();
  const double moved = (end.translation() - start.translation()).head<2>().norm();
  const double tilt = std::acos(std::clamp(end.linear().col(2).z(), -1.0, 1.0));
  const double place_tolerance = kPlaceTolerance + result.regrasps * kRegraspPlaceShift;
  const bool returned = !robot.holding() && !truth.slipped && moved <= place_tolerance && tilt <= kUprightTolerance;
  const double error = o.truth_poured - sc.target;
  const bool over = error > tolerance(sc.target), under = error < -tolerance(sc.target);
  const bool spilled = truth.spilled > kSpillLimit * sc.target;
  o.success = !over && !under && !spilled && !truth.collided && returned;
  if (o.success) return o;
  if (!sc.feasible) o.failure = "infeasible_scene";
  else if (truth.collided) o.failure = "execution_collision";
  else if (truth.slipped) o.failure = "dropped";
  else if (result.failure == PouringFailure::Planning) o.failure = "planning";
  else if (result.failure == PouringFailure::FlowControl) o.failure = "flow_timeout";
  else if (over) o.failure = "overshoot";
  else if (under) o.failure = "undershoot";
  else if (spilled) o.failure = "spill";
  else if (!returned) o.failure = "not_returned";
  else o.failure = "execution";
  return o;
}

/// Runs the procedure on `robot` with what the robot is told.
PouringResult runProcedure(RobotInterface& robot, const Scene& sc, PlannerContext& context, ExperienceStore& store,
                           SkillSelector& selector, std::uint64_t seed) {
  PouringRequest request;
  request.target_amount = sc.target;
  request.max_flow_duration = kMaxFlowDuration;
  request.material = sc.material;
  request.known_fill = sc.fill;
  request.spreading = sc.spreading;
  request.store = &store;
  request.selector = &selector;
  request.seed = seed;
  PouringParameters parameters;
  const PerturbationParameters spreads;
  parameters.flow.sensor_lag = spreads.scale_lag;  // the scale's datasheet lag, as a real robot knows it
  // How far the told fill and material may be off, as the robot's error model knows it.
  parameters.flow.onset.mass_uncertainty = spreads.fill;
  parameters.flow.onset.friction_uncertainty = spreads.material;
  PouringProcedure procedure(robot, context, sc.told, request, parameters);
  return procedure.run();
}

/// The physics simulator's settings for a scene's truth: its scale, `particles` per fill.
PhysicsRobotOptions physicsOptions(const Scene& sc, std::uint64_t seed, int particles) {
  PhysicsRobotOptions options;
  options.seed = seed;
  options.scale_bias = sc.truth.scale_bias;
  options.scale_lag = sc.truth.scale_lag;
  options.held_mass_sensor = false;  // the shipped parallel grippers carry no fingertip sensors
  options.particles.count = particles;
  return options;
}

/// Runs one trial in the chosen simulator and judges it from the truth; `unsupported` gets why
/// the physics simulator could not build the scene (the trial then does not run).
Outcome runTrial(const Scene& sc, const std::shared_ptr<KinematicModel>& model, PlannerContext& context,
                 ExperienceStore& store, SkillSelector& selector, std::uint64_t seed, SimKind sim, int particles,
                 PouringResult& result, std::string& unsupported) {
  if (sim == SimKind::Physics) {
    const PhysicsRobotOptions options = physicsOptions(sc, seed, particles);
    std::unique_ptr<PhysicsRobot> robot;
    try {
      robot = std::make_unique<PhysicsRobot>(model, sc.truth.situation, sc.truth.material, sc.truth.fill, options);
    } catch (const InvalidArgument& e) {
      unsupported = e.what();
      return Outcome{};
    }
    result = runProcedure(*robot, sc, context, store, selector, seed);
    return judge(sc, *robot, result);
  }
  SimulatedRobotOptions options;
  options.seed = seed;
  options.flow = sc.truth.flow;
  options.scale_bias = sc.truth.scale_bias;
  options.scale_lag = sc.truth.scale_lag;
  options.held_mass_sensor = false;  // the shipped parallel grippers carry no fingertip sensors
  SimulatedRobot robot(model, sc.truth.situation, sc.truth.material, sc.truth.fill, options);
  result = runProcedure(robot, sc, context, store, selector, seed);
  return judge(sc, robot, result);
}

/// Mean of |x| over values.
double meanAbs(const std::vector<double>& values) {
  std::vector<double> a;
  for (double v : values) a.push_back(std::abs(v));
  return mean(a);
}

/// Nearest-rank p90 of |x| over values.
double p90Abs(const std::vector<double>& values) {
  std::vector<double> a;
  for (double v : values) a.push_back(std::abs(v));
  return nearestRankQuantile(a, 0.9);
}

/// {name: {"scenes": n, successes_key: k}} of the tallies.
Json tallies(const std::map<std::string, Tally>& by, const char* successes_key = "successes") {
  Json json;
  for (const auto& [name, t] : by) {
    Json row;
    row.set("scenes", t.scenes);
    row.set(successes_key, t.successes);
    json.set(name, row);
  }
  return json;
}

}  // namespace

CLI::App* addSuccessBench(CLI::App& bench, SuccessBenchSettings& settings) {
  CLI::App* success = bench.add_subcommand(
      "success", "the whole pouring procedure on random simulated scenes, judged from the simulator's truth (seed 001 Table 3)");
  addRobotOption(*success, settings.robot, "a shipped robot; its default scene's table is the base scene");
  addModelsOption(*success, settings.models);
  addCountOption(*success, "--trials", "N", settings.trials, "random scenes, a tenth of them infeasible", kDefaultTrials,
                 kQuickTrials);
  success->add_option("--episodes", settings.episodes, "passes over the same scenes, the experience store and its poison kept (default " +
                          std::to_string(settings.episodes) + ")")
      ->type_name("E")->transform(cli::positiveInteger());
  addSeedOption(*success, settings.seed, "seeds the scenes, the truth, the planners and the simulator");
  success->add_option("--only", settings.only, "run trial I alone (the scenes are still drawn in full: the same scene)")
      ->type_name("I")->transform(cli::nonNegativeInteger());
  success->add_flag("--oracle", settings.oracle, "tell the robot the simulator's truth (poses, dimensions, fill, material)");
  success->add_option("--sim", settings.sim,
                      "the simulator: kinematic (default), physics (Bullet, particles) or both (the same scenes in "
                      "each, side by side)")
      ->type_name("NAME")->check(CLI::IsMember({"kinematic", "physics", "both"}));
  success->add_option("--particles", settings.particles,
                      "physics simulator: particles per fill (default " + std::to_string(settings.particles) + ")")
      ->type_name("N");
  success->add_flag("--quick", settings.quick, "a short run: " + std::to_string(kQuickTrials) + " trials");
  success->add_flag("--verbose", settings.verbose, "explain every failure");
  addJsonOption(*success, settings.json);
  success->add_option("--markdown", settings.markdown, "also write the table and rates as Markdown to this file")
      ->type_name("FILE");
  return success;
}

namespace {

/// The figures of one simulator's run that `--sim both` puts side by side.
struct SuccessSummary {
  Json json;                          ///< The run's whole JSON.
  double rate = 0.0, ci_low = 0.0, ci_high = 0.0;
  long feasible = 0, successes = 0;
  std::vector<double> episode_rates;
  std::map<std::string, long> failures_by_class;
  double mean_abs_error_g = 0.0, bias_g = 0.0, belief_gap_g = 0.0, spill_g = 0.0, wall_seconds = 0.0;
};

/// One run of the benchmark in `settings.sim` ("kinematic" or "physics"). With
/// `physics_scenes_only`, a kinematic run leaves out the scenes the physics simulator cannot
/// build as a physics run does, so the two run the same scenes. Prints the report and returns
/// the figures.
SuccessSummary successRun(const SuccessBenchSettings& settings, bool physics_scenes_only, std::ostream& out) {
  // --only I: runs trial I alone (the scenes are still drawn in full, so it is the same scene).
  const long only = settings.only ? static_cast<long>(*settings.only) : -1;
  const long trials = settings.trials.value_or(settings.quick ? kQuickTrials : kDefaultTrials);
  const long episodes = settings.episodes;
  const unsigned long long seed = settings.seed;
  const std::string robot_name = settings.robot;
  const bool verbose = settings.verbose;

  const ModelLibrary library;
  const SceneModel scene = library.scene(robot_name + "_default");
  const auto model = std::make_shared<KinematicModel>(library.robot(scene.robot));
  PlannerContext context(model);
  SituationGenerator generator(library, scene, *model, seed, benchContainers(library, settings.models));
  const std::vector<Scene> scenes = drawScenes(library, generator, scene, *model, seed, trials, settings.oracle);

  // The experience store: a real SQLite file, kept across episodes.
  const std::filesystem::path store_path = std::filesystem::temp_directory_path() /
                                           ("decant_bench_success_" + std::to_string(::getpid()) + ".sqlite");
  std::filesystem::remove(store_path);
  const SimKind sim = settings.sim == "physics" ? SimKind::Physics : SimKind::Kinematic;
  std::vector<std::size_t> run;  // the scenes this invocation runs (all, or --only's)
  std::vector<Json> unsupported;  // scenes the physics simulator cannot build
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    if (only >= 0 && static_cast<long>(i) != only) continue;
    if (sim == SimKind::Physics || physics_scenes_only) {
      try {
        PhysicsRobot probe(model, scenes[i].truth.situation, scenes[i].truth.material, scenes[i].truth.fill,
                           physicsOptions(scenes[i], 0, settings.particles));
      } catch (const InvalidArgument& e) {
        Json u;
        u.set("trial", static_cast<long>(i));
        u.set("source", scenes[i].told.source.name);
        u.setBool("feasible", scenes[i].feasible);
        u.set("reason", std::string(e.what()));
        unsupported.push_back(u);
        continue;
      }
    }
    run.push_back(i);
  }
  if (run.empty() && unsupported.empty())
    throw InvalidArgument("--only", "names no trial (trials are 0 .. " + std::to_string(trials - 1) + ")");
  long infeasible = 0, feasible = 0;
  for (std::size_t i : run) (scenes[i].feasible ? feasible : infeasible) += 1;

  std::vector<std::vector<Outcome>> outcomes(static_cast<std::size_t>(episodes), std::vector<Outcome>(scenes.size()));
  std::map<std::string, StateRow> rows;
  std::vector<std::string> row_order;
  StateRow total;
  std::map<std::string, long> failures_by_class{{"infeasible_scene", 0}, {"planning", 0}, {"execution_collision", 0},
                                                {"execution", 0}, {"flow_timeout", 0}, {"spill", 0},
                                                {"overshoot", 0}, {"undershoot", 0}, {"dropped", 0},
                                                {"not_returned", 0}};
  long regrasps = 0;
  const auto wall_start = std::chrono::steady_clock::now();
  double sim_seconds = 0.0;
  {
    SqliteExperienceStore store(store_path.string());
    std::map<std::string, SkillSelector> selectors;
    for (long e = 0; e < episodes; ++e) {
      long done = 0, successes = 0;
      for (std::size_t i : run) {
        const Scene& sc = scenes[i];
        if (verbose) std::cerr << "episode " << e + 1 << " trial " << i << " ...\r" << std::flush;
        // Every trial its own child stream of the seed, the same in every episode: a later episode
        // replays the same world, noise and planner draws, and differs only by what was learnt.
        const std::uint64_t trial_seed = RandomStream(seed).child(kTrialStreams).child(i).seed();
        const std::string key = sc.told.source.name + "/" + sc.material.name;
        if (!selectors.count(key)) selectors.emplace(key, SkillSelector::flowControl());
        PouringResult result;
        std::string cannot;
        const Outcome o = runTrial(sc, model, context, store, selectors.at(key), trial_seed, sim, settings.particles, result, cannot);
        if (!cannot.empty()) throw Error("bench success: trial " + std::to_string(i) + " became unsupported: " + cannot);
        sim_seconds += result.duration;
        if (verbose && !o.success && sc.feasible) {
          std::cerr << "\nepisode " << e + 1 << " trial " << i << " " << key << " -> " << sc.told.receiver.name
                    << (sc.spreading ? " (spreading)" : "") << ": " << o.failure << " at " << result.failed_state << ": "
                    << result.reason << " (truly poured " << 1e3 * o.truth_poured << " g of " << 1e3 * sc.target
                    << " g, believed " << 1e3 * o.belief_poured << " g, spilled " << 1e3 * o.spilled << " g; "
                    << (o.collision.empty() ? "" : "collision " + o.collision + "; ") << "fill told "
                    << 1e3 * sc.fill << " g, true " << 1e3 * sc.truth.fill << " g; skills";
          for (const std::string& skill : result.flow.skills_used) std::cerr << " " << skill;
          std::cerr << "; regrasps " << result.regrasps << "; max theta " << result.flow.max_theta << ", tilt limit "
                    << result.flow.tilt_limit << (result.flow.tilt_limited ? " (limited)" : "") << ")\n";
        }
        if (verbose && (only >= 0 || (!o.success && sc.feasible))) std::cerr << result.trace.toJson() << '\n';
        if (e == 0) {
          addTrace(rows, row_order, result);
          ++total.executions;
          total.failures += !o.success;
          total.seconds += result.duration;
          total.plan_ms += result.plan_ms;
          if (!o.success) ++failures_by_class[o.failure];
          regrasps += result.regrasps;
        }
        successes += o.success;
        outcomes[static_cast<std::size_t>(e)][i] = o;
        progress(++done, static_cast<long>(run.size()), successes);
      }
    }
  }
  std::filesystem::remove(store_path);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  // Success rates over the scenes not labelled infeasible; learning both ways.
  std::vector<double> episode_rates;
  for (const std::vector<Outcome>& ep : outcomes) {
    long ok = 0;
    for (std::size_t i : run) ok += scenes[i].feasible && ep[i].success;
    episode_rates.push_back(feasible ? double(ok) / double(feasible) : 0.0);
  }
  long first_failures = 0, recovered = 0, successes = 0, regressions = 0, repairs = 0;
  for (std::size_t i : run) {
    if (!scenes[i].feasible) continue;
    successes += outcomes[0][i].success;
    for (std::size_t e = 1; e < outcomes.size(); ++e) {
      regressions += outcomes[e - 1][i].success && !outcomes[e][i].success;
      repairs += !outcomes[e - 1][i].success && outcomes[e][i].success;
    }
    if (outcomes[0][i].success) continue;
    ++first_failures;
    if (episodes > 1 && outcomes[1][i].success) ++recovered;
  }
  const auto [ci_low, ci_high] = wilsonInterval(successes, feasible);

  // Accuracy (episode 1, feasible scenes whose flow control ran) and the tallies by part.
  std::vector<double> granular_errors, liquid_errors, all_errors, gaps;
  long overshoots = 0, undershoots = 0;
  double spilled_total = 0.0;
  std::map<std::string, Tally> by_source, by_material, by_receiver;
  std::map<std::string, Tally> infeasible_by_class;  // successes: reported successes
  for (const std::string& c : infeasibleClasses()) infeasible_by_class[c] = Tally{};
  for (std::size_t i : run) {
    const Scene& sc = scenes[i];
    const Outcome& o = outcomes[0][i];
    if (!sc.feasible) {
      Tally& t = infeasible_by_class[sc.infeasible_class];
      ++t.scenes;
      t.successes += o.success;
      continue;
    }
    for (auto* by : {&by_source, &by_material, &by_receiver}) {
      const std::string& name = by == &by_source ? sc.told.source.name : by == &by_material ? sc.material.name : sc.told.receiver.name;
      Tally& t = (*by)[name];
      ++t.scenes;
      t.successes += o.success;
    }
    if (!o.poured) continue;
    const double error = o.truth_poured - sc.target;
    (sc.material.kind == MaterialKind::Liquid ? liquid_errors : granular_errors).push_back(error);
    all_errors.push_back(error);
    gaps.push_back(o.belief_poured - o.truth_poured);
    overshoots += error > tolerance(sc.target);
    undershoots += error < -tolerance(sc.target);
    spilled_total += o.spilled;
  }
  long infeasible_reported_success = 0;
  for (const auto& [name, t] : infeasible_by_class) infeasible_reported_success += t.successes;

  Json json;
  json.set("robot", robot_name);
  json.set("trials", trials);
  json.set("episodes", episodes);
  json.set("seed", static_cast<long long>(seed));
  json.setBool("oracle", settings.oracle);
  json.set("sim", settings.sim);
  if (sim == SimKind::Physics) json.set("particles_per_trial", static_cast<long>(settings.particles));
  if (sim == SimKind::Physics || physics_scenes_only) {
    json.set("physics_unsupported", static_cast<long>(unsupported.size()));
    json.set("physics_unsupported_scenes", unsupported);
  }
  Json criterion;
  criterion.set("tolerance_g", 1e3 * kToleranceMass);
  criterion.set("tolerance_share", kToleranceShare);
  criterion.set("spill_limit_share", kSpillLimit);
  criterion.set("place_tolerance_m", kPlaceTolerance);
  criterion.set("upright_tolerance_rad", kUprightTolerance);
  criterion.set("judged_by", "simulator truth");
  json.set("criterion", criterion);
  json.set("infeasible", infeasible);
  json.set("infeasible_reported_success", infeasible_reported_success);
  json.set("successes", successes);
  json.set("success_rate", feasible ? double(successes) / double(feasible) : 0.0);
  json.set("success_rate_ci95", std::vector<double>{ci_low, ci_high});
  std::string rates_text = "[";
  for (std::size_t e = 0; e < episode_rates.size(); ++e)
    rates_text += (e ? ", " : "") + fixed(episode_rates[e], 4);
  rates_text += "]";
  json.set("episode_success_rates", episode_rates);
  json.set("second_episode_recovery",
           episodes > 1 && first_failures > 0 ? double(recovered) / double(first_failures)
                                              : std::numeric_limits<double>::quiet_NaN());
  json.set("first_episode_failures", first_failures);
  if (episodes > 1) {
    json.set("regressions", regressions);
    json.set("repairs", repairs);
    json.set("store_contribution", episode_rates[1] - episode_rates[0]);
  }
  Json accuracy;
  accuracy.set("pours", static_cast<long>(all_errors.size()));
  accuracy.set("granular_pours", static_cast<long>(granular_errors.size()));
  accuracy.set("granular_mean_abs_error_g", 1e3 * meanAbs(granular_errors));
  accuracy.set("granular_p90_abs_error_g", 1e3 * p90Abs(granular_errors));
  accuracy.set("liquid_pours", static_cast<long>(liquid_errors.size()));
  accuracy.set("liquid_mean_abs_error_g", 1e3 * meanAbs(liquid_errors));
  accuracy.set("liquid_p90_abs_error_g", 1e3 * p90Abs(liquid_errors));
  accuracy.set("mean_abs_error_g", 1e3 * meanAbs(all_errors));
  accuracy.set("bias_g", 1e3 * mean(all_errors));
  accuracy.set("overshoots", overshoots);
  accuracy.set("undershoots", undershoots);
  accuracy.set("mean_spill_g", all_errors.empty() ? 0.0 : 1e3 * spilled_total / double(all_errors.size()));
  accuracy.set("belief_truth_mean_abs_gap_g", 1e3 * meanAbs(gaps));
  accuracy.set("belief_truth_bias_g", 1e3 * mean(gaps));
  json.set("accuracy", accuracy);
  Json classes;
  for (const auto& [name, count] : failures_by_class) classes.set(name, count);
  json.set("failures_by_class", classes);
  json.set("infeasible_by_class", tallies(infeasible_by_class, "reported_success"));
  json.set("by_source", tallies(by_source));
  json.set("by_material", tallies(by_material));
  json.set("by_receiver", tallies(by_receiver));
  json.set("regrasps", regrasps);
  json.set("models", settings.models.empty() ? library.directory() + "/containers" : settings.models);
  std::map<std::string, long> feasible_scenes;
  for (std::size_t i : run)
    if (scenes[i].feasible) ++feasible_scenes[scenes[i].told.source.name], ++feasible_scenes[scenes[i].told.receiver.name];
  json.set("containers", containerUsage(generator, feasible_scenes));
  std::vector<Json> states;
  std::vector<std::vector<std::string>> table;
  for (const std::string& name : row_order) {
    const StateRow& r = rows.at(name);
    Json s;
    s.set("state", name);
    s.set("executions", r.executions);
    s.set("failures", r.failures);
    s.set("mean_sim_s", r.executions ? r.seconds / double(r.executions) : 0.0);
    s.set("mean_plan_ms", r.executions ? r.plan_ms / double(r.executions) : 0.0);
    states.push_back(s);
    table.push_back({name, fixed(r.executions ? r.seconds / double(r.executions) : 0.0, 2),
                     fixed(r.executions ? r.plan_ms / double(r.executions) : 0.0, 1),
                     std::to_string(r.executions) + " (" + std::to_string(r.failures) + ")"});
  }
  table.push_back({"total", fixed(total.executions ? total.seconds / double(total.executions) : 0.0, 2),
                   fixed(total.executions ? total.plan_ms / double(total.executions) : 0.0, 1),
                   std::to_string(total.executions) + " (" + std::to_string(total.failures) + ")"});
  json.set("states", states);
  json.set("wall_seconds", wall);
  json.set("sim_seconds", sim_seconds);
  json.set("realtime_factor", wall > 0.0 ? sim_seconds / wall : 0.0);

  const double rate = feasible ? double(successes) / double(feasible) : 0.0;
  const std::string rate_text = fixed(rate, 3) + " [" + fixed(ci_low, 3) + ", " + fixed(ci_high, 3) + "]";
  const std::string accuracy_text =
      "granular " + fixed(1e3 * meanAbs(granular_errors), 1) + " g mean / " + fixed(1e3 * p90Abs(granular_errors), 1) +
      " g p90 (" + std::to_string(granular_errors.size()) + " pours), liquid " + fixed(1e3 * meanAbs(liquid_errors), 1) +
      " g mean (" + std::to_string(liquid_errors.size()) + "), bias " + fixed(1e3 * mean(all_errors), 1) + " g, " +
      std::to_string(overshoots) + " overshoots, " + std::to_string(undershoots) + " undershoots; belief - truth " +
      fixed(1e3 * meanAbs(gaps), 1) + " g mean abs";
  std::string infeasible_text;
  for (const auto& [name, t] : infeasible_by_class)
    infeasible_text += " " + name + " " + std::to_string(t.successes) + "/" + std::to_string(t.scenes) + ";";
  std::string failures_text;
  for (const auto& [name, count] : failures_by_class)
    if (count > 0 && name != "infeasible_scene") failures_text += " " + name + " " + std::to_string(count) + ";";

  out << "decant bench success: " << robot_name << ", " << trials << " trials (" << infeasible
      << " infeasible by construction), " << episodes << " episode(s), judged from the simulator's truth"
      << (settings.oracle ? " (oracle: the robot told the truth)" : " (the world perturbed from the robot's belief)")
      << "\n";
  const std::vector<std::string> header{"state", "mean sim [s]", "mean plan [ms]", "executions (failures)"};
  printTable(out, header, table);
  out << "success rate (feasible scenes, episode 1, 95 % Wilson interval): " << rate_text << "; per episode "
      << rates_text;
  if (episodes > 1) out << "; regressions " << regressions << ", repairs " << repairs;
  out << "\naccuracy: " << accuracy_text << "\nfailures (feasible scenes):" << (failures_text.empty() ? " none" : failures_text)
      << "\ninfeasible scenes reported a success, by class:" << infeasible_text << "\nsimulated " << fixed(sim_seconds, 0)
      << " s in " << fixed(wall, 1) << " s wall\n";
  if (!settings.markdown.empty()) {
    std::ofstream md(settings.markdown);
    if (!md) throw Error("bench success: cannot write '" + settings.markdown + "'");
    md << "# decant bench success: " << robot_name << "\n\n" << trials << " trials, " << infeasible
       << " infeasible by construction, " << episodes << " episode(s), seed " << seed << ", judged from the simulator's truth"
       << (settings.oracle ? " with the robot told the truth (--oracle)" : " in a world perturbed from the robot's belief")
       << ".\n\n";
    md << "| state | mean sim [s] | mean plan [ms] | executions (failures) |\n| --- | --- | --- | --- |\n";
    for (const auto& row : table) md << "| " << row[0] << " | " << row[1] << " | " << row[2] << " | " << row[3] << " |\n";
    md << "\nSuccess rate on feasible scenes, episode 1: " << rate_text << " (95 % Wilson interval); per episode "
       << rates_text;
    if (episodes > 1) md << "; regressions " << regressions << ", repairs " << repairs;
    md << ".\n\nAccuracy: " << accuracy_text << ".\n\nFailures by class (episode 1):"
       << (failures_text.empty() ? " none" : failures_text) << "\n\nInfeasible scenes reported a success, by class:"
       << infeasible_text << "\n";
  }
  SuccessSummary summary;
  summary.json = json;
  summary.rate = rate;
  summary.ci_low = ci_low;
  summary.ci_high = ci_high;
  summary.feasible = feasible;
  summary.successes = successes;
  summary.episode_rates = episode_rates;
  summary.failures_by_class = failures_by_class;
  summary.mean_abs_error_g = 1e3 * meanAbs(all_errors);
  summary.bias_g = 1e3 * mean(all_errors);
  summary.belief_gap_g = 1e3 * meanAbs(gaps);
  summary.spill_g = all_errors.empty() ? 0.0 : 1e3 * spilled_total / double(all_errors.size());
  summary.wall_seconds = wall;
  return summary;
}

}  // namespace

int runSuccessBench(const SuccessBenchSettings& settings, std::ostream& out) {
  require(settings.particles >= 10 && settings.particles <= 20000, "--particles", "must lie in 10..20000");
  if (settings.sim != "both") {
    const SuccessSummary run = successRun(settings, false, out);
    out << run.json.dump() << '\n';
    if (!settings.json.empty()) writeJsonFile(settings.json, run.json);
    return 0;
  }
  // --sim both: the same scenes in each simulator (those the physics one can build), each run's
  // own report, then the two side by side.
  SuccessBenchSettings one = settings;
  one.json.clear();
  one.markdown.clear();
  one.sim = "kinematic";
  out << "== kinematic simulator ==\n";
  const SuccessSummary kinematic = successRun(one, true, out);
  one.sim = "physics";
  out << "\n== physics simulator ==\n";
  const SuccessSummary physics = successRun(one, true, out);
  const auto rates = [](const SuccessSummary& r) {
    std::string text;
    for (double e : r.episode_rates) text += (text.empty() ? "" : " ") + fixed(e, 3);
    return text;
  };
  std::vector<std::vector<std::string>> rows{
      {"success rate", fixed(kinematic.rate, 3), fixed(physics.rate, 3)},
      {"95 % interval", "[" + fixed(kinematic.ci_low, 3) + ", " + fixed(kinematic.ci_high, 3) + "]",
       "[" + fixed(physics.ci_low, 3) + ", " + fixed(physics.ci_high, 3) + "]"},
      {"successes / feasible", std::to_string(kinematic.successes) + " / " + std::to_string(kinematic.feasible),
       std::to_string(physics.successes) + " / " + std::to_string(physics.feasible)},
      {"per episode", rates(kinematic), rates(physics)},
      {"mean |error| [g]", fixed(kinematic.mean_abs_error_g, 1), fixed(physics.mean_abs_error_g, 1)},
      {"bias [g]", fixed(kinematic.bias_g, 1), fixed(physics.bias_g, 1)},
      {"belief - truth [g]", fixed(kinematic.belief_gap_g, 1), fixed(physics.belief_gap_g, 1)},
      {"mean spill [g]", fixed(kinematic.spill_g, 1), fixed(physics.spill_g, 1)},
      {"wall [s]", fixed(kinematic.wall_seconds, 1), fixed(physics.wall_seconds, 1)}};
  for (const auto& [name, count] : kinematic.failures_by_class) {
    if (name == "infeasible_scene") continue;
    const auto p = physics.failures_by_class.find(name);
    const long other = p == physics.failures_by_class.end() ? 0 : p->second;
    if (count > 0 || other > 0) rows.push_back({"failures: " + name, std::to_string(count), std::to_string(other)});
  }
  out << "\n== side by side (the same scenes) ==\n";
  printTable(out, {"", "kinematic", "physics"}, rows);
  Json json;
  json.set("sim", "both");
  json.set("kinematic", kinematic.json).set("physics", physics.json);
  json.set("success_rate_difference", physics.rate - kinematic.rate);
  out << json.dump() << '\n';
  if (!settings.json.empty()) writeJsonFile(settings.json, json);
  if (!settings.markdown.empty()) {
    std::ofstream md(settings.markdown);
    if (!md) throw Error("bench success: cannot write '" + settings.markdown + "'");
    md << "# decant bench success: " << settings.robot << ", both simulators\n\nThe same scenes in each (those the "
       << "physics simulator can build), judged from each simulator's truth.\n\n| | kinematic | physics |\n| --- | --- | --- |\n";
    for (const auto& row : rows) md << "| " << row[0] << " | " << row[1] << " | " << row[2] << " |\n";
  }
  return 0;
}

}  // namespace decant::bench
