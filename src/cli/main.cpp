// The `decant` command line: the planning server, its client, the experience-store tools,
// benchmarks and model tools.

#include "decant/core/error.hpp"
#include "decant/model/model_error.hpp"
#include "decant/model/model_library.hpp"

#include "commands.hpp"

#ifdef DECANT_WITH_BENCH
#include "benches.hpp"
#endif

#include <iostream>
#include <string>
#include <vector>

namespace {

constexpr int kExitUsage = 2;
constexpr int kExitModelError = 3;

#ifdef DECANT_WITH_BENCH
constexpr const char* kBenchNames = "expects ik, collision, cmaes, experience, warmstart, planners, tactile, success, flow or service";
#endif

void usage(std::ostream& out) {
  out << "usage: decant <command> [options]\n"
         "\n"
         "commands:\n"
         "  serve [--config FILE] [--listen HOST:PORT] [--store FILE] [--workers N]\n"
         "      the gRPC planning service (docs/service.md); loopback only unless configured\n"
         "  plan grasp|pour|path|regrasp|spreading --scene FILE|NAME [--server HOST:PORT] [--json] [...]\n"
         "      plan against a running server (or in this process without --server); `decant plan help`\n"
         "  report grasp|pour|path|regrasp --scene FILE|NAME --parameters P,.. (--success | --stage S) [...]\n"
         "      report an executed plan's outcome: a success warm-starts, a failure poisons; `decant report help`\n"
         "  store export|import|stats|prune --store FILE [...]\n"
         "      the experience store: JSON lines out and in, counts, pruning by age or count; `decant store help`\n"
         "  tactile calibrate --lifts FILE.jsonl --out FILE.yaml [--method seed|fingertip] [--json]\n"
         "      fit the tactile mass calibration from recorded holds; `decant tactile help`\n"
#ifdef DECANT_WITH_BENCH
         "  bench ik [--robot NAME|FILE.urdf] [--base LINK --tip LINK] [--samples N] [--seed S] [--quick] [--json FILE]\n"
         "      inverse kinematics under the TRAC-IK protocol, decant beside KDL\n"
         "  bench collision [--robot NAME] [--scene NAME] [--states N] [--seed S] [--quick] [--json FILE]\n"
         "      full-state checks per second in the FCL and Bullet worlds, and their agreement\n"
         "  bench cmaes [--runs R] [--quick] [--json FILE]\n"
         "      CMA-ES evaluations to f < 1e-8 on sphere, ellipsoid, Rosenbrock and Rastrigin\n"
         "  bench experience [--entries N] [--quick] [--json FILE]\n"
         "      experience-store warm-start search latency and poisoning overhead\n"
         "  bench warmstart [--queries Q] [--quick] [--json FILE]\n"
         "      evaluations to 95 % of the best score, cold versus warm-started from the store\n"
         "  bench planners [--robot NAME] [--situations N] [--seed S] [--quick] [--verbose] [--json FILE]\n"
         "      valid rate, time and evaluations of every planner on random situations, cold and warm\n"
         "  bench tactile [--seed S] [--quick] [--save-lifts FILE.jsonl] [--json FILE]\n"
         "      mass estimation, reactive grasping, rigidity estimation and the tactile servo in simulation\n"
         "  bench success [--robot NAME] [--trials N] [--seed S] [--episodes E] [--quick] [--verbose]\n"
         "                [--json FILE] [--markdown FILE]\n"
         "      the whole pouring procedure on random simulated scenes (seed 001 Table 3)\n"
         "  bench flow [--robot NAME] [--quick] [--json FILE]\n"
         "      flow control in simulation: shaking skills, skill selection, phi learning, accuracy\n"
         "  bench service [--clients C] [--seconds T] [--evaluations N] [--no-store] [--server HOST:PORT] [--quick] [--json FILE]\n"
         "      C concurrent gRPC clients against a loopback server: throughput and latency\n"
#endif
         "  models list [--dir DIR]    list the robots, containers, materials and scenes\n"
         "  models check [--dir DIR]   load and validate every model; exit 3 on the first bad one\n"
         "  help                       this text\n"
         "\n"
         "Models come from $DECANT_MODEL_DIR, else the shipped models directory.\n";
}

std::string optionDir(const std::vector<std::string>& args) {
  std::string dir;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--dir" && i + 1 < args.size()) {
      dir = args[++i];
    } else {
      throw decant::InvalidArgument(args[i], "unknown option; known: --dir DIR");
    }
  }
  return dir;
}

