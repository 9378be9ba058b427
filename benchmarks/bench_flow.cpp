// `decant bench flow`: flow control in the simulator (seed 001 §8.1, seed 003 §III).
//
// Every run starts with the source grasped and held at a planned pouring location over the
// receiver in the robot's default scene (the grasp and pouring-location planners place it; the
// planners are not what is measured here), the material's fill known, and flow control running
// on the simulated robot until the target or t_max. The pouring location is planned as the
// pouring procedure does (src/skills/pouring_procedure.cpp): the tipping about the pour edge is
// checked in the planning world up to turned over, and the location rises in steps while it falls
// short of the tilt the pours need (turned over for a material that may jam, as the jam bottles
// poured upside down: from too low a location the arm's elbow meets the table); the checked tilt
// is flow control's tilt_limit. Every run is seeded; the same build gives the same JSON.
// (a) seed 001 Table 2: shaking A, shaking B(0) and B(pi/4) alone on the jam-prone bottles
//     (bottle_jam_b4, bottle_jam_b3) with peas, 3 runs each (seeds 1..3), plain Find Flow (no
//     onset controller, as the seed); t_max 40 s for B4 and 80 s for B3 (seed 001 §8.1.2);
//     failures (t_max reached) and the mean duration of the others. The seed gives no amounts:
//     150 g held, 50 g to pour (the flow model's Table 2 fit, docs/flow_model.md), into the
//     scene's bowl (a cup's narrow mouth loses the stream of a bottle shaken sideways).
// (b) skill selection from the seed's initial scores [1.0, 0.5, 0.5] (REFERENCE §2): per
//     container, the best skill is the one with the highest mean score over 3 single-skill runs;
//     then learning trials (the selector kept across them) until the skill the selector prefers
//     at a trial's start (highest probability) is the best one; at most kMaxSelectionTrials;
//     kSelectionRepeats independent learners, the median counts. Run for decant's flow-control
//     learner (explore_untried, docs/skills.md) and for the seed's exactly, on the same seeds
//     (the seed's rows report each learner's final tipping UCB: an untried skill's stays 1.5).
//     The jam bottles pour as in (a), the others half full, 0.3 of the bowl (seed 001 §8.1.5) in
//     60 s. Target (decant's learner): <= 6 trials for >= 80 % of the containers.
// (c) CMA-ES on shaking B's phi (seed 003: 11 trials of 4 individuals): 11 pours of B3 with peas,
//     shaking B only, one learner across them; pour time of the first and the last; repeated for
//     kPhiRepeats independent learners; target: the last >= 20 % shorter than the first (median).
// (d) accuracy: targets 0.1 .. 0.6 of the receiver's capacity, free-flowing materials (rice, peas,
//     water) from a wide jug into the cup, tipping only, with the onset controller and without it
//     (the seed's plain tipping) on the same seeds; |final - target| in receiver fractions (the
//     true amount in the receiver); target: median <= 0.02 with the onset controller, and its
//     overshoot at target 0.1 at most half of plain tipping's.

#include "bench_common.hpp"
#include "benches.hpp"

