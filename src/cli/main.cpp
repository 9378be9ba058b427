// The `decant` command line: the planning server, its client, the experience-store tools,
// benchmarks and model tools. One CLI11 tree holds every subcommand and its options (declared by
// the command files and benchmarks/benches.hpp), so `decant ... --help` is generated from them.

#include "decant/core/error.hpp"
#include "decant/model/container_family.hpp"
#include "decant/model/model_error.hpp"
#include "decant/model/model_library.hpp"

#include "commands.hpp"
#include "option_checks.hpp"

#ifdef DECANT_WITH_BENCH
#include "benches.hpp"
#endif

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <iostream>
#include <string>
#include <vector>

namespace {

using decant::InvalidArgument;

constexpr int kExitUsage = 2;
constexpr int kExitModelError = 3;

// ---------------------------------------------------------------------------------------------
// `decant models`.

/// Options of `decant models list|check|generate|calibrate-flow`.
struct ModelsSettings {
  std::string action;  ///< list, check, generate or calibrate-flow (the subcommand given).
  std::string dir;     ///< --dir DIR (empty: $DECANT_MODEL_DIR, else the shipped models).
  std::string family;  ///< generate --family NAME (a family or "all").
  std::uint64_t seed = 0;  ///< generate --seed S.
  long long count = 0;     ///< generate --count N.
  std::string out;         ///< generate --out DIR.
  decant::bench::CalibrateFlowSettings calibrate;  ///< calibrate-flow's options.
};

/// "cup, mug, ..., plate or all": what --family accepts.
std::string familyChoices() {
  std::string list;
  for (const decant::ContainerFamily f : decant::allContainerFamilies()) list += std::string(toString(f)) + ", ";
  return list.substr(0, list.size() - 2) + " or all";
}

/// --family: a family's name or "all"; refuses others with the valid names listed.
CLI::Validator familyName() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text == "all") return {};
        for (const decant::ContainerFamily f : decant::allContainerFamilies())
          if (text == toString(f)) return {};
        return "unknown family '" + text + "'; expects " + familyChoices();
      },
      "");
}

/// --count: an integer in 1..kMaxGeneratedContainers.
CLI::Validator generatedCount() {
  const std::string what = "an integer in 1.." + std::to_string(decant::kMaxGeneratedContainers);
  return CLI::Validator(
      [what](std::string& text) -> std::string {
        const std::optional<long long> value = decant::cli::readInteger(text);
        if (!value || *value < 1 || *value > decant::kMaxGeneratedContainers)
          return "expects " + what + ", got '" + text + "'";
        text = std::to_string(*value);
        return {};
      },
      "");
}

/// Adds `decant models generate` under `models`, its options bound to `settings`.
void addGenerateCommand(CLI::App& models, ModelsSettings& settings) {
  CLI::App* command = models.add_subcommand(
      "generate", "write containers of parametric kitchenware families (docs/model_formats.md \"Generated families\")");
  command->add_option("--family", settings.family,
                      "the family: " + familyChoices() + " (all: container i of family i mod 12)")
      ->type_name("NAME")->required()->transform(familyName());
  command->add_option("--seed", settings.seed,
                      "seeds every draw; tests and tuning use seeds below 1000, benchmarks report on seeds from 1000")
      ->type_name("S")->required()->transform(decant::cli::nonNegativeInteger());
  command->add_option("--count", settings.count,
                      "how many containers, 1.." + std::to_string(decant::kMaxGeneratedContainers))
      ->type_name("N")->required()->transform(generatedCount());
  command->add_option("--out", settings.out,
                      "a models directory: writes OUT/containers/NAME.yaml, never over an existing file")
      ->type_name("DIR")->required();
  command->parse_complete_callback([&settings] { settings.action = "generate"; });
}

