#pragma once
// Re-tuning as the learner of the self-reflective strategy (issue 11, item 5,
// beyond the seed): the "policy" is the cascaded PID's gain set, a learning
// "episode" is one short NSGA-II tuning (toolbox/jobs/tune_case.h) of the task's
// flight on the current plant, warm-started from the previous tuning's front
// (its pareto.csv as tuning.initial_population), and the deployed gains are
// that tuning's knee. The greedy execution flies the gains through the
// payload task (toolbox/jobs/reflect_task.h, one feed-forward level 0: the
// controller's model does not know the payload), so α and TC read exactly
// what they read for the AVI learner. SelfReflect then re-tunes only when α
// says the payload change is new; always re-tuning re-tunes at every
// change; both under one budget rule (RetuneStudySettings::tunings_per_change).
//
//   toolbox::RetuneSettings s;
//   toolbox::RetuningLearner learner(s, 0.1, "runs/reflect-1/retune/reflective");
//   learner.Tune(3, rng);                       // the gains designed at 0.1 kg
//   learner.SetPayload(0.2);
//   learning::ReflectionReport r = learning::SelfReflect(learner, reflect_settings, rng);
//   long long sims = learner.simulations();

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/learning/self_reflection.h"
#include "sera/toolbox/jobs/reflect_task.h"

namespace sera::toolbox {

struct RetuneSettings {
  ReflectTaskSettings task;  // the flight, the references and the starting gains (task.gains)
  // One tuning of 40 x 16 = 640 flights (plus the warm start): at 16 x 3
  // (about 55) the tuned gains crashed at the changes to 0.20, 0.25 and
  // 0.30 kg for both re-tuning strategies, at 24 x 13 one still did; at
  // 40 x 16 none did on seeds 1 and 2 (`sera learn reflect --study retune`,
  // docs/learning.md).
  int population = 40;       // NSGA-II population of one tuning, 4..100000
  int generations = 15;      // NSGA-II generations of one tuning (one "episode"), >= 1
  // Throws std::invalid_argument naming the option (--retune-population, ...).
  void Validate() const;
};

class RetuningLearner final : public learning::ReflectiveLearner {
 public:
  // Every tuning writes its own run folder under `work_dir` (created).
  // Throws std::invalid_argument for invalid settings or payload.
  RetuningLearner(const RetuneSettings& settings, double payload_kg, std::filesystem::path work_dir);

  void SetPayload(double payload_kg);
  double payload_kg() const { return payload_kg_; }
  // `n` tunings in the current situation (the gains "designed" for it).
  void Tune(int n, learning::Rng& rng);

  // learning::ReflectiveLearner
  void BeginLearning() override {}
  learning::EpisodeResult RunEpisode(learning::Rng& rng) override;
  learning::TaskExecution ExecuteGreedy() override;
  // NSGA-II has no convergence test here: the (2.6) budget or TC stops it.
  bool Converged() const override { return false; }
  void ResetPolicy() override;
  void SavePolicy() override { saved_ = {gains_, front_csv_}; }
  void RestorePolicy() override;

  const Eigen::VectorXd& gains() const { return gains_; }
  const std::string& front_csv() const { return front_csv_; }
  // Takes over another learner's gains and warm start (a shared design).
  void SetPolicy(const Eigen::VectorXd& gains, const std::string& front_csv);
  // Closed-loop flights spent: every NSGA-II evaluation, the front re-flown,
  // the reference sets TuneCase scores, and every greedy execution.
  long long simulations() const { return simulations_; }
  long long tunings() const { return tunings_; }
  long long diverged_evaluations() const { return diverged_; }

 private:
  struct Policy {
    Eigen::VectorXd gains;
    std::string front_csv;  // the warm start of the next tuning; empty: the gains alone
  };

  RetuneSettings settings_;
  double payload_kg_;
  std::filesystem::path work_dir_;
  Eigen::VectorXd gains_;
  std::string front_csv_;
  Policy saved_;
  long long simulations_ = 0, tunings_ = 0, diverged_ = 0;
};

// One strategy's record on a payload timeline.
struct RetuneChange {
  double from_kg = 0.0, to_kg = 0.0;
  learning::ReflectionReport report;  // kept gains: the monitored execution, episodes 0
  long long simulations = 0;          // spent on this change (flights of the monitor and TC checks included)
};

struct RetuneTimeline {
  std::string strategy;  // "self-reflective", "always", "never"
  double alpha_threshold = 0.0;      // the α_th the timeline used
  long long design_simulations = 0;  // the tunings at timeline[0] (shared start)
  learning::TaskExecution start;     // the designed gains at timeline[0]
  std::vector<RetuneChange> changes;
  long long simulations() const;
};

struct RetuneStudySettings {
  RetuneSettings retune;
  learning::SelfReflectionSettings reflection;  // α, TC; its budget is replaced by tunings_per_change
  std::vector<double> timeline = {0.1, 0.15, 0.2, 0.25, 0.3, 0.1};  // kg, at least 2, each in [0, 10]
  int design_tunings = 3;  // tunings at timeline[0] before the timeline, >= 1
  // One budget rule for both re-tuning strategies (issue 23, item 4): at a
  // change each flies the current gains once (the monitor), then at most
  // this many tunings, each followed by a TC flight, stopping at the first
  // TC <= TC_th and deploying the lowest-TC gains seen. Self-reflective
  // re-tuning skips the tunings where α <= α_th; always re-tuning never
  // does. >= 1. 3 is the most the self-reflective re-tuner had under (2.6)
  // before the rule was shared; at 2 both strategies' gains failed at 4 of
  // 5 changes (docs/learning.md).
  int tunings_per_change = 3;
  // α_th := α of level flight (φ = θ = 0) with ΔC_Q at its critical value
  // ΔC_Qe and the designed gains' own ΔE at timeline[0]: a change is new
  // once the CoG change reaches ΔC_Qe. False: reflection.necessity's α_th.
  bool critical_cog_threshold = true;
  std::uint64_t seed = 1;
  int threads = 0;  // the three strategies run in parallel; 0: all cores
  // Throws std::invalid_argument naming the option.
  void Validate() const;
};

// The three strategies on the timeline from the same designed gains:
// self-reflective re-tuning, re-tuning at every change, never re-tuning.
// Tunings are written under work_dir/<strategy>/. Results do not depend on
// the thread count.
std::vector<RetuneTimeline> RunRetuneStudy(const RetuneStudySettings& settings,
                                           const std::filesystem::path& work_dir);

}  // namespace sera::toolbox
