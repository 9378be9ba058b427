#pragma once
// What the service tests share: the shipped models loaded once per process, a decoder over them,
// private temporary directories, and the slowdown factor of timing margins under a sanitizer.

#include "decant/core/error.hpp"
#include "decant/service/model_catalog.hpp"
#include "decant/service/request_decoder.hpp"
#include "decant/v1/planning.pb.h"

#include <grpcpp/support/status.h>

#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>

namespace decant::test {

/// Timing margins grow this much under ThreadSanitizer or AddressSanitizer.
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
inline constexpr double kSlowdown = 10.0;
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer) || __has_feature(address_sanitizer)
inline constexpr double kSlowdown = 10.0;
#else
inline constexpr double kSlowdown = 1.0;
#endif
#else
inline constexpr double kSlowdown = 1.0;
#endif

/// The shipped models, loaded once per process and shared by every test.
inline std::shared_ptr<const ModelCatalog> sharedCatalog() {
  static const auto models = std::make_shared<const ModelCatalog>(DECANT_TEST_MODEL_DIR);
  return models;
}

/// A decoder over the shipped models with the default limits.
inline const RequestDecoder& defaultDecoder() {
  static const RequestDecoder decoder(*sharedCatalog(), ServiceLimits{});
  return decoder;
}

/// Seconds on the steady clock since `start`.
inline double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// A status for failure messages: its numeric code and message.
inline std::string describe(const grpc::Status& status) {
  return std::to_string(static_cast<int>(status.error_code())) + " " + status.error_message();
}

/// A plan response without its wall-clock measurements, which differ from run to run.
template <typename Response>
Response withoutTimes(Response response) {
  v1::PlanReport* report = response.mutable_report();
  report->clear_seconds();
  report->clear_validation_seconds();
  v1::Statistics* s = report->mutable_statistics();
  s->clear_warm_start_seconds();
  s->clear_random_start_seconds();
  s->clear_optimizer_seconds();
  s->clear_polish_seconds();
  return response;
}

/// A private temporary directory, removed with everything in it.
class TempDir {
public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "decant_service_test_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw Error("cannot create a temporary directory");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  /// A path inside the directory.
  std::string file(const std::string& name) const { return (path_ / name).string(); }

private:
  std::filesystem::path path_;
};

}  // namespace decant::test
