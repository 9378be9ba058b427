#pragma once
// The configuration of `decant serve` (a YAML file, docs/service.md): where to listen, how many
// planning workers, the experience store, TLS and a bearer token, and the request limits.

#include "decant/model/model_limits.hpp"

#include <cstddef>
#include <string>

namespace decant {

/// Limits every request is held to; anything beyond them is refused with INVALID_ARGUMENT (or
/// RESOURCE_EXHAUSTED for the byte size, by gRPC itself) naming the field.
struct ServiceLimits {
  std::size_t max_request_bytes = 4u << 20; ///< Largest serialized request [bytes].
  /// Largest evaluation budget a request may ask for, and the most evaluations any query spends
  /// in all (random starts, warm-start re-evaluations, optimizer and polish together).
  long max_evaluations = 20000;
  double max_deadline_seconds = 120.0;      ///< Longest deadline a request may ask for [s].
  double default_deadline_seconds = 30.0;   ///< Deadline of a query that sets none (nor a gRPC deadline) [s].
  std::size_t max_obstacles = 64;           ///< Obstacles per situation.
  std::size_t max_shapes = 32;              ///< Shapes per object.
  std::size_t max_polygon_points = 1024;    ///< Points of a spreading polygon.
  std::size_t max_joints = 64;              ///< Entries of any joint vector.
  std::size_t max_parameters = 64;          ///< Named planner parameters per request.
  std::size_t max_allowed_contacts = 64;    ///< Allowed contact pairs per path request.
  std::size_t max_text_bytes = 4096;        ///< Names, reasons and other strings.
  std::size_t max_yaml_bytes = 65536;       ///< An inline container model.
  /// |position component| at most [m]: beyond this it is no room a robot is in. Sizes of obstacle
  /// shapes may reach twice it, which must stay within the collision worlds' kMaxCollisionSize.
  double max_coordinate = 100.0;
  /// An inline container's lengths, radii and coordinates in its own frame at most [m]
  /// (ModelLimits::max_length); its names are held to max_text_bytes and its shapes to max_shapes.
  double max_model_length = 10.0;
  double max_model_mass = 100.0;            ///< An inline container's masses at most [kg] (ModelLimits::max_mass).
  /// Points of an inline container's polygons and sequences (ModelLimits::max_points).
  std::size_t max_model_points = 1024;
  double max_robot_seconds = 3600.0;        ///< Longest simulated procedure SimulatePour may run [s].
};

/// Everything `decant serve` is configured by.
struct ServiceConfig {
  std::string listen_address = "127.0.0.1:50051"; ///< host:port; port 0 picks a free one. Loopback by default.
  int worker_threads = 0;                 ///< Planning queries run at once; 0 = the machine's cores.
  std::string store_path = "decant_store.sqlite"; ///< The experience store (SQLite file); ":memory:" for none on disk.
  std::string model_dir;                  ///< Model directory; empty = $DECANT_MODEL_DIR or the shipped one.
  std::string tls_certificate_file;       ///< PEM certificate chain; with tls_key_file enables TLS.
  std::string tls_key_file;               ///< PEM private key.
  std::string bearer_token;               ///< When set, every call must send "authorization: Bearer TOKEN".
  ServiceLimits limits;
};

/// The limits an inline container model is read with under `limits`.
ModelLimits inlineModelLimits(const ServiceLimits& limits);

/// Reads a configuration file; throws ModelError naming the file, line and field for a bad value or
/// an unknown key, and Error when the file cannot be read. An empty file (or comments only) gives
/// the defaults.
ServiceConfig loadServiceConfig(const std::string& path);
/// Parses configuration YAML text; `source` names it in messages. Empty text gives the defaults.
ServiceConfig parseServiceConfig(const std::string& yaml_text, const std::string& source);
/// Throws InvalidArgument naming the field ("config.worker_threads", ...) for values out of range.
void requireValidServiceConfig(const ServiceConfig& config);

}  // namespace decant
