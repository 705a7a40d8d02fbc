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
//   LinearMpcStep step = SolveLinearMpc(model, x0, u_prev, references, q, r, lower, upper, 10, 10, warm, {});

#include <Eigen/Core>

#include "sera/solvers/box_qp.h"
#include "sera/tuning/linearized_model.h"

namespace sera::tuning {

struct LinearMpcStep {
  Eigen::VectorXd inputs;  ///< U, M x nu stacked
  solvers::BoxQpResult qp;
};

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
