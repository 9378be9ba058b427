// The field catalogue (issue 21, targets): for every call and every field of its request, each
// value that field cannot take (NaN, +-Inf, +-1e308, a negative size, an empty or garbage name,
// an oversized string, a wrong-length or oversized repeated field, an unknown enum, an out-of-range
// named parameter), sent over gRPC to one real server on loopback. Every answer must be a refusal,
// INVALID_ARGUMENT naming the field (or its parent message), under 1 KB; the store must hold
// nothing from a refused request. Every number of the inline container models is replaced in turn
// by values no model may hold (1e308, 1e100, -1e100, NaN, +-Inf). The mutations are derived from
// the request descriptors by reflection, so a field added to planning.proto is covered without
// editing this test.

#include "malformed_requests.hpp"

#include "service_test_util.hpp"
#include "decant/learners/experience_store.hpp"
#include "decant/planners/grasp_parameters.hpp"
#include "decant/planners/ompl_parameters.hpp"
#include "decant/planners/path_parameters.hpp"
#include "decant/planners/pour_parameters.hpp"
#include "decant/planners/regrasp_parameters.hpp"
#include "decant/planners/spreading_parameters.hpp"
#include "decant/service/planning_server.hpp"
#include "decant/sim_service/kinematic_pour_simulator.hpp"
#include "decant/v1/planning.grpc.pb.h"

#include <google/protobuf/descriptor.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace decant {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;

/// Bases per call: seeds of validRequest (scene-based and explicit situations, inline models).
constexpr std::uint64_t kBaseSeeds[] = {1, 2, 3, 4};
/// Failures reported in full (the counts cover all).
constexpr int kReported = 60;
/// Nesting depth the schema walk follows (Situation inside ReportOutcome.path is at depth 3).
constexpr int kMaxDepth = 8;

/// Leaf names whose value is looked up by name: anything else than a known name is refused.
const std::set<std::string> kLookupFields = {"scene", "robot", "model", "yaml", "material", "planner",
                                             "stage", "joint_names", "body_a", "body_b", "family", "grasp_family"};
/// Leaf names that must not be empty when set.
const std::set<std::string> kNonEmptyFields = {"planner", "joint_names", "body_a", "body_b", "model", "yaml"};
/// Number fields that cannot be negative (sizes, masses, durations, forces, budgets, openings).
const std::set<std::string> kNonNegativeFields = {
    "radius", "length", "fill_mass", "target_amount", "max_flow_duration", "max_robot_seconds", "grip_force",
    "deadline_seconds", "max_evaluations", "gripper_opening", "max_source_tilt"};

/// One step from a message to a field of it (index -1: a singular field; else an element).
struct Step {
  const FieldDescriptor* field;
  int index;
};

/// A mutation: what to do at the end of a path of steps.
struct Mutation {
  std::string method;
  std::shared_ptr<Message> request;
  std::string field;  ///< The mutated field's path.
  std::string kind;   ///< "nan", "oversized_string", ...
};

std::string pathOf(const std::vector<Step>& steps) {
  std::string path;
  for (const Step& s : steps) {
    path += (path.empty() ? "" : ".") + s.field->name();
    if (s.index >= 0) path += "[" + std::to_string(s.index) + "]";
  }
  return path;
}

/// The message that holds the last step's field, created along the way as needed.
Message* holder(Message& root, const std::vector<Step>& steps) {
  Message* m = &root;
  for (std::size_t i = 0; i + 1 < steps.size(); ++i) {
    const Step& s = steps[i];
    const Reflection* r = m->GetReflection();
    m = s.index >= 0 ? r->MutableRepeatedMessage(m, s.field, s.index) : r->MutableMessage(m, s.field);
  }
  return m;
}

/// The parent field path: "a.b.c" -> "a.b", "a.b[2]" -> "a.b".
std::string parentOf(const std::string& path) {
  const auto cut = path.find_last_of(".[");
  return cut == std::string::npos ? std::string() : path.substr(0, cut);
}

