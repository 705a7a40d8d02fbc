#pragma once
// The tuning goals scored on a gain set's linearised closed loop
// (tuning/closed_loop_analysis.h) at every operating point, after the
// margin and pole goals of MATLAB's systune (TuningGoal.Margins,
// TuningGoal.Poles):
//
//  - margins: like TuningGoal.Margins, by the disk margin of each listed
//    loop: gain_db and phase_deg ask for alpha_g = 2 (k - 1) / (k + 1),
//    k = 10^(gain_db / 20), and alpha_p = 2 tan(phase / 2); the goal is
//    v = max(alpha_g, alpha_p) / alpha, alpha the smallest disk margin over
//    the loops and points. v <= 1 guarantees both margins at once, and the
//    classical margins are at least as large.
//  - poles: v = max(ln(rho_max) / ln(rho), zeta_min / zeta), rho the largest
//    spectral radius and zeta the smallest damping ratio over the points
//    (the slowest decay asked for over the slowest decay found).
//
// A closed loop that is unstable at some point scores 10 rho (>= 10) on
// both: failed, and graded towards stability.
//
//   double v = LoopGoalValue(goal, analyser.Analyse(gains, NeedsMargins(goal)));

#include <string>
#include <vector>

#include "sera/tuning/closed_loop_analysis.h"
#include "sera/tuning/tuning_goals.h"

namespace sera::tuning {

/// The disk margin alpha a margins goal asks for.
double RequiredDiskMargin(const TuningGoal& goal);
/// Whether scoring the goal needs the loops' margins (margins goals) or only the modes.
bool NeedsMargins(const TuningGoal& goal);
/// v <= 1: met. Throws std::invalid_argument for a goal that is not a loop goal.
double LoopGoalValue(const TuningGoal& goal, const std::vector<PointAnalysis>& points);
/// The miss in words, e.g. "margins: disk margin 0.045 of tau_3 at hover < 0.67
/// (6 dB, 40 deg)"; empty when met.
std::string DescribeLoopMiss(const TuningGoal& goal, const std::vector<PointAnalysis>& points);

}  // namespace sera::tuning
