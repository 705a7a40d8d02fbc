#pragma once
// Hover at (0, 0, 1) m with the arm held at its start: every reference
// constant (the seed's arm), for the tuning tests.
#include "sera/tuning/scenario.h"

namespace sera::tuning::test_fixtures {

inline Scenario HoverScenario(double duration_s) {
  Scenario s = Scenario::Seed(3);
  s.duration_s = duration_s;
  s.initial_q.setZero();
  s.initial_q[2] = 1.0;
  s.initial_q.tail(3) = s.joint_reference_rad;
  s.position_reference[0] = {0.0, 0.0, 0.0, 0.0};
  s.position_reference[1] = {0.0, 0.0, 0.0, 0.0};
  s.position_reference[2] = {1.0, 0.0, 0.0, 0.0};
  return s;
}

}  // namespace sera::tuning::test_fixtures