/// A refusal names the mutated field, a part of it, or its parent message; or a message above it
/// that the call does not take at all ("must not be set": a situation beside a polygon).
bool namesField(const std::string& argument, const std::string& field, const std::string& message) {
  if (argument.empty()) return false;
  if (expectedFieldMatches(argument, field) || argument == parentOf(field)) return true;
  return expectedFieldMatches(field, argument) && message.find("must not be set") != std::string::npos;
}

/// The named parameters of a call's options, with their ranges.
std::vector<std::pair<std::string, ParameterRange>> parameterRanges(const std::string& method) {
  std::vector<std::pair<std::string, ParameterRange>> out;
  const auto add = [&](const auto& table, const std::string& prefix) {
    for (const auto& p : table) out.emplace_back(prefix + p.name, p.range);
  };
  if (method == "PlanGrasp") add(graspParameterTable(), "");
  if (method == "PlanPourLocation") add(pourParameterTable(), "");
  if (method == "PlanRegrasp") add(regraspParameterTable(), "");
  if (method == "PlanSpreading") add(spreadingParameterTable(), "");
  if (method == "PlanPath" || method == "ReportOutcome") {
    add(pathParameterTable(), "");
    add(omplParameterTable(), "ompl.");
  }
  return out;
}

/// Every mutation of a base request, from its descriptor.
class Catalogue {
public:
  Catalogue(std::string method, const Message& base, const ServiceLimits& limits)
      : method_(std::move(method)), base_(base), limits_(limits) {}

  std::vector<Mutation> mutations() {
    visit(base_.GetDescriptor(), &base_, {}, 0);
    return std::move(out_);
  }

private:
  void add(const std::vector<Step>& steps, const std::string& kind, const std::function<void(Message&)>& apply,
           const std::string& field) {
    std::shared_ptr<Message> copy(base_.New());
    copy->CopyFrom(base_);
    apply(*copy);
    out_.push_back({method_, std::move(copy), field.empty() ? pathOf(steps) : field, kind});
  }

