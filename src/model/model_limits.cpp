#include "decant/model/model_limits.hpp"

#include "decant/core/error.hpp"

#include <cmath>

namespace decant {

void requireValidModelLimits(const ModelLimits& limits, const std::string& name) {
  const auto bound = [&](double value, const char* field) {
    const std::string argument = name + "." + field;
    require(std::isfinite(value) && value > 0.0, argument.c_str(), "must be finite and positive");
  };
  const auto count = [&](std::size_t value, const char* field) {
    const std::string argument = name + "." + field;
    require(value >= 1, argument.c_str(), "must be at least 1");
  };
  bound(limits.max_length, "max_length");
  bound(limits.max_scene_length, "max_scene_length");
  bound(limits.max_mass, "max_mass");
  bound(limits.max_density, "max_density");
  bound(limits.max_viscosity, "max_viscosity");
  bound(limits.max_friction, "max_friction");
  count(limits.max_points, "max_points");
  count(limits.max_shapes, "max_shapes");
  count(limits.max_objects, "max_objects");
  count(limits.max_name_bytes, "max_name_bytes");
}

}  // namespace decant
