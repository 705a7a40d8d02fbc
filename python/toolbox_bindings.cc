// Bindings of the toolbox's library functions: sera.simulate (the library
// calls under `sera simulate`) and sera.learn (those under `sera learn reset`
// and `sera learn vol`). Results come back as the JSON the commands write,
// as Python objects, plus NumPy arrays where the commands write CSV.
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "keyword_arg.h"
#include "python_config.h"
#include "sera/learning/reset_experiment.h"
#include "sera/learning/vol_experiment.h"
#include "sera/models/discrete_environment.h"
#include "sera/models/dynamic_block_stacking.h"
#include "sera/toolbox/io/gains_csv.h"
#include "sera/toolbox/jobs/learn_environment.h"
#include "sera/toolbox/io/learn_report.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/io/simulation_report.h"
#include "sera/tuning/pid_tuning_problem.h"

namespace py = pybind11;

namespace sera::python {
namespace {

// trajectory.csv's header: WriteTrajectoryCsv of a run without samples.
std::vector<std::string> TrajectoryColumns(int num_links) {
  std::ostringstream header;
  toolbox::WriteTrajectoryCsv(tuning::SimulationResult{}, num_links, header);
  std::vector<std::string> columns;
  std::string line = header.str();
  if (!line.empty() && line.back() == '\n') line.pop_back();
  std::istringstream cells(line);
  for (std::string cell; std::getline(cells, cell, ',');) columns.push_back(cell);
  return columns;
}

// The columns of trajectory.csv at full precision: t, q, q', reference, w,
// rotor forces, one row per control sample.
Eigen::MatrixXd TrajectoryTable(const tuning::Trajectory& tr) {
  const Eigen::Index k = tr.size();
  Eigen::MatrixXd table(k, 1 + tr.q.cols() + tr.qd.cols() + tr.reference.cols() + tr.w.cols() + 4);
  if (k == 0) return table;
  table.col(0) = Eigen::Map<const Eigen::VectorXd>(tr.t.data(), k);
  table.middleCols(1, tr.q.cols()) = tr.q.topRows(k);
  Eigen::Index c = 1 + tr.q.cols();
  table.middleCols(c, tr.qd.cols()) = tr.qd.topRows(k);
  c += tr.qd.cols();
  table.middleCols(c, tr.reference.cols()) = tr.reference.topRows(k);
  c += tr.reference.cols();
  table.middleCols(c, tr.w.cols()) = tr.w.topRows(k);
  c += tr.w.cols();
  table.middleCols(c, 4) = tr.rotor_forces.topRows(k);
  return table;
}

py::dict Simulate(const py::object& config_arg, const py::object& gains, std::optional<int> row,
                  std::optional<double> link_length_m, std::optional<double> link_mass_kg,
                  std::optional<double> payload_kg, std::optional<std::string> integrator,
                  bool strict) {
  toolbox::SimulationConfig config =
      ConfigWithOverrides(config_arg, link_length_m, link_mass_kg, payload_kg, integrator, strict);
  if (gains.is_none() && row) throw std::invalid_argument("row: only with gains given as a CSV file");
  if (!gains.is_none()) {
    if (py::isinstance<py::str>(gains) || py::hasattr(gains, "__fspath__")) {
      const std::string name = py::module_::import("os").attr("fspath")(gains).cast<std::string>();
      // row: None unless given (a named set refuses a row, as `sera simulate`).
      config.gains = toolbox::ResolveGains(name, row, config.plant.num_links());
      config.gains_name = name;
    } else {
      if (row) throw std::invalid_argument("row: only with a gains CSV file");
      config.gains = tuning::PidGains::FromVector(gains.cast<Eigen::VectorXd>());
      config.gains_name = "array";
    }
    config.controller = toolbox::ControllerType::kCascadedPid;
  }
  const std::vector<std::string> warnings = toolbox::ValidateSimulationConfig(config);

  tuning::SimulationResult result;
  {
    py::gil_scoped_release release;
    const tuning::ClosedLoopSimulator simulator = config.MakeSimulator();
    auto controller = config.MakeController();
    result = simulator.Run(*controller);
  }
  const std::vector<std::string> columns = TrajectoryColumns(config.plant.num_links());
  Eigen::MatrixXd table = TrajectoryTable(result.trajectory);
  if (static_cast<std::size_t>(table.cols()) != columns.size()) {
    throw std::logic_error("sera.simulate: trajectory.csv has " + std::to_string(columns.size()) +
                           " columns, the trajectory " + std::to_string(table.cols()));
  }
  py::dict out;
  out["metrics"] = FromJson(toolbox::MetricsJson(result));
  out["columns"] = columns;
  out["trajectory"] = std::move(table);
  out["config"] = config.source;
  out["gains"] = config.controller == toolbox::ControllerType::kCascadedPid ? config.gains_name : "none";
  out["integrator"] = tuning::ToString(config.simulation.integrator);
  out["warnings"] = warnings;
  return out;
}

// The PID tuning problem (5.25) of a configuration, built as `sera tune`
// builds it: the config's plant, scenario, nominal model and the tuning
// section's objectives and gain bounds.
std::unique_ptr<tuning::PidTuningProblem> MakePidTuningProblem(
    const py::object& config_arg, std::optional<double> link_length_m,
    std::optional<double> link_mass_kg, std::optional<double> payload_kg,
    std::optional<std::string> integrator, bool strict, std::optional<std::string> objectives) {
  toolbox::SimulationConfig config =
      ConfigWithOverrides(config_arg, link_length_m, link_mass_kg, payload_kg, integrator, strict);
  if (config.controller != toolbox::ControllerType::kCascadedPid) {
    throw std::invalid_argument("controller.type: the tuning problem tunes the cascaded PID; 'none' has no gains");
  }
  TuneOverrides overrides;
  overrides.objectives = objectives;
  ApplyTuneOverrides(config, overrides);
  toolbox::ValidateSimulationConfig(config);
  // As toolbox::MakeTuningProblem builds it (goals, scales, plant cases).
  tuning::PidTuningOptions options;
  options.goals = toolbox::ResolveGoals(config.tuning, config.plant, config.plant_options);
  options.scales = toolbox::ResolveScales(config.tuning.scales, config.plant, config.plant_options);
  options.lower_bounds = config.tuning.gain_lower_bounds;
  options.upper_bounds = config.tuning.gain_upper_bounds;
  return std::make_unique<tuning::PidTuningProblem>(toolbox::MakePlantCases(config), config.controller_options,
                                                    options);
}

// --- sera.learn ---------------------------------------------------------------

// The per-run counts of repeated runs, one NumPy-ready list per field.
// One field of every run as a NumPy array.
template <class Run, class Field>
py::object Column(const std::vector<Run>& runs, Field Run::*field) {
  std::vector<Field> values;
  for (const Run& r : runs) values.push_back(r.*field);
  return py::module_::import("numpy").attr("array")(values);
}

py::dict RunsColumns(const std::vector<learning::RunCounts>& runs) {
  using R = learning::RunCounts;
  py::dict d;
  d["resets"] = Column(runs, &R::resets);
  d["failures"] = Column(runs, &R::failures);
  d["episodes"] = Column(runs, &R::episodes);
  d["total_steps"] = Column(runs, &R::total_steps);
  d["recovery_steps"] = Column(runs, &R::recovery_steps);
  d["episodes_to_converge"] = Column(runs, &R::episodes_to_converge);
  d["greedy_path_length"] = Column(runs, &R::greedy_path_length);
  d["converged"] = Column(runs, &R::converged);
  return d;
}

py::dict LearnReset(const std::string& env_spec, const std::string& method_name,
                    std::optional<int> runs_arg, std::uint64_t seed, int threads,
                    const std::string& boundary, std::optional<int> recovery_limit,
                    std::optional<int> max_steps, std::optional<int> max_episodes,
                    std::optional<int> converge_window, std::optional<double> epsilon,
                    std::optional<double> alpha, std::optional<double> gamma,
                    std::optional<double> q_min) {
  if (boundary != "fail" && boundary != "stay") {
    throw std::invalid_argument("boundary: expected fail or stay, got " + boundary);
  }
  toolbox::LearnEnvironment e = toolbox::ResolveLearnEnvironment(env_spec, boundary == "fail");
  learning::ResetExperimentSettings settings = e.defaults;
  SetIf(recovery_limit, settings.recovery_limit);
  SetIf(max_steps, settings.max_steps);
  SetIf(max_episodes, settings.max_episodes);
  SetIf(converge_window, settings.converge_window);
  SetIf(epsilon, settings.learning.epsilon);
  SetIf(alpha, settings.learning.alpha);
  SetIf(gamma, settings.learning.gamma);
  SetIf(q_min, settings.q_min);
  std::string why;
  if (!settings.IsValid(&why)) throw std::invalid_argument(why);
  const int runs = runs_arg.value_or(e.default_runs);
  if (runs < 1) throw std::invalid_argument("runs: expected >= 1, got " + std::to_string(runs));

  std::vector<learning::ResetMethod> methods;
  if (method_name == "all") {
    for (learning::ResetMethod m : learning::kAllResetMethods) {
      if (m == learning::ResetMethod::kResetPolicy && !learning::StartReachableFromEverywhere(*e.env)) {
        continue;  // as `sera learn reset`: no way back to the start (blocks)
      }
      methods.push_back(m);
    }
  } else if (auto m = learning::ParseResetMethod(method_name)) {
    methods.push_back(*m);
  } else {
    throw std::invalid_argument("method: expected all, standard, fp, msr, srr or reset-policy, got " +
                                method_name);
  }
  const int shortest = models::ShortestPathLength(*e.env);
  std::vector<toolbox::MethodResult> results;
  {
    py::gil_scoped_release release;
    for (learning::ResetMethod m : methods) {
      toolbox::MethodResult r{m, learning::RunResetMethodRepeated(*e.env, m, settings, runs, seed, threads), {}};
      r.summary = learning::SummarizeRuns(m, r.runs, shortest);
      results.push_back(std::move(r));
    }
  }
  py::dict methods_out;
  for (const toolbox::MethodResult& r : results) {
    py::dict d = FromJson(toolbox::MethodJson(r, settings, runs, seed));
    d["per_run"] = RunsColumns(r.runs);
    methods_out[py::str(std::string(learning::MethodName(r.method)))] = d;
  }
  py::dict out;
  out["env"] = py::dict(py::arg("spec") = e.spec, py::arg("description") = e.description,
                        py::arg("states") = e.env->num_states(),
                        py::arg("actions") = e.env->num_actions(),
                        py::arg("shortest_path_length") = shortest);
  out["settings"] = FromJson(toolbox::SettingsJson(settings, runs, seed));
  out["methods"] = methods_out;
  return out;
}

py::dict VolSummaryDict(const learning::VolSummary& s) {
  py::dict d;
  d["runs"] = s.runs;
  d["decisions_to_learn"] = FromJson(toolbox::MeanSdJson(s.decisions_to_learn));
  d["decision_accuracy_pct"] = FromJson(toolbox::MeanSdJson(s.decision_accuracy_pct));
  d["failures"] = FromJson(toolbox::MeanSdJson(s.failures));
  d["forced_learnings"] = FromJson(toolbox::MeanSdJson(s.forced_learnings));
  d["needed_steps"] = FromJson(toolbox::MeanSdJson(s.needed_steps));
  d["decision_accuracy_failure_label_pct"] =
      FromJson(toolbox::MeanSdJson(s.decision_accuracy_failure_label_pct));
  d["learning_episodes"] = FromJson(toolbox::MeanSdJson(s.learning_episodes));
  d["unconverged_learning_phases"] = s.unconverged_learning_phases;
  return d;
}

py::dict VolRunsColumns(const std::vector<learning::VolRun>& runs) {
  using R = learning::VolRun;
  py::dict d;
  d["decisions_to_learn"] = Column(runs, &R::decisions_to_learn);
  d["forced_learnings"] = Column(runs, &R::forced_learnings);
  d["failures"] = Column(runs, &R::failures);
  d["learning_episodes"] = Column(runs, &R::learning_episodes);
  d["needed_steps"] = Column(runs, &R::needed_steps);
  d["decision_accuracy"] = Column(runs, &R::decision_accuracy);
  d["decision_accuracy_failure_label"] = Column(runs, &R::decision_accuracy_failure_label);
  return d;
}

py::dict LearnVol(const std::string& strategy_name, const std::string& model_name, int runs,
                  std::uint64_t seed, int threads, int steps, double change_probability,
                  std::optional<double> epsilon, std::optional<double> safety,
                  std::optional<int> converge_window, std::optional<int> max_learning_episodes,
                  bool relearn_from_scratch) {
  learning::VolSettings settings;
  settings.steps = steps;
  settings.change_probability = change_probability;
  SetIf(epsilon, settings.learning.epsilon);
  SetIf(safety, settings.safety);
  SetIf(converge_window, settings.converge_window);
  SetIf(max_learning_episodes, settings.max_learning_episodes);
  settings.relearn_from_scratch = relearn_from_scratch;
  std::string why;
  if (!settings.IsValid(&why)) throw std::invalid_argument(why);
  if (runs < 1) throw std::invalid_argument("runs: expected >= 1, got " + std::to_string(runs));
  const auto strategy = learning::ParseVolStrategy(strategy_name);
  if (!strategy) {
    throw std::invalid_argument(
        "strategy: expected always, never, optimistic, realistic or pessimistic, got " + strategy_name);
  }
  const auto model = learning::ParseChangeModel(model_name);
  if (!model) throw std::invalid_argument("model: expected mle, nn or bayes, got " + model_name);

  std::vector<learning::VolRun> result;
  {
    py::gil_scoped_release release;
    const models::DynamicBlockStacking env;
    result = learning::RunVolRepeated(env, *strategy, *model, settings, runs, seed, threads);
  }
  py::dict out;
  out["strategy"] = std::string(learning::VolStrategyName(*strategy));
  out["model"] = std::string(learning::ChangeModelName(*model));
  out["summary"] = VolSummaryDict(learning::SummarizeVolRuns(result));
  out["per_run"] = VolRunsColumns(result);
  return out;
}

}  // namespace

void BindSimulate(py::module_& m) {
  m.def("simulate",
        [](const py::object& config, const py::object& gains, Keyword<std::optional<int>, "row"> row,
           Keyword<std::optional<double>, "link_length"> link_length, Keyword<std::optional<double>, "link_mass"> link_mass,
           Keyword<std::optional<double>, "payload"> payload, Keyword<std::optional<std::string>, "integrator"> integrator,
           Keyword<bool, "strict"> strict) {
          return Simulate(config, gains, row.value, link_length.value, link_mass.value, payload.value, integrator.value,
                          strict.value);
        },
        py::arg("config") = py::none(), py::arg("gains") = py::none(),
        py::arg("row") = py::none(), py::arg("link_length") = py::none(), py::arg("link_mass") = py::none(),
        py::arg("payload") = py::none(), py::arg("integrator") = py::none(),
        py::arg("strict") = false,
        R"(One closed-loop run, as `sera simulate`.

config: None (the embedded default: the x500 airframe with rotor limits; the seed's case is
examples/configs/seed_case.yaml), a YAML path, or a dict with the YAML layout, read over the default.
gains: None (the config's), set1..set6, a gains CSV path (row: its data row,
0-based, default 0; refused with a named set), or an array of 3 (6 + n) gains in sera's gain order. link_length (m), link_mass
(kg): every link, plant and controller model; payload (kg): plant only.
integrator: dp54 (default), bs32, rk4, cvode-bdf, cvode-adams, arkode-dp745 or
arkode-bs423. A bad value raises ValueError with
the command's message (the field and its allowed range).

Returns a dict: metrics (as metrics.json), columns (trajectory.csv's header),
trajectory (samples x columns, SI units and radians), config, gains,
integrator, warnings.)");
}

void BindTuningProblem(py::module_& m) {
  py::class_<tuning::PidTuningProblem, solvers::Problem>(m, "PidTuningProblem", R"(The PID auto-tuning problem (5.25) of a configuration, a C++ problem
(evaluated in parallel, without the GIL): 3 (6 + n) gains in, the tuning
section's objectives (g1, g2[, overshoot1]) out, one constraint (the
fraction of the run not completed, > 0 when the simulation diverged).
Arguments as sera.simulate; objectives: "g1,g2" or "g1,g2,overshoot1"
(default: the config's).

    problem = sera.PidTuningProblem(link_length=0.15)
    front = sera.Nsga2(population_size=40, generations=20, num_threads=0).solve(problem))")
      .def(py::init(&MakePidTuningProblem), py::arg("config") = py::none(),
           py::arg("link_length") = py::none(), py::arg("link_mass") = py::none(),
           py::arg("payload") = py::none(), py::arg("integrator") = py::none(),
           py::arg("strict") = false, py::arg("objectives") = py::none())
      .def("gain_names",
           [](const tuning::PidTuningProblem& p) {
             return tuning::PidGains::GainNames(p.simulator().plant().num_links());
           })
      .def(
          "simulate",
          [](const tuning::PidTuningProblem& p, const Eigen::VectorXd& gains) {
            tuning::SimulationResult result;
            {
              py::gil_scoped_release release;
              result = p.Simulate(gains);
            }
            return FromJson(toolbox::MetricsJson(result));
          },
          py::arg("gains"), "The metrics (as metrics.json) of one flight with these gains.")
      .def_property_readonly("diverged_evaluations", &tuning::PidTuningProblem::diverged_evaluations);
}

void BindLearn(py::module_& learn) {
  learn.def("reset",
            [](Keyword<std::string, "env"> env, Keyword<std::string, "method"> method,
               Keyword<std::optional<int>, "runs"> runs, Keyword<std::uint64_t, "seed"> seed,
               Keyword<int, "threads"> threads, Keyword<std::string, "boundary"> boundary,
               Keyword<std::optional<int>, "recovery_limit"> recovery_limit,
               Keyword<std::optional<int>, "max_steps"> max_steps, Keyword<std::optional<int>, "max_episodes"> max_episodes,
               Keyword<std::optional<int>, "converge_window"> converge_window,
               Keyword<std::optional<double>, "epsilon"> epsilon, Keyword<std::optional<double>, "alpha"> alpha,
               Keyword<std::optional<double>, "gamma"> gamma, Keyword<std::optional<double>, "q_min"> q_min) {
              return LearnReset(env.value, method.value, runs.value, seed.value, threads.value, boundary.value,
                                recovery_limit.value, max_steps.value, max_episodes.value, converge_window.value,
                                epsilon.value, alpha.value, gamma.value, q_min.value);
            },
            py::arg("env") = "maze4", py::arg("method") = "all",
            py::arg("runs") = py::none(), py::arg("seed") = 1, py::arg("threads") = 0,
            py::arg("boundary") = "fail", py::arg("recovery_limit") = py::none(),
            py::arg("max_steps") = py::none(), py::arg("max_episodes") = py::none(),
            py::arg("converge_window") = py::none(), py::arg("epsilon") = py::none(),
            py::arg("alpha") = py::none(), py::arg("gamma") = py::none(),
            py::arg("q_min") = py::none(),
            R"(The reset strategies of seed ch. 4, as `sera learn reset`.

env: maze4, maze11, blocks or a maze file; method: all, standard, fp, msr,
srr or reset-policy; runs: seeded runs (default 50 mazes, 20 blocks), run i
seeded with stream i of seed; threads: OpenMP threads (0: all; results do
not depend on it). Unset settings keep the environment's seed values.

Returns a dict: env, settings, methods (per method: the statistics of
results.json's entry and per_run, one array per count with one entry per run).)");
  learn.def("vol",
            [](Keyword<std::string, "strategy"> strategy, Keyword<std::string, "model"> model, Keyword<int, "runs"> runs,
               Keyword<std::uint64_t, "seed"> seed, Keyword<int, "threads"> threads, Keyword<int, "steps"> steps,
               Keyword<double, "change_probability"> change_probability,
               Keyword<std::optional<double>, "epsilon"> epsilon, Keyword<std::optional<double>, "safety"> safety,
               Keyword<std::optional<int>, "converge_window"> converge_window,
               Keyword<std::optional<int>, "max_learning_episodes"> max_learning_episodes,
               Keyword<bool, "relearn_from_scratch"> relearn_from_scratch) {
              return LearnVol(strategy.value, model.value, runs.value, seed.value, threads.value, steps.value,
                              change_probability.value, epsilon.value, safety.value, converge_window.value,
                              max_learning_episodes.value, relearn_from_scratch.value);
            },
            py::arg("strategy") = "realistic", py::arg("model") = "mle",
            py::arg("runs") = 20, py::arg("seed") = 1, py::arg("threads") = 0,
            py::arg("steps") = 100, py::arg("change_probability") = 0.3,
            py::arg("epsilon") = py::none(), py::arg("safety") = py::none(),
            py::arg("converge_window") = py::none(), py::arg("max_learning_episodes") = py::none(),
            py::arg("relearn_from_scratch") = false,
            R"(Value of learning on the dynamic block stacking (seed ch. 3), one row of
`sera learn vol`.

strategy: always, never, optimistic, realistic or pessimistic; model: mle,
nn or bayes (ignored by always/never); change_probability: p_e; steps: T.

Returns a dict: strategy, model, summary (mean, sd, min, max, n per
statistic, as results.json), per_run (one array per count, one entry per run).)");
}

}  // namespace sera::python
