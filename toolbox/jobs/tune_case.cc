#include "sera/toolbox/jobs/tune_case.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "sera/solvers/indicators.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/checkpoint.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/front_table.h"
#include "sera/toolbox/config/resolved_config.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/config/tuning_fingerprint.h"
#include "sera/toolbox/io/simulation_report.h"
#include "sera/toolbox/io/solver_json.h"
#include "sera/toolbox/io/tuning_plots.h"

namespace sera::toolbox {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string Cell(const std::optional<double>& v) { return v ? FormatDouble(*v) : std::string(""); }

bool IsGoal(const tuning::PidTuningProblem& p, tuning::GoalType type) {
  for (const auto& g : p.goals())
    if (g.type == type && g.limit == 1.0) return true;
  return false;
}

// Goals in column order: objectives first, then hard goals.
std::vector<int> GoalOrder(const tuning::PidTuningProblem& p) {
  std::vector<int> order = p.objective_goals();
  order.insert(order.end(), p.constraint_goals().begin(), p.constraint_goals().end());
  return order;
}

std::string Unit(tuning::GoalType type) {
  using tuning::GoalType;
  switch (type) {
    case GoalType::kOvershoot:
    case GoalType::kMaxTilt: return "rad";
    case GoalType::kSettlingTime:
    case GoalType::kTrackingStart: return "s";
    case GoalType::kMaxPositionDeviation: return "m";
    case GoalType::kRotorForces: return "N";
    default: return "1";
  }
}

nlohmann::json GoalsJson(const tuning::PidTuningProblem& p) {
  nlohmann::json goals = nlohmann::json::array();
  for (int i : GoalOrder(p)) {
    const auto& g = p.goals()[i];
    nlohmann::json j = {{"name", g.Name()}, {"type", tuning::ToString(g.type)}, {"hard", g.hard}};
    if (g.type == tuning::GoalType::kRotorForces) {
      j["min_n"] = g.min_n;
      j["max_n"] = g.max_n;
    } else {
      j["limit"] = g.limit;
      j["limit_unit"] = Unit(g.type);
    }
    if (g.link > 0) j["link"] = g.link;
    goals.push_back(j);
  }
  return goals;
}

nlohmann::json ScoredJson(const tuning::PidTuningProblem& p, const ScoredGains& s, int row) {
  nlohmann::json gains, objectives, goals;
  const auto names = tuning::PidGains::GainNames(p.simulator().plant().num_links());
  for (size_t i = 0; i < names.size(); ++i) gains[names[i]] = s.gains[i];
  for (size_t i = 0; i < p.objective_goals().size(); ++i)
    objectives[p.goals()[p.objective_goals()[i]].Name()] =
        s.flies() ? nlohmann::json(s.objectives[i]) : nlohmann::json(nullptr);
  for (int i : GoalOrder(p))
    goals[p.goals()[i].Name()] = s.flies() ? nlohmann::json(s.evaluation.goal_values[i]) : nlohmann::json(nullptr);
  nlohmann::json j = {{"name", s.name}, {"gains", gains}, {"objectives", objectives}, {"goals", goals},
                      {"flies", s.flies()}, {"meets_hard_goals", s.meets_hard_goals()},
                      {"constraint_violation", s.constraint_violation}};
  if (row >= 0) j["front_row"] = row;
  j["hard_goals_missed"] = HardGoalMisses(p, s);
  j["feasibility"] = FeasibilityJson(WorstMetrics(s.evaluation.runs));
  j["metrics"] = MetricsJson(s.evaluation.runs[s.evaluation.worst_plant]);
  if (p.num_plants() > 1) {
    nlohmann::json per = nlohmann::json::array();
    for (int k = 0; k < p.num_plants(); ++k)
      per.push_back({{"plant", p.plant(k).name}, {"metrics", MetricsJson(s.evaluation.runs[k])}});
    j["per_plant"] = per;
  }
  return j;
}

// Hypervolume reference: 10x the objectives of the first reference set that
// flies, known before the run, so every generation is measured against one point.
Eigen::VectorXd ReferencePoint(const tuning::PidTuningProblem& p, const SimulationConfig& c, std::string* source) {
  const int n = c.plant.num_links();
  for (const std::string& name : c.tuning.reference_gains) {
    const Eigen::VectorXd gains = name == "config" ? c.gains.ToVector() : tuning::PidGains::Named(name, n).ToVector();
    const ScoredGains s = ScoreGains(p, name, gains);
    if (!s.flies()) continue;
    Eigen::VectorXd r = 10.0 * s.objectives;
    for (int i = 0; i < r.size(); ++i) r[i] = std::max(r[i], 1e-6);
    *source = name == "config" ? "config (" + c.gains_name + ")" : name;
    return r;
  }
  *source = "none: no reference gain set flies this case";
  return {};
}

// The fallback when no reference set flies: 10 x the component-wise largest
// objective of the final front's flying rows (empty when none flies).
Eigen::VectorXd FallbackReferencePoint(const std::vector<ScoredGains>& front) {
  Eigen::VectorXd r;
  for (const ScoredGains& s : front) {
    if (!s.flies()) continue;
    r = r.size() ? Eigen::VectorXd(r.cwiseMax(s.objectives)) : s.objectives;
  }
  if (r.size()) r = (10.0 * r).cwiseMax(1e-6);
  return r;
}

// Hypervolume of the flying rows against the reference (0 when either is missing).
double FrontHypervolume(const std::vector<ScoredGains>& front, const Eigen::VectorXd& reference) {
  if (reference.size() == 0) return 0.0;
  std::vector<int> flying;
  for (size_t k = 0; k < front.size(); ++k)
    if (front[k].flies()) flying.push_back(static_cast<int>(k));
  if (flying.empty()) return 0.0;
  Eigen::MatrixXd f(reference.size(), flying.size());
  for (size_t k = 0; k < flying.size(); ++k) f.col(k) = front[flying[k]].objectives;
  return solvers::Hypervolume(f, reference);
}

// Indices of the rows A, B and the knee are chosen among.
std::vector<int> Candidates(const std::vector<ScoredGains>& front, bool* feasible) {
  std::vector<int> rows;
  for (size_t k = 0; k < front.size(); ++k)
    if (front[k].meets_hard_goals()) rows.push_back(static_cast<int>(k));
  *feasible = !rows.empty();
  if (rows.empty())
    for (size_t k = 0; k < front.size(); ++k)
      if (front[k].flies()) rows.push_back(static_cast<int>(k));
  return rows;
}

}  // namespace

