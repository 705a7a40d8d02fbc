#include "sera/tuning/closed_loop_stepper.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>

namespace sera::tuning {
namespace {

// The run's metric options: the tracking phase starts no earlier than the
// approach ends, and feasibility is measured against the airframe's rotor
// band whether or not the plant clips.
MetricsOptions RunMetricsOptions(const ClosedLoopSimulator& simulator) {
  MetricsOptions o = simulator.options().metrics;
  o.tracking_from_s = simulator.scenario().approach_s;
  const models::RotorBand band = AirframeRotorBand(simulator.plant(), simulator.plant_options());
  o.rotor_band_min_n = band.min_n;
  o.rotor_band_max_n = band.max_n;
  return o;
}

}  // namespace

ClosedLoopStepper::ClosedLoopStepper(const ClosedLoopSimulator& simulator, Controller& controller)
    : ClosedLoopStepper(simulator, controller, simulator.options().record_trajectory) {}

ClosedLoopStepper::ClosedLoopStepper(const ClosedLoopSimulator& simulator, Controller& controller,
                                     bool record_trajectory)
    : simulator_(simulator),
      controller_(controller),
      record_(record_trajectory),
      plant_(simulator.plant(), simulator.plant_options()),
      integrator_(simulator.MakeIntegrator()),
      metrics_(simulator.scenario().initial_q.tail(simulator.plant().num_links()), RunMetricsOptions(simulator)),
      dofs_(simulator.plant().dofs()),
      inputs_(simulator.plant().num_inputs()),
      samples_(simulator.scenario().num_samples()),
      ts_(simulator.scenario().sample_time_s),
      disturbance_(simulator.scenario().disturbance, simulator.scenario().sample_time_s, simulator.scenario().seed),
      noise_(simulator.scenario().sensor_noise, simulator.plant().num_links(), simulator.scenario().seed),
      disturbed_(simulator.scenario().disturbance.active()),
      noisy_(simulator.scenario().sensor_noise.active()) {
  q_.resize(dofs_);
  qd_.resize(dofs_);
  desired_acceleration_.assign(dofs_, 0.0);
  applied_ = Eigen::VectorXd::Zero(inputs_);
  reference_row_.resize(dofs_);
  command_.w = Eigen::VectorXd::Zero(inputs_);
  if (record_) {
    trajectory_.t.reserve(samples_ + 1);
    trajectory_.q.resize(samples_ + 1, dofs_);
    trajectory_.qd.resize(samples_ + 1, dofs_);
    trajectory_.reference.resize(samples_ + 1, dofs_);
    trajectory_.w.resize(samples_ + 1, inputs_);
    trajectory_.rotor_forces.resize(samples_ + 1, 4);
    trajectory_.demanded_rotor_forces.resize(samples_ + 1, 4);
  }
  Reset();
}

void ClosedLoopStepper::Reset() { Reset(simulator_.scenario().initial_q, simulator_.scenario().initial_qd); }

void ClosedLoopStepper::Reset(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  if (q.size() != dofs_ || qd.size() != dofs_)
    throw std::invalid_argument("closed loop reset: expected q and q' of size " + std::to_string(dofs_));
  if (plant_.payload_kg() != simulator_.plant().payload_kg) plant_.SetPayload(simulator_.plant().payload_kg);
  x_ = plant_.InitialState(q, qd);
  start_position_ = q.head<3>();
  controller_.Reset();
  metrics_.Reset();
  k_ = 0;
  status_ = StepStatus::kRunning;
  finished_at_s_.reset();
  reason_.clear();
  payload_changes_.clear();
  controller_changes_.clear();
  next_payload_ = next_controller_ = 0;
  for (const PayloadEvent& e : simulator_.scenario().payload_events) payload_changes_.push_back({e.time_s, e.payload_kg});
  plant_.SetDisturbance(nullptr);
  disturbance_.Reset();
  noise_.Reset();
  integrator_->Reset();
  derivative_evaluations_at_reset_ = integrator_->derivative_evaluations();
  reset_at_ = std::chrono::steady_clock::now();
  trajectory_.t.clear();
}

void ClosedLoopStepper::SchedulePayloadChange(double time_s, double payload_kg) {
  if (!(std::isfinite(time_s) && time_s >= time()))
    throw std::invalid_argument("payload change time_s: expected >= the current time " + std::to_string(time()) +
                                " s, got " + std::to_string(time_s));
  if (!(std::isfinite(payload_kg) && payload_kg >= 0.0))
    throw std::invalid_argument("payload change payload_kg: expected >= 0, got " + std::to_string(payload_kg));
  const auto at = std::upper_bound(payload_changes_.begin() + next_payload_, payload_changes_.end(), time_s,
                                   [](double t, const PayloadChange& c) { return t < c.time_s; });
  payload_changes_.insert(at, {time_s, payload_kg});
}

void ClosedLoopStepper::ScheduleControllerChange(double time_s, std::function<void(Controller&)> change) {
  if (!(std::isfinite(time_s) && time_s >= time()))
    throw std::invalid_argument("controller change time_s: expected >= the current time " +
                                std::to_string(time()) + " s, got " + std::to_string(time_s));
  if (!change) throw std::invalid_argument("controller change: no function given");
  const auto at = std::upper_bound(controller_changes_.begin() + next_controller_, controller_changes_.end(),
                                   time_s, [](double t, const ControllerChange& c) { return t < c.time_s; });
  controller_changes_.insert(at, {time_s, std::move(change)});
}

void ClosedLoopStepper::Finish(StepStatus status, double t, const std::string& reason) {
  status_ = status;
  if (status != StepStatus::kCompleted) finished_at_s_ = t;
  reason_ = reason;
}

void ClosedLoopStepper::Stop(const std::string& reason) {
  if (!finished()) Finish(StepStatus::kStopped, time(), reason);
}

bool ClosedLoopStepper::Integrate(double t0, double t1) {
  try {
    const auto status = integrator_->Integrate(plant_, t0, t1, x_);
    if (status == solvers::IntegrationStatus::kSuccess) return true;
    IntegrationFailed(status, t0, integrator_->Name(), integrator_->last_error());
  } catch (const std::exception& e) {
    Finish(StepStatus::kIntegratorFailed, t0, "integrator " + integrator_->Name() + ": " + e.what());
  }
  return false;
}

void ClosedLoopStepper::IntegrationFailed(solvers::IntegrationStatus status, double t0, const std::string& integrator,
                                          const std::string& message) {
  // Non-finite states and derivatives are the flight's divergence; a backend
  // that gives up is the integrator's failure, with its message.
  if (status == solvers::IntegrationStatus::kSolverFailed) {
    Finish(StepStatus::kIntegratorFailed, t0,
           "integrator " + integrator + ": " + (message.empty() ? "solver failed" : message));
  } else {
    Finish(StepStatus::kDiverged, t0, std::string("integrator: ") + solvers::ToString(status));
  }
}

void ClosedLoopStepper::Record(double t) {
  // Reference row as G1 measures it: p_ref, the cascade's phi_d, theta_d, psi_d, eta_ref.
  reference_row_.head<3>() = reference_.position;
  reference_row_.segment<3>(3) = command_.attitude_reference;
  reference_row_.tail(dofs_ - 6) = reference_.joints;
  const Eigen::Vector4d& demanded =
      command_.demand_known ? command_.demanded_rotor_forces : plant_.demanded_rotor_forces();
  metrics_.Add(t, q_, reference_row_, applied_, &demanded, &plant_.rotor_forces());
  if (!record_) return;
  const int k = k_;
  trajectory_.t.push_back(t);
  trajectory_.q.row(k) = q_.transpose();
  trajectory_.qd.row(k) = qd_.transpose();
  trajectory_.reference.row(k) = reference_row_.transpose();
  trajectory_.w.row(k) = applied_.transpose();
  trajectory_.rotor_forces.row(k) = plant_.rotor_forces().transpose();
  trajectory_.demanded_rotor_forces.row(k) = demanded.transpose();
}

StepStatus ClosedLoopStepper::Step() {
  if (BeginInterval()) IntegrateInterval();
  return status_;
}

bool ClosedLoopStepper::BeginInterval() { return BeginSample(false) && EndSample(nullptr, nullptr); }

bool ClosedLoopStepper::BeginSample(bool hand_over_inverse_dynamics) {
  awaits_forces_ = false;
  if (finished()) return false;
  const double t = time();
  const DivergenceLimits& lim = simulator_.options().divergence;
  q_ = x_.head(dofs_);
  qd_ = x_.segment(dofs_, dofs_);
  // The order of the checks and their messages are those of the monolithic loop.
  if (!x_.allFinite()) {
    Finish(StepStatus::kDiverged, t, "non-finite state");
  } else if (std::abs(q_[3]) > lim.max_tilt_rad || std::abs(q_[4]) > lim.max_tilt_rad) {
    Finish(StepStatus::kDiverged, t, "tilt beyond the limit");
  } else if ((q_.head<3>() - start_position_).norm() > lim.max_position_m) {
    Finish(StepStatus::kDiverged, t, "position beyond the bound");
  } else if (qd_.head<3>().norm() > lim.max_speed_mps) {
    Finish(StepStatus::kDiverged, t, "speed beyond the bound");
  } else if (qd_.tail(dofs_ - 3).cwiseAbs().maxCoeff() > lim.max_angular_rate_rad_s) {
    Finish(StepStatus::kDiverged, t, "angular rate beyond the bound");
  }
  if (finished()) return false;
  // Controller events due at this sample (to within round-off of t_k).
  const double due = t + 1e-9 * ts_;
  while (next_controller_ < controller_changes_.size() && controller_changes_[next_controller_].time_s <= due) {
    controller_changes_[next_controller_++].change(controller_);
  }
  simulator_.references().Sample(k_, &reference_);  // the scenario's reference at t = k T_s
  if (disturbed_) {
    disturbance_.Sample(k_, t, wrench_);
    plant_.SetDisturbance(wrench_);
  }
  if (noisy_) noise_.Apply(q_, qd_, &q_measured_, &qd_measured_);
  const ControllerInput input{k_, t, ts_, measured_q(), measured_qd(), reference_};
  awaits_forces_ = hand_over_inverse_dynamics && controller_.ComputedTorqueModel() != nullptr;
  if (awaits_forces_) {
    controller_.BeginUpdate(input, desired_acceleration_.data(), &command_);
  } else {
    controller_.UpdateInto(input, &command_);
  }
  return true;
}

bool ClosedLoopStepper::EndSample(const double* force, const models::FixedLinkDynamics::EulerSinCos* euler) {
  if (awaits_forces_) {
    if (force == nullptr || euler == nullptr)
      throw std::invalid_argument("closed loop: EndSample needs the forces BeginSample asked for");
    awaits_forces_ = false;
    controller_.FinishUpdate(force, *euler, &command_);
  }
  const double t = time();
  if (command_.w.size() != inputs_ || !command_.w.allFinite()) {
    Finish(StepStatus::kDiverged, t, "controller produced a non-finite input");
    return false;
  }
  applied_ = plant_.SetCommand(command_.w);
  piece_start_ = t;
  Record(t);
  if (k_ == samples_) Finish(StepStatus::kCompleted, t, "");
  return !finished();
}

void ClosedLoopStepper::EndInterval(const double* x, int stride, solvers::IntegrationStatus status,
                                    const std::string& integrator, const std::string& message) {
  for (Eigen::Index i = 0; i < x_.size(); ++i) x_[i] = x[i * stride];
  if (status != solvers::IntegrationStatus::kSuccess) IntegrationFailed(status, piece_start_, integrator, message);
  ++k_;
}

double ClosedLoopStepper::PieceEnd() {
  const double t1 = interval_end();
  while (next_payload_ < payload_changes_.size() && payload_changes_[next_payload_].time_s < t1) {
    const PayloadChange& change = payload_changes_[next_payload_];
    if (change.time_s > piece_start_) return change.time_s;
    plant_.SetPayload(change.payload_kg);  // due at the piece's start: nothing to integrate before it
    ++next_payload_;
  }
  return t1;
}

void ClosedLoopStepper::ApplyPieceEvent() {
  const PayloadChange& change = payload_changes_[next_payload_++];
  plant_.SetPayload(change.payload_kg);
  piece_start_ = change.time_s;
}

void ClosedLoopStepper::EndPiece(const double* x, int stride) {
  for (Eigen::Index i = 0; i < x_.size(); ++i) x_[i] = x[i * stride];
  ApplyPieceEvent();
}

void ClosedLoopStepper::IntegrateInterval() {
  // Payload events inside [t_k, t_k+1) split the interval at their times.
  for (;;) {
    const double end = PieceEnd();
    if (!Integrate(piece_start_, end) || end >= interval_end()) break;
    ApplyPieceEvent();
  }
  ++k_;
}

StepStatus ClosedLoopStepper::RunToEnd() {
  while (Step() == StepStatus::kRunning) {
  }
  return status_;
}

SimulationResult ClosedLoopStepper::Result() const {
  SimulationResult r;
  switch (status_) {
    case StepStatus::kRunning:
    case StepStatus::kCompleted: r.status = SimulationStatus::kCompleted; break;
    case StepStatus::kDiverged: r.status = SimulationStatus::kDiverged; break;
    case StepStatus::kIntegratorFailed: r.status = SimulationStatus::kIntegratorFailed; break;
    case StepStatus::kStopped: r.status = SimulationStatus::kStopped; break;
  }
  r.diverged_at_s = finished_at_s_;
  r.divergence_reason = reason_;
  r.samples_completed = metrics_.samples();
  r.fraction_not_completed = 1.0 - static_cast<double>(r.samples_completed) / (samples_ + 1);
  r.metrics = metrics_.Result();
  r.derivative_evaluations = integrator_->derivative_evaluations() - derivative_evaluations_at_reset_;
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - reset_at_).count();
  if (record_) {
    const int rows = static_cast<int>(trajectory_.t.size());
    Trajectory& tr = r.trajectory;
    tr.t = trajectory_.t;
    tr.q = trajectory_.q.topRows(rows);
    tr.qd = trajectory_.qd.topRows(rows);
    tr.reference = trajectory_.reference.topRows(rows);
    tr.w = trajectory_.w.topRows(rows);
    tr.rotor_forces = trajectory_.rotor_forces.topRows(rows);
    tr.demanded_rotor_forces = trajectory_.demanded_rotor_forces.topRows(rows);
  }
  return r;
}

}  // namespace sera::tuning
