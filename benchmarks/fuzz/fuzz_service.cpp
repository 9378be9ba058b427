// libFuzzer target over every RPC of the planning service (issue 21): each input is one call
// through decant::PlanningEngine, the code PlanningServer forwards every gRPC call to with a
// CallControl, over the shipped models, a real SQLite experience store and the real
// KinematicPourSimulator. The first byte picks the RPC and the mode, `byte % 22`:
//    0 ... 10: the rest is the RPC's binary request (ParseFromArray; an input that does not parse
//              is skipped, as gRPC refuses it). RPCs in planning.proto's order: PlanGrasp,
//              PlanPourLocation, PlanPath, PlanRegrasp, PlanSpreading, ReportOutcome,
//              ListContainers, ListRobots, SimulatePour, Health, Stats.
//   11 ... 21: a mutation of a valid request of RPC `byte % 22 - 11`: the next byte picks one of the
//              valid bases of tests/service/malformed_requests.hpp (validRequest(method, seed)),
//              the rest is a short sequence of field edits applied by protobuf reflection (a
//              number set to NaN, an infinity, 1e308, -1, 0, a fuzz-chosen double; a string set to
//              fuzz text or a known name; a repeated field resized or reordered; a field cleared; a
//              named parameter added), anywhere in the request, unset messages included. The
//              edited request goes through serialization and parsing, as it would over the wire.
//
// The server's limits are tightened (fuzzLimits()) so that one input costs about a second at
// most; they are a `decant serve` configuration like any other (requireValidServiceConfig accepts
// them), so this is still the server's real code path. Each call carries a client deadline
// (kClientDeadline) whose passing raises the call's cancel flag, as PlanningServer's watcher does.
//
// A finding, with a message naming the RPC, the status code and message, is: a status other than
// OK, INVALID_ARGUMENT, CANCELLED, DEADLINE_EXCEEDED, RESOURCE_EXHAUSTED, FAILED_PRECONDITION,
// UNAVAILABLE, UNIMPLEMENTED (INTERNAL and UNKNOWN above all); a message longer than 1024 bytes
// or with a byte outside printable ASCII; an INVALID_ARGUMENT message that does not read
// "argument 'FIELD...': REASON" with FIELD starting with a field of the request; OK for a request
// with a NaN or an infinity in any double or float field (docs/service.md: they are always
// refused); a SimulatePour stream that is not state events followed by one result when OK; and
// whatever ASan and UBSan report, crashes and hangs (-timeout).
//
// `fuzz_service -write_seeds=DIR` writes the seed corpus (the valid bases of every method, unedited
// mutations and a few as binary requests, and each empty request; see kRawSeeds) and exits. With DECANT_FUZZ_REPORT_ONLY=DIR in the environment,
// findings do not abort: the first input of each distinct finding is saved as DIR/<hash>.input and
// the finding appended to DIR/findings.log, so one run surveys many (sanitizer reports still abort).
// DECANT_FUZZ_SUMMARY=1 prints, at exit, how many calls of each RPC ended with each status code
// and their mean time; DECANT_FUZZ_TRACE=1 prints every call's RPC, time and status, and the edits
// of a mutation; DECANT_FUZZ_ONLY=HASH makes only the finding of that hash abort (for minimizing);
// DECANT_FUZZ_SAVE_REQUEST=PATH writes the request an input made to PATH as a binary-mode input
// and to PATH.txt in protobuf text format.

#include "malformed_requests.hpp"

#include "decant/learners/experience_store.hpp"
#include "decant/planners/grasp_parameters.hpp"
#include "decant/planners/ompl_parameters.hpp"
#include "decant/planners/parameter_table.hpp"
#include "decant/planners/path_parameters.hpp"
#include "decant/planners/pour_parameters.hpp"
#include "decant/planners/regrasp_parameters.hpp"
#include "decant/planners/spreading_parameters.hpp"
#include "decant/service/model_catalog.hpp"
#include "decant/service/planning_engine.hpp"
#include "decant/service/service_config.hpp"
#include "decant/sim_service/kinematic_pour_simulator.hpp"
#include "decant/v1/planning.pb.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/stubs/logging.h>
#include <google/protobuf/text_format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;
using Clock = std::chrono::steady_clock;

// ---- The server ----------------------------------------------------------------------------------

/// The RPCs of planning.proto's PlanningService, in its order (checked against its descriptor).
enum Rpc {
  kPlanGrasp, kPlanPourLocation, kPlanPath, kPlanRegrasp, kPlanSpreading, kReportOutcome,
  kListContainers, kListRobots, kSimulatePour, kHealth, kStats, kRpcs
};
constexpr std::array<const char*, kRpcs> kRpcNames = {
    "PlanGrasp", "PlanPourLocation", "PlanPath", "PlanRegrasp", "PlanSpreading", "ReportOutcome",
    "ListContainers", "ListRobots", "SimulatePour", "Health", "Stats"};

/// Valid bases per method (validRequest seeds 0 ... kBases - 1) the mutation mode starts from.
constexpr int kBases = 16;
/// The most edits one mutation applies.
constexpr int kMaxEdits = 8;
/// The most elements a resize makes (above every repeated-field limit, within max_request_bytes).
constexpr int kMaxResize = 2048;
/// The fuzzing client's gRPC deadline for every call: planning stops at the server's 1 s deadline
/// long before; SimulatePour, which plans several times, is cancelled when it passes.
constexpr std::chrono::milliseconds kClientDeadline{3000};
/// Longest status message a client should get [bytes]: a reason, not a dump of the request.
constexpr std::size_t kMaxMessageBytes = 1024;

/// The fuzzing server's configured limits: the defaults, tightened so that one input stays within
/// about a second under the sanitizers (planning stops at 1 s or 200 evaluations, a simulated pour
/// at 120 s of robot time), so that the fuzzer runs many inputs rather than a few long plans. Every
/// check the decoder makes against a limit runs the same, only with smaller numbers.
decant::ServiceLimits fuzzLimits() {
  decant::ServiceLimits limits;
  limits.max_evaluations = 200;
  limits.max_deadline_seconds = 1.0;
  limits.default_deadline_seconds = 1.0;
  limits.max_robot_seconds = 120.0;
  return limits;
}

/// The engine and what it was made of.
struct Server {
  decant::ServiceLimits limits = fuzzLimits();
  std::shared_ptr<const decant::ModelCatalog> catalog;
  std::shared_ptr<decant::SqliteExperienceStore> store;
  std::unique_ptr<decant::PlanningEngine> engine;
};

