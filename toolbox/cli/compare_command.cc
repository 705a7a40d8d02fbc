// `sera compare`: the manual sets, NSGA-II's knee, gradient tuners and MPC on
// one scenario, in the layout of the seed's Table 5.6 and Figures 5.5–5.7.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "sera/solvers/indicators.h"
#include "sera/solvers/nsga2.h"
#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/jobs/compare_methods.h"
#include "sera/toolbox/config/resolved_config.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gnuplot.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/io/simulation_report.h"
#include "sera/toolbox/io/solver_json.h"

namespace sera::toolbox {
namespace {

struct CompareArgs {
  std::string config_path;
  std::string front_dir;
  std::string methods = "set1,set4,nsga2,nlopt,ipopt,mpc";
  std::optional<double> link_length_m, link_mass_kg, payload_kg;
  int budget = 600;
  int threads = 0;
  bool fronts = false;
  bool quiet = false;
  std::string out;
  bool overwrite = false;
};

std::vector<std::string> Split(const std::string& text) {
  std::vector<std::string> parts;
  std::stringstream s(text);
  for (std::string part; std::getline(s, part, ',');)
    if (!part.empty()) parts.push_back(part);
  return parts;
}

std::string Cell(const std::optional<double>& v, int precision) {
  if (!v) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", precision, *v);
  return b;
}

void PrintTable(const std::vector<MethodOutcome>& outcomes, int links, std::ostream& out) {
  char line[512];
  std::snprintf(line, sizeof line, "%-8s %-10s", "method", "status");
  out << line;
  for (int i = 1; i <= links; ++i) {
    std::snprintf(line, sizeof line, " os%d_deg ts%d_s ", i, i);
    out << line;
  }
  out << " pos_dev_m att_dev_deg  rotor_demand_N      z_min_m  G1          G2         sims   time_s   "
         "mpc_solve_ms(med/p95/max)\n";
  for (const MethodOutcome& o : outcomes) {
    const auto& m = o.result.metrics;
    std::snprintf(line, sizeof line, "%-8s %-10s", o.name.c_str(), tuning::ToString(o.result.status));
    out << line;
    for (int i = 0; i < links; ++i) {
      std::snprintf(line, sizeof line, " %7s %6s", Cell(m.overshoot_deg[i], 2).c_str(), Cell(m.settling_time_s[i], 2).c_str());
      out << line;
    }
    // The demanded rotor-force range, marked when it leaves the rotor band.
    const std::string rotors = Cell(m.min_demanded_rotor_force_n, 1) + ".." + Cell(m.max_demanded_rotor_force_n, 1) +
                               (m.within_rotor_limits && !*m.within_rotor_limits ? " OUT" : "");
    std::snprintf(line, sizeof line, "  %9s %11s  %-18s %-8s %-11.5g %-10.4g %-6lld %-8.2f",
                  Cell(m.max_position_deviation_m, 3).c_str(), Cell(m.max_attitude_deviation_deg, 2).c_str(),
                  rotors.c_str(), Cell(m.min_altitude_m, 2).c_str(), m.g1, m.g2,
                  static_cast<long long>(o.simulations_spent), o.seconds_spent);
    out << line;
    if (o.mpc_solve_ms) {
      std::snprintf(line, sizeof line, " %.2f/%.2f/%.2f", o.mpc_solve_ms->median, o.mpc_solve_ms->p95, o.mpc_solve_ms->max);
      out << line;
    }
    out << "\n";
  }
}

bool WritePlots(const std::filesystem::path& dir, const std::vector<MethodOutcome>& outcomes, int links,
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
  if (!RunGnuplot(t.str(), dir / "trajectory.png", why)) return false;

  // bars.png: each metric in its own panel, one bar per method.
  std::ostringstream bars;
  bars << "# method";
  for (int i = 1; i <= links; ++i) bars << " os" << i << " ts" << i;
  bars << " pos att\n";
  for (const MethodOutcome& o : outcomes) {
    const auto& m = o.result.metrics;
    // "n/a", not NaN: gnuplot then draws no bar and the label says n/a (never a bar of 0).
    auto cell = [](std::optional<double> v) { return v && std::isfinite(*v) ? FormatDouble(*v) : std::string("n/a"); };
    bars << GnuplotDataLabel(o.name);
    for (int i = 0; i < links; ++i) bars << " " << cell(m.overshoot_deg[i]) << " " << cell(m.settling_time_s[i]);
    bars << " " << cell(m.max_position_deviation_m) << " " << cell(m.max_attitude_deviation_deg) << "\n";
  }
  ReplaceFileAtomically(dir / "bars_plot.dat", bars.str());
  const std::string bars_file = (dir / "bars_plot.dat").string();
  std::vector<std::pair<int, std::string>> panels;
  for (int i = 0; i < links; ++i) {
    panels.push_back({2 + 2 * i, "link " + std::to_string(i + 1) + " overshoot (deg)"});
    panels.push_back({3 + 2 * i, "link " + std::to_string(i + 1) + " settling time (s)"});
  }
  panels.push_back({2 + 2 * links, "max position deviation (m)"});
  panels.push_back({3 + 2 * links, "max attitude deviation (deg)"});
  const int cols = 2, rows = (static_cast<int>(panels.size()) + 1) / 2;
  std::ostringstream b;
  b << "set terminal pngcairo size 1200," << 260 * rows << "\nset output " << GnuplotPath(dir / "bars.png")
    << "\nset multiplot layout " << rows << "," << cols << "\nset style fill solid 0.8\n"
    << "set boxwidth 0.7\nset grid y\nset key off\nset yrange [0:*]\nset xtics rotate by -30\n"
    << "set xrange [-0.5:" << outcomes.size() - 0.5 << "]\n";
  // Boxes at x = row, a method without a value labelled n/a; a panel where
  // every method is n/a is still drawn (gnuplot warns, the script goes on).
  for (const auto& [column, title] : panels)
    b << "set title " << GnuplotString(title) << "\nplot " << GnuplotPath(bars_file) << " using 0:" << column
      << ":xtic(1) with boxes lc rgb '#3060a0', '' using 0:(0):(valid(" << column << ") ? \"\" : \"n/a\"):xtic(1)"
      << " with labels offset 0,1\n";
  b << "unset multiplot\n";
  return RunGnuplot(b.str(), dir / "bars.png", why);
}

// A front tuned for another plant or scenario says nothing about this one:
// refuse it, naming what differs (the sections of the resolved configurations).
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

void RunCompare(const CompareArgs& a) {
  SimulationConfig config = a.config_path.empty() ? DefaultSimulationConfig() : LoadSimulationConfig(a.config_path);
  ApplyArmOverrides(config, a.link_length_m, a.link_mass_kg, a.payload_kg);
  if (a.budget < 10 || a.budget > 1000000)
    throw std::invalid_argument("--budget: expected 10..1000000 simulations, got " + std::to_string(a.budget));
  if (a.threads < 0 || a.threads > 4096) throw std::invalid_argument("--threads: expected 0..4096");
  PrintInertiaWarning(ValidateSimulationConfig(config), std::cerr);
  const std::vector<std::string> methods = Split(a.methods);
  if (methods.empty()) throw std::invalid_argument("--methods: expected a comma-separated list");
  for (size_t k = 0; k < methods.size(); ++k) {
    ValidateMethodName(methods[k]);
    if (std::find(methods.begin(), methods.begin() + k, methods[k]) != methods.begin() + k)
      throw std::invalid_argument("--methods: '" + methods[k] + "' is listed twice in '" + a.methods + "'; list each method once");
  }
  if (!a.front_dir.empty() && std::find(methods.begin(), methods.end(), "nsga2") == methods.end())
    throw std::invalid_argument("--front: only the nsga2 method uses it; add nsga2 to --methods or drop --front");
  const RunFolder folder = ClaimRunFolder(a.out, "compare", "--out", ExistingOutputFor(a.overwrite));  // before any work: no result lost
  const std::filesystem::path& dir = folder.path();

  if (!a.front_dir.empty()) CheckFrontMatches(config, a.front_dir);
  CompareContext context{config, a.front_dir, a.budget, a.threads, !a.quiet};
  std::vector<MethodOutcome> outcomes;
  for (const auto& m : methods) {
    if (!a.quiet) std::cerr << "sera compare: " << m << "...\n";
    outcomes.push_back(RunMethod(m, context));
  }

  const int links = config.plant.num_links();
  std::vector<std::string> header = {"method", "status"};
  for (int i = 1; i <= links; ++i) {
    header.push_back("overshoot" + std::to_string(i) + "_deg");
    header.push_back("settling" + std::to_string(i) + "_s");
  }
  for (const char* c : {"max_position_deviation_m", "max_attitude_deviation_deg", "g1", "g2", "simulations_spent",
                        "seconds_spent", "mpc_median_solve_ms", "mpc_p95_solve_ms", "mpc_max_solve_ms"})
    header.push_back(c);
  CsvTable table(header);
  nlohmann::json json;
  json["config"] = config.source;
  json["budget_simulations"] = a.budget;
  json["scenario_duration_s"] = config.scenario.duration_s;
  json["note"] = "G1 for MPC measures roll and pitch against level flight (it has no cascade phi_d, theta_d)";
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
    table.AddRow(row);
    nlohmann::json entry = o.details;
    entry["metrics"] = MetricsJson(o.result);
    entry["simulations_spent"] = o.simulations_spent;
    entry["seconds_spent"] = o.seconds_spent;
    json["methods"][o.name] = entry;
  }
  table.Write(dir / "compare.csv");
  if (a.fronts) {
    const auto nsga2 = std::find_if(outcomes.begin(), outcomes.end(), [](const MethodOutcome& o) { return o.name == "nsga2"; });
    json["fronts"] = CompareFronts(context, dir, nsga2 == outcomes.end() ? nullptr : &*nsga2);
    std::cout << "fronts (hypervolume against " << json["fronts"]["hypervolume_reference_point"].dump() << "):\n";
    PrintFrontsSummary(json["fronts"], std::cout);
    for (const char* key : {"nlopt_epsilon_sweep", "ipopt_epsilon_sweep"})
      if (json["fronts"][key].contains("skipped"))
        std::cerr << "sera compare: warning: " << key << " skipped: " << json["fronts"][key]["skipped"].get<std::string>() << "\n";
  }
  WriteJsonFile(dir / "compare.json", json);

