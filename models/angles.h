#pragma once
// Angle units and wrapping: SI (radians) inside, degrees only at the edges.

#include <cmath>
#include <numbers>

namespace sera::models {

/// One degree in radians: `10 * kDeg` is ten degrees.
inline constexpr double kDeg = std::numbers::pi / 180.0;
/// Degrees per radian, for reporting.
inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;

/// x wrapped into [-pi, pi], bit for bit std::remainder(x, 2 pi), whose
/// library call is skipped where x is already there (the common case, every
/// sample of every flight): for |x| <= pi (= 2 pi / 2 exactly in doubles) the
/// remainder's quotient rounds to 0 (ties to even) and it returns x.
inline double WrapToPi(double x) {
  return std::abs(x) <= std::numbers::pi ? x : std::remainder(x, 2.0 * std::numbers::pi);
}

/// reference - actual wrapped into [-pi, pi]: the shorter way round.
inline double AngleError(double reference, double actual) { return WrapToPi(reference - actual); }

}  // namespace sera::models
