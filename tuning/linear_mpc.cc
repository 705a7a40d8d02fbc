#include "sera/tuning/linear_mpc.h"

#include <algorithm>
#include <stdexcept>

namespace sera::tuning {

LinearMpcStep SolveLinearMpc(const DiscreteAffineModel& d, const Eigen::VectorXd& x0,
                             const Eigen::VectorXd& u_previous, const Eigen::MatrixXd& references,
                             const Eigen::VectorXd& q_diag, const Eigen::VectorXd& r_diag,
                             const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, int m,
                             const Eigen::VectorXd& warm_start, const solvers::BoxQpOptions& qp_options,
                             const Eigen::MatrixXd& terminal_weight) {
  const int nx = static_cast<int>(d.a.rows()), nu = static_cast<int>(d.b.cols());
  const int horizon = static_cast<int>(references.rows());
  if (m < 1 || m > horizon || references.cols() != nx || q_diag.size() != nx || r_diag.size() != nu)
    throw std::invalid_argument("linear MPC: inconsistent sizes or horizons");
  // Prediction X = S + T U, built row block by row block.
  Eigen::MatrixXd t = Eigen::MatrixXd::Zero(horizon * nx, m * nu);
  Eigen::VectorXd s(horizon * nx);
  Eigen::VectorXd x = x0;
  for (int i = 0; i < horizon; ++i) {
    x = d.a * x + d.c;
    s.segment(i * nx, nx) = x;
    if (i > 0) t.middleRows(i * nx, nx) = d.a * t.middleRows((i - 1) * nx, nx);
    t.block(i * nx, std::min(i, m - 1) * nu, nx, nu) += d.b;
  }
  Eigen::VectorXd r(horizon * nx);
  for (int i = 0; i < horizon; ++i) r.segment(i * nx, nx) = references.row(i).transpose();
  const Eigen::VectorXd q_bar = q_diag.replicate(horizon, 1);
  const Eigen::MatrixXd qt = q_bar.asDiagonal() * t;
  Eigen::MatrixXd h = t.transpose() * qt;
  Eigen::VectorXd g = qt.transpose() * (s - r);
  if (terminal_weight.size() != 0) {
    // Replace diag(q) by P on the last predicted state.
    const Eigen::MatrixXd extra = terminal_weight - Eigen::MatrixXd(q_diag.asDiagonal());
    const auto t_last = t.bottomRows(nx);
    const Eigen::MatrixXd extra_t = extra * t_last;
    h += t_last.transpose() * extra_t;
    g += extra_t.transpose() * (s.tail(nx) - r.tail(nx));
  }
  for (int k = 0; k < m; ++k) {
    for (int j = 0; j < nu; ++j) {
      const int a = k * nu + j;
      h(a, a) += r_diag[j];
      if (k > 0) {
        const int b = (k - 1) * nu + j;
        h(b, b) += r_diag[j];
        h(a, b) -= r_diag[j];
        h(b, a) -= r_diag[j];
      } else {
        g[a] -= r_diag[j] * u_previous[j];
      }
    }
  }
  LinearMpcStep step;
  step.qp = solvers::SolveBoxQp(h, g, lower.replicate(m, 1), upper.replicate(m, 1), warm_start, qp_options);
  step.inputs = step.qp.x;
  return step;
}

}  // namespace sera::tuning