/// Adds `decant models list|check|generate|calibrate-flow` to `app`, their options bound to `settings`; returns `models`.
CLI::App* addModelsCommand(CLI::App& app, ModelsSettings& settings) {
  CLI::App* models = app.add_subcommand("models", "the model files: robots, containers, materials and scenes");
  models->require_subcommand(0, 1);  // none: refused with the subcommands named
  const auto action = [&](const char* name, const char* description) {
    CLI::App* command = models->add_subcommand(name, description);
    command->add_option("--dir", settings.dir, "the models directory (default: $DECANT_MODEL_DIR, else the shipped models)")
        ->type_name("DIR");
    command->parse_complete_callback([&settings, name = std::string(name)] { settings.action = name; });
  };
  action("list", "list the robots, containers, materials and scenes");
  action("check", "load and validate every model; exit 3 on the first bad one");
  addGenerateCommand(*models, settings);
  CLI::App* calibrate = models->add_subcommand(
      "calibrate-flow",
      "fit every solid material's flow constants to tilting runs of its particles in the physics simulator "
      "(every source, docs/physics_simulator.md); --write puts them in DIR/materials/NAME.yaml");
  decant::bench::addCrossCheckOptions(*calibrate, settings.calibrate.rig);
  calibrate->add_flag("--write", settings.calibrate.write, "write the fitted constants into the material files");
  calibrate->add_flag("--quick", settings.calibrate.rig.quick, "a short run: two sources, rice and water, one speed, 150 particles");
  calibrate->parse_complete_callback([&settings] { settings.action = "calibrate-flow"; });
  return models;
}

/// "robots (2): iiwa14 ur5e".
void printNames(std::ostream& out, const char* title, const std::vector<std::string>& names) {
  out << title << " (" << names.size() << "):";
  for (const auto& name : names) out << ' ' << name;
  out << '\n';
}

/// Generates the containers and writes them; a refused --out names the option.
int runGenerate(const ModelsSettings& settings) {
  const auto containers = decant::generateContainers(settings.family, settings.seed, settings.count);
  std::vector<std::string> paths;
  try {
    paths = decant::writeGeneratedContainers(containers, settings.out);
  } catch (const InvalidArgument& e) {
    const std::string prefix = "argument '" + e.argument() + "': ";
    const std::string message = e.what();
    const bool named = message.compare(0, prefix.size(), prefix) == 0;
    throw InvalidArgument("--out", named ? message.substr(prefix.size()) : message);
  }
  std::cout << "wrote " << paths.size() << " containers (family " << settings.family << ", seed " << settings.seed
            << ") to " << (std::filesystem::path(settings.out) / "containers").string() << '\n';
  return 0;
}

