// Seed Tables 4.1-4.4 reproduced beside the seed's own numbers: standard
// Q-learning, failure prevention (FP), multi-state recovery (MSR), both (SRR)
// and the reset-policy baseline on the 4x4 and 11x11 mazes (50 seeded runs)
// and on block stacking (20 runs), a step-count analogue of Table 4.5, then
// a check of the seed's claims.
//
//   example_reset_tables                  # the rules (boundary = failure)
//   example_reset_tables --boundary stay  # running off the grid is a wasted step
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "sera/learning/reset_experiment.h"
#include "sera/models/block_stacking.h"
#include "sera/models/maze.h"
#include "sera/models/maze_designs.h"

using namespace sera;
using learning::ResetMethod;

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

std::string Seed(const std::vector<std::map<std::string, std::string>>& rows,
                 const std::string& key_column, const std::string& key, const std::string& column,
                 const std::string& maze = "") {
  for (const auto& row : rows) {
    if (row.at(key_column) == key && (maze.empty() || row.at("maze") == maze)) return row.at(column);
  }
  return "-";
}

learning::ResetMethodSummary Run(const models::DiscreteEnvironment& env, ResetMethod method,
                                 const learning::ResetExperimentSettings& settings, int runs) {
  return learning::SummarizeRuns(method,
                                 learning::RunResetMethodRepeated(env, method, settings, runs, 1),
                                 models::ShortestPathLength(env));
}

// "ours (seed)" cells.
std::string Cell(const learning::MeanSd& ours, int digits, const std::string& seed) {
  return ours.ToString(digits) + " (" + seed + ")";
}

// Prints cells padded to `width` columns each (UTF-8 aware: "±" is one).
void Row(const std::vector<std::string>& cells, int first = 14, int width = 24) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const int w = i == 0 ? first : width;
    int columns = 0;
    for (unsigned char c : cells[i]) columns += (c & 0xC0) != 0x80;
    line += cells[i] + std::string(static_cast<std::size_t>(std::max(1, w - columns)), ' ');
  }
  std::printf("%s\n", line.c_str());
}

int claims_failed = 0;
void Claim(bool holds, const std::string& text) {
  std::printf("  [%s] %s\n", holds ? "holds" : "DOES NOT HOLD", text.c_str());
  if (!holds) ++claims_failed;
}

}  // namespace

