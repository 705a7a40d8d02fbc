// sera.learn.reflect: the self-reflective study of seed ch. 2
// (toolbox::RunReflectStudy, the library call under `sera learn reflect`),
// returning its results as Python objects. A case and an execution carry
// the keys of the command's results.json (angles in degrees there, as the
// file; every other quantity SI), so the two can be read side by side.
#include <cmath>
#include "sera/models/angles.h"
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <pybind11/stl.h>

#include "bindings.h"
#include "keyword_arg.h"
#include "sera/learning/necessity_degree.h"
#include "sera/learning/termination_criterion.h"
#include "sera/toolbox/jobs/reflect_alpha_roc.h"
#include "sera/toolbox/jobs/reflect_study.h"

namespace py = pybind11;

namespace sera::python {
namespace {
using models::kRadToDeg;


// A crashed execution's TC is +infinity; kept as float('inf') here.
py::dict Execution(const learning::TaskExecution& e) {
  py::dict d;
  d["max_abs_roll_deg"] = e.reading.max_abs_roll_rad * kRadToDeg;
  d["max_abs_pitch_deg"] = e.reading.max_abs_pitch_rad * kRadToDeg;
  d["cog_change_m"] = e.reading.cog_change_m;
  d["end_effector_change_m"] = e.reading.end_effector_change_m;
  d["settling_time_s"] = e.outcome.settling_time_s;
  d["settled"] = e.outcome.settled;
  d["failed"] = e.outcome.crashed;
  d["performance"] = e.outcome.performance;
  return d;
}

py::dict Case(const toolbox::ReflectCase& c) {
  const learning::ReflectionReport& r = c.report;
  py::list history;
  for (const learning::TcCheck& h : r.tc_history) history.append(py::make_tuple(h.episode, h.tc));
  py::dict d;
  d["run"] = c.run;
  d["from_kg"] = c.from_kg;
  d["weight_kg"] = c.weight_kg;
  d["alpha"] = r.alpha;
  d["new_situation"] = r.new_situation;
  d["episode_max"] = r.episode_max;
  d["episodes"] = r.episodes;
  d["failures"] = r.failures;
  d["tc"] = r.tc;
  d["tc_before"] = r.tc_before;
  d["status"] = std::string(learning::ReflectionStatusName(r.status));
  d["converged"] = r.converged;
  d["monitored"] = Execution(r.monitored);
  d["deployed"] = Execution(r.deployed);
  d["tc_history"] = history;
  return d;
}

template <class T, class F>
py::list Each(const std::vector<T>& v, F f) {
  py::list l;
  for (const T& x : v) l.append(f(x));
  return l;
}

py::list Cases(const std::vector<std::vector<toolbox::ReflectCase>>& runs) {
  return Each(runs, [](const std::vector<toolbox::ReflectCase>& run) { return Each(run, Case); });
}

py::list Executions(const std::vector<std::vector<learning::TaskExecution>>& runs,
                    const toolbox::ReflectStudySettings& s) {
  return Each(runs, [&s](const std::vector<learning::TaskExecution>& run) {
    return Each(run, [&s](const learning::TaskExecution& e) {
      py::dict d = Execution(e);
      d["alpha"] = learning::NecessityDegree(e.reading, s.reflection.necessity);
      return d;
    });
  });
}

py::dict Series(const toolbox::FlightSeries& f) {
  py::module_ np = py::module_::import("numpy");
  py::dict d;
  d["t_s"] = np.attr("array")(f.t);
  d["eta1_rad"] = np.attr("array")(f.eta1);
  d["z_m"] = np.attr("array")(f.z);
  d["level_kg"] = np.attr("array")(f.level);
  return d;
}

struct ReflectArgs {
  std::string study;
  std::optional<std::vector<double>> weights, levels;
  std::optional<double> designed_payload, duration, episode_scale, alpha_th, tc_th, max_payload_step,
      max_payload_limit;
  std::optional<std::string> gains, relearn, thresholds;
  std::optional<double> dcq_e;
  std::optional<long long> episode_max_init, always_cap;
  int runs = 1;
  std::uint64_t seed = 1;
  int threads = 0;
};

py::dict Reflect(const ReflectArgs& a) {
  toolbox::ReflectStudies studies;
  studies.independent = a.study == "independent" || a.study == "all";
  studies.mission = a.study == "mission" || a.study == "all";
  studies.max_payload = a.study == "max-payload" || a.study == "all";
  if (!studies.independent && !studies.mission && !studies.max_payload)
    throw std::invalid_argument("study: expected independent, mission, max-payload or all, got " + a.study);
  if (a.relearn && *a.relearn != "warm" && *a.relearn != "fresh")
    throw std::invalid_argument("relearn: expected warm or fresh, got " + *a.relearn);
  toolbox::ReflectStudySettings s;  // Table 2.2 defaults, then the thresholds named as the command names them
  const toolbox::NecessityThresholds pair = toolbox::NamedThresholds(a.thresholds.value_or("measured"), "thresholds");
  s.reflection.necessity.cog_change_e_m = pair.cog_change_e_m;
  s.reflection.necessity.alpha_threshold = pair.alpha_threshold;
  SetIf(a.dcq_e, s.reflection.necessity.cog_change_e_m);
  SetIf(a.weights, s.weights);
  SetIf(a.levels, s.task.levels);
  SetIf(a.designed_payload, s.designed_payload_kg);
  SetIf(a.duration, s.task.duration_s);
  SetIf(a.episode_scale, s.episode_scale);
  SetIf(a.alpha_th, s.reflection.necessity.alpha_threshold);
  SetIf(a.tc_th, s.reflection.termination.tc_threshold);
  SetIf(a.max_payload_step, s.max_payload_step_kg);
  SetIf(a.max_payload_limit, s.max_payload_limit_kg);
  SetIf(a.gains, s.task.gains);
  SetIf(a.episode_max_init, s.reflection.episode_max_init);
  SetIf(a.always_cap, s.always_relearn_cap);
  if (a.relearn) s.reflection.relearn_fresh = *a.relearn == "fresh";
  s.runs = a.runs;
  s.seed = a.seed;
  s.threads = a.threads;
  s.Validate();

  toolbox::ReflectStudyResult r;
  {
    py::gil_scoped_release release;
    r = toolbox::RunReflectStudy(s, studies, nullptr);
  }
  py::module_ np = py::module_::import("numpy");
  py::dict out;
  out["settings"] = py::dict(
      py::arg("study") = a.study, py::arg("weights") = s.weights, py::arg("levels") = s.task.levels,
      py::arg("designed_payload_kg") = s.designed_payload_kg, py::arg("duration_s") = s.task.duration_s,
      py::arg("gains") = s.task.gains, py::arg("alpha_th") = s.reflection.necessity.alpha_threshold,
      py::arg("tc_th") = s.reflection.termination.tc_threshold, py::arg("episode_scale") = s.episode_scale,
      py::arg("episode_max_init_scaled") = s.ScaledEpisodeMaxInit(),
      py::arg("always_cap_scaled") = s.ScaledAlwaysRelearnCap(), py::arg("runs") = s.runs,
      py::arg("seed") = s.seed);
  out["pretrain"] = py::dict(py::arg("episodes") = np.attr("array")(r.pretrain_episodes),
                             py::arg("converged") = np.attr("array")(r.pretrain_converged, py::arg("dtype") = "bool"));
  if (studies.independent) {
    py::list table23;
    const std::vector<toolbox::TerminationVariant> variants = toolbox::Table23Variants();
    for (size_t v = 0; v < r.table23.size() && v < variants.size(); ++v) {
      table23.append(py::dict(py::arg("c1") = variants[v].c1, py::arg("c2") = variants[v].c2,
                              py::arg("tc_threshold") = variants[v].tc_threshold,
                              py::arg("cases") = Cases(r.table23[v])));
    }
    out["independent"] = py::dict(py::arg("monitor") = Executions(r.monitor, s), py::arg("table23") = table23);
  }
  if (studies.mission) {
    out["mission"] =
        py::dict(py::arg("start") = Each(r.mission_start, Execution), py::arg("reflective") = Cases(r.mission_reflective),
                 py::arg("always") = Cases(r.mission_always), py::arg("series") = Each(r.mission_series, Series),
                 py::arg("retest") = Executions(r.retest, s));
  }
  if (studies.max_payload) {
    out["max_payload"] = py::dict(py::arg("max_payload_kg") = np.attr("array")(r.max_payload_kg),
                                  py::arg("search") = Cases(r.max_payload_search));
  }
  return out;
}

}  // namespace

void BindReflect(py::module_& learn) {
  learn.def(
      "reflect",
      [](Keyword<std::string, "study"> study, Keyword<std::optional<std::vector<double>>, "weights"> weights,
         Keyword<std::optional<std::vector<double>>, "levels"> levels,
         Keyword<std::optional<double>, "designed_payload"> designed_payload,
         Keyword<std::optional<double>, "duration"> duration, Keyword<std::optional<double>, "episode_scale"> episode_scale,
         Keyword<std::optional<std::string>, "thresholds"> thresholds, Keyword<std::optional<double>, "dcq_e"> dcq_e,
         Keyword<std::optional<double>, "alpha_th"> alpha_th, Keyword<std::optional<double>, "tc_th"> tc_th,
         Keyword<std::optional<std::string>, "gains"> gains, Keyword<std::optional<std::string>, "relearn"> relearn,
         Keyword<std::optional<long long>, "episode_max_init"> episode_max_init,
         Keyword<std::optional<long long>, "always_cap"> always_cap,
         Keyword<std::optional<double>, "max_payload_step"> max_payload_step,
         Keyword<std::optional<double>, "max_payload_limit"> max_payload_limit, Keyword<int, "runs"> runs,
         Keyword<std::uint64_t, "seed"> seed, Keyword<int, "threads"> threads) {
        ReflectArgs a;
        a.study = study.value;
        a.weights = weights.value;
        a.levels = levels.value;
        a.designed_payload = designed_payload.value;
        a.duration = duration.value;
        a.episode_scale = episode_scale.value;
        a.thresholds = thresholds.value;
        a.dcq_e = dcq_e.value;
        a.alpha_th = alpha_th.value;
        a.tc_th = tc_th.value;
        a.gains = gains.value;
        a.relearn = relearn.value;
        a.episode_max_init = episode_max_init.value;
        a.always_cap = always_cap.value;
        a.max_payload_step = max_payload_step.value;
        a.max_payload_limit = max_payload_limit.value;
        a.runs = runs.value;
        a.seed = seed.value;
        a.threads = threads.value;
        return Reflect(a);
      },
      py::arg("study") = "all", py::kw_only(), py::arg("weights") = py::none(), py::arg("levels") = py::none(),
      py::arg("designed_payload") = py::none(), py::arg("duration") = py::none(),
      py::arg("episode_scale") = py::none(), py::arg("thresholds") = py::none(), py::arg("dcq_e") = py::none(),
      py::arg("alpha_th") = py::none(), py::arg("tc_th") = py::none(),
      py::arg("gains") = py::none(), py::arg("relearn") = py::none(), py::arg("episode_max_init") = py::none(),
      py::arg("always_cap") = py::none(), py::arg("max_payload_step") = py::none(),
      py::arg("max_payload_limit") = py::none(), py::arg("runs") = 1, py::arg("seed") = 1, py::arg("threads") = 0,
      R"(The self-reflective strategy of seed ch. 2 on the payload task, as
`sera learn reflect` (the same library call; the other settings keep
Table 2.2's values).

study: independent, mission, max-payload or all. weights (kg, strictly
increasing), levels (the MDP's feed-forward levels, kg), designed_payload (kg),
duration (s), episode_scale ((0, 1], multiplies every episode budget),
thresholds (measured, the default: dCQ_e 0.01 m and alpha_th 0.2 from the
alpha-ROC; seed: Table 2.2's 0.15 m and 0.5), dcq_e (m) and alpha_th (each
wins over thresholds), tc_th, gains (the execution layer's set), relearn (warm or fresh),
episode_max_init, always_cap, max_payload_step, max_payload_limit (kg), runs,
seed, threads (0: all cores; results do not depend on it). A bad value raises
ValueError naming the command's option (--weights, --alpha-th, ...).

Returns a dict: settings; pretrain (episodes, converged: one per run);
independent (monitor[run][weight]: the 0.1 kg policy's execution with its
alpha; table23: per (c1, c2, TC_th) variant, cases[run][weight]); mission
(start[run], reflective[run][change], always[run][change], series[weight]
of run 0: t_s, eta1_rad, z_m, level_kg; retest[run][weight]); max_payload
(max_payload_kg per run, -1 when none; search[run]). A case has the keys of
results.json (alpha, new_situation, episode_max, episodes, failures, tc
(inf when crashed), status, monitored, deployed, tc_history, ...).)");
}

}  // namespace sera::python
