// The stepping closed loop: stepping equals a loop written out in the test
// (and Run, which is the stepper), metrics online equal the
// offline ones, payload events keep q and q' continuous and switch the
// centre-of-mass acceleration to the new total mass (Newton), controller
// changes keep the integrators, integrator failures are their own status.
#include "sera/tuning/closed_loop_stepper.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "tests/tuning/hover_scenario.h"

#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/pid_tuning_problem.h"
#include "tests/tuning/expect_same_results.h"

namespace sera::tuning {
namespace {

using test_fixtures::ExpectSameMetrics;

using models::AerialManipulatorParameters;

Scenario Short(double duration_s) {
  Scenario s = Scenario::Seed(3);
  s.duration_s = duration_s;
  return s;
}

Scenario Hover(double duration_s) { return test_fixtures::HoverScenario(duration_s); }

// The offline metrics as they were computed before the online accumulator
// (a whole-trajectory pass per quantity), kept here as an independent reference.
Metrics OfflineReference(const Trajectory& tr, const Eigen::VectorXd& initial_joints, const MetricsOptions& o) {
  constexpr double kRadToDeg = 180.0 / std::numbers::pi;
  auto angle = [](double r, double a) { return std::remainder(r - a, 2.0 * std::numbers::pi); };
  Metrics m;
  const int samples = tr.size(), n = static_cast<int>(initial_joints.size());
  const int dofs = static_cast<int>(tr.q.cols()), inputs = static_cast<int>(tr.w.cols());
  m.squared_error_sum.assign(dofs, 0.0);
  m.squared_rate_sum.assign(inputs, 0.0);
  for (int k = 1; k < samples; ++k) {
    for (int i = 0; i < dofs; ++i) {
      const double e = i < 3 ? tr.reference(k, i) - tr.q(k, i) : angle(tr.reference(k, i), tr.q(k, i));
      m.g1 += i < 3 ? e * e : e * e * kRadToDeg * kRadToDeg;
      m.squared_error_sum[i] += e * e;
    }
    m.g2 += 0.5 * (tr.w.row(k) - tr.w.row(k - 1)).squaredNorm();
    for (int j = 0; j < inputs; ++j) m.squared_rate_sum[j] += 0.5 * std::pow(tr.w(k, j) - tr.w(k - 1, j), 2);
  }
  for (int k = 0; k < samples; ++k)
    m.max_tilt_rad = std::max({m.max_tilt_rad, std::abs(tr.q(k, 3)), std::abs(tr.q(k, 4))});
  m.max_demanded_rotor_force_n = tr.demanded_rotor_forces.maxCoeff();
  for (int i = 0; i < n; ++i) {
    const int col = 6 + i;
    const double step = tr.reference(0, col) - initial_joints[i];
    double overshoot = 0.0;
    for (int k = 0; k < samples; ++k) {
      const double d = tr.q(k, col) - tr.reference(k, col);
      overshoot = std::max(overshoot, std::abs(step) > 1e-9 ? (step > 0 ? d : -d) : std::abs(d));
    }
    m.overshoot_deg.push_back(overshoot * kRadToDeg);
    const double band = std::max(o.settling_fraction * std::abs(step) * kRadToDeg, o.settling_min_band_deg);
    std::optional<double> settled;
    for (int k = samples - 1; k >= 0 && std::abs(tr.q(k, col) - tr.reference(k, col)) * kRadToDeg <= band; --k)
      settled = tr.t[k];
    m.settling_time_s.push_back(settled);
  }
  return m;
}

// Classic RK4 over [t, t + steps h) with the plant's held input, coded here.
void Rk4Interval(PlantDynamics& plant, double t, double h, int steps, Eigen::VectorXd& x) {
  Eigen::VectorXd k1(x.size()), k2(x.size()), k3(x.size()), k4(x.size());
  for (int i = 0; i < steps; ++i) {
    const double s = t + i * h;
    plant.Derivative(s, x, k1);
    plant.Derivative(s + h / 2, x + h / 2 * k1, k2);
    plant.Derivative(s + h / 2, x + h / 2 * k2, k3);
    plant.Derivative(s + h, x + h * k3, k4);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
}

// The loop written out here, independently of the stepper: measure, ask the
// controller, hold its input through PlantDynamics, and integrate each sample
// interval with classic RK4 in `steps` equal steps coded in this test.
Trajectory ReferenceLoop(const ClosedLoopSimulator& sim, Controller& controller, int steps) {
  PlantDynamics plant(sim.plant(), sim.plant_options());
  const Scenario& sc = sim.scenario();
  const int dofs = sim.plant().dofs(), K = sc.num_samples();
  const double ts = sc.sample_time_s, h = ts / steps;
  Eigen::VectorXd x = plant.InitialState(sc.initial_q, sc.initial_qd);
  Trajectory tr;
  tr.q.resize(K + 1, dofs);
  tr.w.resize(K + 1, sim.plant().num_inputs());
  controller.Reset();
  ReferenceSample reference;
  for (int k = 0; k <= K; ++k) {
    const double t = k * ts;
    const Eigen::VectorXd q = x.head(dofs), qd = x.segment(dofs, dofs);
    tr.t.push_back(t);
    tr.q.row(k) = q.transpose();
    sc.Sample(t, &reference);
    const ControlCommand u = controller.Update({k, t, ts, q, qd, reference});
    tr.w.row(k) = plant.SetCommand(u.w).transpose();
    if (k == K) break;
    Rk4Interval(plant, t, h, steps, x);
  }
  return tr;
}

// The seed's plant flown with RK4 at 8 steps per sample.
ClosedLoopSimulator Rk4Simulator(double duration_s) {
  SimulationOptions rk4;
  rk4.integrator = IntegratorKind::kRk4;
  rk4.rk4.steps_per_interval = 8;
  return ClosedLoopSimulator(AerialManipulatorParameters::Seed(), {}, Short(duration_s), rk4);
}

TEST(ClosedLoopStepper, SteppingMatchesALoopWrittenOutInTheTest) {
  const auto params = AerialManipulatorParameters::Seed();
  const ClosedLoopSimulator sim = Rk4Simulator(3.0);
  CascadedPidController pid(PidGains::Named("set4", 3), params, {});
  const Trajectory reference = ReferenceLoop(sim, pid, 8);
  ClosedLoopStepper loop(sim, pid);
  int steps = 0;
  while (loop.Step() == StepStatus::kRunning) {
    ++steps;
    // Between steps the state is the reference loop's next sample (the same
    // scheme, whatever order the integrator sums in: to round-off).
    const Eigen::VectorXd expected = reference.q.row(steps).transpose();
    ASSERT_LT((loop.q() - expected).cwiseAbs().maxCoeff(), 1e-10) << "sample " << steps;
    EXPECT_DOUBLE_EQ(loop.time(), reference.t[steps]);
  }
  EXPECT_EQ(steps, sim.scenario().num_samples());
  const SimulationResult stepped = loop.Result();
  EXPECT_EQ(stepped.status, SimulationStatus::kCompleted);
  EXPECT_EQ(stepped.samples_completed, static_cast<int>(reference.t.size()));
  EXPECT_LT((stepped.trajectory.w - reference.w).cwiseAbs().maxCoeff(), 1e-8);
  // Run is the stepper: the same numbers bit for bit.
  const SimulationResult run = sim.Run(pid);
  EXPECT_EQ(stepped.trajectory.q, run.trajectory.q);
  ExpectSameMetrics(stepped.metrics, run.metrics);
  // A finished loop stays finished.
  EXPECT_EQ(loop.Step(), StepStatus::kCompleted);
  EXPECT_EQ(loop.Result().samples_completed, run.samples_completed);
}

TEST(ClosedLoopStepper, HalvesIntegratedOutsideEqualStep) {
  // BeginInterval / EndInterval with the test's own RK4 give the reference
  // loop's flight: the two halves LaneFlights uses.
  const auto params = AerialManipulatorParameters::Seed();
  const ClosedLoopSimulator sim = Rk4Simulator(1.0);
  CascadedPidController pid(PidGains::Named("set4", 3), params, {});
  const Trajectory reference = ReferenceLoop(sim, pid, 8);
  ClosedLoopStepper loop(sim, pid);
  PlantDynamics plant(params, {});
  const double ts = sim.scenario().sample_time_s, h = ts / 8;
  while (loop.BeginInterval()) {
    Eigen::VectorXd x = loop.state();
    plant.SetCommand(loop.applied_input());
    Rk4Interval(plant, loop.time(), h, 8, x);
    loop.EndInterval(x.data(), 1, solvers::IntegrationStatus::kSuccess, "test rk4", "");
  }
  const SimulationResult r = loop.Result();
  EXPECT_EQ(r.status, SimulationStatus::kCompleted);
  EXPECT_EQ(r.trajectory.q, reference.q);  // the same arithmetic, so bit for bit
  // A failed interval finishes the flight with its status and message.
  ClosedLoopStepper failing(sim, pid);
  ASSERT_TRUE(failing.BeginInterval());
  failing.EndInterval(failing.state().data(), 1, solvers::IntegrationStatus::kSolverFailed, "test rk4", "gave up");
  EXPECT_EQ(failing.status(), StepStatus::kIntegratorFailed);
  EXPECT_NE(failing.Result().divergence_reason.find("gave up"), std::string::npos);
}

TEST(ClosedLoopStepper, ResetStartsTheSameFlightAgain) {
  const auto params = AerialManipulatorParameters::Seed();
  const ClosedLoopSimulator sim(params, {}, Short(2.0), {});
  CascadedPidController pid(PidGains::Named("set4", 3), params, {});
  ClosedLoopStepper loop(sim, pid);
  loop.SchedulePayloadChange(0.5, 0.3);
  loop.ScheduleControllerChange(0.7, [](Controller& c) {
    static_cast<CascadedPidController&>(c).SetGains(PidGains::Named("set5", 3));
  });
  loop.RunToEnd();
  const double g1_with_events = loop.Result().metrics.g1;
  // Reset drops the events and restores the payload; the gains are the
  // controller's own business, so put them back too.
  pid.SetGains(PidGains::Named("set4", 3));
  loop.Reset();
  EXPECT_EQ(loop.plant().payload_kg(), 0.0);
  loop.RunToEnd();
  const SimulationResult again = loop.Result();
  const SimulationResult run = sim.Run(pid);
  ExpectSameMetrics(again.metrics, run.metrics);
  EXPECT_NE(g1_with_events, run.metrics.g1);
}

TEST(ClosedLoopStepper, AStoppedFlightEndsWhereItIsWithTheMetricsOfItsSamplesSoFar) {
  const auto params = AerialManipulatorParameters::Seed();
  const ClosedLoopSimulator sim(params, {}, Short(2.0), {});
  CascadedPidController pid(PidGains::Named("set4", 3), params, {});
  ClosedLoopStepper loop(sim, pid, false);
  for (int k = 0; k < 25; ++k) ASSERT_EQ(loop.Step(), StepStatus::kRunning);
  const Metrics before = loop.MetricsSoFar();
  loop.Stop("enough");
  EXPECT_TRUE(loop.finished());
  EXPECT_EQ(loop.Step(), StepStatus::kStopped);  // nothing more is flown
  const SimulationResult r = loop.Result();
  EXPECT_EQ(r.status, SimulationStatus::kStopped);
  EXPECT_STREQ(ToString(r.status), "stopped");
  EXPECT_EQ(r.divergence_reason, "enough");
  EXPECT_EQ(r.samples_completed, 25);
  EXPECT_EQ(r.diverged_at_s, 25 * sim.scenario().sample_time_s);
  ExpectSameMetrics(r.metrics, before);
  // A finished flight stays as it ended.
  ClosedLoopStepper whole(sim, pid, false);
  whole.RunToEnd();
  whole.Stop("too late");
  EXPECT_EQ(whole.Result().status, SimulationStatus::kCompleted);
}

TEST(ClosedLoopStepper, MetricsOnlineEqualTheOfflineOnes) {
  const auto params = AerialManipulatorParameters::Seed();
  PlantOptions limited;  // with rotor limits, demanded and applied forces differ
  limited.rotor_limits.enabled = true;
  limited.rotor_limits.max_n = 7.0;
  for (const std::string gains : {"set4", "set6"}) {
    const ClosedLoopSimulator sim(params, gains == "set4" ? limited : PlantOptions{}, Short(8.0), {});
    CascadedPidController pid(PidGains::Named(gains, 3), params, {});
    const SimulationResult r = sim.Run(pid);
    ASSERT_EQ(r.status, SimulationStatus::kCompleted) << gains;
    const Eigen::VectorXd eta0 = sim.scenario().initial_q.tail(3);
    // ComputeMetrics on the recorded trajectory gives the same numbers.
    ExpectSameMetrics(ComputeMetrics(r.trajectory, eta0, {}), r.metrics);
    // And the independent whole-trajectory computation agrees to round-off.
    const Metrics offline = OfflineReference(r.trajectory, eta0, {});
    EXPECT_NEAR(r.metrics.g1, offline.g1, 1e-12 * offline.g1);
    EXPECT_NEAR(r.metrics.g2, offline.g2, 1e-12 * offline.g2);
    for (int i = 0; i < 9; ++i)
      EXPECT_NEAR(r.metrics.squared_error_sum[i], offline.squared_error_sum[i], 1e-12 * offline.squared_error_sum[i] + 1e-300);
    for (int j = 0; j < 7; ++j)
      EXPECT_NEAR(r.metrics.squared_rate_sum[j], offline.squared_rate_sum[j], 1e-12 * offline.squared_rate_sum[j]);
    EXPECT_EQ(r.metrics.max_tilt_rad, offline.max_tilt_rad);
    EXPECT_EQ(r.metrics.max_demanded_rotor_force_n, offline.max_demanded_rotor_force_n);
    EXPECT_EQ(r.metrics.overshoot_deg, offline.overshoot_deg);
    EXPECT_EQ(r.metrics.settling_time_s, offline.settling_time_s);
    // Without recording, the same metrics and no trajectory.
    const SimulationResult bare = sim.Run(pid, /*record_trajectory=*/false);
    EXPECT_EQ(bare.trajectory.size(), 0);
    ExpectSameMetrics(bare.metrics, r.metrics);
  }
}

// Centre-of-mass acceleration of the plant at x with the held input, by a
// second central difference of CentreOfMass along q(t) = q + t q' + t^2/2 q''.
Eigen::Vector3d ComAcceleration(PlantDynamics& plant, const Eigen::VectorXd& x) {
  const int dofs = plant.model().dofs();
  Eigen::VectorXd xd(x.size());
  EXPECT_TRUE(plant.Derivative(0.0, x, xd));
  const models::VectorQ<double> q = x.head(dofs), qd = x.segment(dofs, dofs), qdd = xd.segment(dofs, dofs);
  const double h = 1e-4;
  const models::VectorQ<double> ahead = q + h * qd + 0.5 * h * h * qdd, behind = q - h * qd + 0.5 * h * h * qdd;
  return (plant.model().CentreOfMass(ahead) - 2.0 * plant.model().CentreOfMass(q) +
          plant.model().CentreOfMass(behind)) / (h * h);
}

TEST(ClosedLoopStepper, PayloadPickedUpMidSampleKeepsTheStateContinuousAndObeysNewton) {
  const auto params = AerialManipulatorParameters::Seed();
  SimulationOptions options;
  options.integrator = IntegratorKind::kRk4;
  options.rk4.steps_per_interval = 8;
  const ClosedLoopSimulator sim(params, {}, Short(2.0), options);
  CascadedPidController pid(PidGains::Named("set4", 3), params, {});
  ClosedLoopStepper loop(sim, pid);
  const double payload = 0.25, t_star = 1.01;  // half-way through [1.00, 1.02)
  loop.SchedulePayloadChange(t_star, payload);
  while (loop.time() < 1.0 - 1e-9) ASSERT_EQ(loop.Step(), StepStatus::kRunning);
  const Eigen::VectorXd x_k = loop.state();
  ASSERT_EQ(loop.Step(), StepStatus::kRunning);  // sample k: integrates across t*
  const Eigen::VectorXd w = loop.applied_input();
  EXPECT_EQ(loop.plant().payload_kg(), payload);

  // By hand: the old plant to t*, the same state handed to the new plant.
  PlantDynamics before(params, {}), after(params, {});
  after.SetPayload(payload);
  before.SetCommand(w);
  after.SetCommand(w);
  solvers::Rk4Integrator rk4({.steps_per_interval = 8});  // per piece, as the loop splits it
  Eigen::VectorXd x = x_k;
  ASSERT_EQ(rk4.Integrate(before, 1.0, t_star, x), solvers::IntegrationStatus::kSuccess);
  const Eigen::VectorXd x_star = x;
  ASSERT_EQ(rk4.Integrate(after, t_star, 1.02, x), solvers::IntegrationStatus::kSuccess);
  EXPECT_LT((loop.state() - x).cwiseAbs().maxCoeff(), 1e-12);
  // Without the change the state at 1.02 would differ: the event did act.
  Eigen::VectorXd x_no_change = x_star;
  ASSERT_EQ(rk4.Integrate(before, t_star, 1.02, x_no_change), solvers::IntegrationStatus::kSuccess);
  EXPECT_GT((x_no_change - x).cwiseAbs().maxCoeff(), 1e-8);

  // Newton on the whole system at t*: thrust R e_z f_z and gravity are the
  // only external forces, so a_com = R e_z f_z / m_total - g e_z, with the
  // total mass switching from m to m + m_p at the same q, q'.
  const Eigen::Vector3d thrust =
      models::EulerZyxRotation(x_star[3], x_star[4], x_star[5]).col(2) * w[0];
  const Eigen::Vector3d gravity(0.0, 0.0, -params.gravity_mps2);
  const double m = params.total_mass_kg();
  const Eigen::Vector3d a_before = ComAcceleration(before, x_star), a_after = ComAcceleration(after, x_star);
  EXPECT_LT((a_before - (thrust / m + gravity)).norm(), 1e-5);
  EXPECT_LT((a_after - (thrust / (m + payload) + gravity)).norm(), 1e-5);
  EXPECT_GT((a_before - a_after).norm(), 0.1);
}

TEST(ClosedLoopStepper, DroppedPayloadAtASampleTime) {
  auto params = AerialManipulatorParameters::Seed();
  params.payload_kg = 0.2;
  const ClosedLoopSimulator sim(params, {}, Hover(3.0), {});
  CascadedPidController pid(PidGains::Named("set4", 3), params, {});
  ClosedLoopStepper loop(sim, pid);
  loop.SchedulePayloadChange(1.0, 0.0);
  loop.RunToEnd();
  const SimulationResult r = loop.Result();
  ASSERT_EQ(r.status, SimulationStatus::kCompleted);
  EXPECT_EQ(loop.plant().payload_kg(), 0.0);
  // Before the drop the loop holds the hover exactly; after it, z climbs (the
  // controller still compensates the weight it no longer carries).
  const int k_drop = 50;
  EXPECT_LT(std::abs(r.trajectory.q(k_drop, 2) - 1.0), 1e-9);
  EXPECT_GT(r.trajectory.q(k_drop + 10, 2) - 1.0, 1e-4);
}

TEST(CascadedPidController, SetGainsAndNominalPayloadKeepTheIntegrators) {
  const auto params = AerialManipulatorParameters::Seed();
  CascadedPidController pid(PidGains::Named("set4", 3), params, {});
  const Scenario s = Short(1.0);
  const ReferenceSample ref = s.Sample(0.0);
  for (int k = 0; k < 5; ++k) pid.Update({k, 0.02 * k, 0.02, s.initial_q, s.initial_qd, ref});
  const Eigen::VectorXd integrals = pid.integrals();
  ASSERT_GT(integrals.cwiseAbs().maxCoeff(), 0.0);
  pid.SetGains(PidGains::Named("set5", 3));
  pid.SetNominalPayload(0.3);
  EXPECT_EQ(pid.integrals(), integrals);
  EXPECT_EQ(pid.nominal_model().payload_kg, 0.3);
  EXPECT_EQ(pid.gains().ToVector(), PidGains::Named("set5", 3).ToVector());
  // Bad values throw and leave the controller as it was.
  EXPECT_THROW(pid.SetNominalPayload(-1.0), std::invalid_argument);
  EXPECT_THROW(pid.SetGains(PidGains::Named("set4", 2)), std::invalid_argument);
  EXPECT_EQ(pid.nominal_model().payload_kg, 0.3);
  EXPECT_EQ(pid.gains().ToVector(), PidGains::Named("set5", 3).ToVector());
  // Changing the gains mid-flight equals a controller that had them and the
  // same integrator state: the next command depends on both.
  CascadedPidController fresh(PidGains::Named("set5", 3), params, {});
  EXPECT_NE(pid.Update({5, 0.1, 0.02, s.initial_q, s.initial_qd, ref}).w,
            fresh.Update({0, 0.0, 0.02, s.initial_q, s.initial_qd, ref}).w);
}

TEST(ClosedLoopStepper, ControllerChangeAppliesFromItsSampleOn) {
  const auto params = AerialManipulatorParameters::Seed();
  const ClosedLoopSimulator sim(params, {}, Short(2.0), {});
  CascadedPidController reference(PidGains::Named("set4", 3), params, {});
  const SimulationResult plain = sim.Run(reference);
  CascadedPidController pid(PidGains::Named("set4", 3), params, {});
  ClosedLoopStepper loop(sim, pid);
  loop.ScheduleControllerChange(1.0, [](Controller& c) {
    static_cast<CascadedPidController&>(c).SetGains(PidGains::Named("set6", 3));
  });
  loop.RunToEnd();
  const SimulationResult changed = loop.Result();
  ASSERT_EQ(changed.status, SimulationStatus::kCompleted);
  const int k_change = 50;
  // Inputs equal up to the sample before the change, differ from it on.
  EXPECT_EQ(changed.trajectory.w.topRows(k_change), plain.trajectory.w.topRows(k_change));
  EXPECT_NE(changed.trajectory.w.row(k_change), plain.trajectory.w.row(k_change));
}

TEST(ClosedLoopStepper, TellingTheControllerAboutThePayloadHoldsTheHoverBetter) {
  const auto params = AerialManipulatorParameters::Seed();
  const ClosedLoopSimulator sim(params, {}, Hover(4.0), {});
  auto worst_z_error = [&](bool tell) {
    CascadedPidController pid(PidGains::Named("set4", 3), params, {});
    ClosedLoopStepper loop(sim, pid);
    loop.SchedulePayloadChange(1.0, 0.3);
    if (tell) loop.ScheduleControllerChange(1.0, [](Controller& c) {
      static_cast<CascadedPidController&>(c).SetNominalPayload(0.3);
    });
    loop.RunToEnd();
    const SimulationResult r = loop.Result();
    EXPECT_EQ(r.status, SimulationStatus::kCompleted);
    return (r.trajectory.q.col(2).array() - 1.0).abs().maxCoeff();
  };
  const double told = worst_z_error(true), untold = worst_z_error(false);
  EXPECT_GT(untold, 1e-3);
  EXPECT_LT(told, 0.5 * untold);
}

TEST(ClosedLoopStepper, BadEventsAreRejectedWithTheirField) {
  const auto params = AerialManipulatorParameters::Seed();
  const ClosedLoopSimulator sim(params, {}, Short(1.0), {});
  CascadedPidController pid(PidGains::Named("set4", 3), params, {});
  ClosedLoopStepper loop(sim, pid);
  loop.Step();
  EXPECT_THROW(loop.SchedulePayloadChange(0.0, 0.1), std::invalid_argument);  // in the past
  EXPECT_THROW(loop.SchedulePayloadChange(0.5, -0.1), std::invalid_argument);
  EXPECT_THROW(loop.SchedulePayloadChange(std::nan(""), 0.1), std::invalid_argument);
  EXPECT_THROW(loop.ScheduleControllerChange(0.5, {}), std::invalid_argument);
  EXPECT_THROW(loop.Reset(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

TEST(ClosedLoopSimulator, TooManyCvodeStepsIsAnIntegratorFailureWithItsMessage) {
  const auto params = AerialManipulatorParameters::Seed();
  SimulationOptions options;
  options.integrator = IntegratorKind::kCvodeBdf;
  options.cvode.max_steps_per_interval = 2;
  options.cvode.relative_tolerance = 1e-12;
  options.cvode.absolute_tolerance = 1e-14;
  const ClosedLoopSimulator sim(params, {}, Short(1.0), options);
  CascadedPidController pid(PidGains::Named("set4", 3), params, {});
  const SimulationResult r = sim.Run(pid);
  EXPECT_EQ(r.status, SimulationStatus::kIntegratorFailed);
  EXPECT_STREQ(ToString(r.status), "integrator_failed");
  EXPECT_NE(r.divergence_reason.find("mxstep"), std::string::npos) << r.divergence_reason;
  EXPECT_NE(r.divergence_reason.find("cvode"), std::string::npos) << r.divergence_reason;
  ASSERT_TRUE(r.diverged_at_s.has_value());
  EXPECT_GT(r.fraction_not_completed, 0.0);
  // The tuning problem counts it as infeasible, like a divergence.
  PidTuningProblem problem(sim, params, {}, {});
  Eigen::VectorXd f(2), g(1);
  problem.Evaluate(PidGains::Named("set4", 3).ToVector(), f, g);
  EXPECT_GT(g[0], 0.0);
}

}  // namespace
}  // namespace sera::tuning
