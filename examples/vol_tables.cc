// Seed Table 3.1 reproduced beside the seed's own numbers: always learning,
// no learning and value of learning (optimistic, realistic, pessimistic) with
// the MLE and neural (K = 4) environment models, plus the Beta-Bernoulli
// model the seed does not have, on the dynamic block stacking (p_e 0.3,
// ε 0.1, 100 time steps, 20 seeded runs); then the seed's claims (§3.6.3)
// checked on our runs, and where and why ours differs.
//
//   example_vol_tables [--dangerous-share single|start|path]
//
// --dangerous-share picks the reading of |a_d|/|A| in the cost indicator
// (learning::DangerousShare; single by default, as sera learn vol).
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "sera/learning/vol_experiment.h"
#include "sera/models/dynamic_block_stacking.h"

using namespace sera;
using learning::ChangeModelKind;
using learning::VolStrategy;

namespace {

// The seed's CSV (examples/seed_tables/) as rows of name -> cell.
std::vector<std::map<std::string, std::string>> ReadCsv(const std::string& name) {
  std::ifstream in(std::string(SERA_SOURCE_DIR) + "/examples/seed_tables/" + name);
  std::vector<std::map<std::string, std::string>> rows;
  std::vector<std::string> header;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
    if (header.empty()) {
      header = cells;
      continue;
    }
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < cells.size() && i < header.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  if (rows.empty()) throw std::runtime_error("cannot read examples/seed_tables/" + name);
  return rows;
}

// "mean±sd" of the seed, or "-" for a row the seed does not have.
std::string Seed(const std::vector<std::map<std::string, std::string>>& rows,
                 const std::string& key, const std::string& column, const char* unit = "") {
  for (const auto& row : rows) {
    if (row.at("strategy") == key) {
      return row.at(column + "_mean") + unit + "±" + row.at(column + "_sd") + unit;
    }
  }
  return "-";
}

void Row(const std::vector<std::string>& cells, int first = 26, int width = 26) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const int w = i == 0 ? first : width;
    int columns = 0;
    for (unsigned char c : cells[i]) columns += (c & 0xC0) != 0x80;
    line += cells[i] + std::string(static_cast<std::size_t>(std::max(1, w - columns)), ' ');
  }
  std::printf("%s\n", line.c_str());
}

std::string Pct(const learning::MeanSd& s) {
  char b[64];
  std::snprintf(b, sizeof b, "%.1f%% \u00b1 %.1f%%", s.mean, s.sd);
  return b;
}

int claims_failed = 0;
void Claim(bool holds, const std::string& text, const std::string& why_not = "") {
  std::printf("  [%s] %s\n", holds ? "holds" : "DOES NOT HOLD", text.c_str());
  if (!holds) {
    ++claims_failed;
    if (!why_not.empty()) std::printf("      why: %s\n", why_not.c_str());
  }
}

struct Result {
  std::string label;
  std::string seed_key;  // row of table_3_1_vol.csv, "" if the seed has none
  VolStrategy strategy;
  ChangeModelKind model;
  learning::VolSummary s;
};

}  // namespace

