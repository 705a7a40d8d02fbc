#pragma once
// The seed's default case for the simulation benches, built from the library
// defaults alone (what toolbox::SimulationConfig holds with no YAML): Table
// 5.1 plant and nominal model, §5.5 scenario, set 4, default controller and
// simulation options. Header-only so the benches need only sera_tuning.
#include "sera/models/aerial_manipulator_parameters.h"
#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/closed_loop_simulator.h"
#include "sera/tuning/pid_gains.h"
#include "sera/tuning/scenario.h"

namespace sera::bench {

struct SeedCase {
  models::AerialManipulatorParameters plant = models::AerialManipulatorParameters::Seed();
  tuning::PlantOptions plant_options;
  models::AerialManipulatorParameters nominal_model = models::AerialManipulatorParameters::Seed();
  tuning::PidGains gains = tuning::PidGains::Named("set4", 3);
  tuning::CascadedPidOptions controller_options;
  tuning::Scenario scenario = tuning::Scenario::Seed(3);
  tuning::SimulationOptions simulation;
  tuning::ClosedLoopSimulator MakeSimulator() const {
    return tuning::ClosedLoopSimulator(plant, plant_options, scenario, simulation);
  }
};

}  // namespace sera::bench
