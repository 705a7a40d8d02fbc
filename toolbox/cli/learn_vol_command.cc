// `sera learn vol`, `vol-sweep` and `vol-estimate`: value of learning, seed
// ch. 3 (§3.4-3.6). `vol` compares when-to-learn strategies on the dynamic
// block stacking (Table 3.1, Figure 3.4), `vol-sweep` shows the indicators
// and the decision against p_e and ε (Figures 3.5, 3.6), `vol-estimate` the
// change-probability estimators against episodes (Figure 3.3).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/learning/random.h"
#include "sera/learning/statistics.h"
#include "sera/learning/vol_experiment.h"
#include "sera/models/dynamic_block_stacking.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/cli/learn_commands.h"
#include "sera/toolbox/io/learn_report.h"
#include "sera/toolbox/io/solver_json.h"

namespace sera::toolbox {
namespace {

using learning::ChangeModelKind;
using learning::VolForm;
using learning::VolStrategy;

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
  std::string dangerous_share = "start";  // |a_d|/|A| reading (issue 11, item 7)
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

struct SweepArgs {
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
      ->check(IntegerWithin(0, 1024));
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
  cmd->add_option("--dangerous-share", a.dangerous_share,
                  "|a_d|/|A| of the cost indicator: start (share at the start state, default), path "
                  "(pooled over the states the greedy policy visits), single (one dangerous action)")
      ->check(CLI::IsMember({"start", "path", "single"}));
  if (epsilon_help.empty()) return;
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
  s.nn.replay = a.nn_replay;
  s.nn.hidden = a.nn_hidden;
  s.nn.simulated_samples = a.nn_samples;
  s.nn.memory = a.nn_memory;
  s.nn.prior_weight = a.nn_prior;
  CheckVolSettings(s);
  return s;
}

std::string ModelLabel(ChangeModelKind kind, int replay) {
  switch (kind) {
    case ChangeModelKind::kMle:
      return "MLE";
    case ChangeModelKind::kNeural:
      return "NN (K=" + std::to_string(replay) + ")";
    case ChangeModelKind::kBayes:
      return "Bayes";
  }
  return "?";
}

std::string RowLabel(VolStrategy strategy, ChangeModelKind kind, int replay) {
  switch (strategy) {
    case VolStrategy::kAlways:
      return "always learning";
    case VolStrategy::kNever:
      return "no learning";
    default:
      return std::string(learning::VolStrategyName(strategy)) + ", " + ModelLabel(kind, replay);
  }
}

std::string Percent(const learning::MeanSd& s) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.1f%% \u00b1 %.1f%%", s.mean, s.sd);
  return buffer;
}

std::string Fixed(double v, int digits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << v;
  return out.str();
}

void DrawOrNote(const std::string& script, const std::filesystem::path& png) {
  std::string why;
  if (RunGnuplot(script, png, &why)) {
    std::cout << "wrote " << png.string() << "\n";
  } else {
    std::cout << "note: " << png.filename().string() << " not drawn: " << why << "\n";
  }
}

// ---------------------------------------------------------------- vol

struct VolRow {
  VolStrategy strategy;
  ChangeModelKind model;
  std::string label;
  std::vector<learning::VolRun> runs;
  learning::VolSummary summary;
};

// Figure 3.4: per VOL row (strategy x model), run 0's indicators of its own
// form and its decisions over time; one panel per row, models side by side.
std::string TimelineScript(const std::vector<const VolRow*>& rows, int columns,
                           const std::string& png) {
  std::ostringstream g;
  const int panels = static_cast<int>(rows.size());
  const int grid_rows = (panels + columns - 1) / columns;
  g << "set terminal pngcairo size " << 560 * columns << "," << 360 * grid_rows
    << " font ',9'\nset output " << GnuplotPath(png) << "\nset grid\nset key top right font ',8'\n";
  for (int k = 0; k < panels; ++k) {
    const VolRow& row = *rows[static_cast<std::size_t>(k)];
    const VolForm form = *learning::FormOf(row.strategy);
    g << "$d" << k << " << EOD\n";
    const learning::VolRun& run = row.runs.front();
    for (std::size_t t = 0; t < run.steps.size(); ++t) {
      const learning::VolStep& st = run.steps[t];
      g << t << " " << FormatDouble(st.indicators.Gain(form)) << " "
        << FormatDouble(st.indicators.Cost(form)) << " " << FormatDouble(st.change_probability)
        << " " << (st.decided ? 1 : 0) << " " << (st.learning_needed ? 1 : 0) << "\n";
    }
    g << "EOD\n";
  }
  g << "set multiplot layout " << grid_rows << "," << columns << "\n";
  for (int k = 0; k < panels; ++k) {
    const VolRow& row = *rows[static_cast<std::size_t>(k)];
    g << "set title " << GnuplotString(row.label + " (run 0; Figure 3.4)") << "\n"
      << "set xlabel 'time step'\nset ylabel 'indicator'\nset yrange [-1.2:1.2]\n"
      << "plot $d" << k << " using 1:2 with lines lw 2 title 'I_G', "
      << "$d" << k << " using 1:3 with lines lw 2 title 'I_C', "
      << "$d" << k << " using 1:4 with lines dt 2 title 'p_e estimate', "
      << "$d" << k << " using 1:($5 > 0 ? 1.05 : 1/0) with points pt 7 ps 0.5 title 'decide to learn', "
      << "$d" << k << " using 1:($6 > 0 ? -1.05 : 1/0) with points pt 2 ps 0.5 title 'learning needed (truth)'\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

void RunVolCommand(const VolArgs& a) {
  learning::VolSettings settings = SettingsFrom(a.common);
  settings.steps = a.steps;
  settings.change_probability = a.pe;
  CheckVolSettings(settings);
  const RunFolder folder = ClaimRunFolder(a.out_dir, "vol", "--out", ExistingOutputFor(a.overwrite));  // before any work

  std::vector<VolStrategy> strategies;
  if (a.strategy == "all") {
    strategies.assign(std::begin(learning::kAllVolStrategies), std::end(learning::kAllVolStrategies));
  } else {
    strategies.push_back(*learning::ParseVolStrategy(a.strategy));
  }
  std::vector<ChangeModelKind> models;
  if (a.model == "all") {
    models.assign(std::begin(learning::kAllChangeModels), std::end(learning::kAllChangeModels));
  } else {
    models.push_back(*learning::ParseChangeModel(a.model));
  }
  const models::DynamicBlockStacking env;
  const int k = settings.nn.replay;

  std::cout << "sera learn vol: dynamic block stacking (seed §3.6.1), p_e " << a.pe << ", "
            << a.steps << " time steps, " << a.common.runs << " runs, seed " << a.common.seed
            << "\n"
            << "  Q-learning gamma " << settings.learning.gamma << ", alpha "
            << settings.learning.alpha << ", epsilon " << settings.learning.epsilon
            << "; eps_safety " << settings.safety << "; a learning phase ends after "
            << settings.converge_window << " consecutive converged episodes (at most "
            << settings.max_learning_episodes << "), "
            << (settings.relearn_from_scratch ? "each from an empty Q-table"
                                              : "each continuing from the current Q-table")
            << "\n"
            << "  models: MLE (3.3); NN (3.4) K=" << k << ", " << settings.nn.hidden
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

  std::vector<VolRow> rows;
  for (VolStrategy s : strategies) {
    if (!learning::FormOf(s)) {
      rows.push_back({s, models.front(), RowLabel(s, models.front(), k), {}, {}});
      continue;
    }
    for (ChangeModelKind m : models) rows.push_back({s, m, RowLabel(s, m, k), {}, {}});
  }
  for (VolRow& row : rows) {
    row.runs = learning::RunVolRepeated(env, row.strategy, row.model, settings, a.common.runs,
                                        a.common.seed, a.common.threads);
    row.summary = learning::SummarizeVolRuns(row.runs);
  }

  std::cout << "mean ± sd over " << a.common.runs << " runs:\n"
            << PadRight("strategy", 26) << PadRight("decisions to learn", 21)
            << PadRight("decision accuracy", 20) << PadRight("failures", 17)
            << PadRight("forced learnings", 18) << "accuracy (failure label)\n";
  for (const VolRow& row : rows) {
    const learning::VolSummary& s = row.summary;
    std::cout << PadRight(row.label, 26) << PadRight(s.decisions_to_learn.ToString(1), 21)
              << PadRight(Percent(s.decision_accuracy_pct), 20)
              << PadRight(s.failures.ToString(1), 17)
              << PadRight(s.forced_learnings.ToString(1), 18)
              << Percent(s.decision_accuracy_failure_label_pct) << "\n";
  }
  const learning::VolSummary& first = rows.front().summary;
  std::cout << "steps where learning was needed (label), first row: "
            << first.needed_steps.ToString(1) << " of " << a.steps << "\n";
  int unconverged = 0;
  for (const VolRow& row : rows) unconverged += row.summary.unconverged_learning_phases;
  if (unconverged > 0) {
    std::cout << "note: " << unconverged << " learning phases stopped at --max-learning-episodes "
              << "without converging\n";
  }

  const std::filesystem::path out = folder.path();
  nlohmann::json json = {
      {"command", "learn vol"},
      {"environment", {{"name", env.name()}, {"changes", env.num_changes()},
                       {"description", "dynamic block stacking of seed §3.6.1"}}},
      {"settings",
       {{"steps", settings.steps},
        {"change_probability", settings.change_probability},
        {"alpha", settings.learning.alpha},
        {"gamma", settings.learning.gamma},
        {"epsilon", settings.learning.epsilon},
        {"safety", settings.safety},
        {"converge_window", settings.converge_window},
        {"max_learning_episodes", settings.max_learning_episodes},
        {"max_steps_per_episode", settings.max_steps_per_episode},
        {"relearn", settings.relearn_from_scratch ? "fresh" : "warm"},
        {"nn", {{"replay", settings.nn.replay},
                {"hidden", settings.nn.hidden},
                {"simulated_samples", settings.nn.simulated_samples},
                {"memory", settings.nn.memory},
                {"prior_weight", settings.nn.prior_weight},
                {"initial_change_probability", settings.nn.initial_change_probability},
                {"max_iterations", settings.nn.max_iterations}}},
        {"bayes_prior", {settings.bayes_prior_a, settings.bayes_prior_b}},
        {"mle_no_data_estimate", settings.mle_no_data_estimate},
        {"runs", a.common.runs},
        {"seed", a.common.seed}}},
      {"labels", {{"decision_accuracy", learning::kDecisionLabelDefinition},
                  {"decision_accuracy_failure_label", learning::kFailureLabelDefinition}}},
      {"rows", nlohmann::json::array()}};
  for (const VolRow& row : rows) {
    const learning::VolSummary& s = row.summary;
    json["rows"].push_back(
        {{"label", row.label},
         {"strategy", std::string(learning::VolStrategyName(row.strategy))},
         {"model", learning::FormOf(row.strategy)
                       ? std::string(learning::ChangeModelName(row.model))
                       : std::string("none")},
         {"runs", s.runs},
         {"decisions_to_learn", MeanSdJson(s.decisions_to_learn)},
         {"decision_accuracy_pct", MeanSdJson(s.decision_accuracy_pct)},
         {"failures", MeanSdJson(s.failures)},
         {"forced_learnings", MeanSdJson(s.forced_learnings)},
         {"needed_steps", MeanSdJson(s.needed_steps)},
         {"decision_accuracy_failure_label_pct", MeanSdJson(s.decision_accuracy_failure_label_pct)},
         {"learning_episodes", MeanSdJson(s.learning_episodes)},
         {"unconverged_learning_phases", s.unconverged_learning_phases}});
  }
  WriteJsonFile(out / "results.json", json);

  CsvTable runs_csv({"strategy", "model", "run", "run_seed", "decisions_to_learn",
                     "decision_accuracy", "failures", "execution_failures", "forced_learnings",
                     "needed_steps", "decision_accuracy_failure_label", "learning_episodes",
                     "unconverged_learning_phases", "best_learning_step",
                     "initial_learning_episodes", "initial_learning_failures"});
  CsvTable timeline({"strategy", "model", "run", "step", "change", "p_hat", "gain_optimistic",
                     "gain_realistic", "gain_pessimistic", "cost_optimistic", "cost_realistic",
                     "cost_pessimistic", "decided", "execution_failure", "forced", "failures",
                     "learning_episodes", "learning_needed", "policy_would_fail"});
  for (const VolRow& row : rows) {
    const std::string strategy(learning::VolStrategyName(row.strategy));
    const std::string model = learning::FormOf(row.strategy)
                                  ? std::string(learning::ChangeModelName(row.model))
                                  : std::string("none");
    for (std::size_t i = 0; i < row.runs.size(); ++i) {
      const learning::VolRun& r = row.runs[i];
      runs_csv.AddRow({strategy, model, std::to_string(i),
                       std::to_string(learning::StreamSeed(a.common.seed, i)),
                       std::to_string(r.decisions_to_learn), FormatDouble(r.decision_accuracy),
                       std::to_string(r.failures), std::to_string(r.execution_failures),
                       std::to_string(r.forced_learnings), std::to_string(r.needed_steps),
                       FormatDouble(r.decision_accuracy_failure_label),
                       std::to_string(r.learning_episodes),
                       std::to_string(r.unconverged_learning_phases),
                       std::to_string(r.best_learning_step),
                       std::to_string(r.initial_learning_episodes),
                       std::to_string(r.initial_learning_failures)});
    }
    const learning::VolRun& r0 = row.runs.front();
    for (std::size_t t = 0; t < r0.steps.size(); ++t) {
      const learning::VolStep& st = r0.steps[t];
      std::vector<std::string> cells = {strategy, model, "0", std::to_string(t),
                                        std::to_string(st.change),
                                        FormatDouble(st.change_probability)};
      for (VolForm f : learning::kAllVolForms) cells.push_back(FormatDouble(st.indicators.Gain(f)));
      for (VolForm f : learning::kAllVolForms) cells.push_back(FormatDouble(st.indicators.Cost(f)));
      for (bool b : {st.decided, st.execution_failure, st.forced}) cells.push_back(b ? "1" : "0");
      cells.push_back(std::to_string(st.failures));
      cells.push_back(std::to_string(st.learning_episodes));
      cells.push_back(st.learning_needed ? "1" : "0");
      cells.push_back(st.policy_would_fail ? "1" : "0");
      timeline.AddRow(std::move(cells));
    }
  }
  runs_csv.Write(out / "runs.csv");
  timeline.Write(out / "timeline.csv");
  std::cout << "wrote " << (out / "results.json").string() << ", runs.csv and timeline.csv\n";

  std::vector<const VolRow*> vol_rows;
  for (const VolRow& row : rows) {
    if (learning::FormOf(row.strategy)) vol_rows.push_back(&row);
  }
  if (vol_rows.empty()) {
    std::cout << "note: timeline.png not drawn: no VOL strategy selected (always and never "
                 "compute no indicators)\n";
  } else {
    DrawOrNote(TimelineScript(vol_rows, static_cast<int>(models.size()),
                              (out / "timeline.png").string()),
               out / "timeline.png");
  }
}

// ---------------------------------------------------------------- vol-sweep

struct SweepPoint {
  double pe = 0.0;
  double epsilon = 0.0;
  VolForm form = VolForm::kOptimistic;
  learning::MeanSd gain, cost;
  double decision = 0.0;  // share of the policies for which (3.5) says learn
};

std::vector<double> Grid() {
  std::vector<double> g;
  for (int i = 0; i <= 10; ++i) g.push_back(i / 10.0);
  return g;
}

SweepPoint Evaluate(std::vector<learning::IndicatorInputs> inputs, double pe, double epsilon,
                    VolForm form, double safety) {
  SweepPoint p{pe, epsilon, form, {}, {}, 0.0};
  std::vector<double> gains, costs;
  int learn = 0;
  for (learning::IndicatorInputs& in : inputs) {
    in.change_probability = pe;
    in.epsilon = epsilon;
    const double g = learning::LearningGain(in, form);
    const double c = learning::LearningCost(in, form);
    gains.push_back(g);
    costs.push_back(c);
    learn += learning::DecideToLearn(g, c, safety) ? 1 : 0;
  }
  p.gain = learning::Summarize(gains);
  p.cost = learning::Summarize(costs);
  p.decision = static_cast<double>(learn) / static_cast<double>(inputs.size());
  return p;
}

// Figures 3.5 / 3.6: gains, costs and the decision against x, one line per form.
std::string SweepScript(const std::vector<SweepPoint>& points, bool against_pe,
                        const std::string& title, const std::string& png) {
  std::ostringstream g;
  g << "set terminal pngcairo size 1500,420 font ',10'\nset output " << GnuplotPath(png) << "\n"
    << "set grid\nset key top left\n";
  for (VolForm f : learning::kAllVolForms) {
    g << "$" << learning::VolFormName(f) << " << EOD\n";
    for (const SweepPoint& p : points) {
      if (p.form != f) continue;
      g << FormatDouble(against_pe ? p.pe : p.epsilon) << " " << FormatDouble(p.gain.mean) << " "
        << FormatDouble(p.cost.mean) << " " << FormatDouble(p.decision) << "\n";
    }
    g << "EOD\n";
  }
  const std::string x = against_pe ? "environment change probability p_e" : "exploration rate epsilon";
  g << "set multiplot layout 1,3 title " << GnuplotString(title) << "\nset xlabel " << GnuplotString(x) << "\nset xrange [0:1]\n";
  const char* what[] = {"learning gain I_G", "learning cost I_C", "decision (1 = learn)"};
  for (int col = 0; col < 3; ++col) {
    g << "set ylabel '" << what[col] << "'\n";
    g << (col == 2 ? "set yrange [-0.1:1.1]\nset offsets 0, 0, 0, 0\n"
                   : "set autoscale y\nset offsets 0, 0, graph 0.05, graph 0.05\n")
      << "plot ";
    int i = 0;
    for (VolForm f : learning::kAllVolForms) {
      g << (i++ ? ", " : "") << "$" << learning::VolFormName(f) << " using 1:" << col + 2
        << " with linespoints title '" << learning::VolFormName(f) << "'";
    }
    g << "\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

void RunVolSweep(const SweepArgs& a) {
  learning::VolSettings settings = SettingsFrom(a.common);
  if (!(a.pe >= 0.0 && a.pe <= 1.0)) {
    throw std::invalid_argument("--pe: expected [0, 1], got " + std::to_string(a.pe));
  }
  const RunFolder folder = ClaimRunFolder(a.out_dir, "vol-sweep", "--out", ExistingOutputFor(a.overwrite));  // before any work
  const models::DynamicBlockStacking env;
  // The policy is learned with the default ε 0.1; --epsilon and the grid set
  // only the ε of the cost indicator, the exploration the robot would learn with.
  learning::VolSettings learn_settings = settings;
  learn_settings.learning.epsilon = 0.1;
  const std::vector<learning::IndicatorInputs> inputs = learning::InitialPolicyIndicatorInputs(
      env, learn_settings, a.common.runs, a.common.seed, a.common.threads);

  std::cout << "sera learn vol-sweep: dynamic block stacking, p_e known (seed §3.6.1), the "
               "policy learned in the initial environment by "
            << a.common.runs << " seeded runs (seed " << a.common.seed << "), eps_safety "
            << settings.safety << "\n"
            << "  per run: |a_d|/|A| = " << Fixed(inputs.front().dangerous_fraction, 3)
            << " (" << learning::DangerousShareName(settings.dangerous_share)
            << " reading); per change m: R_new, R_old, delta =";
  for (const learning::ChangeEffect& c : inputs.front().changes) {
    std::cout << " (" << FormatDouble(c.reward_new) << ", " << FormatDouble(c.reward_old) << ", "
              << (c.dangerous ? 1 : 0) << ")";
  }
  std::cout << " (run 0)\n";

  CsvTable table({"sweep", "pe", "epsilon", "form", "runs", "gain_mean", "gain_sd", "cost_mean",
                  "cost_sd", "net_mean", "decision_share"});
  const std::filesystem::path out = folder.path();
  for (bool against_pe : {true, false}) {
    std::vector<SweepPoint> points;
    for (VolForm f : learning::kAllVolForms) {
      for (double x : Grid()) {
        points.push_back(Evaluate(inputs, against_pe ? x : a.pe, against_pe ? a.common.epsilon : x,
                                  f, settings.safety));
      }
    }
    const std::string sweep = against_pe ? "pe" : "epsilon";
    if (against_pe) {
      std::cout << "Figure 3.5: against p_e, epsilon " << a.common.epsilon << "\n";
    } else {
      std::cout << "Figure 3.6: against epsilon, p_e " << a.pe << "\n";
    }
    std::cout << "  " << PadRight(against_pe ? "p_e" : "epsilon", 22);
    for (double x : Grid()) std::cout << std::setw(7) << Fixed(x, 1);
    std::cout << "\n";
    for (VolForm f : learning::kAllVolForms) {
      for (int what = 0; what < 3; ++what) {
        const char* name[] = {" gain", " cost", " decision"};
        std::cout << "  " << PadRight(std::string(learning::VolFormName(f)) + name[what], 22);
        for (const SweepPoint& p : points) {
          if (p.form != f) continue;
          const double v = what == 0 ? p.gain.mean : what == 1 ? p.cost.mean : p.decision;
          std::cout << std::setw(7) << Fixed(v, what == 2 ? 2 : 3);
        }
        std::cout << "\n";
      }
    }
    for (const SweepPoint& p : points) {
      table.AddRow({sweep, FormatDouble(p.pe), FormatDouble(p.epsilon),
                    std::string(learning::VolFormName(p.form)), std::to_string(a.common.runs),
                    FormatDouble(p.gain.mean), FormatDouble(p.gain.sd), FormatDouble(p.cost.mean),
                    FormatDouble(p.cost.sd), FormatDouble(p.gain.mean + p.cost.mean),
                    FormatDouble(p.decision)});
    }
    const std::filesystem::path png = out / (against_pe ? "sweep_pe.png" : "sweep_epsilon.png");
    const std::string title =
        against_pe ? "Figure 3.5: epsilon " + Fixed(a.common.epsilon, 2)
                   : "Figure 3.6: p_e " + Fixed(a.pe, 2);
    DrawOrNote(SweepScript(points, against_pe, title, png.string()), png);
  }
  table.Write(out / "sweep.csv");
  std::cout << "wrote " << (out / "sweep.csv").string() << "\n";
}

// ---------------------------------------------------------------- vol-estimate

void RunVolEstimate(const EstimateArgs& a) {
  learning::VolSettings settings = SettingsFrom(a.common);
  settings.change_probability = a.pe;
  CheckVolSettings(settings);
  const RunFolder folder = ClaimRunFolder(a.out_dir, "vol-estimate", "--out", ExistingOutputFor(a.overwrite));  // before any work
  std::vector<learning::EstimatorSpec> specs = {{"MLE", ChangeModelKind::kMle, 4}};
  for (int k : a.replays) {
    specs.push_back({"NN K=" + std::to_string(k), ChangeModelKind::kNeural, k});
  }
  specs.push_back({"Bayes", ChangeModelKind::kBayes, 4});
  const models::DynamicBlockStacking env;
  const auto estimates = learning::RunEstimation(env, specs, settings, a.episodes, a.common.runs,
                                                 a.common.seed, a.common.threads);

  std::cout << "sera learn vol-estimate: p_e " << a.pe << ", " << a.episodes << " episodes, "
            << a.common.runs << " runs, seed " << a.common.seed << "\n"
            << "  NN: " << settings.nn.hidden << " hidden, " << settings.nn.simulated_samples
            << " simulated samples per replayed experience, memory " << settings.nn.memory
            << ", prior " << settings.nn.prior_weight
            << "; MLE, NN and Bayes (Beta(1,1)) all start at 0.5\n"
            << "mean absolute error |estimate - p_e| over the runs after episode:\n  "
            << PadRight("estimator", 12);
  std::vector<int> marks;
  for (int e : {1, 2, 3, 4, 5, 10, 20, 40, 50, 100, 200}) {
    if (e <= a.episodes) marks.push_back(e);
  }
  if (marks.empty() || marks.back() != a.episodes) marks.push_back(a.episodes);
  for (int e : marks) std::cout << std::setw(7) << e;
  std::cout << "\n";

  CsvTable table({"estimator", "episode", "runs", "mean", "sd", "mean_abs_error", "rmse", "run0"});
  std::vector<std::vector<double>> mae(specs.size());
  for (std::size_t m = 0; m < specs.size(); ++m) {
    for (int e = 0; e < a.episodes; ++e) {
      std::vector<double> values;
      double abs_sum = 0.0, sq_sum = 0.0;
      for (const std::vector<double>& run : estimates[m]) {
        const double v = run[static_cast<std::size_t>(e)];
        values.push_back(v);
        abs_sum += std::abs(v - a.pe);
        sq_sum += (v - a.pe) * (v - a.pe);
      }
      const learning::MeanSd s = learning::Summarize(values);
      const double n = static_cast<double>(values.size());
      mae[m].push_back(abs_sum / n);
      table.AddRow({specs[m].label, std::to_string(e + 1), std::to_string(a.common.runs),
                    FormatDouble(s.mean), FormatDouble(s.sd), FormatDouble(abs_sum / n),
                    FormatDouble(std::sqrt(sq_sum / n)), FormatDouble(values.front())});
    }
    std::cout << "  " << PadRight(specs[m].label, 12);
    for (int e : marks) std::cout << std::setw(7) << Fixed(mae[m][static_cast<std::size_t>(e - 1)], 3);
    std::cout << "\n";
  }
  const std::filesystem::path out = folder.path();
  table.Write(out / "estimate.csv");
  std::cout << "wrote " << (out / "estimate.csv").string() << "\n";

  // Figure 3.3: run 0's estimates (as the seed's single run) and the mean
  // absolute error over all runs.
  std::ostringstream g;
  const std::string png = (out / "estimate.png").string();
  g << "set terminal pngcairo size 1400,480 font ',10'\nset output " << GnuplotPath(png) << "\n"
    << "set grid\nset key top right\n";
  for (std::size_t m = 0; m < specs.size(); ++m) {
    g << "$m" << m << " << EOD\n";
    for (int e = 0; e < a.episodes; ++e) {
      g << e + 1 << " " << FormatDouble(estimates[m].front()[static_cast<std::size_t>(e)]) << " "
        << FormatDouble(mae[m][static_cast<std::size_t>(e)]) << "\n";
    }
    g << "EOD\n";
  }
  g << "set multiplot layout 1,2\nset xlabel 'episode'\n";
  for (int col = 0; col < 2; ++col) {
    g << "set title '" << (col == 0 ? "p_e estimate, run 0 (Figure 3.3)" : "mean |estimate - p_e| over the runs")
      << "'\nset ylabel '" << (col == 0 ? "estimate" : "mean absolute error") << "'\n"
      << (col == 0 ? "set yrange [0:1]\n" : "set autoscale y\n") << "plot ";
    for (std::size_t m = 0; m < specs.size(); ++m) {
      g << (m ? ", " : "") << "$m" << m << " using 1:" << col + 2 << " with lines lw 2 title "
        << GnuplotString(specs[m].label);
    }
    if (col == 0) g << ", " << FormatDouble(a.pe) << " with lines dt 2 lc 'black' title 'p_e'";
    g << "\n";
  }
  g << "unset multiplot\n";
  DrawOrNote(g.str(), out / "estimate.png");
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

  auto sweep = std::make_shared<SweepArgs>();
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
