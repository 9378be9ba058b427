// libFuzzer target over request decoding and validation (issue 7 §3): the input's first byte picks
// what the rest is, the rest goes through the same code a server call's request goes through
// (RequestDecoder over the shipped models, default ServiceLimits):
//   byte % 16 in 0..6:  a binary request of method 0..6 (malformedMethods() order), ParseFromArray;
//               7..13:  the same requests in protobuf text format;
//                  14:  the text of an inline source container (Situation.source.yaml) in a scene;
//                  15:  a `decant serve` configuration text (parseServiceConfig + requireValidServiceConfig).
// decant's expected errors, InvalidArgument and ModelError, are fine, provided an InvalidArgument
// names a field of the request (its path starts with one of the request's fields). Any other
// exception, a crash, a hang (-timeout) or a sanitizer report is a finding.
//
// `fuzz_requests -write_seeds=DIR` writes the seed corpus (valid requests of every method in both
// encodings, one malformed request of every catalogue kind, container and config texts) and exits.

#include "malformed_requests.hpp"

#include "decant/core/error.hpp"
#include "decant/model/model_error.hpp"
#include "decant/service/model_catalog.hpp"
#include "decant/service/request_decoder.hpp"
#include "decant/service/service_config.hpp"
#include "decant/v1/planning.pb.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/stubs/logging.h>
#include <google/protobuf/text_format.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

namespace {

using google::protobuf::Message;

/// Modes of the first byte (see the file comment).
constexpr int kMethods = 7;
constexpr int kInlineYamlMode = 14;
constexpr int kConfigMode = 15;
constexpr int kModes = 16;

const decant::ServiceLimits& limits() {
  static const decant::ServiceLimits l;
  return l;
}

const decant::RequestDecoder& decoder() {
  static const decant::ModelCatalog catalog(DECANT_FUZZ_MODEL_DIR);
  static const decant::RequestDecoder d(catalog, limits());
  return d;
}

std::unique_ptr<Message> newRequest(int method) {
  switch (method) {
    case 0: return std::make_unique<decant::v1::PlanGraspRequest>();
    case 1: return std::make_unique<decant::v1::PlanPourLocationRequest>();
    case 2: return std::make_unique<decant::v1::PlanPathRequest>();
    case 3: return std::make_unique<decant::v1::PlanRegraspRequest>();
    case 4: return std::make_unique<decant::v1::PlanSpreadingRequest>();
    case 5: return std::make_unique<decant::v1::ReportOutcomeRequest>();
    default: return std::make_unique<decant::v1::SimulatePourRequest>();
  }
}

/// Text-format parse errors are expected by the thousand; they are not printed.
class SilentErrors : public google::protobuf::io::ErrorCollector {
public:
  void AddError(int, google::protobuf::io::ColumnNumber, const std::string&) override {}
  void AddWarning(int, google::protobuf::io::ColumnNumber, const std::string&) override {}
};

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "\nfuzz_requests: FINDING: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// An InvalidArgument must name a field of the request: its first path component is one.
void requireNamedField(const decant::InvalidArgument& e, const Message& request) {
  const std::string& argument = e.argument();
  const std::string top = argument.substr(0, argument.find_first_of(".["));
  if (top.empty() || request.GetDescriptor()->FindFieldByName(top) == nullptr)
    finding("InvalidArgument names no field of " + request.GetDescriptor()->name() + ": " + e.what());
  if (std::string(e.what()).size() <= argument.size() + 13) finding(std::string("InvalidArgument without a reason: ") + e.what());
}

/// Decodes a request of `method`; only the expected errors may leave.
void decodeRequest(int method, const Message& request) {
  const std::string& name = decant::malformedMethods()[static_cast<std::size_t>(method)];
  try {
    decant::decodeRequest(decoder(), name, request);
  } catch (const decant::InvalidArgument& e) {
    requireNamedField(e, request);
  } catch (const decant::ModelError& e) {
    // The decoder turns model errors into InvalidArgument naming the field; one that escapes is
    // still decant's expected kind of error, but it names no request field.
    finding(std::string("ModelError escaped the decoder: ") + e.what());
  } catch (const std::exception& e) {
    finding("unexpected exception from " + name + ": " + e.what());
  } catch (...) {
    finding("unexpected non-standard exception from " + name);
  }
}

void decodeConfig(const std::string& text) {
  try {
    const decant::ServiceConfig config = decant::parseServiceConfig(text, "fuzz.yaml");
    decant::requireValidServiceConfig(config);
  } catch (const decant::InvalidArgument&) {
  } catch (const decant::ModelError&) {
  } catch (const std::exception& e) {
    finding(std::string("unexpected exception from the config reader: ") + e.what());
  }
}

void writeFile(const std::filesystem::path& path, int mode, const std::string& body) {
  std::ofstream out(path, std::ios::binary);
  out.put(static_cast<char>(mode));
  out << body;
}

void writeSeeds(const std::string& dir) {
  std::filesystem::create_directories(dir);
  int n = 0;
  const auto name = [&] {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "seed_%04d", n++);
    return std::filesystem::path(dir) / buffer;
  };
  const auto& methods = decant::malformedMethods();
  google::protobuf::TextFormat::Printer printer;
  printer.SetSingleLineMode(false);
  for (int m = 0; m < kMethods; ++m) {
    for (std::uint64_t seed = 0; seed < 12; ++seed) {
      const decant::MalformedRequest valid = decant::validRequest(methods[static_cast<std::size_t>(m)], seed);
      writeFile(name(), m, valid.request->SerializeAsString());
      if (seed < 4) {
        std::string text;
        printer.PrintToString(*valid.request, &text);
        writeFile(name(), kMethods + m, text);
      }
    }
  }
  // One or two malformed requests of every kind, smaller than the default max_len.
  for (const decant::MalformedRequest& bad : decant::generateMalformedRequests(3, 2 * decant::malformedKinds().size(), limits())) {
    const std::string bytes = bad.request->SerializeAsString();
    if (bytes.size() > 16384) continue;
    int m = 0;
    while (methods[static_cast<std::size_t>(m)] != bad.method) ++m;
    writeFile(name(), m, bytes);
  }
  for (const std::string& yaml : decant::inlineContainerTexts()) writeFile(name(), kInlineYamlMode, yaml);
  writeFile(name(), kConfigMode, "listen_address: 127.0.0.1:0\nworker_threads: 2\nstore_path: ':memory:'\n");
  writeFile(name(), kConfigMode,
            "tls:\n  certificate_file: a.pem\n  key_file: a.key\nbearer_token: abc\nlimits:\n  max_obstacles: 3\n"
            "  max_coordinate: 10\n  max_deadline_seconds: 20\n  default_deadline_seconds: 5\n");
  std::printf("fuzz_requests: wrote %d seeds to %s\n", n, dir.c_str());
}

}  // namespace

