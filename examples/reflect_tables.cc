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

int claims_failed = 0, claims_held = 0;
void Claim(bool holds, const std::string& text, const std::string& why_not = "") {
  std::printf("  [%s] %s\n", holds ? "holds" : "DOES NOT HOLD", text.c_str());
  if (holds) {
    ++claims_held;
  } else {
    ++claims_failed;
    if (!why_not.empty()) std::printf("      why: %s\n", why_not.c_str());
  }
}

double Mean(const std::vector<double>& v) { return learning::Summarize(v).mean; }

std::string Set(const std::vector<double>& weights, const std::vector<bool>& in) {
  std::string s = "{";
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (!in[i]) continue;
    char b[16];
    std::snprintf(b, sizeof b, "%s%.2f", s.size() > 1 ? ", " : "", weights[i]);
    s += b;
  }
  return s + "}";
}

// Beyond the seed: re-tuning (NSGA-II) as the learner on the timeline
// 0.1 -> 0.15 -> 0.2 -> 0.25 -> 0.3 -> 0.1 kg, against re-tuning at every
// change and never re-tuning. The margin is fixed before the run: after
// every change the self-reflective gains score at least 80 % of the
// performance of always re-tuning's.
void RetuneClaims(const toolbox::ReflectStudySettings& study) {
  constexpr double kMargin = 0.2;
  toolbox::RetuneStudySettings s;
  s.retune.task = study.task;
  s.reflection = study.reflection;
  s.reflection.episode_max_init = 2;
  s.reflection.necessity.cog_change_e_m = 0.01;  // the floor tolerance (docs/learning.md)
  s.always_tunings = 2;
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
  Claim(not_new_free, "R1. re-tuning: a change that is not new costs 0 tunings (one monitoring flight)");
  Claim(spent_more.empty(), "R2. self-reflective re-tuning spends fewer simulations than re-tuning at every change",
        "not fewer at " + spent_more);
  Claim(refl.simulations() < always.simulations(), "R2b. ... and in total (" + std::to_string(refl.simulations()) +
                                                       " against " + std::to_string(always.simulations()) + ")",
        "self-reflective " + std::to_string(refl.simulations()) + " vs always " + std::to_string(always.simulations()));
  Claim(within && always_failed < static_cast<int>(refl.changes.size()),
        "R3. after every change where always re-tuning's gains fly the task, the self-reflective gains fly it "
        "too with >= 80 % of its performance (margin 0.2); " + std::to_string(always_failed) +
            " changes where always's gains fail as well",
        "see the table: a self-reflective flight failed or scored below the margin where always's flew");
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
  const double th = s.reflection.necessity.alpha_threshold;
  std::printf("Seed ch. 2 on our plant: gains %s, payload feed-forward levels 0..0.4 kg, episode scale %g "
              "(episode_max_init %lld), %d seeded runs\n",
              s.task.gains.c_str(), s.episode_scale, s.ScaledEpisodeMaxInit(), runs);

  // Figure 2.3.
  const auto seed_alpha = ReadCsv("section_2_6_necessity_degree.csv");
  std::vector<double> loose(nw), strict(nw), retest(nw, -1);
  std::printf("\nFigure 2.3: alpha against the 0.1 kg policy (mean of runs)\n"
              "  weight   ours dCQe 0.15   seed   ours dCQe 0.05   seed   ours after 0.25   seed\n");
  for (int w = 0; w < nw; ++w) {
    std::vector<double> l, t, q;
    for (int run = 0; run < runs; ++run) {
      l.push_back(toolbox::AlphaWith(s, r.monitor[run][w].reading, s.reflection.necessity.cog_change_e_m));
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

  std::printf("\nClaims of ch. 2 (notes §5) on our runs\n");
  bool mono_l = true, mono_s = true, strict_ge = true;
  for (int w = 1; w < nw; ++w) {
    mono_l = mono_l && loose[w] >= loose[w - 1];
    mono_s = mono_s && strict[w] >= strict[w - 1];
  }
  for (int w = 0; w < nw; ++w) strict_ge = strict_ge && strict[w] >= loose[w] - 1e-12;
  std::string falls;
  for (int w = 1; w < nw; ++w) {
    char b[160];
    if (loose[w] < loose[w - 1] || strict[w] < strict[w - 1]) {
      std::snprintf(b, sizeof b, "%s%.2f -> %.2f kg: loose %.3f -> %.3f, strict %.3f -> %.3f", falls.empty() ? "" : "; ",
                    s.weights[w - 1], s.weights[w], loose[w - 1], loose[w], strict[w - 1], strict[w]);
      falls += b;
    }
  }
  Claim(mono_l && mono_s, "1. alpha rises with payload against the 0.1 kg policy, both dCQ_e",
        "alpha falls at " + falls +
            " (the learned 0.1 kg policy holds a heavier feed-forward than its payload, so it flies the next "
            "heavier payload at least as well: see 13)");
  Claim(strict_ge, "2. the strict dCQ_e = 0.05 never gives a smaller alpha");
  std::vector<bool> new_l(nw), new_l3(nw), new_s(nw);
  for (int w = 0; w < nw; ++w) {
    new_l[w] = learning::IsNewSituation(loose[w], th);
    new_l3[w] = learning::IsNewSituation(loose[w], s.aggressive_alpha_threshold);
    new_s[w] = learning::IsNewSituation(strict[w], th);
  }
  const bool c3 = Set(s.weights, new_l) == "{0.25, 0.30}" && Set(s.weights, new_l3) == "{0.20, 0.25, 0.30}" &&
                  Set(s.weights, new_s) == "{0.20, 0.25, 0.30}";
  Claim(c3, "3. new situations: loose/0.5 {0.25, 0.30}, loose/0.3 and strict/0.5 {0.20, 0.25, 0.30}",
        "ours: loose/0.5 " + Set(s.weights, new_l) + ", loose/0.3 " + Set(s.weights, new_l3) + ", strict/0.5 " +
            Set(s.weights, new_s));
  Claim(loose[0] < 0.07, "4. the 0.1 kg policy in its own situation has a near-floor alpha (seed 0.06)",
        "alpha(0.1 | 0.1 policy) = " + std::to_string(loose[0]));
  Claim(loose[nw - 1] == 1.0, "5. 0.3 kg under the 0.1 kg policy gives alpha = 1 (episode_max = 3 x init)",
        "alpha(0.3) = " + std::to_string(loose[nw - 1]));

  bool c7 = true, c8 = true, c12 = true, any_finished = false, any_failed = false;
  for (int v = 0; v < 3; ++v) {
    for (int run = 0; run < runs; ++run) {
      for (int w = 0; w < nw; ++w) {
        const auto& c = r.table23[v][run][w].report;
        if (c.status == ReflectionStatus::kNotNew) c7 = c7 && c.tc == 0.0 && c.episodes == 0 && c.failures == 0;
        if (c.status == ReflectionStatus::kFinished) {
          any_finished = true;
          c8 = c8 && c.tc <= variants[v].tc_threshold;
        }
        if (c.status == ReflectionStatus::kStable || c.status == ReflectionStatus::kUnstable) {
          any_failed = true;
          c12 = c12 && c.tc <= s.reflection.termination.tc_threshold_max;
        }
      }
    }
  }
  Claim(c7, "7. situations that are not new have TC = 0, 0 episodes and 0 failures");
  Claim(c8 && any_finished, "8. every finished reflection ends with TC <= TC_th",
        any_finished ? "a finished case above TC_th" : "no reflection finished with this budget");
  auto episodes = [&](int v, double m) {
    std::vector<double> e;
    for (int run = 0; run < runs; ++run) {
      for (int w = 0; w < nw; ++w) {
        if (std::abs(s.weights[w] - m) < 1e-9) e.push_back(static_cast<double>(r.table23[v][run][w].report.episodes));
      }
    }
    return Mean(e);
  };
  Claim(episodes(0, 0.3) > episodes(0, 0.25), "9. 0.3 kg needs more episodes than 0.25 kg",
        "ours " + std::to_string(episodes(0, 0.3)) + " vs " + std::to_string(episodes(0, 0.25)));
  Claim(episodes(1, 0.25) >= episodes(0, 0.25), "10. TC_th 0.6 needs at least as many episodes at 0.25 kg as 0.7");
  Claim(episodes(2, 0.25) >= episodes(0, 0.25), "11. c1, c2 = 20, 80 needs at least as many episodes at 0.25 kg");
  Claim(!any_failed || c12, "12. a reflection that does not finish still has TC <= TC_th_max (no crash)",
        "some unfinished reflections ended above TC_th_max (unstable)");

  std::vector<double> perf(nw);
  for (int w = 0; w < nw; ++w) {
    std::vector<double> p;
    for (int run = 0; run < runs; ++run) p.push_back(r.monitor[run][w].outcome.performance);
    perf[w] = Mean(p);
  }
  Claim(perf[0] > perf[1] && perf[1] > perf[2], "13. without reflection performance falls 0.1 -> 0.15 -> 0.2 kg",
        "performance " + std::to_string(perf[0]) + ", " + std::to_string(perf[1]) + ", " + std::to_string(perf[2]));
  std::string heaviest;
  for (int run = 0; run < runs; ++run) {
    char b[160];
    const auto& search = r.max_payload_search[run];
    if (r.max_payload_kg[run] >= 0.0) {
      std::snprintf(b, sizeof b, "%srun %d: %.2f kg", heaviest.empty() ? "" : "; ", run, r.max_payload_kg[run]);
    } else {
      // The search starts at the heaviest weight and stops at the first payload not handled.
      std::snprintf(b, sizeof b, "%srun %d: none (its first payload, %.2f kg, was %s)", heaviest.empty() ? "" : "; ",
                    run, search.empty() ? s.weights.back() : search.front().weight_kg,
                    search.empty() ? "not searched"
                    : search.front().report.status == ReflectionStatus::kNotNew
                        ? "not new but its kept policy failed TC_th"
                        : std::string(learning::ReflectionStatusName(search.front().report.status)).c_str());
    }
    heaviest += b;
  }
  std::printf("  [info] 16. heaviest payload a reflection finishes from the 0.1 kg policy (seed 0.34 kg): %s\n",
              heaviest.c_str());

  bool c17 = true, c18 = true;
  for (int c = 0; c < nw - 1; ++c) {
    for (int run = 0; run < runs; ++run) {
      const auto& x = r.mission_reflective[run][c].report;
      if (!x.new_situation) c17 = c17 && x.failures == 0 && x.episodes == 0;
    }
    c18 = c18 && rf[c] <= af[c] && re[c] <= ae[c];
  }
  Claim(c17, "17. the self-reflective method spends 0 episodes and 0 failures where alpha <= alpha_th");
  Claim(c18 && sum(rf) < sum(af) && sum(re) < sum(ae),
        "18. self-reflective failures and episodes <= always-RL at every change, fewer in total",
        "see Table 2.4 above");
  bool c20 = true;
  for (int c = 1; c < nw - 1; ++c) c20 = c20 && af[c] >= af[c - 1];
  Claim(c20, "20. always-RL failures grow along the timeline",
        "our always-RL failures per change do not grow monotonically");
  if (retest[0] >= 0) {
    std::vector<bool> nr(nw);
    for (int w = 0; w < nw; ++w) nr[w] = learning::IsNewSituation(retest[w], th);
    Claim(Set(s.weights, nr) == "{0.10}", "22. after adapting to 0.25 kg only 0.1 kg is new",
          "ours: " + Set(s.weights, nr));
    Claim(retest[2] > retest[4], "23. a decrease (0.25 -> 0.2) has a larger alpha than the same increase (-> 0.3)",
          "alpha(0.2) = " + std::to_string(retest[2]) + ", alpha(0.3) = " + std::to_string(retest[4]));
  } else {
    std::printf("  [info] 22-23 not checked: no run's policy was re-tested after 0.25 kg\n");
  }
  RetuneClaims(s);
  std::printf("\n%d claims hold, %d do not (reasons above and in docs/learning.md, section 'Self-reflective strategy')\n",
              claims_held, claims_failed);
  return 0;
}
