// The built-in held-out maneuvers (HeldOutScenarios) are valid scenarios for
// any base scenario that is: the hovers last at most 20 s in whole samples of
// the base's sample time, and keep only the base's payload events inside them.
// CountRowsHoldingUp counts what ValidateFront counts, flying a row only
// until its first miss.
#include "sera/toolbox/jobs/validate_front.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sera/toolbox/config/simulation_config.h"
#include "tests/toolbox/scattered_gains.h"

namespace sera::toolbox {
namespace {

TEST(HeldOutScenarios, AreValidAtEverySampleTimeAndLength) {
  const SimulationConfig base = DefaultSimulationConfig();
  const int n = base.scenario.num_links();
  int shortened = 0;
  for (double dt : {0.005, 0.01, 0.02, 0.03, 0.07, 0.3, 1.0}) {
    for (double seconds : {4.0, 20.0, 30.0, 45.0}) {
      SimulationConfig c = base;
      c.scenario.sample_time_s = dt;
      c.scenario.duration_s = std::round(seconds / dt) * dt;  // whole samples, as Validate asks
      c.scenario.approach_s = std::min(c.scenario.approach_s, c.scenario.duration_s);
      c.scenario.payload_events.clear();
      if (c.scenario.duration_s > 25.0) c.scenario.payload_events = {{2.0, 0.1}, {25.0, 0.0}};
      ASSERT_NO_THROW(c.scenario.Validate(n)) << "dt " << dt << ", " << seconds << " s";
      const std::vector<tuning::Scenario> set = HeldOutScenarios(c);
      ASSERT_EQ(set.size(), 6u);
      for (const tuning::Scenario& s : set) {
        SCOPED_TRACE(s.name + ", dt " + std::to_string(dt) + ", " + std::to_string(c.scenario.duration_s) + " s");
        EXPECT_NO_THROW(s.Validate(n));
        for (const tuning::PayloadEvent& e : s.payload_events) EXPECT_LE(e.time_s, s.duration_s);
      }
      // The step and the push start from hover: a short base keeps its
      // length; a long one stops at the last whole sample at or before 20 s
      // (whole samples: Validate above).
      for (const tuning::Scenario& s : {set[0], set[3]}) {
        if (c.scenario.duration_s <= 20.0) {
          EXPECT_EQ(s.duration_s, c.scenario.duration_s) << s.name << ", dt " << dt;
        } else {
          EXPECT_LE(s.duration_s, 20.0 + 1e-9) << s.name << ", dt " << dt;
          EXPECT_GT(s.duration_s, 20.0 - dt + 1e-9) << s.name << ", dt " << dt;
          ++shortened;
        }
      }
      if (c.scenario.duration_s > 25.0) {
        EXPECT_EQ(set[0].payload_events.size(), 1u) << "the 25 s event lies after the 20 s hover";
        EXPECT_EQ(set[1].payload_events.size(), 2u) << "the figure eight keeps the base's length and events";
      }
    }
  }
  EXPECT_GT(shortened, 10);
}

using test_fixtures::ScatteredGains;

// What a check that drops a row at its first miss flies, in the given
// scenario order, read from the full validation: the (row, scenario) pairs,
// and the rows dropped at each scenario up to the last one flown.
HoldingUp UntilFirstMiss(const ValidationResult& v, const std::vector<int>& order) {
  HoldingUp h;
  std::vector<int> dropped(order.size(), 0);
  for (size_t k = 0; k < v.rows.size(); ++k) {
    bool holds = true;
    for (size_t i = 0; i < order.size() && holds; ++i) {
      ++h.pairs_flown;
      holds = v.cell(static_cast<int>(k), order[i]).meets_hard_goals;
      if (!holds) ++dropped[i];
    }
    h.rows += holds;
  }
  int left = static_cast<int>(v.rows.size());
  for (size_t i = 0; i < order.size() && left > 0; ++i) {
    h.missed_first.emplace_back(v.scenario_names[order[i]], dropped[i]);
    left -= dropped[i];
  }
  return h;
}

TEST(CountRowsHoldingUp, CountsWhatValidateFrontCountsFlyingOnlyRowsStillHolding) {
  SimulationConfig c = DefaultSimulationConfig();
  c.scenario.duration_s = 6.0;
  const int n = 40;
  // On the first four built-in maneuvers some hold up on all, some miss one, some several.
  const Eigen::MatrixXd x = ScatteredGains(c, n, 7);
  std::vector<int> rows(n);
  for (int k = 0; k < n; ++k) rows[k] = k;
  const std::vector<tuning::Scenario> all = HeldOutScenarios(c);
  const std::vector<tuning::Scenario> four(all.begin(), all.begin() + 4);  // step, eight, circle, push
  const ValidationResult v = ValidateFront(c, x, rows, four, 2);
  ASSERT_GT(v.rows_holding_up, 0);
  ASSERT_LT(v.rows_holding_up, n);
  for (const std::vector<int>& order : {std::vector<int>{0, 1, 2, 3}, std::vector<int>{3, 2, 1, 0}}) {
    std::vector<tuning::Scenario> ordered;
    for (int s : order) ordered.push_back(four[s]);
    const HoldingUp expected = UntilFirstMiss(v, order);
    ASSERT_EQ(expected.rows, v.rows_holding_up);
    ASSERT_LT(expected.pairs_flown, n * 4) << "some row misses before the last scenario";
    for (int threads : {1, 2}) {
      SCOPED_TRACE("order from " + std::to_string(order.front()) + ", " + std::to_string(threads) + " threads");
      const HoldingUp counted = CountRowsHoldingUp(c, x, ordered, threads);
      EXPECT_EQ(counted.rows, v.rows_holding_up);
      EXPECT_EQ(counted.pairs_flown, expected.pairs_flown);
      EXPECT_EQ(counted.missed_first, expected.missed_first);
    }
  }
  // On the whole built-in set (the pick-up and the noise are missed by every
  // one of these, so the check stops before the last scenario in this order).
  const ValidationResult whole = ValidateFront(c, x, rows, all, 2);
  const HoldingUp counted = CountRowsHoldingUp(c, x, all, 2);
  const HoldingUp expected = UntilFirstMiss(whole, {0, 1, 2, 3, 4, 5});
  EXPECT_EQ(counted.rows, whole.rows_holding_up);
  EXPECT_EQ(counted.pairs_flown, expected.pairs_flown);
  EXPECT_EQ(counted.missed_first, expected.missed_first);
  EXPECT_EQ(counted.missed_first.size(), 5u);
}

}  // namespace
}  // namespace sera::toolbox
