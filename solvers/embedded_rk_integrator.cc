#include "sera/solvers/embedded_rk_integrator.h"

#include "sera/solvers/embedded_rk_step_control.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace sera::solvers {

namespace {

constexpr EmbeddedRkIntegrator::Tableau kDormandPrince54 = {
    7,
    4,
    {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0, 1.0},
    {{},
     {1.0 / 5},
     {3.0 / 40, 9.0 / 40},
     {44.0 / 45, -56.0 / 15, 32.0 / 9},
     {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
     {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
     {35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}},
    {71.0 / 57600, 0.0, -71.0 / 16695, 71.0 / 1920, -17253.0 / 339200, 22.0 / 525, -1.0 / 40}};

constexpr EmbeddedRkIntegrator::Tableau kBogackiShampine32 = {
    4,
    2,
    {0.0, 1.0 / 2, 3.0 / 4, 1.0},
    {{}, {1.0 / 2}, {0.0, 3.0 / 4}, {2.0 / 9, 1.0 / 3, 4.0 / 9}},
    // b = (2/9, 1/3, 4/9, 0), b_hat = (7/24, 1/4, 1/3, 1/8)
    {2.0 / 9 - 7.0 / 24, 1.0 / 3 - 1.0 / 4, 4.0 / 9 - 1.0 / 3, -1.0 / 8}};

}  // namespace

const EmbeddedRkIntegrator::Tableau& EmbeddedRkIntegrator::TableauOf(EmbeddedRkMethod method) {
  return method == EmbeddedRkMethod::kDormandPrince54 ? kDormandPrince54 : kBogackiShampine32;
}

const char* ToString(EmbeddedRkMethod method) {
  return method == EmbeddedRkMethod::kDormandPrince54 ? "dp54" : "bs32";
}

bool EmbeddedRkOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!(relative_tolerance > 0 && relative_tolerance < 1))
    return fail("embedded rk relative_tolerance: expected 0 < rtol < 1, got " + std::to_string(relative_tolerance));
  if (!(absolute_tolerance > 0 && absolute_tolerance < 1))
    return fail("embedded rk absolute_tolerance: expected 0 < atol < 1, got " + std::to_string(absolute_tolerance));
  if (max_steps_per_interval < 1)
    return fail("embedded rk max_steps_per_interval: expected >= 1, got " + std::to_string(max_steps_per_interval));
  if (fixed_steps_per_interval < 0 || fixed_steps_per_interval > 100000)
    return fail("embedded rk fixed_steps_per_interval: expected 0..100000, got " +
                std::to_string(fixed_steps_per_interval));
  return true;
}

EmbeddedRkIntegrator::EmbeddedRkIntegrator(const EmbeddedRkOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
}

std::string EmbeddedRkIntegrator::Name() const {
  char buffer[96];
  if (options_.fixed_steps_per_interval > 0) {
    std::snprintf(buffer, sizeof buffer, "%s(%d fixed steps/interval)", ToString(options_.method),
                  options_.fixed_steps_per_interval);
  } else {
    std::snprintf(buffer, sizeof buffer, "%s(rtol %.0e, atol %.0e)", ToString(options_.method),
                  options_.relative_tolerance, options_.absolute_tolerance);
  }
  return buffer;
}

double EmbeddedRkIntegrator::TrialStep(OdeSystem& system, const Tableau& tab, double t, double h,
                                       const Eigen::VectorXd& x) {
  const int last = tab.stages - 1;
  for (int s = 1; s < tab.stages; ++s) {
    stage_ = x;
    for (int j = 0; j < s; ++j) {
      if (tab.a[s][j] != 0.0) stage_ += (h * tab.a[s][j]) * k_[j];
    }
    ++derivative_evaluations_;
    if (!system.Derivative(t + tab.c[s] * h, stage_, k_[s])) return -1.0;
  }
  x_new_ = stage_;  // the last stage sits at the propagated solution (FSAL)
  const double atol = options_.absolute_tolerance, rtol = options_.relative_tolerance;
  double sum = 0.0;
  const int n = static_cast<int>(x.size());
  for (int i = 0; i < n; ++i) {
    double e = 0.0;
    for (int j = 0; j <= last; ++j) e += tab.e[j] * k_[j][i];
    const double scale = atol + rtol * std::max(std::abs(x[i]), std::abs(x_new_[i]));
    const double r = h * e / scale;
    sum += r * r;
  }
  return std::sqrt(sum / n);
}

IntegrationStatus EmbeddedRkIntegrator::Integrate(OdeSystem& system, double t0, double t1, Eigen::VectorXd& x) {
  const Tableau& tab = TableauOf(options_.method);
  const int n = system.Dimension();
  const int last = tab.stages - 1;
  for (int s = 0; s < tab.stages; ++s) k_[s].resize(n);  // no allocation once sized
  stage_.resize(n);
  x_new_.resize(n);
  last_error_.clear();
  if (!x.allFinite()) return IntegrationStatus::kNonFinite;
  ++derivative_evaluations_;
  if (!system.Derivative(t0, x, k_[0])) return IntegrationStatus::kDerivativeFailed;

  if (options_.fixed_steps_per_interval > 0) {
    const int steps = options_.fixed_steps_per_interval;
    const double h = (t1 - t0) / steps;
    for (int step = 0; step < steps; ++step) {
      last_error_estimate_ = TrialStep(system, tab, t0 + step * h, h, x);
      if (last_error_estimate_ < 0.0) return IntegrationStatus::kDerivativeFailed;
      x.swap(x_new_);
      std::swap(k_[0], k_[last]);
      ++accepted_;
    }
    return x.allFinite() ? IntegrationStatus::kSuccess : IntegrationStatus::kNonFinite;
  }

  const embedded_rk::StepFactor factors(-1.0 / (tab.embedded_order + 1));
  double t = t0;
  double h = h_next_ > 0.0 ? h_next_ : t1 - t0;
  bool rejected_last = false;
  long steps = 0;
  while (t < t1) {
    if (steps++ >= options_.max_steps_per_interval) {
      last_error_ = embedded_rk::TooManyStepsMessage(options_.max_steps_per_interval, t0, t1, t);
      return IntegrationStatus::kSolverFailed;
    }
    const double remaining = t1 - t;
    const bool to_end = embedded_rk::StretchesToEnd(h, remaining);
    const double h_step = to_end ? remaining : h;
    double err = TrialStep(system, tab, t, h_step, x);
    if (err < 0.0) return IntegrationStatus::kDerivativeFailed;
    err = embedded_rk::FiniteError(err);
    last_error_estimate_ = err;
    if (err <= 1.0) {
      ++accepted_;
      t = to_end ? t1 : t + h_step;
      x.swap(x_new_);
      std::swap(k_[0], k_[last]);
      h = embedded_rk::StepAfterAccept(h_step, h, factors.Accepted(err, rejected_last), to_end);
      rejected_last = false;
    } else {
      ++rejected_;
      h = embedded_rk::StepAfterReject(h_step, factors.Rejected(err));
      rejected_last = true;
      if (embedded_rk::StepUnderflows(h, t)) {
        last_error_ = embedded_rk::StepUnderflowMessage(t);
        return IntegrationStatus::kSolverFailed;
      }
    }
  }
  h_next_ = h;
  return x.allFinite() ? IntegrationStatus::kSuccess : IntegrationStatus::kNonFinite;
}

}  // namespace sera::solvers
