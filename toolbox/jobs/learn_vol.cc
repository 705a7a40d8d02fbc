#include "sera/toolbox/jobs/learn_vol.h"

#include <sstream>

#include <nlohmann/json.hpp>

#include "sera/learning/random.h"
#include "sera/models/dynamic_block_stacking.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gnuplot.h"
#include "sera/toolbox/io/learn_report.h"
#include "sera/toolbox/io/solver_json.h"

namespace sera::toolbox {
namespace {

using learning::ChangeModelKind;
using learning::VolForm;
using learning::VolStrategy;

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

// The model a row names: none for always and never, which compute no indicators.
std::string ModelName(const VolRow& row) {
  return learning::FormOf(row.strategy) ? std::string(learning::ChangeModelName(row.model)) : std::string("none");
}

// Figure 3.4: per VOL row (strategy x model), run 0's indicators of its own
// form and its decisions over time; one panel per row, models side by side.
std::string TimelineScript(const std::vector<const VolRow*>& rows, int columns, const std::string& png) {
  std::ostringstream g;
  const int panels = static_cast<int>(rows.size());
  const int grid_rows = (panels + columns - 1) / columns;
  g << "set terminal pngcairo size " << 560 * columns << "," << 360 * grid_rows << " font ',9'\nset output "
    << GnuplotPath(png) << "\nset grid\nset key top right font ',8'\n";
  for (int k = 0; k < panels; ++k) {
    const VolRow& row = *rows[static_cast<std::size_t>(k)];
    const VolForm form = *learning::FormOf(row.strategy);
    g << "$d" << k << " << EOD\n";
    const learning::VolRun& run = row.runs.front();
    for (std::size_t t = 0; t < run.steps.size(); ++t) {
      const learning::VolStep& st = run.steps[t];
      g << t << " " << FormatDouble(st.indicators.Gain(form)) << " " << FormatDouble(st.indicators.Cost(form)) << " "
        << FormatDouble(st.change_probability) << " " << (st.decided ? 1 : 0) << " " << (st.learning_needed ? 1 : 0)
        << "\n";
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

nlohmann::json SettingsJson(const VolComparisonSettings& c) {
  const learning::VolSettings& s = c.vol;
  return {{"steps", s.steps},
          {"change_probability", s.change_probability},
          {"alpha", s.learning.alpha},
          {"gamma", s.learning.gamma},
          {"epsilon", s.learning.epsilon},
          {"safety", s.safety},
          {"net_gain_rule", learning::NetGainRuleName(s.net_gain_rule)},
          {"dangerous_share", learning::DangerousShareName(s.dangerous_share)},
          {"converge_window", s.converge_window},
          {"max_learning_episodes", s.max_learning_episodes},
          {"max_steps_per_episode", s.max_steps_per_episode},
          {"relearn", s.relearn_from_scratch ? "fresh" : "warm"},
          {"nn", {{"replay", s.nn.replay},
                  {"hidden", s.nn.hidden},
                  {"simulated_samples", s.nn.simulated_samples},
                  {"memory", s.nn.memory},
                  {"prior_weight", s.nn.prior_weight},
                  {"initial_change_probability", s.nn.initial_change_probability},
                  {"max_iterations", s.nn.max_iterations}}},
          {"bayes_prior", {s.bayes_prior_a, s.bayes_prior_b}},
          {"mle_no_data_estimate", s.mle_no_data_estimate},
          {"runs", c.runs},
          {"seed", c.seed}};
}

nlohmann::json ResultsJson(const VolComparison& c) {
  nlohmann::json json = {
      {"command", "learn vol"},
      {"environment", {{"name", c.environment_name}, {"changes", c.environment_changes},
                       {"description", "dynamic block stacking of seed §3.6.1"}}},
      {"settings", SettingsJson(c.settings)},
      {"labels", {{"decision_accuracy", learning::kDecisionLabelDefinition},
                  {"decision_accuracy_failure_label", learning::kFailureLabelDefinition}}},
      {"rows", nlohmann::json::array()}};
  for (const VolRow& row : c.rows) {
    const learning::VolSummary& s = row.summary;
    json["rows"].push_back(
        {{"label", row.label},
         {"strategy", std::string(learning::VolStrategyName(row.strategy))},
         {"model", ModelName(row)},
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
  return json;
}

CsvTable RunsTable(const VolComparison& c) {
  CsvTable runs_csv({"strategy", "model", "run", "run_seed", "decisions_to_learn", "decision_accuracy", "failures",
                     "execution_failures", "forced_learnings", "needed_steps", "decision_accuracy_failure_label",
                     "learning_episodes", "unconverged_learning_phases", "best_learning_step",
                     "initial_learning_episodes", "initial_learning_failures"});
  for (const VolRow& row : c.rows) {
    const std::string strategy(learning::VolStrategyName(row.strategy));
    for (std::size_t i = 0; i < row.runs.size(); ++i) {
      const learning::VolRun& r = row.runs[i];
      runs_csv.AddRow({strategy, ModelName(row), std::to_string(i),
                       std::to_string(learning::StreamSeed(c.settings.seed, i)), std::to_string(r.decisions_to_learn),
                       FormatDouble(r.decision_accuracy), std::to_string(r.failures),
                       std::to_string(r.execution_failures), std::to_string(r.forced_learnings),
                       std::to_string(r.needed_steps), FormatDouble(r.decision_accuracy_failure_label),
                       std::to_string(r.learning_episodes), std::to_string(r.unconverged_learning_phases),
                       std::to_string(r.best_learning_step), std::to_string(r.initial_learning_episodes),
                       std::to_string(r.initial_learning_failures)});
    }
  }
  return runs_csv;
}

// Run 0 of every row, step by step.
CsvTable TimelineTable(const VolComparison& c) {
  CsvTable timeline({"strategy", "model", "run", "step", "change", "p_hat", "gain_optimistic", "gain_realistic",
                     "gain_pessimistic", "cost_optimistic", "cost_realistic", "cost_pessimistic", "decided",
                     "execution_failure", "forced", "failures", "learning_episodes", "learning_needed",
                     "policy_would_fail"});
  for (const VolRow& row : c.rows) {
    const learning::VolRun& r0 = row.runs.front();
    for (std::size_t t = 0; t < r0.steps.size(); ++t) {
      const learning::VolStep& st = r0.steps[t];
      std::vector<std::string> cells = {std::string(learning::VolStrategyName(row.strategy)), ModelName(row), "0",
                                        std::to_string(t), std::to_string(st.change),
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
  return timeline;
}

}  // namespace

VolComparison CompareVolStrategies(const VolComparisonSettings& s) {
  const models::DynamicBlockStacking env;
  VolComparison c{s, env.name(), env.num_changes(), {}};
  const int k = s.vol.nn.replay;
  for (VolStrategy strategy : s.strategies) {
    if (!learning::FormOf(strategy)) {
      c.rows.push_back({strategy, s.models.front(), RowLabel(strategy, s.models.front(), k), {}, {}});
      continue;
    }
    for (ChangeModelKind m : s.models) c.rows.push_back({strategy, m, RowLabel(strategy, m, k), {}, {}});
  }
  for (VolRow& row : c.rows) {
    row.runs = learning::RunVolRepeated(env, row.strategy, row.model, s.vol, s.runs, s.seed, s.threads);
    row.summary = learning::SummarizeVolRuns(row.runs);
  }
  return c;
}

PlotOutcome WriteVolComparison(const VolComparison& c, const std::filesystem::path& out) {
  WriteJsonFile(out / "results.json", ResultsJson(c));
  RunsTable(c).Write(out / "runs.csv");
  TimelineTable(c).Write(out / "timeline.csv");
  std::vector<const VolRow*> vol_rows;
  for (const VolRow& row : c.rows) {
    if (learning::FormOf(row.strategy)) vol_rows.push_back(&row);
  }
  const std::filesystem::path png = out / "timeline.png";
  if (vol_rows.empty()) {
    return PlotNotDrawn(png, "no VOL strategy selected (always and never compute no indicators)");
  }
  return DrawPlot(TimelineScript(vol_rows, static_cast<int>(c.settings.models.size()), png.string()), png);
}

}  // namespace sera::toolbox
