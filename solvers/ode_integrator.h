#pragma once
// Interface for integrating x' = f(t, x) over one interval.
//
// The closed-loop simulator calls Integrate once per control sample: the input
// jumps at each sample, so every interval starts afresh from (t0, x). A failure
// (right-hand side not evaluable, integrator error) is a status, never an
// exception or an abort.
//
//   Rk4Integrator rk4({.steps_per_interval = 2});
//   IntegrationStatus status = rk4.Integrate(system, 0.0, 0.02, x);

#include <string>

#include <Eigen/Core>

namespace sera::solvers {

/// A system of ordinary differential equations x' = f(t, x).
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual int Dimension() const = 0;
  /// Writes f(t, x) into x_dot (size Dimension()); false when f cannot be
  /// evaluated (non-finite state, singular model).
  virtual bool Derivative(double t, const Eigen::VectorXd& x, Eigen::VectorXd& x_dot) = 0;
};

enum class IntegrationStatus {
  kSuccess,
  kDerivativeFailed,  ///< the system's Derivative returned false
  kNonFinite,         ///< the state became NaN or infinite
  kSolverFailed,      ///< the backend gave up (step size underflow, too many steps, ...)
};

const char* ToString(IntegrationStatus status);

class OdeIntegrator {
 public:
  virtual ~OdeIntegrator() = default;
  /// Advances x from t0 to t1 (> t0) in place.
  virtual IntegrationStatus Integrate(OdeSystem& system, double t0, double t1,
                                      Eigen::VectorXd& x) = 0;
  /// Derivative evaluations since construction (for benchmarks).
  long derivative_evaluations() const { return derivative_evaluations_; }
  /// The backend's last error message, empty when none.
  const std::string& last_error() const { return last_error_; }
  virtual std::string Name() const = 0;
  /// Forgets what earlier intervals taught it (e.g. an adaptive method's step
  /// size guess), so that a new run starts as from construction.
  virtual void Reset() {}

 protected:
  long derivative_evaluations_ = 0;
  std::string last_error_;
};

}  // namespace sera::solvers
