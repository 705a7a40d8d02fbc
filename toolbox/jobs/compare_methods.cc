#include "sera/toolbox/jobs/compare_methods.h"

#include <chrono>
#include <stdexcept>

#include "sera/solvers/indicators.h"
#include "sera/solvers/nsga2.h"
#include "sera/toolbox/jobs/nsga2_run.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/solver_json.h"
#include "sera/tuning/mpc_controller.h"
#include "sera/tuning/pid_tuning_problem.h"

namespace sera::toolbox {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

tuning::PidTuningProblem MakeProblem(const SimulationConfig& c) {
  tuning::PidTuningOptions options;
  options.objectives = tuning::ParseObjectives("g1,g2");
  options.lower_bounds = c.tuning.gain_lower_bounds;
  options.upper_bounds = c.tuning.gain_upper_bounds;
  return tuning::PidTuningProblem(c.MakeSimulator(), c.nominal_model, c.controller_options, options);
}

nlohmann::json GainsJson(const Eigen::VectorXd& gains, int num_links) {
  nlohmann::json j;
  const auto names = tuning::PidGains::GainNames(num_links);
  for (size_t i = 0; i < names.size(); ++i) j[names[i]] = gains[i];
  return j;
}

MethodOutcome FlyGains(const std::string& name, const Eigen::VectorXd& gains, const CompareContext& c) {
  MethodOutcome o;
  o.name = name;
  auto controller = c.config.MakeController(tuning::PidGains::FromVector(gains));
  o.result = c.config.MakeSimulator().Run(*controller);
  o.details["gains"] = GainsJson(gains, c.config.plant.num_links());
  return o;
}

// The knee of a `sera tune` folder's summary.json.
Eigen::VectorXd KneeFromFolder(const std::string& dir, int num_links, nlohmann::json* summary) {
  const std::filesystem::path path = std::filesystem::path(dir) / "summary.json";
  if (!std::filesystem::exists(path))
    throw std::invalid_argument("--front: '" + path.string() + "' does not exist (expected a sera tune output folder)");
  *summary = nlohmann::json::parse(ReadWholeFile(path), nullptr, false);
  if (summary->is_discarded() || !summary->is_object())
    throw std::invalid_argument("--front: '" + path.string() + "' is not a JSON object (damaged?)");
  const nlohmann::json& knee = summary->contains("knee") ? (*summary)["knee"] : nlohmann::json();
  if (knee.is_null())
    throw std::invalid_argument("--front: " + path.string() +
                                " has no knee (its \"knee\" is null or missing: no row of that run's front flies), so "
                                "there is nothing to compare; tune again (more generations, a warm start) or drop --front");
  if (!knee.is_object() || !knee.contains("gains") || !knee["gains"].is_object())
    throw std::invalid_argument("--front: " + path.string() + ": \"knee\" has no \"gains\" object (damaged?)");
  const auto names = tuning::PidGains::GainNames(num_links);
  Eigen::VectorXd gains(names.size());
  for (size_t i = 0; i < names.size(); ++i) {
    if (!knee["gains"].contains(names[i]))
      throw std::invalid_argument("--front: " + path.string() + " has no knee gain '" + names[i] +
                                  "' (was it tuned for another arm?)");
    if (!knee["gains"][names[i]].is_number())
      throw std::invalid_argument("--front: " + path.string() + ": knee gain '" + names[i] + "' is not a number");
    gains[i] = knee["gains"][names[i]].get<double>();
  }
  return gains;
}

// (G1, G2) of every row of a `sera tune` folder's pareto.csv.
Eigen::MatrixXd FrontFromFolder(const std::string& dir) {
  const std::filesystem::path path = std::filesystem::path(dir) / "pareto.csv";
  if (!std::filesystem::exists(path)) return Eigen::MatrixXd(2, 0);
  const CsvData csv = ParseCsv(ReadWholeFile(path), path.string());
  std::size_t g1 = csv.header.size(), g2 = csv.header.size();
  for (std::size_t k = 0; k < csv.header.size(); ++k) {
    if (csv.header[k] == "g1") g1 = k;
    if (csv.header[k] == "g2") g2 = k;
  }
  if (g1 == csv.header.size() || g2 == csv.header.size())
    throw std::invalid_argument("--front: " + path.string() + " has no g1 and g2 columns");
  Eigen::MatrixXd f(2, static_cast<Eigen::Index>(csv.rows.size()));
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const auto a = ParseCsvNumber(csv.rows[r][g1]), b = ParseCsvNumber(csv.rows[r][g2]);
    if (!a || !b) throw std::invalid_argument("--front: " + path.string() + ":" + std::to_string(csv.row_lines[r]) +
                                              ": g1 or g2 is not a number");
    f(0, static_cast<Eigen::Index>(r)) = *a;
    f(1, static_cast<Eigen::Index>(r)) = *b;
  }
  return f;
}

// The run's summary; its errors name the method.
solvers::Summary SolveOrSay(const std::string& method, Nsga2Run& run, const solvers::Problem& problem) {
  try {
    return run.Solve(problem);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(method + ": " + e.what());
  }
}

