#pragma once
// Generated malformed service requests (issue 7 §3): each starts from a valid request built from a
// shipped scene and carries exactly one corruption from a broad catalogue (non-finite numbers,
// bad quaternions, unknown names, oversize repeated fields, bad polygons, budgets out of range,
// bad inline YAML, missing messages, ...), with the field path the INVALID_ARGUMENT answer must
// name. Shared by the decoder's test, the real-server suite and the fuzz target's seed corpus.
// The bases are built against the shipped models ($DECANT_MODEL_DIR or the source tree's models),
// loaded once on first use; they stay within the default ServiceLimits and any wider ones.

#include "decant/service/request_decoder.hpp"
#include "decant/service/service_config.hpp"

#include "decant/v1/planning.grpc.pb.h"

#include <google/protobuf/message.h>
#include <grpcpp/support/status.h>

#include <chrono>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace decant {

/// One malformed request.
struct MalformedRequest {
  std::string method;      ///< "PlanGrasp", "PlanPourLocation", "PlanPath", "PlanRegrasp", "PlanSpreading", "ReportOutcome" or "SimulatePour".
  std::shared_ptr<google::protobuf::Message> request; ///< The concrete v1 request of `method`.
  std::string field;       ///< Field the error's argument must name, itself or a part of it ("situation.robot_state.joint_positions[3]").
  std::string kind;        ///< The corruption's catalogue name ("nonfinite_joint"), for counting; "valid" for a base.
  std::string description; ///< What was done, for failure messages.
};

/// The seven request methods the generator covers, in a fixed order.
const std::vector<std::string>& malformedMethods();
/// Every corruption kind of the catalogue, in a fixed order.
std::vector<std::string> malformedKinds();

/// `count` malformed requests, reproducible from `seed`; every kind appears once `count` is at
/// least the catalogue's size (kinds are dealt in turn, methods drawn among those a kind applies to).
/// Oversize fields are sized one or more beyond `limits`.
std::vector<MalformedRequest> generateMalformedRequests(std::uint64_t seed, std::size_t count,
                                                        const ServiceLimits& limits);
/// The valid request of `method` a corruption starts from (drawn from `seed`), for checking that
/// the bases themselves decode.
MalformedRequest validRequest(const std::string& method, std::uint64_t seed);

/// True when an error's argument names the expected field: equal to it, or a part of it (it
/// continues with '.' or '['), so "situation.source" matches "situation.source.model" but not
/// "situation.source_pose".
bool expectedFieldMatches(const std::string& argument, const std::string& field);

/// The valid inline container texts (a source and a receiver the bases use, then a revolved mug
/// with a handle and a carton, in the format of models/containers/*.yaml), for the field
/// catalogue and seed corpora; each says its role.
std::vector<std::string> inlineContainerTexts();

/// Decodes `request` (the v1 request of `method`) with the decoder method of `method`; throws what
/// the decoder throws.
void decodeRequest(const RequestDecoder& decoder, const std::string& method, const google::protobuf::Message& request);
/// decodeRequest() of a generated request.
void decodeMalformed(const RequestDecoder& decoder, const MalformedRequest& request);

/// Sends `request` (the v1 request of `method`, any of the eleven calls) over `stub` with a
/// deadline; `events` counts SimulatePour's streamed events (0 for the other calls).
grpc::Status sendRequest(v1::PlanningService::Stub& stub, const std::string& method,
                         const google::protobuf::Message& request, std::chrono::system_clock::time_point deadline,
                         int* events);

/// sendRequest() within a context the caller holds (to cancel it from another thread).
grpc::Status sendRequestWith(v1::PlanningService::Stub& stub, grpc::ClientContext& context, const std::string& method,
                             const google::protobuf::Message& request, int* events);

/// The field a refusal names: "argument 'FIELD': REASON" gives FIELD (empty when it does not read so).
std::string argumentOf(const std::string& message);

}  // namespace decant