Server& server() {
  static Server s = [] {
    Server made;
    decant::ServiceConfig config;
    config.limits = made.limits;
    config.worker_threads = 1;
    decant::requireValidServiceConfig(config);  // a configuration `decant serve` would run with
    made.catalog = std::make_shared<const decant::ModelCatalog>(DECANT_FUZZ_MODEL_DIR);
    made.store = std::make_shared<decant::SqliteExperienceStore>(":memory:");
    made.engine = std::make_unique<decant::PlanningEngine>(made.catalog, made.store, made.limits, config.worker_threads,
                                                           std::make_shared<decant::KinematicPourSimulator>());
    return made;
  }();
  return s;
}

/// The service's descriptor; every one of its methods must be one of kRpcNames, in order.
const google::protobuf::ServiceDescriptor& service() {
  static const google::protobuf::ServiceDescriptor* s =
      google::protobuf::DescriptorPool::generated_pool()->FindServiceByName("decant.v1.PlanningService");
  return *s;
}

/// An empty request of the RPC.
std::unique_ptr<Message> newRequest(int rpc) {
  const Descriptor* type = service().method(rpc)->input_type();
  return std::unique_ptr<Message>(google::protobuf::MessageFactory::generated_factory()->GetPrototype(type)->New());
}

/// Raises a call's cancel flag once its client deadline passes, as PlanningServer's watcher does
/// when gRPC reports the call cancelled.
class DeadlineWatcher {
public:
  DeadlineWatcher() : thread_([this] { loop(); }) {}
  ~DeadlineWatcher() {
    {
      std::lock_guard lock(mutex_);
      finished_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  DeadlineWatcher(const DeadlineWatcher&) = delete;
  DeadlineWatcher& operator=(const DeadlineWatcher&) = delete;

  /// Watches `flag` until `deadline` or disarm().
  void arm(std::atomic<bool>* flag, Clock::time_point deadline) {
    {
      std::lock_guard lock(mutex_);
      flag_ = flag;
      deadline_ = deadline;
    }
    wake_.notify_all();
  }
  /// Stops watching (the call ended).
  void disarm() {
    std::lock_guard lock(mutex_);
    flag_ = nullptr;
  }

private:
  void loop() {
    std::unique_lock lock(mutex_);
    while (!finished_) {
      if (flag_ != nullptr && Clock::now() >= deadline_) {
        flag_->store(true);
        flag_ = nullptr;
      }
      if (flag_ != nullptr) wake_.wait_until(lock, deadline_);
      else wake_.wait(lock);
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<bool>* flag_ = nullptr;
  Clock::time_point deadline_;
  bool finished_ = false;
  std::thread thread_;
};

DeadlineWatcher& watcher() {
  static DeadlineWatcher w;
  return w;
}

/// What a SimulatePour call streamed.
struct PourStream {
  int states = 0;             ///< State events.
  int results = 0;            ///< Result events.
  bool after_result = false;  ///< An event came after the result.
};

/// One call of `rpc` with `request` (its request type), as the gRPC server makes it.
grpc::Status callRpc(int rpc, const Message& request, PourStream& stream) {
  namespace v1 = decant::v1;
  decant::PlanningEngine& engine = *server().engine;
  std::atomic<bool> cancel{false};
  decant::CallControl control;
  control.deadline = Clock::now() + kClientDeadline;
  control.cancel = &cancel;
  watcher().arm(&cancel, *control.deadline);
  grpc::Status status;
  switch (rpc) {
    case kPlanGrasp: {
      v1::PlanGraspResponse response;
      status = engine.planGrasp(static_cast<const v1::PlanGraspRequest&>(request), &response, control);
      break;
    }
    case kPlanPourLocation: {
      v1::PlanPourLocationResponse response;
      status = engine.planPourLocation(static_cast<const v1::PlanPourLocationRequest&>(request), &response, control);
      break;
    }
    case kPlanPath: {
      v1::PlanPathResponse response;
      status = engine.planPath(static_cast<const v1::PlanPathRequest&>(request), &response, control);
      break;
    }
    case kPlanRegrasp: {
      v1::PlanRegraspResponse response;
      status = engine.planRegrasp(static_cast<const v1::PlanRegraspRequest&>(request), &response, control);
      break;
    }
    case kPlanSpreading: {
      v1::PlanSpreadingResponse response;
      status = engine.planSpreading(static_cast<const v1::PlanSpreadingRequest&>(request), &response, control);
      break;
    }
    case kReportOutcome: {
      v1::ReportOutcomeResponse response;
      status = engine.reportOutcome(static_cast<const v1::ReportOutcomeRequest&>(request), &response, control);
      break;
    }
    case kListContainers: {
      v1::ListContainersResponse response;
      status = engine.listContainers(static_cast<const v1::ListContainersRequest&>(request), &response);
      break;
    }
    case kListRobots: {
      v1::ListRobotsResponse response;
      status = engine.listRobots(static_cast<const v1::ListRobotsRequest&>(request), &response);
      break;
    }
    case kSimulatePour: {
      const auto emit = [&](const v1::SimulatePourEvent& event) {
        if (stream.results > 0) stream.after_result = true;
        if (event.has_result()) ++stream.results;
        else ++stream.states;
        return true;  // the client keeps reading
      };
      status = engine.simulatePour(static_cast<const v1::SimulatePourRequest&>(request), emit, control);
      break;
    }
    case kHealth: {
      v1::HealthResponse response;
      status = engine.health(static_cast<const v1::HealthRequest&>(request), &response);
      break;
    }
    default: {
      v1::StatsResponse response;
      status = engine.stats(static_cast<const v1::StatsRequest&>(request), &response);
      break;
    }
  }
  watcher().disarm();
  return status;
}

// ---- The store between inputs --------------------------------------------------------------------

/// The ReportOutcome requests that fill the store at the start of every input: the first success
/// and the first failure of every planner among the valid bases.
std::vector<std::shared_ptr<Message>>& storeFill() {
  static std::vector<std::shared_ptr<Message>> fill;
  return fill;
}

/// Returns the store to its state at the start of every input when the last input changed it:
/// emptied, then filled with storeFill(), so that plan calls warm-start from and are poisoned by
/// entries of every planner, and an input reproduces on its own. (Learners' saved states, which
/// SimulatePour writes, stay.)
void resetStore(bool force) {
  static std::size_t filled = 0;
  Server& s = server();
  if (!force && s.store->count() == filled) return;
  s.store->prune(std::nullopt, 0);
  for (const auto& report : storeFill()) {
    PourStream unused;
    const grpc::Status status = callRpc(kReportOutcome, *report, unused);
    if (!status.ok()) std::fprintf(stderr, "fuzz_service: a store entry was refused: %s\n", status.error_message().c_str());
  }
  filled = s.store->count();
}

// ---- Findings ------------------------------------------------------------------------------------

/// The input being run, saved with a finding in report-only mode.
std::string_view g_input;

std::string hex64(std::uint64_t v) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(v));
  return buffer;
}

std::uint64_t fnv1a(std::string_view text) {
  std::uint64_t h = 1469598103934665603ull;
  for (const char c : text) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return h;
}

/// A field path with its indices and map keys blanked: "obstacles[#].shapes[#]", "parameters[\"\"]".
std::string pathShape(const std::string& path) {
  std::string out;
  bool key = false;  // inside ["..."]
  for (std::size_t i = 0; i < path.size(); ++i) {
    const char c = path[i];
    if (key) {
      if (c == '"' && i + 1 < path.size() && path[i + 1] == ']') {
        out += "\"\"";
        key = false;
      }
      continue;
    }
    if (c == '"' && !out.empty() && out.back() == '[') {
      key = true;
      continue;
    }
    if (c >= '0' && c <= '9') {
      if (out.empty() || out.back() != '#') out += '#';
      continue;
    }
    out += c;
  }
  return out;
}

/// The first `depth` components of a field path, blanked (pathShape).
std::string pathPrefix(const std::string& path, int depth) {
  std::size_t end = 0;
  for (int k = 0; k < depth && end != std::string::npos; ++k) end = path.find('.', end == 0 ? 0 : end + 1);
  return pathShape(path.substr(0, end));
}

/// What tells a message from others of another cause: the field's path (pathShape) and the start
/// of the reason up to the first quoted text or number, so that messages differing only in client
/// text or numbers share it.
std::string messageShape(const std::string& message) {
  const std::string lead = "argument '";
  std::string field, reason = message;
  if (message.rfind(lead, 0) == 0) {
    if (const std::size_t end = message.find("': ", lead.size()); end != std::string::npos) {
      field = pathShape(message.substr(lead.size(), end - lead.size())) + ": ";
      reason = message.substr(end + 3);
    }
  }
  const std::size_t cut = std::min<std::size_t>(reason.find_first_of("'\"(0123456789"), 40);
  return field + reason.substr(0, cut);
}

/// Where DECANT_FUZZ_REPORT_ONLY points (empty: findings abort).
const std::string& reportDir() {
  static const std::string dir = [] {
    const char* d = std::getenv("DECANT_FUZZ_REPORT_ONLY");
    return std::string(d != nullptr ? d : "");
  }();
  return dir;
}

/// DECANT_FUZZ_TRACE: every call and every edit is printed.
bool tracing() {
  static const bool trace = std::getenv("DECANT_FUZZ_TRACE") != nullptr;
  return trace;
}

/// DECANT_FUZZ_ONLY=HASH: the one finding (by its report-only hash) that aborts; the others pass,
/// so that -minimize_crash keeps that finding.
const std::string& onlyFinding() {
  static const std::string only = [] {
    const char* h = std::getenv("DECANT_FUZZ_ONLY");
    return std::string(h != nullptr ? h : "");
  }();
  return only;
}

/// A finding: `what` says it all, `signature` tells it from other findings. Aborts, so that
/// libFuzzer saves the input, unless findings are only reported.
void finding(const std::string& signature, const std::string& what) {
  const std::string id = hex64(fnv1a(signature));
  if (!onlyFinding().empty() && id != onlyFinding()) return;
  if (reportDir().empty()) {
    std::fprintf(stderr, "\nfuzz_service: FINDING %s: %s\n", id.c_str(), what.c_str());
    std::fflush(stderr);
    std::abort();
  }
  static std::set<std::string> seen;
  if (!seen.insert(signature).second) return;
  std::filesystem::create_directories(reportDir());
  const std::filesystem::path input = std::filesystem::path(reportDir()) / (id + ".input");
  if (std::filesystem::exists(input)) return;  // found by an earlier run
  std::ofstream(input, std::ios::binary).write(g_input.data(), static_cast<std::streamsize>(g_input.size()));
  std::ofstream log(std::filesystem::path(reportDir()) / "findings.log", std::ios::app);
  log << id << "\t" << signature << "\t" << what << "\n";
  std::fprintf(stderr, "fuzz_service: finding %s: %s\n", id.c_str(), what.c_str());
}

/// The path of the first double or float of `m` that is NaN (or, with `infinities`, infinite).
std::optional<std::string> nonFinitePath(const Message& m, bool infinities, const std::string& prefix = {}) {
  const Reflection* r = m.GetReflection();
  const auto bad = [&](double v) { return std::isnan(v) || (infinities && std::isinf(v)); };
  const auto value = [&](const FieldDescriptor* f, int i) -> double {
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE) return i < 0 ? r->GetDouble(m, f) : r->GetRepeatedDouble(m, f, i);
    return i < 0 ? r->GetFloat(m, f) : r->GetRepeatedFloat(m, f, i);
  };
  std::vector<const FieldDescriptor*> fields;
  r->ListFields(m, &fields);
  for (const FieldDescriptor* f : fields) {
    const std::string path = prefix.empty() ? f->name() : prefix + "." + f->name();
    const bool floating = f->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE || f->cpp_type() == FieldDescriptor::CPPTYPE_FLOAT;
    const bool message = f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE;
    if (!floating && !message) continue;
    if (!f->is_repeated()) {
      if (message) {
        if (auto inner = nonFinitePath(r->GetMessage(m, f), infinities, path)) return inner;
      } else if (bad(value(f, -1))) {
        return path;
      }
      continue;
    }
    for (int i = 0; i < r->FieldSize(m, f); ++i) {
      const std::string element = path + "[" + std::to_string(i) + "]";
      if (message) {
        if (auto inner = nonFinitePath(r->GetRepeatedMessage(m, f, i), infinities, element)) return inner;
      } else if (bad(value(f, i))) {
        return element;
      }
    }
  }
  return std::nullopt;
}

bool printable(const std::string& text) {
  return std::all_of(text.begin(), text.end(), [](char c) { return c >= 0x20 && c <= 0x7e; });
}

/// Calls of one RPC, for DECANT_FUZZ_SUMMARY.
struct RpcCounts {
  std::map<int, long> by_code;  ///< Calls by status code.
  double seconds = 0.0;         ///< Their wall time in all.
};

std::array<RpcCounts, kRpcs>& rpcCounts() {
  static std::array<RpcCounts, kRpcs> counts;
  return counts;
}

void printSummary() {
  std::fprintf(stderr, "fuzz_service: calls by RPC: count, mean seconds, count by status code\n");
  for (int rpc = 0; rpc < kRpcs; ++rpc) {
    const RpcCounts& c = rpcCounts()[static_cast<std::size_t>(rpc)];
    long calls = 0;
    for (const auto& entry : c.by_code) calls += entry.second;
    std::fprintf(stderr, "  %-16s %6ld %7.3f s ", kRpcNames[static_cast<std::size_t>(rpc)], calls,
                 calls > 0 ? c.seconds / static_cast<double>(calls) : 0.0);
    for (const auto& [code, n] : c.by_code) std::fprintf(stderr, " %d:%ld", code, n);
    std::fprintf(stderr, "\n");
  }
}

/// The oracle over one call's answer (see the file comment).
void judge(int rpc, const Message& request, const grpc::Status& status, const PourStream& stream) {
  using grpc::StatusCode;
  const std::string name = kRpcNames[static_cast<std::size_t>(rpc)];
  const StatusCode code = status.error_code();
  const std::string& message = status.error_message();
  ++rpcCounts()[static_cast<std::size_t>(rpc)].by_code[static_cast<int>(code)];
  const std::string said = name + ": status " + std::to_string(static_cast<int>(code)) + " '" + message.substr(0, 2000) + "'";
  const std::string where = name + " " + std::to_string(static_cast<int>(code)) + " ";

  static const std::set<StatusCode> allowed = {
      StatusCode::OK, StatusCode::INVALID_ARGUMENT, StatusCode::CANCELLED, StatusCode::DEADLINE_EXCEEDED,
      StatusCode::RESOURCE_EXHAUSTED, StatusCode::FAILED_PRECONDITION, StatusCode::UNAVAILABLE,
      StatusCode::UNIMPLEMENTED};
  if (code == StatusCode::INTERNAL || code == StatusCode::UNKNOWN)
    return finding(where + "internal: " + messageShape(message), "an internal error: " + said);
  if (allowed.count(code) == 0) return finding(where + "unexpected code", "an unexpected status code: " + said);
  if (message.size() > kMaxMessageBytes)
    return finding(where + "long: " + messageShape(message),
                   "a message of " + std::to_string(message.size()) + " bytes: " + said);
  if (!printable(message))
    return finding(where + "unprintable: " + messageShape(message), "a byte outside printable ASCII in the message: " + said);

  if (code == StatusCode::INVALID_ARGUMENT) {
    const std::string lead = "argument '";
    const std::size_t end = message.find("': ", lead.size());
    const std::string top = message.rfind(lead, 0) == 0 ? message.substr(lead.size(), message.find_first_of(".['", lead.size()) - lead.size()) : "";
    if (top.empty() || request.GetDescriptor()->FindFieldByName(top) == nullptr || end == std::string::npos ||
        end + 3 >= message.size())
      return finding(where + "unnamed: " + messageShape(message),
                     "INVALID_ARGUMENT without \"argument 'FIELD': REASON\" naming a field of " +
                         request.GetDescriptor()->name() + ": " + said);
  }
  if (code == StatusCode::OK) {
    if (const auto path = nonFinitePath(request, false))
      return finding(name + " NaN accepted: " + pathPrefix(*path, 2), "NaN accepted at '" + *path + "': " + said);
    if (const auto path = nonFinitePath(request, true))
      return finding(name + " infinity accepted: " + pathPrefix(*path, 2), "an infinity accepted at '" + *path + "': " + said);
  }
  if (rpc == kSimulatePour) {
    if (stream.results > 1 || stream.after_result)
      return finding(name + " stream", "SimulatePour sent " + std::to_string(stream.results) +
                                           " results, or events after the result: " + said);
    if (code == StatusCode::OK && stream.results != 1)
      return finding(name + " stream", "SimulatePour answered OK without a result: " + said);
  }
}

// ---- Valid bases ---------------------------------------------------------------------------------

/// Calls `visit` on `m` and every message inside it.
template <class Visit>
void forEachMessage(Message& m, const Visit& visit) {
  visit(m);
  const Reflection* r = m.GetReflection();
  std::vector<const FieldDescriptor*> fields;
  r->ListFields(m, &fields);
  for (const FieldDescriptor* f : fields) {
    if (f->cpp_type() != FieldDescriptor::CPPTYPE_MESSAGE) continue;
    if (!f->is_repeated()) forEachMessage(*r->MutableMessage(&m, f), visit);
    else
      for (int i = 0; i < r->FieldSize(m, f); ++i) forEachMessage(*r->MutableRepeatedMessage(&m, f, i), visit);
  }
}

/// A base made for the default limits, brought within the fuzzing server's: budgets, the
/// evaluation and OMPL time parameters and the simulated-time limit clamped.
void fitToLimits(Message& request, const decant::ServiceLimits& limits) {
  forEachMessage(request, [&](Message& m) {
    if (auto* options = dynamic_cast<decant::v1::PlanOptions*>(&m)) {
      if (options->has_budget()) {
        decant::v1::Budget* budget = options->mutable_budget();
        budget->set_max_evaluations(std::min<std::int64_t>(budget->max_evaluations(), limits.max_evaluations));
        budget->set_deadline_seconds(std::min(budget->deadline_seconds(), limits.max_deadline_seconds));
      }
      auto& parameters = *options->mutable_parameters();
      if (parameters.count("stack.max_evaluations") != 0)
        parameters["stack.max_evaluations"] =
            std::min(parameters["stack.max_evaluations"], static_cast<double>(limits.max_evaluations));
      if (parameters.count("ompl.time_limit") != 0)
        parameters["ompl.time_limit"] = std::min(parameters["ompl.time_limit"], limits.max_deadline_seconds);
    }
    if (auto* simulation = dynamic_cast<decant::v1::SimulatePourRequest*>(&m))
      simulation->set_max_robot_seconds(std::min(simulation->max_robot_seconds(), limits.max_robot_seconds));
  });
}

/// Whether the RPC has valid bases in malformed_requests (the requests with content).
bool hasBases(int rpc) { return rpc <= kReportOutcome || rpc == kSimulatePour; }

/// The valid bases of an RPC, fitted to the limits (one empty request for the RPCs without content).
const std::vector<std::shared_ptr<Message>>& bases(int rpc) {
  static std::array<std::vector<std::shared_ptr<Message>>, kRpcs> all;
  auto& made = all[static_cast<std::size_t>(rpc)];
  if (!made.empty()) return made;
  if (!hasBases(rpc)) {
    made.push_back(newRequest(rpc));
    return made;
  }
  for (int seed = 0; seed < kBases; ++seed) {
    std::shared_ptr<Message> base = decant::validRequest(kRpcNames[static_cast<std::size_t>(rpc)], seed).request;
    fitToLimits(*base, server().limits);
    made.push_back(std::move(base));
  }
  return made;
}

/// Words a string edit may set: every string of every base (names of robots, containers,
/// materials, scenes, joints, planners, stages, parameters), every name of the catalog and of the
/// planners' parameter tables, the reserved body names, the inline container texts, a few bogus ones.
const std::vector<std::string>& dictionary() {
  static const std::vector<std::string> words = [] {
    std::set<std::string> w = {"table", "source", "receiver", "source_put", "receiver_true", "gripper",
                               "grasp", "pour", "path", "regrasp", "spreading", "bogus", "operator",
                               "stack.", "ompl.", "..", "shape0", "["};
    const decant::ModelCatalog& catalog = *server().catalog;
    for (const auto& names : {catalog.robotNames(), catalog.containerNames(), catalog.materialNames(), catalog.sceneNames()})
      w.insert(names.begin(), names.end());
    for (const std::string& robot : catalog.robotNames())
      for (const std::string& joint : catalog.robot(robot, "robot")->jointNames()) w.insert(joint);
    const auto table = [&](const auto& parameters, const std::string& prefix) {
      for (const auto& p : parameters) w.insert(prefix + p.name);
    };
    table(decant::graspParameterTable(), "");
    table(decant::pourParameterTable(), "");
    table(decant::pathParameterTable(), "");
    table(decant::regraspParameterTable(), "");
    table(decant::spreadingParameterTable(), "");
    table(decant::omplParameterTable(), "ompl.");
    table(decant::stackParameterTable(), "stack.");
    for (const std::string& text : decant::inlineContainerTexts()) w.insert(text);
    for (int rpc = 0; rpc < kRpcs; ++rpc)
      for (const auto& base : bases(rpc))
        forEachMessage(*base, [&](Message& m) {
          const Reflection* r = m.GetReflection();
          std::vector<const FieldDescriptor*> fields;
          r->ListFields(m, &fields);
          for (const FieldDescriptor* f : fields) {
            if (f->cpp_type() != FieldDescriptor::CPPTYPE_STRING) continue;
            if (!f->is_repeated()) w.insert(r->GetString(m, f));
            else
              for (int i = 0; i < r->FieldSize(m, f); ++i) w.insert(r->GetRepeatedString(m, f, i));
          }
        });
    return std::vector<std::string>(w.begin(), w.end());
  }();
  return words;
}

// ---- Mutation by reflection ----------------------------------------------------------------------

/// The fuzz input's bytes, read front to back; zeros once they run out.
class Bytes {
public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool empty() const { return size_ == 0; }
  std::uint8_t byte() {
    if (size_ == 0) return 0;
    --size_;
    return *data_++;
  }
  std::uint16_t u16() { return static_cast<std::uint16_t>(byte() | (byte() << 8)); }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(byte()) << (8 * i);
    return v;
  }
  double f64() {
    const std::uint64_t bits = u64();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  /// Up to 255 bytes (the first byte says how many), each made 7-bit so the text stays valid
  /// UTF-8 (protobuf refuses other strings); NUL and control characters included.
  std::string text() {
    const std::size_t n = std::min<std::size_t>(byte(), size_);
    std::string out;
    for (std::size_t i = 0; i < n; ++i) out += static_cast<char>(byte() & 0x7f);
    return out;
  }

private:
  const std::uint8_t* data_;
  std::size_t size_;
};

/// One step from a message to one of its fields: the field and, in a repeated one, the element
/// (-1: the field itself).
struct Step {
  const FieldDescriptor* field;
  int index;
};
using FieldPath = std::vector<Step>;

/// What an edit acts on.
enum class Target { Floating, Integral, Text, Repeated, Map, Present };

bool isScalarOf(const FieldDescriptor* f, Target target) {
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE:
    case FieldDescriptor::CPPTYPE_FLOAT: return target == Target::Floating;
    case FieldDescriptor::CPPTYPE_STRING: return target == Target::Text;
    case FieldDescriptor::CPPTYPE_MESSAGE: return false;
    default: return target == Target::Integral;  // integers, enums, bools
  }
}

