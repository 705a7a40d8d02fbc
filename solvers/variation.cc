#include "sera/solvers/variation.h"

#include <algorithm>
#include <cmath>

namespace sera::solvers {
namespace {

// Draws beta_q from the SBX density truncated to [0, beta_max] by inverting
// its distribution function: F(beta_q) = u F(beta_max), with F(b) = b^(eta+1)/2
// for b <= 1 and 1 - b^-(eta+1)/2 above, and F(beta_max) = alpha / 2.
double SpreadFactor(double beta_max, double eta, double u) {
  const double alpha = 2.0 - std::pow(beta_max, -(eta + 1.0));
  const double exponent = 1.0 / (eta + 1.0);
  if (u <= 1.0 / alpha) return std::pow(u * alpha, exponent);
  return std::pow(1.0 / (2.0 - u * alpha), exponent);
}

}  // namespace

SbxPair SbxVariable(double y1, double y2, double lower, double upper, double eta, double u) {
  const double gap = y2 - y1;
  const double beta_q1 = SpreadFactor(1.0 + 2.0 * (y1 - lower) / gap, eta, u);
  const double beta_q2 = SpreadFactor(1.0 + 2.0 * (upper - y2) / gap, eta, u);
  const double c1 = 0.5 * ((y1 + y2) - beta_q1 * gap);
  const double c2 = 0.5 * ((y1 + y2) + beta_q2 * gap);
  return {std::clamp(c1, lower, upper), std::clamp(c2, lower, upper)};
}

void SbxCrossover(ConstVectorRef parent1, ConstVectorRef parent2, ConstVectorRef lower,
                  ConstVectorRef upper, double crossover_probability, double eta,
                  RandomStream* rng, VectorRef child1, VectorRef child2) {
  child1 = parent1;
  child2 = parent2;
  if (!(rng->Uniform01() < crossover_probability)) return;
  for (Eigen::Index i = 0; i < parent1.size(); ++i) {
    if (rng->Uniform01() >= 0.5) continue;
    if (std::abs(parent1[i] - parent2[i]) <= 1e-14) continue;
    const double y1 = std::min(parent1[i], parent2[i]);
    const double y2 = std::max(parent1[i], parent2[i]);
    const SbxPair children = SbxVariable(y1, y2, lower[i], upper[i], eta, rng->Uniform01());
    if (rng->Uniform01() < 0.5) {
      child1[i] = children.high;
      child2[i] = children.low;
    } else {
      child1[i] = children.low;
      child2[i] = children.high;
    }
  }
}

double PolynomialMutationVariable(double y, double lower, double upper, double eta, double u) {
  const double range = upper - lower;
  const double delta1 = (y - lower) / range;
  const double delta2 = (upper - y) / range;
  const double exponent = 1.0 / (eta + 1.0);
  double delta_q = 0.0;
  if (u < 0.5) {
    const double value = 2.0 * u + (1.0 - 2.0 * u) * std::pow(1.0 - delta1, eta + 1.0);
    delta_q = std::pow(value, exponent) - 1.0;
  } else {
    const double value =
        2.0 * (1.0 - u) + 2.0 * (u - 0.5) * std::pow(1.0 - delta2, eta + 1.0);
    delta_q = 1.0 - std::pow(value, exponent);
  }
  return std::clamp(y + delta_q * range, lower, upper);
}

void PolynomialMutation(ConstVectorRef lower, ConstVectorRef upper, double mutation_probability,
                        double eta, RandomStream* rng, VectorRef x) {
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    // Draw for every variable, mutated or not, so that the stream position
    // does not depend on the outcome (keeps runs easy to reason about).
    const double draw = rng->Uniform01();
    const double u = rng->Uniform01();
    if (!(draw < mutation_probability) || !(upper[i] > lower[i])) continue;
    x[i] = PolynomialMutationVariable(x[i], lower[i], upper[i], eta, u);
  }
}

}  // namespace sera::solvers
