// `decant bench ik`: inverse kinematics under the TRAC-IK protocol (REFERENCE §6): random joint
// configurations inside the limits, their FK poses as targets, 1e-5 tolerance, 5 ms timeout, seeded
// at the mid-limit pose; decant's IkSolver beside KDL's ChainIkSolverPos_NR_JL in the same run.
// Every answer is checked independently by KDL's forward kinematics before it counts as solved.
// The 5 ms budget is thread CPU time for both solvers (IkRequest::timeout), so a benchmark thread
// descheduled on a busy machine is not charged for the time it waits; the wall-clock rate is
// reported beside it. --all-robots runs every shipped robot, one report each.

#include "bench_common.hpp"
#include "benches.hpp"

#include "decant/core/error.hpp"
#include "decant/core/stopwatch.hpp"
#include "decant/core/units.hpp"
#include "decant/kinematics/inverse_kinematics.hpp"
#include "decant/model/model_library.hpp"

#include <CLI/CLI.hpp>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

namespace decant::bench {

namespace {

/// TRAC-IK protocol (REFERENCE §6): position and rotation tolerance [m, rad].
constexpr double kTolerance = 1e-5;
/// TRAC-IK protocol (REFERENCE §6): budget per query [s], in thread CPU time.
constexpr double kTimeout = 0.005;
/// TRAC-IK protocol (REFERENCE §6): number of random targets.
constexpr long kDefaultSamples = 10000;
/// Samples of --quick.
constexpr long kQuickSamples = 1000;
/// KDL has no unbounded joints in NR_JL: continuous joints get one turn either way.
constexpr double kKdlContinuousLimit = 2.0 * kPi;
/// KDL's solver stops on iterations only; its cap is set so that a failing query runs this many
/// times the timeout, so no query that could finish in time is cut short by the cap.
constexpr double kKdlIterationMargin = 2.0;
/// Rounds of calibration queries; the fastest round counts.
constexpr int kKdlCalibrationRounds = 5;
/// Queries per calibration round, timed to estimate KDL's cost per iteration.
constexpr int kKdlCalibrationQueries = 10;
/// [m] distance of the calibration target, beyond any arm's reach.
constexpr double kCalibrationDistance = 100.0;
/// Iterations per calibration query.
constexpr unsigned kKdlCalibrationIterations = 200;
constexpr int kExitOk = 0;
constexpr int kExitBadArguments = 2;

/// Per-solver tallies over the run.
struct Tally {
  long solved = 0;       // verified, within the budget in thread CPU time
  long solved_wall = 0;  // verified, within the budget in wall time as well
  std::vector<double> milliseconds;      // thread CPU time of every sample, solved or not
  std::vector<double> wall_milliseconds; // wall time of every sample
  Json json(long samples) const {
    const auto rate = [&](long count) {
      return samples > 0 ? static_cast<double>(count) / static_cast<double>(samples) : 0.0;
    };
    Json out;
    out.set("solve_rate", rate(solved));
    out.set("median_ms", median(milliseconds));
    out.set("mean_ms", mean(milliseconds));
    out.set("solved", static_cast<long long>(solved));
    out.set("solve_rate_wall", rate(solved_wall));
    out.set("median_wall_ms", median(wall_milliseconds));
    return out;
  }
};

KDL::JntArray toKdl(const Eigen::VectorXd& q) {
  KDL::JntArray out(static_cast<unsigned>(q.size()));
  out.data = q;
  return out;
}

KDL::Frame toKdl(const Pose& pose) {
  const Eigen::Matrix3d& r = pose.linear();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                    KDL::Vector(pose.translation().x(), pose.translation().y(), pose.translation().z()));
}

/// The KDL chain of the robot, parsed by kdl_parser from the URDF the model came from. A
/// parametric gripper is not in the URDF: KDL's chain then ends at its flange, and the generated
/// fixed joints from the flange to the tool frame are appended from the model.
KDL::Chain kdlChain(const RobotModel& robot) {
  KDL::Tree tree;
  if (!kdl_parser::treeFromFile(robot.source_file, tree))
    throw Error("bench ik: kdl_parser could not read '" + robot.source_file + "'");
  const bool generated_tip = robot.gripper && robot.gripper->parametric && robot.tip_link == ParametricGripperNames::tool_frame;
  const std::string& urdf_tip = generated_tip ? robot.gripper->parametric->flange : robot.tip_link;
  KDL::Chain chain;
  if (!tree.getChain(robot.base_link, urdf_tip, chain))
    throw Error("bench ik: KDL finds no chain " + robot.base_link + " -> " + urdf_tip);
  if (!generated_tip) return chain;
  std::vector<int> generated;
  for (int link = robot.linkIndex(robot.tip_link); robot.links[static_cast<std::size_t>(link)].name != urdf_tip;) {
    const int joint = robot.links[static_cast<std::size_t>(link)].parent_joint;
    generated.insert(generated.begin(), joint);
    link = robot.joints[static_cast<std::size_t>(joint)].parent_link;
  }
  for (const int j : generated) {
    const JointModel& joint = robot.joints[static_cast<std::size_t>(j)];
    if (joint.movable()) throw Error("bench ik: generated joint '" + joint.name + "' on the chain is not fixed");
    chain.addSegment(KDL::Segment(robot.links[static_cast<std::size_t>(joint.child_link)].name,
                                  KDL::Joint(joint.name, KDL::Joint::None), toKdl(joint.origin)));
  }
  return chain;
}

/// The independent check of an answer: within limits, and KDL's FK within tolerance of the target.
bool verified(const KinematicModel& model, KDL::ChainFkSolverPos_recursive& fk, const Eigen::VectorXd& q,
              const KDL::Frame& target) {
  if (!model.withinLimits(q)) return false;
  KDL::Frame reached;
  if (fk.JntToCart(toKdl(q), reached) < 0) return false;
  const KDL::Twist error = KDL::diff(reached, target);
  return error.vel.Norm() <= kTolerance && error.rot.Norm() <= kTolerance;
}

/// The robot named by --robot (a shipped name or a .urdf path with --base/--tip).
RobotModel loadBenchRobot(const IkBenchSettings& settings) {
  const std::string& robot = settings.robot;
  const bool is_urdf = robot.size() > 5 && robot.compare(robot.size() - 5, 5, ".urdf") == 0;
  if (is_urdf) {
    require(settings.base && settings.tip, "--robot", "a .urdf robot needs --base LINK and --tip LINK");
    return loadUrdf(robot, *settings.base, *settings.tip);
  }
  RobotModel model = ModelLibrary().robot(robot);
  if (settings.base || settings.tip) {
    // Another chain of the same URDF.
    RobotModel rechained = loadUrdf(model.source_file, settings.base.value_or(model.base_link), settings.tip.value_or(model.tip_link));
    rechained.name = model.name;
    return rechained;
  }
  return model;
}

/// One robot's run; prints its table and JSON line and returns the JSON.
Json runRobot(const IkBenchSettings& settings, const RobotModel& robot, std::ostream& out) {
  const long samples = settings.samples.value_or(settings.quick ? kQuickSamples : kDefaultSamples);
  const unsigned long long seed = settings.seed;

  const KinematicModel model(robot);
  const int dof = model.dof();
  require(dof > 0, "--robot", "the chain has no movable joints");
  const KDL::Chain chain = kdlChain(model.robot());
  if (chain.getNrOfJoints() != static_cast<unsigned>(dof))
    throw Error("bench ik: KDL's chain has " + std::to_string(chain.getNrOfJoints()) + " joints, decant's " +
                std::to_string(dof));
  for (unsigned segment = 0, variable = 0; segment < chain.getNrOfSegments(); ++segment) {
    const KDL::Joint& joint = chain.getSegment(segment).getJoint();
    if (joint.getType() == KDL::Joint::None) continue;
    if (joint.getName() != model.jointNames()[variable])
      throw Error("bench ik: KDL's joint " + std::to_string(variable) + " is '" + joint.getName() + "', decant's '" +
                  model.jointNames()[variable] + "'");
    ++variable;
  }

  // KDL: Newton-Raphson with joint limits (continuous joints +-2 pi), pseudo-inverse velocity IK.
  KDL::JntArray kdl_lower(static_cast<unsigned>(dof)), kdl_upper(static_cast<unsigned>(dof));
  for (int i = 0; i < dof; ++i) {
    kdl_lower(static_cast<unsigned>(i)) = model.isContinuous(i) ? -kKdlContinuousLimit : model.lowerLimits()[i];
    kdl_upper(static_cast<unsigned>(i)) = model.isContinuous(i) ? kKdlContinuousLimit : model.upperLimits()[i];
  }
  KDL::ChainFkSolverPos_recursive kdl_fk(chain);
  KDL::ChainFkSolverPos_recursive check_fk(chain);
  KDL::ChainIkSolverVel_pinv kdl_velocity(chain);
  const KDL::JntArray kdl_seed = toKdl(model.midConfiguration());

  KinematicData data(model);
  // Calibrate the iteration cap: a target far outside the workspace makes KDL run every iteration,
  // which times one iteration on this machine (the measured targets are not involved). The fastest
  // of a few rounds is used, so a busy machine during calibration does not shorten the cap.
  unsigned kdl_max_iterations = 0;
  {
    KDL::ChainIkSolverPos_NR_JL probe(chain, kdl_lower, kdl_upper, kdl_fk, kdl_velocity, kKdlCalibrationIterations,
                                      kTolerance);
    const KDL::Frame unreachable(KDL::Vector(kCalibrationDistance, 0.0, 0.0));
    KDL::JntArray answer(static_cast<unsigned>(dof));
    double per_iteration = std::numeric_limits<double>::infinity();
    for (int round = 0; round < kKdlCalibrationRounds; ++round) {
      const ThreadCpuStopwatch watch;
      for (int i = 0; i < kKdlCalibrationQueries; ++i) probe.CartToJnt(kdl_seed, unreachable, answer);
      per_iteration = std::min(per_iteration, watch.seconds() / (kKdlCalibrationQueries * kKdlCalibrationIterations));
    }
    kdl_max_iterations = static_cast<unsigned>(std::ceil(kKdlIterationMargin * kTimeout / std::max(per_iteration, 1e-9)));
  }
  KDL::ChainIkSolverPos_NR_JL kdl_ik(chain, kdl_lower, kdl_upper, kdl_fk, kdl_velocity, kdl_max_iterations, kTolerance);

  IkSolver solver(model);
  Tally decant_tally, kdl_tally;
  decant_tally.milliseconds.reserve(static_cast<std::size_t>(samples));
  kdl_tally.milliseconds.reserve(static_cast<std::size_t>(samples));
  RandomStream random(seed);
  KDL::JntArray kdl_answer(static_cast<unsigned>(dof));
  for (long sample = 0; sample < samples; ++sample) {
    const Pose target = tipPose(model, data, model.randomConfiguration(random));
    const KDL::Frame kdl_target = toKdl(target);

    IkRequest request;
    request.target = target;
    request.seed = model.midConfiguration();
    request.position_tolerance = kTolerance;
    request.rotation_tolerance = kTolerance;
    request.timeout = kTimeout;
    request.random_seed = (seed << 32) ^ static_cast<unsigned long long>(sample);
    const Stopwatch decant_wall;
    const ThreadCpuStopwatch decant_cpu;
    const IkResult result = solver.solve(request);
    const double decant_seconds = decant_cpu.seconds();
    const double decant_wall_seconds = decant_wall.seconds();
    decant_tally.milliseconds.push_back(1e3 * decant_seconds);
    decant_tally.wall_milliseconds.push_back(1e3 * decant_wall_seconds);
    if (result.ok() && decant_seconds <= kTimeout && verified(model, check_fk, result.q, kdl_target)) {
      ++decant_tally.solved;
      if (decant_wall_seconds <= kTimeout) ++decant_tally.solved_wall;
    }

    const Stopwatch kdl_wall;
    const ThreadCpuStopwatch kdl_cpu;
    const int kdl_status = kdl_ik.CartToJnt(kdl_seed, kdl_target, kdl_answer);
    const double kdl_seconds = kdl_cpu.seconds();
    const double kdl_wall_seconds = kdl_wall.seconds();
    const bool kdl_solved =
        kdl_status >= 0 && kdl_seconds <= kTimeout && verified(model, check_fk, kdl_answer.data, kdl_target);
    // A time-limited KDL would have given up at the timeout: charge a failure no more than that.
    kdl_tally.milliseconds.push_back(1e3 * (kdl_solved ? kdl_seconds : std::min(kdl_seconds, kTimeout)));
    kdl_tally.wall_milliseconds.push_back(1e3 * (kdl_solved ? kdl_wall_seconds : std::min(kdl_wall_seconds, kTimeout)));
    if (kdl_solved) {
      ++kdl_tally.solved;
      if (kdl_wall_seconds <= kTimeout) ++kdl_tally.solved_wall;
    }
  }

  const auto row = [&](const char* name, const Tally& tally, const std::string& note) {
    return std::vector<std::string>{name,
                                    std::to_string(tally.solved) + "/" + std::to_string(samples),
                                    fixed(100.0 * static_cast<double>(tally.solved) / static_cast<double>(samples), 2),
                                    fixed(median(tally.milliseconds), 4),
                                    fixed(mean(tally.milliseconds), 4),
                                    note};
  };
  out << "IK under the TRAC-IK protocol: robot " << model.robot().name << " (" << model.robot().base_link << " -> "
      << model.robot().tip_link << ", " << dof << " dof), " << samples << " random targets, seed " << seed
      << ", tolerance " << kTolerance << ", timeout " << 1e3 * kTimeout << " ms thread CPU time, mid-limit seed.\n"
      << "Times are thread CPU time over all samples, solved or not (KDL's failures charged at most the timeout, as a\n"
      << "time-limited KDL would stop there). An answer counts when KDL's FK confirms it within tolerance and limits,\n"
      << "in time; the JSON's solve_rate_wall also requires it within the timeout in wall time.\n";
  printTable(out, {"solver", "solved", "rate %", "median ms", "mean ms", "notes"},
             {row("decant", decant_tally, "DLS Newton + SLSQP, random restarts"),
              row("kdl", kdl_tally, "ChainIkSolverPos_NR_JL, maxiter " + std::to_string(kdl_max_iterations))});

  Json json;
  json.set("robot", model.robot().name);
  json.set("dof", static_cast<long long>(dof));
  json.set("samples", static_cast<long long>(samples));
  json.set("decant", decant_tally.json(samples));
  json.set("kdl", kdl_tally.json(samples).set("max_iterations", static_cast<long long>(kdl_max_iterations)));
  out << json.dump() << '\n';
  return json;
}

int run(const IkBenchSettings& settings, std::ostream& out) {
  if (!settings.all_robots) {
    const Json json = runRobot(settings, loadBenchRobot(settings), out);
    if (!settings.json.empty()) writeJsonFile(settings.json, json);
    return kExitOk;
  }
  require(!settings.base && !settings.tip, "--all-robots", "runs the shipped chains; --base and --tip need --robot");
  const ModelLibrary library;
  std::vector<Json> reports;
  for (const std::string& name : library.robotNames()) {
    reports.push_back(runRobot(settings, library.robot(name), out));
    out << '\n';
  }
  if (!settings.json.empty()) writeJsonFile(settings.json, Json().set("robots", reports));
  return kExitOk;
}

}  // namespace

