// The validation suite of issue 7 §3: at least 1,000 generated malformed requests, each decoded by
// the real RequestDecoder over the shipped models, each refused with InvalidArgument naming the
// corrupted field; the valid requests they start from decode.

#include "malformed_requests.hpp"

#include "decant/core/error.hpp"
#include "decant/service/model_catalog.hpp"
#include "decant/service/request_decoder.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <set>
#include <string>

namespace decant {
namespace {

/// Requests in the suite (issue 7 §3: at least 1,000).
constexpr std::size_t kSuiteSize = 1500;

const ModelCatalog& catalog() {
  static const ModelCatalog models(DECANT_TEST_MODEL_DIR);
  return models;
}

/// The message's bytes with map entries in a fixed order.
std::string bytesOf(const google::protobuf::Message& message) {
  std::string out;
  google::protobuf::io::StringOutputStream stream(&out);
  google::protobuf::io::CodedOutputStream coded(&stream);
  coded.SetSerializationDeterministic(true);
  message.SerializeToCodedStream(&coded);
  coded.Trim();
  return out;
}

/// "OK" when decoding throws InvalidArgument naming `expected`; otherwise what happened.
std::string outcomeOf(const RequestDecoder& decoder, const MalformedRequest& request) {
  try {
    decodeMalformed(decoder, request);
    return "decoded without error";
  } catch (const InvalidArgument& e) {
    if (!expectedFieldMatches(e.argument(), request.field))
      return "InvalidArgument names '" + e.argument() + "', expected '" + request.field + "': " + e.what();
    const std::string message = e.what();
    const std::string prefix = "argument '" + e.argument() + "': ";
    if (message.size() <= prefix.size()) return "InvalidArgument without a reason: " + message;
    return "OK";
  } catch (const std::exception& e) {
    return std::string("threw another exception: ") + e.what();
  }
}

TEST(MalformedRequests, EveryGeneratedRequestIsRefusedNamingItsField) {
  const ServiceLimits limits;
  const RequestDecoder decoder(catalog(), limits);
  const std::vector<MalformedRequest> requests = generateMalformedRequests(20240507, kSuiteSize, limits);
  ASSERT_GE(requests.size(), 1000u);
  std::map<std::string, int> by_kind, by_method;
  int failures = 0;
  for (const MalformedRequest& request : requests) {
    ASSERT_TRUE(request.request) << request.description;
    ASSERT_FALSE(request.field.empty()) << request.description;
    const std::string outcome = outcomeOf(decoder, request);
    if (outcome != "OK") {
      ++failures;
      ADD_FAILURE() << request.description << ": " << outcome;
      if (failures > 30) FAIL() << "stopping after 30 failures";
    }
    ++by_kind[request.kind];
    ++by_method[request.method];
  }
  // Every catalogue kind appears, several times, and every method.
  for (const std::string& kind : malformedKinds()) EXPECT_GE(by_kind[kind], 10) << kind;
  for (const std::string& method : malformedMethods()) EXPECT_GE(by_method[method], 50) << method;
  EXPECT_EQ(by_kind.size(), malformedKinds().size());
}

TEST(MalformedRequests, AnotherSeedWithTightLimitsIsRefusedToo) {
  // Tighter limits move every "oversize" boundary; the requests follow them.
  ServiceLimits limits;
  limits.max_obstacles = 8;
  limits.max_shapes = 4;
  limits.max_polygon_points = 40;
  limits.max_joints = 12;
  limits.max_parameters = 6;
  limits.max_allowed_contacts = 5;
  limits.max_text_bytes = 80;
  limits.max_yaml_bytes = 2048;
  limits.max_coordinate = 5.0;
  limits.max_evaluations = 500;
  limits.max_deadline_seconds = 40.0;
  const RequestDecoder decoder(catalog(), limits);
  const std::vector<MalformedRequest> requests = generateMalformedRequests(7, 2 * malformedKinds().size(), limits);
  int failures = 0;
  for (const MalformedRequest& request : requests) {
    const std::string outcome = outcomeOf(decoder, request);
    if (outcome != "OK") {
      ++failures;
      ADD_FAILURE() << request.description << ": " << outcome;
      if (failures > 30) FAIL() << "stopping after 30 failures";
    }
  }
}

TEST(MalformedRequests, GenerationIsReproducible) {
  const ServiceLimits limits;
  const auto a = generateMalformedRequests(99, 200, limits);
  const auto b = generateMalformedRequests(99, 200, limits);
  const auto c = generateMalformedRequests(100, 200, limits);
  ASSERT_EQ(a.size(), 200u);
  int differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(bytesOf(*a[i].request), bytesOf(*b[i].request)) << a[i].description;
    EXPECT_EQ(a[i].field, b[i].field);
    EXPECT_EQ(a[i].kind, c[i].kind);  // kinds are dealt in turn, whatever the seed
    if (bytesOf(*a[i].request) != bytesOf(*c[i].request)) ++differing;
  }
  EXPECT_GE(differing, 190);  // another seed gives other requests
}

TEST(MalformedRequests, ValidBasesDecode) {
  const RequestDecoder decoder(catalog(), ServiceLimits{});
  for (const std::string& method : malformedMethods()) {
    for (std::uint64_t seed = 0; seed < 60; ++seed) {
      const MalformedRequest request = validRequest(method, seed);
      try {
        decodeMalformed(decoder, request);
      } catch (const std::exception& e) {
        ADD_FAILURE() << request.description << ": " << e.what() << "\n" << request.request->DebugString().substr(0, 4000);
      }
    }
  }
}

TEST(MalformedRequests, BasesSurviveTheWireAndStillFail) {
  // The same requests after serialization (what a client sends) decode the same way.
  const ServiceLimits limits;
  const RequestDecoder decoder(catalog(), limits);
  for (const MalformedRequest& original : generateMalformedRequests(5, malformedKinds().size(), limits)) {
    MalformedRequest copy = original;
    std::shared_ptr<google::protobuf::Message> parsed(original.request->New());
    ASSERT_TRUE(parsed->ParseFromString(original.request->SerializeAsString())) << original.description;
    copy.request = parsed;
    EXPECT_EQ(outcomeOf(decoder, copy), "OK") << original.description;
  }
}

TEST(MalformedRequests, FieldMatchingNeedsAWholeName) {
  EXPECT_TRUE(expectedFieldMatches("situation.source", "situation.source"));
  EXPECT_TRUE(expectedFieldMatches("situation.source.model", "situation.source"));
  EXPECT_TRUE(expectedFieldMatches("situation.obstacles[2].name", "situation.obstacles"));
  EXPECT_FALSE(expectedFieldMatches("situation.source_pose", "situation.source"));
  EXPECT_FALSE(expectedFieldMatches("situation", "situation.source"));
  EXPECT_FALSE(expectedFieldMatches("options", "situation"));
}

}  // namespace
}  // namespace decant
