#include "sera/toolbox/jobs/learn_reset_sweep.h"

#include <algorithm>
#include <sstream>

#include "sera/models/discrete_environment.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gnuplot.h"

namespace sera::toolbox {
namespace {

double Resets(const ResetSweepPoint& p) { return p.summary.resets.mean; }

// One inline data block $<name>: resets against x(p) for the points `selected` picks.
template <class Select, class X>
void DataBlock(std::ostringstream& g, const std::string& name, const std::vector<ResetSweepPoint>& points,
               Select selected, X x) {
  g << "$" << name << " << EOD\n";
  for (const ResetSweepPoint& p : points) {
    if (selected(p)) g << x(p) << " " << FormatDouble(Resets(p)) << "\n";
  }
  g << "EOD\n";
}

// One block per line of a figure, so that each line is drawn through its
// own points: per step limit (resets against N) and per N (resets against
// the step limit).
void SweepDataBlocks(const ResetSweep& sweep, std::ostringstream& g) {
  for (std::size_t e = 0; e < sweep.specs.size(); ++e) {
    const std::string prefix = "e" + std::to_string(e);
    for (int steps : sweep.settings.step_limits) {
      DataBlock(g, prefix + "s" + std::to_string(steps), sweep.points[e],
                [steps](const ResetSweepPoint& p) { return p.max_steps == steps; },
                [](const ResetSweepPoint& p) { return p.recovery_limit; });
    }
    for (int n : sweep.settings.recovery_limits) {
      DataBlock(g, prefix + "n" + std::to_string(n), sweep.points[e],
                [n](const ResetSweepPoint& p) { return p.recovery_limit == n; },
                [](const ResetSweepPoint& p) { return p.max_steps; });
    }
  }
}

// Figures 4.6 and 4.7 side by side, one row per environment.
std::string SweepPlotScript(const ResetSweep& sweep, const std::string& png) {
  const std::vector<int>& recovery_limits = sweep.settings.recovery_limits;
  const std::vector<int>& step_limits = sweep.settings.step_limits;
  std::ostringstream g;
  const int rows = static_cast<int>(sweep.specs.size());
  g << "set terminal pngcairo size 1400," << 420 * rows << " font ',10'\n"
    << "set output " << GnuplotPath(png) << "\n"
    << "set key outside right top\nset grid\n";
  SweepDataBlocks(sweep, g);
  g << "set multiplot layout " << rows << ",2\n";
  for (std::size_t e = 0; e < sweep.specs.size(); ++e) {
    double top = 0.0;
    for (const ResetSweepPoint& p : sweep.points[e]) top = std::max(top, Resets(p));
    g << "set yrange [0:" << FormatDouble(std::max(1.0, 1.1 * top)) << "]\n";
    g << "set title " << GnuplotString(sweep.specs[e] + ": resets vs recovery limit N (Figure 4.6)") << "\n"
      << "set xlabel 'recovery limit N'\nset ylabel 'resets (mean over runs)'\nplot ";
    for (std::size_t k = 0; k < step_limits.size(); ++k) {
      g << (k ? ", " : "") << "$e" << e << "s" << step_limits[k] << " using 1:2 with linespoints title '"
        << step_limits[k] << " steps'";
    }
    g << "\n";
    g << "set title " << GnuplotString(sweep.specs[e] + ": resets vs max steps per episode (Figure 4.7)") << "\n"
      << "set xlabel 'max steps per episode'\nset ylabel 'resets (mean over runs)'\nplot ";
    for (std::size_t k = 0; k < recovery_limits.size(); ++k) {
      g << (k ? ", " : "") << "$e" << e << "n" << recovery_limits[k] << " using 1:2 with linespoints title 'N = "
        << recovery_limits[k] << "'";
    }
    g << "\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

CsvTable SweepTable(const ResetSweep& sweep) {
  CsvTable table({"env", "method", "recovery_limit", "max_steps", "runs", "resets_mean", "resets_sd", "failures_mean",
                  "failures_sd", "episodes_mean", "episodes_sd", "total_steps_mean", "total_steps_sd",
                  "converged_runs"});
  const std::string method(learning::MethodName(sweep.settings.method));
  for (std::size_t e = 0; e < sweep.specs.size(); ++e) {
    for (const ResetSweepPoint& p : sweep.points[e]) {
      const learning::ResetMethodSummary& s = p.summary;
      table.AddRow({sweep.specs[e], method, std::to_string(p.recovery_limit), std::to_string(p.max_steps),
                    std::to_string(sweep.runs[e]), FormatDouble(s.resets.mean), FormatDouble(s.resets.sd),
                    FormatDouble(s.failures.mean), FormatDouble(s.failures.sd), FormatDouble(s.episodes.mean),
                    FormatDouble(s.episodes.sd), FormatDouble(s.total_steps.mean), FormatDouble(s.total_steps.sd),
                    std::to_string(s.converged_runs)});
    }
  }
  return table;
}

}  // namespace

ResetSweep SweepReset(const ResetSweepSettings& settings, const std::vector<ResetSweepCase>& cases,
                      ResetSweepObserver* observer) {
  ResetSweepObserver quiet;
  ResetSweepObserver& o = observer != nullptr ? *observer : quiet;
  ResetSweep sweep{settings, {}, {}, {}};
  for (const ResetSweepCase& c : cases) {
    const models::DiscreteEnvironment& env = *c.environment->env;
    sweep.specs.push_back(c.environment->spec);
    sweep.runs.push_back(c.runs);
    sweep.points.emplace_back();
    o.OnEnvironment(c);
    const int shortest = models::ShortestPathLength(env);
    for (int n : settings.recovery_limits) {
      o.OnRecoveryLimit(n);
      for (int steps : settings.step_limits) {
        learning::ResetExperimentSettings point_settings = c.base;
        point_settings.recovery_limit = n;
        point_settings.max_steps = steps;
        CheckResetSettings(point_settings);
        const std::vector<learning::RunCounts> runs = learning::RunResetMethodRepeated(
            env, settings.method, point_settings, c.runs, settings.seed, settings.threads);
        sweep.points.back().push_back({n, steps, learning::SummarizeRuns(settings.method, runs, shortest)});
        o.OnPoint(sweep.points.back().back());
      }
      o.OnRecoveryLimitDone(n);
    }
  }
  return sweep;
}

PlotOutcome WriteResetSweep(const ResetSweep& sweep, const std::filesystem::path& out_dir) {
  SweepTable(sweep).Write(out_dir / "sweep.csv");
  const std::filesystem::path png = out_dir / "sweep.png";
  return DrawPlot(SweepPlotScript(sweep, png.string()), png);
}

}  // namespace sera::toolbox