CLI::App* addIkBench(CLI::App& bench, IkBenchSettings& settings) {
  CLI::App* ik = bench.add_subcommand("ik", "inverse kinematics under the TRAC-IK protocol, decant beside KDL");
  ik->add_option("--robot", settings.robot, "a shipped robot, or a .urdf file with --base and --tip (default " + settings.robot + ")")
      ->type_name("NAME|FILE.urdf");
  ik->add_flag("--all-robots", settings.all_robots, "every shipped robot in turn, one report (and JSON line) each");
  ik->add_option("--base", settings.base, "the chain's first link (default: the shipped robot's)")->type_name("LINK");
  ik->add_option("--tip", settings.tip, "the chain's last link (default: the shipped robot's)")->type_name("LINK");
  addCountOption(*ik, "--samples", "N", settings.samples, "random configurations inside the limits, their tool poses the targets",
                 kDefaultSamples, kQuickSamples);
  addSeedOption(*ik, settings.seed, "seeds the random configurations");
  ik->add_flag("--quick", settings.quick, "a short run: " + std::to_string(kQuickSamples) + " samples");
  addJsonOption(*ik, settings.json);
  return ik;
}

int runIkBench(const IkBenchSettings& settings, std::ostream& out) {
  try {
    return run(settings, out);
  } catch (const InvalidArgument& error) {
    std::cerr << "decant bench ik: " << error.what() << '\n';
    return kExitBadArguments;
  }
}

}  // namespace decant::bench
