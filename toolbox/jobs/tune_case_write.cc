#include "sera/toolbox/jobs/tune_case.h"

// The writing half of a tuning case: config.yaml, pareto.csv, summary.json
// and the plots of a computed TuneCaseResult.

#include "sera/models/angles.h"
#include <algorithm>
#include <numbers>

#include <nlohmann/json.hpp>

#include "sera/toolbox/config/resolved_config.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/front_table.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/io/simulation_report.h"
#include "sera/toolbox/io/solver_json.h"
#include "sera/toolbox/io/tuning_plots.h"

namespace sera::toolbox {
namespace {
using models::kRadToDeg;


std::string Cell(const std::optional<double>& v) { return v ? FormatDouble(*v) : std::string(""); }

bool IsGoal(const tuning::PidTuningProblem& p, tuning::GoalType type) {
  for (const auto& g : p.goals())
    if (g.type == type && g.limit == 1.0) return true;
  return false;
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
  for (int i : GoalColumnOrder(p)) {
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
  for (int i : GoalColumnOrder(p))
    goals[p.goals()[i].Name()] = s.flies() ? nlohmann::json(s.evaluation.goal_values[i]) : nlohmann::json(nullptr);
  nlohmann::json j = {{"name", s.name}, {"gains", gains}, {"objectives", objectives}, {"goals", goals},
                      {"flies", s.flies()}, {"meets_hard_goals", s.meets_hard_goals()},
                      {"constraint_violation", s.constraint_violation}};
  if (row >= 0) j["front_row"] = row;
  // sera analyze's linearised loop: null where it was not linearised.
  j["linearised_spectral_radius"] = s.spectral_radius ? nlohmann::json(*s.spectral_radius) : nlohmann::json(nullptr);
  j["linearised_stable"] = s.spectral_radius ? nlohmann::json(*s.spectral_radius < 1.0) : nlohmann::json(nullptr);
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

}  // namespace

std::vector<int> GoalColumnOrder(const tuning::PidTuningProblem& p) {
  std::vector<int> order = p.objective_goals();
  order.insert(order.end(), p.constraint_goals().begin(), p.constraint_goals().end());
  return order;
}

std::vector<std::string> ParetoColumns(const tuning::PidTuningProblem& p) {
  const int n = p.simulator().plant().num_links();
  std::vector<std::string> h = tuning::PidGains::GainNames(n);
  for (int i : GoalColumnOrder(p)) h.push_back(p.goals()[i].Name());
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
  for (int i : GoalColumnOrder(p)) cells.push_back(s.flies() ? FormatDouble(s.evaluation.goal_values[i]) : "");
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

namespace {

nlohmann::json SummaryJson(const SimulationConfig& config, const TuneCaseResult& result, const std::string& config_yaml,
                           const std::string& pareto_csv) {
  const tuning::PidTuningProblem& problem = *result.problem;
  const solvers::Summary& summary = result.summary;
  nlohmann::json json;
  // simulate --run and select refuse a folder whose files were changed since.
  json["digests"] = {{"config.yaml", FileDigest(config_yaml)}, {"pareto.csv", FileDigest(pareto_csv)}};
  json["command"] = "tune";
  json["config"] = config.source;
  json["resolved_config"] = "config.yaml";
  nlohmann::json lengths = nlohmann::json::array(), masses = nlohmann::json::array();
  for (const auto& link : config.plant.links) {
    lengths.push_back(link.length_m);
    masses.push_back(link.mass_kg);
  }
  json["plant"] = {{"links", config.plant.num_links()},
                   {"link_lengths_m", lengths},
                   {"link_masses_kg", masses},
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
  json["settings"] = Nsga2OptionsJson(result.nsga2);
  json["seed"] = config.tuning.nsga2.seed;
  json["threads"] = result.threads;
  json["initial_population"] = {{"source", config.tuning.initial_population},
                                {"individuals", result.nsga2.initial_population.cols()}};
  json["gain_bounds"] = {{"lower", VectorJson(problem.LowerBounds())}, {"upper", VectorJson(problem.UpperBounds())}};
  json["resumed_from_generation"] =
      result.resumed_from_generation ? nlohmann::json(*result.resumed_from_generation) : nlohmann::json(nullptr);
  json["termination"] = solvers::TerminationTypeName(summary.termination);
  json["generations_completed"] = summary.iterations;
  json["evaluations"] = summary.evaluations;
  json["diverged_evaluations"] = result.diverged_evaluations;
  json["diverged_evaluations_note"] = "evaluations in which some plant diverged, over every session of a resumed run";
  json["wall_time_s"] = summary.wall_time_s;
  json["total_wall_time_s"] = summary.history.empty() ? 0.0 : summary.history.back().wall_time_s;
  const double selection_s = summary.wall_time_s - summary.evaluation_wall_time_s - summary.observer_wall_time_s;
  json["wall_time_breakdown_s"] = {
      {"reference_and_manual_set_flights", result.reference_flights_wall_time_s},
      {"nsga2_evaluations", summary.evaluation_wall_time_s},
      {"nsga2_selection_sorting_variation", selection_s},
      {"nsga2_observers_progress_checkpoints", summary.observer_wall_time_s},
      {"threads_waiting_in_nsga2_evaluations_thread_s", result.nsga2_threads_waiting_s},
      {"front_rows_and_knee_flight", result.front_flights_wall_time_s},
      {"held_out_check", result.held_out_wall_time_s},
      {"linear_stability", result.linear_stability_wall_time_s},
      {"note", "this invocation's times (a resumed run's earlier sessions are not in them): the three nsga2_ parts "
               "add up to wall_time_s (the solver's time); the flights before and after the run, the held-out "
               "check and the front's linearised stability are outside it; writing the files comes after "
               "summary.json; the plots are drawn beside the held-out check, which leaves gnuplot one of the threads; "
               "threads_waiting_in_nsga2_evaluations_thread_s is part of nsga2_evaluations, summed over "
               "threads: the time threads whose flights were done waited for another thread's (0 on one thread)"}};
  json["front_size"] = result.front.size();
  json["front_rows_meeting_hard_goals"] = std::count_if(result.front.begin(), result.front.end(),
                                                        [](const ScoredGains& s) { return s.meets_hard_goals(); });
  nlohmann::json unstable = nlohmann::json::array();  // as sera tune prints them
  for (size_t k = 0; k < result.front.size(); ++k)
    if (result.front[k].linearly_unstable()) unstable.push_back(k);
  json["linearised_unstable_rows"] = unstable;
  json["held_out"] = nlohmann::json(nullptr);  // not flown (a study's case, a stopped run, an empty front)
  if (const std::optional<HoldingUp>& h = result.held_out) {
    nlohmann::json missed = nlohmann::json::array();
    for (const auto& [maneuver, rows] : h->missed_first) missed.push_back({{"maneuver", maneuver}, {"rows", rows}});
    json["held_out"] = {{"rows_meeting_every_hard_goal_on_all", h->rows},
                        {"rows", h->columns},
                        {"maneuvers", h->scenarios},
                        {"row_maneuver_pairs_flown", h->pairs_flown},
                        {"flights_ended_at_a_certain_miss", h->flights_ended_early},
                        {"missed_first", missed},
                        {"detail", "the maneuvers are flown in missed_first's order, a row until its first miss, "
                                   "a flight until a hard goal is missed whatever the rest of it does (a largest or "
                                   "smallest value, a sum, a settling time already past its limit); sera validate "
                                   "--run <this folder> flies every row on every maneuver whole and writes each "
                                   "row's goals"}};
  }
  json["points_chosen_among"] = result.chosen_among_feasible ? "rows meeting every hard goal" : "rows that fly (none meets every hard goal)";
  json["hypervolume_reference_point"] = VectorJson(result.hypervolume_reference);
  json["hypervolume_reference_rule"] = result.hypervolume_reference_rule;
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
  return json;
}

// pareto.png and responses.png; a note instead when no row flies.
void WriteTunePlots(TuneCaseResult& result, GnuplotSession* gnuplot) {
  const tuning::PidTuningProblem& problem = *result.problem;
  TuningPlotInput plot;
  plot.out_dir = result.out_dir;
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
  for (const ScoredGains& s : result.manual)
    plot.marks.push_back({s.name, s.objectives, s.flies(), s.meets_hard_goals()});
  if (result.config_gains)
    plot.marks.push_back({"config gains", result.config_gains->objectives, result.config_gains->flies(),
                          result.config_gains->meets_hard_goals()});
  if (result.knee >= 0) plot.responses.push_back({"knee", &result.front[result.knee].evaluation.runs[0]});
  plot.responses.push_back({"set 4", &result.manual[0].evaluation.runs[0]});
  plot.responses.push_back({"set 1", &result.manual[3].evaluation.runs[0]});
  const models::RotorBand band = tuning::AirframeRotorBand(problem.simulator().plant(), problem.simulator().plant_options());
  plot.rotor_band = std::pair{band.min_n, band.max_n};
  if (result.knee < 0) {
    // Nothing to draw: say so instead of handing gnuplot an empty range.
    result.plot_note = "no front row flies (every evaluation diverged), so there is no front to draw";
    ReplaceFileAtomically(result.out_dir / "plots_skipped.txt", result.plot_note + "\n");
  } else {
    result.plotted = WriteTuningPlots(plot, &result.plot_note, gnuplot);
  }
}

}  // namespace

std::future<void> DrawTunePlotsInBackground(TuneCaseResult& result, GnuplotSession* gnuplot) {
  return std::async(std::launch::async, [&result, gnuplot] { WriteTunePlots(result, gnuplot); });
}

void WriteTuneCase(const SimulationConfig& config, TuneCaseResult& result, std::future<void>* plots) {
  const std::string config_yaml = ResolvedConfigYaml(config);
  ReplaceFileAtomically(result.out_dir / "config.yaml", config_yaml);
  CsvTable table(ParetoColumns(*result.problem));
  for (const ScoredGains& s : result.front) table.AddRow(ParetoRow(*result.problem, s));
  const std::string pareto_csv = table.ToString();
  ReplaceFileAtomically(result.out_dir / "pareto.csv", pareto_csv);
  WriteJsonFile(result.out_dir / "summary.json", SummaryJson(config, result, config_yaml, pareto_csv));
  if (plots != nullptr && plots->valid()) {
    plots->get();
  } else {
    WriteTunePlots(result, nullptr);
  }
}

}  // namespace sera::toolbox
