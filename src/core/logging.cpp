#include "decant/core/logging.hpp"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <mutex>

namespace decant {

namespace {
LogLevel levelFromEnvironment() {
  const char* value = std::getenv("DECANT_LOG_LEVEL");
  if (value == nullptr) return LogLevel::Warn;
  if (std::strcmp(value, "error") == 0) return LogLevel::Error;
  if (std::strcmp(value, "info") == 0) return LogLevel::Info;
  if (std::strcmp(value, "debug") == 0) return LogLevel::Debug;
  return LogLevel::Warn;
}

std::atomic<int>& currentLevel() {
  static std::atomic<int> level{static_cast<int>(levelFromEnvironment())};
  return level;
}

const char* name(LogLevel level) {
  switch (level) {
    case LogLevel::Error: return "error";
    case LogLevel::Warn: return "warn";
    case LogLevel::Info: return "info";
    case LogLevel::Debug: return "debug";
  }
  return "?";
}
}  // namespace

void setLogLevel(LogLevel level) { currentLevel() = static_cast<int>(level); }

LogLevel logLevel() { return static_cast<LogLevel>(currentLevel().load()); }

void log(LogLevel level, std::string_view message) {
  if (static_cast<int>(level) > currentLevel().load()) return;
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  std::cerr << "decant [" << name(level) << "] " << message << '\n';
}

}  // namespace decant
