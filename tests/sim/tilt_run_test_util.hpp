#pragma once
// Shared by the tilting-rig and flow-fit tests: a half-full source on the rig's schedule.

#include "decant/core/units.hpp"
#include "decant/model/inner_volume.hpp"
#include "decant/model/model_library.hpp"
#include "decant/sim/tilt_run.hpp"

#include <string>

namespace decant::test {

/// Half of `container`'s capacity of `material`, tilted at `speed_deg` [deg/s] to 110 deg.
inline TiltRunRequest halfFull(const std::string& container, const std::string& material, double speed_deg) {
  const ModelLibrary library;
  TiltRunRequest r;
  r.container = library.container(container);
  r.material = library.material(material);
  r.fill_mass = 0.5 * InnerVolume(r.container).capacity() * r.material.bulk_density;
  r.angular_speed = deg2rad(speed_deg);
  r.max_tilt = deg2rad(110.0);
  r.hold = 1.0;
  return r;
}

}  // namespace decant::test
