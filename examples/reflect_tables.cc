// Seed ch. 2 on our plant beside the seed's numbers: Figure 2.3's α per
// weight against the 0.1 kg policy, Table 2.3's reflections and Table 2.4's
// mission costs (self-reflective against always re-learning), then the
// claims of the chapter (notes §5) checked on our runs, each verdict
// computed from the results.
//
//   example_reflect_tables [episode_scale (default 0.02)] [runs (default 2)] [threads (default 0)]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <chrono>
#include <filesystem>

#include "sera/learning/statistics.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/jobs/reflect_claims.h"
#include "sera/toolbox/jobs/reflect_retune.h"
#include "sera/toolbox/jobs/reflect_study.h"

using namespace sera;
using learning::ReflectionStatus;

namespace {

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

double Mean(const std::vector<double>& v) { return learning::Summarize(v).mean; }

// Beyond the seed: re-tuning (NSGA-II) as the learner on the timeline
// 0.1 -> 0.15 -> 0.2 -> 0.25 -> 0.3 -> 0.1 kg, against re-tuning at every
// change and never re-tuning. The margin is fixed before the run: after
// every change the self-reflective gains score at least 80 % of the
// performance of always re-tuning's.
std::vector<toolbox::RetuneTimeline> RetuneTable(const toolbox::ReflectStudySettings& study) {
  constexpr double kMargin = 0.2;
  toolbox::RetuneStudySettings s;
  s.retune.task = study.task;
  s.reflection = study.reflection;
  s.reflection.episode_max_init = 2;
  s.reflection.necessity.cog_change_e_m = 0.01;  // the floor tolerance (docs/learning.md)
  s.tunings_per_change = 3;
  s.design_tunings = 3;
  s.seed = study.seed;
  s.threads = study.threads;
  const auto stamp = std::chrono::system_clock::now().time_since_epoch().count();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("sera-reflect-tables-retune-" + std::to_string(stamp));
  const std::vector<toolbox::RetuneTimeline> lines = toolbox::RunRetuneStudy(s, dir);
  const auto& refl = lines[0];
  const auto& always = lines[1];
  const auto& never = lines[2];
  // The tunings' run folders are scratch here: removed once the table is printed.
  std::filesystem::remove_all(dir);
  std::printf("\nRe-tuning as the learner (NSGA-II population %d, %d generations per tuning, warm start from the "
              "front; its tunings are removed after the run, `sera learn reflect --study retune --out DIR` "
              "keeps them)\n  designed at %.2f kg in %lld simulations\n"
              "  change      alpha  new  self-reflective: tunings sims  TC       perf     | always: sims  TC       "
              "perf     | never: TC     perf\n",
              s.retune.population, s.retune.generations, s.timeline[0], refl.design_simulations);
  auto perf = [](const learning::TaskExecution& e) { return e.outcome.crashed ? 0.0 : e.outcome.performance; };
  auto text = [](const learning::TaskExecution& e, double v) {
    char b[32];
    if (e.outcome.crashed) return std::string("failed");
    std::snprintf(b, sizeof b, "%.4f", v);
    return std::string(b);
  };
  auto tc = [](double v) {
    char b[32];
    if (!std::isfinite(v)) return std::string("failed");
    std::snprintf(b, sizeof b, "%.3f", v);
    return std::string(b);
  };
  bool within = true, not_new_free = true;
  int always_failed = 0;
  std::string spent_more;  // the changes where self-reflective re-tuning spent more than always
  char change[64];
  for (std::size_t c = 0; c < refl.changes.size(); ++c) {
    const auto& x = refl.changes[c];
    const auto& y = always.changes[c];
    const auto& z = never.changes[c];
    const double px = perf(x.report.deployed), py = perf(y.report.deployed), pz = perf(z.report.deployed);
    if (!y.report.deployed.outcome.crashed) {
      within = within && !x.report.deployed.outcome.crashed && px >= (1.0 - kMargin) * py;
    } else {
      ++always_failed;
    }
    if (!x.report.new_situation) not_new_free = not_new_free && x.report.episodes == 0 && x.simulations == 1;
    if (x.simulations >= y.simulations) {
      std::snprintf(change, sizeof change, "%s%.2f->%.2f: %lld vs %lld", spent_more.empty() ? "" : ", ", x.from_kg,
                    x.to_kg, static_cast<long long>(x.simulations), static_cast<long long>(y.simulations));
      spent_more += change;
    }
    std::printf("  %.2f->%.2f   %.3f  %-3s  %7lld %9lld  %-8s %-8s | %5lld  %-8s %-8s | %-7s %s\n", x.from_kg, x.to_kg,
                x.report.alpha, x.report.new_situation ? "yes" : "no", x.report.episodes, x.simulations,
                tc(x.report.new_situation ? x.report.tc : x.report.tc_before).c_str(), text(x.report.deployed, px).c_str(), y.simulations, tc(y.report.tc).c_str(),
                text(y.report.deployed, py).c_str(), tc(z.report.tc).c_str(), text(z.report.deployed, pz).c_str());
  }
  std::printf("  total simulations: self-reflective %lld, always %lld, never %lld\n", refl.simulations(),
              always.simulations(), never.simulations());
  (void)within;
  (void)not_new_free;
  return lines;
}

}  // namespace