/// Lists the models, loads and validates every one (ModelError, exit 3, on the first bad one),
/// generates containers or calibrates the materials' flow constants.
int runModels(const ModelsSettings& settings) {
  if (settings.action == "generate") return runGenerate(settings);
  if (settings.action == "calibrate-flow") return decant::bench::runCalibrateFlow(settings.calibrate, std::cout);
  const decant::ModelLibrary library(settings.dir);
  if (settings.action == "list") {
    std::cout << "models directory: " << library.directory() << '\n';
    printNames(std::cout, "robots", library.robotNames());
    printNames(std::cout, "containers", library.containerNames());
    printNames(std::cout, "materials", library.materialNames());
    printNames(std::cout, "scenes", library.sceneNames());
    return 0;
  }
  std::size_t count = 0;
  for (const auto& name : library.robotNames()) library.robot(name), ++count;
  for (const auto& name : library.materialNames()) library.material(name), ++count;
  count += library.allContainers().size();
  for (const auto& name : library.sceneNames()) library.scene(name), ++count;
  std::cout << "all " << count << " models in " << library.directory() << " are valid\n";
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Parsing.

/// Every subcommand `command` declares, selected or not.
std::vector<const CLI::App*> subcommandsOf(const CLI::App& command) {
  return command.get_subcommands([](const CLI::App*) { return true; });
}

/// The deepest subcommand the command line selected (`app` itself when it selected none).
const CLI::App& selectedCommand(const CLI::App& app) {
  const CLI::App* command = &app;
  while (!command->get_subcommands().empty()) command = command->get_subcommands().front();
  return *command;
}

/// "decant plan grasp": the names from the root down to `command`.
std::string commandPath(const CLI::App& command) {
  const CLI::App* parent = command.get_parent();
  return parent == nullptr ? command.get_name() : commandPath(*parent) + " " + command.get_name();
}

/// What the subcommands of `command` are, for messages: "planner" under plan and report.
std::string subcommandNoun(const CLI::App& command) {
  if (command.get_parent() == nullptr) return "command";
  if (command.get_name() == "plan" || command.get_name() == "report") return "planner";
  if (command.get_name() == "bench") return "benchmark";
  return "subcommand";
}

/// "grasp, pour, path, regrasp or spreading".
std::string subcommandList(const CLI::App& command) {
  const std::vector<const CLI::App*> subcommands = subcommandsOf(command);
  std::string list;
  for (std::size_t i = 0; i < subcommands.size(); ++i)
    list += (i == 0 ? "" : i + 1 == subcommands.size() ? " or " : ", ") + subcommands[i]->get_name();
  return list;
}

/// `decant help`, `decant plan help`, ...: the word "help" where a subcommand's name is expected asks
/// for that command's help, as --help does.
std::vector<std::string> helpWordAsFlag(const CLI::App& app, std::vector<std::string> args) {
  const CLI::App* command = &app;
  for (std::string& arg : args) {
    const std::vector<const CLI::App*> subcommands = subcommandsOf(*command);
    if (arg == "help" && !subcommands.empty()) {
      arg = "--help";
      break;
    }
    const auto named = std::find_if(subcommands.begin(), subcommands.end(),
                                    [&](const CLI::App* sub) { return sub->get_name() == arg; });
    if (named == subcommands.end()) break;
    command = *named;
  }
  return args;
}

/// Throws InvalidArgument for the first argument no selected command took: an unknown option, an
/// unknown subcommand or a stray word. (Every command allows extras while parsing so that they are
/// refused here, with the argument and the command named.)
void refuseLeftovers(const CLI::App& app) {
  for (const CLI::App* command = &app;; command = command->get_subcommands().front()) {
    const std::vector<std::string> left = command->remaining(false);
    if (!left.empty()) {
      const std::string& first = left.front();
      const std::string path = commandPath(*command);
      if (first.size() > 1 && first[0] == '-')
        throw InvalidArgument(first, "unknown option of `" + path + "` (`" + path + " --help` lists them)");
      if (!subcommandsOf(*command).empty())
        throw InvalidArgument(command->get_name(), "unknown " + subcommandNoun(*command) + " '" + first + "'; expects " +
                                                       subcommandList(*command));
      throw InvalidArgument(first, "unexpected argument of `" + path + "` (`" + path + " --help` lists its options)");
    }
    if (command->get_subcommands().empty()) return;
  }
}

/// The option `name` of the selected `command` or of a command above it; nullptr if none has it.
const CLI::Option* findOption(const CLI::App& command, const std::string& name) {
  for (const CLI::App* c = &command; c != nullptr; c = c->get_parent())
    if (const CLI::Option* option = c->get_option_no_throw(name)) return option;
  return nullptr;
}

/// CLI11's parse error as InvalidArgument naming the option. CLI11 (2.1) puts the option's name first
/// in these messages: "NAME: REASON" (a validator's, or "1 required N missing" for a missing value)
/// and "NAME is required"; the cli tests hold them to that.
InvalidArgument asInvalidArgument(const CLI::App& app, const CLI::ParseError& error) {
  const std::string message = error.what();
  const std::string kind = error.get_name();
  const std::size_t colon = message.find(": ");
  if (kind == "RequiredError" && message.size() > 12 && message.compare(message.size() - 12, 12, " is required") == 0) {
    const std::string name = message.substr(0, message.size() - 12);
    const CLI::Option* option = findOption(selectedCommand(app), name);
    return InvalidArgument(name, "is required" + (option ? " (" + option->get_description() + ")" : std::string()));
  }
  if (kind == "ArgumentMismatch" && colon != std::string::npos && message.size() > 8 &&
      message.compare(message.size() - 8, 8, " missing") == 0)
    return InvalidArgument(message.substr(0, colon), "expects a value");
  if (kind == "ValidationError" && colon != std::string::npos)
    return InvalidArgument(message.substr(0, colon), message.substr(colon + 2));
  return InvalidArgument(commandPath(selectedCommand(app)), message);
}

/// Parses `args` (the arguments after the program's name) into the settings the subcommands are
/// bound to. Returns false when help was asked for (it is printed then); throws InvalidArgument
/// naming the argument for bad usage: an unknown or malformed option, a subcommand missing.
bool parseCommandLine(CLI::App& app, const std::vector<std::string>& args) {
  std::vector<std::string> reversed = helpWordAsFlag(app, args);
  std::reverse(reversed.begin(), reversed.end());  // CLI11 takes the arguments last first
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();  // the selected subcommand's
    return false;
  } catch (const CLI::ParseError& error) {
    refuseLeftovers(app);  // an unknown option is named before what it may have caused
    throw asInvalidArgument(app, error);
  }
  refuseLeftovers(app);
  const CLI::App& command = selectedCommand(app);
  if (!subcommandsOf(command).empty())
    throw InvalidArgument(command.get_name(), "expects a " + subcommandNoun(command) + ": " + subcommandList(command) +
                                                  " (`" + commandPath(command) + " --help`)");
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("decant: plans and learns robot pouring.", "decant");
  app.allow_extras();  // inherited by every subcommand: leftovers are refused by refuseLeftovers, named
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);  // given twice: the last counts
  app.require_subcommand(0, 1);
  app.footer(
      "`decant help`, `decant COMMAND --help` and `decant COMMAND SUBCOMMAND --help` describe each command.\n"
      "Models come from $DECANT_MODEL_DIR, else the shipped models directory.\n"
      "Exit status: 0 success, 1 a planning or call failure, 2 bad arguments, 3 a bad model file.");

  decant::cli::ServeSettings serve;
  decant::cli::PlanSettings plan;
  decant::cli::ReportSettings report;
  decant::cli::StoreSettings store;
  decant::cli::TactileSettings tactile;
  ModelsSettings models;
  const CLI::App* serve_command = decant::cli::addServeCommand(app, serve);
  const CLI::App* plan_command = decant::cli::addPlanCommand(app, plan);
  const CLI::App* report_command = decant::cli::addReportCommand(app, report);
  const CLI::App* store_command = decant::cli::addStoreCommand(app, store);
  const CLI::App* tactile_command = decant::cli::addTactileCommand(app, tactile);
