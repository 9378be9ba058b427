#include "decant/service/service_config.hpp"

#include "decant/collision/collision_limits.hpp"

#include "decant/core/error.hpp"

#include "yaml_reader.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <limits>
#include <string>
#include <vector>

namespace decant {
namespace {

// gRPC keeps message sizes in an int.
constexpr long kMaxRequestBytes = std::numeric_limits<int>::max();

/// One ServiceLimits field by its YAML (and config.limits.*) name.
struct LimitField {
  const char* name;
  std::size_t ServiceLimits::*count = nullptr; ///< Set for counts (integers >= 1).
  double ServiceLimits::*real = nullptr;       ///< Set for positive reals.
  long ServiceLimits::*integer = nullptr;      ///< Set for long counts.
  long max = 0;                                ///< Largest accepted count.
};

const std::vector<LimitField>& limitFields() {
  static const std::vector<LimitField> fields = {
      {"max_request_bytes", &ServiceLimits::max_request_bytes, nullptr, nullptr, kMaxRequestBytes},
      {"max_evaluations", nullptr, nullptr, &ServiceLimits::max_evaluations, 100000000},
      {"max_deadline_seconds", nullptr, &ServiceLimits::max_deadline_seconds, nullptr, 0},
      {"default_deadline_seconds", nullptr, &ServiceLimits::default_deadline_seconds, nullptr, 0},
      {"max_obstacles", &ServiceLimits::max_obstacles, nullptr, nullptr, 100000},
      {"max_shapes", &ServiceLimits::max_shapes, nullptr, nullptr, 100000},
      {"max_polygon_points", &ServiceLimits::max_polygon_points, nullptr, nullptr, 1000000},
      {"max_joints", &ServiceLimits::max_joints, nullptr, nullptr, 10000},
      {"max_parameters", &ServiceLimits::max_parameters, nullptr, nullptr, 100000},
      {"max_allowed_contacts", &ServiceLimits::max_allowed_contacts, nullptr, nullptr, 100000},
      {"max_text_bytes", &ServiceLimits::max_text_bytes, nullptr, nullptr, 1 << 24},
      {"max_yaml_bytes", &ServiceLimits::max_yaml_bytes, nullptr, nullptr, kMaxRequestBytes},
      {"max_coordinate", nullptr, &ServiceLimits::max_coordinate, nullptr, 0},
      {"max_robot_seconds", nullptr, &ServiceLimits::max_robot_seconds, nullptr, 0},
      {"max_model_length", nullptr, &ServiceLimits::max_model_length, nullptr, 0},
      {"max_model_mass", nullptr, &ServiceLimits::max_model_mass, nullptr, 0},
      {"max_model_points", &ServiceLimits::max_model_points, nullptr, nullptr, 100000},
  };
  return fields;
}

ServiceConfig readConfig(const detail::YamlField& root) {
  root.requireMap();
  ServiceConfig config;
  if (const auto f = root.optional("listen_address")) config.listen_address = f->string();
  if (const auto f = root.optional("worker_threads")) config.worker_threads = static_cast<int>(f->integer(0, 256));
  if (const auto f = root.optional("store_path")) config.store_path = f->string();
  if (const auto f = root.optional("model_dir")) config.model_dir = f->string();
  if (const auto f = root.optional("bearer_token")) config.bearer_token = f->string();
  if (const auto tls = root.optional("tls")) {
    tls->requireMap();
    if (const auto f = tls->optional("certificate_file")) config.tls_certificate_file = f->string();
    if (const auto f = tls->optional("key_file")) config.tls_key_file = f->string();
    tls->finish();
  }
  if (const auto limits = root.optional("limits")) {
    limits->requireMap();
    for (const LimitField& field : limitFields()) {
      const auto f = limits->optional(field.name);
      if (!f) continue;
      if (field.count) config.limits.*field.count = static_cast<std::size_t>(f->integer(1, field.max));
      if (field.integer) config.limits.*field.integer = f->integer(1, field.max);
      if (field.real) config.limits.*field.real = f->positive();
    }
    limits->finish();
  }
  root.finish();
  return config;
}

/// True when the text holds no YAML document (empty or comments only): the defaults apply.
bool emptyDocument(const std::string& text) {
  try {
    return YAML::Load(text).IsNull();
  } catch (const YAML::Exception&) {
    return false;  // YamlField::parse reports the syntax error with its line
  }
}

void requireAddress(const std::string& address) {
  const char* field = "config.listen_address";
  const auto colon = address.rfind(':');
  require(colon != std::string::npos && colon > 0, field, "must be host:port, got '" + address + "'");
  const std::string port = address.substr(colon + 1);
  require(!port.empty() && port.size() <= 5 && port.find_first_not_of("0123456789") == std::string::npos, field,
          "port must be a number in [0, 65535], got '" + port + "'");
  require(std::stol(port) <= 65535, field, "port must be a number in [0, 65535], got '" + port + "'");
  for (const char c : address)
    require(c > ' ' && c < 127, field, "must be printable ASCII without spaces");
}

}  // namespace

ServiceConfig loadServiceConfig(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw Error("cannot read the config file '" + path + "': a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read the config file '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error("cannot read the config file '" + path + "'");
  return parseServiceConfig(text.str(), path);
}

ServiceConfig parseServiceConfig(const std::string& yaml_text, const std::string& source) {
  // A file with every key commented out is the documented way to run with the defaults.
  if (emptyDocument(yaml_text)) return ServiceConfig{};
  return readConfig(detail::YamlField::parse(yaml_text, source));
}

void requireValidServiceConfig(const ServiceConfig& config) {
  requireAddress(config.listen_address);
  require(config.worker_threads >= 0 && config.worker_threads <= 256, "config.worker_threads",
          "must be within [0, 256], got " + std::to_string(config.worker_threads));
  require(!config.store_path.empty(), "config.store_path", "must not be empty (\":memory:\" for no file)");
  require(config.tls_certificate_file.empty() == config.tls_key_file.empty(), "config.tls",
          "certificate_file and key_file must be given together");
  // The token travels in an HTTP/2 header: visible ASCII only.
  for (const char c : config.bearer_token)
    require(c > ' ' && c < 127, "config.bearer_token", "must be visible ASCII without spaces");
  for (const LimitField& field : limitFields()) {
    const std::string name = std::string("config.limits.") + field.name;
    if (field.count) {
      const std::size_t value = config.limits.*field.count;
      require(value >= 1 && value <= static_cast<std::size_t>(field.max), name.c_str(),
              "must be within [1, " + std::to_string(field.max) + "], got " + std::to_string(value));
    }
    if (field.integer) {
      const long value = config.limits.*field.integer;
      require(value >= 1 && value <= field.max, name.c_str(),
              "must be within [1, " + std::to_string(field.max) + "], got " + std::to_string(value));
    }
    if (field.real) requirePositive(config.limits.*field.real, name.c_str());
  }
  require(config.limits.default_deadline_seconds <= config.limits.max_deadline_seconds,
          "config.limits.default_deadline_seconds", "must not exceed max_deadline_seconds");
  // What a request may describe must stay within what the collision worlds judge correctly.
  require(2.0 * config.limits.max_coordinate <= kMaxCollisionSize, "config.limits.max_coordinate",
          "must be at most " + std::to_string(kMaxCollisionSize / 2.0) +
              " m (obstacle sizes reach twice it; the collision worlds' bound is " + std::to_string(kMaxCollisionSize) +
              " m)");
  require(config.limits.max_model_length <= kMaxCollisionSize, "config.limits.max_model_length",
          "must be at most the collision worlds' bound " + std::to_string(kMaxCollisionSize) + " m");
}

ModelLimits inlineModelLimits(const ServiceLimits& limits) {
  ModelLimits m;
  m.max_length = limits.max_model_length;
  m.max_mass = limits.max_model_mass;
  m.max_points = limits.max_model_points;
  m.max_shapes = limits.max_shapes;
  m.max_name_bytes = limits.max_text_bytes;
  return m;
}

}  // namespace decant
