#include "service_bench_common.hpp"

#include <unistd.h>

#include <filesystem>
#include <system_error>

namespace decant::bench {

std::shared_ptr<grpc::Channel> ownChannel(const std::string& address) {
  grpc::ChannelArguments arguments;
  arguments.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), arguments);
}

std::chrono::system_clock::time_point deadlineIn(double seconds) {
  return std::chrono::system_clock::now() +
         std::chrono::duration_cast<std::chrono::system_clock::duration>(std::chrono::duration<double>(seconds));
}

TemporaryStore::TemporaryStore(const std::string& prefix)
    : path((std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()) + ".sqlite")).string()) {
  remove();
}

TemporaryStore::~TemporaryStore() { remove(); }

void TemporaryStore::remove() const {
  std::error_code ignored;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(path + suffix, ignored);
}

}  // namespace decant::bench
