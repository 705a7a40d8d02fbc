#pragma once
// The Beta distribution's CDF and quantile, for the credible interval of the
// Beta-Bernoulli environment model.

namespace sera::learning {

// The regularized incomplete beta function I_x(a, b) = P(X <= x) for
// X ~ Beta(a, b), a, b > 0, x in [0, 1] (continued fraction of Numerical
// Recipes §6.4, evaluated with the modified Lentz method; relative accuracy
// about 1e-14). Throws std::invalid_argument outside that domain.
double RegularizedIncompleteBeta(double a, double b, double x);

// The q-quantile of Beta(a, b), q in [0, 1]: the x with I_x(a, b) = q, by
// bisection to 1e-14 (the CDF is monotone, so this cannot fail).
double BetaQuantile(double a, double b, double q);

}  // namespace sera::learning