  void visit(const Descriptor* type, const Message* present, std::vector<Step> steps, int depth) {
    if (depth > kMaxDepth) return;
    for (int i = 0; i < type->field_count(); ++i) {
      const FieldDescriptor* f = type->field(i);
      const Reflection* r = present != nullptr ? present->GetReflection() : nullptr;
      // A oneof member the base does not use: setting one value of it would leave its siblings at
      // defaults that are invalid in themselves (a capsule of length 0), so nothing names it alone.
      if (f->containing_oneof() != nullptr && (r == nullptr || !r->HasField(*present, f))) continue;
      std::vector<Step> here = steps;
      if (f->is_map()) {
        here.push_back({f, -1});
        mapField(here, f);
      } else if (f->is_repeated()) {
        const int size = r != nullptr ? r->FieldSize(*present, f) : 0;
        here.push_back({f, -1});
        repeatedField(here, f, size);
        if (size > 0) {
          std::vector<Step> first = steps;
          first.push_back({f, 0});
          if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE)
            visit(f->message_type(), &r->GetRepeatedMessage(*present, f, 0), first, depth + 1);
          else
            leaf(first, f);
        }
      } else if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
        here.push_back({f, -1});
        const Message* child = r != nullptr && r->HasField(*present, f) ? &r->GetMessage(*present, f) : nullptr;
        visit(f->message_type(), child, here, depth + 1);
      } else {
        here.push_back({f, -1});
        leaf(here, f);
      }
    }
  }

  // A scalar value (singular, or element 0 of a repeated field).
  void leaf(const std::vector<Step>& steps, const FieldDescriptor* f) {
    const Step last = steps.back();
    const std::string name = f->name();
    const auto setDouble = [steps, last](double v) {
      return [steps, last, v](Message& m) {
        Message* h = holder(m, steps);
        const Reflection* r = h->GetReflection();
        const bool is_float = last.field->cpp_type() == FieldDescriptor::CPPTYPE_FLOAT;
        if (last.index >= 0) {
          if (is_float) r->SetRepeatedFloat(h, last.field, last.index, static_cast<float>(v));
          else r->SetRepeatedDouble(h, last.field, last.index, v);
        } else if (is_float) {
          r->SetFloat(h, last.field, static_cast<float>(v));
        } else {
          r->SetDouble(h, last.field, v);
        }
      };
    };
    const auto setString = [steps, last](std::string v) {
      return [steps, last, v](Message& m) {
        Message* h = holder(m, steps);
        if (last.index >= 0) h->GetReflection()->SetRepeatedString(h, last.field, last.index, v);
        else h->GetReflection()->SetString(h, last.field, v);
      };
    };
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE:
      case FieldDescriptor::CPPTYPE_FLOAT: {
        const double inf = std::numeric_limits<double>::infinity();
        add(steps, "nan", setDouble(std::nan("")), {});
        add(steps, "+inf", setDouble(inf), {});
        add(steps, "-inf", setDouble(-inf), {});
        if (f->cpp_type() == FieldDescriptor::CPPTYPE_DOUBLE) {
          add(steps, "+1e308", setDouble(1e308), {});
          add(steps, "-1e308", setDouble(-1e308), {});
        }
        if (kNonNegativeFields.count(name) > 0) add(steps, "negative", setDouble(-1.0), {});
        break;
      }
      case FieldDescriptor::CPPTYPE_INT64: {
        if (name != "max_evaluations") break;  // The only signed count of the protocol.
        add(steps, "negative", [steps, last](Message& m) {
          Message* h = holder(m, steps);
          h->GetReflection()->SetInt64(h, last.field, -1);
        }, {});
        add(steps, "huge_count", [steps, last](Message& m) {
          Message* h = holder(m, steps);
          h->GetReflection()->SetInt64(h, last.field, std::numeric_limits<std::int64_t>::max());
        }, {});
        break;
      }
      case FieldDescriptor::CPPTYPE_ENUM:
        add(steps, "unknown_enum", [steps, last](Message& m) {
          Message* h = holder(m, steps);
          h->GetReflection()->SetEnumValue(h, last.field, 97);
        }, {});
        break;
      case FieldDescriptor::CPPTYPE_STRING: {
        const bool yaml = name == "yaml";
        const std::size_t limit = yaml ? limits_.max_yaml_bytes : limits_.max_text_bytes;
        add(steps, "oversized_string", setString(std::string(limit + 1, 'a')), {});
        if (kLookupFields.count(name) > 0) {
          add(steps, "control_bytes", setString(std::string(2000, '\x01')), {});
          add(steps, "nul_name", setString(std::string("iiwa14\0x", 8)), {});
        }
        if (kNonEmptyFields.count(name) > 0) add(steps, "empty", setString(""), {});
        break;
      }
      default: break;  // Booleans and the unsigned seed take every value.
    }
  }

  // A whole repeated field: one element too many or too few where the length is fixed, and more
  // elements than the limits allow.
  void repeatedField(const std::vector<Step>& steps, const FieldDescriptor* f, int size) {
    const std::string name = f->name();
    const auto grow = [steps, f](int count) {
      return [steps, f, count](Message& m) {
        Message* h = holder(m, steps);
        const Reflection* r = h->GetReflection();
        const int n = r->FieldSize(*h, f);
        for (int i = 0; i < count; ++i) {
          switch (f->cpp_type()) {
            case FieldDescriptor::CPPTYPE_DOUBLE: r->AddDouble(h, f, n > 0 ? r->GetRepeatedDouble(*h, f, 0) : 0.0); break;
            case FieldDescriptor::CPPTYPE_STRING: r->AddString(h, f, n > 0 ? r->GetRepeatedString(*h, f, 0) : "x"); break;
            case FieldDescriptor::CPPTYPE_MESSAGE: {
              Message* added = r->AddMessage(h, f);
              if (n > 0) added->CopyFrom(r->GetRepeatedMessage(*h, f, 0));
              break;
            }
            default: break;
          }
        }
      };
    };
    std::size_t limit = 0;
    if (name == "obstacles") limit = limits_.max_obstacles;
    if (name == "shapes") limit = limits_.max_shapes;
    if (name == "joint_positions" || name == "joint_names" || name == "target_joints") limit = limits_.max_joints;
    if (name == "polygon") limit = limits_.max_polygon_points;
    if (name == "allowed_contacts") limit = limits_.max_allowed_contacts;
    if (name == "parameters") limit = 5;  // ReportOutcome: 3 or 5 values.
    if (limit > 0) add(steps, "oversized_repeated", grow(static_cast<int>(limit) + 1 - std::min(size, 1)), {});
    // Fixed lengths: the arm's joints, the planner's parameters.
    const bool fixed = name == "joint_positions" || name == "target_joints" || name == "parameters";
    if (fixed && size > 0) {
      add(steps, "one_too_many", grow(1), {});
      add(steps, "one_too_few", [steps, f](Message& m) {
        Message* h = holder(m, steps);
        h->GetReflection()->RemoveLast(h, f);
      }, {});
    }
  }

  // The named parameters: an unknown name, every known one just outside its range, and too many.
  void mapField(const std::vector<Step>& steps, const FieldDescriptor* f) {
    const std::string path = pathOf(steps);
    const auto put = [steps, f](std::string key, double value) {
      return [steps, f, key, value](Message& m) {
        Message* h = holder(m, steps);
        Message* entry = h->GetReflection()->AddMessage(h, f);
        const Reflection* er = entry->GetReflection();
        er->SetString(entry, f->message_type()->map_key(), key);
        er->SetDouble(entry, f->message_type()->map_value(), value);
      };
    };
    add(steps, "unknown_parameter", put("no_such_parameter", 1.0), path + "[\"no_such_parameter\"]");
    for (const auto& [name, range] : parameterRanges(method_)) {
      const std::string field = path + "[\"" + name + "\"]";
      if (std::isfinite(range.hi)) add(steps, "above_range", put(name, range.hi + std::max(1.0, std::abs(range.hi))), field);
      if (std::isfinite(range.lo)) add(steps, "below_range", put(name, range.lo - std::max(1.0, std::abs(range.lo))), field);
      add(steps, "nan_parameter", put(name, std::nan("")), field);
    }
    add(steps, "oversized_map", [steps, f, limit = limits_.max_parameters](Message& m) {
      Message* h = holder(m, steps);
      for (std::size_t i = 0; i <= limit; ++i) {
        Message* entry = h->GetReflection()->AddMessage(h, f);
        entry->GetReflection()->SetString(entry, f->message_type()->map_key(), "p" + std::to_string(i));
        entry->GetReflection()->SetDouble(entry, f->message_type()->map_value(), 1.0);
      }
    }, path);
  }

  std::string method_;
  const Message& base_;
  const ServiceLimits& limits_;
  std::vector<Mutation> out_;
};

