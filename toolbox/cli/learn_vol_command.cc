// `sera learn vol`, `vol-sweep` and `vol-estimate`: value of learning, seed
// ch. 3 (§3.4-3.6). `vol` compares when-to-learn strategies on the dynamic
// block stacking (Table 3.1, Figure 3.4), `vol-sweep` shows the indicators
// and the decision against p_e and ε (Figures 3.5, 3.6), `vol-estimate` the
// change-probability estimators against episodes (Figure 3.3).
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "sera/learning/statistics.h"
#include "sera/learning/vol_experiment.h"
#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/cli/learn_commands.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/learn_report.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/jobs/learn_vol.h"
#include "sera/toolbox/jobs/learn_vol_estimate.h"
#include "sera/toolbox/jobs/learn_vol_sweep.h"

namespace sera::toolbox {
namespace {

// Options every VOL subcommand shares.
struct VolCommonArgs {
  int runs = 20;
  std::uint64_t seed = 1;
  double epsilon = 0.1;
  double safety = 0.0;
  int threads = 0;
  int converge_window = 10;
  int max_learning_episodes = 5000;
  std::string relearn = "warm";
  std::string dangerous_share = "single";  // |a_d|/|A| reading (issue 11 item 7, issue 23 item 8)
  std::string net_gain_rule = "above";  // a tie of I_G + I_C with eps_safety
  int nn_replay = 4;
  int nn_hidden = 4;
  int nn_samples = 256;
  double nn_memory = 1.0;
  double nn_prior = 2.0;
};

struct VolArgs {
  VolCommonArgs common;
  int steps = 100;
  double pe = 0.3;
  std::string model = "all";
  std::string strategy = "all";
  std::string out_dir;  // default: a new runs/vol-<timestamp>
  bool overwrite = false;
};

struct VolSweepArgs {
  VolCommonArgs common;
  double pe = 0.1;  // p_e of the ε sweep (Figure 3.6)
  std::string out_dir;  // default: a new runs/vol-sweep-<timestamp>
  bool overwrite = false;
};

struct EstimateArgs {
  VolCommonArgs common;
  int episodes = 50;
  double pe = 0.3;
  std::vector<int> replays = {1, 2, 3, 4};
  std::string out_dir;  // default: a new runs/vol-estimate-<timestamp>
  bool overwrite = false;
};

// --runs, --seed, --threads, the --nn-* options and, with a non-empty
// epsilon_help (the commands that learn and decide), --epsilon, --safety,
// --converge-window and --max-learning-episodes.
void AddVolCommonOptions(CLI::App* cmd, VolCommonArgs& a, const std::string& epsilon_help) {
  cmd->add_option("--runs", a.runs, "seeded runs (default 20, as Table 3.1)")
      ->check(IntegerWithin(1, 100000));
  cmd->add_option("--seed", a.seed, "seed of the experiment; run i uses stream i (default 1)")->check(SeedValue());
  cmd->add_option("--threads", a.threads, "OpenMP threads across runs (default: all cores)")
      ->check(ThreadCount());
  // vol-estimate (no epsilon) takes its K values from --replays and decides
  // nothing, so --nn-replay and --dangerous-share would do nothing there.
  const bool decides = !epsilon_help.empty();
  if (decides)
    cmd->add_option("--nn-replay", a.nn_replay, "K, experiences the neural model replays (default 4)")
        ->check(IntegerWithin(1, 1000));
  cmd->add_option("--nn-hidden", a.nn_hidden, "hidden units of the neural model (default 4)")
      ->check(IntegerWithin(1, 64));
  cmd->add_option("--nn-samples", a.nn_samples,
                  "transitions simulated from the network per replayed experience (default 256)")
      ->check(IntegerWithin(0, 10000));
  cmd->add_option("--nn-memory", a.nn_memory,
                  "forgetting factor of the experiences older than the replay buffer: 1 keeps "
                  "them all, 0 fits the last K experiences alone (default 1)")
      ->check(Within(0.0, 1.0));
  cmd->add_option("--nn-prior", a.nn_prior,
                  "rho, the neural model's pull toward its start (p_e 0.5) in experiences "
                  "(default 2, as Bayes' Beta(1,1))")
      ->check(Within(0.0, 1e9, Bound::kOpen));
  if (!decides) return;
  cmd->add_option("--dangerous-share", a.dangerous_share,
                  "|a_d|/|A| of the cost indicator: single (one dangerous action, default: it "
                  "reproduces Figures 3.5 and 3.6), start (share at the start state), path (pooled "
                  "over the states the greedy policy visits)")
      ->check(CLI::IsMember({"start", "path", "single"}));
  cmd->add_option("--net-gain-rule", a.net_gain_rule,
                  "when I_G + I_C equals eps_safety: above does not learn, as the seed's conclusion "
                  "(\"greater than a threshold\") and Figure 3.6 (default); at-least learns, as eq. (3.5)")
      ->check(CLI::IsMember({"at-least", "above"}));
  cmd->add_option("--epsilon", a.epsilon, epsilon_help)->check(Within(0.0, 1.0));
  cmd->add_option("--safety", a.safety, "eps_safety of eq. (3.5) (default 0)")
      ->check(Within(-1e6, 1e6));
  cmd->add_option("--converge-window", a.converge_window,
                  "a learning phase ends once the greedy policy has reached the goal along a "
                  "shortest path at the end of this many consecutive episodes (default 10)")
      ->check(IntegerWithin(1, 10'000'000));
  cmd->add_option("--max-learning-episodes", a.max_learning_episodes,
                  "episodes after which a learning phase that has not converged stops "
                  "(default 5000)")
      ->check(IntegerWithin(1, 10'000'000));
  cmd->add_option("--relearn", a.relearn,
                  "warm: a learning phase continues from the current Q-table (default); fresh: "
                  "it starts from an empty one")
      ->check(CLI::IsMember({"warm", "fresh"}));
}

// Throws std::invalid_argument unless `s` is valid, naming the option
// rather than the settings field (NaN passes CLI11's range checks).
void CheckVolSettings(const learning::VolSettings& s) {
  std::string why;
  if (s.IsValid(&why)) return;
  static const std::pair<const char*, const char*> kOptions[] = {
      {"change_probability", "--pe"},
      {"epsilon", "--epsilon"},
      {"safety", "--safety"},
      {"steps", "--steps"},
      {"converge_window", "--converge-window"},
      {"max_learning_episodes", "--max-learning-episodes"},
      {"nn.replay", "--nn-replay"},
      {"nn.hidden", "--nn-hidden"},
      {"nn.simulated_samples", "--nn-samples"},
      {"nn.memory", "--nn-memory"},
      {"nn.prior_weight", "--nn-prior"}};
  for (const auto& [field, option] : kOptions) {
    const std::string prefix = std::string(field) + ":";
    if (why.rfind(prefix, 0) == 0) {
      why = std::string(option) + why.substr(std::string(field).size());
      break;
    }
  }
  if (why.rfind("--converge-window", 0) == 0) {
    why = "--converge-window: expected 1..--max-learning-episodes (" +
          std::to_string(s.max_learning_episodes) + "), got " + std::to_string(s.converge_window);
  }
  throw std::invalid_argument(why);
}

learning::VolSettings SettingsFrom(const VolCommonArgs& a) {
  learning::VolSettings s;
  s.learning.epsilon = a.epsilon;
  s.safety = a.safety;
  s.converge_window = a.converge_window;
  s.max_learning_episodes = a.max_learning_episodes;
  s.relearn_from_scratch = a.relearn == "fresh";
  s.dangerous_share = *learning::ParseDangerousShare(a.dangerous_share);
  s.net_gain_rule = *learning::ParseNetGainRule(a.net_gain_rule);
  s.nn.replay = a.nn_replay;
  s.nn.hidden = a.nn_hidden;
  s.nn.simulated_samples = a.nn_samples;
  s.nn.memory = a.nn_memory;
  s.nn.prior_weight = a.nn_prior;
  CheckVolSettings(s);
  return s;
}

// --runs, --seed and --threads into any VOL job's settings.
template <class Settings>
void SetRuns(const VolCommonArgs& a, Settings& s) {
  s.runs = a.runs;
  s.seed = a.seed;
  s.threads = a.threads;
}

std::string Percent(const learning::MeanSd& s) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.1f%% \u00b1 %.1f%%", s.mean, s.sd);
  return buffer;
}

// ---------------------------------------------------------------- vol

void PrintVolHeader(const VolArgs& a, const learning::VolSettings& settings) {
  std::cout << "sera learn vol: dynamic block stacking (seed §3.6.1), p_e " << a.pe << ", "
            << a.steps << " time steps, " << a.common.runs << " runs, seed " << a.common.seed
            << "\n"
            << "  Q-learning gamma " << settings.learning.gamma << ", alpha "
            << settings.learning.alpha << ", epsilon " << settings.learning.epsilon
            << "; eps_safety " << settings.safety << " (learn when I_G + I_C is "
            << (settings.net_gain_rule == learning::NetGainRule::kAbove ? "above" : "at least")
            << " it; |a_d|/|A| " << learning::DangerousShareName(settings.dangerous_share)
            << " reading); a learning phase ends after "
            << settings.converge_window << " consecutive converged episodes (at most "
            << settings.max_learning_episodes << "), "
            << (settings.relearn_from_scratch ? "each from an empty Q-table"
                                              : "each continuing from the current Q-table")
            << "\n"
            << "  models: MLE (3.3); NN (3.4) K=" << settings.nn.replay << ", " << settings.nn.hidden
            << " hidden, " << settings.nn.simulated_samples
            << " simulated samples per replayed experience, memory " << settings.nn.memory
            << ", prior " << settings.nn.prior_weight << "; Bayes Beta(" << settings.bayes_prior_a << "," << settings.bayes_prior_b
            << ") posterior mean\n"
            << "  decisions to learn: the strategy's own decisions (failure-check learnings are "
               "counted apart as forced)\n"
            << "  decision accuracy: share of steps whose decision equals the label; "
            << learning::kDecisionLabelDefinition << "\n"
            << "  accuracy (failure label): the same with: " << learning::kFailureLabelDefinition
            << "\n";
}

void PrintVolTable(const VolComparison& c) {
  std::cout << "mean ± sd over " << c.settings.runs << " runs:\n"
            << PadRight("strategy", 26) << PadRight("decisions to learn", 21)
            << PadRight("decision accuracy", 20) << PadRight("failures", 17)
            << PadRight("forced learnings", 18) << "accuracy (failure label)\n";
  for (const VolRow& row : c.rows) {
    const learning::VolSummary& s = row.summary;
    std::cout << PadRight(row.label, 26) << PadRight(s.decisions_to_learn.ToString(1), 21)
              << PadRight(Percent(s.decision_accuracy_pct), 20)
              << PadRight(s.failures.ToString(1), 17)
              << PadRight(s.forced_learnings.ToString(1), 18)
              << Percent(s.decision_accuracy_failure_label_pct) << "\n";
  }
  std::cout << "steps where learning was needed (label), first row: "
            << c.rows.front().summary.needed_steps.ToString(1) << " of " << c.settings.vol.steps << "\n";
  int unconverged = 0;
  for (const VolRow& row : c.rows) unconverged += row.summary.unconverged_learning_phases;
  if (unconverged > 0) {
    std::cout << "note: " << unconverged << " learning phases stopped at --max-learning-episodes "
              << "without converging\n";
  }
}

void RunVolCommand(const VolArgs& a) {
  VolComparisonSettings s;
  s.vol = SettingsFrom(a.common);
  s.vol.steps = a.steps;
  s.vol.change_probability = a.pe;
  CheckVolSettings(s.vol);
  const RunFolder folder = ClaimRunFolder(a.out_dir, "vol", "--out", ExistingOutputFor(a.overwrite));  // before any work
  if (a.strategy == "all") {
    s.strategies.assign(std::begin(learning::kAllVolStrategies), std::end(learning::kAllVolStrategies));
  } else {
    s.strategies.push_back(*learning::ParseVolStrategy(a.strategy));
  }
  if (a.model == "all") {
    s.models.assign(std::begin(learning::kAllChangeModels), std::end(learning::kAllChangeModels));
  } else {
    s.models.push_back(*learning::ParseChangeModel(a.model));
  }
  SetRuns(a.common, s);
  PrintVolHeader(a, s.vol);
  const VolComparison comparison = CompareVolStrategies(s);
  PrintVolTable(comparison);
  const PlotOutcome timeline = WriteVolComparison(comparison, folder.path());
  std::cout << "wrote " << (folder.path() / "results.json").string() << ", runs.csv and timeline.csv\n";
  PrintPlot(timeline);
}

// ---------------------------------------------------------------- vol-sweep

void PrintVolSweepHeader(const VolSweep& sweep) {
  const VolSweepSettings& s = sweep.settings;
  std::cout << "sera learn vol-sweep: dynamic block stacking, p_e known (seed §3.6.1), the "
               "policy learned in the initial environment by "
            << s.runs << " seeded runs (seed " << s.seed << "), eps_safety " << s.vol.safety
            << " (learn when the net gain is "
            << (s.vol.net_gain_rule == learning::NetGainRule::kAbove ? "above" : "at least") << " it)\n"
            << "  per run: |a_d|/|A| = " << FormatFixed(sweep.inputs.front().dangerous_fraction, 3)
            << " (" << learning::DangerousShareName(s.vol.dangerous_share)
            << " reading); per change m: R_new, R_old, delta =";
  for (const learning::ChangeEffect& c : sweep.inputs.front().changes) {
    std::cout << " (" << FormatDouble(c.reward_new) << ", " << FormatDouble(c.reward_old) << ", "
              << (c.dangerous ? 1 : 0) << ")";
  }
  std::cout << " (run 0)\n";
}

// Figure 3.5 or 3.6 as a table: gain, cost and decision of each form over the grid.
void PrintVolSweepTable(const VolSweep& sweep, VolSweepAxis axis) {
  const bool against_pe = axis == VolSweepAxis::kChangeProbability;
  if (against_pe) {
    std::cout << "Figure 3.5: against p_e, epsilon " << sweep.settings.vol.learning.epsilon << "\n";
  } else {
    std::cout << "Figure 3.6: against epsilon, p_e " << sweep.settings.pe << "\n";
  }
  std::cout << "  " << PadRight(against_pe ? "p_e" : "epsilon", 22);
  for (double x : VolSweepGrid()) std::cout << std::setw(7) << FormatFixed(x, 1);
  std::cout << "\n";
  for (learning::VolForm f : learning::kAllVolForms) {
    for (int what = 0; what < 3; ++what) {
      const char* name[] = {" gain", " cost", " decision"};
      std::cout << "  " << PadRight(std::string(learning::VolFormName(f)) + name[what], 22);
      for (const VolSweepPoint& p : sweep.points(axis)) {
        if (p.form != f) continue;
        const double v = what == 0 ? p.gain.mean : what == 1 ? p.cost.mean : p.decision;
        std::cout << std::setw(7) << FormatFixed(v, what == 2 ? 2 : 3);
      }
      std::cout << "\n";
    }
  }
}

void RunVolSweep(const VolSweepArgs& a) {
  VolSweepSettings s;
  s.vol = SettingsFrom(a.common);
  if (!(a.pe >= 0.0 && a.pe <= 1.0)) {
    throw std::invalid_argument("--pe: expected [0, 1], got " + std::to_string(a.pe));
  }
  const RunFolder folder = ClaimRunFolder(a.out_dir, "vol-sweep", "--out", ExistingOutputFor(a.overwrite));  // before any work
  s.pe = a.pe;
  SetRuns(a.common, s);
  const VolSweep sweep = SweepVolIndicators(s);
  PrintVolSweepHeader(sweep);
  for (VolSweepAxis axis : kAllVolSweepAxes) {
    PrintVolSweepTable(sweep, axis);
    PrintPlot(WriteVolSweepPlot(sweep, axis, folder.path()));
  }
  WriteVolSweepCsv(sweep, folder.path());
  std::cout << "wrote " << (folder.path() / "sweep.csv").string() << "\n";
}

// ---------------------------------------------------------------- vol-estimate

void PrintVolEstimate(const VolEstimate& e) {
  const VolEstimateSettings& s = e.settings;
  std::cout << "sera learn vol-estimate: p_e " << s.vol.change_probability << ", " << s.episodes << " episodes, "
            << s.runs << " runs, seed " << s.seed << "\n"
            << "  NN: " << s.vol.nn.hidden << " hidden, " << s.vol.nn.simulated_samples
            << " simulated samples per replayed experience, memory " << s.vol.nn.memory
            << ", prior " << s.vol.nn.prior_weight
            << "; MLE, NN and Bayes (Beta(1,1)) all start at 0.5\n"
            << "mean absolute error |estimate - p_e| over the runs after episode:\n  "
            << PadRight("estimator", 12);
  std::vector<int> marks;
  for (int k : {1, 2, 3, 4, 5, 10, 20, 40, 50, 100, 200}) {
    if (k <= s.episodes) marks.push_back(k);
  }
  if (marks.empty() || marks.back() != s.episodes) marks.push_back(s.episodes);
  for (int k : marks) std::cout << std::setw(7) << k;
  std::cout << "\n";
  for (std::size_t m = 0; m < e.estimators.size(); ++m) {
    std::cout << "  " << PadRight(e.estimators[m].label, 12);
    for (int k : marks) {
      std::cout << std::setw(7) << FormatFixed(e.points[m][static_cast<std::size_t>(k - 1)].mean_abs_error, 3);
    }
    std::cout << "\n";
  }
}

void RunVolEstimate(const EstimateArgs& a) {
  VolEstimateSettings s;
  s.vol = SettingsFrom(a.common);
  s.vol.change_probability = a.pe;
  CheckVolSettings(s.vol);
  const RunFolder folder = ClaimRunFolder(a.out_dir, "vol-estimate", "--out", ExistingOutputFor(a.overwrite));  // before any work
  s.episodes = a.episodes;
  s.replays = a.replays;
  SetRuns(a.common, s);
  const VolEstimate estimate = EstimateChangeProbability(s);
  PrintVolEstimate(estimate);
  const PlotOutcome plot = WriteVolEstimate(estimate, folder.path());
  std::cout << "wrote " << (folder.path() / "estimate.csv").string() << "\n";
  PrintPlot(plot);
}

}  // namespace

