// `decant bench NAME [options]`: the subcommand tree of the benchmarks and the options they all
// have; each benchmark's file declares its own options (benches.hpp).

#include "benches.hpp"
#include "option_checks.hpp"

#include "decant/core/error.hpp"

#include <CLI/CLI.hpp>

namespace decant::bench {

void addJsonOption(CLI::App& command, std::string& path) {
  command.add_option("--json", path, "also write the results (the JSON line printed last) to this file")->type_name("FILE");
}

void addRobotOption(CLI::App& command, std::string& robot, const std::string& description) {
  command.add_option("--robot", robot, description + " (default " + robot + ")")->type_name("NAME");
}

void addModelsOption(CLI::App& command, std::string& models) {
  command.add_option("--models", models,
                     "a folder of container YAMLs (DIR/containers when it exists; `decant models generate` writes one) "
                     "used instead of the shipped containers; robots, materials and scenes stay the shipped ones")
      ->type_name("DIR");
}

void addCountOption(CLI::App& command, const std::string& name, const std::string& value, std::optional<long>& count,
                    const std::string& description, long standard, std::optional<long> quick) {
  const std::string defaults =
      " (default " + std::to_string(standard) + (quick ? "; --quick: " + std::to_string(*quick) : std::string()) + ")";
  command.add_option(name, count, description + defaults)->type_name(value)->transform(cli::positiveInteger());
}

void addSeedOption(CLI::App& command, std::uint64_t& seed, const std::string& description) {
  command.add_option("--seed", seed, description + " (default " + std::to_string(seed) + ")")
      ->type_name("S")->transform(cli::nonNegativeInteger());
}

CLI::App* addBenchCommand(CLI::App& app, BenchSettings& settings) {
  CLI::App* bench = app.add_subcommand("bench", "whole benchmark runs that print tables and write JSON (benchmarks/)");
  bench->require_subcommand(0, 1);  // none: main names the benchmarks
  addIkBench(*bench, settings.ik);
  addCollisionBench(*bench, settings.collision);
  addCmaesBench(*bench, settings.cmaes);
  addExperienceBench(*bench, settings.experience);
  addWarmstartBench(*bench, settings.warmstart);
  addPlannersBench(*bench, settings.planners);
  addTactileBench(*bench, settings.tactile);
  addSuccessBench(*bench, settings.success);
  addFlowBench(*bench, settings.flow);
  addServiceBench(*bench, settings.service);
  addHostileBench(*bench, settings.hostile);
  return bench;
}

int runBenchCommand(const CLI::App& bench, const BenchSettings& settings, std::ostream& out) {
  require(!bench.get_subcommands().empty(), "bench", "expects a benchmark");
  const std::string& name = bench.get_subcommands().front()->get_name();
  if (name == "ik") return runIkBench(settings.ik, out);
  if (name == "collision") return runCollisionBench(settings.collision, out);
  if (name == "cmaes") return runCmaesBench(settings.cmaes, out);
  if (name == "experience") return runExperienceBench(settings.experience, out);
  if (name == "warmstart") return runWarmstartBench(settings.warmstart, out);
  if (name == "planners") return runPlannersBench(settings.planners, out);
  if (name == "tactile") return runTactileBench(settings.tactile, out);
  if (name == "success") return runSuccessBench(settings.success, out);
  if (name == "flow") return runFlowBench(settings.flow, out);
  if (name == "service") return runServiceBench(settings.service, out);
  if (name == "hostile") return runHostileBench(settings.hostile, out);
  throw InvalidArgument("bench", "unknown benchmark '" + name + "'");
}

}  // namespace decant::bench