#include "decant/core/error.hpp"
#include "decant/kinematics/situation_kinematics.hpp"
#include "decant/learners/online_parameter_learner.hpp"
#include "decant/learners/skill_selection.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/planners/tipping_check.hpp"
#include "decant/model/model_library.hpp"
#include "decant/model/scene_model.hpp"
#include "decant/planners/grasp_planner.hpp"
#include "decant/planners/planner_context.hpp"
#include "decant/planners/pour_planner.hpp"
#include "decant/sim/simulated_robot.hpp"
#include "decant/skills/flow_controller.hpp"
#include "decant/skills/onset_controller.hpp"
#include "decant/skills/pouring_procedure.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace decant::bench {
namespace {

constexpr int kTable2Runs = 3;             ///< Seed 001 Table 2: failures of 3 runs.
constexpr int kMaxSelectionTrials = 10;    ///< (b) trials at most per container.
constexpr int kBestSkillRuns = 3;          ///< (b) single-skill runs that decide the best skill.
constexpr int kSelectionRepeats = 9;       ///< (b) independent learners per container (the median counts).
constexpr int kPhiTrials = 11;             ///< (c) seed 003: 11 trials.
constexpr int kPhiRepeats = 3;             ///< (c) independent learners.
constexpr double kJamFill = 0.15;          ///< Peas held in the jam bottles [kg] (seed 001 gives no amounts for Table 2; the flow model's Table 2 fit, docs/flow_model.md).
constexpr double kJamTarget = 0.05;        ///< Peas to pour from the jam bottles [kg] (as kJamFill).
constexpr double kFreeFill = 0.5;          ///< (b) fill of the other sources, fraction of their capacity.
constexpr double kFreeTmax = 60.0;         ///< (b) t_max of the other sources [s].
constexpr double kFreeTarget = 0.3;        ///< (b) target of the other sources, fraction of the receiver (seed 001 §8.1.5: 0.3).
constexpr double kAccuracyFill = 0.8;      ///< (d) fill of the jug, fraction of its capacity.

/// The pouring location is planned as the pouring procedure plans it, with its constants
/// (tilt_check_step, path.max_joint_step, raise_step, max_raise, tilt_margin, jam_ratio).
const PouringParameters& procedure() {
  static const PouringParameters parameters;
  return parameters;
}

/// A source held at a planned pouring location over a receiver.
struct Stage {
  Situation held;         ///< Robot at the pouring joints, the source in the hand.
  Pose source_in_tool = Pose::Identity();
  Pose edge_in_source = Pose::Identity();
  double table_height = 0.0;
  double tilt_limit = 0.0;  ///< Tipping about the edge verified free of IK failures and collisions [rad].
};

/// How far the held source tips about the plan's edge from its pouring joints, up to turned over:
/// the pouring procedure's tipping check (planners/tipping_check.hpp) with its constants [rad].
double verifiedTilt(PlannerContext& context, const Situation& held, const PourPlan& pour) {
  TippingCheckParameters check;
  check.tilt_step = procedure().tilt_check_step;
  check.path = procedure().path;
  RandomStream seeds(1);
  const double turned_over = turnOverTilt(pour);
  return reachableTilt(context, held, pour, pour.pour_joints, turned_over, check, seeds);
}

/// A pour a stage must serve: the material, its fill and the target [kg].
struct Demand {
  MaterialModel material;
  double fill = 0.0;
  double target = 0.0;
};

/// The tilt flow control may need at `pour`: the pouring procedure's (neededPourTilt), the largest
/// over the demands [rad].
double neededTilt(const ContainerModel& source, const PourPlan& pour, const std::vector<Demand>& demands) {
  double needed = 0.0;
  for (const Demand& d : demands)
    needed = std::max(needed, neededPourTilt(source, d.material, pour, d.fill, d.target, procedure()));
  return needed;
}

/// Plans the grasp and the pouring location that put the source over the receiver, from the
/// planner's default height rising by raise_step while the verified tipping falls short of what the
/// demands need (the jam bottles go turned over; from too low a location the arm's elbow meets the
/// table), keeping the plan that serves them best up to max_raise.
Stage stageFor(PlannerContext& context, const ModelLibrary& library, const SceneModel& scene,
               const std::string& source, const std::string& receiver, const std::vector<Demand>& demands) {
  Situation s = situationFromScene(scene, library, context.model());
  s.source = library.container(source);
  s.receiver = library.container(receiver);
  GraspRequest g;
  g.situation = s;
  g.stack.seed = 1;
  const GraspPlan grasp = GraspPlanner(context).solve(g);
  if (!grasp.ok()) throw Error("bench flow: no grasp of " + source + ": " + grasp.report.message);
  Situation held = s;
  held.joints = grasp.grasp_joints;
  held.source_in_tool = grasp.source_in_tool;
  held.gripper_opening = s.source.graspable->width;
  Stage best;
  double best_served = -1.0;
  for (double raise = procedure().pour.raise; raise <= procedure().max_raise + 1e-9; raise += procedure().raise_step) {
    PourRequest p;
    p.situation = held;
    p.stack.seed = 1;
    p.parameters.raise = raise;
    const PourPlan pour = PourPlanner(context).solve(p);
    if (!pour.ok()) break;  // higher locations are no easier to reach
    Situation at_pour = held;
    at_pour.joints = pour.pour_joints;
    const double tilt = verifiedTilt(context, at_pour, pour);
    const double needed = neededTilt(s.source, pour, demands);
    if (std::min(tilt, needed) > best_served + 1e-9) {
      best = {at_pour, grasp.source_in_tool, pour.source_edge, topHeight(s.table), tilt};
      best_served = std::min(tilt, needed);
    }
    if (tilt + procedure().tilt_check_step > needed) break;
  }
  if (best_served < 0.0) throw Error("bench flow: no pouring location for " + source);
  return best;
}

/// What one flow-control run gave.
struct Run {
  FlowControlResult result;
  double in_receiver = 0.0;  ///< True amount [kg].
  double spilled = 0.0;      ///< [kg].
};

/// One flow-control run from the stage.
Run pourOnce(const std::shared_ptr<const KinematicModel>& model, const Stage& stage, const MaterialModel& material,
             double fill, FlowControlRequest request, std::uint64_t seed) {
  SimulatedRobotOptions options;
  options.seed = seed;
  SimulatedRobot robot(model, stage.held, material, fill, options);
  request.source = stage.held.source;
  request.receiver = stage.held.receiver;
  request.receiver_pose = stage.held.receiver_pose;
  request.table_height = stage.table_height;
  request.material = material;
  request.source_in_tool = stage.source_in_tool;
  request.edge_in_source = stage.edge_in_source;
  request.known_fill = fill;
  request.tilt_limit = stage.tilt_limit;
  request.seed = seed;
  FlowController controller(robot, request);
  Trace trace;
  Run run;
  run.result = controller.run(trace);
  run.in_receiver = robot.truth().in_receiver;
  run.spilled = robot.truth().spilled;
  return run;
}

double capacityMass(const ContainerModel& c, const MaterialModel& m) { return InnerVolume(c).capacity() * m.bulk_density; }

}  // namespace

