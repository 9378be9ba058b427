// `decant report KIND --scene ... --parameters P,.. (--success [--score S] | --stage STAGE --reason TEXT)`:
// an executed plan's outcome as ReportOutcome, to a server or into a store file in this process
// (issue 7 §2). A success warm-starts later queries; a failure poisons the blamed planner's parameters.

#include "commands.hpp"

#include "decant/core/error.hpp"


#include <iostream>

namespace decant::cli {
namespace {

constexpr const char* kReportHelp =
    "usage: decant report grasp|pour|path|regrasp --scene FILE|NAME --parameters P1,P2,...\n"
    "                     (--success [--score S] | --stage STAGE [--reason TEXT])\n"
    "                     (--server HOST:PORT [--token T] | --store FILE) [options]\n"
    "\n"
    "  --parameters P,..    the executed plan's parameters (3 values; path: the 5 Hermite ones)\n"
    "  --success            the plan worked: stored as an experience that warm-starts later queries\n"
    "  --score S            the plan's score (with --success; default 0)\n"
    "  --stage STAGE        where it failed: pregrasp, grasp, after_grasp, prepour, flow_control, postpour,\n"
    "                       regrasp_twice, path or operator; stored as a bad example (poisoning)\n"
    "  --reason TEXT        free text for people\n"
    "  --server, --token    report to a running server; --store FILE reports into a store file here\n"
    "  --json               print the answer as one JSON object\n"
    "The situation options are those of `decant plan` (--joints, --opening, --source-in-tool, --seed,\n"
    "--evaluations): pour and regrasp reports need the source held as it was when the plan was made,\n"
    "and path reports the path query (--target, --method, ...).\n";

}  // namespace

int reportCommand(const std::vector<std::string>& args) {
  if (printedHelp(args, kReportHelp)) return 0;
  if (args.empty()) throw InvalidArgument("report", "expects grasp, pour, path or regrasp (`decant report help`)");
  const std::string kind = args[0];
  if (kind != "grasp" && kind != "pour" && kind != "path" && kind != "regrasp")
    throw InvalidArgument("report", "unknown planner '" + kind + "'; expects grasp, pour, path or regrasp");

  ClientOptions options;
  std::optional<std::vector<double>> parameters;
  std::optional<double> score;
  std::string stage, reason;
  bool success = false;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw InvalidArgument(args[i], "expects a value");
      return args[++i];
    };
    const std::string& option = args[i];
    if (option == "--parameters") {
      parameters = parseList(option, value());
    } else if (option == "--success") {
      success = true;
    } else if (option == "--score") {
      score = parseNumber(option, value());
    } else if (option == "--stage") {
      stage = value();
    } else if (option == "--reason") {
      reason = value();
    } else if (!parseClientOption(args, i, options)) {
      throw InvalidArgument(option, "unknown option of `decant report " + kind + "` (`decant report help` lists them)");
    }
  }
  if (!parameters) throw InvalidArgument("--parameters", "is required (the executed plan's parameters)");
  if (success == !stage.empty())
    throw InvalidArgument(success ? "--stage" : "--success",
                          success ? "contradicts --success (give one: a success or the stage of a failure)"
                                  : "give --success or --stage STAGE (where the execution failed)");
  if (score && !success) throw InvalidArgument("--score", "applies to --success only");
  if (options.server.empty() && options.store.empty())
    throw InvalidArgument("--store", "is required without --server (the experience store to report into)");
  if (kind != "path" && (options.target || options.target_joints || !options.method.empty() || options.max_source_tilt))
    throw InvalidArgument("--target", "and the other path options apply to `decant report path` only");
  if (options.polygon) throw InvalidArgument("--polygon", "applies to `decant plan spreading` only");

  const std::unique_ptr<ServiceClient> client = connectClient(options);
  v1::ReportOutcomeRequest request;
  request.set_planner(kind);
  const bool held = kind == "pour" || kind == "regrasp" || (kind == "path" && options.source_in_tool);
  *request.mutable_situation() = buildSituation(*client, options, held);
  for (const double p : *parameters) request.add_parameters(p);
  request.set_success(success);
  request.set_score(score.value_or(0.0));
  request.set_stage(stage);
  request.set_reason(reason);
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
