#include "sera/toolbox/jobs/validate_front.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "sera/models/angles.h"
#include "sera/solvers/random_stream.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gnuplot.h"
#include "sera/toolbox/io/solver_json.h"
#include "sera/toolbox/jobs/tune_case.h"

namespace sera::toolbox {
namespace {

using models::kDeg;

// The hovers' length: the base's, at most 20 s, in whole samples of the
// base's sample time (20 s is not a whole number of 0.03 s samples: 19.98 s).
double HoverDuration(const tuning::Scenario& base) {
  constexpr double kLongest = 20.0;
  if (base.duration_s <= kLongest) return base.duration_s;
  return std::floor(kLongest / base.sample_time_s + 1e-9) * base.sample_time_s;
}

// Hover at (0, 0, 1) m with the arm at its reference, every reference
// constant, HoverDuration long; the base's payload events after its end are
// not flown.
tuning::Scenario HeldOutHover(const tuning::Scenario& base) {
  tuning::Scenario s = base;
  s.duration_s = HoverDuration(base);
  std::erase_if(s.payload_events, [&](const tuning::PayloadEvent& e) { return e.time_s > s.duration_s; });
  s.approach_s = 0.0;
  s.initial_q.setZero();
  s.initial_q[2] = 1.0;
  s.initial_q.tail(s.num_links()) = s.joint_reference_rad;
  s.initial_qd.setZero();
  s.position_reference[0] = {0.0, 0.0, 0.0, 0.0};
  s.position_reference[1] = {0.0, 0.0, 0.0, 0.0};
  s.position_reference[2] = {1.0, 0.0, 0.0, 0.0};
  s.yaw_reference = {};
  return s;
}

// A cell of validation.csv: a goal value as the front writes numbers, empty when diverged.
std::string ValidationNumber(const ValidationCell& c, double v) { return c.diverged ? "" : FormatDouble(v); }

// A cell's text in validation.png: its worst hard goal v, or "diverged".
std::string CellLabel(bool diverged, double worst) {
  if (diverged) return "diverged";
  char text[32];
  std::snprintf(text, sizeof text, worst < 10.0 ? "%.2f" : "%.0f", worst);
  return text;
}

}  // namespace

std::vector<tuning::Scenario> HeldOutScenarios(const SimulationConfig& config) {
  const tuning::Scenario& base = config.scenario;
  const double duration = base.duration_s;
  std::vector<tuning::Scenario> set;
  {  // A diagonal step from hover at 1 m to (-0.5, 1, 0.8) m.
    tuning::Scenario s = HeldOutHover(base);
    s.name = "diagonal step";
    s.approach_s = std::min(base.approach_s, s.duration_s);  // through the base's approach, if any
    s.position_reference[0].offset = -0.5;
    s.position_reference[1].offset = 1.0;
    s.position_reference[2].offset = 0.8;
    set.push_back(s);
  }
  {  // A figure eight: x = sin(0.3 t), y = 0.5 sin(0.6 t), z = 1 m.
    tuning::Scenario s = base;
    s.name = "figure eight";
    s.position_reference[0] = {0.0, 1.0, 0.3, 0.0};
    s.position_reference[1] = {0.0, 0.5, 0.6, 0.0};
    set.push_back(s);
  }
  {  // The circle at 0.4 rad/s with a 45 deg yaw reference.
    tuning::Scenario s = base;
    s.name = "yawed circle 0.4";
    s.position_reference[0].frequency_rad_s = s.position_reference[1].frequency_rad_s = 0.4;
    s.yaw_reference.offset = 45.0 * kDeg;
    set.push_back(s);
  }
  {  // Hover under a 0.3 N sideways push from 5 s on.
    tuning::Scenario s = HeldOutHover(base);
    s.name = "sideways push";
    s.disturbance.type = tuning::DisturbanceType::kStep;
    s.disturbance.force_n = {0.0, 0.3, 0.0};
    s.disturbance.start_s = std::min(5.0, 0.5 * s.duration_s);
    set.push_back(s);
  }
  {  // The circle with 0.05 kg picked up at 5 s, unknown to the controller
    // (early enough for the joints to settle by 10 s, as the goal asks).
    tuning::Scenario s = base;
    s.name = "pick-up 0.05 kg";
    s.payload_events = {{std::min(5.0, 0.5 * duration), 0.05}};
    set.push_back(s);
  }
  {  // The circle under sensor noise: 5 mm, 0.2 deg, 0.02 m/s, 1 deg/s.
    tuning::Scenario s = base;
    s.name = "noisy circle";
    s.sensor_noise.position_m = 0.005;
    s.sensor_noise.attitude_rad = 0.2 * kDeg;
    s.sensor_noise.joints_rad = 0.2 * kDeg;
    s.sensor_noise.velocity_mps = 0.02;
    s.sensor_noise.attitude_rate_rad_s = 1.0 * kDeg;
    s.sensor_noise.joint_rates_rad_s = 1.0 * kDeg;
    set.push_back(s);
  }
  return set;
}

std::uint64_t HeldOutNoiseSeed(std::uint64_t noise_seed) {
  // Tunings key their realisations by (scenario, realisation) under the
  // seed itself; this stream id is never a scenario index (at most 16).
  return solvers::StreamSeed(noise_seed, 0x48454c444f5554ULL);  // "HELDOUT"
}

namespace {

// The rows a tune folder names, and their summary.json keys.
constexpr std::pair<const char*, const char*> kNamedRows[] = {{"knee", "knee"}, {"A", "point_a"}, {"B", "point_b"}};

// summary[key]["front_row"], where the summary has one.
std::optional<int> FrontRowOf(const nlohmann::json& summary, const char* key) {
  if (!summary.contains(key) || !summary[key].is_object() || !summary[key].contains("front_row") ||
      !summary[key]["front_row"].is_number_integer())
    return std::nullopt;
  return summary[key]["front_row"].get<int>();
}

// One entry of --rows: knee, A, B (from summary.json) or a row number.
int ValidationRow(const std::string& rows, int num_rows, const std::filesystem::path& run_dir) {
  for (const auto& [name, key] : kNamedRows) {
    if (rows != name) continue;
    const auto path = run_dir / "summary.json";
    if (!std::filesystem::exists(path)) throw std::invalid_argument("--rows " + rows + ": '" + path.string() + "' does not exist");
    const std::optional<int> named = FrontRowOf(ReadJsonFile(path), key);
    if (!named)
      throw std::invalid_argument("--rows " + rows + ": " + path.string() + " has no " + key + " row (no front row flies)");
    const int row = *named;
    if (row < 0 || row >= num_rows)
      throw std::invalid_argument("--rows " + rows + ": " + path.string() + " names row " + std::to_string(row) +
                                  ", outside the front's 0.." + std::to_string(num_rows - 1));
    return row;
  }
  char* end = nullptr;
  const long v = std::strtol(rows.c_str(), &end, 10);
  if (rows.empty() || *end != '\0' || v < 0)
    throw std::invalid_argument("--rows: expected all or a comma list of knee, A, B and row numbers 0.." +
                                std::to_string(num_rows - 1) + ", got '" + rows + "'");
  if (v >= num_rows)
    throw std::invalid_argument("--rows: the front has " + std::to_string(num_rows) + " rows (0.." +
                                std::to_string(num_rows - 1) + "), row " + rows + " does not exist");
  return static_cast<int>(v);
}

}  // namespace

std::map<int, std::string> NamedRows(const std::filesystem::path& run_dir) {
  std::map<int, std::string> names;
  const auto path = run_dir / "summary.json";
  if (!std::filesystem::exists(path)) return names;
  const nlohmann::json summary = ReadJsonFile(path);
  for (const auto& [name, key] : kNamedRows) {
    const std::optional<int> row = FrontRowOf(summary, key);
    if (!row) continue;
    std::string& named = names[*row];
    named += (named.empty() ? "" : ", ") + std::string(name);
  }
  return names;
}

std::vector<int> ValidationRows(const std::string& rows, int num_rows, const std::filesystem::path& run_dir) {
  if (num_rows <= 0) throw std::invalid_argument("--rows: the run's pareto.csv has no rows");
  if (rows == "all") {
    std::vector<int> all(num_rows);
    for (int k = 0; k < num_rows; ++k) all[k] = k;
    return all;
  }
  std::vector<int> chosen;
  size_t start = 0;
  while (true) {
    const size_t comma = rows.find(',', start);
    const std::string entry = rows.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const int row = ValidationRow(entry, num_rows, run_dir);
    if (std::find(chosen.begin(), chosen.end(), row) != chosen.end())
      throw std::invalid_argument("--rows: row " + std::to_string(row) + " is named twice ('" + entry + "' in '" +
                                  rows + "')");
    chosen.push_back(row);
    if (comma == std::string::npos) return chosen;
    start = comma + 1;
  }
}

namespace {

// The run's plants and noise settings on one scenario alone, with held-out seeds.
std::shared_ptr<const tuning::PidTuningProblem> HeldOutProblem(const SimulationConfig& config,
                                                               const tuning::Scenario& scenario,
                                                               const std::string& name) {
  SimulationConfig c = config;
  c.tuning.scenarios = {scenario};
  c.tuning.scenarios.front().name = name;
  c.tuning.noise_seed = HeldOutNoiseSeed(config.tuning.noise_seed);
  return SharedTuningProblem(c);
}

std::string ScenarioName(const std::vector<tuning::Scenario>& scenarios, size_t s) {
  return scenarios[s].name.empty() ? "scenario " + std::to_string(s) : scenarios[s].name;
}

}  // namespace

ValidationResult ValidateFront(const SimulationConfig& config, const Eigen::MatrixXd& gains, const std::vector<int>& rows,
                               const std::vector<tuning::Scenario>& scenarios, int threads) {
  if (scenarios.empty()) throw std::invalid_argument("validate: no scenarios to fly");
  ValidationResult v;
  v.rows = rows;
  Eigen::MatrixXd x(gains.rows(), static_cast<Eigen::Index>(rows.size()));
  for (size_t k = 0; k < rows.size(); ++k) {
    if (rows[k] < 0 || rows[k] >= gains.cols())
      throw std::invalid_argument("--rows: row " + std::to_string(rows[k]) + " does not exist");
    x.col(static_cast<Eigen::Index>(k)) = gains.col(rows[k]);
  }
  std::vector<int> holds(rows.size(), 1);
  v.cells.resize(rows.size() * scenarios.size());
  // Every scenario's flights flown by one team of threads.
  std::vector<std::shared_ptr<const tuning::PidTuningProblem>> problems;
  std::vector<const tuning::PidTuningProblem*> flown_by;
  for (size_t s = 0; s < scenarios.size(); ++s) {
    v.scenario_names.push_back(ScenarioName(scenarios, s));
    problems.push_back(HeldOutProblem(config, scenarios[s], v.scenario_names.back()));
    flown_by.push_back(problems.back().get());
  }
  for (const auto& g : problems.front()->goals()) {
    v.goal_names.push_back(g.Name());
    v.goal_hard.push_back(g.hard);
  }
  const std::vector<std::vector<tuning::GoalEvaluation>> flown =
      tuning::PidTuningProblem::EvaluateGoalsOfEach(flown_by, x, threads);
  for (size_t s = 0; s < scenarios.size(); ++s) {
    for (size_t k = 0; k < rows.size(); ++k) {
      const tuning::GoalEvaluation& e = flown[s][k];
      ValidationCell& cell = v.cells[k * scenarios.size() + s];
      cell.row = rows[k];
      cell.scenario = static_cast<int>(s);
      cell.goal_values = e.goal_values;
      cell.diverged = e.diverged;
      cell.meets_hard_goals = problems[s]->MeetsHardGoals(e);
      cell.within_rotor_limits = !e.diverged && WorstMetrics(e.runs).within_rotor_limits.value_or(false);
      if (!cell.meets_hard_goals) holds[k] = 0;
    }
  }
  v.rows_holding_up = static_cast<int>(std::count(holds.begin(), holds.end(), 1));
  return v;
}

HoldingUp CountRowsHoldingUp(const SimulationConfig& config, const Eigen::MatrixXd& gains,
                             const std::vector<tuning::Scenario>& scenarios, int threads) {
  if (scenarios.empty()) throw std::invalid_argument("validate: no scenarios to fly");
  std::vector<Eigen::Index> holding(static_cast<size_t>(gains.cols()));
  for (Eigen::Index k = 0; k < gains.cols(); ++k) holding[static_cast<size_t>(k)] = k;
  HoldingUp counted;
  counted.columns = static_cast<int>(gains.cols());
  counted.scenarios = static_cast<int>(scenarios.size());
  for (size_t s = 0; s < scenarios.size() && !holding.empty(); ++s) {
    const auto problem = HeldOutProblem(config, scenarios[s], ScenarioName(scenarios, s));
    Eigen::MatrixXd x(gains.rows(), static_cast<Eigen::Index>(holding.size()));
    for (size_t i = 0; i < holding.size(); ++i) x.col(static_cast<Eigen::Index>(i)) = gains.col(holding[i]);
    // Each column's goals are its own (seeded per scenario and realisation,
    // never per column), so flying a subset changes none of them; only the
    // verdict is kept, so a flight ends once its miss is certain.
    const tuning::PidTuningProblem::HardGoalVerdicts flown = problem->MeetHardGoalsBatch(x, threads);
    counted.pairs_flown += static_cast<int>(holding.size());
    counted.flights_ended_early += flown.flights_ended_early;
    std::vector<Eigen::Index> still;
    for (size_t i = 0; i < holding.size(); ++i)
      if (flown.meets[i]) still.push_back(holding[i]);
    counted.missed_first.emplace_back(ScenarioName(scenarios, s), static_cast<int>(holding.size() - still.size()));
    holding.swap(still);
  }
  counted.rows = static_cast<int>(holding.size());
  return counted;
}

bool WriteValidation(const ValidationResult& v, const std::filesystem::path& out_dir, std::string* why) {
  std::vector<std::string> header = {"row", "scenario"};
  for (const auto& g : v.goal_names) header.push_back("goal_" + g);
  for (const char* c : {"diverged", "meets_hard_goals", "within_rotor_limits"}) header.push_back(c);
  CsvTable table(header);
  for (const ValidationCell& c : v.cells) {
    std::vector<std::string> cells = {std::to_string(c.row), v.scenario_names[c.scenario]};
    for (Eigen::Index i = 0; i < c.goal_values.size(); ++i) cells.push_back(ValidationNumber(c, c.goal_values[i]));
    cells.push_back(c.diverged ? "true" : "false");
    cells.push_back(c.meets_hard_goals ? "true" : "false");
    cells.push_back(c.within_rotor_limits ? "true" : "false");
    table.AddRow(cells);
  }
  table.Write(out_dir / "validation.csv");

  // The picture: front rows (y) against scenarios (x), each cell coloured by
  // its worst hard goal value (v <= 1 met; diverged drawn at the top of the scale).
  constexpr double kScaleTop = 3.0;
  constexpr size_t kLabelledRows = 20;
  std::ostringstream data;
  for (size_t k = 0; k < v.rows.size(); ++k) {
    for (size_t s = 0; s < v.scenario_names.size(); ++s) {
      const ValidationCell& c = v.cell(static_cast<int>(k), static_cast<int>(s));
      double worst = 0.0;
      for (size_t j = 0; j < v.goal_hard.size(); ++j)
        if (v.goal_hard[j]) worst = std::max(worst, c.goal_values[static_cast<Eigen::Index>(j)]);
      data << s << " " << k << " " << FormatDouble(c.diverged ? kScaleTop : std::min(worst, kScaleTop)) << " "
           << CellLabel(c.diverged, worst) << "\n";
    }
    data << "\n";
  }
  const std::filesystem::path data_file = out_dir / "validation.dat";
  ReplaceFileAtomically(data_file, data.str());
  std::ostringstream script;
  script << "set terminal pngcairo size 1000," << std::max(400, 120 + 18 * static_cast<int>(v.rows.size()))
         << " font 'sans,9'\n"
         << "set output " << GnuplotPath(out_dir / "validation.png") << "\n"
         << "set title " << GnuplotString("worst hard goal per front row and held-out scenario (v <= 1: met)") << "\n"
         << "set xlabel " << GnuplotString("held-out scenario") << "\nset ylabel " << GnuplotString("front row") << "\n"
         << "set cbrange [0:" << kScaleTop << "]\nset cblabel " << GnuplotString("worst hard goal v (3: diverged or beyond)")
         << "\n"
         << "set palette defined (0 '#1a9850', 1 '#fee08b', 1.0001 '#fdae61', 3 '#d73027')\n"
         << "set xrange [-0.5:" << v.scenario_names.size() - 0.5 << "]\nset yrange [-0.5:" << v.rows.size() - 0.5
         << "]\n";
  script << "set xtics (";
  for (size_t s = 0; s < v.scenario_names.size(); ++s)
    script << (s ? ", " : "") << GnuplotString(v.scenario_names[s]) << " " << s;
  script << ") rotate by -20\nset ytics (";
  for (size_t k = 0; k < v.rows.size(); ++k) {
    const auto named = v.row_names.find(v.rows[k]);
    const std::string tic = std::to_string(v.rows[k]) + (named != v.row_names.end() ? " (" + named->second + ")" : "");
    script << (k ? ", " : "") << GnuplotString(tic) << " " << k;
  }
  // Filled boxes, not `with image`: an image needs two rows and two columns.
  // Each cell is labelled with its value while the rows leave room for text,
  // so a miss by 31 times reads apart from one by 3 (the colours stop at 3).
  script << ")\nplot " << GnuplotPath(data_file)
         << " using 1:2:(0.48):(0.48):3 with boxxyerror fillstyle solid noborder linecolor palette notitle";
  if (v.rows.size() <= kLabelledRows) script << ", '' using 1:2:4 with labels textcolor rgb '#000000' notitle";
  script << "\n";
  return RunGnuplot(script.str(), out_dir / "validation.png", why);
}

}  // namespace sera::toolbox
