// `decant bench planners`: every planner on random situations drawn from a documented
// distribution, cold and then warm-started from the store the cold pass filled.
//
// Distribution (per robot, around its default scene; every draw from one seeded stream):
// - source: uniform over the source containers in models/ that this robot's gripper can hold by the
//   seed's rules (width <= 0.08 m, and some level grasp keeps 0.03 m between fingers and mouth
//   with the hand above the container's base; geometry alone, the excluded ones are listed);
//   position uniform within
//   kSourceSpread of the scene's source position on the table, yaw uniform in [-pi, pi).
// - receiver: uniform over the receivers; position uniform within kReceiverSpread of the scene's
//   receiver position, yaw uniform; redrawn until source and receiver stand kMinGap apart.
// - the scene's obstacles stay where they are; draws where the robot's start state collides with
//   the new containers are redrawn.
// - every kInfeasibleEvery-th situation is made infeasible by construction, before any planner
//   runs: for the grasp the source is moved kBeyondReach further from the base (out of reach);
//   for the pouring location the receiver is enclosed by a tight box (walls, and a lid block filling
//   every height a pouring location can take); for paths the target is moved kBeyondReach further out.
// - pouring-location situations hold the source with a grasp the grasp planner found for that
//   situation (a situation whose grasp cannot be planned is redrawn); the robot stands at the grasp;
//   a source held by its handle may tip about the fingers' closing axis, as the procedure lets it.
//   Pairs where the source, tilted by its initial pouring angle with its lip the planner's raise
//   above the receiver's mouth, would reach below the table top are redrawn (geometry only; a tall
//   bottle cannot start pouring 3 cm above a plate).
// - path queries start at the scene's initial joints and end at the pre-grasp pose the grasp
//   planner found for a random situation, with its joints as the goal (as an executive chains them).
// - warm pass: each situation perturbed by up to kWarmShift in position and kWarmTurn in yaw (path
//   queries keep their target; their start is the scene's), planned again with the store that holds
//   every success of the cold pass. Only the Hermite path row stores experiences.

#include "bench_common.hpp"
#include "benches.hpp"
#include "situation_generator.hpp"

#include "decant/core/error.hpp"
#include "decant/core/random.hpp"
#include "decant/core/units.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/learners/optimizer_stack.hpp"
#include "decant/model/model_library.hpp"
#include "decant/planners/grasp_planner.hpp"
#include "decant/planners/path_planner.hpp"
#include "decant/planners/pour_planner.hpp"
#include "decant/planners/spreading_planner.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace decant::bench {
namespace {

constexpr long kDefaultSituations = 200;
constexpr long kQuickSituations = 10;

/// One planner's measurements over the situations.
struct Row {
  /// An empty row for the planner of this name.
  explicit Row(std::string name) : planner(std::move(name)) {}

  std::string planner;
  long situations = 0, feasible = 0, valid = 0, valid_on_infeasible = 0;
  std::vector<double> ms, evals, warm_evals, warm_ms;
  std::map<std::string, long> statuses;

  std::ostream* log = nullptr;  ///< When set (--verbose), failures on feasible situations are printed.

  void add(bool feasible_situation, const PlanResult& result, const Situation& situation) {
    const PlanReport& report = result.report;
    if (log != nullptr && feasible_situation && !result.ok())
      *log << planner << " " << situations << ": " << situation.source.name << " -> " << situation.receiver.name << ": "
           << toString(result.status) << ": " << report.message << '\n';
    ++situations;
    feasible += feasible_situation;
    if (result.ok()) (feasible_situation ? valid : valid_on_infeasible) += 1;
    ms.push_back(1e3 * report.seconds);
    evals.push_back(static_cast<double>(report.statistics.evaluations));
    ++statuses[toString(result.status)];
  }
  void addWarm(const PlanResult& result) {
    warm_evals.push_back(static_cast<double>(result.report.statistics.evaluations));
    warm_ms.push_back(1e3 * result.report.seconds);
  }
  Json json() const {
    Json j;
    j.set("planner", planner);
    j.set("situations", situations);
    j.set("feasible", feasible);
    j.set("valid", valid);
    j.set("valid_rate_on_feasible", feasible ? double(valid) / double(feasible) : 0.0);
    j.set("valid_on_infeasible", valid_on_infeasible);
    j.set("median_ms", median(ms));
    j.set("p90_ms", nearestRankQuantile(ms, 0.9));
    j.set("median_evals", median(evals));
    j.set("warm_median_evals", median(warm_evals));
    j.set("warm_median_ms", median(warm_ms));
    Json s;
    for (const auto& [name, count] : statuses) s.set(name, count);
    j.set("statuses", s);
    return j;
  }

};

/// Plans request(index, situation, seed, store) cold on every situation with `planner`, stores
/// each success as an experience of the problem its request posed, then plans again warm on
/// perturbed copies.
template <typename PlannerType, typename MakeRequest>
void measure(Row& row, PlannerType& planner, const KinematicModel& model, SituationGenerator& generator,
             const std::vector<Labelled>& situations, ExperienceStore* store, const std::string& robot,
             const MakeRequest& request) {
  std::vector<bool> stored(situations.size(), false);
  for (std::size_t i = 0; i < situations.size(); ++i) {
    const auto r = request(i, situations[i].situation, static_cast<std::uint64_t>(i), nullptr);
    const auto result = planner.solve(r);
    row.add(situations[i].feasible, result, situations[i].situation);
    // An OMPL path has no parameters to store: only the optimizing planners' plans are experiences.
    if (store != nullptr && result.ok() && result.parameters.size() > 0) {
      recordSuccess(*store, describeProblem(model, r), result.parameters, result.score, robot);
      stored[i] = true;
    }
  }
  if (store == nullptr) return;
  for (std::size_t i = 0; i < situations.size(); ++i) {
    if (!stored[i]) continue;
    const Situation perturbed = generator.perturb(situations[i].situation);
    row.addWarm(planner.solve(request(i, perturbed, static_cast<std::uint64_t>(i) + 1000003u, store)));
  }
}

}  // namespace

