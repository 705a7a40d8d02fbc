// Disturbances and sensor noise in the closed loop: physics that can fail
// (a constant world force on a hovering vehicle without position integral
// action gives the offset F / (m kp) that the cascade's outer loop predicts;
// with integral action the offset returns to zero; a body torque tilts the
// vehicle), the noise the controller sees has the configured standard
// deviation and never reaches the plant, the gust has its stationary
// standard deviation and correlation, and flights in SIMD lanes stay
// bit-identical to one at a time with a disturbance and noise.
#include "sera/tuning/disturbance.h"

#include <cmath>
#include <memory>
#include <numeric>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/tuning/hover_scenario.h"

#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/closed_loop_stepper.h"
#include "sera/tuning/lane_flights.h"
#include "sera/tuning/pid_gains.h"
#include "sera/tuning/sensor_noise.h"
#include "tests/tuning/expect_same_results.h"

namespace sera::tuning {
namespace {

using models::AerialManipulatorParameters;
using test_fixtures::ExpectSameResult;

// Hover at (0, 0, 1) m with the arm held at its start: every reference constant.
Scenario PushHover(double duration_s) { return test_fixtures::HoverScenario(duration_s); }

// The embedded default's gains (well damped: the attitude loops at zeta = 1)
// without integral action, optionally with ki on x. GainNames order: kp_x,
// ki_x, kd_x, kp_y, ..., kd_eta3.
PidGains Set4WithKiX(double ki_x) {
  Eigen::VectorXd v(27);
  v << 2, ki_x, 2.5, 2, 0, 2.5, 4, 0, 4, 36, 0, 12, 36, 0, 12, 16, 0, 8, 16, 0, 8, 16, 0, 8, 16, 0, 8;
  return PidGains::FromVector(v);
}

SimulationResult FlyHover(const Scenario& s, const PidGains& gains) {
  const AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
  ClosedLoopSimulator sim(p, {}, s, {});
  CascadedPidController pid(gains, p, {});
  return sim.Run(pid, true);
}

TEST(Disturbance, AConstantWorldForceWithoutIntegralActionGivesTheOuterLoopsOffset) {
  // At rest the plant needs the commanded horizontal force m sigma_x to
  // cancel F, and the outer loop's sigma_x = kp_x (x_ref - x): x = F / (m kp_x).
  const AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
  Scenario s = PushHover(40.0);
  s.disturbance.type = DisturbanceType::kStep;
  s.disturbance.force_n = {0.3, -0.2, 0.0};
  const PidGains gains = Set4WithKiX(0.0);
  const SimulationResult r = FlyHover(s, gains);
  ASSERT_EQ(r.status, SimulationStatus::kCompleted);
  const double kp_x = gains.ToVector()[0], kp_y = gains.ToVector()[3];
  const double predicted_x = 0.3 / (p.total_mass_kg() * kp_x), predicted_y = -0.2 / (p.total_mass_kg() * kp_y);
  const int last = r.trajectory.size() - 1;
  EXPECT_NEAR(r.trajectory.q(last, 0), predicted_x, 0.03 * std::abs(predicted_x));
  EXPECT_NEAR(r.trajectory.q(last, 1), predicted_y, 0.03 * std::abs(predicted_y));
  // Settled: the last second moves by far less than the offset.
  EXPECT_LT(std::abs(r.trajectory.q(last, 0) - r.trajectory.q(last - 50, 0)), 0.01 * predicted_x);
  // Undisturbed, the same flight stays at the origin.
  const SimulationResult calm = FlyHover(PushHover(40.0), gains);
  EXPECT_LT(std::abs(calm.trajectory.q(last, 0)), 1e-6);
}

TEST(Disturbance, AStepForceWithIntegralActionReturnsToTheReference) {
  Scenario s = PushHover(80.0);
  s.disturbance.type = DisturbanceType::kStep;
  s.disturbance.force_n = {0.3, 0.0, 0.0};
  s.disturbance.start_s = 2.0;
  const AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
  const SimulationResult without = FlyHover(s, Set4WithKiX(0.0));
  const SimulationResult with = FlyHover(s, Set4WithKiX(0.5));
  ASSERT_EQ(with.status, SimulationStatus::kCompleted);
  const int last = with.trajectory.size() - 1;
  const double offset = 0.3 / (p.total_mass_kg() * 2.0);
  EXPECT_GT(without.trajectory.q(last, 0), 0.9 * offset);
  // The integrator pushes it back: under 2 % of the offset at the end.
  EXPECT_LT(std::abs(with.trajectory.q(last, 0)), 0.02 * offset);
  // Before the step nothing moved (the step starts at 2 s).
  EXPECT_LT(std::abs(with.trajectory.q(99, 0)), 1e-9);
  EXPECT_GT(with.metrics.max_position_deviation_m, 0.2 * offset);
}

TEST(Disturbance, AnEndedStepLeavesTheVehicleToReturn) {
  Scenario s = PushHover(40.0);
  s.disturbance.type = DisturbanceType::kStep;
  s.disturbance.force_n = {0.3, 0.0, 0.0};
  s.disturbance.end_s = 10.0;
  const SimulationResult r = FlyHover(s, Set4WithKiX(0.0));
  const int last = r.trajectory.size() - 1;
  const double offset = 0.3 / (AerialManipulatorParameters::Seed().total_mass_kg() * 2.0);
  EXPECT_GT(r.trajectory.q(500, 0), 0.8 * offset);  // at 10 s
  EXPECT_LT(std::abs(r.trajectory.q(last, 0)), 0.01 * offset);
}

TEST(Disturbance, ABodyYawTorqueTurnsTheVehicleUntilTheYawLoopHoldsIt) {
  // A yaw torque tau_z against the yaw loop's kp: the computed torque gives
  // M_psi,psi kp_psi e = tau_z at rest, a steady yaw offset of tau_z /
  // (M_psi,psi kp_psi) in the torque's direction. M_psi,psi is the body's
  // I_zz plus the arm's share, so the offset lies below tau_z / (I_zz kp_psi)
  // and, the arm being light (0.3 kg within 0.3 m), above 0.9 x that.
  const AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
  Scenario s = PushHover(20.0);
  s.disturbance.type = DisturbanceType::kStep;
  s.disturbance.torque_nm = {0.0, 0.0, 0.5};
  const SimulationResult r = FlyHover(s, Set4WithKiX(0.0));
  ASSERT_EQ(r.status, SimulationStatus::kCompleted);
  const int last = r.trajectory.size() - 1;
  const double bound = 0.5 / (p.body_inertia_diag_kgm2[2] * 16.0);
  EXPECT_LT(r.trajectory.q(last, 5), bound);
  EXPECT_GT(r.trajectory.q(last, 5), 0.9 * bound);
  const SimulationResult opposite = [&] {
    Scenario o = s;
    o.disturbance.torque_nm = {0.0, 0.0, -0.5};
    return FlyHover(o, Set4WithKiX(0.0));
  }();
  EXPECT_NEAR(opposite.trajectory.q(last, 5), -r.trajectory.q(last, 5), 1e-3 * std::abs(r.trajectory.q(last, 5)));
}

TEST(Disturbance, TheGustHasItsStationaryStandardDeviationAndCorrelation) {
  Disturbance d;
  d.type = DisturbanceType::kGust;
  d.gust_force_std_n = {0.5, 0.0, 0.2};
  d.gust_torque_std_nm = {0.0, 0.01, 0.0};
  d.gust_time_constant_s = 0.5;
  const double ts = 0.02;
  DisturbanceGenerator gen(d, ts, 99);
  constexpr int kSamples = 200000;
  std::vector<double> x(kSamples), z(kSamples), ty(kSamples);
  double wrench[6];
  for (int k = 0; k < kSamples; ++k) {
    gen.Sample(k, k * ts, wrench);
    x[k] = wrench[0], z[k] = wrench[2], ty[k] = wrench[4];
    ASSERT_EQ(wrench[1], 0.0);
  }
  auto stats = [](const std::vector<double>& v, double* mean, double* std, double* lag1) {
    *mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
    double var = 0.0, cov = 0.0;
    for (size_t i = 0; i < v.size(); ++i) var += (v[i] - *mean) * (v[i] - *mean);
    for (size_t i = 1; i < v.size(); ++i) cov += (v[i] - *mean) * (v[i - 1] - *mean);
    *std = std::sqrt(var / v.size());
    *lag1 = cov / var;
  };
  double mean, std, lag1;
  stats(x, &mean, &std, &lag1);
  // The correlation time 0.5 s is 25 samples: 200000 samples hold about 4000
  // independent stretches, so the std is within a few per cent.
  EXPECT_NEAR(std, 0.5, 0.04 * 0.5);
  EXPECT_NEAR(mean, 0.0, 0.05 * 0.5);
  EXPECT_NEAR(lag1, std::exp(-ts / 0.5), 0.005);
  stats(z, &mean, &std, &lag1);
  EXPECT_NEAR(std, 0.2, 0.04 * 0.2);
  stats(ty, &mean, &std, &lag1);
  EXPECT_NEAR(std, 0.01, 0.04 * 0.01);
  // Seeded: the same seed gives the same gust, another seed another one.
  DisturbanceGenerator again(d, ts, 99), other(d, ts, 100);
  double a[6], b[6];
  again.Sample(0, 0.0, a);
  other.Sample(0, 0.0, b);
  gen.Reset();
  gen.Sample(0, 0.0, wrench);
  EXPECT_EQ(a[0], wrench[0]);
  EXPECT_NE(a[0], b[0]);
}

TEST(Disturbance, ASinusoidIsZeroBeforeItsStartAndFollowsItsPhaseAfter) {
  Disturbance d;
  d.type = DisturbanceType::kSinusoid;
  d.force_n = {0.0, 0.4, 0.0};
  d.start_s = 1.0;
  d.frequency_rad_s = 2.0;
  DisturbanceGenerator gen(d, 0.02, 1);
  double w[6];
  gen.Sample(10, 0.2, w);
  EXPECT_EQ(w[1], 0.0);
  gen.Sample(100, 2.0, w);
  EXPECT_DOUBLE_EQ(w[1], 0.4 * std::sin(2.0 * 1.0));
}

// A controller that records what it is given (the measured state) and flies set 4.
class RecordingController final : public Controller {
 public:
  explicit RecordingController(const AerialManipulatorParameters& p)
      : pid_(PidGains::Named("set4", 3), p, {}) {}
  void Reset() override {
    pid_.Reset();
    q.clear();
    qd.clear();
  }
  ControlCommand Update(const ControllerInput& in) override {
    q.push_back(in.q);
    qd.push_back(in.qd);
    return pid_.Update(in);
  }
  std::string Name() const override { return "recording"; }
  std::vector<Eigen::VectorXd> q, qd;