// The feasibility figures' worst case over two plants' runs.
void AccumulateWorstFeasibility(tuning::Metrics& w, const tuning::Metrics& m) {
  auto lower = [](std::optional<double>& a, const std::optional<double>& b) {
    a = (a && b) ? std::optional<double>(std::min(*a, *b)) : std::nullopt;
  };
  auto upper = [](std::optional<double>& a, const std::optional<double>& b) {
    a = (a && b) ? std::optional<double>(std::max(*a, *b)) : std::nullopt;
  };
  lower(w.min_applied_rotor_force_n, m.min_applied_rotor_force_n);
  upper(w.max_applied_rotor_force_n, m.max_applied_rotor_force_n);
  lower(w.min_altitude_m, m.min_altitude_m);
  w.saturation_time_s = std::max(w.saturation_time_s, m.saturation_time_s);
  if (w.within_rotor_limits && m.within_rotor_limits) *w.within_rotor_limits = *w.within_rotor_limits && *m.within_rotor_limits;
  else w.within_rotor_limits.reset();
  for (size_t i = 0; i < w.peak_joint_torque_nm.size() && i < m.peak_joint_torque_nm.size(); ++i)
    w.peak_joint_torque_nm[i] = std::max(w.peak_joint_torque_nm[i], m.peak_joint_torque_nm[i]);
}

std::vector<std::string> HardGoalMisses(const tuning::PidTuningProblem& p, const ScoredGains& s) {
  std::vector<std::string> misses;
  const auto& runs = s.evaluation.runs;
  if (s.evaluation.diverged) {
    const auto& r = runs[s.evaluation.worst_plant];
    std::ostringstream out;
    out.precision(3);
    out << "diverged at " << r.diverged_at_s.value_or(0.0) << " s (" << r.divergence_reason << ")";
    if (runs.size() > 1) out << " on " << p.plant(s.evaluation.worst_plant).name;
    return {out.str()};
  }
  for (int goal : p.constraint_goals()) {
    // Described on the plant where the goal is worst.
    int worst = 0;
    double value = -INFINITY;
    for (size_t r = 0; r < runs.size(); ++r) {
      const double v = tuning::GoalValue(p.goals()[goal], runs[r].metrics, p.goal_context());
      if (v > value) value = v, worst = static_cast<int>(r);
    }
    std::string miss = tuning::DescribeMiss(p.goals()[goal], runs[worst].metrics, p.goal_context());
    if (miss.empty()) continue;
    if (runs.size() > 1) miss += " on " + p.plant(worst).name;
    misses.push_back(miss);
  }
  return misses;
}

