// The payload task of ch. 2 (toolbox/jobs/reflect_task.h): geometry, the α
// reading of a complete A->B move, the equivalence of a constant-level
// policy with a plain PID flight, determinism, and the floor failure.
#include "sera/toolbox/jobs/reflect_task.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

#include "sera/learning/learning_curve.h"
#include "sera/learning/necessity_degree.h"
#include "sera/toolbox/jobs/reflect_study.h"
#include "sera/tuning/cascaded_pid_controller.h"

namespace sera::toolbox {
namespace {

ReflectTaskSettings Short() {
  ReflectTaskSettings s;
  s.duration_s = 6.0;
  return s;
}

// A policy that always picks action `a`: only its bias weight is positive.
Eigen::MatrixXd Constant(const ReflectTaskSettings& s, int a) {
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(static_cast<int>(s.levels.size()), 5);
  w(a, 0) = 1.0;
  return w;
}

TEST(PayloadReflectionTask, EndEffectorReferenceIsTableTwoTwosPoint) {
  const Eigen::Vector3d p = TaskEndEffectorReference();
  // 0.1 + 0.1 cos 45° = 0.1707 and 0.3 - 0.1 sin 45° - 0.1 = 0.1293 (L236).
  EXPECT_NEAR(p[0], 0.1 + 0.1 * std::cos(M_PI / 4), 1e-12);
  EXPECT_NEAR(p[1], 0.0, 1e-12);
  EXPECT_NEAR(p[2], 0.3 - 0.1 - 0.1 * std::sin(M_PI / 4), 1e-12);
}

TEST(PayloadReflectionTask, MatchedLevelCompletesTheMoveAtTheFloorAlpha) {
  for (EndEffectorChange reading : {EndEffectorChange::kProgress, EndEffectorChange::kBodyTravel}) {
    ReflectTaskSettings s = Short();
    s.gains = "set5";
    s.end_effector_change = reading;
    PayloadReflectionTask task(s, 0.1);
    task.SetPolicy(Constant(s, 2));  // level 0.10 kg
    const learning::TaskExecution e = task.ExecuteGreedy();
    EXPECT_FALSE(e.outcome.crashed);
    // |B - A| of the tip: the chord of a 45° turn of link 1 at radius
    // 0.1 + 0.1 cos 45°... taken here from the two world positions at rest.
    EXPECT_NEAR(e.reading.end_effector_change_m, 0.1848, 2e-3);
    EXPECT_NEAR(learning::NecessityDegree(e.reading, {}), 0.05, 3e-3);
    EXPECT_TRUE(e.outcome.settled);
    EXPECT_LT(e.outcome.settling_time_s, 5.0);
  }
}

TEST(PayloadReflectionTask, AConstantLevelFliesExactlyLikeAPlainPid) {
  ReflectTaskSettings s = Short();
  PayloadReflectionTask task(s, 0.2);
  task.SetPolicy(Constant(s, 4));  // level 0.20 kg
  const learning::TaskExecution e = task.ExecuteGreedy();

  models::AerialManipulatorParameters plant = models::AerialManipulatorParameters::Seed();
  plant.payload_kg = 0.2;
  tuning::Scenario scenario = tuning::Scenario::Seed(3);
  scenario.duration_s = s.duration_s;
  scenario.initial_q.head<3>() << 0.0, 0.0, 0.3;
  for (int a = 0; a < 3; ++a) scenario.position_reference[a] = {a == 2 ? 0.3 : 0.0, 0.0, 0.0, 0.0};
  const tuning::ClosedLoopSimulator sim(plant, {}, scenario, {});
  tuning::CascadedPidController pid(tuning::PidGains::Named(s.gains, 3), plant, {});
  const tuning::SimulationResult r = sim.Run(pid);
  const Eigen::VectorXd q = r.trajectory.q.bottomRows(1).transpose();
  for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(e.outcome.position_m[a], q[a]);
  for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(e.outcome.attitude_rad[a], q[3 + a]);
}

TEST(PayloadReflectionTask, TheChosenLevelActsOnThePlant) {
  // Same start, and a lighter feed-forward under 0.2 kg ends lower.
  ReflectTaskSettings s = Short();
  PayloadReflectionTask task(s, 0.2);
  task.SetPolicy(Constant(s, 2));
  FlightSeries a, b;
  task.ExecuteGreedy(&a);
  task.SetPolicy(Constant(s, 4));
  task.ExecuteGreedy(&b);
  ASSERT_EQ(a.z.size(), b.z.size());
  EXPECT_EQ(a.z[0], b.z[0]);
  EXPECT_LT(a.z.back(), b.z.back());  // the lighter feed-forward sags
  EXPECT_EQ(a.level.front(), 0.1);
  EXPECT_EQ(b.level.front(), 0.2);
}

TEST(PayloadReflectionTask, GreedyExecutionsAreDeterministic) {
  ReflectTaskSettings s = Short();
  PayloadReflectionTask task(s, 0.15);
  task.SetPolicy(Constant(s, 1));
  const learning::TaskExecution x = task.ExecuteGreedy();
  PayloadReflectionTask fresh(s, 0.15);  // no earlier flight to reuse: it flies
  fresh.SetPolicy(Constant(s, 1));
  const learning::TaskExecution y = fresh.ExecuteGreedy();
  EXPECT_EQ(fresh.greedy_flights(), 1);
  EXPECT_EQ(x.reading.cog_change_m, y.reading.cog_change_m);
  EXPECT_EQ(x.outcome.performance, y.outcome.performance);
  learning::Rng r1(3), r2(3);
  PayloadReflectionTask t1(s, 0.15), t2(s, 0.15);
  t1.RunEpisode(r1);
  t2.RunEpisode(r2);
  EXPECT_EQ(t1.policy(), t2.policy());
}

void ExpectSameExecution(const learning::TaskExecution& a, const learning::TaskExecution& b) {
  EXPECT_EQ(a.reading.max_abs_roll_rad, b.reading.max_abs_roll_rad);
  EXPECT_EQ(a.reading.max_abs_pitch_rad, b.reading.max_abs_pitch_rad);
  EXPECT_EQ(a.reading.cog_change_m, b.reading.cog_change_m);
  EXPECT_EQ(a.reading.end_effector_change_m, b.reading.end_effector_change_m);
  EXPECT_EQ(a.outcome.performance, b.outcome.performance);
  EXPECT_EQ(a.outcome.settling_time_s, b.outcome.settling_time_s);
  EXPECT_EQ(a.outcome.crashed, b.outcome.crashed);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a.outcome.end_effector_m[i], b.outcome.end_effector_m[i]);
}

// The greedy flight is reused only when the policy picks the same level at
// every decision of the last one, and then it is the flight a fresh task flies.
TEST(PayloadReflectionTask, AReusedGreedyFlightIsTheFlightAFreshTaskFlies) {
  ReflectTaskSettings s = Short();
  PayloadReflectionTask task(s, 0.2);
  task.SetPolicy(Constant(s, 2));
  task.ExecuteGreedy();
  task.SetPolicy(3.0 * Constant(s, 2));  // other weights, the same choices
  const learning::TaskExecution reused = task.ExecuteGreedy();
  EXPECT_EQ(task.greedy_flights(), 1);
  EXPECT_EQ(task.greedy_reuses(), 1);
  PayloadReflectionTask fresh(s, 0.2);
  fresh.SetPolicy(3.0 * Constant(s, 2));
  ExpectSameExecution(reused, fresh.ExecuteGreedy());
  task.SetPolicy(Constant(s, 4));  // other choices: flown again
  const learning::TaskExecution other = task.ExecuteGreedy();
  EXPECT_EQ(task.greedy_flights(), 2);
  EXPECT_NE(other.outcome.performance, reused.outcome.performance);
  task.SetPayload(0.25);  // another situation: flown again
  task.ExecuteGreedy();
  EXPECT_EQ(task.greedy_flights(), 3);
  // Along learning: every execution equals a fresh task's with the same weights.
  learning::Rng rng(5);
  for (int e = 0; e < 6; ++e) {
    task.RunEpisode(rng);
    const learning::TaskExecution x = task.ExecuteGreedy();
    PayloadReflectionTask probe(s, 0.25);
    probe.SetPolicy(task.policy());
    ExpectSameExecution(x, probe.ExecuteGreedy());
  }
}

TEST(PayloadReflectionTask, UnderCompensationBreachesTheFloorAndRaisesAlpha) {
  ReflectTaskSettings s = Short();
  PayloadReflectionTask task(s, 0.3);
  task.SetPolicy(Constant(s, 2));  // 0.1 kg feed-forward under 0.3 kg
  const learning::TaskExecution under = task.ExecuteGreedy();
  task.SetPolicy(Constant(s, 6));  // matched
  const learning::TaskExecution matched = task.ExecuteGreedy();
  EXPECT_TRUE(under.outcome.crashed);
  EXPECT_FALSE(matched.outcome.crashed);
  EXPECT_GT(under.reading.cog_change_m, 0.1);
  EXPECT_GT(learning::NecessityDegree(under.reading, {}), learning::NecessityDegree(matched.reading, {}));
  EXPECT_GT(matched.outcome.performance, under.outcome.performance);
}

// Issue 23, item 1: on a small fixed task (0.2 kg, from scratch, seeded) the
// learner reaches the TC of the best fixed policy. The known answer comes
// from flights that do not learn: every fixed feed-forward level flown on
// its own (FixedLevelFlight), the best of them by TC; physics says it is
// the level at the true payload (computed torque then models the payload
// exactly), which the test checks too.
TEST(PayloadReflectionTask, LearnerReachesTheBestFixedPolicysTc) {
  ReflectTaskSettings s;  // the full 15 s task, one decision per task
  const double payload = 0.2;
  PayloadReflectionTask task(s, payload);
  const learning::TerminationParameters tp = task.Termination();
  double best = std::numeric_limits<double>::infinity();
  double best_level = -1.0;
  for (double level : s.levels) {
    const double tc = learning::TerminationCriterion(FixedLevelFlight(s, payload, level).outcome, tp);
    if (tc < best) {
      best = tc;
      best_level = level;
    }
  }
  EXPECT_NEAR(best_level, payload, 1e-12);
  ASSERT_LE(best, tp.tc_threshold);
  learning::Rng rng(learning::StreamSeed(7, 0));
  const learning::LearningCurve curve = learning::LearnAndCheck(task, tp, 60, 1, rng);
  EXPECT_NEAR(curve.checks.back().tc, best, 1e-12);
  EXPECT_DOUBLE_EQ(learning::SettledFraction(curve, tp.tc_threshold, 0.5), 1.0);
  // The fixed 0.1 kg feed-forward, the designed policy's level, does not settle here.
  EXPECT_GT(learning::TerminationCriterion(FixedLevelFlight(s, payload, 0.1).outcome, tp), tp.tc_threshold_max);
}

// With one decision per task a learning flight is replayed, not re-flown,
// once its action has been flown in this situation; the policy learned is
// exactly the one learned when every episode is flown.
TEST(PayloadReflectionTask, ReplayedLearningFlightsLearnWhatFlownOnesDo) {
  ReflectTaskSettings s = Short();
  ReflectTaskSettings flown_settings = s;
  flown_settings.replay_single_decision_flights = false;
  PayloadReflectionTask replayed(s, 0.15), flown(flown_settings, 0.15);
  learning::Rng r1(learning::StreamSeed(3, 1)), r2(learning::StreamSeed(3, 1));
  for (int e = 0; e < 30; ++e) {
    const learning::EpisodeResult a = replayed.RunEpisode(r1), b = flown.RunEpisode(r2);
    EXPECT_EQ(a.failed, b.failed) << e;
    // The episode's return (learning curves) is the same whether replayed or flown.
    EXPECT_TRUE(std::isfinite(a.episode_return)) << e;
    EXPECT_EQ(a.episode_return, b.episode_return) << e;
  }
  EXPECT_EQ(replayed.policy(), flown.policy());
  EXPECT_GE(replayed.episode_reuses(), 30 - static_cast<long long>(s.levels.size()));
  EXPECT_EQ(flown.episode_reuses(), 0);
}

TEST(ReflectTaskSettings, BadInputNamesTheOption) {
  ReflectTaskSettings s;
  s.levels = {0.2, 0.1};
  try {
    s.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--levels"), std::string::npos);
  }
  s = {};
  s.levels = {};
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  s = {};
  s.levels = {-0.1, 0.1};
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  s = {};
  s.decision_period_samples = -1;
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  s = {};
  s.settle_ramp = -0.5;
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  EXPECT_THROW(PayloadReflectionTask(ReflectTaskSettings{}, -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace sera::toolbox
