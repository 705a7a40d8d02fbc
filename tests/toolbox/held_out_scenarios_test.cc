// The built-in held-out maneuvers (HeldOutScenarios) are valid scenarios for
// any base scenario that is: the hovers last at most 20 s in whole samples of
// the base's sample time, and keep only the base's payload events inside them.
#include "sera/toolbox/jobs/validate_front.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "sera/toolbox/config/simulation_config.h"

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

}  // namespace
}  // namespace sera::toolbox