#ifdef DECANT_WITH_BENCH
  decant::bench::BenchSettings bench;
  const CLI::App* bench_command = decant::bench::addBenchCommand(app, bench);
#endif
  const CLI::App* models_command = addModelsCommand(app, models);

  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::cerr << app.help();
    return kExitUsage;
  }
  try {
    if (!parseCommandLine(app, args)) return 0;
  } catch (const InvalidArgument& e) {
    std::cerr << commandPath(selectedCommand(app)) << ": " << e.what() << '\n';
    return kExitUsage;
  }

  try {
    if (serve_command->parsed()) return decant::cli::runServe(serve);
    if (plan_command->parsed()) return decant::cli::runPlan(plan);
    if (report_command->parsed()) return decant::cli::runReport(report);
    if (store_command->parsed()) return decant::cli::runStore(store);
    if (tactile_command->parsed()) return decant::cli::runTactile(tactile);
#ifdef DECANT_WITH_BENCH
    if (bench_command->parsed()) return decant::bench::runBenchCommand(*bench_command, bench, std::cout);
#endif
    if (models_command->parsed()) return runModels(models);
    throw InvalidArgument("decant", "expects a command");  // parseCommandLine refuses none
  } catch (const decant::ModelError& e) {
    std::cerr << "decant: " << e.what() << '\n';
    return kExitModelError;
  } catch (const InvalidArgument& e) {
    std::cerr << "decant: " << e.what() << '\n';
    return kExitUsage;
  } catch (const decant::Error& e) {
    std::cerr << "decant: " << e.what() << '\n';
    return 1;
  }
}