/// libFuzzer's set-up: writes the seed corpus and exits under -write_seeds=DIR, else loads the models.
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  // Protobuf logs every invalid UTF-8 string it parses; thousands per second are noise here.
  google::protobuf::SetLogHandler([](google::protobuf::LogLevel, const char*, int, const std::string&) {});
  const std::string flag = "-write_seeds=";
  for (int i = 1; i < *argc; ++i) {
    const std::string arg = (*argv)[i];
    if (arg.rfind(flag, 0) == 0) {
      writeSeeds(arg.substr(flag.size()));
      std::exit(0);
    }
  }
  (void)decoder();  // load the models before the first input
  return 0;
}

/// One input: the first byte's mode, then the rest decoded (see the file comment).
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0 || size > limits().max_request_bytes) return 0;  // gRPC refuses larger requests
  const int mode = data[0] % kModes;
  const char* body = reinterpret_cast<const char*>(data + 1);
  const std::size_t length = size - 1;
  if (mode < kMethods) {
    const std::unique_ptr<Message> request = newRequest(mode);
    if (!request->ParseFromArray(body, static_cast<int>(length))) return 0;
    decodeRequest(mode, *request);
  } else if (mode < 2 * kMethods) {
    const std::unique_ptr<Message> request = newRequest(mode - kMethods);
    google::protobuf::TextFormat::Parser parser;
    SilentErrors errors;
    parser.RecordErrorsTo(&errors);
    if (!parser.ParseFromString(std::string(body, length), request.get())) return 0;
    decodeRequest(mode - kMethods, *request);
  } else if (mode == kInlineYamlMode) {
    decant::v1::PlanGraspRequest request;
    request.mutable_situation()->set_scene("iiwa14_default");
    request.mutable_situation()->mutable_source()->set_yaml(std::string(body, length));
    decodeRequest(0, request);
  } else {
    decodeConfig(std::string(body, length));
  }
  return 0;
}