std::string IdealisedRotorWarning(const tuning::PidTuningProblem& p, const ScoredGains& s, const std::string& label) {
  const tuning::ClosedLoopSimulator& sim = p.simulator();
  if (sim.plant_options().rotor_limits.enabled || !s.flies()) return "";
  const models::RotorBand band = tuning::AirframeRotorBand(sim.plant(), sim.plant_options());
  const std::string violation = RotorBandViolation(WorstMetrics(s.evaluation.runs), band.min_n, band.max_n);
  if (violation.empty()) return "";
  return label + " " + violation + ": the plant's rotors are idealised (plant.rotor_force_limits.enabled: false), "
         "a real airframe cannot fly these gains";
}

std::vector<std::pair<std::string, int>> BindingGoals(const tuning::PidTuningProblem& p,
                                                      const std::vector<ScoredGains>& rows) {
  std::vector<std::pair<std::string, int>> binding;
  for (int goal : p.constraint_goals()) {
    int missed = 0;
    for (const ScoredGains& s : rows)
      if (s.flies() && s.evaluation.goal_values[goal] > 1.0) ++missed;
    if (missed > 0) binding.push_back({p.goals()[goal].Name(), missed});
  }
  std::stable_sort(binding.begin(), binding.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  return binding;
}

std::string HardGoalsMissed(const tuning::PidTuningProblem& p, const ScoredGains& s, const std::string& separator) {
  std::string text;
  for (const std::string& m : HardGoalMisses(p, s)) text += (text.empty() ? "" : separator) + m;
  return text;
}

tuning::Metrics WorstMetrics(const std::vector<tuning::SimulationResult>& runs) {
  tuning::Metrics w = runs.front().metrics;
  auto worst = [](std::optional<double>& a, const std::optional<double>& b) {
    a = (a && b) ? std::optional<double>(std::max(*a, *b)) : std::nullopt;
  };
  for (size_t r = 1; r < runs.size(); ++r) {
    const tuning::Metrics& m = runs[r].metrics;
    for (size_t i = 0; i < w.overshoot_deg.size(); ++i) {
      w.overshoot_deg[i] = std::max(w.overshoot_deg[i], m.overshoot_deg[i]);
      worst(w.settling_time_s[i], m.settling_time_s[i]);
    }
    worst(w.tracking_starts_s, m.tracking_starts_s);
    worst(w.max_position_deviation_m, m.max_position_deviation_m);
    worst(w.max_attitude_deviation_deg, m.max_attitude_deviation_deg);
    w.g1 = std::max(w.g1, m.g1);
    w.g2 = std::max(w.g2, m.g2);
    w.max_tilt_rad = std::max(w.max_tilt_rad, m.max_tilt_rad);
    if (w.min_demanded_rotor_force_n && m.min_demanded_rotor_force_n)
      w.min_demanded_rotor_force_n = std::min(*w.min_demanded_rotor_force_n, *m.min_demanded_rotor_force_n);
    if (w.max_demanded_rotor_force_n && m.max_demanded_rotor_force_n)
      w.max_demanded_rotor_force_n = std::max(*w.max_demanded_rotor_force_n, *m.max_demanded_rotor_force_n);
    AccumulateWorstFeasibility(w, m);
  }
  return w;
}

ScoredGains ScoreGains(const tuning::PidTuningProblem& p, const std::string& name, const Eigen::VectorXd& gains) {
  return Scored(p, name, gains, p.EvaluateGoals(gains));
}

ScoredGains Scored(const tuning::PidTuningProblem& p, const std::string& name, const Eigen::VectorXd& gains,
                   tuning::GoalEvaluation evaluation) {
  ScoredGains s;
  s.name = name;
  s.gains = gains;
  s.evaluation = std::move(evaluation);
  s.objectives.resize(p.NumObjectives());
  s.constraints.resize(p.NumInequalityConstraints());
  p.Score(s.evaluation, s.objectives, s.constraints);
  s.constraint_violation = solvers::ConstraintViolation(s.constraints);
  return s;
}

std::vector<std::string> ParetoColumns(const tuning::PidTuningProblem& p) {
  const int n = p.simulator().plant().num_links();
  std::vector<std::string> h = tuning::PidGains::GainNames(n);
  for (int i : GoalOrder(p)) h.push_back(p.goals()[i].Name());
  for (auto [type, name] : {std::pair{tuning::GoalType::kTracking, "tracking"}, {tuning::GoalType::kSmoothness, "smoothness"},
                            {tuning::GoalType::kG1, "g1"}, {tuning::GoalType::kG2, "g2"}})
    if (!IsGoal(p, type)) h.push_back(name);
  for (int i = 1; i <= n; ++i) h.push_back("overshoot" + std::to_string(i) + "_deg");
  for (int i = 1; i <= n; ++i) h.push_back("settling" + std::to_string(i) + "_s");
  for (const char* c : {"tracking_starts_s", "max_position_deviation_m", "max_attitude_deviation_deg", "max_tilt_deg",
                        "min_demanded_rotor_force_n", "max_demanded_rotor_force_n", "min_applied_rotor_force_n",
                        "max_applied_rotor_force_n", "saturation_time_s", "within_rotor_limits"})
    h.push_back(c);
  for (int i = 1; i <= n; ++i) h.push_back("peak_torque" + std::to_string(i) + "_nm");
  for (const char* c : {"min_altitude_m", "status", "constraint_violation", "hard_goals_missed"}) h.push_back(c);
  return h;
}

std::vector<std::string> ParetoRow(const tuning::PidTuningProblem& p, const ScoredGains& s) {
  std::vector<std::string> cells;
  for (int i = 0; i < s.gains.size(); ++i) cells.push_back(FormatDouble(s.gains[i]));
  // A diverged row has no goal values: its partial metrics would score it best.
  for (int i : GoalOrder(p)) cells.push_back(s.flies() ? FormatDouble(s.evaluation.goal_values[i]) : "");
  const tuning::Metrics m = WorstMetrics(s.evaluation.runs);
  const auto& ctx = p.goal_context();
  const std::pair<tuning::GoalType, double> raw[] = {
      {tuning::GoalType::kTracking, tuning::TrackingValue(m, ctx.scales)},
      {tuning::GoalType::kSmoothness, tuning::SmoothnessValue(m, ctx.scales, ctx.sample_time_s)},
      {tuning::GoalType::kG1, m.g1},
      {tuning::GoalType::kG2, m.g2}};
  for (const auto& [type, value] : raw)
    if (!IsGoal(p, type)) cells.push_back(s.flies() ? FormatDouble(value) : "");
  for (double v : m.overshoot_deg) cells.push_back(FormatDouble(v));
  for (const auto& v : m.settling_time_s) cells.push_back(Cell(v));
  cells.push_back(Cell(m.tracking_starts_s));
  cells.push_back(Cell(m.max_position_deviation_m));
  cells.push_back(Cell(m.max_attitude_deviation_deg));
  cells.push_back(FormatDouble(m.max_tilt_rad * kRadToDeg));
  cells.push_back(Cell(m.min_demanded_rotor_force_n));
  cells.push_back(Cell(m.max_demanded_rotor_force_n));
  cells.push_back(Cell(m.min_applied_rotor_force_n));
  cells.push_back(Cell(m.max_applied_rotor_force_n));
  cells.push_back(FormatDouble(m.saturation_time_s));
  cells.push_back(m.within_rotor_limits ? (*m.within_rotor_limits ? "true" : "false") : "");
  for (double v : m.peak_joint_torque_nm) cells.push_back(FormatDouble(v));
  cells.push_back(Cell(m.min_altitude_m));
  cells.push_back(s.flies() ? "completed" : "diverged");
  cells.push_back(FormatDouble(s.constraint_violation));
  cells.push_back(HardGoalsMissed(p, s, "; "));
  return cells;
}

Eigen::MatrixXd InitialPopulation(const SimulationConfig& config) {
  const std::string& spec = config.tuning.initial_population;
  const int n = config.plant.num_links();
  if (spec.empty())
    throw std::invalid_argument("--initial-population: expected a gains CSV, set names (set4,set5), config or none, got ''");
  if (spec == "none") return {};
  if (std::filesystem::exists(spec)) {
    Eigen::MatrixXd x;
    try {
      x = ReadFrontTable(spec).Gains(n);
    } catch (const std::exception& e) {
      throw std::invalid_argument(std::string("--initial-population: ") + e.what());
    }
    if (x.cols() == 0)
      throw std::invalid_argument("--initial-population: '" + spec + "' has a header but no gain rows; give a file "
                                  "with at least one row, or none");
    return x;
  }
  std::vector<Eigen::VectorXd> sets;
  std::stringstream list(spec);
  for (std::string name; std::getline(list, name, ',');) {
    if (name.empty()) continue;
    try {
      sets.push_back(name == "config" ? config.gains.ToVector() : tuning::PidGains::Named(name, n).ToVector());
    } catch (const std::invalid_argument&) {
      throw std::invalid_argument("--initial-population: '" + name +
                                  "' is neither a file nor a gain set (config, set1..set6, or none alone)");
    }
  }
  Eigen::MatrixXd x(3 * (6 + n), sets.size());
  for (size_t i = 0; i < sets.size(); ++i) x.col(i) = sets[i];
  return x;
}

tuning::ReferenceScales ScalarisationScales(const tuning::PidTuningProblem& problem, const SimulationConfig& c) {
  std::vector<std::pair<std::string, Eigen::VectorXd>> candidates;
  for (const auto& name : c.tuning.reference_gains)
    candidates.push_back({name, name == "config" ? c.gains.ToVector()
                                                 : tuning::PidGains::Named(name, c.plant.num_links()).ToVector()});
  return tuning::ObjectiveScales::FromReferences(problem, candidates);
}

void ApplyTuneOverrides(SimulationConfig& config, const TuneOverrides& o, const std::string& option_prefix) {
  TuningSettings& t = config.tuning;
  if (o.population) t.nsga2.population_size = *o.population;
  if (o.generations) t.nsga2.generations = *o.generations;
  if (o.objectives) {
    // Two lists of soft goals would leave one silently unused.
    if (t.goals_given)
      throw std::invalid_argument(option_prefix + "objectives: the config lists its goals in tuning.goals; change the "
                                  "soft goals there (hard: false), or drop " + option_prefix + "objectives");
    ParseObjectiveList(*o.objectives, option_prefix + "objectives");
    t.objectives = *o.objectives;
  }
  if (o.payloads) {
    if (!t.plants.empty())
      throw std::invalid_argument(option_prefix + "payloads: the config already lists tuning.plants (" +
                                  std::to_string(t.plants.size()) + "); give the plants in one place");
    // The config's payload would stay in the controller's model while each
    // plant carries another: a tuning against a model nobody asked for.
    if (config.nominal_model.payload_kg != 0.0)
      throw std::invalid_argument(option_prefix + "payloads: the config's plant.payload_kg (" +
                                  FormatDouble(config.nominal_model.payload_kg) +
                                  " kg) is in the controller's model, and each --payloads plant would replace the "
                                  "plant's payload but keep that model; set plant.payload_kg: 0 (payloads unknown "
                                  "to the controller) or list tuning.plants with payload_known: true");
    t.plants = PayloadPlants(*o.payloads);
  }
  if (o.initial_population) t.initial_population = *o.initial_population;
  if (o.seed) t.nsga2.seed = *o.seed;
  if (t.nsga2.population_size < 4 || t.nsga2.population_size > 100000)
    throw std::invalid_argument(option_prefix + "population: expected 4..100000, got " + std::to_string(t.nsga2.population_size));
  if (t.nsga2.generations < 0 || t.nsga2.generations > 1000000)
    throw std::invalid_argument(option_prefix + "generations: expected 0..1000000, got " +
                                std::to_string(t.nsga2.generations));
}

TuneCaseResult TuneCase(const SimulationConfig& config, const TuneCaseSettings& settings, const std::string& out) {
  const TuningSettings& t = config.tuning;
  if (settings.threads < 0 || settings.threads > 4096)
    throw std::invalid_argument("--threads: expected 0..4096 (0: all cores)");
  if (config.controller != ControllerType::kCascadedPid)
    throw std::invalid_argument("controller.type: sera tune tunes the cascaded PID; 'none' has no gains");
  const tuning::PidTuningProblem problem = MakeTuningProblem(config);
  const int n = config.plant.num_links();

  TuneCaseResult result;
  for (int i : problem.objective_goals()) result.objective_names.push_back(problem.goals()[i].Name());
  for (const char* set : {"set4", "set3", "set2", "set1"})
    result.manual.push_back(ScoreGains(problem, set, tuning::PidGains::Named(set, n).ToVector()));
  // The config's own gains, unless they are one of the manual sets already flown.
  const Eigen::VectorXd own = config.gains.ToVector();
  if (std::none_of(result.manual.begin(), result.manual.end(), [&](const ScoredGains& m) { return m.gains == own; }))
    result.config_gains = ScoreGains(problem, "config", own);

  solvers::Nsga2Options options = t.nsga2;  // the tuning: section's settings, whole
  options.num_threads = settings.threads;
  options.initial_population = InitialPopulation(config);
  if (options.initial_population.cols() > t.nsga2.population_size)
    throw std::invalid_argument("--initial-population: " + std::to_string(options.initial_population.cols()) +
                                " gain sets, more than the population of " + std::to_string(t.nsga2.population_size));
  result.hypervolume_reference = ReferencePoint(problem, config, &result.hypervolume_reference_source);
  options.hypervolume_reference = result.hypervolume_reference;
  options.stop_requested = settings.stop_requested;

  // Checkpoint and output folder claimed before the run (no result lost).
  std::vector<std::pair<std::string, Eigen::VectorXd>> manual_objectives;
  for (const ScoredGains& s : result.manual) manual_objectives.push_back({s.name, s.objectives});
  const CheckpointGuard checkpoint(settings.checkpoint, settings.resume, settings.overwrite,
                                   TuningFingerprint(settings.config_path, config, problem, Nsga2FingerprintJson(options),
                                                     manual_objectives));
  options.resume_from = checkpoint.resume_state();
  if (checkpoint.writer() != nullptr) options.observers.push_back(checkpoint.writer());
  const RunFolder folder = ClaimRunFolder(out, "tune", "--out", ExistingOutputFor(settings.overwrite, settings.resume));
  const std::filesystem::path& out_dir = folder.path();
  result.out_dir = out_dir;
  if (settings.make_observers)
    for (auto* o : settings.make_observers(problem)) options.observers.push_back(o);
  result.summary = solvers::Nsga2(options).Solve(problem);
  const solvers::Summary& summary = result.summary;
  if (summary.termination == solvers::TerminationType::kInvalidInput)
    throw std::invalid_argument(summary.message + (settings.resume ? " (resume with the options of the interrupted run)" : ""));
  if (summary.termination == solvers::TerminationType::kUserRequested && summary.solutions.empty())
    throw std::runtime_error("interrupted during generation 0, before any result: nothing written to " + out_dir.string());
  if (!summary.IsSolutionUsable()) throw std::runtime_error(summary.BriefReport());
  // Constraint 0 is divergence: NSGA-II's count of g_0 > 0 travels in the
  // checkpoint, so a resumed run reports what an uninterrupted one would.
  const auto& violating = result.summary.violating_evaluations;
  result.diverged_evaluations = violating.empty() ? problem.diverged_evaluations() : violating[0];

  // Re-fly each front point for its trajectories (a front is at most one population).
  Eigen::MatrixXd x(problem.NumVariables(), summary.solutions.size());
  for (size_t k = 0; k < summary.solutions.size(); ++k) x.col(k) = summary.solutions[k].x;
  std::vector<tuning::GoalEvaluation> flown = problem.EvaluateGoalsBatch(x, settings.threads, true);
  for (size_t k = 0; k < flown.size(); ++k) result.front.push_back(Scored(problem, "row " + std::to_string(k), x.col(k), std::move(flown[k])));

  const std::vector<int> rows = Candidates(result.front, &result.chosen_among_feasible);
  if (!rows.empty()) {
    Eigen::MatrixXd f(problem.NumObjectives(), rows.size());
    for (size_t k = 0; k < rows.size(); ++k) f.col(k) = result.front[rows[k]].objectives;
    int a = 0, b = 0;
    const int second = f.rows() > 1 ? 1 : 0;
    for (int k = 0; k < f.cols(); ++k) {
      if (f(0, k) < f(0, a)) a = k;
      if (f(second, k) < f(second, b)) b = k;
    }
    result.point_a = rows[a];
    result.point_b = rows[b];
    result.knee = rows[f.cols() >= 2 ? solvers::KneePointIndex(f) : 0];
  }
  for (const ScoredGains& s : result.front) result.front_misses.push_back(HardGoalMisses(problem, s));
  for (const ScoredGains& s : result.manual) result.manual_misses.push_back(HardGoalMisses(problem, s));
  if (result.config_gains) result.config_misses = HardGoalMisses(problem, *result.config_gains);
  // One warning per reported row, naming every role it plays (A, B, knee).
  std::vector<std::pair<int, std::string>> reported;
  for (auto [label, row] : {std::pair{"A", result.point_a}, {"B", result.point_b}, {"knee", result.knee}}) {
    if (row < 0) continue;
    auto same = std::find_if(reported.begin(), reported.end(), [row = row](const auto& r) { return r.first == row; });
    if (same == reported.end()) reported.push_back({row, label});
    else same->second += std::string(", ") + label;
  }
  for (const auto& [row, labels] : reported) {
    const std::string w = IdealisedRotorWarning(problem, result.front[row], "row " + std::to_string(row) + " (" + labels + ")");
    if (!w.empty()) result.warnings.push_back(w);
  }
  if (!result.chosen_among_feasible) result.binding_goals = BindingGoals(problem, result.front);

  std::string rule = "10 x the objectives of the first of tuning.reference_gains that flies: " +
                     result.hypervolume_reference_source;
  if (result.hypervolume_reference.size() == 0) {
    // Documented fallback: measured on the final front only (the per-generation
    // history had no point to measure against).
    result.hypervolume_reference = FallbackReferencePoint(result.front);
    result.hypervolume_reference_is_fallback = result.hypervolume_reference.size() > 0;
    rule = "fallback (no gain set of tuning.reference_gains flies this case): " +
           std::string(result.hypervolume_reference_is_fallback
                           ? "10 x the component-wise largest objective of the final front's flying rows; the "
                             "per-generation history has no hypervolume"
                           : "no front row flies either, so no hypervolume");
  }
  result.hypervolume = FrontHypervolume(result.front, result.hypervolume_reference);

  const std::string config_yaml = ResolvedConfigYaml(config);
  ReplaceFileAtomically(out_dir / "config.yaml", config_yaml);
  CsvTable table(ParetoColumns(problem));
  for (const ScoredGains& s : result.front) table.AddRow(ParetoRow(problem, s));
  const std::string pareto_csv = table.ToString();
  ReplaceFileAtomically(out_dir / "pareto.csv", pareto_csv);

  nlohmann::json json;
  // simulate --run and select refuse a folder whose files were changed since.
  json["digests"] = {{"config.yaml", FileDigest(config_yaml)}, {"pareto.csv", FileDigest(pareto_csv)}};
  json["command"] = "tune";
  json["config"] = config.source;
  json["resolved_config"] = "config.yaml";
  json["plant"] = {{"links", n},
                   {"link_length_m", config.plant.links[0].length_m},
                   {"link_mass_kg", config.plant.links[0].mass_kg},
                   {"payload_kg", config.plant.payload_kg},
                   {"rotor_force_limits", config.plant_options.rotor_limits.enabled}};
  nlohmann::json plants = nlohmann::json::array();
  for (int k = 0; k < problem.num_plants(); ++k)
    plants.push_back({{"name", problem.plant(k).name},
                      {"payload_kg", problem.plant(k).simulator.plant().payload_kg},
                      {"controller_model_payload_kg", problem.plant(k).nominal_model.payload_kg}});
  json["plants"] = plants;
  json["integrator"] = tuning::ToString(config.simulation.integrator);
  json["objectives"] = result.objective_names;
  json["goals"] = GoalsJson(problem);
  json["settings"] = Nsga2OptionsJson(options);
  json["seed"] = t.nsga2.seed;
  json["threads"] = settings.threads;
  json["initial_population"] = {{"source", t.initial_population}, {"individuals", options.initial_population.cols()}};
  json["gain_bounds"] = {{"lower", VectorJson(problem.LowerBounds())}, {"upper", VectorJson(problem.UpperBounds())}};
  json["resumed_from_generation"] =
      settings.resume ? nlohmann::json(checkpoint.resume_state()->generation) : nlohmann::json(nullptr);
  json["termination"] = solvers::TerminationTypeName(summary.termination);
  json["generations_completed"] = summary.iterations;
  json["evaluations"] = summary.evaluations;
  json["diverged_evaluations"] = result.diverged_evaluations;
  json["diverged_evaluations_note"] = "evaluations in which some plant diverged, over every session of a resumed run";
  json["wall_time_s"] = summary.wall_time_s;
  json["total_wall_time_s"] = summary.history.empty() ? 0.0 : summary.history.back().wall_time_s;
  json["front_size"] = result.front.size();
  json["front_rows_meeting_hard_goals"] = std::count_if(result.front.begin(), result.front.end(),
                                                        [](const ScoredGains& s) { return s.meets_hard_goals(); });
  json["points_chosen_among"] = result.chosen_among_feasible ? "rows meeting every hard goal" : "rows that fly (none meets every hard goal)";
  json["hypervolume_reference_point"] = VectorJson(result.hypervolume_reference);
  json["hypervolume_reference_rule"] = rule;
  json["hypervolume_reference_is_fallback"] = result.hypervolume_reference_is_fallback;
  json["hypervolume"] = result.hypervolume;
  json["history"] = HistoryJson(summary.history);
  json["warnings"] = result.warnings;
  nlohmann::json binding = nlohmann::json::array();
  for (const auto& [goal, rows_missing] : result.binding_goals) binding.push_back({{"goal", goal}, {"rows_missing", rows_missing}});
  json["binding_goals"] = binding;
  if (result.knee >= 0) {
    json["point_a"] = ScoredJson(problem, result.front[result.point_a], result.point_a);
    json["point_b"] = ScoredJson(problem, result.front[result.point_b], result.point_b);
    json["knee"] = ScoredJson(problem, result.front[result.knee], result.knee);
    json["knee"]["method"] = "largest normalised distance to the hyperplane through the extreme points (Das 1999)";
  } else {
    json["point_a"] = json["point_b"] = json["knee"] = nullptr;
  }
  for (const ScoredGains& s : result.manual) json["manual_" + s.name] = ScoredJson(problem, s, -1);
  json["config_gains"] = result.config_gains ? ScoredJson(problem, *result.config_gains, -1) : nlohmann::json();
  nlohmann::json dominating = nlohmann::json::array();
  const ScoredGains& set4 = result.manual[0];
  for (size_t k = 0; k < result.front.size(); ++k) {
    const ScoredGains& s = result.front[k];
    if (s.flies() && set4.flies() && (s.objectives.array() < set4.objectives.array()).all()) dominating.push_back(k);
  }
  json["front_rows_better_than_set4_in_every_objective"] = dominating;
  WriteJsonFile(out_dir / "summary.json", json);

  TuningPlotInput plot;
  plot.out_dir = out_dir;
  plot.objective_names = result.objective_names;
  for (const ScoredGains& s : result.front) {
    plot.front.push_back(s.objectives);
    plot.front_flies.push_back(s.flies());
    plot.front_feasible.push_back(s.meets_hard_goals());
  }
  plot.point_a = result.point_a;
  plot.point_b = result.point_b;
  plot.knee = result.knee;
  // Every manual set: those that fly are drawn, the others named as diverged.
  for (const ScoredGains& s : result.manual) plot.marks.push_back({s.name, s.objectives, s.flies()});
  if (result.config_gains)
    plot.marks.push_back({"config gains", result.config_gains->objectives, result.config_gains->flies()});
  if (result.knee >= 0) plot.responses.push_back({"knee", &result.front[result.knee].evaluation.runs[0]});
  plot.responses.push_back({"set 4", &set4.evaluation.runs[0]});
  plot.responses.push_back({"set 1", &result.manual[3].evaluation.runs[0]});
  const models::RotorBand band = tuning::AirframeRotorBand(problem.simulator().plant(), problem.simulator().plant_options());
  plot.rotor_band = std::pair{band.min_n, band.max_n};
  if (result.knee < 0) {
    // Nothing to draw: say so instead of handing gnuplot an empty range.
    result.plot_note = "no front row flies (every evaluation diverged), so there is no front to draw";
    ReplaceFileAtomically(out_dir / "plots_skipped.txt", result.plot_note + "\n");
  } else {
    result.plotted = WriteTuningPlots(plot, &result.plot_note);
  }
  try {
    checkpoint.ThrowIfWriteFailed(out_dir);
  } catch (const std::runtime_error& e) {
    result.checkpoint_error = e.what();
  }
  return result;
}

}  // namespace sera::toolbox
