#pragma once
// Runs a controller against the aerial manipulator plant over a scenario:
// sample time T_s, zero-order hold. At t_k = k T_s (k = 0..K) the state is
// measured, u(k) computed and held on [t_k, t_k+1), the plant integrated over
// that interval by the chosen integrator (re-initialised each sample because
// the input jumps there). A non-finite state, |phi| or |theta| beyond the tilt
// limit or a state beyond the configured bounds stops the run with status
// kDiverged; an integrator that gives up (too many steps, an exception from
// the backend) stops it with kIntegratorFailed and the integrator's message;
// either way with the time it happened and the metrics so far.
//
// Run() is a loop over ClosedLoopStepper::Step (closed_loop_stepper.h), which
// steps the same loop one sample at a time with events. Run() is const and
// builds its own stepper, so one simulator can serve many threads at once
// (NSGA-II evaluates a generation in parallel).
//
//   ClosedLoopSimulator sim(AerialManipulatorParameters::Seed(), {}, Scenario::Seed(3), {});
//   CascadedPidController pid(PidGains::Named("set4", 3), AerialManipulatorParameters::Seed(), {});
//   SimulationResult r = sim.Run(pid);
//   if (r.status == SimulationStatus::kCompleted) std::cout << r.metrics.g1;

#include <memory>
#include <optional>
#include <string>

#include "sera/models/aerial_manipulator_parameters.h"
#include "sera/solvers/arkode_erk_integrator.h"
#include "sera/solvers/cvode_integrator.h"
#include "sera/solvers/embedded_rk_integrator.h"
#include "sera/solvers/rk4_integrator.h"
#include "sera/tuning/controller.h"
#include "sera/tuning/metrics.h"
#include "sera/tuning/plant_dynamics.h"
#include "sera/tuning/reference_table.h"
#include "sera/tuning/scenario.h"

namespace sera::tuning {

/// rk4: fixed steps (rk4.steps_per_interval per sample); cvode-*: CVODE with
/// cvode's tolerances; dp54, bs32: our embedded pairs with step control inside
/// each sample (embedded_rk); arkode-dp745, arkode-bs423: ARKODE ERKStep with
/// the same pairs and its own control (arkode).
enum class IntegratorKind { kRk4, kCvodeBdf, kCvodeAdams, kDp54, kBs32, kArkodeDp745, kArkodeBs423 };
const char* ToString(IntegratorKind kind);
/// "rk4", "cvode-bdf", "cvode-adams", "dp54", "bs32", "arkode-dp745",
/// "arkode-bs423"; throws std::invalid_argument otherwise.
IntegratorKind ParseIntegratorKind(const std::string& name);

struct DivergenceLimits {
  double max_tilt_rad = 80.0 * 3.14159265358979323846 / 180.0;  ///< |phi|, |theta|
  double max_position_m = 100.0;        ///< |p - p(0)|
  double max_speed_mps = 100.0;         ///< |p'|
  double max_angular_rate_rad_s = 100.0;  ///< |Omega'|, |eta'| components
};

struct SimulationOptions {
  /// dp54 at rtol 1e-8, atol 1e-10 (embedded_rk): the loosest rtol of
  /// bench_simulation's panel (sets 4-6, a G1,G2 front, 100 random flying
  /// sets) that keeps G1 and G2 within 1e-6 of RK4 at 400 steps per sample on
  /// every member the reference determines (rtol 1e-6 missed on 9 of 90).
  IntegratorKind integrator = IntegratorKind::kDp54;
  solvers::Rk4Options rk4;
  solvers::CvodeOptions cvode;
  solvers::EmbeddedRkOptions embedded_rk{.relative_tolerance = 1e-8, .absolute_tolerance = 1e-10};  ///< method set by the kind
  solvers::ArkodeErkOptions arkode;        ///< table set by the kind
  DivergenceLimits divergence;
  MetricsOptions metrics;
  /// Flights flown side by side in SIMD lanes by batch evaluations
  /// (PidTuningProblem; LaneFlights): -1 = LaneFlights::DefaultLanes(), 0 =
  /// one at a time (the cross-check), up to 64. Results are bit-identical
  /// either way; only dp54/bs32 without actuator lag fly in lanes.
  int lanes = -1;
  /// Keep every sample in SimulationResult::trajectory (reports, plots);
  /// off, only the metrics are computed (tuning evaluations).
  bool record_trajectory = true;
  bool IsValid(std::string* why) const;
};

/// kStopped: its caller ended the flight early (LaneFlights::FlyPool's
/// ends_early, once the flight's verdict was known); its metrics are those
/// of the samples flown.
enum class SimulationStatus { kCompleted, kDiverged, kIntegratorFailed, kStopped };
/// "completed", "diverged", "integrator_failed", "stopped".
const char* ToString(SimulationStatus status);

struct SimulationResult {
  SimulationStatus status = SimulationStatus::kCompleted;
  std::optional<double> diverged_at_s;  ///< when diverged, the integrator failed or it was stopped (s)
  /// Why the run stopped early; for kIntegratorFailed the integrator's message.
  std::string divergence_reason;
  int samples_completed = 0;  ///< samples k recorded (K + 1 when completed)
  Trajectory trajectory;  ///< empty unless recorded
  Metrics metrics;
  long derivative_evaluations = 0;
  double wall_time_s = 0.0;
  /// Fraction of the scenario's samples not completed (0 when completed).
  double fraction_not_completed = 0.0;
};

class ClosedLoopSimulator {
 public:
  /// Validates everything; throws std::invalid_argument naming the bad field.
  ClosedLoopSimulator(const models::AerialManipulatorParameters& plant,
                      const PlantOptions& plant_options, const Scenario& scenario,
                      const SimulationOptions& options);

  /// One flight; records the trajectory when options().record_trajectory.
  SimulationResult Run(Controller& controller) const;
  /// One flight, the trajectory recorded or not whatever the options say.
  SimulationResult Run(Controller& controller, bool record_trajectory) const;

  const models::AerialManipulatorParameters& plant() const { return plant_; }
  const PlantOptions& plant_options() const { return plant_options_; }
  const Scenario& scenario() const { return scenario_; }
  /// The scenario's references at every sample, shared by copies of this simulator.
  const ReferenceTable& references() const { return *references_; }
  const SimulationOptions& options() const { return options_; }
  std::unique_ptr<solvers::OdeIntegrator> MakeIntegrator() const;
  /// A copy whose scenario has another seed (its gust and noise streams; the
  /// reference table is shared): one noise realisation of this flight.
  ClosedLoopSimulator WithSeed(std::uint64_t seed) const;
  /// Whether this and other are copies of one constructed simulator, its
  /// seed perhaps changed (WithSeed): then they differ in their noise and
  /// gust streams alone.
  bool CopiesOfOne(const ClosedLoopSimulator& other) const { return references_ == other.references_; }

 private:
  models::AerialManipulatorParameters plant_;
  PlantOptions plant_options_;
  Scenario scenario_;
  std::shared_ptr<const ReferenceTable> references_;
  SimulationOptions options_;
};

}  // namespace sera::tuning
