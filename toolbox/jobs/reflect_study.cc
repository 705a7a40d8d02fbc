#include "sera/toolbox/jobs/reflect_study.h"

#include "sera/models/field_error.h"
#include "sera/toolbox/io/csv_table.h"
#include <omp.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "sera/learning/random.h"
#include "sera/solvers/thread_count.h"

namespace sera::toolbox {
namespace {

using models::FailWith;
using models::FieldGot;

// The CLI option of a settings field named in a learning-layer message.
std::string AsOption(std::string why) {
  static const std::pair<const char*, const char*> kOptions[] = {
      {"alpha_threshold", "--alpha-th"}, {"tc_threshold_max", "--tc-th-max"},
      {"tc_threshold", "--tc-th"},       {"cog_change_e", "--dcq-e"},
      {"end_effector_change_e", "--de-e"}, {"phi_e", "--phi-e-deg"},
      {"theta_e", "--theta-e-deg"},      {"c1", "--c1"},
      {"c2", "--c2"},                    {"b", "--b"},
      {"tc_check_every", "--tc-check-every"}, {"settling_time_ref", "--ts-ref"},
      {"a1", "--a"}, {"a2", "--a"}, {"a3", "--a"}, {"a4", "--a"},
      {"gamma", "--gamma"}, {"epsilon", "--epsilon"}, {"ridge", "--ridge"},
      {"replay_capacity", "--replay"}, {"fits_per_episode", "--fits"},
      {"convergence_tolerance", "--converge-tol"}, {"convergence_window", "--converge-window"},
      {"floor_tolerance", "--floor-tolerance"}, {"beta1", "--beta"}, {"beta2", "--beta"},
      {"beta3", "--beta"}};
  for (const auto& [field, option] : kOptions) {
    const std::string prefix = std::string(field) + ":";
    if (why.rfind(prefix, 0) == 0) return std::string(option) + why.substr(std::string(field).size());
  }
  return why;
}

long long Scaled(long long n, double scale) {
  return std::max<long long>(1, std::llround(static_cast<double>(n) * scale));
}

// The reflection settings of a case: scaled budget, the task's references.
learning::SelfReflectionSettings CaseSettings(const ReflectStudySettings& s,
                                              const PayloadReflectionTask& task) {
  learning::SelfReflectionSettings r = s.reflection;
  r.episode_max_init = s.ScaledEpisodeMaxInit();
  const learning::TerminationParameters refs = task.Termination();
  r.termination.position_ref_m = refs.position_ref_m;
  r.termination.end_effector_ref_m = refs.end_effector_ref_m;
  return r;
}

// Runs body(i) for i in [0, n) on the study's threads, reporting progress.
template <class Body>
void ParallelFor(int n, int threads, const std::string& what, const ReflectProgress& progress,
                 Body body) {
  std::atomic<int> done{0};
  std::mutex report;
  std::exception_ptr error;
  if (progress) progress(what, 0, n);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads > 0 ? threads : omp_get_max_threads())
  for (int i = 0; i < n; ++i) {
    try {
      body(i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(report);
      if (!error) error = std::current_exception();
    }
    const int finished = ++done;
    if (progress) {
      std::lock_guard<std::mutex> lock(report);
      progress(what, finished, n);
    }
  }
  if (error) std::rethrow_exception(error);
}

// Stream ids: one block of 10^6 per run, then per study.
std::uint64_t CaseStream(int run, int study, int index) {
  return static_cast<std::uint64_t>(run) * 1000000ull + static_cast<std::uint64_t>(study) * 100000ull +
         static_cast<std::uint64_t>(index);
}

}  // namespace

std::uint64_t MissionStream(int run) { return CaseStream(run, 5, 0); }

std::vector<TerminationVariant> Table23Variants() { return {{80, 20, 0.7}, {80, 20, 0.6}, {20, 80, 0.7}}; }

long long ReflectStudySettings::ScaledEpisodeMaxInit() const {
  return Scaled(reflection.episode_max_init, episode_scale);
}
long long ReflectStudySettings::ScaledAlwaysRelearnCap() const {
  return Scaled(always_relearn_cap, episode_scale);
}

void ReflectStudySettings::Validate() const {
  try {
    task.Validate();  // the reward's and the learner's fields, named as the options a user wrote
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(AsOption(e.what()));
  }
  std::string why;
  if (!reflection.IsValid(&why)) throw std::invalid_argument(AsOption(why));
  if (weights.empty()) throw std::invalid_argument("--weights: expected at least one payload (kg)");
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (!std::isfinite(weights[i]) || weights[i] < 0.0 || weights[i] > 10.0) {
      throw std::invalid_argument(FieldGot("--weights", "payloads in [0, 10] kg", weights[i]));
    }
    if (i > 0 && !(weights[i] > weights[i - 1])) {
      throw std::invalid_argument(FieldGot("--weights", "strictly increasing payloads (above the previous " + FormatDouble(weights[i - 1]) + ")",
                                      weights[i]));
    }
  }
  if (!(episode_scale > 0.0 && episode_scale <= 1.0)) {
    throw std::invalid_argument(FieldGot("--episode-scale", "(0, 1]", episode_scale));
  }
  if (always_relearn_cap < 1) throw std::invalid_argument(FieldGot("--always-cap", ">= 1", always_relearn_cap));
  if (!(strict_cog_change_e_m > 0.0 && std::isfinite(strict_cog_change_e_m))) {
    throw std::invalid_argument(FieldGot("--dcq-e-strict", "> 0 m", strict_cog_change_e_m));
  }
  if (!(figure_cog_change_e_m > 0.0 && std::isfinite(figure_cog_change_e_m))) {
    throw std::invalid_argument(FieldGot("figure_cog_change_e_m", "> 0 m", figure_cog_change_e_m));
  }
  if (!(figure_alpha_threshold >= 0.0 && figure_alpha_threshold <= 1.0)) {
    throw std::invalid_argument(FieldGot("figure_alpha_threshold", "[0, 1]", figure_alpha_threshold));
  }
  if (!(aggressive_alpha_threshold >= 0.0 && aggressive_alpha_threshold <= 1.0)) {
    throw std::invalid_argument(FieldGot("--alpha-th-aggressive", "[0, 1]", aggressive_alpha_threshold));
  }
  if (!(designed_payload_kg >= 0.0 && designed_payload_kg <= 10.0)) {
    throw std::invalid_argument(FieldGot("--designed-payload", "[0, 10] kg", designed_payload_kg));
  }
  if (!(max_payload_step_kg > 0.0 && max_payload_step_kg <= 1.0)) {
    throw std::invalid_argument(FieldGot("--max-payload-step", "(0, 1] kg", max_payload_step_kg));
  }
  if (!(max_payload_limit_kg >= 0.0 && max_payload_limit_kg <= 10.0)) {
    throw std::invalid_argument(FieldGot("--max-payload-limit", "[0, 10] kg", max_payload_limit_kg));
  }
  if (runs < 1 || runs > 10000) throw std::invalid_argument(FieldGot("--runs", "1..10000", runs));
  if (!solvers::ValidThreadCount(threads)) throw std::invalid_argument(solvers::ThreadCountError("--threads", threads));
}

