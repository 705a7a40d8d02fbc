#pragma once
// Angle units and wrapping: SI (radians) inside, degrees only at the edges.

#include <cmath>
#include <numbers>

namespace sera::models {

/// One degree in radians: `10 * kDeg` is ten degrees.
inline constexpr double kDeg = std::numbers::pi / 180.0;
/// Degrees per radian, for reporting.
inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;

/// reference - actual wrapped into [-pi, pi]: the shorter way round.
inline double AngleError(double reference, double actual) {
  return std::remainder(reference - actual, 2.0 * std::numbers::pi);
}

}  // namespace sera::models