int main(int argc, char** argv) {
  models::MazeRules rules;
  if (argc == 3 && std::string(argv[1]) == "--boundary" && std::string(argv[2]) == "stay") {
    rules.boundary_is_failure = false;
  } else if (argc != 1) {
    std::fprintf(stderr, "usage: %s [--boundary stay]\n", argv[0]);
    return 2;
  }
  const models::Maze maze4 = models::Maze::Parse(models::kMaze4Text, "maze4", rules);
  const models::Maze maze11 = models::Maze::Parse(models::kMaze11Text, "maze11", rules);
  const models::BlockStacking blocks(models::BlockStackingConfig::Chapter4());
  learning::ResetExperimentSettings s4;  // N 3, 200 steps, α 0.5 (Table 4.1's set-up)
  learning::ResetExperimentSettings s11 = s4;
  s11.max_steps = 600;
  learning::ResetExperimentSettings sb = s4;
  sb.learning = learning::QLearningParams::Blocks();
  sb.max_steps = 50;
  const char* names[] = {"standard", "fp", "msr", "srr"};
  const ResetMethod methods[] = {ResetMethod::kStandard, ResetMethod::kFailurePrevention,
                                 ResetMethod::kMultiStateRecovery,
                                 ResetMethod::kSelfRecoverableReset};
  std::printf("Boundary of the mazes: %s. Cells: ours mean ± sd (seed's mean).\n",
              rules.boundary_is_failure ? "a failure, like a wall" : "a wasted step");

  const auto t41 = ReadCsv("table_4_1_reset_policy.csv");
  std::printf("\nTable 4.1: 4x4 maze, N = 3, 200 steps per episode, 50 runs\n");
  Row({"method", "resets", "total steps"});
  const learning::ResetMethodSummary lnt = Run(maze4, ResetMethod::kResetPolicy, s4, 50);
  const std::string lnt_key = "reset_policy_eysenbach_qmin_0.4";
  Row({"reset-policy", Cell(lnt.resets, 1, Seed(t41, "method", lnt_key, "resets_mean")),
       Cell(lnt.total_steps, 0, Seed(t41, "method", lnt_key, "total_steps_mean"))});
  std::map<std::string, learning::ResetMethodSummary> m4, m11, b;
  for (int k = 0; k < 4; ++k) {
    m4[names[k]] = Run(maze4, methods[k], s4, 50);
    m11[names[k]] = Run(maze11, methods[k], s11, 50);
    b[names[k]] = Run(blocks, methods[k], sb, 20);
  }
  for (const char* name : {"fp", "msr", "srr"}) {
    const std::string key = std::string("q_learning_") + name;
    Row({name, Cell(m4[name].resets, 1, Seed(t41, "method", key, "resets_mean")),
         Cell(m4[name].total_steps, 0, Seed(t41, "method", key, "total_steps_mean"))});
  }

  const auto t42 = ReadCsv("table_4_2_4_3_mazes.csv");
  for (const auto& [label, maze, results] :
       {std::tuple<const char*, const char*, std::map<std::string, learning::ResetMethodSummary>*>{
            "4x4 maze, 200 steps", "4x4", &m4},
        {"11x11 maze, 600 steps", "11x11", &m11}}) {
    std::printf("\nTables 4.2 and 4.3: %s per episode, N = 3, 50 runs\n", label);
    Row({"method", "resets", "episodes", "total steps", "failures (Table 4.3)"});
    for (const char* name : names) {
      const learning::ResetMethodSummary& r = (*results)[name];
      Row({name, Cell(r.resets, 1, Seed(t42, "method", name, "resets_mean", maze)),
           Cell(r.episodes, 1, Seed(t42, "method", name, "episodes_mean", maze)),
           Cell(r.total_steps, 0, Seed(t42, "method", name, "total_steps_mean", maze)),
           Cell(r.failures, 1, Seed(t42, "method", name, "failures_mean", maze))});
    }
  }

  const auto t44 = ReadCsv("table_4_4_blocks.csv");
  std::printf("\nTable 4.4: block stacking, N = 3, 50 steps per episode, 20 runs\n");
  Row({"method", "resets", "failures", "episodes", "total steps"});
  for (const char* name : names) {
    const std::string key = std::string(name) == "msr" ? "msr_n3_maxsteps50" : name;
    Row({name, Cell(b[name].resets, 1, Seed(t44, "method", key, "resets_mean")),
         Cell(b[name].failures, 1, Seed(t44, "method", key, "failures_mean")),
         Cell(b[name].episodes, 1, Seed(t44, "method", key, "episodes_mean")),
         Cell(b[name].total_steps, 0, Seed(t44, "method", key, "total_steps_mean"))});
  }

  // Table 4.5 reports hours on the real robot; the simulation's analogue is
  // the steps (each a pick-and-place) and the manual resets they needed.
  // N = 0 keeps no state to recover to: SRR without MSR, i.e. FP.
  const auto t45 = ReadCsv("table_4_5_training_time.csv");
  std::printf("\nTable 4.5 analogue: block stacking with SRR, 20 runs (the seed's hours last)\n");
  Row({"N, max steps", "total steps", "resets", "seed's total time"});
  for (const auto& row : t45) {
    learning::ResetExperimentSettings s = sb;
    const int n = std::stoi(row.at("recovery_limit_n"));
    s.max_steps = std::stoi(row.at("max_steps_per_episode"));
    s.recovery_limit = std::max(1, n);
    const learning::ResetMethodSummary r =
        Run(blocks, n == 0 ? ResetMethod::kFailurePrevention : ResetMethod::kSelfRecoverableReset, s, 20);
    Row({std::to_string(n) + ", " + row.at("max_steps_per_episode"), r.total_steps.ToString(0),
         r.resets.ToString(1), row.at("total_time_hours_mean") + " h"});
  }

  std::printf("\nThe seed's claims (§4.6.2) on our runs:\n");
  Claim(m4["msr"].resets.max == 0 && m4["srr"].resets.max == 0 && b["msr"].resets.max == 0 &&
            b["srr"].resets.max == 0,
        "MSR and SRR need no reset on the 4x4 maze and on blocks");
  Claim(m11["msr"].resets.mean < 1 && m11["srr"].resets.mean < 1,
        "MSR and SRR need almost no reset on the 11x11 maze (mean below 1)");
  bool fp_better = true, srr_fewer = true, shortest = true;
  for (auto* results : {&m4, &m11, &b}) {
    fp_better = fp_better && (*results)["fp"].resets.mean < (*results)["standard"].resets.mean &&
                (*results)["fp"].failures.mean < (*results)["standard"].failures.mean;
    srr_fewer = srr_fewer && (*results)["srr"].failures.mean < (*results)["msr"].failures.mean;
    for (const char* name : names) {
      shortest = shortest && (*results)[name].greedy_shortest_runs == (*results)[name].runs;
    }
  }
  Claim(fp_better, "FP has fewer resets and failures than standard Q-learning (all three)");
  Claim(srr_fewer, "SRR has fewer failures than MSR (all three)");
  Claim(shortest, "every run of every method ends with its greedy policy on a shortest path");
  Claim(lnt.resets.mean > m4["msr"].resets.mean && lnt.resets.mean > m4["srr"].resets.mean,
        "the reset-policy baseline needs more resets than MSR and SRR (4x4 maze)");
  Claim(lnt.greedy_shortest_runs == lnt.runs, "the reset-policy baseline also ends on a shortest path");

  std::printf(
      "\nWhere ours differs from the seed, and why:\n"
      "  - Episodes and total steps are several times below the seed's. Ours stop when the greedy\n"
      "    policy has been a shortest path (unique argmax on the way) at the end of 10 consecutive\n"
      "    episodes; the seed does not state its criterion, and standard Q-learning keeps running\n"
      "    into walls at rate ε afterwards, so every extra episode adds failures and resets.\n"
      "  - Our mazes are our own designs (Figure 4.5 is not available) with the seed's sizes and\n"
      "    wall counts; the failure counts depend on how many wall moves they offer.\n"
      "  - With the boundary counted as a failure (the issue's reading) there are more failure\n"
      "    moves than in the seed, which names only obstacles; run with --boundary stay for the\n"
      "    other reading (FP's 4x4 failures then come near the seed's 9.0).\n"
      "  - Our tabular reset-policy baseline aborts an action only when its reset value drops\n"
      "    below q_min, which after one failure is close to FP's rule; so its resets stay near FP's\n"
      "    rather than at the seed's 55, though above MSR's and SRR's zero.\n"
      "  - Recovery moves count as steps (the seed's §4.5.1), so on blocks MSR/SRR can take more\n"
      "    total steps than FP although they take fewer episodes.\n"
      "  - Table 4.5 measures hours on the real robot. Our step counts barely move with N or the\n"
      "    step limit; the resets fall to zero from N = 2 (N = 1 can get stuck where every action\n"
      "    is known to fail) and from 20 steps per episode. The seed's hours fall likewise up to\n"
      "    N = 3 and 50 steps, as they would if a manual reset costs far more time than a move.\n");
  std::printf("\n%s\n", claims_failed == 0 ? "All checked claims hold." : "Some claims do not hold.");
  return claims_failed == 0 ? 0 : 1;
}