/// Every path in `m` an edit of `target` can act on. Unset messages are walked too (an edit
/// creates them), so fields a base never sets, and the other members of a oneof, are reached.
void collect(const Message& m, FieldPath& at, Target target, std::vector<FieldPath>& out) {
  const Descriptor* d = m.GetDescriptor();
  const Reflection* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    const bool message = f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE;
    at.push_back({f, -1});
    if (f->is_repeated()) {
      const int n = r->FieldSize(m, f);
      if (target == Target::Repeated || (target == Target::Present && n > 0) || (target == Target::Map && f->is_map()))
        out.push_back(at);
      for (int k = 0; k < n; ++k) {
        at.back().index = k;
        if (message) collect(r->GetRepeatedMessage(m, f, k), at, target, out);
        else if (isScalarOf(f, target)) out.push_back(at);
      }
    } else if (message) {
      if (target == Target::Present && r->HasField(m, f)) out.push_back(at);
      collect(r->GetMessage(m, f), at, target, out);
    } else if (isScalarOf(f, target) || (target == Target::Present && f->has_presence() && r->HasField(m, f))) {
      out.push_back(at);
    }
    at.pop_back();
  }
}

/// The message holding the path's last field, creating the messages on the way.
Message* holderOf(Message& root, const FieldPath& path) {
  Message* m = &root;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Reflection* r = m->GetReflection();
    m = path[i].index < 0 ? r->MutableMessage(m, path[i].field) : r->MutableRepeatedMessage(m, path[i].field, path[i].index);
  }
  return m;
}

