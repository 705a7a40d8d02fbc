#pragma once
// Discrete algebraic Riccati equation P = A^T P A - A^T P B (R + B^T P B)^-1 B^T P A + Q
// by the structure-preserving doubling algorithm (Chu, Fan, Lin & Wang 2004,
// "Structure-preserving algorithms for periodic discrete-time algebraic
// Riccati equations"; quadratic convergence, about ten iterations here).
// The MPC uses P as its terminal cost: the infinite-horizon LQR cost-to-go
// beyond its short horizon (Mayne, Rawlings, Rao & Scokaert 2000).
//
//   std::optional<Eigen::MatrixXd> p = SolveDare(a, b, q, r);

#include <optional>

#include <Eigen/Core>

namespace sera::tuning {

/// q: nx x nx symmetric positive semidefinite, r: nu x nu positive definite.
/// Empty when the iteration does not converge (an unstabilisable pair).
std::optional<Eigen::MatrixXd> SolveDare(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                         const Eigen::MatrixXd& q, const Eigen::MatrixXd& r,
                                         int max_iterations = 60, double tolerance = 1e-10);

}  // namespace sera::tuning
