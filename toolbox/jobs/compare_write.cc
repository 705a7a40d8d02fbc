#include "sera/toolbox/jobs/compare_write.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "sera/toolbox/config/resolved_config.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gnuplot.h"
#include "sera/toolbox/io/simulation_report.h"
#include "sera/toolbox/io/solver_json.h"

namespace sera::toolbox {
namespace {

// The comma-separated entries, an empty one refused (a doubled comma is a
// typo, not a method).
std::vector<std::string> Split(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream s(text);
  for (std::string part; std::getline(s, part, ',');) {
    if (part.empty())
      throw std::invalid_argument("--methods: an empty entry in '" + text + "'; separate the methods by single commas");
    parts.push_back(part);
  }
  if (!text.empty() && text.back() == ',')
    throw std::invalid_argument("--methods: an empty entry in '" + text + "'; separate the methods by single commas");
  return parts;
}

bool WritePathPlots(const std::filesystem::path& dir, const std::vector<MethodOutcome>& outcomes, int links,
                std::string* why) {
  // links.png: one panel per link, every method; trajectory.png: the path.
  std::ostringstream data;
  for (const MethodOutcome& o : outcomes) {
    const auto& tr = o.result.trajectory;
    data << "# " << o.name << "\n";
    for (int k = 0; k < tr.size(); ++k) {
      data << tr.t[k];
      for (int c = 6; c < tr.q.cols(); ++c) data << " " << tr.q(k, c) * 180.0 / std::numbers::pi;
      data << " " << tr.q(k, 0) << " " << tr.q(k, 1) << " " << tr.reference(k, 0) << " " << tr.reference(k, 1) << "\n";
    }
    data << "\n\n";
  }
  ReplaceFileAtomically(dir / "compare_plot.dat", data.str());
  const std::string file = (dir / "compare_plot.dat").string();
  std::ostringstream s;
  s << "set terminal pngcairo size 1200," << 300 * links << "\nset output " << GnuplotPath(dir / "links.png")
    << "\nset multiplot layout " << links << ",1\nset grid\nset key outside right\nset yrange [-180:180]\n";
  for (int i = 0; i < links; ++i) {
    s << "set title 'link " << i + 1 << "'\nset xlabel 't (s)'\nset ylabel 'eta_" << i + 1 << " (deg)'\nplot ";
    for (size_t b = 0; b < outcomes.size(); ++b)
      s << (b ? ", " : "") << GnuplotPath(file) << " index " << b << " using 1:" << 2 + i << " with lines lw 2 title "
        << GnuplotString(outcomes[b].name);
    s << "\n";
  }
  s << "unset multiplot\n";
  if (!RunGnuplot(s.str(), dir / "links.png", why)) return false;

  std::ostringstream t;
  t << "set terminal pngcairo size 900,800\nset output " << GnuplotPath(dir / "trajectory.png")
    << "\nset size ratio -1\nset grid\nset xrange [-2.5:2.5]\nset yrange [-2.5:2.5]\n"
    << "set title 'quadrotor path against the reference circle'\nset xlabel 'x (m)'\nset ylabel 'y (m)'\nplot ";
  for (size_t b = 0; b < outcomes.size(); ++b)
    t << (b ? ", " : "") << GnuplotPath(file) << " index " << b << " using " << 2 + links << ":" << 3 + links
      << " with lines lw 2 title " << GnuplotString(outcomes[b].name);
  t << ", " << GnuplotPath(file) << " index 0 using " << 4 + links << ":" << 5 + links << " with lines dt 2 lc rgb 'black' title 'reference'\n";
  return RunGnuplot(t.str(), dir / "trajectory.png", why);
}

// The worst hard goal of a scored outcome: its value over its limit and
// its name; {0, ""} when it has none or was not scored.
std::pair<double, std::string> WorstHardGoal(const MethodOutcome& o, const tuning::PidTuningProblem& problem) {
  std::pair<double, std::string> worst{0.0, ""};
  if (!o.scored) return worst;
  for (int goal : problem.constraint_goals())
    if (o.scored->evaluation.goal_values[goal] > worst.first)
      worst = {o.scored->evaluation.goal_values[goal], problem.goals()[goal].Name()};
  return worst;
}

// bars_plot.dat: one row per method, every cell a number or a word. A word,
// not NaN: gnuplot then draws no bar and the label is the word (never a bar
// of 0). A flight that diverged reads "diverged"; one that completed
// without the event missed it: a joint that never settled ("never"),
// deviations never measured because it never entered the tracking band
// ("untracked"). The hard-goal column holds the worst value over its limit
// (drawn up to 5) and its label: "met", or the goal missed and by how much.
std::string BarsData(const std::vector<MethodOutcome>& outcomes, int links, const tuning::PidTuningProblem& problem) {
  std::ostringstream bars;
  bars << "# method";
  for (int i = 1; i <= links; ++i) bars << " os" << i << " ts" << i;
  bars << " pos att hard hard_label";
  for (int i : problem.objective_goals()) bars << " " << problem.goals()[i].Name();
  bars << "\n";
  for (const MethodOutcome& o : outcomes) {
    const auto& m = o.result.metrics;
    const bool diverged = o.result.status == tuning::SimulationStatus::kDiverged;
    auto cell = [&](std::optional<double> v, const char* missed) {
      return diverged ? std::string("diverged") : v && std::isfinite(*v) ? FormatDouble(*v) : std::string(missed);
    };
    bars << GnuplotDataLabel(o.name);
    for (int i = 0; i < links; ++i)
      bars << " " << cell(m.overshoot_deg[i], "unmeasured") << " " << cell(m.settling_time_s[i], "never");
    bars << " " << cell(m.max_position_deviation_m, "untracked") << " " << cell(m.max_attitude_deviation_deg, "untracked");
    const auto [worst, goal] = WorstHardGoal(o, problem);
    const std::string label = diverged ? "diverged" : worst > 1.0 ? "missed " + goal + " x" + FormatDouble(std::round(worst * 100) / 100) : "met";
    bars << " " << (diverged || !o.scored ? std::string("diverged") : FormatDouble(std::min(worst, 5.0))) << " "
         << GnuplotDataLabel(label);
    for (int k = 0; k < static_cast<int>(problem.objective_goals().size()); ++k)
      bars << " " << (o.scored && o.scored->flies() ? FormatDouble(o.scored->objectives[k]) : std::string("diverged"));
    bars << "\n";
  }
  return bars.str();
}

// bars.png: each metric in its own panel, one bar per method.
bool WriteBarsPlot(const std::filesystem::path& dir, const std::vector<MethodOutcome>& outcomes, int links,
                   const tuning::PidTuningProblem& problem, std::string* why) {
  ReplaceFileAtomically(dir / "bars_plot.dat", BarsData(outcomes, links, problem));
  const std::string bars_file = (dir / "bars_plot.dat").string();
  std::vector<std::pair<int, std::string>> panels;
  for (int i = 0; i < links; ++i) {
    panels.push_back({2 + 2 * i, "link " + std::to_string(i + 1) + " overshoot (deg)"});
    panels.push_back({3 + 2 * i, "link " + std::to_string(i + 1) + " settling time (s)"});
  }
  panels.push_back({2 + 2 * links, "max position deviation (m)"});
  panels.push_back({3 + 2 * links, "max attitude deviation (deg)"});
  const int hard_column = 4 + 2 * links;
  for (size_t k = 0; k < problem.objective_goals().size(); ++k)
    panels.push_back({hard_column + 2 + static_cast<int>(k),
                      "soft goal " + problem.goals()[problem.objective_goals()[k]].Name() + " (smaller is better)"});
  const int cols = 2, rows = (static_cast<int>(panels.size()) + 2) / 2;
  std::ostringstream b;
  b << "set terminal pngcairo size 1200," << 260 * rows << "\nset output " << GnuplotPath(dir / "bars.png")
    << "\nset multiplot layout " << rows << "," << cols << "\nset style fill solid 0.8\n"
    << "set boxwidth 0.7\nset grid y\nset key off\nset yrange [0:*]\nset xtics rotate by -30\n"
    << "set xrange [-0.5:" << outcomes.size() - 0.5 << "]\n";
  // The hard goals first: a bar above the dashed line at 1 misses a goal,
  // drawn red and labelled with the goal; a diverged flight says so.
  b << "set title 'worst hard goal: value / limit (> 1 missed; drawn up to 5)'\nset yrange [0:6]\nplot " << GnuplotPath(bars_file)
    << " using 0:" << hard_column << ":(valid(" << hard_column << ") && column(" << hard_column
    << ") > 1 ? 0xc03030 : 0x30a040):xtic(1) with boxes lc rgb variable, '' using 0:(valid(" << hard_column << ") ? column("
    << hard_column << ") : 0):" << hard_column + 1 << ":xtic(1) with labels offset 0,1 font ',9', 1 with lines dt 2 lc rgb 'black'\nset yrange [0:*]\n";
  // Boxes at x = row, a method without a value labelled with its word
  // ("never", "untracked", "diverged"); a panel where no method has a value
  // is still drawn (gnuplot warns, the script goes on).
  // A soft goal's bars carry their values: one method's can dwarf the rest.
  for (const auto& [column, title] : panels) {
    b << "set title " << GnuplotString(title) << "\nplot " << GnuplotPath(bars_file) << " using 0:" << column
      << ":xtic(1) with boxes lc rgb '#3060a0', '' using 0:(0):(valid(" << column << ") ? \"\" : stringcolumn(" << column << ")):xtic(1)"
      << " with labels offset 0,1";
    if (column > hard_column)
      b << ", '' using 0:(valid(" << column << ") ? column(" << column << ") : 0):(valid(" << column
        << ") ? sprintf('%.3g', column(" << column << ")) : '') with labels offset 0,0.7 font ',9'";
    b << "\n";
  }
  b << "unset multiplot\n";
  return RunGnuplot(b.str(), dir / "bars.png", why);
}

}  // namespace

std::vector<std::string> CompareMethodList(const std::string& list) {
  const std::vector<std::string> methods = Split(list);
  if (methods.empty()) throw std::invalid_argument("--methods: expected a comma-separated list");
  for (size_t k = 0; k < methods.size(); ++k) {
    ValidateMethodName(methods[k]);
    if (std::find(methods.begin(), methods.begin() + k, methods[k]) != methods.begin() + k)
      throw std::invalid_argument("--methods: '" + methods[k] + "' is listed twice in '" + list + "'; list each method once");
  }
  return methods;
}

void CheckFrontMatches(const SimulationConfig& config, const std::string& dir) {
  const auto path = std::filesystem::path(dir) / "config.yaml";
  if (!std::filesystem::exists(path))
    throw std::invalid_argument("--front: '" + path.string() + "' does not exist (expected a sera tune folder)");
  const SimulationConfig front = LoadResolvedConfig(path.string());
  const YAML::Node mine = YAML::Load(ResolvedConfigYaml(config));
  const YAML::Node theirs = YAML::Load(ResolvedConfigYaml(front));
  for (const char* section : {"plant", "scenario"}) {
    if (YAML::Dump(mine[section]) != YAML::Dump(theirs[section]))
      throw std::invalid_argument("--front: " + dir + " was tuned for another " + section + " than " + config.source +
                                  " (compare its config.yaml section '" + section + "'); tune this case or pass its config");
  }
  if (YAML::Dump(mine["controller"]["nominal_model"]) != YAML::Dump(theirs["controller"]["nominal_model"]))
    throw std::invalid_argument("--front: " + dir + " was tuned with another controller model (controller.nominal_model)");
}

void WriteCompareTables(const CompareContext& c, const std::vector<MethodOutcome>& outcomes,
                        const nlohmann::json* fronts, const nlohmann::json& more, const std::filesystem::path& dir) {
  const int links = c.config.plant.num_links();
  std::vector<std::string> header = {"method", "status"};
  for (int i = 1; i <= links; ++i) {
    header.push_back("overshoot" + std::to_string(i) + "_deg");
    header.push_back("settling" + std::to_string(i) + "_s");
  }
  for (const char* c : {"max_position_deviation_m", "max_attitude_deviation_deg", "g1", "g2", "simulations_spent",
                        "seconds_spent", "mpc_median_solve_ms", "mpc_p95_solve_ms", "mpc_max_solve_ms",
                        "mpc_solves_over_sample_time"})
    header.push_back(c);
  CsvTable table(header);
  nlohmann::json json;
  json["config"] = c.config.source;
  json["budget_simulations"] = c.budget;
  json["simulations_counted"] = "per method, every closed-loop simulation run for it: the flights of "
                                "tuning.reference_gains that set a tuner's scales, the tuner's evaluations (counted at "
                                "the problem) and the flight of its result";
  json["scenario_duration_s"] = c.config.scenario.duration_s;
  json["note"] = "G1 for MPC measures roll and pitch against level flight (it has no cascade phi_d, theta_d); the MPC "
                 "is scored on sera tune's goals from its one flight, its loop goals (margins, poles of a PID) unscored";
  for (const MethodOutcome& o : outcomes) {
    const auto& m = o.result.metrics;
    auto opt = [](const std::optional<double>& v) { return v ? FormatDouble(*v) : std::string(""); };
    std::vector<std::string> row = {o.name, tuning::ToString(o.result.status)};
    for (int i = 0; i < links; ++i) {
      row.push_back(FormatDouble(m.overshoot_deg[i]));
      row.push_back(opt(m.settling_time_s[i]));
    }
    row.push_back(opt(m.max_position_deviation_m));
    row.push_back(opt(m.max_attitude_deviation_deg));
    row.push_back(FormatDouble(m.g1));
    row.push_back(FormatDouble(m.g2));
    row.push_back(std::to_string(o.simulations_spent));
    row.push_back(FormatDouble(o.seconds_spent));
    row.push_back(o.mpc_solve_ms ? FormatDouble(o.mpc_solve_ms->median) : "");
    row.push_back(o.mpc_solve_ms ? FormatDouble(o.mpc_solve_ms->p95) : "");
    row.push_back(o.mpc_solve_ms ? FormatDouble(o.mpc_solve_ms->max) : "");
    row.push_back(o.mpc_solve_ms ? std::to_string(o.mpc_solve_ms->over_sample_time) : "");
    table.AddRow(row);
    nlohmann::json entry = o.details;
    entry["metrics"] = MetricsJson(o.result);
    entry["simulations_spent"] = o.simulations_spent;
    entry["seconds_spent"] = o.seconds_spent;
    json["methods"][o.name] = entry;
  }
  table.Write(dir / "compare.csv");
  if (fronts) json["fronts"] = *fronts;
  for (const auto& [key, value] : more.items()) json[key] = value;
  WriteJsonFile(dir / "compare.json", json);
}

bool WriteComparePlots(const std::filesystem::path& dir, const std::vector<MethodOutcome>& outcomes, int links,
                       const tuning::PidTuningProblem& problem, std::string* why) {
  return WritePathPlots(dir, outcomes, links, why) && WriteBarsPlot(dir, outcomes, links, problem, why);
}

void WriteNsga2Front(const MethodOutcome& o, const tuning::PidTuningProblem& problem, const std::filesystem::path& file) {
  if (o.final_front.empty()) return;
  std::vector<std::string> header = tuning::PidGains::GainNames(problem.simulator().plant().num_links());
  for (int i : problem.objective_goals()) header.push_back(problem.goals()[i].Name());
  header.push_back("constraint_violation");
  CsvTable table(header);
  for (const solvers::Solution& s : o.final_front) {
    std::vector<std::string> row;
    for (int i = 0; i < s.x.size(); ++i) row.push_back(FormatDouble(s.x[i]));
    // As pareto.csv: a diverged row (constraint 0, divergence) has no goal values.
    const bool flies = s.evaluated_ok && s.g[0] <= 0.0;
    for (int i = 0; i < s.f.size(); ++i) row.push_back(flies ? FormatDouble(s.f[i]) : "");
    row.push_back(FormatDouble(s.constraint_violation));
    table.AddRow(row);
  }
  table.Write(file);
}

}  // namespace sera::toolbox