  PrintTable(outcomes, links, std::cout);
  std::string why;
  const bool plotted = WritePlots(dir, outcomes, links, &why);
  if (!plotted) std::cout << "plots skipped: " << why << "\n";
  std::cout << "wrote " << dir.string() << "/{compare.csv,compare.json" << (plotted ? ",links.png,trajectory.png,bars.png" : "")
            << (a.fronts && plotted ? ",fronts.png" : "") << "}\n";
}

}  // namespace

void AddCompareCommand(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* cmd = app.add_subcommand("compare",
                                     "Compare manual gains, NSGA-II, gradient tuners and MPC on one scenario (Table 5.6)");
  cmd->add_option("--config", a->config_path, "YAML configuration")->check(CLI::ExistingFile);
  cmd->add_option("--front", a->front_dir, "a `sera tune` output folder: its knee is the nsga2 method");
  cmd->add_option("--methods", a->methods, "comma-separated: set1..set6, nsga2, nlopt, ipopt, mpc");
  cmd->add_option("--link-length", a->link_length_m, "every link's length (m)")->check(Positive());
  cmd->add_option("--link-mass", a->link_mass_kg, "every link's mass (kg)")->check(Positive());
  cmd->add_option("--payload", a->payload_kg, "payload, plant only (kg)")->check(NonNegative());
  cmd->add_option("--budget", a->budget, "simulations for each tuner (600)");
  cmd->add_option("--threads", a->threads, "OpenMP threads (0: all cores)");
  cmd->add_flag("--fronts", a->fronts, "also trace the epsilon-constraint fronts of NLopt and Ipopt beside NSGA-II's");
  cmd->add_flag("--quiet", a->quiet, "no progress on stderr");
  AddOutputOptions(cmd, &a->out, &a->overwrite, "output folder (runs/compare-<timestamp>)");
  cmd->callback([a]() { RunCompare(*a); });
}

}  // namespace sera::toolbox
