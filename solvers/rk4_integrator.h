#pragma once
// Classic fixed-step fourth-order Runge–Kutta with a fixed number of equal
// steps per interval. The fastest choice for the smooth, non-stiff closed loop.
//
//   Rk4Integrator rk4(Rk4Options{.steps_per_interval = 4});

#include "solvers/ode_integrator.h"

namespace sera::solvers {

struct Rk4Options {
  int steps_per_interval = 2;  ///< equal RK4 steps on each [t0, t1]
  bool IsValid(std::string* why) const;
};

class Rk4Integrator final : public OdeIntegrator {
 public:
  /// Throws std::invalid_argument when the options are invalid.
  explicit Rk4Integrator(const Rk4Options& options = {});
  IntegrationStatus Integrate(OdeSystem& system, double t0, double t1,
                              Eigen::VectorXd& x) override;
  std::string Name() const override;

 private:
  Rk4Options options_;
  Eigen::VectorXd k1_, k2_, k3_, k4_, stage_;
};

}  // namespace sera::solvers
