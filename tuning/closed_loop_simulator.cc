#include "tuning/closed_loop_simulator.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace sera::tuning {

const char* ToString(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::kRk4: return "rk4";
    case IntegratorKind::kCvodeBdf: return "cvode-bdf";
    case IntegratorKind::kCvodeAdams: return "cvode-adams";
  }
  return "unknown";
}

IntegratorKind ParseIntegratorKind(const std::string& name) {
  if (name == "rk4") return IntegratorKind::kRk4;
  if (name == "cvode-bdf") return IntegratorKind::kCvodeBdf;
  if (name == "cvode-adams") return IntegratorKind::kCvodeAdams;
  throw std::invalid_argument("integrator: expected rk4|cvode-bdf|cvode-adams, got '" + name + "'");
}

const char* ToString(SimulationStatus status) {
  return status == SimulationStatus::kCompleted ? "completed" : "diverged";
}

bool SimulationOptions::IsValid(std::string* why) const {
  if (!rk4.IsValid(why) || !cvode.IsValid(why) || !metrics.IsValid(why)) return false;
  const DivergenceLimits& d = divergence;
  if (!(d.max_tilt_rad > 0 && d.max_tilt_rad < 3.14159265358979323846 / 2)) {
    if (why) *why = "simulation.divergence.max_tilt_deg: expected 0 < value < 90";
    return false;
  }
  if (!(d.max_position_m > 0 && d.max_speed_mps > 0 && d.max_angular_rate_rad_s > 0)) {
    if (why) *why = "simulation.divergence: bounds must be > 0";
    return false;
  }
  return true;
}

ClosedLoopSimulator::ClosedLoopSimulator(const models::AerialManipulatorParameters& plant,
                                         const PlantOptions& plant_options,
                                         const Scenario& scenario, const SimulationOptions& options)
    : plant_(plant), plant_options_(plant_options), scenario_(scenario), options_(options) {
  plant_.Validate();
  plant_options_.Validate();
  scenario_.Validate(plant_.num_links());
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
}

std::unique_ptr<solvers::OdeIntegrator> ClosedLoopSimulator::MakeIntegrator() const {
  switch (options_.integrator) {
    case IntegratorKind::kRk4: return std::make_unique<solvers::Rk4Integrator>(options_.rk4);
    case IntegratorKind::kCvodeBdf: {
      solvers::CvodeOptions o = options_.cvode;
      o.method = solvers::CvodeMethod::kBdf;
      return std::make_unique<solvers::CvodeIntegrator>(o);
    }
    case IntegratorKind::kCvodeAdams: {
      solvers::CvodeOptions o = options_.cvode;
      o.method = solvers::CvodeMethod::kAdams;
      return std::make_unique<solvers::CvodeIntegrator>(o);
    }
  }
  throw std::logic_error("unknown integrator");
}

SimulationResult ClosedLoopSimulator::Run(Controller& controller) const {
  const auto started = std::chrono::steady_clock::now();
  PlantDynamics plant(plant_, plant_options_);
  auto integrator = MakeIntegrator();
  const int dofs = plant_.dofs();
  const int inputs = plant_.num_inputs();
  const int n = plant_.num_links();
  const int samples = scenario_.num_samples();
  const double ts = scenario_.sample_time_s;
  const DivergenceLimits& lim = options_.divergence;

  SimulationResult result;
  Trajectory& tr = result.trajectory;
  tr.t.reserve(samples + 1);
  tr.q.resize(samples + 1, dofs);
  tr.qd.resize(samples + 1, dofs);
  tr.reference.resize(samples + 1, dofs);
  tr.w.resize(samples + 1, inputs);
  tr.rotor_forces.resize(samples + 1, 4);
  tr.demanded_rotor_forces.resize(samples + 1, 4);

  Eigen::VectorXd x = plant.InitialState(scenario_.initial_q, scenario_.initial_qd);
  const Eigen::Vector3d start_position = scenario_.initial_q.head<3>();
  controller.Reset();

  auto diverge = [&](double t, const std::string& reason) {
    result.status = SimulationStatus::kDiverged;
    result.diverged_at_s = t;
    result.divergence_reason = reason;
  };

  int k = 0;
  for (; k <= samples; ++k) {
    const double t = k * ts;
    const Eigen::VectorXd q = x.head(dofs);
    const Eigen::VectorXd qd = x.segment(dofs, dofs);
    if (!x.allFinite()) { diverge(t, "non-finite state"); break; }
    if (std::abs(q[3]) > lim.max_tilt_rad || std::abs(q[4]) > lim.max_tilt_rad) {
      diverge(t, "tilt beyond the limit"); break;
    }
    if ((q.head<3>() - start_position).norm() > lim.max_position_m) {
      diverge(t, "position beyond the bound"); break;
    }
    if (qd.head<3>().norm() > lim.max_speed_mps) { diverge(t, "speed beyond the bound"); break; }
    if (qd.tail(dofs - 3).cwiseAbs().maxCoeff() > lim.max_angular_rate_rad_s) {
      diverge(t, "angular rate beyond the bound"); break;
    }
    const ReferenceSample reference = scenario_.Sample(t);
    const ControlCommand command = controller.Update({k, t, q, qd, reference});
    if (command.w.size() != inputs || !command.w.allFinite()) {
      diverge(t, "controller produced a non-finite input"); break;
    }
    const Eigen::VectorXd applied = plant.SetCommand(command.w);
    tr.t.push_back(t);
    tr.q.row(k) = q.transpose();
    tr.qd.row(k) = qd.transpose();
    tr.reference.row(k).head<3>() = reference.position.transpose();
    tr.reference.row(k).segment<3>(3) = command.attitude_reference.transpose();
    tr.reference.row(k).tail(n) = reference.joints.transpose();
    tr.w.row(k) = applied.transpose();
    tr.rotor_forces.row(k) = plant.rotor_forces().transpose();
    tr.demanded_rotor_forces.row(k) = plant.demanded_rotor_forces().transpose();
    if (k == samples) break;
    const auto status = integrator->Integrate(plant, t, t + ts, x);
    if (status != solvers::IntegrationStatus::kSuccess) {
      diverge(t, std::string("integrator: ") + solvers::ToString(status));
      ++k;
      break;
    }
  }
  const int recorded = static_cast<int>(tr.t.size());
  result.samples_completed = recorded;
  tr.q.conservativeResize(recorded, dofs);
  tr.qd.conservativeResize(recorded, dofs);
  tr.reference.conservativeResize(recorded, dofs);
  tr.w.conservativeResize(recorded, inputs);
  tr.rotor_forces.conservativeResize(recorded, 4);
  tr.demanded_rotor_forces.conservativeResize(recorded, 4);
  result.fraction_not_completed = 1.0 - static_cast<double>(recorded) / (samples + 1);
  result.metrics = ComputeMetrics(tr, scenario_.initial_q.tail(n), options_.metrics);
  result.derivative_evaluations = integrator->derivative_evaluations();
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace sera::tuning
