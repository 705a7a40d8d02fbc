#pragma once
// Pareto dominance, Deb's constraint-domination, non-dominated sorting and
// crowding distance: the ranking machinery of NSGA-II.
//
// Point sets are matrices with one point per column: objectives is m x N
// (m objectives, N points); violations is a vector of N constraint violations
// CV >= 0 (0 = feasible, +inf = failed evaluation), or empty for "all
// feasible". All objectives are minimised.

#include <vector>

#include <Eigen/Core>

#include "sera/solvers/problem.h"

namespace sera::solvers {

/// True when a Pareto-dominates b: a <= b in every objective and a < b in at
/// least one. Identical points do not dominate each other. dim a = dim b = m.
bool Dominates(ConstVectorRef a, ConstVectorRef b);

/// Deb's constraint-domination (Deb 2000; Deb et al. 2002, Sec. V, Def. 1):
/// a constraint-dominates b when (i) a is feasible and b is not, or (ii) both
/// are infeasible and a has the smaller violation, or (iii) both are feasible
/// and a Pareto-dominates b. Violations are CV >= 0 as in ConstraintViolation.
bool ConstrainedDominates(ConstVectorRef fa, double violation_a, ConstVectorRef fb,
                          double violation_b);

/// The result of a non-dominated sort: rank[i] is the front of point i (0 =
/// non-dominated); fronts[r] lists the points of rank r in ascending index.
struct NonDominatedSorting {
  std::vector<int> rank;
  std::vector<std::vector<int>> fronts;
};

/// Non-dominated sort under constraint-domination, the fast way. Feasible
/// points are sorted by Pareto dominance, then the infeasible ones follow in
/// fronts of equal violation, smallest first; this is exactly the ranking that
/// ConstrainedDominates induces.
///
/// Method, after sorting the points lexicographically and merging identical
/// objective vectors (which share a rank): each point is placed, in that
/// order, into the first front none of whose members dominates it, found by
/// binary search over the fronts (Jensen 2003; Zhang et al. 2015, ENS-BS);
/// the test "is p dominated by front F" costs
///   m = 2: O(1), against the last point added to F;
///   m = 3: O(log N), against a staircase (a sorted map of the front's
///          (f2, f3) minima) kept for each front;
///   m >= 4: O(m |F|), comparing p with F's members (the ENS-BS fallback).
/// Total: O(N log N) for m = 2, O(N log^2 N) for m = 3, O(m N^2) worst case
/// for m >= 4 (usually far less). Throws std::invalid_argument on a NaN or
/// when violations has the wrong size.
///
///   NonDominatedSorting s = NonDominatedSort(objectives, violations);
///   for (int i : s.fronts[0]) { /* the Pareto front */ }
NonDominatedSorting NonDominatedSort(const Eigen::MatrixXd& objectives,
                                     const Eigen::VectorXd& violations = Eigen::VectorXd());

/// The O(m N^2) fast non-dominated sort of Deb et al. 2002 (Sec. III-A),
/// under constraint-domination. Same result as NonDominatedSort; kept as a
/// reference and for the benchmark.
NonDominatedSorting DebNonDominatedSort(const Eigen::MatrixXd& objectives,
                                        const Eigen::VectorXd& violations = Eigen::VectorXd());

/// Crowding distance of the points of one front (Deb et al. 2002, Sec. III-B):
/// for each objective the front is sorted (ties by index), the two boundary
/// points get +inf and every other point adds (f[next] - f[prev]) / (f_max -
/// f_min). Objectives whose range over the front is zero or not finite add
/// nothing. Returns one distance per entry of front, in the same order.
Eigen::VectorXd CrowdingDistance(const Eigen::MatrixXd& objectives, const std::vector<int>& front);

}  // namespace sera::solvers