/// The numbers of a YAML text: (offset, length) of every token that starts after a space, '[', ','
/// or '{' and reads as a number.
std::vector<std::pair<std::size_t, std::size_t>> numberTokens(const std::string& text) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const bool starts = std::isdigit(static_cast<unsigned char>(c)) || (c == '-' && i + 1 < text.size() &&
                                                                       std::isdigit(static_cast<unsigned char>(text[i + 1])));
    if (!starts || (i > 0 && std::string(" [,{").find(text[i - 1]) == std::string::npos)) continue;
    std::size_t j = i + 1;
    while (j < text.size() && std::string("0123456789.eE+-").find(text[j]) != std::string::npos) ++j;
    out.emplace_back(i, j - i);
    i = j;
  }
  return out;
}

/// Every number of the inline container texts replaced, in turn, by values no model may hold, in
/// a PlanGrasp of the shipped scene: refused naming the inline field.
std::vector<Mutation> inlineModelMutations() {
  std::vector<Mutation> out;
  const std::vector<std::string> texts = inlineContainerTexts();
  for (std::size_t t = 0; t < texts.size(); ++t) {
    const std::string role = texts[t].find("role: source") != std::string::npos ? "source" : "receiver";
    for (const auto& [offset, length] : numberTokens(texts[t]))
      for (const std::string value : {"1e308", "1e100", "-1e100", ".nan", ".inf", "-.inf"}) {
        std::string text = texts[t];
        text.replace(offset, length, value);
        auto request = std::make_shared<v1::PlanGraspRequest>();
        request->mutable_situation()->set_scene("iiwa14_default");
        v1::ContainerRef* ref = role == "source" ? request->mutable_situation()->mutable_source()
                                                 : request->mutable_situation()->mutable_receiver();
        ref->set_yaml(text);
        request->mutable_options()->mutable_budget()->set_max_evaluations(100);
        out.push_back({"PlanGrasp", request, "situation." + role + ".yaml", "inline_model " + value});
      }
  }
  return out;
}

