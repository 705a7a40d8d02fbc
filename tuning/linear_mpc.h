#pragma once
// One step of linear MPC on an affine discrete model x_k+1 = A x_k + B u_k + c:
// condenses
//   min sum_{i=1..N-1} (x_i - r_i)^T Q (x_i - r_i) + (x_N - r_N)^T P (x_N - r_N)
//       + sum_{k=0..M-1} (u_k - u_k-1)^T R (u_k - u_k-1)   (P = Q unless given)
//   s.t. u_min <= u_k <= u_max,  u_k = u_M-1 for k >= M,
// into a dense box-constrained QP over U = [u_0 .. u_M-1] and solves it by
// projected Newton. Model-independent, so it is tested on a double integrator
// and used by MpcController on the aerial manipulator.
//
// The condensing is split in two: CondenseMpc builds what depends on (A, B),
// the weights and the horizons only (the prediction matrix T and the
// Hessian H: most of the work), and CondensedMpc::Solve adds what changes
// every sample (x0, c, the references, u_-1). A controller whose (A, B) have
// not changed reuses one CondensedMpc.
//
//   LinearMpcStep step = SolveLinearMpc(model, x0, u_prev, references, q, r, lower, upper, 10, warm, {});
//   CondensedMpc c = CondenseMpc(model.a, model.b, q, r, 10, 10, terminal);    // once
//   LinearMpcStep again = c.Solve(x0, model.c, u_prev, references, lower, upper, warm, {});

#include <Eigen/Core>

#include "sera/solvers/box_qp.h"
#include "sera/tuning/linearized_model.h"

namespace sera::tuning {

struct LinearMpcStep {
  Eigen::VectorXd inputs;  ///< U, M x nu stacked
  solvers::BoxQpResult qp;
};

/// The (A, B)-dependent part of the condensed problem.
struct CondensedMpc {
  Eigen::MatrixXd a;          ///< A (nx x nx)
  Eigen::MatrixXd t;          ///< prediction X = S + T U (N nx x M nu)
  Eigen::MatrixXd qt;         ///< diag(Q, ..., Q, P) T: the gradient is qt^T (S - R) + ...
  Eigen::MatrixXd h;          ///< the QP's Hessian (M nu x M nu)
  Eigen::VectorXd r_diag;     ///< R (nu)
  int horizon = 0, control_horizon = 0;

  /// One step: references N x nx (row i is r_i+1), c nx, u_previous,
  /// lower, upper nu, warm_start M nu or empty.
  LinearMpcStep Solve(const Eigen::VectorXd& x0, const Eigen::VectorXd& c, const Eigen::VectorXd& u_previous,
                      const Eigen::MatrixXd& references, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                      const Eigen::VectorXd& warm_start, const solvers::BoxQpOptions& qp_options) const;
};

/// q_diag: nx; r_diag: nu; terminal_weight: nx x nx replacing diag(q) on the
/// last predicted state (empty: none). Throws std::invalid_argument on
/// inconsistent sizes or horizons (1 <= control_horizon <= horizon).
CondensedMpc CondenseMpc(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::VectorXd& q_diag,
                         const Eigen::VectorXd& r_diag, int horizon, int control_horizon,
                         const Eigen::MatrixXd& terminal_weight = {});

/// references: N x nx (row i is r_i+1); q_diag: nx; r_diag, lower, upper: nu;
/// warm_start: M nu or empty; terminal_weight: nx x nx replacing diag(q) on
/// the last predicted state (empty: none).
LinearMpcStep SolveLinearMpc(const DiscreteAffineModel& model, const Eigen::VectorXd& x0,
                             const Eigen::VectorXd& u_previous, const Eigen::MatrixXd& references,
                             const Eigen::VectorXd& q_diag, const Eigen::VectorXd& r_diag,
                             const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, int control_horizon,
                             const Eigen::VectorXd& warm_start, const solvers::BoxQpOptions& qp_options,
                             const Eigen::MatrixXd& terminal_weight = {});

}  // namespace sera::tuning
