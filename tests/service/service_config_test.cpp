// The configuration of `decant serve` (docs/service.md): parsing, loading and range checks.

#include "decant/service/service_config.hpp"

#include "decant/core/error.hpp"
#include "decant/model/model_error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <unistd.h>

namespace decant {
namespace {

/// The ModelError `parse` throws; a failure when it throws none.
ModelError parseError(const std::string& text, const std::string& source = "serve.yaml") {
  try {
    parseServiceConfig(text, source);
  } catch (const ModelError& e) {
    return e;
  }
  ADD_FAILURE() << "parsed without error: " << text;
  return ModelError("", 0, "", "");
}

/// Expects requireValidServiceConfig to refuse naming `field`, with `reason` in the message.
void expectInvalid(const ServiceConfig& config, const std::string& field, const std::string& reason) {
  try {
    requireValidServiceConfig(config);
    ADD_FAILURE() << "accepted; expected a complaint about " << field;
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(e.argument(), field) << e.what();
    EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
  }
}

TEST(ServiceConfig, DefaultsAreLoopbackAndValid) {
  const ServiceConfig c;
  EXPECT_EQ(c.listen_address, "127.0.0.1:50051");
  EXPECT_EQ(c.worker_threads, 0);
  EXPECT_EQ(c.store_path, "decant_store.sqlite");
  EXPECT_TRUE(c.model_dir.empty());
  EXPECT_TRUE(c.tls_certificate_file.empty());
  EXPECT_TRUE(c.bearer_token.empty());
  EXPECT_EQ(c.limits.max_request_bytes, 4u << 20);
  EXPECT_EQ(c.limits.max_obstacles, 64u);
  EXPECT_NO_THROW(requireValidServiceConfig(c));

  // Empty text, or keys all commented out, gives the defaults.
  for (const char* text : {"", "\n", "# listen_address: 0.0.0.0:1\n  # worker_threads: 2\n"}) {
    const ServiceConfig parsed = parseServiceConfig(text, "serve.yaml");
    EXPECT_EQ(parsed.listen_address, c.listen_address) << text;
    EXPECT_EQ(parsed.limits.max_text_bytes, c.limits.max_text_bytes) << text;
  }
}

TEST(ServiceConfig, EveryKeyIsRead) {
  const ServiceConfig c = parseServiceConfig(R"(
listen_address: "[::1]:0"
worker_threads: 3
store_path: /var/lib/decant/store.sqlite
model_dir: /opt/models
bearer_token: s3cret-token
tls:
  certificate_file: server.pem
  key_file: server.key
limits:
  max_request_bytes: 1000000
  max_evaluations: 5000
  max_deadline_seconds: 60
  default_deadline_seconds: 10.5
  max_obstacles: 8
  max_shapes: 4
  max_polygon_points: 100
  max_joints: 16
  max_parameters: 12
  max_allowed_contacts: 6
  max_text_bytes: 256
  max_yaml_bytes: 10000
  max_coordinate: 20
  max_robot_seconds: 900
)",
                                             "serve.yaml");
  EXPECT_EQ(c.listen_address, "[::1]:0");
  EXPECT_EQ(c.worker_threads, 3);
  EXPECT_EQ(c.store_path, "/var/lib/decant/store.sqlite");
  EXPECT_EQ(c.model_dir, "/opt/models");
  EXPECT_EQ(c.bearer_token, "s3cret-token");
  EXPECT_EQ(c.tls_certificate_file, "server.pem");
  EXPECT_EQ(c.tls_key_file, "server.key");
  const ServiceLimits& l = c.limits;
  EXPECT_EQ(l.max_request_bytes, 1000000u);
  EXPECT_EQ(l.max_evaluations, 5000);
  EXPECT_DOUBLE_EQ(l.max_deadline_seconds, 60.0);
  EXPECT_DOUBLE_EQ(l.default_deadline_seconds, 10.5);
  EXPECT_EQ(l.max_obstacles, 8u);
  EXPECT_EQ(l.max_shapes, 4u);
  EXPECT_EQ(l.max_polygon_points, 100u);
  EXPECT_EQ(l.max_joints, 16u);
  EXPECT_EQ(l.max_parameters, 12u);
  EXPECT_EQ(l.max_allowed_contacts, 6u);
  EXPECT_EQ(l.max_text_bytes, 256u);
  EXPECT_EQ(l.max_yaml_bytes, 10000u);
  EXPECT_DOUBLE_EQ(l.max_coordinate, 20.0);
  EXPECT_DOUBLE_EQ(l.max_robot_seconds, 900.0);
  EXPECT_NO_THROW(requireValidServiceConfig(c));

