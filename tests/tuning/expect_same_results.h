#pragma once
// Field-by-field equality of simulation results (bit for bit), shared by the
// tuning tests that compare two paths to the same flight.
#include <gtest/gtest.h>

#include "sera/tuning/closed_loop_simulator.h"

namespace sera::tuning::test_fixtures {

inline void ExpectSameMetrics(const Metrics& a, const Metrics& b) {
  EXPECT_EQ(a.g1, b.g1);
  EXPECT_EQ(a.g2, b.g2);
  EXPECT_EQ(a.squared_error_sum, b.squared_error_sum);
  EXPECT_EQ(a.squared_rate_sum, b.squared_rate_sum);
  EXPECT_EQ(a.summed_samples, b.summed_samples);
  EXPECT_EQ(a.max_tilt_rad, b.max_tilt_rad);
  EXPECT_EQ(a.min_demanded_rotor_force_n, b.min_demanded_rotor_force_n);
  EXPECT_EQ(a.max_demanded_rotor_force_n, b.max_demanded_rotor_force_n);
  EXPECT_EQ(a.overshoot_deg, b.overshoot_deg);
  EXPECT_EQ(a.settling_time_s, b.settling_time_s);
  EXPECT_EQ(a.tracking_starts_s, b.tracking_starts_s);
  EXPECT_EQ(a.max_position_deviation_m, b.max_position_deviation_m);
  EXPECT_EQ(a.max_attitude_deviation_deg, b.max_attitude_deviation_deg);
}

// Everything but wall_time_s, the trajectory when both recorded one.
inline void ExpectSameResult(const SimulationResult& a, const SimulationResult& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.diverged_at_s, b.diverged_at_s);
  EXPECT_EQ(a.divergence_reason, b.divergence_reason);
  EXPECT_EQ(a.samples_completed, b.samples_completed);
  EXPECT_EQ(a.fraction_not_completed, b.fraction_not_completed);
  EXPECT_EQ(a.derivative_evaluations, b.derivative_evaluations);
  ExpectSameMetrics(a.metrics, b.metrics);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  if (a.trajectory.size() == 0) return;
  EXPECT_EQ(a.trajectory.t, b.trajectory.t);
  EXPECT_TRUE(a.trajectory.q == b.trajectory.q);
  EXPECT_TRUE(a.trajectory.qd == b.trajectory.qd);
  EXPECT_TRUE(a.trajectory.w == b.trajectory.w);
}

}  // namespace sera::tuning::test_fixtures