std::chrono::system_clock::time_point deadline() { return std::chrono::system_clock::now() + std::chrono::seconds(60); }

TEST(FieldCatalogue, EveryInvalidValueOfEveryFieldIsRefusedNamingIt) {
  test::TempDir dir;
  auto store = std::make_shared<SqliteExperienceStore>(dir.file("store.sqlite"));
  ServiceConfig config;
  config.listen_address = "127.0.0.1:0";
  config.worker_threads = 2;
  PlanningServer server(config, test::sharedCatalog(), store, std::make_shared<KinematicPourSimulator>());
  auto stub = v1::PlanningService::NewStub(grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));

  std::vector<Mutation> mutations;
  for (const std::string& method : malformedMethods())
    for (const std::uint64_t seed : kBaseSeeds) {
      const MalformedRequest base = validRequest(method, seed);
      // The base itself is valid: every refusal below is the mutation's.
      ASSERT_NO_THROW(decodeRequest(test::defaultDecoder(), method, *base.request)) << method << " base " << seed;
      for (Mutation& m : Catalogue(method, *base.request, config.limits).mutations()) mutations.push_back(std::move(m));
    }
  const std::vector<Mutation> inline_models = inlineModelMutations();
  ASSERT_GT(inline_models.size(), 100u);
  mutations.insert(mutations.end(), inline_models.begin(), inline_models.end());
  ASSERT_GT(mutations.size(), 1000u);
  const std::size_t stored_before = store->count();

  std::map<std::string, int> by_method, by_kind;
  int accepted = 0, wrong_status = 0, too_long = 0, unnamed = 0, reported = 0;
  for (const Mutation& m : mutations) {
    int events = 0;
    const grpc::Status status = sendRequest(*stub, m.method, *m.request, deadline(), &events);
    ++by_method[m.method];
    ++by_kind[m.kind];
    const std::string& message = status.error_message();
    const bool is_accepted = status.ok();
    const bool is_wrong = !is_accepted && status.error_code() != grpc::StatusCode::INVALID_ARGUMENT;
    const bool is_long = message.size() >= 1024;
    const bool is_unnamed = !is_accepted && !is_wrong && !namesField(argumentOf(message), m.field, message);
    accepted += is_accepted;
    wrong_status += is_wrong;
    too_long += is_long;
    unnamed += is_unnamed;
    if ((is_accepted || is_wrong || is_long || is_unnamed || events > 0) && ++reported <= kReported)
      ADD_FAILURE() << m.method << " " << m.field << " (" << m.kind << "): code " << static_cast<int>(status.error_code())
                    << " '" << message.substr(0, 300) << "'" << (events ? " after stream events" : "");
  }
  std::cout << "field catalogue: " << mutations.size() << " invalid requests; accepted " << accepted
            << ", refused with another status " << wrong_status << ", messages >= 1 KB " << too_long
            << ", not naming the field " << unnamed << "\n  by call:";
  for (const auto& [method, count] : by_method) std::cout << " " << method << " " << count;
  std::cout << "\n  by kind:";
  for (const auto& [kind, count] : by_kind) std::cout << " " << kind << " " << count;
  std::cout << "\n";
  EXPECT_EQ(accepted, 0);
  EXPECT_EQ(wrong_status, 0);
  EXPECT_EQ(too_long, 0);
  EXPECT_EQ(unnamed, 0);
  EXPECT_EQ(store->count(), stored_before) << "a refused ReportOutcome reached the store";
  for (const std::string& method : malformedMethods()) EXPECT_GT(by_method[method], 50) << method;
}

}  // namespace
}  // namespace decant
