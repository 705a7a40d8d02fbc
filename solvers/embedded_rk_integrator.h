#pragma once
// Explicit embedded Runge–Kutta pairs with step-size control inside each
// interval, restarted at every interval (the closed loop's input jumps at each
// sample, so no stage or FSAL value carries across): a smooth interval takes
// one step, a stiff high-gain one as many as the tolerance needs.
//
// Pairs: Dormand–Prince 5(4) (Dormand & Prince 1980, J. Comput. Appl. Math.
// 6(1); 7 stages, FSAL, propagates the 5th-order solution) and
// Bogacki–Shampine 3(2) (Bogacki & Shampine 1989, Appl. Math. Lett. 2(4);
// 4 stages, FSAL). Error per step, as in Hairer, Nørsett & Wanner, Solving
// ODEs I, §II.4: err = RMS_i(e_i / (atol + rtol max(|x_i|, |x_new_i|))),
// accepted when err <= 1; the next step h (0.9 err^(-1/(q+1))) within
// [0.2 h, 5 h] (no growth right after a rejection), q the embedded order. The
// first step of an interval is the last proposal of the previous one (the
// whole interval the first time and after Reset), cut to the interval.
//
//   EmbeddedRkIntegrator dp({.relative_tolerance = 1e-6});
//   IntegrationStatus status = dp.Integrate(system, 0.0, 0.02, x);

#include "sera/solvers/ode_integrator.h"

namespace sera::solvers {

enum class EmbeddedRkMethod { kDormandPrince54, kBogackiShampine32 };
/// "dp54", "bs32".
const char* ToString(EmbeddedRkMethod method);

struct EmbeddedRkOptions {
  EmbeddedRkMethod method = EmbeddedRkMethod::kDormandPrince54;
  double relative_tolerance = 1e-6;
  double absolute_tolerance = 1e-8;
  /// Steps (accepted or rejected) allowed in one interval before giving up.
  long max_steps_per_interval = 10000;
  /// > 0: that many equal steps per interval without error control (for
  /// convergence studies); 0: adaptive.
  int fixed_steps_per_interval = 0;
  bool IsValid(std::string* why) const;
};

class EmbeddedRkIntegrator final : public OdeIntegrator {
 public:
  /// Throws std::invalid_argument when the options are invalid.
  explicit EmbeddedRkIntegrator(const EmbeddedRkOptions& options = {});
  IntegrationStatus Integrate(OdeSystem& system, double t0, double t1, Eigen::VectorXd& x) override;
  std::string Name() const override;
  void Reset() override { h_next_ = 0.0; }

  long accepted_steps() const { return accepted_; }
  long rejected_steps() const { return rejected_; }
  /// The error estimate of the last step taken (scaled, accepted when <= 1).
  double last_error_estimate() const { return last_error_estimate_; }

  /// c, A and e = b - b_hat of an FSAL pair: the last row of A is b, so the
  /// last stage is evaluated at the propagated solution and is the next
  /// step's first.
  struct Tableau {
    int stages;
    int embedded_order;
    double c[7];
    double a[7][7];
    double e[7];
  };
  static const Tableau& TableauOf(EmbeddedRkMethod method);

 private:
  // One step of size h from (t, x) with k[0] = f(t, x) given; writes the
  // propagated solution into x_new_ and returns the scaled error estimate
  // (negative when a stage could not be evaluated).
  double TrialStep(OdeSystem& system, const Tableau& tableau, double t, double h, const Eigen::VectorXd& x);

  EmbeddedRkOptions options_;
  double h_next_ = 0.0;
  long accepted_ = 0, rejected_ = 0;
  double last_error_estimate_ = 0.0;
  Eigen::VectorXd k_[7];
  Eigen::VectorXd stage_, x_new_;
};

}  // namespace sera::solvers