CLI::App* addPlannersBench(CLI::App& bench, PlannersBenchSettings& settings) {
  CLI::App* planners = bench.add_subcommand(
      "planners", "valid rate, time and evaluations of every planner on random situations, cold and warm");
  addRobotOption(*planners, settings.robot, "a shipped robot; its default scene is the base situation");
  addModelsOption(*planners, settings.models);
  addCountOption(*planners, "--situations", "N", settings.situations, "random situations, a tenth of them infeasible",
                 kDefaultSituations, kQuickSituations);
  addSeedOption(*planners, settings.seed, "seeds the situations and the planners");
  planners->add_flag("--quick", settings.quick, "a short run: " + std::to_string(kQuickSituations) + " situations");
  planners->add_flag("--verbose", settings.verbose, "print every failure on a feasible situation");
  addJsonOption(*planners, settings.json);
  return planners;
}

int runPlannersBench(const PlannersBenchSettings& settings, std::ostream& out) {
  try {
    const long count = settings.situations.value_or(settings.quick ? kQuickSituations : kDefaultSituations);
    const unsigned long long seed = settings.seed;
    const std::string robot = settings.robot;
    const ModelLibrary library;
    const SceneModel scene = library.scene(robot + "_default");
    const auto model = std::make_shared<KinematicModel>(library.robot(scene.robot));
    PlannerContext context(model);
    GraspPlanner grasp_planner(context);
    SituationGenerator generator(library, scene, *model, seed, benchContainers(library, settings.models));
    const auto infeasible = [](long i) { return i % kInfeasibleEvery == kInfeasibleEvery - 1; };

    // Grasp situations.
    std::vector<Labelled> grasps;
    for (long i = 0; i < count; ++i) {
      Labelled l{generator.draw(), !infeasible(i)};
      if (!l.feasible) l.situation.source_pose.translation() = generator.beyondReach(l.situation.source_pose.translation());
      grasps.push_back(l);
    }
    // Pouring situations: a feasible draw grasped by the grasp planner (construction, not measurement).
    std::vector<Labelled> pours;
    std::vector<GraspFamily> held_by;  // a handle or the rim: the pour may tip as the procedure lets it (PourParameters)
    for (long i = 0; i < count; ++i) {
      for (int attempt = 0;; ++attempt) {
        if (attempt == kMaxRedraws) throw Error("bench planners: no graspable situation found for a pour");
        Situation s = generator.draw();
        if (!generator.pourable(s)) continue;
        GraspRequest request;
        request.situation = s;
        request.stack.seed = static_cast<std::uint64_t>(7 * i + attempt);
        const GraspPlan grasp = grasp_planner.solve(request);
        if (!grasp.ok()) continue;
        s.joints = grasp.grasp_joints;
        s.gripper_opening = grasp.close_opening;
        s.source_in_tool = grasp.source_in_tool;
        Labelled l{s, !infeasible(i)};
        if (!l.feasible) l.situation.obstacles = SituationGenerator::enclosure(s);
        pours.push_back(l);
        held_by.push_back(grasp.family);
        break;
      }
    }
    // Path situations: from the scene's start to the pre-grasp pose (and joints) the grasp planner
    // found for a random situation (construction, not measurement).
    std::vector<Labelled> paths;
    std::vector<Pose> targets;
    std::vector<Eigen::VectorXd> target_joints;
    for (long i = 0; i < count; ++i) {
      for (int attempt = 0;; ++attempt) {
        if (attempt == kMaxRedraws) throw Error("bench planners: no graspable situation found for a path");
        const Situation s = generator.draw();
        GraspRequest request;
        request.situation = s;
        request.stack.seed = static_cast<std::uint64_t>(11 * i + attempt);
        const GraspPlan grasp = grasp_planner.solve(request);
        if (!grasp.ok()) continue;
        Pose target = grasp.pregrasp_pose;
        if (infeasible(i)) target.translation() = generator.beyondReach(target.translation());
        paths.push_back({s, !infeasible(i)});
        targets.push_back(target);
        target_joints.push_back(infeasible(i) ? Eigen::VectorXd() : grasp.pregrasp_joints);
        break;
      }
    }
    long infeasible_count = 0;
    for (long i = 0; i < count; ++i) infeasible_count += infeasible(i);

    SqliteExperienceStore grasp_store(":memory:"), pour_store(":memory:"), path_store(":memory:");
    Row grasp_row("grasp"), pour_row("pour"), hermite_row("path_hermite"), path_row("path"), ompl_row("ompl");
    if (settings.verbose)
      for (Row* r : {&grasp_row, &pour_row, &hermite_row, &path_row, &ompl_row}) r->log = &out;

    measure(grasp_row, grasp_planner, *model, generator, grasps, &grasp_store, robot,
            [](std::size_t, const Situation& situation, std::uint64_t s, const ExperienceStore* store) {
              GraspRequest r;
              r.situation = situation;
              r.stack.seed = s;
              r.store = store;
              return r;
            });
    PourPlanner pour_planner(context);
    measure(pour_row, pour_planner, *model, generator, pours, &pour_store, robot,
            [&](std::size_t i, const Situation& situation, std::uint64_t s, const ExperienceStore* store) {
              PourRequest r;
              r.situation = situation;
              r.parameters.tip_about_closing_axis = held_by[i] != GraspFamily::Body;
              r.parameters.tip_away_from_fingers = held_by[i] == GraspFamily::Rim;
              r.stack.seed = s;
              r.store = store;
              return r;
            });
    PathPlanner path_planner(context);
    const auto pathRun = [&](PathMethod method, Row& row, ExperienceStore* store) {
      measure(row, path_planner, *model, generator, paths, store, robot,
              [&](std::size_t i, const Situation& situation, std::uint64_t s, const ExperienceStore* st) {
                PathRequest r;
                r.situation = situation;
                r.target = targets[i];
                r.target_joints = target_joints[i];
                r.method = method;
                r.stack.seed = s;
                r.store = st;
                r.gripper_opening = situation.gripper_opening;
                return r;
              });
    };
    pathRun(PathMethod::Hermite, hermite_row, &path_store);
    pathRun(PathMethod::Auto, path_row, nullptr);
    pathRun(PathMethod::Ompl, ompl_row, nullptr);

    // Spreading over each receiver's surface polygon (no search; reported for completeness).
    Json spreading;
    for (const ContainerModel& c : generator.receivers()) {
      SpreadingRequest request;
      for (const Vec3& p : c.mouth) request.polygon.emplace_back(p.x(), p.y());
      const SpreadingPlan plan = SpreadingPlanner().solve(request);
      spreading.set(c.name, plan.covered_fraction);
    }

    const std::vector<const Row*> rows{&grasp_row, &pour_row, &hermite_row, &path_row, &ompl_row};
    std::vector<std::vector<std::string>> table;
    std::vector<Json> json_rows;
    for (const Row* r : rows) {
      const Json j = r->json();
      json_rows.push_back(j);
      table.push_back({r->planner, std::to_string(r->situations), std::to_string(r->feasible), std::to_string(r->valid),
                       fixed(r->feasible ? double(r->valid) / double(r->feasible) : 0.0, 3), fixed(median(r->ms), 2),
                       fixed(nearestRankQuantile(r->ms, 0.9), 2), fixed(median(r->evals), 0), fixed(median(r->warm_evals), 0)});
    }
    out << "Planners on " << count << " random situations per planner (" << robot << ", seed " << seed << ", "
        << infeasible_count << " infeasible by construction):\n";
    printTable(out, {"planner", "situations", "feasible", "valid", "valid_rate", "median_ms", "p90_ms", "median_evals",
                     "warm_median_evals"},
               table);
    Json json;
    json.set("robot", robot);
    json.set("situations", count);
    json.set("seed", static_cast<long long>(seed));
    json.set("infeasible_fraction", double(infeasible_count) / double(count));
    json.set("planners", json_rows);
    std::string excluded;
    for (const Exclusion& e : generator.excluded()) excluded += (excluded.empty() ? "" : ",") + e.name;
    json.set("excluded_sources", excluded);
    json.set("spreading_covered_fraction", spreading);
    json.set("models", settings.models.empty() ? library.directory() + "/containers" : settings.models);
    std::map<std::string, long> feasible_scenes;
    for (const std::vector<Labelled>* set : {&grasps, &pours, &paths})
      for (const Labelled& l : *set)
        if (l.feasible) ++feasible_scenes[l.situation.source.name], ++feasible_scenes[l.situation.receiver.name];
    json.set("containers", containerUsage(generator, feasible_scenes));
    if (!settings.json.empty()) writeJsonFile(settings.json, json);
    out << json.dump() << '\n';
    return 0;
  } catch (const InvalidArgument& e) {
    std::cerr << "decant bench planners: " << e.what() << '\n';
    return 2;
  }
}

}  // namespace decant::bench
