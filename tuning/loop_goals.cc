#include "sera/tuning/loop_goals.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace sera::tuning {
namespace {

struct WorstLoopGoal {
  double value = 0.0;
  std::string where;  // "tau_3 at hover"
  double measured = 0.0;
};

bool LoopListed(const TuningGoal& goal, const std::string& loop) {
  return goal.loops.empty() || std::find(goal.loops.begin(), goal.loops.end(), loop) != goal.loops.end();
}

// The largest spectral radius over the points, or 0 when all are stable.
double UnstableRadius(const std::vector<PointAnalysis>& points, std::string* where) {
  double rho = 0.0;
  for (const PointAnalysis& p : points)
    if (!p.modes.stable && p.modes.spectral_radius > rho) rho = p.modes.spectral_radius, *where = p.point;
  return rho;
}

WorstLoopGoal WorstMargins(const TuningGoal& goal, const std::vector<PointAnalysis>& points) {
  const double required = RequiredDiskMargin(goal);
  WorstLoopGoal w;
  for (const PointAnalysis& p : points)
    for (const LoopAnalysis& l : p.loops) {
      if (!LoopListed(goal, l.name)) continue;
      const double alpha = l.margins.disk_margin;
      const double v = alpha > 0.0 ? required / alpha : kUnmeasuredGoalValue;
      if (v > w.value) w = {v, l.name + " at " + p.point, alpha};
    }
  return w;
}

WorstLoopGoal WorstPoles(const TuningGoal& goal, const std::vector<PointAnalysis>& points) {
  WorstLoopGoal w;
  for (const PointAnalysis& p : points) {
    const ModeSummary& m = p.modes;
    if (goal.max_spectral_radius > 0.0) {
      const double v = std::log(goal.max_spectral_radius) / std::log(m.spectral_radius);
      if (v > w.value) w = {v, "spectral radius at " + p.point, m.spectral_radius};
    }
    if (goal.min_damping > 0.0) {
      const double v = goal.min_damping / std::max(m.least_damped.damping, 1e-3);
      if (v > w.value) w = {v, "damping at " + p.point, m.least_damped.damping};
    }
  }
  return w;
}

std::string LoopFigure(double v) {
  std::ostringstream out;
  out.precision(3);
  out << v;
  return out.str();
}

}  // namespace

double RequiredDiskMargin(const TuningGoal& goal) {
  const double k = std::pow(10.0, goal.gain_margin_db / 20.0);
  return std::max(2.0 * (k - 1.0) / (k + 1.0), 2.0 * std::tan(goal.phase_margin_rad / 2.0));
}

bool NeedsMargins(const TuningGoal& goal) { return goal.type == GoalType::kMargins; }

double LoopGoalValue(const TuningGoal& goal, const std::vector<PointAnalysis>& points) {
  if (!IsLoopGoal(goal.type)) throw std::invalid_argument("LoopGoalValue: not a loop goal");
  std::string where;
  if (const double rho = UnstableRadius(points, &where); rho > 0.0) return 10.0 * rho;
  return goal.type == GoalType::kMargins ? WorstMargins(goal, points).value : WorstPoles(goal, points).value;
}

std::string DescribeLoopMiss(const TuningGoal& goal, const std::vector<PointAnalysis>& points) {
  std::string where;
  if (const double rho = UnstableRadius(points, &where); rho > 0.0)
    return goal.Name() + ": the closed loop is unstable at " + where + " (spectral radius " + LoopFigure(rho) + ")";
  if (goal.type == GoalType::kMargins) {
    const WorstLoopGoal w = WorstMargins(goal, points);
    if (w.value <= 1.0) return "";
    return "margins: disk margin " + LoopFigure(w.measured) + " of " + w.where + " < " + LoopFigure(RequiredDiskMargin(goal)) +
           " (" + LoopFigure(goal.gain_margin_db) + " dB, " + LoopFigure(goal.phase_margin_rad * 180.0 / std::numbers::pi) +
           " deg)";
  }
  const WorstLoopGoal w = WorstPoles(goal, points);
  if (w.value <= 1.0) return "";
  return "poles: " + w.where + " " + LoopFigure(w.measured) + " (limit " +
         (w.where.rfind("spectral", 0) == 0 ? "<= " + LoopFigure(goal.max_spectral_radius)
                                            : ">= " + LoopFigure(goal.min_damping)) +
         ")";
}

}  // namespace sera::tuning
