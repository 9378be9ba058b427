#pragma once
// The one exception type every model loader throws for bad input.

#include "decant/core/error.hpp"

#include <string>

namespace decant {

/// Bad model input: names the file, the line (1-based, 0 when unknown) and the field.
class ModelError : public Error {
public:
  /// Message reads "FILE:LINE: field 'FIELD': REASON" (line and field omitted when empty).
  ModelError(std::string file, int line, std::string field, std::string reason);
  /// The file that was being read.
  const std::string& file() const noexcept { return file_; }
  /// 1-based line of the offending node, or 0 when the source gives none.
  int line() const noexcept { return line_; }
  /// Dotted path of the offending field, e.g. "collision[2].box.size".
  const std::string& field() const noexcept { return field_; }
  /// The reason alone, without location.
  const std::string& reason() const noexcept { return reason_; }

private:
  std::string file_;
  int line_;
  std::string field_;
  std::string reason_;
};

}  // namespace decant
