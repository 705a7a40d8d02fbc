#include "sera/tuning/mpc_controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sera/models/aerial_manipulator.h"
#include "sera/models/angles.h"
#include "sera/tuning/riccati.h"

namespace sera::tuning {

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
                             const std::optional<models::RotorBand>& rotor_band, models::AllocationMode allocation,
                             const MpcOptions& options)
    : nominal_(nominal),
      scenario_(scenario),
      options_(options),
      model_(nominal),
      observer_(options.disturbance_time_constant_s, scenario.sample_time_s) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
  const int n = nominal_.num_links();
  const int nu = 4 + n;
  const double big = 1e6;  // "unbounded" without infinities in the QP arithmetic
  u_lower_ = Eigen::VectorXd::Constant(nu, -big);
  u_upper_ = Eigen::VectorXd::Constant(nu, big);
  if (rotor_band) {
    rotor_band->Validate("plant.rotor_force_limits");
    u_lower_.head<4>().setConstant(rotor_band->min_n);
    u_upper_.head<4>().setConstant(rotor_band->max_n);
    allocator_.emplace(models::RotorMixing(nominal_.rotor_arm_length_m, nominal_.drag_thrust_ratio()), *rotor_band,
                       allocation);
  }
  u_lower_.tail(n).setConstant(-options_.joint_torque_limit_nm);
  u_upper_.tail(n).setConstant(options_.joint_torque_limit_nm);
  if (options_.max_solve_s > 0.0) options_.qp.max_time_s = options_.max_solve_s;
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
  const models::AerialManipulator<double> plant(nominal_);
  const models::VectorW<double> hover = plant.HoverInput(models::VectorQ<double>(scenario_.initial_q));
  u_previous_ = model_.model().WrenchToInputs(hover).cwiseMax(u_lower_).cwiseMin(u_upper_);
  warm_start_ = u_previous_.replicate(options_.control_horizon, 1);
  statistics_ = {};
  observer_.Reset();
  linearisation_.reset();
  condensed_.reset();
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

Eigen::MatrixXd MpcController::References(double t, const Eigen::VectorXd& x0) const {
  const int dofs = nominal_.dofs(), horizon = options_.prediction_horizon;
  const double ts = scenario_.sample_time_s;
  Eigen::MatrixXd references(horizon, 2 * dofs);
  for (int i = 0; i < horizon; ++i) {
    references.row(i) = ReferenceState(t + (i + 1) * ts).transpose();
    // Angles follow their references the short way round.
    for (int a = 3; a < dofs; ++a) references(i, a) = x0[a] + models::WrapToPi(references(i, a) - x0[a]);
  }
  return references;
}

bool MpcController::NeedsLinearisation(const Eigen::VectorXd& x) const {
  if (!linearisation_ || !condensed_) return true;
  if (options_.relinearise_rad <= 0.0) return true;
  const int dofs = nominal_.dofs();
  for (int a = 3; a < dofs; ++a)
    if (!(std::abs(models::WrapToPi(x[a] - linearisation_->x[a])) <= options_.relinearise_rad)) return true;
  return false;
}

void MpcController::Linearise(const Eigen::VectorXd& x0) {
  linearisation_ = model_.Linearise(x0, u_previous_, scenario_.sample_time_s);
  ++statistics_.linearisations;
  // Terminal cost: the LQR cost-to-go of the linearisation, so that the
  // 0.2 s horizon does not make the controller myopic (and unstable).
  Eigen::MatrixXd terminal;
  if (options_.terminal_cost) {
    if (auto p = SolveDare(linearisation_->a, linearisation_->b, q_diag_.asDiagonal(), r_diag_.asDiagonal()))
      terminal = *p;
    else
      ++statistics_.terminal_cost_failures;
  }
  condensed_ = CondenseMpc(linearisation_->a, linearisation_->b, q_diag_, r_diag_, options_.prediction_horizon,
                           options_.control_horizon, terminal);
}

ControlCommand MpcController::Update(const ControllerInput& in) {
  const auto started = std::chrono::steady_clock::now();
  const int dofs = nominal_.dofs();
  const int nx = 2 * dofs, nu = model_.model().input_size();
  const int m = options_.control_horizon;
  Eigen::VectorXd x0(nx);
  x0 << in.q, in.qd;

  solvers::BoxQpResult qp;
  bool solved = false;
  if (x0.allFinite()) {
    if (options_.offset_free) observer_.Correct(x0);
    if (NeedsLinearisation(x0)) Linearise(x0);
    Eigen::VectorXd c = model_.Affine(*linearisation_, x0, u_previous_);
    if (options_.offset_free) c += linearisation_->b_d * observer_.EstimateOrZero(dofs);
    const LinearMpcStep step =
        condensed_->Solve(x0, c, u_previous_, References(in.t, x0), u_lower_, u_upper_, warm_start_, options_.qp);
    qp = step.qp;
    solved = qp.status != solvers::BoxQpStatus::kFailed && qp.x.allFinite();
    if (solved && options_.offset_free)
      observer_.Predict(linearisation_->a * x0 + linearisation_->b * qp.x.head(nu) + c, linearisation_->b_d);
  }
  Eigen::VectorXd u0 = u_previous_;
  if (solved) {
    u0 = qp.x.head(nu);
    warm_start_.head((m - 1) * nu) = qp.x.tail((m - 1) * nu);
    warm_start_.tail(nu) = qp.x.tail(nu);
    if (qp.status == solvers::BoxQpStatus::kTimeLimit) ++statistics_.capped_solves;
  } else {
    ++statistics_.failed_samples;
    // A poisoned linearisation is not kept for the next sample.
    if (!x0.allFinite()) {
      linearisation_.reset();
      condensed_.reset();
    }
  }
  u_previous_ = u0;
  statistics_.qp_iterations.push_back(qp.iterations);
  statistics_.solve_time_s.push_back(
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  return Command(u0, in);
}

ControlCommand MpcController::Command(const Eigen::VectorXd& u0, const ControllerInput& in) const {
  ControlCommand command;
  command.w = model_.model().InputsToWrench(u0);
  command.attitude_reference = {0.0, 0.0, in.reference.yaw};
  if (allocator_) {
    // The PID's allocation: the QP's rotor forces are the demand, inside the
    // band already (its box), so the allocation reproduces them exactly.
    const models::Allocation a = allocator_->Allocate(command.w.head<4>());
    command.demand_known = true;
    command.demanded_rotor_forces = a.demanded_forces;
    command.saturated = a.saturated;
    if (a.saturated) command.w.head<4>() = allocator_->mixing().Wrench(a.forces);
  }
  return command;
}

}  // namespace sera::tuning
