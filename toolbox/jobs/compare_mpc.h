#pragma once
// `sera compare`'s MPC method (compare_methods.h's RunMethod("mpc")): the
// MPC of the config's `mpc:` section flown in the same closed-loop simulator
// as the PID, with the PID's rotor band and allocation, and scored on `sera
// tune`'s goals (MakeTuningProblem). With mpc.tune it first tunes its weights
// with NSGA-II (tuning::MpcTuningProblem) on those goals, warm-started from
// the configured weights, sized to --budget as compare's NSGA-II is
// (FitNsga2ToBudget) and counted the same way (CountedProblem: one
// simulation per plant case per evaluation, and the flight in the table);
// the knee of the front's points that meet every hard goal is flown (the
// least violation when none does).
//
//   MethodOutcome mpc = RunMpcMethod(context);
//   mpc.details["real_time"]["solves_over_sample_time"];   // > 0: not real time here

#include <cstdint>

#include <nlohmann/json.hpp>

#include "sera/toolbox/jobs/compare_budget.h"
#include "sera/toolbox/jobs/compare_methods.h"
#include "sera/tuning/mpc_controller.h"

namespace sera::toolbox {

/// The real-time figures of one flight's solves (ms): median, p95, max, and
/// the solves slower than the sample time.
SolveTimes MpcSolveTimes(const tuning::MpcStatistics& stats, double sample_time_s);
/// compare.json's methods.mpc.real_time: the figures above with the capped
/// solves and whether every solve kept the sample time.
nlohmann::json MpcRealTimeJson(const tuning::MpcStatistics& stats, const tuning::MpcOptions& options,
                               double sample_time_s);
/// The least --budget the MPC needs: its flight; with mpc.tune, NSGA-II's
/// smallest population of evaluations on every plant case and the flight.
MethodMinimum MpcMinimumBudget(const SimulationConfig& config);
/// Flies (and with mpc.tune first tunes) the MPC; details hold the weights,
/// the goals' values, the real-time figures and the tuning's spend. Throws
/// std::invalid_argument naming --budget and the minimum when the budget is
/// too small for mpc.tune.
MethodOutcome RunMpcMethod(const CompareContext& context);

}  // namespace sera::toolbox
