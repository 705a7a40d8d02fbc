#pragma once
// Classic fixed-step fourth-order Runge–Kutta with a fixed number of equal
// steps per interval. The fastest choice for the smooth, non-stiff closed loop.
//
//   Rk4Integrator rk4(Rk4Options{.steps_per_interval = 4});

#include "sera/solvers/ode_integrator.h"

namespace sera::solvers {

struct Rk4Options {
  /// Equal RK4 steps on each [t0, t1]. 4 is the fastest setting that keeps G1
  /// within 1e-6 of a 100x-finer reference for gain sets 4–6 (bench_simulation).
  int steps_per_interval = 4;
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
