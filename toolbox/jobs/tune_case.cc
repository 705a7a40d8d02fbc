#include "sera/toolbox/jobs/tune_case.h"

#include "sera/tuning/closed_loop_analysis.h"

#include "sera/toolbox/jobs/validate_front.h"
#include "sera/toolbox/jobs/remembered_evaluations.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <omp.h>

#include "sera/solvers/indicators.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/front_table.h"
#include "sera/toolbox/io/gnuplot.h"
#include "sera/toolbox/config/tuning_fingerprint.h"
#include "sera/toolbox/io/simulation_report.h"
#include "sera/toolbox/io/solver_json.h"
#include "sera/solvers/thread_count.h"

namespace sera::toolbox {
namespace {

// Hypervolume reference: 10x the objectives of the first reference set that
// flies, known before the run, so every generation is measured against one
// point; `scored(name, gains)` is that set flown.
template <typename Scored>
Eigen::VectorXd ReferencePoint(const SimulationConfig& c, const Scored& scored, std::string* source) {
  const int n = c.plant.num_links();
  for (const std::string& name : c.tuning.reference_gains) {
    const Eigen::VectorXd gains = name == "config" ? c.gains.ToVector() : tuning::PidGains::Named(name, n).ToVector();
    const ScoredGains s = scored(name, gains);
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
    std::string miss = HardGoalMiss(p, s, goal);
    if (!miss.empty()) misses.push_back(std::move(miss));
  }
  return misses;
}

std::string HardGoalMiss(const tuning::PidTuningProblem& p, const ScoredGains& s, int goal) {
  const auto& runs = s.evaluation.runs;
  if (s.evaluation.diverged) return "";
  if (tuning::IsLoopGoal(p.goals()[goal].type))
    return s.evaluation.goal_values[goal] > 1.0 ? p.DescribeLoopGoalMiss(s.gains, goal) : "";
  // Under noise realisations a goal is a statistic over them: one that
  // meets its bound is no miss even where one realisation exceeds it.
  if (p.options().noise_realisations > 1 && s.evaluation.goal_values[goal] <= 1.0) return "";
  // Described on the plant where the goal is worst.
  int worst = 0;
  double value = -INFINITY;
  for (size_t r = 0; r < runs.size(); ++r) {
    const double v = tuning::GoalValue(p.goals()[goal], runs[r].metrics, p.goal_context());
    if (v > value) value = v, worst = static_cast<int>(r);
  }
  std::string miss = tuning::DescribeMiss(p.goals()[goal], runs[worst].metrics, p.goal_context());
  if (!miss.empty() && runs.size() > 1) miss += " on " + p.plant(worst).name;
  return miss;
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

std::shared_ptr<const tuning::PidTuningProblem> SharedTuningProblem(const SimulationConfig& config) {
  // Made in place from MakeTuningProblem's prvalue: the problem is not
  // movable (it counts its evaluations atomically).
  struct Holder {
    explicit Holder(const SimulationConfig& c) : problem(MakeTuningProblem(c)) {}
    tuning::PidTuningProblem problem;
  };
  auto holder = std::make_shared<const Holder>(config);
  return {holder, &holder->problem};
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

namespace {

void CheckTuneCase(const SimulationConfig& config, const TuneCaseSettings& settings) {
  if (!solvers::ValidThreadCount(settings.threads))
    throw std::invalid_argument(solvers::ThreadCountError("--threads", settings.threads));
  if (config.controller != ControllerType::kCascadedPid)
    throw std::invalid_argument("controller.type: sera tune tunes the cascaded PID; 'none' has no gains");
}

template <typename F>
double WallSeconds(F&& work) {
  const auto t0 = std::chrono::steady_clock::now();
  work();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The named gain sets a case flies before its run, each distinct set once
// and all in one batch (in lanes, on every thread; the same results as one
// at a time).
class NamedFlights {
 public:
  void Add(const Eigen::VectorXd& gains) {
    if (Find(gains) < 0) gains_.push_back(gains);
  }
  void Fly(const tuning::PidTuningProblem& problem, int threads) {
    Eigen::MatrixXd x(problem.NumVariables(), static_cast<Eigen::Index>(gains_.size()));
    for (size_t k = 0; k < gains_.size(); ++k) x.col(k) = gains_[k];
    flown_ = problem.EvaluateGoalsBatch(x, threads, true);
  }
  ScoredGains Get(const tuning::PidTuningProblem& problem, const std::string& name, const Eigen::VectorXd& gains) const {
    return Scored(problem, name, gains, flown_.at(Find(gains)));
  }

 private:
  int Find(const Eigen::VectorXd& gains) const {
    for (size_t k = 0; k < gains_.size(); ++k)
      if (gains_[k] == gains) return static_cast<int>(k);
    return -1;
  }
  std::vector<Eigen::VectorXd> gains_;
  std::vector<tuning::GoalEvaluation> flown_;
};

// The gain sets the front is measured against: the manual sets, and the
// config's own gains unless they are one of them; and the hypervolume's
// reference point from tuning.reference_gains.
void ScoreReferenceSets(const SimulationConfig& config, int threads, TuneCaseResult& result) {
  const tuning::PidTuningProblem& problem = *result.problem;
  const int n = config.plant.num_links();
  for (int i : problem.objective_goals()) result.objective_names.push_back(problem.goals()[i].Name());
  const std::vector<std::string> manual = {"set4", "set3", "set2", "set1"};
  auto named = [&](const std::string& name) {
    return name == "config" ? config.gains.ToVector() : tuning::PidGains::Named(name, n).ToVector();
  };
  NamedFlights flights;
  for (const std::string& set : manual) flights.Add(named(set));
  flights.Add(config.gains.ToVector());
  for (const std::string& name : config.tuning.reference_gains) flights.Add(named(name));
  flights.Fly(problem, threads);
  for (const std::string& set : manual) result.manual.push_back(flights.Get(problem, set, named(set)));
  const Eigen::VectorXd own = config.gains.ToVector();
  if (std::none_of(result.manual.begin(), result.manual.end(), [&](const ScoredGains& m) { return m.gains == own; }))
    result.config_gains = flights.Get(problem, "config", own);
  auto scored = [&](const std::string& name, const Eigen::VectorXd& gains) { return flights.Get(problem, name, gains); };
  result.hypervolume_reference = ReferencePoint(config, scored, &result.hypervolume_reference_source);
}

}  // namespace

solvers::Nsga2Options TuneNsga2Options(const SimulationConfig& config, int threads) {
  solvers::Nsga2Options options = config.tuning.nsga2;
  options.num_threads = threads;
  options.initial_population = InitialPopulation(config);
  if (options.initial_population.cols() > config.tuning.nsga2.population_size)
    throw std::invalid_argument("--initial-population: " + std::to_string(options.initial_population.cols()) +
                                " gain sets, more than the population of " +
                                std::to_string(config.tuning.nsga2.population_size));
  return options;
}

Nsga2RunSpec TuneRunSpec(const SimulationConfig& config, const TuneCaseSettings& settings,
                         const TuneCaseResult& result, const std::string& out) {
  Nsga2RunSpec spec;
  spec.options = TuneNsga2Options(config, settings.threads);
  spec.options.hypervolume_reference = result.hypervolume_reference;
  spec.options.stop_requested = settings.stop_requested;
  std::vector<std::pair<std::string, Eigen::VectorXd>> manual_objectives;
  for (const ScoredGains& s : result.manual) manual_objectives.push_back({s.name, s.objectives});
  spec.fingerprint = TuningFingerprint(settings.config_path, config, *result.problem,
                                       Nsga2FingerprintJson(spec.options), manual_objectives);
  spec.checkpoint = settings.checkpoint;
  spec.resume = settings.resume;
  spec.overwrite = settings.overwrite;
  spec.out = out;
  spec.out_prefix = "tune";
  return spec;
}

namespace {

// Every front row scored from its evaluation in the run (without
// trajectories: only the knee's are drawn, FlyKnee). Rows this session did
// not evaluate, a resumed run's first population, are flown again: the
// same flights, so the same values.
void ScoreFront(const TuneCaseSettings& settings, const RememberedEvaluations& remembered, TuneCaseResult& result) {
  const tuning::PidTuningProblem& problem = *result.problem;
  const std::vector<solvers::Solution>& solutions = result.summary.solutions;
  std::vector<const tuning::GoalEvaluation*> kept(solutions.size());
  std::vector<size_t> missing;
  for (size_t k = 0; k < solutions.size(); ++k) {
    kept[k] = remembered.Find(solutions[k].x);
    if (!kept[k]) missing.push_back(k);
  }
  Eigen::MatrixXd x(problem.NumVariables(), static_cast<Eigen::Index>(missing.size()));
  for (size_t j = 0; j < missing.size(); ++j) x.col(static_cast<Eigen::Index>(j)) = solutions[missing[j]].x;
  std::vector<tuning::GoalEvaluation> flown;
  if (!missing.empty()) flown = problem.EvaluateGoalsBatch(x, settings.threads, false);
  result.front_rows_flown_again = static_cast<int>(missing.size());
  for (size_t k = 0, j = 0; k < solutions.size(); ++k) {
    tuning::GoalEvaluation e = kept[k] ? *kept[k] : std::move(flown[j++]);
    result.front.push_back(Scored(problem, "row " + std::to_string(k), solutions[k].x, std::move(e)));
  }
}

// The knee once more, with its trajectories, for responses.png (the same
// flights: the metrics do not change).
void FlyKnee(TuneCaseResult& result) {
  if (result.knee < 0) return;
  ScoredGains& knee = result.front[result.knee];
  knee.evaluation = result.problem->EvaluateGoals(knee.gains);
}

// A (least first objective), B (least second) and the knee.
void ChoosePoints(TuneCaseResult& result) {
  const std::vector<int> rows = Candidates(result.front, &result.chosen_among_feasible);
  if (rows.empty()) return;
  Eigen::MatrixXd f(result.problem->NumObjectives(), rows.size());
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

// The misses in words, one idealised-rotor warning per reported row (naming
// every role it plays), and the binding goals when no row meets them all.
void DescribeRows(TuneCaseResult& result) {
  const tuning::PidTuningProblem& problem = *result.problem;
  for (const ScoredGains& s : result.front) result.front_misses.push_back(HardGoalMisses(problem, s));
  for (const ScoredGains& s : result.manual) result.manual_misses.push_back(HardGoalMisses(problem, s));
  if (result.config_gains) result.config_misses = HardGoalMisses(problem, *result.config_gains);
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
}

void MeasureHypervolume(TuneCaseResult& result) {
  result.hypervolume_reference_rule = "10 x the objectives of the first of tuning.reference_gains that flies: " +
                                      result.hypervolume_reference_source;
  if (result.hypervolume_reference.size() == 0) {
    // Documented fallback: measured on the final front only (the per-generation
    // history had no point to measure against).
    result.hypervolume_reference = FallbackReferencePoint(result.front);
    result.hypervolume_reference_is_fallback = result.hypervolume_reference.size() > 0;
    result.hypervolume_reference_rule =
        "fallback (no gain set of tuning.reference_gains flies this case): " +
        std::string(result.hypervolume_reference_is_fallback
                        ? "10 x the component-wise largest objective of the final front's flying rows; the "
                          "per-generation history has no hypervolume"
                        : "no front row flies either, so no hypervolume");
  }
  result.hypervolume = FrontHypervolume(result.front, result.hypervolume_reference);
}

}  // namespace

TuneCaseResult PrepareTuneCase(const SimulationConfig& config, const TuneCaseSettings& settings) {
  CheckTuneCase(config, settings);
  TuneCaseResult result;
  result.problem = SharedTuningProblem(config);
  result.reference_flights_wall_time_s = WallSeconds([&] { ScoreReferenceSets(config, settings.threads, result); });
  return result;
}

void ComputeTuneCase(const TuneCaseSettings& settings, Nsga2Run& run, TuneCaseResult& result) {
  std::vector<solvers::Nsga2Observer*> observers;
  if (settings.make_observers) observers = settings.make_observers(*result.problem);
  RememberedEvaluations remembered(*result.problem);
  observers.push_back(&remembered);
  const double waited_before = result.problem->pool_seconds_waiting();
  result.summary = run.Solve(remembered, observers);
  result.nsga2_threads_waiting_s = result.problem->pool_seconds_waiting() - waited_before;
  // Constraint 0 is divergence: NSGA-II's count of g_0 > 0 travels in the
  // checkpoint, so a resumed run reports what an uninterrupted one would.
  const auto& violating = result.summary.violating_evaluations;
  result.diverged_evaluations = violating.empty() ? result.problem->diverged_evaluations() : violating[0];
  result.front_flights_wall_time_s = WallSeconds([&] {
    ScoreFront(settings, remembered, result);
    ChoosePoints(result);
    FlyKnee(result);
  });
  DescribeRows(result);
  MeasureHypervolume(result);
  result.nsga2 = run.options();
  result.threads = settings.threads > 0 ? settings.threads : omp_get_max_threads();  // 0: all cores, as flown
  result.resumed_from_generation = run.resumed_from_generation();
  result.out_dir = run.out_dir();
}

void ScoreLinearStability(TuneCaseResult& result, int threads) {
  const tuning::PidTuningProblem& problem = *result.problem;
  std::vector<tuning::ClosedLoopAnalyser> analysers;
  try {
    // A noise realisation's loop is its case's: each distinct one once.
    for (const int p : problem.DistinctLoopCases())
      if (p < kStabilityCases) analysers.push_back(problem.MakeAnalyser(p));
  } catch (const std::invalid_argument&) {
    return;  // actuator lag: not in the linear model, stability unknown
  }
  // Row by row on every thread: each row's value is its own (the analysers
  // are const and shared, as the loop goals' are during a tune).
  const int rows = static_cast<int>(result.front.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads != 1)
  for (int k = 0; k < rows; ++k) {
    ScoredGains& s = result.front[k];
    double rho = 0.0;
    try {
      for (const tuning::ClosedLoopAnalyser& a : analysers)
        for (const tuning::PointAnalysis& p : a.Analyse(tuning::PidGains::FromVector(s.gains), tuning::MarginDetail::kNone))
          rho = std::max(rho, p.modes.spectral_radius);
    } catch (const std::exception&) {
      continue;  // an eigenvalue iteration that failed: unknown
    }
    s.spectral_radius = rho;
  }
}

namespace {

// How many front rows meet every hard goal on all the built-in held-out
// maneuvers (sera validate's), flown from the end of the list: the noisy
// circle and the pick-up are its most demanding, so a row that misses them
// needs none of the others (the count is the same in any order).
void CheckHeldOut(const SimulationConfig& config, int threads, TuneCaseResult& result) {
  std::vector<tuning::Scenario> held_out = HeldOutScenarios(config);
  std::reverse(held_out.begin(), held_out.end());
  Eigen::MatrixXd gains(result.front.front().gains.size(), static_cast<Eigen::Index>(result.front.size()));
  for (size_t k = 0; k < result.front.size(); ++k) gains.col(static_cast<Eigen::Index>(k)) = result.front[k].gains;
  result.held_out = CountRowsHoldingUp(config, gains, held_out, threads);
}

}  // namespace

TuneCaseResult TuneCase(const SimulationConfig& config, const TuneCaseSettings& settings, const std::string& out) {
  // gnuplot starts now, so that its start is not at the end of the run.
  GnuplotSession gnuplot;
  TuneCaseResult result = PrepareTuneCase(config, settings);
  Nsga2Run run(TuneRunSpec(config, settings, result, out));  // checkpoint and folder claimed before the run
  if (settings.started) settings.started();
  ComputeTuneCase(settings, run, result);
  // The plots need only the front: gnuplot draws them while the held-out
  // check flies, on a core the check leaves it (the check's few short
  // flights gain less from a second thread than gnuplot from a core of its
  // own: 0.03 s of the default tune on two; its count is the same on any).
  std::future<void> plots = DrawTunePlotsInBackground(result, &gnuplot);
  const int held_out_threads = gnuplot.running() ? std::max(1, result.threads - 1) : result.threads;
  const bool stopped = settings.stop_requested && settings.stop_requested->load();
  if (settings.validate_held_out && !result.front.empty() && !stopped)
    result.held_out_wall_time_s = WallSeconds([&] { CheckHeldOut(config, held_out_threads, result); });
  if (!stopped)
    result.linear_stability_wall_time_s = WallSeconds([&] { ScoreLinearStability(result, result.threads); });
  WriteTuneCase(config, result, &plots);
  result.checkpoint_error = run.CheckpointError();
  return result;
}

}  // namespace sera::toolbox