int main(int argc, char** argv) {
  learning::VolSettings settings;  // p_e 0.3, ε 0.1, γ 0.99, α 0.2, 100 steps
  if (argc == 3 && std::string(argv[1]) == "--dangerous-share") {
    const auto share = learning::ParseDangerousShare(argv[2]);
    if (!share) {
      std::fprintf(stderr, "--dangerous-share: expected single, start or path\n");
      return 2;
    }
    settings.dangerous_share = *share;
  } else if (argc != 1) {
    std::fprintf(stderr, "usage: %s [--dangerous-share single|start|path]\n", argv[0]);
    return 2;
  }
  const models::DynamicBlockStacking env;
  constexpr int kRuns = 20;
  constexpr std::uint64_t kSeed = 1;
  const auto seed_rows = ReadCsv("table_3_1_vol.csv");

  std::vector<Result> results = {
      {"Always Learning", "always_learning", VolStrategy::kAlways, ChangeModelKind::kMle, {}},
      {"No Learning", "no_learning", VolStrategy::kNever, ChangeModelKind::kMle, {}}};
  for (VolStrategy s : {VolStrategy::kOptimistic, VolStrategy::kRealistic, VolStrategy::kPessimistic}) {
    std::string name(learning::VolStrategyName(s));
    std::string title = name;
    title[0] = static_cast<char>(title[0] - 'a' + 'A');
    results.push_back({title + " with MLE", name + "_mle", s, ChangeModelKind::kMle, {}});
    results.push_back({title + " with NN (K=4)", name + "_nn_k4", s, ChangeModelKind::kNeural, {}});
    results.push_back({title + " with Bayes", "", s, ChangeModelKind::kBayes, {}});
  }
  for (Result& r : results) {
    const auto runs = learning::RunVolRepeated(env, r.strategy, r.model, settings, kRuns, kSeed);
    r.s = learning::SummarizeVolRuns(runs);
  }
  auto find = [&](VolStrategy s, ChangeModelKind m) -> const learning::VolSummary& {
    for (const Result& r : results) {
      if (r.strategy == s && (!learning::FormOf(s) || r.model == m)) return r.s;
    }
    throw std::logic_error("missing row");
  };

  std::printf(
      "Table 3.1: dynamic block stacking, p_e %.1f, epsilon %.1f, gamma %.2f, alpha %.1f, "
      "eps_safety %.0f, %d time steps, %d runs (seed %llu), |a_d|/|A| read as %s.\n"
      "Cells: ours mean ± sd (the seed's). Decision accuracy: share of steps whose decision\n"
      "equals the label: %s.\n\n",
      settings.change_probability, settings.learning.epsilon, settings.learning.gamma,
      settings.learning.alpha, settings.safety, settings.steps, kRuns,
      static_cast<unsigned long long>(kSeed), std::string(learning::DangerousShareName(settings.dangerous_share)).c_str(),
      learning::kDecisionLabelDefinition);
  Row({"strategy", "decisions to learn", "decision accuracy", "failures"});
  for (const Result& r : results) {
    Row({r.label,
         r.s.decisions_to_learn.ToString(1) + " (" + Seed(seed_rows, r.seed_key, "decisions_to_learn") + ")",
         Pct(r.s.decision_accuracy_pct) + " (" +
             Seed(seed_rows, r.seed_key, "decision_accuracy_pct", "%") + ")",
         r.s.failures.ToString(1) + " (" + Seed(seed_rows, r.seed_key, "failures") + ")"});
  }
  std::printf("\nThe same runs with the other label (%s), and the failure-check learnings:\n",
              learning::kFailureLabelDefinition);
  Row({"strategy", "accuracy (failure label)", "forced learnings", "learning episodes"});
  for (const Result& r : results) {
    Row({r.label, Pct(r.s.decision_accuracy_failure_label_pct), r.s.forced_learnings.ToString(1),
         r.s.learning_episodes.ToString(0)});
  }
  const learning::VolSummary& always = find(VolStrategy::kAlways, ChangeModelKind::kMle);
  const learning::VolSummary& never = find(VolStrategy::kNever, ChangeModelKind::kMle);
  // Always learning decides "learn" at every step, so its accuracy under a
  // label is the share of steps with that label.
  std::printf("Steps that needed learning, under always learning: %.1f ± %.1f of %d (label); "
              "%.1f%% would have failed (failure label).\n",
              always.needed_steps.mean, always.needed_steps.sd, settings.steps,
              always.decision_accuracy_failure_label_pct.mean);

  // The decision thresholds on p̂_e, from the indicators of run 0's learned policy.
  const learning::IndicatorInputs in =
      learning::InitialPolicyIndicatorInputs(env, settings, 1, kSeed).front();
  double max_delta = -1e300, min_delta = 1e300, mean_delta = 0.0, dangerous = 0.0;
  for (const learning::ChangeEffect& c : in.changes) {
    max_delta = std::max(max_delta, c.reward_new - c.reward_old);
    min_delta = std::min(min_delta, c.reward_new - c.reward_old);
    mean_delta += (c.reward_new - c.reward_old) / static_cast<double>(in.changes.size());
    dangerous += (c.dangerous ? 1.0 : 0.0) / static_cast<double>(in.changes.size());
  }
  const double explore = in.dangerous_fraction * settings.learning.epsilon * -in.failure_reward;
  const double rf = -in.failure_reward;
  // Net gain = p·(aggregated Δ - |r_f|·aggregated δ) - ε|a_d|/|A||r_f|: learn when p reaches
  // explore / slope (never if the slope is not positive).
  auto threshold = [&](double slope) {
    char b[64];
    if (slope > 0.0) {
      const bool strict = settings.net_gain_rule == learning::NetGainRule::kAbove;
      std::snprintf(b, sizeof b, "when p_e %s %.4f", strict ? ">" : ">=", explore / slope);
    } else {
      std::snprintf(b, sizeof b, "never (slope %.2f <= 0)", slope);
    }
    return std::string(b);
  };
  const double max_dangerous = dangerous > 0.0 ? 1.0 : 0.0;
  const double min_dangerous = dangerous >= 1.0 ? 1.0 : 0.0;
  std::printf(
      "\nWith the learned policy optimal where the robot believes it is, (3.5) reduces to\n"
      "thresholds on p_e (|a_d|/|A| = %.2f, max/mean/min of R_new - R_old = %.2f/%.2f/%.2f,\n"
      "share of changes that make the policy fail %.2f):\n"
      "  optimistic learns %s; realistic %s; pessimistic %s.\n",
      in.dangerous_fraction, max_delta, mean_delta, min_delta, dangerous,
      threshold(max_delta - rf * min_dangerous).c_str(),
      threshold(mean_delta - rf * dangerous).c_str(),
      threshold(min_delta - rf * max_dangerous).c_str());

  std::printf("\nThe seed's claims (§3.6.3) on our runs:\n");
  bool most_failures = true, lowest_accuracy = true;
  for (const Result& r : results) {
    most_failures = most_failures && r.s.failures.mean <= always.failures.mean;
    lowest_accuracy = lowest_accuracy && r.s.decision_accuracy_pct.mean >= always.decision_accuracy_pct.mean;
  }
  Claim(most_failures, "always learning has the most failures (no row has more)");
  Claim(lowest_accuracy, "always learning has the lowest decision accuracy (no row has less)");
  bool nn_fewer = true;
  std::string nn_detail;
  for (VolStrategy s : {VolStrategy::kOptimistic, VolStrategy::kRealistic, VolStrategy::kPessimistic}) {
    const auto& nn = find(s, ChangeModelKind::kNeural);
    const auto& mle = find(s, ChangeModelKind::kMle);
    const bool fewer = nn.failures.mean < mle.failures.mean &&
                       nn.decisions_to_learn.mean < mle.decisions_to_learn.mean;
    nn_fewer = nn_fewer && fewer;
    char b[200];
    std::snprintf(b, sizeof b, "%s%s: NN %.1f failures / %.1f decisions, MLE %.1f / %.1f",
                  nn_detail.empty() ? "" : "; ", std::string(learning::VolStrategyName(s)).c_str(),
                  nn.failures.mean, nn.decisions_to_learn.mean, mle.failures.mean,
                  mle.decisions_to_learn.mean);
    nn_detail += b;
  }
  Claim(nn_fewer, "NN-based VOL has fewer failures and fewer decisions to learn than MLE-based VOL",
        nn_detail + ". Both estimates sit above the optimistic and realistic thresholds most of "
                    "the time at p_e 0.3, and the NN's start at 0.5 keeps it there from step 0, "
                    "while MLE's early 0s fall below them.");
  bool below_never = true;
  std::string never_detail;
  for (VolStrategy s : {VolStrategy::kOptimistic, VolStrategy::kRealistic, VolStrategy::kPessimistic}) {
    const auto& nn = find(s, ChangeModelKind::kNeural);
    below_never = below_never && nn.failures.mean < never.failures.mean;
    char b[120];
    std::snprintf(b, sizeof b, "%s%s NN %.1f", never_detail.empty() ? "" : ", ",
                  std::string(learning::VolStrategyName(s)).c_str(), nn.failures.mean);
    never_detail += b;
  }
  char never_text[160];
  std::snprintf(never_text, sizeof never_text, " against no learning's %.1f failures",
                never.failures.mean);
  Claim(below_never, "every VOL variant with the NN model has fewer failures than no learning",
        never_detail + never_text +
            ". A learning phase costs exploration failures in every episode, and VOL cannot tell "
            "a step with a change from one without: its indicators depend on p_e, not on whether "
            "the environment changed this step.");
  bool pess_least = true;
  for (ChangeModelKind m : {ChangeModelKind::kMle, ChangeModelKind::kNeural, ChangeModelKind::kBayes}) {
    const double p = find(VolStrategy::kPessimistic, m).decisions_to_learn.mean;
    pess_least = pess_least && p <= find(VolStrategy::kOptimistic, m).decisions_to_learn.mean &&
                 p <= find(VolStrategy::kRealistic, m).decisions_to_learn.mean;
  }
  Claim(pess_least, "the pessimistic strategy learns least (of the three, with every model)");

  std::printf(
      "\nWhere ours differs from the seed, and why:\n"
      "  - Decision accuracy depends on the label. The issue's label (the current policy is no\n"
      "    longer the best) makes every change a step that needs learning, and no learning keeps\n"
      "    a worse-but-safe policy for many steps, so its accuracy is low. With the failure label\n"
      "    always learning scores %.1f%% and no learning %.1f%%, close to the seed's 11%% and 88%%:\n"
      "    the seed's human labels look like \"learning is needed when the policy would fail\".\n"
      "  - Failures: each learning phase is Q-learning until the greedy policy has been on the\n"
      "    goal path for 10 consecutive episodes, continuing from the current Q-table. After a\n"
      "    change that moves block A, the stale Q-values make the robot fail again and again\n"
      "    before it unlearns the old first pick: no learning pays %.1f failures per forced\n"
      "    learning on top of the one that forced it, so every row has far more failures than\n"
      "    the seed's. (`sera learn vol --relearn fresh` learns from scratch instead.)\n"
      "  - VOL's decisions are a function of p_e estimate and the policy only: with the changes\n"
      "    i.i.d., once the estimate settles the optimistic and realistic strategies learn at\n"
      "    (almost) every step like always learning, and the pessimistic one only after a failure\n"
      "    or when it has seen its policy is no longer the best, like no learning. The seed's VOL\n"
      "    rows between the two baselines need information about this step's change that its\n"
      "    indicators, as written, do not contain.\n"
      "  - The MLE/NN difference shows only where p_e sits near a threshold (see `sera learn vol\n"
      "    --pe 0.1`, where MLE's realistic decisions oscillate) and in the first steps.\n",
      always.decision_accuracy_failure_label_pct.mean, never.decision_accuracy_failure_label_pct.mean,
      never.forced_learnings.mean > 0
          ? (never.failures.mean - never.forced_learnings.mean) / never.forced_learnings.mean
          : 0.0);
  std::printf("\n%d of the seed's claims do not hold on our runs (see above).\n", claims_failed);
  return 0;
}