/// A double for a numeric edit: the values validation must refuse or survive, or one from the input.
double floatingValue(Bytes& in, double current) {
  switch (in.byte() % 16) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return -std::numeric_limits<double>::infinity();
    case 3: return 1e308;
    case 4: return -1e308;
    case 5: return -1.0;
    case 6: return 0.0;
    case 7: return -0.0;
    case 8: return std::numeric_limits<double>::denorm_min();
    case 9: return 1e9;
    case 10: return -current;
    case 11: return current * 1e3;
    case 12: return current + 1e-7;
    case 13: return current * (1.0 + static_cast<std::int8_t>(in.byte()) / 64.0);
    case 14: return static_cast<std::int8_t>(in.byte());
    default: return in.f64();
  }
}

/// An integer for an integer or enum edit (steps from the current value wrap around).
std::int64_t integralValue(Bytes& in, std::int64_t current) {
  const auto wrapped = [](std::uint64_t v) { return static_cast<std::int64_t>(v); };
  switch (in.byte() % 12) {
    case 0: return 0;
    case 1: return 1;
    case 2: return -1;
    case 3: return wrapped(static_cast<std::uint64_t>(current) + 1);
    case 4: return wrapped(static_cast<std::uint64_t>(current) - 1);
    case 5: return std::numeric_limits<std::int64_t>::max();
    case 6: return std::numeric_limits<std::int64_t>::min();
    case 7: return std::numeric_limits<std::int32_t>::max();
    case 8: return server().limits.max_evaluations + 1;
    case 9: return static_cast<std::int8_t>(in.byte());
    case 10: return wrapped(static_cast<std::uint64_t>(current) * 2);
    default: return wrapped(in.u64());
  }
}

