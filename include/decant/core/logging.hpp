#pragma once
// Minimal leveled logging to stderr. The level comes from DECANT_LOG_LEVEL (error, warn, info,
// debug) or setLogLevel; the default is warn so library users see only what needs attention.

#include <string_view>

namespace decant {

/// Severity of a log message.
enum class LogLevel { Error = 0, Warn = 1, Info = 2, Debug = 3 };

/// Sets the most verbose level that is printed.
void setLogLevel(LogLevel level);
/// The current level (initialised from DECANT_LOG_LEVEL on first use).
LogLevel logLevel();
/// Prints "decant [level] message" to stderr if level is enabled; thread-safe.
void log(LogLevel level, std::string_view message);

}  // namespace decant
