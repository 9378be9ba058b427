// `decant report KIND --scene ... --parameters P,.. (--success [--score S] | --stage STAGE --reason TEXT)`:
// an executed plan's outcome as ReportOutcome, to a server or into a store file in this process
// (issue 7 §2). A success warm-starts later queries; a failure poisons the blamed planner's parameters.

#include "commands.hpp"

#include "option_checks.hpp"

#include "decant/core/error.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

namespace decant::cli {

CLI::App* addReportCommand(CLI::App& app, ReportSettings& settings) {
  CLI::App* report = app.add_subcommand(
      "report", "report an executed plan's outcome: a success warm-starts, a failure poisons");
  report->require_subcommand(0, 1);  // none: main names the planners
  struct Kind {
    const char* name;
    ClientOptionSet options;
  };
  // The situation options are those of `decant plan`: pour and regrasp reports need the source held
  // as it was when the plan was made, and path reports the path query (--target, --method, ...).
  const Kind kinds[] = {{"grasp", {}}, {"pour", {.held = true}}, {"path", {.held = true, .path = true}}, {"regrasp", {.held = true}}};
  for (const Kind& kind : kinds) {
    CLI::App* command = report->add_subcommand(kind.name, std::string("report the outcome of a ") + kind.name + " plan");
    const char* const outcome = "the outcome";
    command->add_option_function<std::string>(
               "--parameters", [&settings](const std::string& text) { settings.parameters = parseList("--parameters", text); },
               "the executed plan's parameters (3 values; path: the 5 Hermite ones)")
        ->type_name("P1,P2,...")->required()->group(outcome);
    command->add_flag("--success", settings.success, "the plan worked: stored as an experience that warm-starts later queries")
        ->group(outcome);
    command->add_option("--score", settings.score, "the plan's score (with --success; default 0)")
        ->type_name("S")->transform(finiteNumber())->group(outcome);
    command->add_option("--stage", settings.stage,
                        "where it failed: pregrasp, grasp, after_grasp, prepour, flow_control, postpour, regrasp_twice, "
                        "path or operator; stored as a bad example (poisoning)")
        ->type_name("STAGE")->group(outcome);
    command->add_option("--reason", settings.reason, "free text for people")->type_name("TEXT")->group(outcome);
    if (std::string(kind.name) == "grasp")
      command->add_option("--family", settings.grasp_family,
                          "the grasp family the plan was made for (the plan's `family`): body (default), handle or rim")
          ->type_name("NAME")->group(outcome);
    addClientOptions(*command, settings.options, kind.options);
    command->parse_complete_callback([&settings, name = std::string(kind.name)] { settings.kind = name; });
  }
  return report;
}

int runReport(const ReportSettings& settings) {
  const std::string& kind = settings.kind;
  const ClientOptions& options = settings.options;
  const bool success = settings.success;
  const std::string& stage = settings.stage;
  if (kind != "grasp" && kind != "pour" && kind != "path" && kind != "regrasp")
    throw InvalidArgument("report", "unknown planner '" + kind + "'; expects grasp, pour, path or regrasp");
  if (settings.parameters.empty()) throw InvalidArgument("--parameters", "is required (the executed plan's parameters)");
  if (success == !stage.empty())
    throw InvalidArgument(success ? "--stage" : "--success",
                          success ? "contradicts --success (give one: a success or the stage of a failure)"
                                  : "give --success or --stage STAGE (where the execution failed)");
  if (settings.score && !success) throw InvalidArgument("--score", "applies to --success only");
  if (options.server.empty() && options.store.empty())
    throw InvalidArgument("--store", "is required without --server (the experience store to report into)");

  const std::unique_ptr<ServiceClient> client = connectClient(options);
  v1::ReportOutcomeRequest request;
  request.set_planner(kind);
  const bool held = kind == "pour" || kind == "regrasp" || (kind == "path" && options.source_in_tool);
  *request.mutable_situation() = buildSituation(*client, options, held);
  for (const double p : settings.parameters) request.add_parameters(p);
  request.set_success(success);
  request.set_score(settings.score.value_or(0.0));
  request.set_stage(stage);
  request.set_reason(settings.reason);
  request.set_grasp_family(settings.grasp_family);
  if (kind == "path") {
    *request.mutable_path() = buildPathRequest(*client, options, request.situation());
    request.mutable_path()->clear_situation();  // planned in the outcome's situation
  }
  v1::ReportOutcomeResponse response;
  if (const grpc::Status status = client->reportOutcome(request, &response); !status.ok())
    throw CallFailed("ReportOutcome", status);

  if (options.json) {
    std::cout << toJson(response) << '\n';
  } else {
    std::cout << "experience " << response.experience_id() << " stored ("
              << (response.poison() ? "a bad example: poisons the " + kind + " planner's parameters near it"
                                    : "a success: warm-starts later " + kind + " queries")
              << "; " << client->where() << ")\n";
  }
  return 0;
}

}  // namespace decant::cli
