#pragma once
// Entry points of the `decant bench` subcommands (one file each under benchmarks/). Each has its
// settings, a function that declares its options on the command line (CLI11), bound to those
// settings, and a run function over them that returns the exit code (2 for bad arguments). An
// unset std::optional takes the benchmark's default, which --quick may shorten.

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace decant::bench {

/// Options of `decant bench ik`.
struct IkBenchSettings {
  std::string robot = "iiwa14";      ///< --robot: a shipped robot or a .urdf file.
  bool all_robots = false;           ///< --all-robots: every shipped robot, one report each.
  std::optional<std::string> base;   ///< --base LINK: the chain's first link (needed with a .urdf).
  std::optional<std::string> tip;    ///< --tip LINK: the chain's last link (needed with a .urdf).
  std::optional<long> samples;       ///< --samples N: random configurations.
  std::uint64_t seed = 0;            ///< --seed S.
  bool quick = false;                ///< --quick.
  std::string json;                  ///< --json FILE (empty: none).
};
/// Adds `ik` to `decant bench`, its options bound to `settings`; returns the subcommand.
CLI::App* addIkBench(CLI::App& bench, IkBenchSettings& settings);
/// `decant bench ik`: the TRAC-IK protocol for decant and KDL; returns the exit code.
int runIkBench(const IkBenchSettings& settings, std::ostream& out);

/// Options of `decant bench collision`.
struct CollisionBenchSettings {
  std::optional<std::string> robot;  ///< --robot NAME (checked against the scene's robot when given).
  std::optional<std::string> scene;  ///< --scene NAME (default: the robot's default scene).
  std::optional<long> states;        ///< --states N: random robot states.
  std::uint64_t seed = 1;            ///< --seed S.
  bool quick = false;                ///< --quick.
  std::string json;                  ///< --json FILE (empty: none).
};
/// Adds `collision` to `decant bench`, its options bound to `settings`; returns the subcommand.
CLI::App* addCollisionBench(CLI::App& bench, CollisionBenchSettings& settings);
/// `decant bench collision`: FCL and Bullet full-state checks and their agreement; returns the exit code.
int runCollisionBench(const CollisionBenchSettings& settings, std::ostream& out);

/// Options of `decant bench cmaes`.
struct CmaesBenchSettings {
  std::optional<long> runs;          ///< --runs R: seeds per row.
  std::uint64_t seed = 0;            ///< --seed S: the first seed.
  bool quick = false;                ///< --quick.
  std::string json;                  ///< --json FILE (empty: none).
};
/// Adds `cmaes` to `decant bench`, its options bound to `settings`; returns the subcommand.
CLI::App* addCmaesBench(CLI::App& bench, CmaesBenchSettings& settings);
/// `decant bench cmaes`: evaluations to f < 1e-8 on the standard test functions; returns the exit code.
int runCmaesBench(const CmaesBenchSettings& settings, std::ostream& out);

/// Options of `decant bench experience`.
struct ExperienceBenchSettings {
  std::optional<long> entries;       ///< --entries N: entries in the searched store.
  std::optional<long> poison;        ///< --poison N: bad examples for the poisoning overhead.
  std::optional<long> queries;       ///< --queries Q: timed searches.
  std::optional<std::uint64_t> seed; ///< --seed S.
  bool quick = false;                ///< --quick.
  std::string json;                  ///< --json FILE (empty: none).
};
/// Adds `experience` to `decant bench`, its options bound to `settings`; returns the subcommand.
CLI::App* addExperienceBench(CLI::App& bench, ExperienceBenchSettings& settings);
/// `decant bench experience`: warm-start search latency and poisoning overhead; returns the exit code.
int runExperienceBench(const ExperienceBenchSettings& settings, std::ostream& out);

/// Options of `decant bench warmstart`.
struct WarmstartBenchSettings {
  std::optional<long> queries;       ///< --queries Q: queries of the drifting sequence.
  std::uint64_t seed = 1;            ///< --seed S.
  bool quick = false;                ///< --quick.
  std::string json;                  ///< --json FILE (empty: none).
};
/// Adds `warmstart` to `decant bench`, its options bound to `settings`; returns the subcommand.
CLI::App* addWarmstartBench(CLI::App& bench, WarmstartBenchSettings& settings);
/// `decant bench warmstart`: evaluations to 95 % of the best score, cold versus warm; returns the exit code.
int runWarmstartBench(const WarmstartBenchSettings& settings, std::ostream& out);

/// Options of `decant bench planners`.
struct PlannersBenchSettings {
  std::string robot = "iiwa14";      ///< --robot NAME.
  std::optional<long> situations;    ///< --situations N: random situations.
  std::uint64_t seed = 1;            ///< --seed S.
  std::string models;                ///< --models DIR: the containers (empty: the shipped ones).
  bool quick = false;                ///< --quick.
  bool verbose = false;              ///< --verbose: every failure on a feasible situation.
  std::string json;                  ///< --json FILE (empty: none).
};
/// Adds `planners` to `decant bench`, its options bound to `settings`; returns the subcommand.
CLI::App* addPlannersBench(CLI::App& bench, PlannersBenchSettings& settings);
/// `decant bench planners`: valid rate and time of every planner on random situations; returns the exit code.
int runPlannersBench(const PlannersBenchSettings& settings, std::ostream& out);

/// Options of `decant bench tactile`.
struct TactileBenchSettings {
  std::uint64_t seed = 1;            ///< --seed S.
  bool quick = false;                ///< --quick.
  std::string save_lifts;            ///< --save-lifts FILE.jsonl: the calibration holds (empty: not saved).
  std::string json;                  ///< --json FILE (empty: none).
};
/// Adds `tactile` to `decant bench`, its options bound to `settings`; returns the subcommand.
CLI::App* addTactileBench(CLI::App& bench, TactileBenchSettings& settings);
/// `decant bench tactile`: mass estimation, reactive grasping, rigidity and tactile servo; returns the exit code.
int runTactileBench(const TactileBenchSettings& settings, std::ostream& out);

/// Options of `decant bench success`.
struct SuccessBenchSettings {
  std::string robot = "iiwa14";      ///< --robot NAME.
  std::optional<long> trials;        ///< --trials N: random scenes.
  long episodes = 2;                 ///< --episodes E: passes over the same scenes, the store kept.
  std::uint64_t seed = 1;            ///< --seed S.
  std::optional<std::uint64_t> only; ///< --only I: trial I alone.
  std::string models;                ///< --models DIR: the containers (empty: the shipped ones).
  bool oracle = false;               ///< --oracle: the robot is told the simulator's truth.
  std::string sim = "kinematic";     ///< --sim kinematic|physics|both: which simulator runs the trials (both: the same scenes in each).
  int particles = 600;               ///< --particles N: the physics simulator's particles per fill (ParticleOptions::count).
  bool quick = false;                ///< --quick.
  bool verbose = false;              ///< --verbose: explain every failure.
  std::string json;                  ///< --json FILE (empty: none).
  std::string markdown;              ///< --markdown FILE (empty: none).
};
/// Adds `success` to `decant bench`, its options bound to `settings`; returns the subcommand.
CLI::App* addSuccessBench(CLI::App& bench, SuccessBenchSettings& settings);
/// `decant bench success`: the whole pouring procedure on random simulated scenes (seed 001 Table 3).
int runSuccessBench(const SuccessBenchSettings& settings, std::ostream& out);

/// Settings of the flow cross-check's tilting runs (`bench flow --cross-check`, `models calibrate-flow`).
struct CrossCheckSettings {
  std::vector<double> speeds_deg = {20.0, 40.0}; ///< --speeds: the rig's angular speeds [deg/s].
  int particles = 600;               ///< --particles N per run (the physics robot's default).
  int jobs = 2;                      ///< --jobs N: runs in parallel (each on one thread; the results do not depend on it).
  std::string dir;                   ///< --dir DIR: the models directory (empty: the shipped models).
  bool quick = false;                ///< --quick: two containers, rice and water, one speed, 150 particles.
};

/// Adds the cross-check's run options (--speeds, --particles, --jobs, --dir) to `command`.
void addCrossCheckOptions(CLI::App& command, CrossCheckSettings& settings);

/// Options of `decant bench flow`.
struct FlowBenchSettings {
  std::string robot = "iiwa14";      ///< --robot NAME.
  bool quick = false;                ///< --quick.
  bool cross_check = false;          ///< --cross-check: the particle runs against the analytic model instead.
  CrossCheckSettings rig;            ///< The cross-check's runs.
  std::string json;                  ///< --json FILE (empty: none).
};
/// Adds `flow` to `decant bench`, its options bound to `settings`; returns the subcommand.
CLI::App* addFlowBench(CLI::App& bench, FlowBenchSettings& settings);
/// `decant bench flow`: shaking skills (seed 001 Table 2), skill selection, phi learning and accuracy in simulation.
int runFlowBench(const FlowBenchSettings& settings, std::ostream& out);

/// `decant bench flow --cross-check`: every shipped source and material tilted in the physics
/// simulator against the analytic flow model, before and after a calibration fitted on half the
/// containers, reported on the other half (benchmarks/bench_flow_cross_check.cpp).
int runFlowCrossCheck(const FlowBenchSettings& settings, std::ostream& out);

/// Options of `decant models calibrate-flow`.
struct CalibrateFlowSettings {
  CrossCheckSettings rig;            ///< The particle runs (over every supported source).
  bool write = false;                ///< --write: write the fits into DIR/materials/NAME.yaml (else print them).
};
/// `decant models calibrate-flow`: fits every solid material's flow constants to its particle runs
/// on every supported source and writes them to the material YAMLs.
int runCalibrateFlow(const CalibrateFlowSettings& settings, std::ostream& out);

/// Options of `decant bench service`.
struct ServiceBenchSettings {
  std::optional<long> clients;       ///< --clients C: concurrent clients.
  std::optional<long> seconds;       ///< --seconds T: length of each phase.
  std::optional<long> evaluations;   ///< --evaluations N: each query's evaluation budget.
  bool no_store = false;             ///< --no-store: the server without an experience store.
  std::string server;                ///< --server HOST:PORT: an external server (empty: one started here).
  bool quick = false;                ///< --quick.
  std::string json;                  ///< --json FILE (empty: none).
};
/// Adds `service` to `decant bench`, its options bound to `settings`; returns the subcommand.
CLI::App* addServiceBench(CLI::App& bench, ServiceBenchSettings& settings);
/// `decant bench service`: concurrent gRPC clients against a loopback server (issue 7 §3).
int runServiceBench(const ServiceBenchSettings& settings, std::ostream& out);

/// Options of `decant bench hostile`.
struct HostileBenchSettings {
  std::optional<long> clients;       ///< --clients C: concurrent clients.
  std::optional<long> seconds;       ///< --seconds T: length of the run.
  std::uint64_t seed = 1;            ///< --seed S: the request pool and the clients' draws.
  bool quick = false;                ///< --quick.
  std::string json;                  ///< --json FILE (empty: none).
};
/// Adds `hostile` to `decant bench`, its options bound to `settings`; returns the subcommand.
CLI::App* addHostileBench(CLI::App& bench, HostileBenchSettings& settings);
/// `decant bench hostile`: mixed valid and invalid traffic against a loopback server (issue 21);
/// returns 1 when an invalid request was accepted or misanswered, an answer was INTERNAL, or a call hung.
int runHostileBench(const HostileBenchSettings& settings, std::ostream& out);

/// Declares `--json FILE` on a benchmark's subcommand, bound to `path`.
void addJsonOption(CLI::App& command, std::string& path);
/// Declares `--seed S` on a benchmark's subcommand, bound to `seed` (its default shown in the help).
void addSeedOption(CLI::App& command, std::uint64_t& seed, const std::string& description);
/// Declares `--robot NAME` (a shipped robot) on a benchmark's subcommand, bound to `robot` (its
/// default shown in the help).
void addRobotOption(CLI::App& command, std::string& robot, const std::string& description);
/// Adds --models DIR: a folder of container YAMLs (or a models directory) used instead of the shipped containers.
void addModelsOption(CLI::App& command, std::string& models);
/// Declares a count option `NAME VALUE` (an integer > 0) on a benchmark's subcommand, bound to
/// `count`; the help gives its default and, when --quick changes it, --quick's.
void addCountOption(CLI::App& command, const std::string& name, const std::string& value, std::optional<long>& count,
                    const std::string& description, long standard, std::optional<long> quick);

/// The settings of every `decant bench` subcommand.
struct BenchSettings {
  IkBenchSettings ik;                ///< `decant bench ik`.
  CollisionBenchSettings collision;  ///< `decant bench collision`.
  CmaesBenchSettings cmaes;          ///< `decant bench cmaes`.
  ExperienceBenchSettings experience;///< `decant bench experience`.
  WarmstartBenchSettings warmstart;  ///< `decant bench warmstart`.
  PlannersBenchSettings planners;    ///< `decant bench planners`.
  TactileBenchSettings tactile;      ///< `decant bench tactile`.
  SuccessBenchSettings success;      ///< `decant bench success`.
  FlowBenchSettings flow;            ///< `decant bench flow`.
  ServiceBenchSettings service;      ///< `decant bench service`.
  HostileBenchSettings hostile;      ///< `decant bench hostile`.
};
/// Adds `decant bench` and every benchmark to `app`, their options bound to `settings`; returns `bench`.
CLI::App* addBenchCommand(CLI::App& app, BenchSettings& settings);
/// Runs the benchmark the command line selected under `bench` (parsed); returns the exit code.
int runBenchCommand(const CLI::App& bench, const BenchSettings& settings, std::ostream& out);

}  // namespace decant::bench
