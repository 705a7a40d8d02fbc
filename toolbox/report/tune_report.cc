// The page of a `sera tune` folder: its front, every row, and each row's
// responses, re-flown here through the problem's lane batch
// (PidTuningProblem::SimulateBatch, trajectories kept) on the folder's own
// config.yaml, then downsampled.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include <omp.h>

#include "sera/models/angles.h"
#include "sera/toolbox/config/resolved_config.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/report/report_html.h"
#include "sera/toolbox/report/report_internal.h"
#include "sera/tuning/pid_gains.h"
#include "sera/tuning/plant_dynamics.h"

namespace sera::toolbox::report_detail {
namespace {

// The pareto.csv columns that must hold numbers (or be empty, where a row
// has no value: a link that never settled, a diverged row's goals).
const char* const kTuneNumericColumns[] = {
    "min_demanded_rotor_force_n", "max_demanded_rotor_force_n", "min_applied_rotor_force_n",
    "max_applied_rotor_force_n", "saturation_time_s", "min_altitude_m", "constraint_violation",
    "max_position_deviation_m", "max_attitude_deviation_deg", "max_tilt_deg", "tracking_starts_s"};

std::string TuneShellWord(const std::string& text) {
  if (!text.empty() && text.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_./-=:,+@%") ==
                           std::string::npos)
    return text;
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::vector<std::string> TuneStrings(const nlohmann::json& j, const std::string& key, const std::filesystem::path& file) {
  if (!j.contains(key) || !j[key].is_array()) throw std::invalid_argument("'" + file.string() + "': no list '" + key + "'");
  std::vector<std::string> out;
  for (const auto& v : j[key]) {
    if (!v.is_string()) throw std::invalid_argument("'" + file.string() + "': '" + key + "' holds a non-string");
    out.push_back(v.get<std::string>());
  }
  return out;
}

// Row of point A, B or the knee (summary.json's point_a, point_b, knee), -1 when none.
int TunePointRow(const nlohmann::json& summary, const char* key, int rows, const std::filesystem::path& file) {
  if (!summary.contains(key) || summary[key].is_null()) return -1;
  const auto& p = summary[key];
  if (!p.is_object() || !p.contains("front_row") || !p["front_row"].is_number_integer())
    throw std::invalid_argument("'" + file.string() + "': '" + key + "' has no integer front_row");
  const int row = p["front_row"].get<int>();
  if (row < 0 || row >= rows)
    throw std::invalid_argument("'" + file.string() + "': '" + key + "'.front_row " + std::to_string(row) +
                                " is not a row of pareto.csv (" + std::to_string(rows) + " rows)");
  return row;
}

// One row's flight downsampled into buckets of `bucket` samples: the
// position error as each bucket's largest (so a peak is never lost), z and
// the joints at the bucket's first sample, the demanded rotor forces as the
// bucket's lowest and highest of the four rotors.
nlohmann::json TuneResponse(const tuning::SimulationResult& run, int bucket, int links) {
  const tuning::Trajectory& tr = run.trajectory;
  nlohmann::json e = nlohmann::json::array(), x = e, y = e, z = e, fmin = e, fmax = e, joints = nlohmann::json::array();
  for (int j = 0; j < links; ++j) joints.push_back(nlohmann::json::array());
  const bool forces = tr.demanded_rotor_forces.rows() == tr.size() && tr.demanded_rotor_forces.cols() == 4;
  for (int k0 = 0; k0 < tr.size(); k0 += bucket) {
    const int k1 = std::min(tr.size(), k0 + bucket);
    double err = 0.0, lo = INFINITY, hi = -INFINITY;
    for (int k = k0; k < k1; ++k) {
      err = std::max(err, (tr.reference.row(k).head<3>() - tr.q.row(k).head<3>()).norm());
      if (forces) {
        lo = std::min(lo, tr.demanded_rotor_forces.row(k).minCoeff());
        hi = std::max(hi, tr.demanded_rotor_forces.row(k).maxCoeff());
      }
    }
    e.push_back(Decimate(err));
    x.push_back(Decimate(tr.q(k0, 0)));
    y.push_back(Decimate(tr.q(k0, 1)));
    z.push_back(Decimate(tr.q(k0, 2)));
    for (int j = 0; j < links; ++j) joints[j].push_back(Decimate(tr.q(k0, 6 + j) * models::kRadToDeg));
    fmin.push_back(forces ? nlohmann::json(Decimate(lo)) : nlohmann::json(nullptr));
    fmax.push_back(forces ? nlohmann::json(Decimate(hi)) : nlohmann::json(nullptr));
  }
  return {{"e", e}, {"x", x}, {"y", y}, {"z", z}, {"j", joints}, {"fmin", fmin}, {"fmax", fmax}, {"status", tuning::ToString(run.status)}};
}

}  // namespace

RunReport TuneReport(const std::filesystem::path& dir, const RunReportSettings& settings, std::ostream& warnings,
                     const std::string& context) {
  const auto summary_path = dir / "summary.json", pareto_path = dir / "pareto.csv", config_path = dir / "config.yaml";
  const nlohmann::json summary = ReadRequiredJson(summary_path);
  if (!summary.is_object()) throw std::invalid_argument("'" + summary_path.string() + "': expected a JSON object");
  for (const auto& p : {pareto_path, config_path})
    if (!std::filesystem::exists(p)) throw std::invalid_argument("'" + p.string() + "' does not exist");
  // A changed config.yaml or pareto.csv would make the page describe gains
  // that were not tuned (or re-fly another problem).
  CheckRunFolderDigests(dir, settings.accept_modified, "--accept-modified", warnings);
  const std::string config_yaml = ReadInputFile(config_path, "");
  const SimulationConfig config = LoadResolvedConfig(config_path.string());
  const tuning::PidTuningProblem problem = MakeTuningProblem(config);
  const int links = config.plant.num_links();
  const std::vector<std::string> gain_names = tuning::PidGains::GainNames(links);

  const std::vector<std::string> objectives = TuneStrings(summary, "objectives", summary_path);
  if (!summary.contains("goals") || !summary["goals"].is_array())
    throw std::invalid_argument("'" + summary_path.string() + "': no list 'goals'");
  nlohmann::json goals = nlohmann::json::array();
  std::vector<std::string> goal_names;
  for (const auto& g : summary["goals"]) {
    if (!g.is_object() || !g.contains("name") || !g["name"].is_string() || !g.contains("hard") || !g["hard"].is_boolean())
      throw std::invalid_argument("'" + summary_path.string() + "': a goal without a name or hard flag");
    goals.push_back({{"name", g["name"]}, {"hard", g["hard"]}});
    goal_names.push_back(g["name"].get<std::string>());
  }

  std::vector<std::string> required = gain_names;
  required.insert(required.end(), goal_names.begin(), goal_names.end());
  for (const char* c : {"status", "hard_goals_missed"}) required.push_back(c);
  const FrontTable front = ReadCheckedCsv(pareto_path, required);
  CheckNumbers(front, gain_names, false);
  CheckNumbers(front, goal_names, true);
  CheckNumbers(front, std::vector<std::string>(std::begin(kTuneNumericColumns), std::end(kTuneNumericColumns)), true);
  for (int r = 0; r < front.num_rows(); ++r) {
    const std::string& status = front.Cell(r, "status");
    if (status != "completed" && status != "diverged")
      throw std::invalid_argument("'" + pareto_path.string() + "': line " + std::to_string(r + 2) +
                                  ", column 'status': expected completed or diverged, got '" + status + "'");
  }
  if (front.num_rows() == 0) throw std::invalid_argument("'" + pareto_path.string() + "': no rows");
  const Eigen::MatrixXd gains = front.Gains(links);

  // Re-fly every row on every plant, trajectories kept.
  const int threads = settings.threads > 0 ? settings.threads : omp_get_max_threads();
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<tuning::SimulationResult> runs = problem.SimulateBatch(gains, threads, true);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int plants = problem.num_plants();

  int longest = 0;
  for (const auto& r : runs) longest = std::max(longest, r.trajectory.size());
  const int bucket = std::max(1, (longest + settings.max_samples - 1) / settings.max_samples);
  nlohmann::json rows = nlohmann::json::array();
  double max_difference = 0.0;
  int meeting = 0;
  const tuning::SimulationResult* reference_run = nullptr;
  for (int k = 0; k < front.num_rows(); ++k) {
    std::vector<tuning::SimulationResult> mine(runs.begin() + k * plants, runs.begin() + (k + 1) * plants);
    const tuning::GoalEvaluation e = problem.Combine(mine);
    const int shown = e.worst_plant;
    nlohmann::json row = TuneResponse(runs[k * plants + shown], bucket, links);
    // Of a robust tuning's plants, the one that diverged first, else the first.
    row["plant"] = "plant " + problem.plant(shown).name +
                   (plants == 1 ? std::string()
                    : e.diverged ? " (the first of its " + std::to_string(plants) + " plants to diverge)"
                                 : " (the first of " + std::to_string(plants) + " plants; the others are not drawn)");
    rows.push_back(row);
    if (!reference_run || runs[k * plants].trajectory.size() > reference_run->trajectory.size()) reference_run = &runs[k * plants];
    if (front.Cell(k, "status") == "completed" && front.Cell(k, "hard_goals_missed").empty()) ++meeting;
    if (!e.diverged)
      for (size_t i = 0; i < problem.objective_goals().size(); ++i) {
        const auto stored = front.Number(k, problem.goals()[problem.objective_goals()[i]].Name());
        if (!stored) continue;
        const double v = e.goal_values[problem.objective_goals()[i]];
        max_difference = std::max(max_difference, std::abs(v - *stored) / std::max(1.0, std::abs(*stored)));
      }
  }
  // The references (the same scenario for every row) at the bucket starts.
  nlohmann::json t = nlohmann::json::array(), xr = t, yr = t, zr = t, jr = nlohmann::json::array();
  for (int j = 0; j < links; ++j) jr.push_back(nlohmann::json::array());
  if (reference_run)
    for (int k = 0; k < reference_run->trajectory.size(); k += bucket) {
      const auto& tr = reference_run->trajectory;
      t.push_back(Decimate(tr.t[k]));
      xr.push_back(Decimate(tr.reference(k, 0)));
      yr.push_back(Decimate(tr.reference(k, 1)));
      zr.push_back(Decimate(tr.reference(k, 2)));
      for (int j = 0; j < links; ++j) jr[j].push_back(Decimate(tr.reference(k, 6 + j) * models::kRadToDeg));
    }

  RunReport report;
  report.kind = "tune";
  report.reflight = {front.num_rows(), front.num_rows() * plants, problem.LanesPerThread(front.num_rows() * plants, threads),
                     threads, wall, max_difference};
  const double sample_s = problem.goal_context().sample_time_s;
  std::ostringstream cost;
  cost << "Every row's responses were re-flown when this report was written: " << front.num_rows() << " rows x " << plants
       << " plant(s) = " << front.num_rows() * plants << " flights through the tuner's lane batch "
       << "(PidTuningProblem::SimulateBatch, " << report.reflight.lanes << " SIMD lanes per thread, " << threads
       << " thread(s)) in " << FormatDouble(std::round(wall * 1000.0) / 1000.0) << " s on the folder's own config.yaml. "
       << "Largest difference of a re-flown objective from pareto.csv: " << max_difference
       << (max_difference == 0.0 ? " (the flights reproduce the tune exactly)" : " (relative)") << ". "
       << "The curves keep one point per " << bucket << " control sample(s) (" << bucket * sample_s
       << " s): the position error as the largest in each, the rotor forces as the envelope (lowest and highest of the four "
          "rotors) in each, the path, z and the joints at the first sample of each; values to 4 significant digits.";

  nlohmann::json manual = nlohmann::json::array();
  for (const char* name : {"manual_set4", "manual_set3", "manual_set2", "manual_set1"}) {
    if (!summary.contains(name) || !summary[name].is_object()) continue;
    const auto& m = summary[name];
    nlohmann::json misses = nlohmann::json::array();
    if (m.contains("hard_goals_missed") && m["hard_goals_missed"].is_array())
      for (const auto& x : m["hard_goals_missed"])
        if (x.is_string()) misses.push_back(x);
    manual.push_back({{"name", m.value("name", std::string(name).substr(7))},
                      {"flies", m.value("flies", false)},
                      {"goals", m.contains("goals") && m["goals"].is_object() ? m["goals"] : nlohmann::json::object()},
                      {"hard_goals_missed", misses}});
  }

  nlohmann::json T;
  T["columns"] = front.header;
  T["rows"] = front.rows;
  T["gain_columns"] = gain_names;
  T["objectives"] = objectives;
  T["goals"] = goals;
  T["meeting"] = meeting;
  T["points"] = nlohmann::json::object();
  const int a = TunePointRow(summary, "point_a", front.num_rows(), summary_path);
  const int b = TunePointRow(summary, "point_b", front.num_rows(), summary_path);
  const int knee = TunePointRow(summary, "knee", front.num_rows(), summary_path);
  if (a >= 0) T["points"]["A"] = a;
  if (b >= 0) T["points"]["B"] = b;
  if (knee >= 0) T["points"]["knee"] = knee;
  T["manual"] = manual;
  const models::RotorBand band = tuning::AirframeRotorBand(config.plant, config.plant_options);
  T["rotor_band"] = band.max_n > band.min_n ? nlohmann::json::array({band.min_n, band.max_n}) : nlohmann::json(nullptr);
  T["responses"] = {{"t", t}, {"ref", {{"x", xr}, {"y", yr}, {"z", zr}, {"j", jr}}}, {"rows", rows}, {"bucket_s", bucket * sample_s},
                    {"tracking_threshold_m", problem.goal_context().tracking_threshold_m}, {"cost", cost.str()}};
  // Margins and validations of this folder, where sera analyze or validate wrote them here.
  if (std::filesystem::exists(dir / "analysis.json")) T["analysis"] = ReadAnalysisJson(dir / "analysis.json");
  if (std::filesystem::exists(dir / "validation.csv")) T["validation"] = CsvJson(ReadValidationCsv(dir / "validation.csv"));

  nlohmann::json data;
  data["kind"] = "tune";
  const std::string title = "sera tune: " + (context.empty() ? dir.filename().string() : context);
  data["meta"] = Meta(dir, title, "tune", settings);
  data["meta"]["seed"] = summary.contains("seed") ? summary["seed"] : nlohmann::json(config.tuning.nsga2.seed);
  data["meta"]["config_yaml"] = config_yaml;
  data["meta"]["rerun"] = "sera tune --config " + TuneShellWord(config_path.string()) +
                          " --out NEW_FOLDER   (config.yaml holds every setting, the seed included)";
  std::ostringstream what;
  what << "NSGA-II " << summary.value("generations_completed", 0) << " generations, " << summary.value("evaluations", 0)
       << " evaluations, termination " << summary.value("termination", std::string("?")) << "; configuration: "
       << summary.value("config", std::string("?")) << "; objectives " ;
  for (size_t i = 0; i < objectives.size(); ++i) what << (i ? ", " : "") << objectives[i];
  what << "; hypervolume " << summary.value("hypervolume", 0.0) << ".";
  data["meta"]["notes"].push_back(what.str());
  data["meta"]["notes"].push_back("summary.json does not record which sera version ran the tune; the version above is the report's.");
  if (summary.contains("warnings") && summary["warnings"].is_array())
    for (const auto& w : summary["warnings"])
      if (w.is_string()) data["meta"]["notes"].push_back("warning: " + w.get<std::string>());
  data["tune"] = T;
  nlohmann::json images = nlohmann::json::object();
  for (const char* png : {"pareto.png", "responses.png", "analysis.png"}) AddImage(images, dir / png, warnings);
  if (!images.empty()) data["images"] = images;
  report.html = ReportPageHtml(title, data);
  return report;
}

}  // namespace sera::toolbox::report_detail
