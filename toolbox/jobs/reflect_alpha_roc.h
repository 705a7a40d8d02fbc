#pragma once
// How well the necessity degree α (2.1) predicts that the current policy
// fails (issue 23, item 3): policies learned at every payload of a grid
// (0..0.35 kg by 0.05) are flown, without learning, at every payload of a
// finer one (by 0.01);
// each flight is labelled "fails" when it breaches a failure limit or ends
// with TC > TC_th (the task not done), and scored by α for each candidate
// ΔC_Qe. A flight counts as predicted to fail when α > α_th. The ROC over
// α_th (per ΔC_Qe) is measured on the calibration runs; the pair (ΔC_Qe,
// α_th) with the largest TPR - FPR (Youden's J) on them is chosen, and its
// confusion table is reported on the other runs, which played no part in
// the choice, beside the seed's defaults (0.15 m, 0.5). Run r's policy at
// payload i is learned from stream StreamSeed(seed, 2000000 + 1000 r + i):
// results do not depend on the thread count.
//
//   toolbox::AlphaRocSettings s;                  // Table 2.2 necessity, 10 runs
//   toolbox::AlphaRocResult r = toolbox::RunAlphaRoc(s);
//   toolbox::Confusion held_out = r.chosen_held_out;

#include <string>
#include <cstdint>
#include <vector>

#include "sera/learning/self_reflection.h"
#include "sera/toolbox/jobs/reflect_task.h"

namespace sera::toolbox {

struct AlphaRocSettings {
  ReflectTaskSettings task;
  learning::SelfReflectionSettings reflection;  // necessity (a, φ_e, θ_e, ΔE_e) and termination
  // The policies' payloads (kg, each in [0, 10]) and the payloads each is
  // flown at (default 0..0.35 by 0.01 kg, so that most flights are between
  // two policies' payloads, not on them).
  std::vector<double> payloads = {0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35};
  std::vector<double> flown_payloads = FineGrid();
  static std::vector<double> FineGrid();
  std::vector<double> cog_change_e_m = {0.15, 0.05, 0.02, 0.01};                // candidates, each > 0
  long long pretrain_episodes = 100;  // each policy's learning budget, >= 1
  int runs = 10;                      // >= 2
  int calibration_runs = 5;           // the first ones choose, in [1, runs - 1]
  std::uint64_t seed = 1;
  int threads = 0;

  // Throws std::invalid_argument naming the option.
  void Validate() const;
};

struct AlphaSample {
  int run = 0;
  double from_kg = 0.0, at_kg = 0.0;  // the policy's payload, the flown one
  learning::SituationReading reading;
  double tc = 0.0;
  bool fails = false;
};

struct Confusion {
  double cog_change_e_m = 0.0, alpha_threshold = 0.0;
  int true_positive = 0, false_positive = 0, true_negative = 0, false_negative = 0;
  double tpr() const;  // failures predicted / failures (0 when none)
  double fpr() const;  // false alarms / successes (0 when none)
};

struct AlphaRocResult {
  AlphaRocSettings settings;
  std::vector<AlphaSample> samples;  // run-major, then from, then at
  std::vector<Confusion> roc;        // calibration runs: per ΔC_Qe, every α_th of the grid
  Confusion chosen;                  // the largest TPR - FPR on the calibration runs
  Confusion chosen_held_out;         // the chosen pair on the other runs
  Confusion seed_held_out;           // (0.15 m, 0.5) on the other runs
};

// α_th grid: 0, 0.01, ..., 1.
std::vector<double> AlphaThresholdGrid();

// The confusion table of α > α_th against `fails` over the samples of runs
// [first_run, end_run).
Confusion ConfusionOf(const std::vector<AlphaSample>& samples, const learning::NecessityDegreeParameters& necessity,
                      double cog_change_e_m, double alpha_threshold, int first_run, int end_run);

AlphaRocResult RunAlphaRoc(const AlphaRocSettings& settings);

// A (ΔC_Qe, α_th) pair of (2.1).
struct NecessityThresholds {
  double cog_change_e_m = 0.0;   // m
  double alpha_threshold = 0.0;  // [0, 1]
};

// Table 2.2's pair, ΔC_Qe 0.15 m and α_th 0.5 (`--thresholds seed`).
NecessityThresholds SeedThresholds();

// The ROC that chose MeasuredThresholds (issue 23, item 3): the defaults
// above with seed 101 and each policy's budget 1000 episodes, i.e.
// `sera learn reflect --study alpha-roc --runs 10 --episode-scale 0.1 --seed 101`.
// The reported study uses seed 1, so none of these flights is one of its
// flights; the choice reads calibration runs 0-4 only.
AlphaRocSettings MeasuredThresholdsRoc();

// `--thresholds measured`, the default of `sera learn reflect`: the pair
// RunAlphaRoc(MeasuredThresholdsRoc()) chooses (its `chosen`), written here
// as numbers so that a run does not re-measure it; a test re-runs the ROC
// and compares (tests/toolbox/reflect_alpha_roc_test.cc).
NecessityThresholds MeasuredThresholds();

// The pair `--thresholds NAME` names: "measured" (MeasuredThresholds) or
// "seed" (SeedThresholds). Throws std::invalid_argument naming `option` for
// any other name.
NecessityThresholds NamedThresholds(const std::string& name, const std::string& option);

}  // namespace sera::toolbox
