// sera.tune: the library function behind `sera tune` (toolbox::TuneCase), with
// the command's overrides and its checkpoint/resume, returning the front as
// NumPy arrays and records, A, B, the knee and the summary. TuneCase writes
// the same run folder as the command (config.yaml, pareto.csv, summary.json,
// plots), so a Python run and a command-line run can be compared file by file.
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "keyword_arg.h"
#include "interrupt_observer.h"
#include "python_config.h"
#include "sera/toolbox/jobs/tune_case.h"

namespace py = pybind11;

namespace sera::python {
namespace {

// The goal values of a row in pareto.csv's goal order (objectives first,
// then hard goals); NaN for a row that diverged (it has none).
Eigen::VectorXd GoalRow(const toolbox::ScoredGains& s, const std::vector<int>& order) {
  Eigen::VectorXd v(order.size());
  for (size_t i = 0; i < order.size(); ++i)
    v[i] = s.flies() ? s.evaluation.goal_values[order[i]] : std::numeric_limits<double>::quiet_NaN();
  return v;
}

// pareto.csv's cells as Python values: numbers as float (empty: None),
// within_rotor_limits as bool, the status and the misses as str.
py::list Records(const tuning::PidTuningProblem& problem, const std::vector<toolbox::ScoredGains>& rows) {
  const std::vector<std::string> columns = toolbox::ParetoColumns(problem);
  py::list records;
  for (const toolbox::ScoredGains& s : rows) {
    const std::vector<std::string> cells = toolbox::ParetoRow(problem, s);
    py::dict record;
    for (size_t c = 0; c < columns.size() && c < cells.size(); ++c) {
      if (columns[c] == "status" || columns[c] == "hard_goals_missed") {
        record[py::str(columns[c])] = cells[c];
      } else if (columns[c] == "within_rotor_limits") {
        record[py::str(columns[c])] = cells[c].empty() ? py::object(py::none()) : py::bool_(cells[c] == "true");
      } else {
        record[py::str(columns[c])] = cells[c].empty() ? py::object(py::none()) : py::float_(std::stod(cells[c]));
      }
    }
    records.append(record);
  }
  return records;
}

// Rows as arrays (one row per gain set).
py::dict Table(const tuning::PidTuningProblem& problem, const std::vector<toolbox::ScoredGains>& rows,
               const std::vector<int>& order, const std::vector<std::vector<std::string>>& misses) {
  const Eigen::Index k = static_cast<Eigen::Index>(rows.size());
  Eigen::MatrixXd gains(k, problem.NumVariables()), objectives(k, problem.NumObjectives()),
      goals(k, static_cast<Eigen::Index>(order.size()));
  Eigen::VectorXd violation(k);
  std::vector<bool> flies, meets;
  std::vector<std::string> names;
  for (Eigen::Index r = 0; r < k; ++r) {
    const toolbox::ScoredGains& s = rows[r];
    gains.row(r) = s.gains.transpose();
    objectives.row(r) = s.objectives.transpose();
    goals.row(r) = GoalRow(s, order).transpose();
    violation[r] = s.constraint_violation;
    flies.push_back(s.flies());
    meets.push_back(s.meets_hard_goals());
    names.push_back(s.name);
  }
  py::module_ np = py::module_::import("numpy");
  py::dict d;
  d["names"] = names;
  d["gains"] = gains;
  d["objectives"] = objectives;
  d["goals"] = goals;
  d["constraint_violation"] = violation;
  d["flies"] = np.attr("array")(flies, py::arg("dtype") = "bool");
  d["meets_hard_goals"] = np.attr("array")(meets, py::arg("dtype") = "bool");
  d["records"] = Records(problem, rows);
  d["hard_goals_missed"] = misses;  // per row, each miss in words with its numbers
  return d;
}

py::object Row(int row) { return row < 0 ? py::object(py::none()) : py::object(py::int_(row)); }

py::dict Tune(const py::object& config_arg, const std::optional<std::string>& out, const TuneOverrides& overrides,
              std::optional<double> link_length_m, std::optional<double> link_mass_kg,
              std::optional<double> payload_kg, bool strict, int threads, const std::optional<std::string>& checkpoint,
              bool resume, bool overwrite) {
  if (overrides.payloads && payload_kg)
    throw std::invalid_argument("payload: payloads= already sets one payload per plant; give one of them");
  toolbox::SimulationConfig config =
      ConfigWithOverrides(config_arg, link_length_m, link_mass_kg, payload_kg, std::nullopt, strict);
  ApplyTuneOverrides(config, overrides);
  const std::vector<std::string> warnings = toolbox::ValidateSimulationConfig(config);

  toolbox::TuneCaseSettings settings;
  settings.threads = threads;
  settings.checkpoint = checkpoint.value_or("");
  settings.resume = resume;
  settings.overwrite = overwrite;
  settings.config_path = ConfigPath(config_arg);
  InterruptObserver interrupt;
  settings.make_observers = [&interrupt](const tuning::PidTuningProblem&) {
    return std::vector<solvers::Nsga2Observer*>{&interrupt};
  };
  toolbox::TuneCaseResult r;
  {
    py::gil_scoped_release release;
    r = toolbox::TuneCase(config, settings, out.value_or(""));
  }
  // The run folder (and the checkpoint) are written: Ctrl-C now reaches Python.
  interrupt.RethrowIfInterrupted();
  if (!r.checkpoint_error.empty()) throw std::runtime_error(r.checkpoint_error);

  // The problem TuneCase solved, rebuilt for its names and column order.
  const tuning::PidTuningProblem problem = toolbox::MakeTuningProblem(config);
  std::vector<int> order = problem.objective_goals();
  order.insert(order.end(), problem.constraint_goals().begin(), problem.constraint_goals().end());
  std::vector<std::string> goal_names;
  for (int i : order) goal_names.push_back(problem.goals()[i].Name());

  py::dict result;
  result["out_dir"] = r.out_dir.string();
  result["gain_names"] = tuning::PidGains::GainNames(config.plant.num_links());
  result["objective_names"] = r.objective_names;
  result["goal_names"] = goal_names;
  result["columns"] = toolbox::ParetoColumns(problem);
  result["front"] = Table(problem, r.front, order, r.front_misses);
  result["manual"] = Table(problem, r.manual, order, r.manual_misses);
  result["a"] = Row(r.point_a);
  result["b"] = Row(r.point_b);
  result["knee"] = Row(r.knee);
  result["chosen_among_feasible"] = r.chosen_among_feasible;
  result["hypervolume_reference"] = r.hypervolume_reference;
  result["diverged_evaluations"] = r.diverged_evaluations;
  result["summary"] = r.summary;
  std::ifstream summary_json(r.out_dir / "summary.json");
  result["report"] = FromJson(nlohmann::json::parse(summary_json));
  result["plot_note"] = r.plotted ? std::string() : r.plot_note;
  std::vector<std::string> all_warnings = warnings;  // the config's, then the rows' rotor warnings
  all_warnings.insert(all_warnings.end(), r.warnings.begin(), r.warnings.end());
  result["warnings"] = all_warnings;
  return result;
}

}  // namespace

void BindTune(py::module_& m) {
  m.def(
      "tune",
      [](const py::object& config, const py::object& out, Keyword<std::optional<int>, "population"> population,
         Keyword<std::optional<int>, "generations"> generations, Keyword<std::optional<std::uint64_t>, "seed"> seed,
         Keyword<std::optional<std::string>, "objectives"> objectives,
         Keyword<std::optional<std::string>, "payloads"> payloads,
         Keyword<std::optional<std::string>, "initial_population"> initial_population,
         Keyword<std::optional<double>, "link_length"> link_length, Keyword<std::optional<double>, "link_mass"> link_mass,
         Keyword<std::optional<double>, "payload"> payload, Keyword<bool, "strict"> strict,
         Keyword<int, "threads"> threads, const py::object& checkpoint, Keyword<bool, "resume"> resume,
         Keyword<bool, "overwrite"> overwrite) {
        const TuneOverrides o{population.value, generations.value, seed.value, objectives.value, payloads.value,
                              initial_population.value};
        return Tune(config, OptionalPath(out, "out"), o, link_length.value, link_mass.value, payload.value, strict.value,
                    threads.value, OptionalPath(checkpoint, "checkpoint"), resume.value, overwrite.value);
      },
      py::arg("config") = py::none(), py::kw_only(), py::arg("out") = py::none(),
      py::arg("population") = py::none(), py::arg("generations") = py::none(), py::arg("seed") = py::none(),
      py::arg("objectives") = py::none(), py::arg("payloads") = py::none(),
      py::arg("initial_population") = py::none(), py::arg("link_length") = py::none(),
      py::arg("link_mass") = py::none(), py::arg("payload") = py::none(), py::arg("strict") = false,
      py::arg("threads") = 0, py::arg("checkpoint") = py::none(), py::arg("resume") = false,
      py::arg("overwrite") = false,
      R"(NSGA-II auto-tuning of the PID gains, as `sera tune` (the same library
call, the same run folder, the same front for the same seed).

config: None (the embedded default: the x500 airframe with rotor limits; the seed's case is
examples/configs/seed_case.yaml), a YAML path, or a dict with the YAML layout, read over the default.
out: the run folder (str or path; default runs/tune-<timestamp>); it must not hold an
earlier run unless overwrite=True (then files of the same name are replaced). population, generations, seed, objectives ("tracking,smoothness",
"g1,g2[,overshoot1]"), payloads ("0,0.1,0.2": robust tuning),
initial_population (a gains CSV, set names or "none"; default "config", the config's own gains), link_length (m), link_mass (kg),
payload (kg), strict: as the command's options. threads: OpenMP threads (0:
all cores; the front does not depend on it). checkpoint: write NSGA-II's state
there after each generation; resume=True continues from it (same problem and
settings, generations may grow); overwrite=True replaces an existing one
and writes into a non-empty out.
The GIL is released while it runs; Ctrl-C stops after the current generation
(the folder and checkpoint are written) and raises KeyboardInterrupt. A bad
value raises ValueError naming the field.

Returns a dict: out_dir; gain_names, objective_names, goal_names, columns
(pareto.csv's header); front and manual (set4, set3, set2, set1), each with
names, gains (rows x gains), objectives, goals (NaN where a row diverged),
constraint_violation, flies, meets_hard_goals, hard_goals_missed (per row, a
list of the hard goals missed in words with their numbers) and records
(pareto.csv's rows as dicts); a, b, knee (front rows, None when no row flies);
chosen_among_feasible; hypervolume_reference; diverged_evaluations; summary
(sera.Summary); report (summary.json); plot_note; warnings.)");
}

}  // namespace sera::python