void printNames(std::ostream& out, const char* title, const std::vector<std::string>& names) {
  out << title << " (" << names.size() << "):";
  for (const auto& name : names) out << ' ' << name;
  out << '\n';
}

int modelsCommand(const std::vector<std::string>& args) {
  if (args.empty()) throw decant::InvalidArgument("models", "expects 'list' or 'check'");
  const decant::ModelLibrary library(optionDir({args.begin() + 1, args.end()}));
  if (args[0] == "list") {
    std::cout << "models directory: " << library.directory() << '\n';
    printNames(std::cout, "robots", library.robotNames());
    printNames(std::cout, "containers", library.containerNames());
    printNames(std::cout, "materials", library.materialNames());
    printNames(std::cout, "scenes", library.sceneNames());
    return 0;
  }
  if (args[0] == "check") {
    std::size_t count = 0;
    for (const auto& name : library.robotNames()) library.robot(name), ++count;
    for (const auto& name : library.materialNames()) library.material(name), ++count;
    count += library.allContainers().size();
    for (const auto& name : library.sceneNames()) library.scene(name), ++count;
    std::cout << "all " << count << " models in " << library.directory() << " are valid\n";
    return 0;
  }
  throw decant::InvalidArgument("models", "unknown subcommand '" + args[0] + "'; expects 'list' or 'check'");
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "help" || args[0] == "--help" || args[0] == "-h") {
    usage(args.empty() ? std::cerr : std::cout);
    return args.empty() ? kExitUsage : 0;
  }
  try {
    const std::vector<std::string> rest(args.begin() + 1, args.end());
#ifdef DECANT_WITH_BENCH
    if (args[0] == "bench") {
      if (rest.empty()) throw decant::InvalidArgument("bench", kBenchNames);
      const std::vector<std::string> options(rest.begin() + 1, rest.end());
      if (rest[0] == "ik") return decant::bench::runIkBench(options, std::cout);
      if (rest[0] == "collision") return decant::bench::runCollisionBench(options, std::cout);
      if (rest[0] == "cmaes") return decant::bench::runCmaesBench(options, std::cout);
      if (rest[0] == "experience") return decant::bench::runExperienceBench(options, std::cout);
      if (rest[0] == "warmstart") return decant::bench::runWarmstartBench(options, std::cout);
      if (rest[0] == "planners") return decant::bench::runPlannersBench(options, std::cout);
      if (rest[0] == "tactile") return decant::bench::runTactileBench(options, std::cout);
      if (rest[0] == "success") return decant::bench::runSuccessBench(options, std::cout);
      if (rest[0] == "flow") return decant::bench::runFlowBench(options, std::cout);
      if (rest[0] == "service") return decant::bench::runServiceBench(options, std::cout);
      throw decant::InvalidArgument("bench", "unknown benchmark '" + rest[0] + "'; " + kBenchNames);
    }
#endif
    if (args[0] == "models") return modelsCommand(rest);
    if (args[0] == "serve") return decant::cli::serveCommand(rest);
    if (args[0] == "plan") return decant::cli::planCommand(rest);
    if (args[0] == "report") return decant::cli::reportCommand(rest);
    if (args[0] == "store") return decant::cli::storeCommand(rest);
    if (args[0] == "tactile") return decant::cli::tactileCommand(rest);
    std::cerr << "decant: unknown command '" << args[0] << "'\n";
    usage(std::cerr);
    return kExitUsage;
  } catch (const decant::ModelError& e) {
    std::cerr << "decant: " << e.what() << '\n';
    return kExitModelError;
  } catch (const decant::InvalidArgument& e) {
    std::cerr << "decant: " << e.what() << '\n';
    return kExitUsage;
  } catch (const decant::Error& e) {
    std::cerr << "decant: " << e.what() << '\n';
    return 1;
  }
}
