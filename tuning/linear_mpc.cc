#include "sera/tuning/linear_mpc.h"

#include <algorithm>
#include <stdexcept>

namespace sera::tuning {

CondensedMpc CondenseMpc(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::VectorXd& q_diag,
                         const Eigen::VectorXd& r_diag, int horizon, int m, const Eigen::MatrixXd& terminal_weight) {
  const int nx = static_cast<int>(a.rows()), nu = static_cast<int>(b.cols());
  if (m < 1 || m > horizon || a.cols() != nx || b.rows() != nx || q_diag.size() != nx || r_diag.size() != nu ||
      (terminal_weight.size() != 0 && (terminal_weight.rows() != nx || terminal_weight.cols() != nx)))
    throw std::invalid_argument("linear MPC: inconsistent sizes or horizons");
  CondensedMpc c;
  c.a = a;
  c.r_diag = r_diag;
  c.horizon = horizon;
  c.control_horizon = m;
  // Prediction X = S + T U, built row block by row block.
  c.t = Eigen::MatrixXd::Zero(horizon * nx, m * nu);
  for (int i = 0; i < horizon; ++i) {
    if (i > 0) c.t.middleRows(i * nx, nx) = a * c.t.middleRows((i - 1) * nx, nx);
    c.t.block(i * nx, std::min(i, m - 1) * nu, nx, nu) += b;
  }
  const Eigen::VectorXd q_bar = q_diag.replicate(horizon, 1);
  c.qt = q_bar.asDiagonal() * c.t;
  // P replaces diag(q) on the last predicted state.
  if (terminal_weight.size() != 0) c.qt.bottomRows(nx) = terminal_weight * c.t.bottomRows(nx);
  c.h = c.t.transpose() * c.qt;
  for (int k = 0; k < m; ++k) {
    for (int j = 0; j < nu; ++j) {
      const int p = k * nu + j;
      c.h(p, p) += r_diag[j];
      if (k > 0) {
        const int q = (k - 1) * nu + j;
        c.h(q, q) += r_diag[j];
        c.h(p, q) -= r_diag[j];
        c.h(q, p) -= r_diag[j];
      }
    }
  }
  return c;
}

LinearMpcStep CondensedMpc::Solve(const Eigen::VectorXd& x0, const Eigen::VectorXd& c_affine,
                                  const Eigen::VectorXd& u_previous, const Eigen::MatrixXd& references,
                                  const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                  const Eigen::VectorXd& warm_start, const solvers::BoxQpOptions& qp_options) const {
  const int nx = static_cast<int>(a.rows()), nu = static_cast<int>(r_diag.size());
  if (references.rows() != horizon || references.cols() != nx || x0.size() != nx || c_affine.size() != nx ||
      u_previous.size() != nu || lower.size() != nu || upper.size() != nu)
    throw std::invalid_argument("linear MPC: inconsistent sizes");
  // Free response S less the references, row block by row block.
  Eigen::VectorXd s_minus_r(horizon * nx);
  Eigen::VectorXd x = x0;
  for (int i = 0; i < horizon; ++i) {
    x = a * x + c_affine;
    s_minus_r.segment(i * nx, nx) = x - references.row(i).transpose();
  }
  Eigen::VectorXd g = qt.transpose() * s_minus_r;
  g.head(nu) -= r_diag.cwiseProduct(u_previous);
  LinearMpcStep step;
  step.qp = solvers::SolveBoxQp(h, g, lower.replicate(control_horizon, 1), upper.replicate(control_horizon, 1),
                                warm_start, qp_options);
  step.inputs = step.qp.x;
  return step;
}

LinearMpcStep SolveLinearMpc(const DiscreteAffineModel& d, const Eigen::VectorXd& x0,
                             const Eigen::VectorXd& u_previous, const Eigen::MatrixXd& references,
                             const Eigen::VectorXd& q_diag, const Eigen::VectorXd& r_diag,
                             const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, int m,
                             const Eigen::VectorXd& warm_start, const solvers::BoxQpOptions& qp_options,
                             const Eigen::MatrixXd& terminal_weight) {
  const int horizon = static_cast<int>(references.rows());
  const CondensedMpc condensed = CondenseMpc(d.a, d.b, q_diag, r_diag, horizon, m, terminal_weight);
  return condensed.Solve(x0, d.c, u_previous, references, lower, upper, warm_start, qp_options);
}

}  // namespace sera::tuning
