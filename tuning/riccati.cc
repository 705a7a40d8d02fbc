#include "sera/tuning/riccati.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace sera::tuning {

std::optional<Eigen::MatrixXd> SolveDare(const Eigen::MatrixXd& a0, const Eigen::MatrixXd& b,
                                         const Eigen::MatrixXd& q, const Eigen::MatrixXd& r,
                                         int max_iterations, double tolerance) {
  const int n = static_cast<int>(a0.rows());
  Eigen::MatrixXd a = a0;
  Eigen::MatrixXd g = b * r.llt().solve(b.transpose());
  Eigen::MatrixXd h = q;
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
  for (int k = 0; k < max_iterations; ++k) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> w(identity + g * h);
    const Eigen::MatrixXd w_a = w.solve(a);           // (I + G H)^-1 A
    const Eigen::MatrixXd w_g = w.solve(g);           // (I + G H)^-1 G
    const Eigen::MatrixXd h_next = h + a.transpose() * h * w_a;
    g = g + a * w_g * a.transpose();
    a = a * w_a;
    const double change = (h_next - h).norm();
    h = 0.5 * (h_next + h_next.transpose());
    if (!h.allFinite()) return std::nullopt;
    if (change <= tolerance * (1.0 + h.norm())) return h;
  }
  return std::nullopt;
}

}  // namespace sera::tuning
