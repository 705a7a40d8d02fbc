#include "sera/solvers/rk4_integrator.h"

#include <stdexcept>

namespace sera::solvers {

bool Rk4Options::IsValid(std::string* why) const {
  if (steps_per_interval < 1 || steps_per_interval > 100000) {
    if (why) *why = "rk4 steps_per_interval: expected 1..100000, got " + std::to_string(steps_per_interval);
    return false;
  }
  return true;
}

Rk4Integrator::Rk4Integrator(const Rk4Options& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
}

std::string Rk4Integrator::Name() const {
  return "rk4(" + std::to_string(options_.steps_per_interval) + " steps/sample)";
}

IntegrationStatus Rk4Integrator::Integrate(OdeSystem& system, double t0, double t1,
                                           Eigen::VectorXd& x) {
  const int n = system.Dimension();
  k1_.resize(n);
  k2_.resize(n);
  k3_.resize(n);
  k4_.resize(n);
  stage_.resize(n);
  const double h = (t1 - t0) / options_.steps_per_interval;
  for (int step = 0; step < options_.steps_per_interval; ++step) {
    const double t = t0 + step * h;
    derivative_evaluations_ += 4;
    if (!system.Derivative(t, x, k1_)) return IntegrationStatus::kDerivativeFailed;
    stage_ = x + (0.5 * h) * k1_;
    if (!system.Derivative(t + 0.5 * h, stage_, k2_)) return IntegrationStatus::kDerivativeFailed;
    stage_ = x + (0.5 * h) * k2_;
    if (!system.Derivative(t + 0.5 * h, stage_, k3_)) return IntegrationStatus::kDerivativeFailed;
    stage_ = x + h * k3_;
    if (!system.Derivative(t + h, stage_, k4_)) return IntegrationStatus::kDerivativeFailed;
    x += (h / 6.0) * (k1_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
    if (!x.allFinite()) return IntegrationStatus::kNonFinite;
  }
  return IntegrationStatus::kSuccess;
}

}  // namespace sera::solvers
