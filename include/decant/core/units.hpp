#pragma once
// SI units inside decant; conversions only at the edges where a user reads or writes values.

#include <numbers>

namespace decant {

/// pi, as used throughout.
inline constexpr double kPi = std::numbers::pi;
/// Standard gravity [m/s^2].
inline constexpr double kGravity = 9.80665;

/// Degrees to radians.
constexpr double deg2rad(double degrees) { return degrees * kPi / 180.0; }
/// Radians to degrees.
constexpr double rad2deg(double radians) { return radians * 180.0 / kPi; }
/// Grams to kilograms.
constexpr double grams(double g) { return g * 1e-3; }

}  // namespace decant