/// A string for a text edit.
std::string textValue(Bytes& in, const std::string& current) {
  const decant::ServiceLimits& limits = server().limits;
  switch (in.byte() % 8) {
    case 0: return {};
    case 1:
    case 2: return dictionary()[in.u16() % dictionary().size()];
    case 3: return in.text();
    case 4: {  // fuzz text spliced into the current text (inline YAML above all)
      const std::size_t at = current.empty() ? 0 : in.u16() % (current.size() + 1);
      return current.substr(0, at) + in.text() + current.substr(at);
    }
    case 5: {  // a part of the current text cut out
      if (current.empty()) return current;
      const std::size_t at = in.u16() % current.size();
      return current.substr(0, at) + current.substr(std::min(current.size(), at + 1 + in.byte()));
    }
    case 6: return std::string(limits.max_text_bytes + 1, 'x');
    default: return current + std::string(limits.max_yaml_bytes + 1 - std::min(current.size(), limits.max_yaml_bytes), ' ');
  }
}

/// Sets a scalar (field `f` of `m`, element `i` of a repeated one or -1) from the input.
void setScalar(Message& m, const FieldDescriptor* f, int i, Bytes& in) {
  const Reflection* r = m.GetReflection();
  const bool rep = i >= 0;
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE: {
      const double v = floatingValue(in, rep ? r->GetRepeatedDouble(m, f, i) : r->GetDouble(m, f));
      rep ? r->SetRepeatedDouble(&m, f, i, v) : r->SetDouble(&m, f, v);
      break;
    }
    case FieldDescriptor::CPPTYPE_FLOAT: {
      const float v = static_cast<float>(floatingValue(in, rep ? r->GetRepeatedFloat(m, f, i) : r->GetFloat(m, f)));
      rep ? r->SetRepeatedFloat(&m, f, i, v) : r->SetFloat(&m, f, v);
      break;
    }
    case FieldDescriptor::CPPTYPE_INT32: {
      const auto v = static_cast<std::int32_t>(integralValue(in, rep ? r->GetRepeatedInt32(m, f, i) : r->GetInt32(m, f)));
      rep ? r->SetRepeatedInt32(&m, f, i, v) : r->SetInt32(&m, f, v);
      break;
    }
    case FieldDescriptor::CPPTYPE_INT64: {
      const std::int64_t v = integralValue(in, rep ? r->GetRepeatedInt64(m, f, i) : r->GetInt64(m, f));
      rep ? r->SetRepeatedInt64(&m, f, i, v) : r->SetInt64(&m, f, v);
      break;
    }
    case FieldDescriptor::CPPTYPE_UINT32: {
      const auto current = static_cast<std::int64_t>(rep ? r->GetRepeatedUInt32(m, f, i) : r->GetUInt32(m, f));
      const auto v = static_cast<std::uint32_t>(integralValue(in, current));
      rep ? r->SetRepeatedUInt32(&m, f, i, v) : r->SetUInt32(&m, f, v);
      break;
    }
    case FieldDescriptor::CPPTYPE_UINT64: {
      const auto current = static_cast<std::int64_t>(rep ? r->GetRepeatedUInt64(m, f, i) : r->GetUInt64(m, f));
      const auto v = static_cast<std::uint64_t>(integralValue(in, current));
      rep ? r->SetRepeatedUInt64(&m, f, i, v) : r->SetUInt64(&m, f, v);
      break;
    }
    case FieldDescriptor::CPPTYPE_ENUM: {  // proto3 enums are open: unknown values travel too
      const auto v = static_cast<int>(integralValue(in, rep ? r->GetRepeatedEnumValue(m, f, i) : r->GetEnumValue(m, f)));
      rep ? r->SetRepeatedEnumValue(&m, f, i, v) : r->SetEnumValue(&m, f, v);
      break;
    }
    case FieldDescriptor::CPPTYPE_BOOL: {
      const bool v = !(rep ? r->GetRepeatedBool(m, f, i) : r->GetBool(m, f));
      rep ? r->SetRepeatedBool(&m, f, i, v) : r->SetBool(&m, f, v);
      break;
    }
    case FieldDescriptor::CPPTYPE_STRING: {
      const std::string v = textValue(in, rep ? r->GetRepeatedString(m, f, i) : r->GetString(m, f));
      rep ? r->SetRepeatedString(&m, f, i, v) : r->SetString(&m, f, v);
      break;
    }
    case FieldDescriptor::CPPTYPE_MESSAGE: break;
  }
}

