#include "sera/toolbox/jobs/reflect_alpha_roc.h"

#include <omp.h>

#include <cmath>
#include <exception>
#include <mutex>
#include <stdexcept>

#include "sera/learning/necessity_degree.h"
#include "sera/learning/random.h"
#include "sera/models/field_error.h"
#include "sera/solvers/thread_count.h"

namespace sera::toolbox {
namespace {

using models::FieldGot;

// One run's samples: a policy per payload of the grid, flown at every payload.
std::vector<AlphaSample> RocRun(const AlphaRocSettings& s, int run, int from) {
  const double from_kg = s.payloads[from];
  PayloadReflectionTask task(s.task, from_kg);
  learning::Rng rng(learning::StreamSeed(s.seed, 2000000ull + 1000ull * run + static_cast<std::uint64_t>(from)));
  task.Pretrain(s.pretrain_episodes, rng);
  learning::TerminationParameters tp = s.reflection.termination;
  const learning::TerminationParameters refs = task.Termination();
  tp.position_ref_m = refs.position_ref_m;
  tp.end_effector_ref_m = refs.end_effector_ref_m;
  std::vector<AlphaSample> out;
  for (double at_kg : s.flown_payloads) {
    task.SetPayload(at_kg);
    const learning::TaskExecution e = task.ExecuteGreedy();
    AlphaSample x;
    x.run = run;
    x.from_kg = from_kg;
    x.at_kg = at_kg;
    x.reading = e.reading;
    x.tc = learning::TerminationCriterion(e.outcome, tp);
    x.fails = e.outcome.crashed || x.tc > tp.tc_threshold;
    out.push_back(x);
  }
  return out;
}

}  // namespace

std::vector<double> AlphaRocSettings::FineGrid() {
  std::vector<double> g;
  for (int i = 0; i <= 35; ++i) g.push_back(i / 100.0);
  return g;
}

double Confusion::tpr() const {
  const int p = true_positive + false_negative;
  return p == 0 ? 0.0 : static_cast<double>(true_positive) / p;
}

double Confusion::fpr() const {
  const int n = false_positive + true_negative;
  return n == 0 ? 0.0 : static_cast<double>(false_positive) / n;
}

void AlphaRocSettings::Validate() const {
  task.Validate();
  std::string why;
  if (!reflection.IsValid(&why)) throw std::invalid_argument(why);
  if (payloads.empty()) throw std::invalid_argument("--roc-payloads: expected at least one payload (kg)");
  for (const std::vector<double>* list : {&payloads, &flown_payloads}) {
    if (list->empty()) throw std::invalid_argument("--roc-payloads: expected at least one payload (kg)");
    for (double m : *list) {
      if (!(std::isfinite(m) && m >= 0.0 && m <= 10.0)) throw std::invalid_argument(FieldGot("--roc-payloads", "[0, 10] kg", m));
    }
  }
  for (double d : cog_change_e_m) {
    if (!(std::isfinite(d) && d > 0.0)) throw std::invalid_argument(FieldGot("--roc-dcq-e", "> 0 m", d));
  }
  if (pretrain_episodes < 1) throw std::invalid_argument(FieldGot("--episode-scale", "a pre-training budget >= 1", pretrain_episodes));
  if (runs < 2 || runs > 10000) throw std::invalid_argument(FieldGot("--runs", "2..10000 for alpha-roc", runs));
  if (calibration_runs < 1 || calibration_runs >= runs) {
    throw std::invalid_argument(FieldGot("--roc-calibration-runs", "1..runs - 1", calibration_runs));
  }
  if (!solvers::ValidThreadCount(threads)) throw std::invalid_argument(solvers::ThreadCountError("--threads", threads));
}

std::vector<double> AlphaThresholdGrid() {
  std::vector<double> g;
  for (int i = 0; i <= 100; ++i) g.push_back(i / 100.0);
  return g;
}

Confusion ConfusionOf(const std::vector<AlphaSample>& samples, const learning::NecessityDegreeParameters& necessity,
                      double cog_change_e_m, double alpha_threshold, int first_run, int end_run) {
  learning::NecessityDegreeParameters p = necessity;
  p.cog_change_e_m = cog_change_e_m;
  Confusion c;
  c.cog_change_e_m = cog_change_e_m;
  c.alpha_threshold = alpha_threshold;
  for (const AlphaSample& x : samples) {
    if (x.run < first_run || x.run >= end_run) continue;
    const bool predicted = learning::IsNewSituation(learning::NecessityDegree(x.reading, p), alpha_threshold);
    if (x.fails) {
      (predicted ? c.true_positive : c.false_negative) += 1;
    } else {
      (predicted ? c.false_positive : c.true_negative) += 1;
    }
  }
  return c;
}

AlphaRocResult RunAlphaRoc(const AlphaRocSettings& settings) {
  settings.Validate();
  AlphaRocResult r;
  r.settings = settings;
  const int np = static_cast<int>(settings.payloads.size());
  std::vector<std::vector<AlphaSample>> parts(static_cast<std::size_t>(settings.runs) * np);
  std::exception_ptr error;
  std::mutex guard;
  const int threads = settings.threads > 0 ? settings.threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int i = 0; i < settings.runs * np; ++i) {
    try {
      parts[i] = RocRun(settings, i / np, i % np);
    } catch (...) {
      std::lock_guard<std::mutex> lock(guard);
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
  for (const auto& part : parts) r.samples.insert(r.samples.end(), part.begin(), part.end());
  const learning::NecessityDegreeParameters& n = settings.reflection.necessity;
  const int cal = settings.calibration_runs;
  double best_j = -2.0;
  for (double d : settings.cog_change_e_m) {
    for (double th : AlphaThresholdGrid()) {
      const Confusion c = ConfusionOf(r.samples, n, d, th, 0, cal);
      r.roc.push_back(c);
      // Ties keep the first: the loosest ΔC_Qe, then the lowest α_th.
      if (c.tpr() - c.fpr() > best_j + 1e-12) {
        best_j = c.tpr() - c.fpr();
        r.chosen = c;
      }
    }
  }
  r.chosen_held_out = ConfusionOf(r.samples, n, r.chosen.cog_change_e_m, r.chosen.alpha_threshold, cal, settings.runs);
  r.seed_held_out = ConfusionOf(r.samples, n, 0.15, 0.5, cal, settings.runs);
  return r;
}

NecessityThresholds SeedThresholds() {
  const learning::NecessityDegreeParameters table_2_2;
  return {table_2_2.cog_change_e_m, table_2_2.alpha_threshold};
}

NecessityThresholds NamedThresholds(const std::string& name, const std::string& option) {
  if (name == "measured") return MeasuredThresholds();
  if (name == "seed") return SeedThresholds();
  throw std::invalid_argument(option + ": expected measured or seed, got '" + name + "'");
}

AlphaRocSettings MeasuredThresholdsRoc() {
  AlphaRocSettings s;
  s.seed = 101;
  s.pretrain_episodes = 1000;  // 10000 x --episode-scale 0.1
  s.runs = 10;
  s.calibration_runs = 5;
  return s;
}

NecessityThresholds MeasuredThresholds() {
  // `sera learn reflect --study alpha-roc --runs 10 --episode-scale 0.1 --seed 101`
  // (2026-12-24, branch h16-missions) printed:
  //   chosen on the calibration runs  dCQ_e 0.01 alpha_th 0.2  fails: predicted 1290, missed 80 |
  //                                   succeeds: false alarm 0, kept 70 (TPR 0.942, FPR 0.000)
  //   chosen, on the held-out runs    the same counts
  //   seed defaults, held-out runs    dCQ_e 0.15 alpha_th 0.5  predicted 795, missed 575 (TPR 0.580)
  // (2740 of 2880 flights fail). The test MeasuredThresholds.AreWhatTheRocChoosesOnItsSeparateSeed
  // re-runs the choice.
  return {0.01, 0.2};
}

}  // namespace sera::toolbox
