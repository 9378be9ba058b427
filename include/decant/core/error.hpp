#pragma once
// Errors for misuse. Expected outcomes (infeasible, timed out, unreachable) are statuses in
// result structs; exceptions are for programming errors and bad input files.

#include <cmath>
#include <stdexcept>
#include <string>

namespace decant {

/// Base class of every exception decant throws.
class Error : public std::runtime_error {
public:
  /// Wraps a complete, human-readable message.
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// Misuse of an API: a NaN pose, a vector of the wrong size, an unknown name. Names the argument.
class InvalidArgument : public Error {
public:
  /// Message reads "argument 'ARGUMENT': REASON".
  InvalidArgument(const std::string& argument, const std::string& reason);
  /// The argument's name as given by the thrower.
  const std::string& argument() const noexcept { return argument_; }

private:
  std::string argument_;
};

/// Throws InvalidArgument(argument, reason) unless condition holds.
inline void require(bool condition, const char* argument, const std::string& reason) {
  if (!condition) throw InvalidArgument(argument, reason);
}

/// Throws InvalidArgument(argument, "must be finite") for NaN or an infinity.
inline void requireFinite(double value, const char* argument) {
  require(std::isfinite(value), argument, "must be finite");
}
/// Throws InvalidArgument(argument, ...) unless value is finite and > 0.
inline void requirePositive(double value, const char* argument) {
  require(std::isfinite(value) && value > 0.0, argument, "must be finite and positive");
}
/// Throws InvalidArgument(argument, ...) unless value is finite and >= 0.
inline void requireNonNegative(double value, const char* argument) {
  require(std::isfinite(value) && value >= 0.0, argument, "must be finite and non-negative");
}

}  // namespace decant
