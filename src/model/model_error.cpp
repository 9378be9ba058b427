#include "decant/model/model_error.hpp"

namespace decant {

namespace {
std::string format(const std::string& file, int line, const std::string& field, const std::string& reason) {
  // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on chained operator+ here.
  std::string message = file;
  if (line > 0) message.append(":").append(std::to_string(line));
  message.append(": ");
  if (!field.empty()) message.append("field '").append(field).append("': ");
  message.append(reason);
  return message;
}
}  // namespace

ModelError::ModelError(std::string file, int line, std::string field, std::string reason)
    : Error(format(file, line, field, reason)), file_(std::move(file)), line_(line), field_(std::move(field)),
      reason_(std::move(reason)) {}

}  // namespace decant