/// Appends a copy of the last element of repeated field `f` (a default one when it is empty).
void appendCopy(Message& m, const FieldDescriptor* f) {
  const Reflection* r = m.GetReflection();
  const int n = r->FieldSize(m, f);
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE: r->AddDouble(&m, f, n > 0 ? r->GetRepeatedDouble(m, f, n - 1) : 0.0); break;
    case FieldDescriptor::CPPTYPE_FLOAT: r->AddFloat(&m, f, n > 0 ? r->GetRepeatedFloat(m, f, n - 1) : 0.0f); break;
    case FieldDescriptor::CPPTYPE_INT32: r->AddInt32(&m, f, n > 0 ? r->GetRepeatedInt32(m, f, n - 1) : 0); break;
    case FieldDescriptor::CPPTYPE_INT64: r->AddInt64(&m, f, n > 0 ? r->GetRepeatedInt64(m, f, n - 1) : 0); break;
    case FieldDescriptor::CPPTYPE_UINT32: r->AddUInt32(&m, f, n > 0 ? r->GetRepeatedUInt32(m, f, n - 1) : 0); break;
    case FieldDescriptor::CPPTYPE_UINT64: r->AddUInt64(&m, f, n > 0 ? r->GetRepeatedUInt64(m, f, n - 1) : 0); break;
    case FieldDescriptor::CPPTYPE_ENUM: r->AddEnumValue(&m, f, n > 0 ? r->GetRepeatedEnumValue(m, f, n - 1) : 0); break;
    case FieldDescriptor::CPPTYPE_BOOL: r->AddBool(&m, f, n > 0 && r->GetRepeatedBool(m, f, n - 1)); break;
    case FieldDescriptor::CPPTYPE_STRING: r->AddString(&m, f, n > 0 ? r->GetRepeatedString(m, f, n - 1) : ""); break;
    case FieldDescriptor::CPPTYPE_MESSAGE: {
      Message* added = r->AddMessage(&m, f);
      if (n > 0) added->CopyFrom(r->GetRepeatedMessage(m, f, n - 1));
      break;
    }
  }
}

/// Resizes repeated field `f`: emptied, one fewer or more, doubled, or just above a limit.
void resize(Message& m, const FieldDescriptor* f, Bytes& in) {
  const Reflection* r = m.GetReflection();
  const int n = r->FieldSize(m, f);
  const decant::ServiceLimits& limits = server().limits;
  int size = 0;
  switch (in.byte() % 8) {
    case 0: size = 0; break;
    case 1: size = n - 1; break;
    case 2: size = n + 1; break;
    case 3: size = 2 * n; break;
    case 4: size = in.byte() % 4; break;
    case 5: size = static_cast<int>(limits.max_obstacles + 1); break;  // also max_joints, max_parameters, ...
    case 6: size = static_cast<int>(limits.max_polygon_points + 1); break;
    default: size = in.byte(); break;
  }
  size = std::clamp(size, 0, kMaxResize);
  for (int k = n; k > size; --k) r->RemoveLast(&m, f);
  for (int k = n; k < size; ++k) appendCopy(m, f);
}

