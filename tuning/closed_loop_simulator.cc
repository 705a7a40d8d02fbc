#include "sera/tuning/closed_loop_simulator.h"

#include "sera/tuning/closed_loop_stepper.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace sera::tuning {

const char* ToString(IntegratorKind kind) {
  switch (kind) {
    case IntegratorKind::kRk4: return "rk4";
    case IntegratorKind::kCvodeBdf: return "cvode-bdf";
    case IntegratorKind::kCvodeAdams: return "cvode-adams";
    case IntegratorKind::kDp54: return "dp54";
    case IntegratorKind::kBs32: return "bs32";
    case IntegratorKind::kArkodeDp745: return "arkode-dp745";
    case IntegratorKind::kArkodeBs423: return "arkode-bs423";
  }
  return "unknown";
}

IntegratorKind ParseIntegratorKind(const std::string& name) {
  if (name == "rk4") return IntegratorKind::kRk4;
  if (name == "cvode-bdf") return IntegratorKind::kCvodeBdf;
  if (name == "cvode-adams") return IntegratorKind::kCvodeAdams;
  if (name == "dp54") return IntegratorKind::kDp54;
  if (name == "bs32") return IntegratorKind::kBs32;
  if (name == "arkode-dp745") return IntegratorKind::kArkodeDp745;
  if (name == "arkode-bs423") return IntegratorKind::kArkodeBs423;
  throw std::invalid_argument(
      "integrator: expected rk4|cvode-bdf|cvode-adams|dp54|bs32|arkode-dp745|arkode-bs423, got '" + name + "'");
}

const char* ToString(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kCompleted: return "completed";
    case SimulationStatus::kDiverged: return "diverged";
    case SimulationStatus::kIntegratorFailed: return "integrator_failed";
    case SimulationStatus::kStopped: return "stopped";
  }
  return "unknown";
}

bool SimulationOptions::IsValid(std::string* why) const {
  if (!rk4.IsValid(why) || !cvode.IsValid(why) || !embedded_rk.IsValid(why) || !arkode.IsValid(why) ||
      !metrics.IsValid(why))
    return false;
  if (lanes < -1 || lanes > 64) {
    if (why) *why = "simulation.lanes: expected 0..64 (or unset for the default), got " + std::to_string(lanes);
    return false;
  }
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
  references_ = std::make_shared<const ReferenceTable>(scenario_);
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
    case IntegratorKind::kDp54:
    case IntegratorKind::kBs32: {
      solvers::EmbeddedRkOptions o = options_.embedded_rk;
      o.method = options_.integrator == IntegratorKind::kDp54 ? solvers::EmbeddedRkMethod::kDormandPrince54
                                                              : solvers::EmbeddedRkMethod::kBogackiShampine32;
      return std::make_unique<solvers::EmbeddedRkIntegrator>(o);
    }
    case IntegratorKind::kArkodeDp745:
    case IntegratorKind::kArkodeBs423: {
      solvers::ArkodeErkOptions o = options_.arkode;
      o.table = options_.integrator == IntegratorKind::kArkodeDp745 ? solvers::ArkodeErkTable::kDormandPrince745
                                                                    : solvers::ArkodeErkTable::kBogackiShampine423;
      return std::make_unique<solvers::ArkodeErkIntegrator>(o);
    }
  }
  throw std::logic_error("unknown integrator");
}

ClosedLoopSimulator ClosedLoopSimulator::WithSeed(std::uint64_t seed) const {
  ClosedLoopSimulator copy = *this;
  copy.scenario_.seed = seed;
  return copy;
}

SimulationResult ClosedLoopSimulator::Run(Controller& controller) const {
  return Run(controller, options_.record_trajectory);
}

SimulationResult ClosedLoopSimulator::Run(Controller& controller, bool record_trajectory) const {
  ClosedLoopStepper stepper(*this, controller, record_trajectory);
  stepper.RunToEnd();
  return stepper.Result();
}

}  // namespace sera::tuning
