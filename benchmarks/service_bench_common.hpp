#pragma once
// What the service benchmarks share (bench service, bench hostile): client channels of their own,
// deadlines, and a temporary experience store file.

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <memory>
#include <string>

namespace decant::bench {

/// A channel of its own to `address`: a local subchannel pool keeps channels with equal arguments
/// from sharing one connection.
std::shared_ptr<grpc::Channel> ownChannel(const std::string& address);

/// The system-clock time `seconds` from now (a gRPC deadline).
std::chrono::system_clock::time_point deadlineIn(double seconds);

/// A store file in the temporary directory, named after `prefix` and the process, removed (with
/// its WAL files) on construction and destruction.
struct TemporaryStore {
  /// A fresh path for `prefix` ("decant_bench_service").
  explicit TemporaryStore(const std::string& prefix);
  ~TemporaryStore();
  TemporaryStore(const TemporaryStore&) = delete;
  TemporaryStore& operator=(const TemporaryStore&) = delete;
  /// Removes the file and its companions.
  void remove() const;
  std::string path;  ///< The SQLite file.
};

}  // namespace decant::bench