/// Picks one of the paths of `target` in `request` (none: nullopt).
std::optional<FieldPath> pick(const Message& request, Target target, Bytes& in) {
  std::vector<FieldPath> paths;
  FieldPath at;
  collect(request, at, target, paths);
  if (paths.empty()) return std::nullopt;
  return paths[in.u16() % paths.size()];
}

/// A field path as the decoder spells it: "situation.obstacles[2].pose".
std::string pathText(const FieldPath& path) {
  std::string out;
  for (const Step& step : path) {
    if (!out.empty()) out += '.';
    out += step.field->name();
    if (step.index >= 0) out += "[" + std::to_string(step.index) + "]";
  }
  return out;
}

/// A scalar's value for a description of the edits.
std::string valueText(const Message& m, const FieldDescriptor* f, int i) {
  const Reflection* r = m.GetReflection();
  const bool rep = i >= 0;
  char buffer[64];
  switch (f->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE:
      std::snprintf(buffer, sizeof buffer, "%.17g", rep ? r->GetRepeatedDouble(m, f, i) : r->GetDouble(m, f));
      return buffer;
    case FieldDescriptor::CPPTYPE_FLOAT:
      std::snprintf(buffer, sizeof buffer, "%.9g", rep ? r->GetRepeatedFloat(m, f, i) : r->GetFloat(m, f));
      return buffer;
    case FieldDescriptor::CPPTYPE_INT32: return std::to_string(rep ? r->GetRepeatedInt32(m, f, i) : r->GetInt32(m, f));
    case FieldDescriptor::CPPTYPE_INT64: return std::to_string(rep ? r->GetRepeatedInt64(m, f, i) : r->GetInt64(m, f));
    case FieldDescriptor::CPPTYPE_UINT32: return std::to_string(rep ? r->GetRepeatedUInt32(m, f, i) : r->GetUInt32(m, f));
    case FieldDescriptor::CPPTYPE_UINT64: return std::to_string(rep ? r->GetRepeatedUInt64(m, f, i) : r->GetUInt64(m, f));
    case FieldDescriptor::CPPTYPE_ENUM: return std::to_string(rep ? r->GetRepeatedEnumValue(m, f, i) : r->GetEnumValue(m, f));
    case FieldDescriptor::CPPTYPE_BOOL: return (rep ? r->GetRepeatedBool(m, f, i) : r->GetBool(m, f)) ? "true" : "false";
    case FieldDescriptor::CPPTYPE_STRING: {
      const std::string text = rep ? r->GetRepeatedString(m, f, i) : r->GetString(m, f);
      const std::string shown = decant::printableText(text.substr(0, 60));
      return "'" + shown + (text.size() > 60 ? "...' (" + std::to_string(text.size()) + " bytes)" : "'");
    }
    case FieldDescriptor::CPPTYPE_MESSAGE: break;
  }
  return "?";
}

/// The top-level fields a request sets: scalars with their values, messages by name, repeated
/// fields with their sizes ("planner='grasp', situation, parameters[3]").
std::string fieldsText(const Message& m) {
  const Reflection* r = m.GetReflection();
  std::vector<const FieldDescriptor*> fields;
  r->ListFields(m, &fields);
  std::string out;
  for (const FieldDescriptor* f : fields) {
    if (!out.empty()) out += ", ";
    if (f->is_repeated()) out += f->name() + "[" + std::to_string(r->FieldSize(m, f)) + "]";
    else if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) out += f->name();
    else out += f->name() + "=" + valueText(m, f, -1);
  }
  return out;
}

/// Applies one edit the input describes; appends what it did to `log` when given.
void edit(Message& request, Bytes& in, std::vector<std::string>* log) {
  // Scalars most often, numbers above all: they are most of every request.
  static constexpr std::array<Target, 6> kScalars = {Target::Floating, Target::Floating, Target::Floating,
                                                     Target::Floating, Target::Integral, Target::Text};
  const auto note = [&](const std::string& what) {
    if (log != nullptr) log->push_back(what);
  };
  const int kind = in.byte() % 10;
  if (kind < static_cast<int>(kScalars.size())) {
    const Target target = kScalars[static_cast<std::size_t>(kind)];
    const auto path = pick(request, target, in);
    if (!path) return;
    Message& m = *holderOf(request, *path);
    setScalar(m, path->back().field, path->back().index, in);
    note("set " + pathText(*path) + " = " + valueText(m, path->back().field, path->back().index));
  } else if (kind == 6) {
    const auto path = pick(request, Target::Repeated, in);
    if (!path) return;
    Message& m = *holderOf(request, *path);
    resize(m, path->back().field, in);
    note("resize " + pathText(*path) + " to " + std::to_string(m.GetReflection()->FieldSize(m, path->back().field)));
  } else if (kind == 7) {  // two elements swapped (joint names, polygons and obstacles have an order)
    const auto path = pick(request, Target::Repeated, in);
    if (!path) return;
    Message& m = *holderOf(request, *path);
    const int n = m.GetReflection()->FieldSize(m, path->back().field);
    if (n < 2) return;
    const int a = in.u16() % n, b = in.u16() % n;
    m.GetReflection()->SwapElements(&m, path->back().field, a, b);
    note("swap " + pathText(*path) + " [" + std::to_string(a) + "] and [" + std::to_string(b) + "]");
  } else if (kind == 8) {  // a field cleared: a message, an optional, a repeated field
    const auto path = pick(request, Target::Present, in);
    if (!path) return;
    Message* m = holderOf(request, *path);
    m->GetReflection()->ClearField(m, path->back().field);
    note("clear " + pathText(*path));
  } else {  // a named parameter added: a known or fuzzed name, a value from the numbers above
    const auto path = pick(request, Target::Map, in);
    if (!path) return;
    Message& m = *holderOf(request, *path);
    Message* entry = m.GetReflection()->AddMessage(&m, path->back().field);
    const Descriptor* type = entry->GetDescriptor();
    setScalar(*entry, type->map_key(), -1, in);
    setScalar(*entry, type->map_value(), -1, in);
    note("add " + pathText(*path) + "[" + valueText(*entry, type->map_key(), -1) + "] = " +
         valueText(*entry, type->map_value(), -1));
  }
}