double AlphaWith(const ReflectStudySettings& s, const learning::SituationReading& reading,
                 double cog_change_e_m) {
  learning::NecessityDegreeParameters p = s.reflection.necessity;
  p.cog_change_e_m = cog_change_e_m;
  return learning::NecessityDegree(reading, p);
}

ReflectStudyResult RunReflectStudy(const ReflectStudySettings& settings, const ReflectStudies& studies,
                                   const ReflectProgress& progress) {
  settings.Validate();
  ReflectStudyResult result;
  result.settings = settings;
  const int runs = settings.runs;
  const int weights = static_cast<int>(settings.weights.size());
  const int threads = settings.threads;

  // The 0.1 kg policies, one per run.
  std::vector<Eigen::MatrixXd> designed(runs);
  result.pretrain_episodes.assign(runs, 0);
  result.pretrain_converged.assign(runs, false);
  {
    std::vector<char> converged(runs, 0);
    ParallelFor(runs, threads, "pre-training", progress, [&](int run) {
      PayloadReflectionTask task(settings.task, settings.designed_payload_kg);
      learning::Rng rng(learning::StreamSeed(settings.seed, CaseStream(run, 0, 0)));
      result.pretrain_episodes[run] = task.Pretrain(settings.ScaledEpisodeMaxInit(), rng);
      converged[run] = task.Converged() ? 1 : 0;
      designed[run] = task.policy();
    });
    for (int run = 0; run < runs; ++run) result.pretrain_converged[run] = converged[run] != 0;
  }

  // Every case after pre-training is one job of a single pool, longest
  // first (always-RL chains, then the max-payload searches, the
  // self-reflective chains and Table 2.3), so that two cores stay busy
  // until the end; every job draws its own stream, so the pool's order
  // changes nothing in the results.
  std::atomic<long long> flights{0}, reuses{0};
  std::atomic<long long> episode_reuses{0};
  auto count = [&](const PayloadReflectionTask& task) {
    flights += task.greedy_flights();
    reuses += task.greedy_reuses();
    episode_reuses += task.episode_reuses();
  };
  std::vector<std::function<void()>> always_jobs, search_jobs, reflective_jobs, table_jobs, monitor_jobs;

  if (studies.independent) {
    result.monitor.assign(runs, std::vector<learning::TaskExecution>(weights));
    for (int i = 0; i < runs * weights; ++i) {
      monitor_jobs.push_back([&, i] {
        const int run = i / weights, w = i % weights;
        PayloadReflectionTask task(settings.task, settings.weights[w]);
        task.SetPolicy(designed[run]);
        result.monitor[run][w] = task.ExecuteGreedy();
        count(task);
      });
    }
    result.learning_checks.assign(runs, std::vector<LearningCheck>(weights));
    for (int i = 0; i < runs * weights; ++i) {
      table_jobs.push_back([&, i] {
        const int run = i / weights, w = i % weights;
        PayloadReflectionTask task(settings.task, settings.weights[w]);
        task.SetPolicy(designed[run]);
        const learning::SelfReflectionSettings rs = CaseSettings(settings, task);
        LearningCheck& c = result.learning_checks[run][w];
        c.run = run;
        c.weight_kg = settings.weights[w];
        c.alpha = learning::NecessityDegree(task.ExecuteGreedy().reading, rs.necessity);
        c.budget = learning::MaxEpisodes(c.alpha, rs.episode_max_init, rs.b, rs.necessity.alpha_threshold);
        learning::Rng rng(learning::StreamSeed(settings.seed, CaseStream(run, 8, w)));
        c.curve = learning::LearnAndCheck(task, rs.termination, c.budget, rs.tc_check_every, rng);
        c.settled_fraction = learning::SettledFraction(c.curve, rs.termination.tc_threshold, 0.5);
        count(task);
      });
    }
    result.fixed_true.resize(weights);
    result.fixed_designed.resize(weights);
    result.fixed_true_tc.resize(weights);
    result.fixed_designed_tc.resize(weights);
    for (int w = 0; w < weights; ++w) {
      monitor_jobs.push_back([&, w] {
        const double m = settings.weights[w];
        const PayloadReflectionTask refs(settings.task, m);
        const learning::SelfReflectionSettings rs = CaseSettings(settings, refs);
        result.fixed_true[w] = FixedLevelFlight(settings.task, m, m);
        result.fixed_designed[w] = FixedLevelFlight(settings.task, m, settings.designed_payload_kg);
        result.fixed_true_tc[w] = learning::TerminationCriterion(result.fixed_true[w].outcome, rs.termination);
        result.fixed_designed_tc[w] = learning::TerminationCriterion(result.fixed_designed[w].outcome, rs.termination);
      });
    }
    const std::vector<TerminationVariant> variants = Table23Variants();
    const int nv = static_cast<int>(variants.size());
    result.table23.assign(nv, std::vector<std::vector<ReflectCase>>(runs, std::vector<ReflectCase>(weights)));
    for (int i = 0; i < nv * runs * weights; ++i) {
      table_jobs.push_back([&, i, variants] {
        const int v = i / (runs * weights), run = (i / weights) % runs, w = i % weights;
        PayloadReflectionTask task(settings.task, settings.weights[w]);
        task.SetPolicy(designed[run]);
        learning::SelfReflectionSettings rs = CaseSettings(settings, task);
        rs.termination.c1 = variants[v].c1;
        rs.termination.c2 = variants[v].c2;
        rs.termination.tc_threshold = variants[v].tc_threshold;
        learning::Rng rng(learning::StreamSeed(settings.seed, CaseStream(run, 1 + v, w)));
        ReflectCase& c = result.table23[v][run][w];
        c.run = run;
        c.weight_kg = settings.weights[w];
        c.from_kg = settings.designed_payload_kg;
        c.report = learning::SelfReflect(task, rs, rng);
        count(task);
      });
    }
  }

  if (studies.mission) {
    const int changes = weights - 1;
    result.mission_reflective.assign(runs, std::vector<ReflectCase>(std::max(changes, 0)));
    result.mission_always.assign(runs, std::vector<ReflectCase>(std::max(changes, 0)));
    result.retest.assign(runs, {});
    result.mission_series.assign(weights, {});
    result.mission_start.assign(runs, {});
    int retest_index = -1;
    for (int w = 0; w < weights; ++w) {
      if (std::abs(settings.weights[w] - settings.retest_after_kg) < 1e-12) retest_index = w;
    }
    // Two chains per run: self-reflective and always-RL.
    for (int i = 0; i < 2 * runs; ++i) {
      const int run = i / 2;
      const bool reflective = i % 2 == 0;
      (reflective ? reflective_jobs : always_jobs).push_back([&, run, reflective, changes, retest_index] {
        PayloadReflectionTask task(settings.task, settings.weights[0]);
        task.SetPolicy(designed[run]);
        // Both strategies draw the same stream in a run (issue 23, item 4):
        // the same task, learner, designed policy and random draws, so that
        // where both learn from the same policy their first episodes agree.
        learning::Rng rng(learning::StreamSeed(settings.seed, MissionStream(run)));
        const learning::SelfReflectionSettings rs = CaseSettings(settings, task);
        if (reflective) result.mission_start[run] = task.ExecuteGreedy(run == 0 ? &result.mission_series[0] : nullptr);
        for (int c = 0; c < changes; ++c) {
          task.SetPayload(settings.weights[c + 1]);
          ReflectCase& out = reflective ? result.mission_reflective[run][c] : result.mission_always[run][c];
          out.run = run;
          out.weight_kg = settings.weights[c + 1];
          out.from_kg = settings.weights[c];
          out.report = reflective ? learning::SelfReflect(task, rs, rng)
                                  : learning::AlwaysRelearn(task, rs, settings.ScaledAlwaysRelearnCap(), rng);
          if (reflective && run == 0) task.ExecuteGreedy(&result.mission_series[c + 1]);
          if (reflective && c + 1 == retest_index) {
            const Eigen::MatrixXd adapted = task.policy();
            PayloadReflectionTask probe(settings.task, settings.weights[0]);
            probe.SetPolicy(adapted);
            for (int w = 0; w < weights; ++w) {
              probe.SetPayload(settings.weights[w]);
              result.retest[run].push_back(probe.ExecuteGreedy());
            }
            count(probe);
          }
        }
        count(task);
      });
    }
  }

  if (studies.max_payload) {
    result.max_payload_kg.assign(runs, -1.0);
    result.max_payload_search.assign(runs, {});
    for (int run = 0; run < runs; ++run) {
      search_jobs.push_back([&, run] {
        learning::Rng rng(learning::StreamSeed(settings.seed, CaseStream(run, 7, 0)));
        const double start = settings.weights.back();
        for (int k = 0;; ++k) {
          const double m = start + k * settings.max_payload_step_kg;
          if (m > settings.max_payload_limit_kg + 1e-12) break;
          PayloadReflectionTask task(settings.task, m);
          task.SetPolicy(designed[run]);
          ReflectCase c;
          c.run = run;
          c.weight_kg = m;
          c.from_kg = settings.designed_payload_kg;
          c.report = learning::SelfReflect(task, CaseSettings(settings, task), rng);
          // Handled: a finished reflection, or a situation that is not new in
          // which the kept policy already meets TC_th.
          const bool handled =
              c.report.status == learning::ReflectionStatus::kFinished ||
              (c.report.status == learning::ReflectionStatus::kNotNew &&
               c.report.tc_before <= settings.reflection.termination.tc_threshold);
          result.max_payload_search[run].push_back(c);
          count(task);
          if (!handled) break;
          result.max_payload_kg[run] = m;
        }
      });
    }
  }

  std::vector<std::function<void()>> jobs;
  for (auto* list : {&always_jobs, &search_jobs, &reflective_jobs, &table_jobs, &monitor_jobs}) {
    for (auto& job : *list) jobs.push_back(std::move(job));
  }
  if (!jobs.empty()) {
    ParallelFor(static_cast<int>(jobs.size()), threads, "cases", progress, [&](int i) { jobs[i](); });
  }
  result.greedy_flights = flights;
  result.greedy_reuses = reuses;
  result.episode_reuses = episode_reuses;
  return result;
}

learning::TaskExecution FixedLevelFlight(const ReflectTaskSettings& task, double payload_kg, double level_kg) {
  ReflectTaskSettings fixed = task;
  fixed.levels = {level_kg};  // exactly this level, on the levels grid or not
  PayloadReflectionTask flight(fixed, payload_kg);
  return flight.ExecuteSchedule({0}, nullptr);
}

}  // namespace sera::toolbox