int main(int argc, char** argv) {
  toolbox::ReflectStudySettings s;
  s.episode_scale = argc > 1 ? std::atof(argv[1]) : 0.02;
  s.runs = argc > 2 ? std::atoi(argv[2]) : 2;
  s.threads = argc > 3 ? std::atoi(argv[3]) : 0;
  s.max_payload_limit_kg = 0.4;
  const toolbox::ReflectStudyResult r = toolbox::RunReflectStudy(s, {true, true, true}, {});
  const int runs = s.runs, nw = static_cast<int>(s.weights.size());
  std::printf("Seed ch. 2 on our plant: gains %s, payload feed-forward levels 0..0.4 kg, episode scale %g "
              "(episode_max_init %lld), %d seeded runs; Table 2.2's thresholds (dCQ_e %g m, alpha_th %g), as the "
              "seed ran (`sera learn reflect` defaults to the measured pair, --thresholds)\n",
              s.task.gains.c_str(), s.episode_scale, s.ScaledEpisodeMaxInit(), runs,
              s.reflection.necessity.cog_change_e_m, s.reflection.necessity.alpha_threshold);

  // Figure 2.3.
  const auto seed_alpha = ReadCsv("section_2_6_necessity_degree.csv");
  std::vector<double> loose(nw), strict(nw), retest(nw, -1);
  std::printf("\nFigure 2.3: alpha against the 0.1 kg policy (mean of runs)\n"
              "  weight   ours dCQe 0.15   seed   ours dCQe 0.05   seed   ours after 0.25   seed\n");
  for (int w = 0; w < nw; ++w) {
    std::vector<double> l, t, q;
    for (int run = 0; run < runs; ++run) {
      l.push_back(toolbox::AlphaWith(s, r.monitor[run][w].reading, s.figure_cog_change_e_m));
      t.push_back(toolbox::AlphaWith(s, r.monitor[run][w].reading, s.strict_cog_change_e_m));
      if (r.retest[run].size() == static_cast<std::size_t>(nw)) {
        q.push_back(learning::NecessityDegree(r.retest[run][w].reading, s.reflection.necessity));
      }
    }
    loose[w] = Mean(l);
    strict[w] = Mean(t);
    if (!q.empty()) retest[w] = Mean(q);
    std::printf("  %.2f     %.3f            %s   %.3f            %s   %.3f             %s\n", s.weights[w], loose[w],
                seed_alpha[w].at("alpha_dcq_e_0.15").c_str(), strict[w], seed_alpha[w].at("alpha_dcq_e_0.05").c_str(),
                retest[w], seed_alpha[w].at("alpha_after_adapting_to_0.25kg").c_str());
  }

  // Table 2.3.
  const auto seed23 = ReadCsv("table_2_3_termination.csv");
  const auto variants = toolbox::Table23Variants();
  std::printf("\nTable 2.3: reflections from the 0.1 kg policy (mean of runs; episodes spent, cap (2.6))\n"
              "  weight c1,c2 TC_th   ours: TC    episodes  cap     status        seed: TC  episodes\n");
  for (const auto& row : seed23) {
    const double m = std::stod(row.at("weight_kg"));
    const double c1 = std::stod(row.at("c1")), tc_th = std::stod(row.at("tc_th"));
    int v = 0;
    while (v < 3 && !(variants[v].c1 == c1 && variants[v].tc_threshold == tc_th)) ++v;
    int w = 0;
    while (w < nw && std::abs(s.weights[w] - m) > 1e-9) ++w;
    if (v == 3 || w == nw) continue;
    std::vector<double> tc, ep, cap;
    std::map<std::string, int> status;
    for (int run = 0; run < runs; ++run) {
      const auto& c = r.table23[v][run][w].report;
      tc.push_back(c.tc);
      ep.push_back(static_cast<double>(c.episodes));
      cap.push_back(static_cast<double>(c.episode_max));
      ++status[std::string(learning::ReflectionStatusName(c.status))];
    }
    std::string st;
    for (const auto& [k, n] : status) st += (st.empty() ? "" : ",") + k + "x" + std::to_string(n);
    std::printf("  %.2f   %2.0f,%2.0f  %.1f     %-8.3f  %-8.1f  %-6.0f  %-12s  %-8s  %s\n", m, c1,
                std::stod(row.at("c2")), tc_th, Mean(tc), Mean(ep), Mean(cap), st.c_str(),
                row.at("termination_criterion").c_str(), row.at("episodes").c_str());
  }

  // Table 2.4.
  const auto seed24 = ReadCsv("table_2_4_failures.csv");
  std::printf("\nTable 2.4: the mission (mean of runs)\n"
              "  change      always-RL: failures episodes   self-reflective: failures episodes   seed: AR f/e   SR f/e\n");
  std::vector<double> af(nw - 1), ae(nw - 1), rf(nw - 1), re(nw - 1), ralpha(nw - 1);
  for (int c = 0; c < nw - 1; ++c) {
    std::vector<double> a1, a2, b1, b2, al;
    for (int run = 0; run < runs; ++run) {
      a1.push_back(static_cast<double>(r.mission_always[run][c].report.failures));
      a2.push_back(static_cast<double>(r.mission_always[run][c].report.episodes));
      b1.push_back(static_cast<double>(r.mission_reflective[run][c].report.failures));
      b2.push_back(static_cast<double>(r.mission_reflective[run][c].report.episodes));
      al.push_back(r.mission_reflective[run][c].report.alpha);
    }
    af[c] = Mean(a1), ae[c] = Mean(a2), rf[c] = Mean(b1), re[c] = Mean(b2), ralpha[c] = Mean(al);
    const auto& sa = seed24[2 * c];
    const auto& sr = seed24[2 * c + 1];
    std::printf("  %.2f->%.2f  %8.1f  %8.1f          %8.1f  %8.1f                 %s/%s   %s/%s\n", s.weights[c],
                s.weights[c + 1], af[c], ae[c], rf[c], re[c], sa.at("failures").c_str(),
                sa.at("episodes_for_convergence").c_str(), sr.at("failures").c_str(),
                sr.at("episodes_for_convergence").c_str());
  }
  auto sum = [](const std::vector<double>& v) {
    double t = 0;
    for (double x : v) t += x;
    return t;
  };
  long seed_af = 0, seed_ae = 0, seed_rf = 0, seed_re = 0;
  for (const auto& row : seed24) {
    const bool always = row.at("method") == "always_rl";
    (always ? seed_af : seed_rf) += std::stol(row.at("failures"));
    (always ? seed_ae : seed_re) += std::stol(row.at("episodes_for_convergence"));
  }
  std::printf("  total       %8.1f  %8.1f          %8.1f  %8.1f                 %ld/%ld  %ld/%ld\n", sum(af),
              sum(ae), sum(rf), sum(re), seed_af, seed_ae, seed_rf, seed_re);
  // Every flight of the mission (issue 23, item 3): learning, monitoring and
  // the deployed policy's flight after each change, summed over changes.
  learning::MissionCost all_always, all_reflective;
  for (int run = 0; run < runs; ++run) {
    for (int c = 0; c < nw - 1; ++c) {
      all_always += learning::CostOf(r.mission_always[run][c].report);
      all_reflective += learning::CostOf(r.mission_reflective[run][c].report);
    }
  }
  std::printf("  every flight (mean of runs): always-RL %.1f flights, %.1f failures, %.1f deployed crashes; "
              "self-reflective %.1f flights, %.1f failures, %.1f deployed crashes\n",
              static_cast<double>(all_always.flights()) / runs, static_cast<double>(all_always.failures()) / runs,
              static_cast<double>(all_always.deployed_failures) / runs,
              static_cast<double>(all_reflective.flights()) / runs,
              static_cast<double>(all_reflective.failures()) / runs,
              static_cast<double>(all_reflective.deployed_failures) / runs);

  const std::vector<toolbox::RetuneTimeline> lines = RetuneTable(s);
  // Every claim with its verdict and the numbers it was computed from
  // (toolbox/jobs/reflect_claims.h; `sera learn reflect --out` writes them to claims.csv).
  std::printf("\nClaims of ch. 2 (notes §5) and of re-tuning on our runs: verdict, rule, numbers\n");
  std::map<std::string, int> counts;
  for (const toolbox::Claim& c : toolbox::ReflectClaims(r, {true, true, true}, &lines)) {
    const std::string verdict(toolbox::ClaimVerdictName(c.verdict));
    ++counts[verdict];
    std::string lhs, rhs;
    for (double x : c.lhs) lhs += (lhs.empty() ? "" : " ") + toolbox::FormatDouble(x);
    for (double x : c.rhs) rhs += (rhs.empty() ? "" : " ") + toolbox::FormatDouble(x);
    std::printf("  [%s] %s. %s\n      %s: lhs {%s} %s {%s}\n", verdict.c_str(), c.id.c_str(), c.text.c_str(),
                c.numbers.c_str(), lhs.c_str(), std::string(toolbox::ClaimRuleName(c.rule)).c_str(), rhs.c_str());
  }
  std::printf("\nverdicts:");
  for (const auto& [verdict, n] : counts) std::printf(" %s %d;", verdict.c_str(), n);
  std::printf(" (reasons in docs/learning.md, section 'Self-reflective strategy')\n");
  return 0;
}