  // Keys not given keep their defaults.
  const ServiceConfig partial = parseServiceConfig("limits:\n  max_shapes: 2\n", "serve.yaml");
  EXPECT_EQ(partial.limits.max_shapes, 2u);
  EXPECT_EQ(partial.limits.max_obstacles, 64u);
  EXPECT_EQ(partial.listen_address, "127.0.0.1:50051");
}

TEST(ServiceConfig, UnknownKeysNameFileLineAndKey) {
  ModelError e = parseError("listen_address: 127.0.0.1:1\nworkers: 3\n");
  EXPECT_EQ(e.file(), "serve.yaml");
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.field(), "workers");
  EXPECT_EQ(std::string(e.what()), "serve.yaml:2: field 'workers': unknown field");

  e = parseError("limits:\n  max_obstacles: 3\n  max_obstacle: 4\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.field(), "limits.max_obstacle");
  e = parseError("tls:\n  cert: a.pem\n");
  EXPECT_EQ(e.field(), "tls.cert");
  EXPECT_EQ(e.line(), 2);
}

TEST(ServiceConfig, BadTypesAndValuesAreRefused) {
  struct Case {
    const char* text;
    const char* field;
    const char* reason;
  };
  const Case cases[] = {
      {"worker_threads: many\n", "worker_threads", "expected a number, got 'many'"},
      {"worker_threads: 2.5\n", "worker_threads", "expected an integer"},
      {"worker_threads: 300\n", "worker_threads", "must be within [0, 256]"},
      {"worker_threads: -1\n", "worker_threads", "must be within [0, 256]"},
      {"listen_address: [a, b]\n", "listen_address", "expected a non-empty string"},
      {"store_path:\n", "store_path", "expected a non-empty string"},
      {"tls: yes\n", "tls", "expected a mapping"},
      {"limits: 3\n", "limits", "expected a mapping"},
      {"limits:\n  max_obstacles: 0\n", "limits.max_obstacles", "must be within [1, 100000]"},
      {"limits:\n  max_text_bytes: 1.5\n", "limits.max_text_bytes", "expected an integer"},
      {"limits:\n  max_evaluations: 1e9\n", "limits.max_evaluations", "must be within [1, 100000000]"},
      {"limits:\n  max_request_bytes: 3000000000\n", "limits.max_request_bytes", "must be within [1, 2147483647]"},
      {"limits:\n  max_coordinate: -1\n", "limits.max_coordinate", "must be positive"},
      {"limits:\n  max_deadline_seconds: .nan\n", "limits.max_deadline_seconds", "NaN is not allowed"},
      {"limits:\n  max_robot_seconds: .inf\n", "limits.max_robot_seconds", "infinite values are not allowed"},
  };
  for (const Case& c : cases) {
    const ModelError e = parseError(c.text);
    EXPECT_EQ(e.field(), c.field) << c.text;
    EXPECT_NE(e.reason().find(c.reason), std::string::npos) << c.text << " -> " << e.what();
    EXPECT_GE(e.line(), 1) << c.text;
  }
  // Not a mapping, and a syntax error with its line.
  EXPECT_NE(std::string(parseError("- a\n- b\n").what()).find("expected a mapping"), std::string::npos);
  const ModelError syntax = parseError("listen_address: 1\nlimits: {max_shapes: 3\n");
  EXPECT_NE(std::string(syntax.what()).find("YAML syntax error"), std::string::npos) << syntax.what();
  EXPECT_GE(syntax.line(), 2);
}

TEST(ServiceConfig, OutOfRangeValuesNameTheConfigField) {
  ServiceConfig c;
  c.listen_address = "localhost";
  expectInvalid(c, "config.listen_address", "must be host:port");
  c.listen_address = ":50051";
  expectInvalid(c, "config.listen_address", "must be host:port");
  c.listen_address = "127.0.0.1:65536";
  expectInvalid(c, "config.listen_address", "port must be a number in [0, 65535], got '65536'");
  c.listen_address = "127.0.0.1:http";
  expectInvalid(c, "config.listen_address", "port must be a number");
  c.listen_address = "127.0.0.1:123456";
  expectInvalid(c, "config.listen_address", "port must be a number");
  c.listen_address = "my host:1";
  expectInvalid(c, "config.listen_address", "printable ASCII without spaces");
  c.listen_address = "0.0.0.0:0";
  EXPECT_NO_THROW(requireValidServiceConfig(c));

  c = ServiceConfig{};
  c.worker_threads = 257;
  expectInvalid(c, "config.worker_threads", "must be within [0, 256], got 257");
  c = ServiceConfig{};
  c.store_path.clear();
  expectInvalid(c, "config.store_path", "must not be empty");
  c = ServiceConfig{};
  c.tls_certificate_file = "server.pem";
  expectInvalid(c, "config.tls", "certificate_file and key_file must be given together");
  c = ServiceConfig{};
  c.bearer_token = "two words";
  expectInvalid(c, "config.bearer_token", "visible ASCII");

  c = ServiceConfig{};
  c.limits.max_obstacles = 0;
  expectInvalid(c, "config.limits.max_obstacles", "must be within [1, 100000], got 0");
  c = ServiceConfig{};
  c.limits.max_evaluations = 0;
  expectInvalid(c, "config.limits.max_evaluations", "must be within [1, 100000000]");
  c = ServiceConfig{};
  c.limits.max_coordinate = std::numeric_limits<double>::quiet_NaN();
  expectInvalid(c, "config.limits.max_coordinate", "must be finite and positive");
  c = ServiceConfig{};
  c.limits.default_deadline_seconds = 200.0;  // above max_deadline_seconds 120
  expectInvalid(c, "config.limits.default_deadline_seconds", "must not exceed max_deadline_seconds");
}

/// A scratch directory removed at the end of a test.
class ConfigFiles : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("decant_config_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  std::filesystem::path dir_;
};

TEST_F(ConfigFiles, LoadsAFile) {
  const std::string path = write("serve.yaml", "worker_threads: 2\nlimits:\n  max_joints: 9\n");
  const ServiceConfig c = loadServiceConfig(path);
  EXPECT_EQ(c.worker_threads, 2);
  EXPECT_EQ(c.limits.max_joints, 9u);
  EXPECT_EQ(loadServiceConfig(write("empty.yaml", "")).listen_address, "127.0.0.1:50051");

  // Errors name the file.
  const std::string bad = write("bad.yaml", "worker_threads: 2\nthreads: 3\n");
  try {
    loadServiceConfig(bad);
    ADD_FAILURE() << "loaded a file with an unknown key";
  } catch (const ModelError& e) {
    EXPECT_EQ(e.file(), bad);
    EXPECT_EQ(std::string(e.what()), bad + ":2: field 'threads': unknown field");
  }
}

TEST_F(ConfigFiles, UnreadableFilesAreErrors) {
  const std::string missing = (dir_ / "missing.yaml").string();
  for (const std::string& path : {missing, dir_.string()}) {
    try {
      loadServiceConfig(path);
      ADD_FAILURE() << "loaded " << path;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cannot read"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace decant