void AddVolCommands(CLI::App* learn) {
  auto vol = std::make_shared<VolArgs>();
  CLI::App* cmd = learn->add_subcommand(
      "vol", "Value of learning: when to re-learn in a changing environment (seed Table 3.1, "
             "Figure 3.4)");
  AddVolCommonOptions(cmd, vol->common, "exploration rate of learning and of I_C (default 0.1)");
  cmd->add_option("--steps", vol->steps, "time steps per run (default 100)")
      ->check(IntegerWithin(1, 100000));
  cmd->add_option("--pe", vol->pe, "true environment change probability p_e (default 0.3)")
      ->check(Within(0.0, 1.0));
  cmd->add_option("--model", vol->model, "mle|nn|bayes|all (default all)")
      ->check(CLI::IsMember({"mle", "nn", "bayes", "all"}));
  cmd->add_option("--strategy", vol->strategy,
                  "always|never|optimistic|realistic|pessimistic|all (default all)")
      ->check(CLI::IsMember({"always", "never", "optimistic", "realistic", "pessimistic", "all"}));
  AddOutputOptions(cmd, &vol->out_dir, &vol->overwrite,
                   "output folder for results.json, runs.csv, timeline.csv/png (default: a new runs/vol-<timestamp>)");
  cmd->callback([vol]() { RunVolCommand(*vol); });

  auto sweep = std::make_shared<VolSweepArgs>();
  CLI::App* sw = learn->add_subcommand(
      "vol-sweep", "Indicators and decisions against p_e and epsilon, 0..1 by 0.1 (seed Figures "
                   "3.5, 3.6) into sweep.csv and plots");
  AddVolCommonOptions(sw, sweep->common, "epsilon of the p_e sweep, Figure 3.5 (default 0.1)");
  sw->add_option("--pe", sweep->pe, "p_e of the epsilon sweep, Figure 3.6 (default 0.1)")
      ->check(Within(0.0, 1.0));
  AddOutputOptions(sw, &sweep->out_dir, &sweep->overwrite, "output folder (default: a new runs/vol-sweep-<timestamp>)");
  sw->callback([sweep]() { RunVolSweep(*sweep); });

  auto estimate = std::make_shared<EstimateArgs>();
  CLI::App* es = learn->add_subcommand(
      "vol-estimate",
      "The p_e estimate against episodes for MLE, NN with K = 1..4 and Bayes (seed Figure 3.3)");
  AddVolCommonOptions(es, estimate->common, "");
  es->add_option("--episodes", estimate->episodes, "observed transitions (default 50)")
      ->check(IntegerWithin(1, 100000));
  es->add_option("--pe", estimate->pe, "true change probability (default 0.3)")
      ->check(Within(0.0, 1.0));
  es->add_option("--replays", estimate->replays, "values of K for the NN curves (default 1 2 3 4)")
      ->check(IntegerWithin(1, 1000));
  AddOutputOptions(es, &estimate->out_dir, &estimate->overwrite, "output folder (default: a new runs/vol-estimate-<timestamp>)");
  es->callback([estimate]() { RunVolEstimate(*estimate); });
}

}  // namespace sera::toolbox
