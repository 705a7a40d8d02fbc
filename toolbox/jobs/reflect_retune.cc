#include "sera/toolbox/jobs/reflect_retune.h"

#include "sera/models/field_error.h"
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>

#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/jobs/tune_case.h"
#include "sera/tuning/pid_gains.h"
#include "sera/tuning/tuning_goals.h"
#include "sera/solvers/thread_count.h"

namespace sera::toolbox {
namespace {

using models::FailWith;
using models::FieldGot;

constexpr int kRetuneLinks = 3;

// The tuning case of one re-tuning: the task's flight on the current plant
// (payload unknown to the controller's model), the default goals, a small
// NSGA-II, one reference set (the current gains) so that the flights a
// tuning spends are countable.
SimulationConfig RetuneConfig(const RetuneSettings& s, double payload_kg, const Eigen::VectorXd& gains,
                              const std::string& front_csv, std::uint64_t seed) {
  SimulationConfig c;
  c.plant.payload_kg = payload_kg;
  c.scenario = TaskScenario(s.task.duration_s);
  c.gains = tuning::PidGains::FromVector(gains);
  c.gains_name = "current";
  c.tuning.nsga2.population_size = s.population;
  c.tuning.nsga2.generations = s.generations;
  c.tuning.nsga2.seed = seed;
  c.tuning.reference_gains = {"config"};
  c.tuning.initial_population = front_csv.empty() ? "config" : front_csv;
  // The default goals, with the largest position deviation held to the
  // task's floor tolerance: a tuning that ignored the floor would deploy
  // gains whose sag the task counts as a failure.
  c.tuning.goals = tuning::DefaultGoals(c.plant, c.plant_options);
  for (tuning::TuningGoal& g : c.tuning.goals) {
    if (g.type == tuning::GoalType::kMaxPositionDeviation) g.limit = std::max(s.task.reward.floor_tolerance_m, 1e-3);
  }
  c.tuning.goals_given = true;
  return c;
}

}  // namespace

void RetuneSettings::Validate() const {
  task.Validate();
  if (population < 4 || population > 100000) {
    throw std::invalid_argument(FieldGot("--retune-population", "4..100000", population));
  }
  if (generations < 1 || generations > 100000) {
    throw std::invalid_argument(FieldGot("--retune-generations", "1..100000", generations));
  }
}

RetuningLearner::RetuningLearner(const RetuneSettings& settings, double payload_kg, std::filesystem::path work_dir)
    : settings_(settings), payload_kg_(payload_kg), work_dir_(std::move(work_dir)) {
  settings_.Validate();
  SetPayload(payload_kg);
  ResetPolicy();
  saved_ = {gains_, front_csv_};
  std::filesystem::create_directories(work_dir_);
}

void RetuningLearner::SetPayload(double payload_kg) {
  if (!(std::isfinite(payload_kg) && payload_kg >= 0.0 && payload_kg <= 10.0)) {
    throw std::invalid_argument(FieldGot("payload", "[0, 10] kg", payload_kg));
  }
  payload_kg_ = payload_kg;
}

void RetuningLearner::ResetPolicy() {
  gains_ = TaskGains(settings_.task).ToVector();
  front_csv_.clear();
}

void RetuningLearner::RestorePolicy() {
  gains_ = saved_.gains;
  front_csv_ = saved_.front_csv;
}

void RetuningLearner::SetPolicy(const Eigen::VectorXd& gains, const std::string& front_csv) {
  if (gains.size() != 3 * (6 + kRetuneLinks)) throw std::invalid_argument("gains: expected 27 values");
  gains_ = gains;
  front_csv_ = front_csv;
}

void RetuningLearner::Tune(int n, learning::Rng& rng) {
  for (int i = 0; i < n; ++i) RunEpisode(rng);
}

learning::EpisodeResult RetuningLearner::RunEpisode(learning::Rng& rng) {
  const SimulationConfig config = RetuneConfig(settings_, payload_kg_, gains_, front_csv_, rng());
  TuneCaseSettings ts;
  ts.threads = 1;  // the study runs strategies in parallel; one tuning is serial
  ++tunings_;
  std::ostringstream name;
  name << "tuning-" << tunings_;
  const TuneCaseResult r = TuneCase(config, ts, (work_dir_ / name.str()).string());
  simulations_ += static_cast<long long>(r.manual.size()) + 1 + r.summary.evaluations +
                  static_cast<long long>(r.front.size());
  diverged_ += r.diverged_evaluations;
  if (r.knee < 0) return {true};  // no front row flies: keep the gains, the tuning failed
  gains_ = r.front[r.knee].gains;
  front_csv_ = (r.out_dir / "pareto.csv").string();
  return {false};
}

learning::TaskExecution RetuningLearner::ExecuteGreedy() {
  ReflectTaskSettings t = settings_.task;
  t.gain_vector = gains_;
  t.levels = {0.0};
  PayloadReflectionTask task(t, payload_kg_);
  ++simulations_;
  return task.ExecuteGreedy();
}

long long RetuneTimeline::simulations() const {
  long long n = 0;
  for (const RetuneChange& c : changes) n += c.simulations;
  return n;
}

void RetuneStudySettings::Validate() const {
  retune.Validate();
  std::string why;
  if (!reflection.IsValid(&why)) throw std::invalid_argument(why);
  if (timeline.size() < 2) throw std::invalid_argument("--retune-timeline: expected at least 2 payloads (kg)");
  for (double m : timeline) {
    if (!std::isfinite(m) || m < 0.0 || m > 10.0) {
      throw std::invalid_argument(FieldGot("--retune-timeline", "payloads in [0, 10] kg", m));
    }
  }
  if (design_tunings < 1 || design_tunings > 10000) {
    throw std::invalid_argument(FieldGot("--retune-design", "1..10000 tunings", design_tunings));
  }
  if (tunings_per_change < 1 || tunings_per_change > 10000) {
    throw std::invalid_argument(FieldGot("--retune-tunings", "1..10000 tunings per change", tunings_per_change));
  }
  if (!solvers::ValidThreadCount(threads)) throw std::invalid_argument(solvers::ThreadCountError("--threads", threads));
}

std::vector<RetuneTimeline> RunRetuneStudy(const RetuneStudySettings& settings,
                                           const std::filesystem::path& work_dir) {
  settings.Validate();
  // The shared start: gains tuned at timeline[0].
  RetuningLearner design(settings.retune, settings.timeline[0], work_dir / "design");
  learning::Rng design_rng(learning::StreamSeed(settings.seed, 0));
  design.Tune(settings.design_tunings, design_rng);

  const char* names[] = {"self-reflective", "always", "never"};
  std::vector<RetuneTimeline> out(3);
  std::exception_ptr error;
  learning::SelfReflectionSettings rs = settings.reflection;
  if (settings.critical_cog_threshold) {
    RetuningLearner probe(settings.retune, settings.timeline[0], work_dir / "design");
    probe.SetPolicy(design.gains(), design.front_csv());
    learning::SituationReading boundary;
    boundary.cog_change_m = rs.necessity.cog_change_e_m;
    boundary.end_effector_change_m = probe.ExecuteGreedy().reading.end_effector_change_m;
    rs.necessity.alpha_threshold = learning::NecessityDegree(boundary, rs.necessity);
  }
  rs.episode_max_fixed = settings.tunings_per_change;  // the same budget rule for both strategies
  rs.termination.position_ref_m = {0.0, 0.0, 0.3};
  const Eigen::Vector3d p_er = TaskEndEffectorReference();
  for (int a = 0; a < 3; ++a) rs.termination.end_effector_ref_m[a] = p_er[a];
#pragma omp parallel for schedule(dynamic, 1) num_threads(settings.threads > 0 ? settings.threads : omp_get_max_threads())
  for (int k = 0; k < 3; ++k) {
    try {
      RetuneTimeline& line = out[k];
      line.strategy = names[k];
      line.alpha_threshold = rs.necessity.alpha_threshold;
      line.design_simulations = design.simulations();
      RetuningLearner learner(settings.retune, settings.timeline[0], work_dir / names[k]);
      learner.SetPolicy(design.gains(), design.front_csv());
      // Both re-tuning strategies draw the same stream (issue 23, item 4).
      learning::Rng rng(learning::StreamSeed(settings.seed, 1));
      line.start = learner.ExecuteGreedy();
      for (std::size_t c = 1; c < settings.timeline.size(); ++c) {
        learner.SetPayload(settings.timeline[c]);
        const long long before = learner.simulations();
        RetuneChange change;
        change.from_kg = settings.timeline[c - 1];
        change.to_kg = settings.timeline[c];
        if (k == 0) {
          change.report = learning::SelfReflect(learner, rs, rng);
        } else if (k == 1) {
          change.report = learning::RelearnUntilTc(learner, rs, rng);
        } else {
          // Never re-tune: the monitored execution is the deployed one.
          change.report.monitored = change.report.deployed = learner.ExecuteGreedy();
          change.report.alpha = learning::NecessityDegree(change.report.monitored.reading, rs.necessity);
          change.report.new_situation = learning::IsNewSituation(change.report.alpha, rs.necessity.alpha_threshold);
          change.report.tc = change.report.tc_before =
              learning::TerminationCriterion(change.report.monitored.outcome, rs.termination);
          change.report.status = learning::ClassifyTermination(change.report.tc, rs.termination);
        }
        change.simulations = learner.simulations() - before;
        line.changes.push_back(change);
      }
    } catch (...) {
#pragma omp critical(retune_error)
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
  return out;
}

}  // namespace sera::toolbox