CLI::App* addFlowBench(CLI::App& bench, FlowBenchSettings& settings) {
  CLI::App* flow = bench.add_subcommand(
      "flow", "flow control in simulation: shaking skills, skill selection, phi learning, accuracy");
  addRobotOption(*flow, settings.robot, "a shipped robot; its default scene's receiver is poured into");
  flow->add_flag("--quick", settings.quick, "a short run: one run per measure, fewer cases and materials");
  flow->add_flag("--cross-check", settings.cross_check,
                 "instead: every source and material tilted with particles in the physics simulator against the "
                 "analytic flow model, before and after a calibration fitted on half the sources");
  addCrossCheckOptions(*flow, settings.rig);
  addJsonOption(*flow, settings.json);
  return flow;
}

int runFlowBench(const FlowBenchSettings& settings, std::ostream& out) {
  if (settings.cross_check) {
    FlowBenchSettings cross = settings;
    cross.rig.quick = settings.quick;
    return runFlowCrossCheck(cross, out);
  }
  const bool quick = settings.quick;
  const std::string robot_name = settings.robot;
  const ModelLibrary library;
  const SceneModel scene = library.scene(robot_name + "_default");
  const auto model = std::make_shared<KinematicModel>(library.robot(scene.robot));
  PlannerContext context(model);
  const MaterialModel peas = library.material("peas");
  const std::string receiver = scene.receiver.container;  // (a)-(c): the scene's receiver (a bowl)
  Json json;
  json.set("robot", robot_name);

  // (a) Seed 001 Table 2.
  struct Method {
    const char* name;
    const char* skill;
    double phi;
  };
  const std::vector<Method> methods{{"shaking_a", "shaking_a", 0.0}, {"shaking_b_0", "shaking_b", 0.0},
                                    {"shaking_b_pi4", "shaking_b", 0.25 * M_PI}};
  const std::vector<std::pair<std::string, double>> jam_bottles{{"bottle_jam_b4", 40.0}, {"bottle_jam_b3", 80.0}};
  std::map<std::pair<std::string, std::string>, Stage> stages;
  // A stage per (source, receiver), planned for the demands of its first use.
  const auto stageInto = [&](const std::string& source, const std::string& into,
                             const std::vector<Demand>& demands) -> const Stage& {
    const auto key = std::make_pair(source, into);
    if (!stages.count(key)) stages.emplace(key, stageFor(context, library, scene, source, into, demands));
    return stages.at(key);
  };
  const auto stage = [&](const std::string& source, const std::vector<Demand>& demands) -> const Stage& {
    return stageInto(source, receiver, demands);
  };
  std::vector<Json> table2;
  std::vector<std::vector<std::string>> rows;
  for (const auto& [source, t_max] : jam_bottles) {
    const double fill = kJamFill, target = kJamTarget;
    const Stage& st = stage(source, {{peas, fill, target}});
    for (const Method& method : methods) {
      int failures = 0;
      std::vector<double> durations;
      for (int r = 0; r < (quick ? 1 : kTable2Runs); ++r) {
        FlowControlRequest request;
        request.target_amount = target;
        request.max_duration = t_max;
        request.skills = {method.skill};
        request.fixed_phi = method.phi;
        request.use_onset = false;
        const Run run = pourOnce(model, st, peas, fill, request, 1 + r);
        if (run.result.target_reached) durations.push_back(run.result.duration);
        else ++failures;
      }
      Json row;
      row.set("source", source).set("method", method.name).set("failures", failures);
      row.set("runs", quick ? 1 : kTable2Runs);
      row.set("mean_duration_s", durations.empty() ? std::numeric_limits<double>::quiet_NaN() : mean(durations));
      table2.push_back(row);
      rows.push_back({source, method.name, std::to_string(failures),
                      durations.empty() ? "-" : fixed(mean(durations), 2)});
    }
  }
  json.set("table2", table2);
  out << "(a) seed 001 Table 2 in simulation (peas; failures of " << (quick ? 1 : kTable2Runs) << " runs)\n";
  printTable(out, {"source", "method", "failures", "mean duration [s]"}, rows);

  // (b) Skill selection from the seed's initial scores.
  struct Case {
    std::string source;
    std::string material;
    double t_max;     ///< [s]
    bool jam_amounts; ///< kJamFill and kJamTarget as in (a) (else kFreeFill and kFreeTarget).
  };
  std::vector<Case> cases{{"bottle_jam_b4", "peas", 40.0, true},
                          {"bottle_jam_b3", "peas", 80.0, true},
                          {"cup_wide", "rice", kFreeTmax, false},
                          {"bottle_water", "water", kFreeTmax, false},
                          {"jar_coffee", "coffee_powder", kFreeTmax, false}};
  if (quick) cases.resize(2);
  std::vector<Json> selection;
  rows.clear();
  long within_six = 0, seed_within_six = 0;
  const std::vector<std::string> skills{"tipping", "shaking_a", "shaking_b"};
  for (const Case& c : cases) {
    const MaterialModel material = library.material(c.material);
    const double receiver_capacity = capacityMass(library.container(receiver), material);
    const double fill = c.jam_amounts ? kJamFill : kFreeFill * capacityMass(library.container(c.source), material);
    const double target = c.jam_amounts ? kJamTarget : std::min(kFreeTarget * receiver_capacity, 0.8 * fill);
    const Stage& st = stage(c.source, {{material, fill, target}});
    // The best skill: the highest mean score (100 * receiver fraction / s, REFERENCE §2) alone.
    std::string best;
    double best_score = -1.0;
    std::map<std::string, double> scores;
    for (const std::string& skill : skills) {
      std::vector<double> s;
      for (int r = 0; r < (quick ? 1 : kBestSkillRuns); ++r) {
        FlowControlRequest request;
        request.target_amount = target;
        request.max_duration = c.t_max;
        request.skills = {skill};
        request.fixed_phi = 0.25 * M_PI;
        const Run run = pourOnce(model, st, material, fill, request, 100 + r);
        s.push_back(100.0 * (run.result.poured / receiver_capacity) / std::max(run.result.duration, 1e-3));
      }
      scores[skill] = mean(s);
      if (scores[skill] > best_score) best_score = scores[skill], best = skill;
    }
    // Learning runs from the seed's initial scores: trials until the skill the selector prefers
    // at a trial's start is the best one (kMaxSelectionTrials + 1: not within kMaxSelectionTrials),
    // and what the learner ended with: tipping's UCB against an untried skill's (0.5 + 1.0) tells
    // why the seed's learner, when it never left tipping, did not (docs/skills.md).
    struct Learning {
      std::vector<double> trials, tipping_ucb;
    };
    const auto learn = [&](const SkillSelectionOptions& options) {
      Learning l;
      for (int repeat = 0; repeat < (quick ? 1 : kSelectionRepeats); ++repeat) {
        SkillSelector selector = SkillSelector::flowControl(options);
        int trials = kMaxSelectionTrials + 1;
        for (int t = 1; t <= kMaxSelectionTrials; ++t) {
          const std::vector<double> p = selector.probabilities();
          const auto preferred = static_cast<std::size_t>(std::max_element(p.begin(), p.end()) - p.begin());
          if (selector.names()[preferred] == best) {
            trials = t;
            break;
          }
          FlowControlRequest request;
          request.target_amount = target;
          request.max_duration = c.t_max;
          request.selector = &selector;
          request.fixed_phi = 0.25 * M_PI;
          pourOnce(model, st, material, fill, request, 200 + 100 * static_cast<std::uint64_t>(repeat) + t);
        }
        l.trials.push_back(trials);
        l.tipping_ucb.push_back(selector.ucb()[selector.indexOf("tipping")]);
      }
      return l;
    };
    const Learning ours = learn(flowControlSelectionOptions(true));
    const Learning seeds = learn(flowControlSelectionOptions(false));
    const double trials = median(ours.trials), seed_trials = median(seeds.trials);
    within_six += trials <= 6.0;
    seed_within_six += seed_trials <= 6.0;
    const auto found = [](double n) { return n <= kMaxSelectionTrials ? n : -1.0; };
    Json row;
    row.set("source", c.source).set("material", c.material).set("best_skill", best);
    Json sj;
    for (const auto& [skill, score] : scores) sj.set(skill, score);
    row.set("single_skill_scores", sj);
    row.set("trials_until_best", found(trials));
    row.set("trials_per_learner", ours.trials);
    row.set("seed_trials_until_best", found(seed_trials));
    row.set("seed_trials_per_learner", seeds.trials);
    row.set("seed_tipping_final_ucb", seeds.tipping_ucb);
    selection.push_back(row);
    const auto cell = [](const std::vector<double>& counts) {
      std::string text;
      for (double n : counts) {
        if (!text.empty()) text += ' ';
        if (n > kMaxSelectionTrials) text += '>';
        text += std::to_string(n > kMaxSelectionTrials ? kMaxSelectionTrials : static_cast<int>(n));
      }
      return text;
    };
    const auto total = [](double n) { return n <= kMaxSelectionTrials ? fixed(n, 0) : "> " + std::to_string(kMaxSelectionTrials); };
    rows.push_back({c.source + "/" + c.material, best, total(trials), cell(ours.trials), total(seed_trials), cell(seeds.trials)});
  }
  json.set("skill_selection", selection);
  const auto fraction = [&cases](long n) { return cases.empty() ? 0.0 : double(n) / double(cases.size()); };
  json.set("skill_selection_within_6_fraction", fraction(within_six));
  json.set("seed_skill_selection_within_6_fraction", fraction(seed_within_six));
  out << "\n(b) skill selection: trials until the best skill is preferred (decant's learner; the seed's)\n";
  printTable(out, {"case", "best skill", "trials (median)", "per learner", "seed's (median)", "seed's per learner"}, rows);

  // (c) CMA-ES on phi.
  std::vector<Json> phi_runs;
  std::vector<double> improvements;
  rows.clear();
  {
    const double fill = kJamFill, target = kJamTarget;
    const Stage& st = stage("bottle_jam_b3", {{peas, fill, target}});
    for (int repeat = 0; repeat < (quick ? 1 : kPhiRepeats); ++repeat) {
      OnlineParameterLearner learner = OnlineParameterLearner::shakingAxis(static_cast<std::uint64_t>(repeat + 1));
      std::vector<double> times;
      for (int t = 0; t < (quick ? 3 : kPhiTrials); ++t) {
        FlowControlRequest request;
        request.target_amount = target;
        request.max_duration = 120.0;
        request.skills = {"shaking_b"};
        request.phi_learner = &learner;
        const Run run = pourOnce(model, st, peas, fill, request, 300 + 100 * repeat + t);
        times.push_back(run.result.duration);
      }
      const double improvement = 1.0 - times.back() / times.front();
      improvements.push_back(improvement);
      Json row;
      row.set("first_s", times.front()).set("last_s", times.back()).set("improvement", improvement);
      row.set("phi", learner.current()[0]).set("individuals", learner.trials());
      row.set("durations_s", times);
      phi_runs.push_back(row);
      rows.push_back({std::to_string(repeat + 1), fixed(times.front(), 2), fixed(times.back(), 2),
                      fixed(100.0 * improvement, 1) + " %", fixed(learner.current()[0], 3)});
    }
  }
  json.set("phi_learning", phi_runs);
  json.set("phi_median_improvement", median(improvements));
  out << "\n(c) CMA-ES on shaking B's phi (bottle_jam_b3, peas)\n";
  printTable(out, {"learner", "first [s]", "last [s]", "shorter by", "phi"}, rows);

  // (d) Accuracy, onset controller against plain tipping.
  std::vector<double> targets{0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  std::vector<std::string> materials{"rice", "peas", "water"};
  if (quick) targets = {0.1, 0.3}, materials = {"rice"};
  const std::string accuracy_source = "jug_measuring", accuracy_receiver = "receiver_cup";
  std::vector<Demand> accuracy_demands;
  for (const std::string& name : materials) {
    const MaterialModel material = library.material(name);
    const double capacity = capacityMass(library.container(accuracy_receiver), material);
    const double fill = kAccuracyFill * capacityMass(library.container(accuracy_source), material);
    for (double fraction : targets) accuracy_demands.push_back({material, fill, fraction * capacity});
  }
  const Stage& jug = stageInto(accuracy_source, accuracy_receiver, accuracy_demands);
  std::vector<double> errors_onset, errors_plain, overshoot_onset, overshoot_plain;
  std::vector<Json> accuracy;
  rows.clear();
  for (const std::string& name : materials) {
    const MaterialModel material = library.material(name);
    const double capacity = capacityMass(jug.held.receiver, material);
    const double fill = kAccuracyFill * capacityMass(jug.held.source, material);
    for (double fraction : targets) {
      for (int onset = 1; onset >= 0; --onset) {
        FlowControlRequest request;
        request.target_amount = fraction * capacity;
        request.max_duration = 60.0;
        request.skills = {"tipping"};
        request.use_onset = onset == 1;
        const Run run = pourOnce(model, jug, material, fill, request, 400 + static_cast<std::uint64_t>(100 * fraction));
        const double final_fraction = run.in_receiver / capacity;
        const double error = std::abs(final_fraction - fraction);
        (onset ? errors_onset : errors_plain).push_back(error);
        if (std::abs(fraction - 0.1) < 1e-9) (onset ? overshoot_onset : overshoot_plain).push_back(std::max(0.0, final_fraction - fraction));
        Json row;
        row.set("material", name).set("target", fraction).setBool("onset", onset == 1);
        row.set("final", final_fraction).set("error", error).set("duration_s", run.result.duration);
        accuracy.push_back(row);
        rows.push_back({name, fixed(fraction, 1), onset ? "onset" : "plain", fixed(final_fraction, 3), fixed(error, 3)});
      }
    }
  }
  json.set("accuracy", accuracy);
  json.set("accuracy_median_error_onset", median(errors_onset));
  json.set("accuracy_median_error_plain", median(errors_plain));
  json.set("overshoot_at_0_1_onset", mean(overshoot_onset));
  json.set("overshoot_at_0_1_plain", mean(overshoot_plain));
  json.set("overshoot_ratio", mean(overshoot_plain) > 0.0 ? mean(overshoot_onset) / mean(overshoot_plain)
                                                         : std::numeric_limits<double>::quiet_NaN());
  out << "\n(d) accuracy (jug_measuring into receiver_cup, fractions of the receiver)\n";
  printTable(out, {"material", "target", "tipping", "final", "|error|"}, rows);
  out << json.dump() << '\n';
  if (!settings.json.empty()) writeJsonFile(settings.json, json);
  return 0;
}

}  // namespace decant::bench
