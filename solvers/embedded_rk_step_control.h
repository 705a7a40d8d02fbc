#pragma once
// The step-size control of the embedded Runge–Kutta pairs (Hairer, Nørsett &
// Wanner, Solving ODEs I, §II.4), shared by EmbeddedRkIntegrator and
// EmbeddedRkLanes so that a lane decides exactly as the one-at-a-time
// integrator does. err is the scaled RMS error of a trial step (accepted when
// <= 1), h_step the step tried, h the proposal it was cut from.
//
//   const embedded_rk::StepFactor factors(exponent);
//   h = err <= 1 ? embedded_rk::StepAfterAccept(h_step, h, factors.Accepted(err, rejected_last), to_end)
//                : embedded_rk::StepAfterReject(h_step, factors.Rejected(err));

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace sera::solvers::embedded_rk {

/// The error with an overflowed stage (non-finite) made a hard rejection.
inline double FiniteError(double err) { return std::isfinite(err) ? err : 1e10; }
/// The step-size factor 0.9 err^exponent (exponent = -1 / (embedded order +
/// 1) < 0) within the bounds the controls below allow. It falls as err
/// grows, so beyond the error at which it crosses a bound the bound is the
/// answer and no pow is needed (the errors are found once, 1e-6 beyond the
/// crossing: the factor there passes the bound by about 2e-7 of it, far
/// above pow's rounding).
class StepFactor {
 public:
  explicit StepFactor(double exponent)
      : exponent_(exponent),
        err_growth_(Crossing(5.0) * (1.0 - 1e-6)),
        err_no_growth_(Crossing(1.0) * (1.0 - 1e-6)),
        err_least_(Crossing(0.2) * (1.0 + 1e-6)) {}
  /// After an accepted step (err <= 1): within [0.2, 5], or [0.2, 1] right
  /// after a rejection (no growth).
  double Accepted(double err, bool rejected_last) const {
    const double most = rejected_last ? 1.0 : 5.0;
    if (err <= (rejected_last ? err_no_growth_ : err_growth_)) return most;
    return std::clamp(Unbounded(err), 0.2, most);
  }
  /// After a rejected step (err > 1): within [0.2, 0.9].
  double Rejected(double err) const {
    if (err >= err_least_) return 0.2;
    return std::clamp(Unbounded(err), 0.2, 0.9);
  }

 private:
  double Unbounded(double err) const { return 0.9 * std::pow(err, exponent_); }
  // The error at which the unbounded factor equals `factor`.
  double Crossing(double factor) const { return std::pow(factor / 0.9, 1.0 / exponent_); }
  double exponent_, err_growth_, err_no_growth_, err_least_;
};
/// Within 5 % of the interval's end: stretch to it rather than leave a sliver.
inline bool StretchesToEnd(double h, double remaining) { return 1.05 * h >= remaining; }
/// The next proposal after an accepted step, `factor` from
/// StepFactor::Accepted; never below h when the step was stretched.
inline double StepAfterAccept(double h_step, double h, double factor, bool to_end) {
  const double h_new = h_step * factor;
  return to_end ? std::max(h_new, h) : h_new;
}
/// The retry after a rejected step, `factor` from StepFactor::Rejected.
inline double StepAfterReject(double h_step, double factor) { return h_step * factor; }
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
