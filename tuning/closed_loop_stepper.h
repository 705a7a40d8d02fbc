#pragma once
// The closed loop one control sample at a time (the seed's loop of §5.4 under
// a zero-order hold, as ClosedLoopSimulator::Run flies it, which is a loop
// over Step). Reset puts the plant at an initial state and clears the
// controller; each Step measures the state at t_k, applies the controller
// events due, checks divergence, asks the controller for u(k), records the
// sample (metrics always, the trajectory when asked) and integrates the plant
// over [t_k, t_k+1) with u(k) held, applying payload events at their exact
// times inside the interval. Between steps the caller may read the state and
// change the controller directly (the self-reflective strategy of ch. 2 does).
//
// Payload events model the arm picking up or dropping a mass at the end
// effector: q and q' are continuous (the payload is caught or released with
// zero velocity relative to the end effector), so the momentum jumps by the
// payload's own and the accelerations switch to the new total mass at once.
//
// The scenario's own perturbations come with it: its payload events are
// scheduled at every Reset, its disturbance (an external force and torque,
// held over each interval at its value at t_k) acts on the plant, and its
// sensor noise is added to what the controller measures (the checks and the
// metrics see the true state). Both draw from streams of the scenario's
// seed, restarted at every Reset, so a flight is the same however often and
// wherever it is flown.
//
// One stepper serves one flight at a time; it holds its own plant, integrator
// and storage, sized once, so that a Step makes no heap allocation (with the
// built-in controllers and integrators other than CVODE's set-up).
//
//   ClosedLoopStepper loop(simulator, pid);
//   loop.SchedulePayloadChange(10.0, 0.2);   // picks up 0.2 kg at t = 10 s
//   loop.ScheduleControllerChange(10.5, [](Controller& c) {
//     static_cast<CascadedPidController&>(c).SetNominalPayload(0.2); });
//   while (loop.Step() == StepStatus::kRunning) { use(loop.q(), loop.time()); }
//   SimulationResult r = loop.Result();

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/tuning/closed_loop_simulator.h"
#include "sera/tuning/online_metrics.h"

namespace sera::tuning {

enum class StepStatus { kRunning, kCompleted, kDiverged, kIntegratorFailed, kStopped };

class ClosedLoopStepper {
 public:
  /// simulator and controller must outlive the stepper. record_trajectory:
  /// keep every sample in Result().trajectory (metrics are computed either
  /// way). Calls Reset().
  ClosedLoopStepper(const ClosedLoopSimulator& simulator, Controller& controller, bool record_trajectory);
  /// Records the trajectory when simulator.options().record_trajectory.
  ClosedLoopStepper(const ClosedLoopSimulator& simulator, Controller& controller);

  /// Back to the scenario's initial state at t = 0 (or the given q, q', each
  /// of size 6 + n), the simulator's plant (payload included), the
  /// controller reset, metrics and trajectory cleared, events dropped but
  /// the scenario's payload events scheduled again, the disturbance and
  /// noise streams restarted.
  void Reset();
  void Reset(const Eigen::VectorXd& q, const Eigen::VectorXd& qd);

  /// The plant's payload becomes payload_kg (>= 0) at time_s (>= the current
  /// time); applied exactly at that time, inside an interval if need be.
  void SchedulePayloadChange(double time_s, double payload_kg);
  /// change(controller) runs before the controller update of the first sample
  /// t_k >= time_s (a controller acts only at its samples).
  void ScheduleControllerChange(double time_s, std::function<void(Controller&)> change);

  /// Sample k: measure, control, record, then integrate to t_k+1 (the last
  /// sample K only measures). Returns kRunning while samples remain; once
  /// finished, returns the final status again without doing anything.
  StepStatus Step();
  /// Steps until finished; returns the final status.
  StepStatus RunToEnd();
  /// Ends a running flight before sample sample_index() (status kStopped,
  /// reason as given): its result is that of the samples flown so far.
  void Stop(const std::string& reason);
  /// The metrics of the samples recorded so far (Result().metrics, without
  /// copying a trajectory).
  Metrics MetricsSoFar() const { return metrics_.Result(); }

