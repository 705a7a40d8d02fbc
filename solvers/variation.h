#pragma once
// Variation operators of real-coded genetic algorithms: simulated binary
// crossover (SBX) and polynomial mutation, both in their bounded forms.

#include <Eigen/Core>

#include "sera/solvers/problem.h"
#include "sera/solvers/random_stream.h"

namespace sera::solvers {

/// Bounded SBX on one variable (Deb & Agrawal 1995; the bounded form of
/// Deb's NSGA-II reference code, revision 1.1): for parents y1 < y2 inside
/// [lower, upper], each child's spread factor beta_q is drawn from the SBX
/// density p(beta) = 0.5 (eta + 1) beta^eta for beta <= 1 and 0.5 (eta + 1) /
/// beta^(eta + 2) for beta > 1 (Deb & Agrawal 1995), truncated
/// so that the child stays inside the bounds:
///   child1 = 0.5 ((y1 + y2) - beta_q1 (y2 - y1)),  beta_q1 <= 1 + 2 (y1 - lower) / (y2 - y1),
///   child2 = 0.5 ((y1 + y2) + beta_q2 (y2 - y1)),  beta_q2 <= 1 + 2 (upper - y2) / (y2 - y1),
/// both from the same uniform number u. Returns (child1, child2) with child1 <=
/// child2, clipped to the bounds; requires lower <= y1 < y2 <= upper.
struct SbxPair {
  double low;
  double high;
};
SbxPair SbxVariable(double y1, double y2, double lower, double upper, double eta, double u);

/// SBX on whole vectors (Deb et al. 2002; Deb's reference code): with
/// probability crossover_probability the parents cross, and then each variable
/// whose parent values differ by more than 1e-14 crosses with probability 0.5
/// through SbxVariable, the two children receiving the low and high value in
/// random order. Otherwise the children are copies of the parents. All
/// random numbers come from rng. dim = n for every vector.
void SbxCrossover(ConstVectorRef parent1, ConstVectorRef parent2, ConstVectorRef lower,
                  ConstVectorRef upper, double crossover_probability, double eta,
                  RandomStream* rng, VectorRef child1, VectorRef child2);

/// Bounded polynomial mutation of one variable (Deb & Goyal 1996; bounded
/// form of Deb's reference code): with delta1 = (y - lower) / (upper - lower),
/// delta2 = (upper - y) / (upper - lower) and u uniform,
///   u < 0.5:  delta_q = [2u + (1 - 2u)(1 - delta1)^(eta+1)]^(1/(eta+1)) - 1,
///   u >= 0.5: delta_q = 1 - [2(1 - u) + 2(u - 0.5)(1 - delta2)^(eta+1)]^(1/(eta+1)),
/// and the result y + delta_q (upper - lower) lies in [lower, upper]. For
/// t in [lower, y] this gives P(result <= t) = ((1 - (y - t)/(upper - lower))^(eta+1)
/// - (1 - delta1)^(eta+1)) / (2 (1 - (1 - delta1)^(eta+1))) (tested).
double PolynomialMutationVariable(double y, double lower, double upper, double eta, double u);

/// Polynomial mutation of a vector in place: each variable mutates with
/// probability mutation_probability through PolynomialMutationVariable.
/// Variables with lower == upper stay put. dim = n for every vector.
void PolynomialMutation(ConstVectorRef lower, ConstVectorRef upper, double mutation_probability,
                        double eta, RandomStream* rng, VectorRef x);

}  // namespace sera::solvers