MethodOutcome RunNsga2(const CompareContext& c) {
  const int n = c.config.plant.num_links();
  if (!c.front_dir.empty()) {
    nlohmann::json summary;
    MethodOutcome o = FlyGains("nsga2", KneeFromFolder(c.front_dir, n, &summary), c);
    o.simulations_spent = summary.value("evaluations", 0);
    o.seconds_spent = summary.value("total_wall_time_s", 0.0);
    o.details["source"] = c.front_dir;
    o.front = FrontFromFolder(c.front_dir);
    return o;
  }
  const auto start = Clock::now();
  const tuning::PidTuningProblem problem = MakeProblem(c.config);
  // The tuning: section's NSGA-II settings, whole (no hand copy to lose a field).
  Nsga2RunSpec spec;  // no checkpoint, no folder of its own: compare writes the outcome
  spec.options = c.config.tuning.nsga2;
  spec.options.num_threads = c.threads;
  Nsga2Run run(std::move(spec));
  const solvers::Summary summary = SolveOrSay("nsga2", run, problem);
  const solvers::Nsga2Options& options = run.options();
  Eigen::MatrixXd f(2, summary.solutions.size());
  for (size_t k = 0; k < summary.solutions.size(); ++k) f.col(k) = summary.solutions[k].f;
  const int knee = f.cols() >= 2 ? solvers::KneePointIndex(f) : 0;
  MethodOutcome o = FlyGains("nsga2", summary.solutions[knee].x, c);
  o.simulations_spent = summary.evaluations;
  o.seconds_spent = Since(start);
  o.details["source"] = "fresh run";
  o.front = f;
  o.details["settings"] = Nsga2OptionsJson(options);
  return o;
}

MethodOutcome RunMpc(const CompareContext& c) {
  MethodOutcome o;
  o.name = "mpc";
  const auto start = Clock::now();
  tuning::MpcOptions options;
  tuning::MpcController mpc(c.config.nominal_model, c.config.scenario, c.config.plant_options.rotor_limits, options);
  o.result = c.config.MakeSimulator().Run(mpc);
  o.seconds_spent = Since(start);
  const auto& stats = mpc.statistics();
  const double sample_time_s = c.config.scenario.sample_time_s;
  o.mpc_solve_ms = SolveTimes{1e3 * stats.Median(), 1e3 * stats.Percentile(0.95), 1e3 * stats.Max(),
                              1e3 * sample_time_s, static_cast<int>(stats.solve_time_s.size()),
                              stats.SolvesOver(sample_time_s)};
  const tuning::MpcWeights& w = options.weights;
  o.details["horizons"] = {{"prediction", options.prediction_horizon}, {"control", options.control_horizon}};
  o.details["weights"] = {{"position", w.position}, {"tilt", w.tilt}, {"yaw", w.yaw}, {"joint", w.joint},
                          {"velocity", w.velocity}, {"rate", w.rate}, {"rotor_force_change", w.rotor_force_change},
                          {"joint_torque_change", w.joint_torque_change}};
  o.details["terminal_cost"] = options.terminal_cost ? "discrete Riccati (LQR cost-to-go)" : "none";
  o.details["joint_torque_limit_nm"] = options.joint_torque_limit_nm;
  o.details["failed_samples"] = stats.failed_samples;
  o.details["failure_action"] = stats.failure_action;
  o.details["terminal_cost_failures"] = stats.terminal_cost_failures;
  o.details["solve_time_ms"] = {{"median", o.mpc_solve_ms->median}, {"p95", o.mpc_solve_ms->p95},
                                {"max", o.mpc_solve_ms->max}};
  // Measured on this machine, under its load: a solve slower than the
  // sample time would not be done before the next sample on a vehicle.
  o.details["real_time"] = {{"sample_time_ms", o.mpc_solve_ms->sample_time_ms},
                            {"solves", o.mpc_solve_ms->solves},
                            {"solves_over_sample_time", o.mpc_solve_ms->over_sample_time},
                            {"real_time", o.mpc_solve_ms->over_sample_time == 0}};
  return o;
}

}  // namespace

void ValidateMethodName(const std::string& name) {
  for (const auto& set : tuning::PidGains::BuiltInNames())
    if (name == set) return;
  if (name == "nsga2" || name == "mpc" || name == "nlopt" || name == "ipopt") return;
  throw std::invalid_argument("--methods: unknown method '" + name + "', expected set1..set6, nsga2, nlopt, ipopt or mpc");
}

MethodOutcome RunMethod(const std::string& name, const CompareContext& c) {
  for (const auto& set : tuning::PidGains::BuiltInNames()) {
    if (name == set) return FlyGains(name, tuning::PidGains::Named(set, c.config.plant.num_links()).ToVector(), c);
  }
  if (name == "nsga2") return RunNsga2(c);
  if (name == "mpc") return RunMpc(c);
  return RunGradientTuner(name, c);
}

}  // namespace sera::toolbox
