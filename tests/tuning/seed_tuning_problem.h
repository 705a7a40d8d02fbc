#pragma once
// The seed's tuning problem (Table 5.1 plant, §5.5 scenario, G1 and G2) cut
// to a short flight, shared by the tuning tests.
#include "sera/models/aerial_manipulator_parameters.h"
#include "sera/tuning/closed_loop_simulator.h"
#include "sera/tuning/pid_tuning_problem.h"
#include "sera/tuning/scenario.h"
#include "sera/tuning/tuning_goals.h"

namespace sera::tuning::test_fixtures {

inline PidTuningProblem MakeProblem(double duration_s) {
  Scenario s = Scenario::Seed(3);
  s.duration_s = duration_s;
  const auto params = models::AerialManipulatorParameters::Seed();
  return PidTuningProblem(ClosedLoopSimulator(params, {}, s, {}), params, {}, {});
}

// The seed's goals and a hard poles goal (spectral radius at most 0.9999).
inline PidTuningOptions SeedGoalsWithPoles() {
  PidTuningOptions options;
  options.goals = SeedGoals(false);
  TuningGoal poles;
  poles.type = GoalType::kPoles;
  poles.hard = true;
  poles.max_spectral_radius = 0.9999;
  options.goals.push_back(poles);
  return options;
}

}  // namespace sera::tuning::test_fixtures
