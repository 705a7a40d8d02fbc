// One closed-loop flight of the seed's aerial manipulator (Table 5.1 plant,
// §5.5 scenario, manual gain set 4) through the installed sera::tuning.
// Exits 1 unless the flight completes with finite objectives.
#include <cmath>
#include <cstdio>

#include "sera/models/aerial_manipulator_parameters.h"
#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/closed_loop_simulator.h"
#include "sera/tuning/pid_gains.h"
#include "sera/tuning/scenario.h"

int main() {
  const auto plant = sera::models::AerialManipulatorParameters::Seed();
  const int n = plant.num_links();
  const sera::tuning::Scenario scenario = sera::tuning::Scenario::Seed(n);
  const sera::tuning::ClosedLoopSimulator simulator(plant, sera::tuning::PlantOptions{}, scenario,
                                                    sera::tuning::SimulationOptions{});
  sera::tuning::CascadedPidOptions options;
  options.sample_time_s = scenario.sample_time_s;
  sera::tuning::CascadedPidController controller(sera::tuning::PidGains::Named("set4", n), plant,
                                                 options);
  const sera::tuning::SimulationResult result = simulator.Run(controller);
  std::printf("status %s, %d samples, G1 %.6g, G2 %.6g\n", sera::tuning::ToString(result.status),
              result.samples_completed, result.metrics.g1, result.metrics.g2);
  const bool ok = result.status == sera::tuning::SimulationStatus::kCompleted &&
                  std::isfinite(result.metrics.g1) && std::isfinite(result.metrics.g2) &&
                  result.metrics.g1 > 0.0;
  return ok ? 0 : 1;
}
