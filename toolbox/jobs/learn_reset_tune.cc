#include "sera/toolbox/jobs/learn_reset_tune.h"

#include <algorithm>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include <nlohmann/json.hpp>

#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gnuplot.h"
#include "sera/toolbox/io/learn_report.h"
#include "sera/toolbox/jobs/learn_environment.h"
#include "sera/toolbox/jobs/nsga2_run.h"

namespace sera::toolbox {
namespace {

// The options' own check first, then the settings' (naming the option),
// both before the problem checks the environment.
const learning::ResetTuningOptions& Checked(const learning::ResetTuningOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  CheckResetSettings(o.base);
  return o;
}

std::vector<ResetTunePoint> DistinctFront(const learning::ResetTuningProblem& problem,
                                          const std::vector<solvers::Solution>& solutions) {
  // Points that decode to the same settings are one point of the front.
  std::map<std::tuple<int, int, double>, ResetTunePoint> unique;
  for (const solvers::Solution& s : solutions) {
    const learning::ResetExperimentSettings d = problem.Decode(s.x);
    unique.emplace(std::tuple{d.recovery_limit, d.max_steps, d.learning.epsilon},
                   ResetTunePoint{d.recovery_limit, d.max_steps, d.learning.epsilon, s.f[0], s.f[1]});
  }
  std::vector<ResetTunePoint> front;
  for (const auto& [key, p] : unique) front.push_back(p);
  std::sort(front.begin(), front.end(), [](const ResetTunePoint& x, const ResetTunePoint& y) {
    return std::tie(x.resets, x.total_steps, x.recovery_limit, x.max_steps) <
           std::tie(y.resets, y.total_steps, y.recovery_limit, y.max_steps);
  });
  // Settings with exactly the same outcome on the same seeds (e.g. step limits
  // that no episode reaches) are one point: keep the smallest N and limit.
  front.erase(std::unique(front.begin(), front.end(),
                          [](const ResetTunePoint& x, const ResetTunePoint& y) {
                            return x.resets == y.resets && x.total_steps == y.total_steps;
                          }),
              front.end());
  return front;
}

nlohmann::json SummaryJson(const ResetTuneResult& r, const std::string& env_spec) {
  const learning::ResetTuningOptions& o = r.options;
  nlohmann::json json = {
      {"command", "learn reset-tune"},
      {"env", env_spec},
      {"method", std::string(learning::MethodName(o.method))},
      {"objectives", {"resets_mean", "total_steps_mean"}},
      {"variables",
       {{"recovery_limit", {o.min_recovery_limit, o.max_recovery_limit}},
        {"max_steps", {o.min_max_steps, o.max_max_steps}},
        {"epsilon", o.tune_epsilon ? nlohmann::json{o.min_epsilon, o.max_epsilon}
                                   : nlohmann::json(o.base.learning.epsilon)}}},
      {"integer_rounding", "bounds widened by 0.5 on each side; x -> clamp(floor(x + 0.5), lo, hi)"},
      {"nsga2",
       {{"population_size", r.nsga2.population_size}, {"generations", r.nsga2.generations}, {"seed", r.nsga2.seed}}},
      {"settings", SettingsJson(o.base, o.runs, o.seed)},
      {"termination", solvers::TerminationTypeName(r.summary.termination)},
      {"evaluations", r.summary.evaluations},
      {"wall_time_s", r.summary.wall_time_s},
      {"front", nlohmann::json::array()}};
  for (const ResetTunePoint& p : r.front) {
    json["front"].push_back({{"recovery_limit", p.recovery_limit},
                             {"max_steps", p.max_steps},
                             {"epsilon", p.epsilon},
                             {"resets_mean", p.resets},
                             {"total_steps_mean", p.total_steps}});
  }
  return json;
}

std::string FrontPlotScript(const ResetTuneResult& r, const std::string& env_spec, const std::filesystem::path& png) {
  std::ostringstream g;
  g << "set terminal pngcairo size 900,600 font ',10'\nset output " << GnuplotPath(png)
    << "\nset grid\nset key off\nset title "
    << GnuplotString(env_spec + " " + std::string(learning::MethodName(r.options.method)) +
                     ": NSGA-II front of (mean resets, mean total steps)")
    << "\n"
    << "set xlabel 'mean resets'\nset ylabel 'mean total steps'\n"
    << "$front << EOD\n";
  for (const ResetTunePoint& p : r.front) {
    g << FormatDouble(p.resets) << " " << FormatDouble(p.total_steps) << " \"N=" << p.recovery_limit << ", "
      << p.max_steps << "\"\n";
  }
  g << "EOD\nplot $front using 1:2 with linespoints pt 7, '' using 1:2:3 with labels offset 1,1 "
       "left font ',8'\n";
  return g.str();
}

}  // namespace

ResetTuneJob::ResetTuneJob(const models::DiscreteEnvironment& env, const learning::ResetTuningOptions& options,
                           const solvers::Nsga2Options& nsga2)
    : problem_(env, Checked(options)), nsga2_(nsga2) {
  std::string why;
  if (!nsga2_.IsValid(&why)) throw std::invalid_argument(why);
}

ResetTuneResult ResetTuneJob::Compute() const {
  Nsga2RunSpec spec;
  spec.options = nsga2_;
  Nsga2Run run(std::move(spec));
  ResetTuneResult r{problem_.options(), nsga2_, run.Solve(problem_), {}};
  r.front = DistinctFront(problem_, r.summary.solutions);
  return r;
}

PlotOutcome WriteResetTune(const ResetTuneResult& r, const std::string& env_spec, const std::filesystem::path& out) {
  CsvTable table({"recovery_limit", "max_steps", "epsilon", "resets_mean", "total_steps_mean"});
  for (const ResetTunePoint& p : r.front) {
    table.AddRow({std::to_string(p.recovery_limit), std::to_string(p.max_steps), FormatDouble(p.epsilon),
                  FormatDouble(p.resets), FormatDouble(p.total_steps)});
  }
  table.Write(out / "front.csv");
  ReplaceFileAtomically(out / "summary.json", SummaryJson(r, env_spec).dump(2) + "\n");
  return DrawPlot(FrontPlotScript(r, env_spec, out / "front.png"), out / "front.png");
}

}  // namespace sera::toolbox