  /// Step in two halves, for a caller that integrates the interval itself
  /// (LaneFlights, which flies many steppers' intervals in one lane
  /// integrator). BeginInterval measures, checks, controls and records
  /// sample k; true when [t_k, t_k+1) is to be integrated next, from state()
  /// with applied_input() held. EndInterval takes the state the integration
  /// reached (dimension state().size(), element i at x[i * stride]) and how
  /// it ended (a failure finishes the flight with its message), and moves to
  /// sample k + 1.
  bool BeginInterval();
  /// BeginInterval in two halves around the controller's inverse dynamics,
  /// for a caller that computes many flights' together (LaneFlights).
  /// BeginSample measures and checks sample k (false: the flight has ended)
  /// and updates the controller; with hand_over_inverse_dynamics and a
  /// controller with a ComputedTorqueModel(), only up to its inverse
  /// dynamics: then awaits_forces(), and the caller hands EndSample the
  /// forces and Euler sines and cosines of ComputedTorqueModel()'s
  /// InverseDynamics(measured_q(), measured_qd(), desired_acceleration()).
  /// EndSample ends the sample (the controller's update, the command's
  /// checks, the record) and returns what BeginInterval returns; forces
  /// are ignored unless awaited. BeginInterval is BeginSample(false), then
  /// EndSample(nullptr, nullptr).
  bool BeginSample(bool hand_over_inverse_dynamics);
  bool awaits_forces() const { return awaits_forces_; }
  const Eigen::VectorXd& measured_q() const { return noisy_ ? q_measured_ : q_; }
  const Eigen::VectorXd& measured_qd() const { return noisy_ ? qd_measured_ : qd_; }
  const double* desired_acceleration() const { return desired_acceleration_.data(); }
  bool EndSample(const double* force, const models::FixedLinkDynamics::EulerSinCos* euler);
  void EndInterval(const double* x, int stride, solvers::IntegrationStatus status, const std::string& integrator,
                   const std::string& message);
  /// Payload events split [t_k, t_k+1) into pieces, integrated one after
  /// another as Step does: after BeginInterval, integrate [piece_start(),
  /// PieceEnd()) from state() (PieceEnd first applies the events due at the
  /// piece's start). A piece that ends before interval_end() ends at an
  /// event: when it succeeds, EndPiece takes its state and applies the event,
  /// and the next piece follows; the last piece, or one that fails, goes to
  /// EndInterval.
  double piece_start() const { return piece_start_; }
  double interval_end() const { return (k_ + 1) * ts_; }
  double PieceEnd();
  void EndPiece(const double* x, int stride);

  StepStatus status() const { return status_; }
  bool finished() const { return status_ != StepStatus::kRunning; }
  /// Time of the current state (s): t_k before sample k is stepped.
  double time() const { return k_ * ts_; }
  /// Index k of the next sample to step (of the last one once finished).
  int sample_index() const { return k_; }
  int num_samples() const { return samples_; }
  /// Current ODE state [q, q'(, lag states)], its q and q' (6 + n each).
  const Eigen::VectorXd& state() const { return x_; }
  Eigen::VectorXd q() const { return x_.head(dofs_); }
  Eigen::VectorXd qd() const { return x_.segment(dofs_, dofs_); }
  /// The command held since the last sample (applied input after rotor limits).
  const Eigen::VectorXd& applied_input() const { return applied_; }
  const PlantDynamics& plant() const { return plant_; }
  Controller& controller() { return controller_; }
  const Controller& controller() const { return controller_; }
  /// The result so far (final once finished()); copies the trajectory.
  /// wall_time_s: since the last Reset.
  SimulationResult Result() const;

 private:
  struct PayloadChange {
    double time_s;
    double payload_kg;
  };
  struct ControllerChange {
    double time_s;
    std::function<void(Controller&)> change;
  };
  void Finish(StepStatus status, double t, const std::string& reason);
  // Step's second half: integrates [t_k, t_k+1) here, piece by piece.
  void IntegrateInterval();
  // The event that ends the piece: applied, and the next piece starts at it.
  void ApplyPieceEvent();
  bool Integrate(double t0, double t1);
  // Stops the flight for an integration from t0 that did not succeed.
  void IntegrationFailed(solvers::IntegrationStatus status, double t0, const std::string& integrator,
                         const std::string& message);
  void Record(double t);

  const ClosedLoopSimulator& simulator_;
  Controller& controller_;
  bool record_;
  PlantDynamics plant_;
  std::unique_ptr<solvers::OdeIntegrator> integrator_;
  OnlineMetrics metrics_;
  int dofs_, inputs_, samples_;
  double ts_;
  Eigen::Vector3d start_position_;

  int k_ = 0;
  StepStatus status_ = StepStatus::kRunning;
  std::optional<double> finished_at_s_;
  std::string reason_;
  Eigen::VectorXd x_, q_, qd_, applied_, reference_row_;
  ReferenceSample reference_;
  ControlCommand command_;
  DisturbanceGenerator disturbance_;
  SensorNoiseGenerator noise_;
  bool disturbed_, noisy_;
  double wrench_[6] = {};
  Eigen::VectorXd q_measured_, qd_measured_;
  std::vector<double> desired_acceleration_;  // q''_d of a split controller update
  bool awaits_forces_ = false;
  std::vector<PayloadChange> payload_changes_;      // sorted by time
  std::vector<ControllerChange> controller_changes_;  // sorted by time
  std::size_t next_payload_ = 0, next_controller_ = 0;
  double piece_start_ = 0.0;  // where the interval's next piece starts
  long derivative_evaluations_at_reset_ = 0;
  std::chrono::steady_clock::time_point reset_at_;
  Trajectory trajectory_;
};

}  // namespace sera::tuning