/// The request of a mutation input: a base, edited, then through the wire format. Null when it
/// does not survive the trip (gRPC would refuse it). `log`, when given, receives the base and the edits.
std::unique_ptr<Message> mutatedRequest(int rpc, Bytes& in, std::vector<std::string>* log) {
  const auto& candidates = bases(rpc);
  const std::size_t index = in.byte() % candidates.size();
  const Message& base = *candidates[index];
  if (log != nullptr)
    log->push_back("base " + std::to_string(index) + " of " + kRpcNames[static_cast<std::size_t>(rpc)] + " (" +
                   fieldsText(base) + ")");
  std::unique_ptr<Message> edited(base.New());
  edited->CopyFrom(base);
  for (int k = 0; k < kMaxEdits && !in.empty(); ++k) edit(*edited, in, log);
  std::string wire;
  if (!edited->SerializeToString(&wire) || wire.size() > server().limits.max_request_bytes) return nullptr;
  std::unique_ptr<Message> request(base.New());
  if (!request->ParseFromString(wire)) return nullptr;
  return request;
}

// ---- Seeds ---------------------------------------------------------------------------------------

void writeFile(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// Seeds per RPC: every base unedited in the mutation mode, the first kRawSeeds as binary requests;
/// of SimulatePour, which runs up to kClientDeadline each, kSimulationSeeds in either mode. Every
/// seed runs once before fuzzing starts, whatever -max_total_time says, so they bound a short run.
constexpr std::size_t kRawSeeds = 4;
constexpr std::size_t kSimulationSeeds = 4;

/// The seed corpus (see kRawSeeds).
void writeSeeds(const std::string& dir) {
  std::filesystem::create_directories(dir);
  int n = 0;
  const auto name = [&] {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "seed_%04d", n++);
    return std::filesystem::path(dir) / buffer;
  };
  for (int rpc = 0; rpc < kRpcs; ++rpc) {
    const auto& candidates = bases(rpc);
    const std::size_t mutated = rpc == kSimulatePour ? kSimulationSeeds : candidates.size();
    const std::size_t raw = std::min(mutated, kRawSeeds);
    for (std::size_t i = 0; i < std::min(mutated, candidates.size()); ++i) {
      if (i < raw) writeFile(name(), std::string(1, static_cast<char>(rpc)) + candidates[i]->SerializeAsString());
      writeFile(name(), std::string{static_cast<char>(kRpcs + rpc), static_cast<char>(i)});
    }
  }
  std::printf("fuzz_service: wrote %d seeds to %s\n", n, dir.c_str());
}

/// Writes the request an input made as a binary-mode input (`path`), independent of the bases
/// and the edits, and in protobuf text format (`path`.txt), for regression tests.
void saveRequest(const std::string& path, int rpc, const Message& request) {
  writeFile(path, std::string(1, static_cast<char>(rpc)) + request.SerializeAsString());
  std::string text;
  google::protobuf::TextFormat::PrintToString(request, &text);
  writeFile(path + ".txt", text);
}

/// Every RPC of the service is called, in planning.proto's order.
void requireEveryRpc() {
  const google::protobuf::ServiceDescriptor& s = service();
  bool same = s.method_count() == kRpcs;
  for (int i = 0; same && i < kRpcs; ++i) same = s.method(i)->name() == kRpcNames[static_cast<std::size_t>(i)];
  if (!same) {
    std::fprintf(stderr, "fuzz_service: the RPCs of decant.v1.PlanningService are not the ones it calls; update kRpcNames\n");
    std::exit(2);
  }
}

/// Fills storeFill() with the first success and the first failure of every planner among the
/// ReportOutcome bases.
void makeStoreFill() {
  std::set<std::string> taken;
  for (int seed = 0; seed < 200 && taken.size() < 8; ++seed) {
    std::shared_ptr<Message> request = decant::validRequest("ReportOutcome", static_cast<std::uint64_t>(seed)).request;
    fitToLimits(*request, server().limits);
    const auto& report = static_cast<const decant::v1::ReportOutcomeRequest&>(*request);
    if (taken.insert(report.planner() + (report.success() ? "+" : "-")).second) storeFill().push_back(request);
  }
}

}  // namespace

/// libFuzzer's set-up: writes the seed corpus and exits under -write_seeds=DIR, else makes the
/// server and fills its store.
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  // Protobuf logs every invalid UTF-8 string it parses; thousands per second are noise here.
  google::protobuf::SetLogHandler([](google::protobuf::LogLevel, const char*, int, const std::string&) {});
  requireEveryRpc();
  const std::string flag = "-write_seeds=";
  for (int i = 1; i < *argc; ++i) {
    const std::string arg = (*argv)[i];
    if (arg.rfind(flag, 0) == 0) {
      writeSeeds(arg.substr(flag.size()));
      std::exit(0);
    }
  }
  (void)dictionary();  // the models and every base, before the first input
  (void)watcher();
  makeStoreFill();
  resetStore(true);
  if (std::getenv("DECANT_FUZZ_SUMMARY") != nullptr) {
    (void)rpcCounts();  // made before the handler is registered, so destroyed after it ran
    std::atexit(printSummary);
  }
  return 0;
}

/// One input: the first byte's RPC and mode, then the request (see the file comment).
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0 || size > server().limits.max_request_bytes) return 0;  // gRPC refuses larger requests
  g_input = std::string_view(reinterpret_cast<const char*>(data), size);
  const int mode = data[0] % (2 * kRpcs);
  const int rpc = mode % kRpcs;
  std::unique_ptr<Message> request;
  if (mode < kRpcs) {
    request = newRequest(rpc);
    if (!request->ParseFromArray(data + 1, static_cast<int>(size - 1))) return 0;
  } else {
    Bytes in(data + 1, size - 1);
    std::vector<std::string> edits;
    request = mutatedRequest(rpc, in, tracing() ? &edits : nullptr);
    for (const std::string& e : edits) std::fprintf(stderr, "fuzz_service:   %s\n", e.c_str());
    if (request == nullptr) return 0;
  }
  if (const char* save = std::getenv("DECANT_FUZZ_SAVE_REQUEST")) saveRequest(save, rpc, *request);
  PourStream stream;
  const Clock::time_point start = Clock::now();
  const grpc::Status status = callRpc(rpc, *request, stream);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  rpcCounts()[static_cast<std::size_t>(rpc)].seconds += seconds;
  if (tracing()) {
    const std::string events = rpc != kSimulatePour ? "" : " (" + std::to_string(stream.states) + " states, " +
                                                              std::to_string(stream.results) + " results)";
    std::fprintf(stderr, "fuzz_service: %s %.3f s: status %d '%s'%s\n", kRpcNames[static_cast<std::size_t>(rpc)], seconds,
                 static_cast<int>(status.error_code()), status.error_message().substr(0, 300).c_str(), events.c_str());
  }
  judge(rpc, *request, status, stream);
  resetStore(false);
  return 0;
}
