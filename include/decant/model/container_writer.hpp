#pragma once
// Container models back to YAML text in the format of docs/model_formats.md ("Containers"), so
// generated containers (container_family.hpp) are files like the shipped ones. parseContainer of
// the text gives back the same model: every number is written with the fewest digits that read
// back to the same double; the mouth is written as points, rotations as rpy.

#include "decant/model/container_model.hpp"

#include <string>

namespace decant {

/// What to write beside the model's own fields.
struct ContainerYamlOptions {
  std::string comment;      ///< Lines written as "# ..." comments at the top (newlines split them).
  std::string description;  ///< The free-text `description` field; omitted when empty.
};

/// The YAML text of `model` (name, role, description, empty_mass, initial_pouring_angle_deg,
/// graspable when present, mouth points, collision, inner with its bottom when raised). Throws
/// InvalidArgument("model", ...) for a model parseContainer would refuse in ways the writer can
/// see (no name, empty mouth or collision, a non-finite number) and for one read from `revolved`
/// (its inner profile has no explicit field).
std::string containerYaml(const ContainerModel& model, const ContainerYamlOptions& options = {});

/// The shortest decimal text of `value` that reads back as exactly `value` ("0.0345", "1e-05").
std::string shortestDecimal(double value);

}  // namespace decant
