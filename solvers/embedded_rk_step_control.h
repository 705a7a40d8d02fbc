#pragma once
// The step-size control of the embedded Runge–Kutta pairs (Hairer, Nørsett &
// Wanner, Solving ODEs I, §II.4), shared by EmbeddedRkIntegrator and
// EmbeddedRkLanes so that a lane decides exactly as the one-at-a-time
// integrator does. err is the scaled RMS error of a trial step (accepted when
// <= 1), h_step the step tried, h the proposal it was cut from.
//
//   const double factor = embedded_rk::StepFactor(err, exponent);
//   h = err <= 1 ? embedded_rk::StepAfterAccept(h_step, h, factor, rejected_last, to_end)
//                : embedded_rk::StepAfterReject(h_step, factor);

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace sera::solvers::embedded_rk {

/// The error with an overflowed stage (non-finite) made a hard rejection.
inline double FiniteError(double err) { return std::isfinite(err) ? err : 1e10; }
/// 0.9 err^exponent, exponent = -1 / (embedded order + 1).
inline double StepFactor(double err, double exponent) { return 0.9 * std::pow(err, exponent); }
/// Within 5 % of the interval's end: stretch to it rather than leave a sliver.
inline bool StretchesToEnd(double h, double remaining) { return 1.05 * h >= remaining; }
/// The next proposal after an accepted step: within [0.2, 5] h_step (no
/// growth right after a rejection), never below h when the step was stretched.
inline double StepAfterAccept(double h_step, double h, double factor, bool rejected_last, bool to_end) {
  const double h_new = h_step * std::clamp(factor, 0.2, rejected_last ? 1.0 : 5.0);
  return to_end ? std::max(h_new, h) : h_new;
}
/// The retry after a rejected step: within [0.2, 0.9] h_step.
inline double StepAfterReject(double h_step, double factor) { return h_step * std::clamp(factor, 0.2, 0.9); }
/// Whether a step size h at time t is too small to make progress.
inline bool StepUnderflows(double h, double t) { return h < 1e-14 * std::max(1.0, std::abs(t)); }

inline std::string TooManyStepsMessage(long max_steps, double t0, double t1, double t) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "%ld steps taken in [%.6g, %.6g] s before reaching its end (t = %.9g s)",
                max_steps, t0, t1, t);
  return buffer;
}
inline std::string StepUnderflowMessage(double t) { return "step size underflow at t = " + std::to_string(t) + " s"; }

}  // namespace sera::solvers::embedded_rk
