#include "sera/tuning/mpc_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sera/models/aerial_manipulator.h"
#include "sera/models/angles.h"
#include "sera/tuning/linear_mpc.h"
#include "sera/tuning/riccati.h"

namespace sera::tuning {

bool MpcOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (prediction_horizon < 1 || prediction_horizon > 200) return fail("mpc.prediction_horizon: expected 1..200");
  if (control_horizon < 1 || control_horizon > prediction_horizon)
    return fail("mpc.control_horizon: expected 1..prediction_horizon");
  if (!(joint_torque_limit_nm > 0.0)) return fail("mpc.joint_torque_limit_nm: expected > 0");
  const MpcWeights& w = weights;
  for (double v : {w.position, w.tilt, w.yaw, w.joint, w.velocity, w.rate})
    if (!(v >= 0.0)) return fail("mpc.weights: state weights must be >= 0");
  if (!(w.rotor_force_change > 0.0 && w.joint_torque_change > 0.0))
    return fail("mpc.weights: input-change weights must be > 0 (they keep the QP strictly convex)");
  return qp.IsValid(why);
}

double MpcStatistics::Percentile(double p) const {
  if (solve_time_s.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> v = solve_time_s;
  std::sort(v.begin(), v.end());
  const size_t index = std::min(v.size() - 1, static_cast<size_t>(std::ceil(p * v.size())) - (p > 0 ? 1 : 0));
  return v[index];
}
double MpcStatistics::Median() const { return Percentile(0.5); }
double MpcStatistics::Max() const {
  return solve_time_s.empty() ? std::numeric_limits<double>::quiet_NaN()
                              : *std::max_element(solve_time_s.begin(), solve_time_s.end());
}

int MpcStatistics::SolvesOver(double seconds) const {
  return static_cast<int>(std::count_if(solve_time_s.begin(), solve_time_s.end(), [&](double s) { return s > seconds; }));
}

MpcController::MpcController(const models::AerialManipulatorParameters& nominal, const Scenario& scenario,
                             const RotorForceLimits& limits, const MpcOptions& options)
    : nominal_(nominal), scenario_(scenario), options_(options), model_(nominal) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
  const int n = nominal_.num_links();
  const int nu = 4 + n;
  const double big = 1e6;  // "unbounded" without infinities in the QP arithmetic
  u_lower_ = Eigen::VectorXd::Constant(nu, -big);
  u_upper_ = Eigen::VectorXd::Constant(nu, big);
  if (limits.enabled) {
    u_lower_.head<4>().setConstant(limits.min_n);
    u_upper_.head<4>().setConstant(limits.max_n.value_or(nominal_.total_mass_kg() * nominal_.gravity_mps2));
    allocator_.emplace(models::RotorMixing(nominal_.rotor_arm_length_m, nominal_.drag_thrust_ratio()),
                       models::RotorBand{u_lower_[0], u_upper_[0]}, models::AllocationMode::kPriority);
  }
  u_lower_.tail(n).setConstant(-options_.joint_torque_limit_nm);
  u_upper_.tail(n).setConstant(options_.joint_torque_limit_nm);
  const int dofs = nominal_.dofs();
  const MpcWeights& w = options_.weights;
  q_diag_ = Eigen::VectorXd::Zero(2 * dofs);
  q_diag_.head<3>().setConstant(w.position);
  q_diag_[3] = q_diag_[4] = w.tilt;
  q_diag_[5] = w.yaw;
  q_diag_.segment(6, n).setConstant(w.joint);
  q_diag_.segment<3>(dofs).setConstant(w.velocity);
  q_diag_.tail(dofs - 3).setConstant(w.rate);
  r_diag_ = Eigen::VectorXd::Zero(nu);
  r_diag_.head<4>().setConstant(w.rotor_force_change);
  r_diag_.tail(n).setConstant(w.joint_torque_change);
  Reset();
}

void MpcController::Reset() {
  const int nu = model_.input_size();
  const models::AerialManipulator<double> plant(nominal_);
  const models::VectorW<double> hover = plant.HoverInput(models::VectorQ<double>(scenario_.initial_q));
  u_previous_ = model_.WrenchToInputs(hover).cwiseMax(u_lower_).cwiseMin(u_upper_);
  warm_start_ = u_previous_.replicate(options_.control_horizon, 1);
  statistics_ = {};
  (void)nu;
}

Eigen::VectorXd MpcController::ReferenceState(double t) const {
  const ReferenceSample r = scenario_.Sample(t);
  const int dofs = nominal_.dofs();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2 * dofs);
  x.head<3>() = r.position;
  x[5] = r.yaw;
  x.segment(6, dofs - 6) = r.joints;
  x.segment<3>(dofs) = r.velocity;
  x[dofs + 5] = r.yaw_rate;
  x.tail(dofs - 6) = r.joint_rates;
  return x;
}

ControlCommand MpcController::Update(const ControllerInput& in) {
  const auto started = std::chrono::steady_clock::now();
  const int dofs = nominal_.dofs();
  const int nx = 2 * dofs, nu = model_.input_size();
  const int horizon = options_.prediction_horizon, m = options_.control_horizon;
  const double ts = scenario_.sample_time_s;
  Eigen::VectorXd x0(nx);
  x0 << in.q, in.qd;

  const DiscreteAffineModel d = model_.Discretise(x0, u_previous_, ts);
  // References over the horizon; angles follow them the short way round.
  Eigen::MatrixXd references(horizon, nx);
  for (int i = 0; i < horizon; ++i) {
    references.row(i) = ReferenceState(in.t + (i + 1) * ts).transpose();
    for (int a = 3; a < dofs; ++a)
      references(i, a) = x0[a] + models::WrapToPi(references(i, a) - x0[a]);
  }
  // Terminal cost: the LQR cost-to-go of the current linearisation, so that the
  // 0.2 s horizon does not make the controller myopic (and unstable).
  Eigen::MatrixXd terminal;
  if (options_.terminal_cost) {
    if (auto p = SolveDare(d.a, d.b, q_diag_.asDiagonal(), r_diag_.asDiagonal())) terminal = *p;
    else ++statistics_.terminal_cost_failures;
  }
  const LinearMpcStep step = SolveLinearMpc(d, x0, u_previous_, references, q_diag_, r_diag_, u_lower_,
                                            u_upper_, m, warm_start_, options_.qp, terminal);
  const solvers::BoxQpResult& qp = step.qp;
  Eigen::VectorXd u0 = u_previous_;
  if (qp.status != solvers::BoxQpStatus::kFailed && qp.x.allFinite()) {
    u0 = qp.x.head(nu);
    warm_start_.head((m - 1) * nu) = qp.x.tail((m - 1) * nu);
    warm_start_.tail(nu) = qp.x.tail(nu);
  } else {
    ++statistics_.failed_samples;
  }
  u_previous_ = u0;
  statistics_.qp_iterations.push_back(qp.iterations);
  statistics_.solve_time_s.push_back(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());

  ControlCommand command;
  command.w = model_.InputsToWrench(u0);
  command.attitude_reference = {0.0, 0.0, in.reference.yaw};
  if (allocator_) {
    // The QP's rotor forces are the demand; the same allocation as the PID's
    // keeps them in the band (exact when the QP's box already does).
    const models::Allocation a = allocator_->Allocate(command.w.head<4>());
    command.demand_known = true;
    command.demanded_rotor_forces = u0.head<4>();
    command.saturated = a.saturated;
    if (a.saturated) command.w.head<4>() = allocator_->mixing().Wrench(a.forces);
  }
  return command;
}

}  // namespace sera::tuning
