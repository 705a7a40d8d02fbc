// The MPC's real-time cap: a QP stopped by its wall-clock cap returns its
// iterate so far (feasible, and no worse than its start) with kTimeLimit;
// the controller uses it and counts the sample. A cached linearisation
// (relinearise_rad > 0) is taken once while the angles stay put.
#include <cmath>

#include <gtest/gtest.h>

#include "sera/models/angles.h"
#include "sera/solvers/box_qp.h"
#include "sera/tuning/closed_loop_simulator.h"
#include "sera/tuning/mpc_controller.h"
#include "tests/tuning/hover_scenario.h"

namespace sera::tuning {
namespace {

using models::AerialManipulatorParameters;

TEST(BoxQpTimeCap, ReturnsTheFeasibleIterateSoFar) {
  // min 1/2 |x - 3|^2 on [-1, 1]^n from 0: unconstrained optimum outside the box.
  const int n = 6;
  const Eigen::MatrixXd h = Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd g = Eigen::VectorXd::Constant(n, -3.0);
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(n, -1.0), hi = Eigen::VectorXd::Constant(n, 1.0);
  solvers::BoxQpOptions capped;
  capped.max_time_s = 1e-12;  // over before the first step
  const solvers::BoxQpResult r = solvers::SolveBoxQp(h, g, lo, hi, Eigen::VectorXd::Zero(n), capped);
  EXPECT_EQ(r.status, solvers::BoxQpStatus::kTimeLimit);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.x, Eigen::VectorXd::Zero(n));
  const solvers::BoxQpResult free = solvers::SolveBoxQp(h, g, lo, hi, Eigen::VectorXd::Zero(n), {});
  EXPECT_EQ(free.status, solvers::BoxQpStatus::kConverged);
  EXPECT_EQ(free.x, hi);
  solvers::BoxQpOptions bad;
  bad.max_time_s = -1.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("max_time_s"), std::string::npos);
}

TEST(MpcRealTime, ACappedSolveUsesItsIterateAndIsCounted) {
  const auto params = AerialManipulatorParameters::Seed();
  const Scenario s = test_fixtures::HoverScenario(1.0);
  MpcOptions options;
  options.max_solve_s = 1e-12;  // every QP stops before its first step
  MpcController capped(params, s, std::nullopt, models::AllocationMode::kPriority, options);
  MpcController free(params, s, std::nullopt, models::AllocationMode::kPriority, MpcOptions{});
  Eigen::VectorXd q = s.initial_q;
  q[0] = 0.2;  // 20 cm off: the first solve must move the input
  const Eigen::VectorXd qd = Eigen::VectorXd::Zero(q.size());
  const ReferenceSample r0 = s.Sample(0.0);
  const ControlCommand a = capped.Update({0, 0.0, s.sample_time_s, q, qd, r0});
  const ControlCommand b = free.Update({0, 0.0, s.sample_time_s, q, qd, r0});
  EXPECT_EQ(capped.statistics().capped_solves, 1);
  EXPECT_EQ(capped.statistics().failed_samples, 0);
  EXPECT_EQ(free.statistics().capped_solves, 0);
  // The capped solve keeps its start, the hover input: thrust = the weight.
  EXPECT_NEAR(a.w[0], params.total_mass_kg() * params.gravity_mps2, 1e-9);
  EXPECT_GT((a.w - b.w).norm(), 1e-6) << "the uncapped solve moves the input";
}

TEST(MpcRealTime, AFrozenLinearisationIsTakenOnceInAStillHover) {
  const auto params = AerialManipulatorParameters::Seed();
  const Scenario s = test_fixtures::HoverScenario(2.0);
  ClosedLoopSimulator sim(params, {}, s, {});
  MpcOptions options;
  options.relinearise_rad = 1.0 * models::kDeg;
  MpcController mpc(params, s, std::nullopt, models::AllocationMode::kPriority, options);
  const SimulationResult r = sim.Run(mpc);
  ASSERT_EQ(r.status, SimulationStatus::kCompleted);
  EXPECT_EQ(mpc.statistics().linearisations, 1);
  const Eigen::VectorXd last = r.trajectory.q.row(r.trajectory.size() - 1);
  EXPECT_LT(std::abs(last[2] - 1.0), 1e-6);
  MpcOptions every_sample;
  every_sample.relinearise_rad = 0.0;
  MpcController every(params, s, std::nullopt, models::AllocationMode::kPriority, every_sample);
  sim.Run(every);
  EXPECT_EQ(every.statistics().linearisations, r.samples_completed);
}

}  // namespace
}  // namespace sera::tuning