 private:
  CascadedPidController pid_;
};

TEST(SensorNoise, TheControllerSeesTheConfiguredStandardDeviationAndThePlantNone) {
  const AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
  Scenario s = PushHover(60.0);
  s.sensor_noise.position_m = 0.01;
  s.sensor_noise.attitude_rad = 0.02;
  s.sensor_noise.joints_rad = 0.005;
  s.sensor_noise.velocity_mps = 0.05;
  s.sensor_noise.joint_rates_rad_s = 0.1;
  s.seed = 4242;
  ClosedLoopSimulator sim(p, {}, s, {});
  RecordingController controller(p);
  ClosedLoopStepper stepper(sim, controller, true);
  std::vector<Eigen::VectorXd> true_q, true_qd;
  while (!stepper.finished()) {
    true_q.push_back(stepper.q());
    true_qd.push_back(stepper.qd());
    stepper.Step();
  }
  ASSERT_EQ(stepper.status(), StepStatus::kCompleted);
  ASSERT_EQ(controller.q.size(), true_q.size());
  const int samples = static_cast<int>(true_q.size());
  // Per coordinate: the measured minus the true value, its mean and std.
  auto check = [&](const std::vector<Eigen::VectorXd>& measured, const std::vector<Eigen::VectorXd>& truth, int i,
                   double expected_std) {
    double sum = 0.0, squares = 0.0;
    for (int k = 0; k < samples; ++k) {
      const double e = measured[k][i] - truth[k][i];
      sum += e;
      squares += e * e;
    }
    const double mean = sum / samples, std = std::sqrt(squares / samples - mean * mean);
    SCOPED_TRACE("coordinate " + std::to_string(i));
    if (expected_std == 0.0) {
      EXPECT_EQ(squares, 0.0);
      return;
    }
    // 3001 samples: the sample std is within about 1.3 % (1 sigma) of the true one.
    EXPECT_NEAR(std, expected_std, 0.06 * expected_std);
    EXPECT_LT(std::abs(mean), 4.0 * expected_std / std::sqrt(samples));
  };
  for (int i = 0; i < 3; ++i) check(controller.q, true_q, i, 0.01);
  for (int i = 3; i < 6; ++i) check(controller.q, true_q, i, 0.02);
  for (int i = 6; i < 9; ++i) check(controller.q, true_q, i, 0.005);
  for (int i = 0; i < 3; ++i) check(controller.qd, true_qd, i, 0.05);
  for (int i = 3; i < 6; ++i) check(controller.qd, true_qd, i, 0.0);  // attitude rates left exact
  for (int i = 6; i < 9; ++i) check(controller.qd, true_qd, i, 0.1);
  // The metrics measure the true state: x's squared error is that of the
  // recorded (true) trajectory, not of what the controller saw.
  const SimulationResult r = stepper.Result();
  double true_sum = 0.0, measured_sum = 0.0;
  for (int k = 1; k < samples; ++k) {
    true_sum += std::pow(r.trajectory.reference(k, 0) - r.trajectory.q(k, 0), 2);
    measured_sum += std::pow(r.trajectory.reference(k, 0) - controller.q[k][0], 2);
  }
  EXPECT_NEAR(r.metrics.squared_error_sum[0], true_sum, 1e-12 * true_sum);
  EXPECT_GT(std::abs(measured_sum - true_sum), 0.1 * true_sum);
}

TEST(SensorNoise, NoiseNeverReachesThePlantThatIgnoresItsController) {
  // With w = 0 (free fall) the plant's path does not depend on what is measured.
  const AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
  Scenario noisy = PushHover(1.0);
  noisy.sensor_noise.position_m = 0.1;
  noisy.sensor_noise.attitude_rate_rad_s = 0.1;
  ZeroInputController none(3);
  const SimulationResult a = ClosedLoopSimulator(p, {}, noisy, {}).Run(none, true);
  const SimulationResult b = ClosedLoopSimulator(p, {}, PushHover(1.0), {}).Run(none, true);
  EXPECT_TRUE(a.trajectory.q == b.trajectory.q);
}

TEST(SensorNoise, RefusesNegativeOrNonFiniteStandardDeviations) {
  SensorNoise n;
  n.position_m = -0.01;
  try {
    n.Validate("scenario.sensor_noise");
    FAIL() << "accepted a negative std";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.sensor_noise.position_m"), std::string::npos) << e.what();
  }
  n.position_m = 0.0;
  n.attitude_rad = std::nan("");
  EXPECT_THROW(n.Validate("scenario.sensor_noise"), std::invalid_argument);
}

// Lanes and one at a time agree bit for bit with a gust, a sinusoid, a step,
// with and without sensor noise, for flights that diverge and flights that
// complete. Without noise the intervals' first f comes from the controllers'
// kept terms with the wrench added (given starts); with it, from phase 0.
TEST(Disturbance, LaneFlightsAreBitIdenticalToOneAtATimeWithDisturbanceAndNoise) {
  const AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
  std::vector<Eigen::VectorXd> panel;
  for (const char* name : {"set4", "set5", "set6"}) panel.push_back(PidGains::Named(name, 3).ToVector());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> gain(0.0, 30.0);
  for (int i = 0; i < 14; ++i) {
    Eigen::VectorXd g(27);
    for (auto& v : g) v = gain(rng);
    panel.push_back(g);
  }
  for (DisturbanceType type : {DisturbanceType::kStep, DisturbanceType::kSinusoid, DisturbanceType::kGust})
  for (bool noisy : {true, false}) {
    Scenario s = Scenario::Seed(3);
    s.duration_s = 4.0;
    s.disturbance.type = type;
    s.disturbance.force_n = {0.4, -0.3, 0.2};
    s.disturbance.torque_nm = {0.01, -0.02, 0.005};
    s.disturbance.start_s = 0.5;
    s.disturbance.frequency_rad_s = 3.0;
    s.disturbance.gust_force_std_n = {0.3, 0.3, 0.1};
    s.disturbance.gust_torque_std_nm = {0.01, 0.01, 0.01};
    if (noisy) {
      s.sensor_noise.position_m = 0.005;
      s.sensor_noise.attitude_rad = 0.01;
      s.sensor_noise.joint_rates_rad_s = 0.05;
    }
    s.seed = 77;
    const ClosedLoopSimulator sim(p, {}, s, {});
    ASSERT_TRUE(LaneFlights::Supports(sim));
    for (int lanes : {5, LaneFlights::DefaultLanes()}) {
      LaneFlights flier(sim, lanes, true);
      const auto flown = flier.Fly(static_cast<int>(panel.size()), [&](int i) {
        return std::make_unique<CascadedPidController>(PidGains::FromVector(panel[i]), p, CascadedPidOptions{});
      });
      int diverged = 0;
      for (size_t i = 0; i < panel.size(); ++i) {
        CascadedPidController alone(PidGains::FromVector(panel[i]), p, {});
        SCOPED_TRACE(std::string(ToString(type)) + (noisy ? ", noisy, " : ", ") + std::to_string(lanes) +
                     " lanes, flight " + std::to_string(i));
        ExpectSameResult(flown[i], sim.Run(alone, true));
        diverged += flown[i].status != SimulationStatus::kCompleted;
      }
      if (noisy) EXPECT_EQ(flier.usage().given_starts, 0);
      else EXPECT_GT(flier.usage().given_starts, 0);
      EXPECT_GT(diverged, 0);
      EXPECT_LT(diverged, static_cast<int>(panel.size()));
    }
  }
  // The disturbance changes the flight (the test above is not comparing two undisturbed runs).
  Scenario calm = Scenario::Seed(3), pushed = Scenario::Seed(3);
  calm.duration_s = pushed.duration_s = 4.0;
  pushed.disturbance.type = DisturbanceType::kStep;
  pushed.disturbance.force_n = {0.4, 0.0, 0.0};
  CascadedPidController a(PidGains::Named("set4", 3), p, {}), b(PidGains::Named("set4", 3), p, {});
  EXPECT_NE(ClosedLoopSimulator(p, {}, calm, {}).Run(a, false).metrics.g1,
            ClosedLoopSimulator(p, {}, pushed, {}).Run(b, false).metrics.g1);
}

TEST(Disturbance, RefusesBadFieldsNamingThem) {
  auto message = [](const Disturbance& d) {
    try {
      d.Validate("scenario.disturbance");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Disturbance d;
  d.type = DisturbanceType::kGust;
  d.gust_force_std_n = {-1.0, 0.0, 0.0};
  EXPECT_NE(message(d).find("scenario.disturbance.gust_force_std_n"), std::string::npos);
  d.gust_force_std_n.setZero();
  d.gust_time_constant_s = 0.0;
  EXPECT_NE(message(d).find("gust_time_constant_s"), std::string::npos);
  d.gust_time_constant_s = 1.0;
  d.start_s = 5.0;
  d.end_s = 4.0;
  EXPECT_NE(message(d).find("scenario.disturbance.end_s"), std::string::npos);
  EXPECT_THROW(ParseDisturbanceType("wind", "scenario.disturbance.type"), std::invalid_argument);
}

}  // namespace
}  // namespace sera::tuning
