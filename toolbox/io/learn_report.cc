#include "sera/toolbox/io/learn_report.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <sstream>

#include "sera/learning/random.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/csv_table.h"

namespace sera::toolbox {

nlohmann::json SettingsJson(const learning::ResetExperimentSettings& s, int runs,
                            std::uint64_t seed) {
  return {{"alpha", s.learning.alpha},
          {"gamma", s.learning.gamma},
          {"epsilon", s.learning.epsilon},
          {"initial_q", s.learning.initial_q},
          {"recovery_limit", s.recovery_limit},
          {"max_steps", s.max_steps},
          {"max_episodes", s.max_episodes},
          {"converge_window", s.converge_window},
          {"q_min", s.q_min},
          {"reset_initial_q", s.reset_initial_q},
          {"runs", runs},
          {"seed", seed}};
}

nlohmann::json MeanSdJson(const learning::MeanSd& s) {
  return {{"mean", s.mean}, {"sd", s.sd}, {"min", s.min}, {"max", s.max}, {"n", s.n}};
}

nlohmann::json MethodJson(const MethodResult& r, const learning::ResetExperimentSettings& settings,
                          int runs, std::uint64_t seed) {
  const learning::ResetMethodSummary& s = r.summary;
  return {{"method", std::string(learning::MethodName(r.method))},
          {"runs", s.runs},
          {"converged_runs", s.converged_runs},
          {"resets", MeanSdJson(s.resets)},
          {"failures", MeanSdJson(s.failures)},
          {"episodes_to_converge", MeanSdJson(s.episodes)},
          {"total_steps", MeanSdJson(s.total_steps)},
          {"recovery_steps", MeanSdJson(s.recovery_steps)},
          {"greedy_path_length", MeanSdJson(s.greedy_path_length)},
          {"greedy_reaches_goal_runs", s.greedy_reaches_goal_runs},
          {"greedy_shortest_runs", s.greedy_shortest_runs},
          {"shortest_path_length", s.shortest_path_length},
          {"settings", SettingsJson(settings, runs, seed)}};
}

std::string FormatFixed(double value, int digits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}

std::string PadRight(const std::string& text, int width) {
  // Count code points, not bytes, so that "±" takes one column.
  int columns = 0;
  for (unsigned char c : text) columns += (c & 0xC0) != 0x80;
  return text + std::string(static_cast<std::size_t>(std::max(1, width - columns)), ' ');
}

void PrintSummaryTable(std::span<const MethodResult> results, std::ostream& out) {
  auto cell = [&out](const std::string& text, int width) { out << PadRight(text, width); };
  cell("method", 14);
  cell("resets", 17);
  cell("failures", 17);
  cell("episodes", 17);
  cell("total steps", 19);
  cell("greedy path", 20);
  out << "converged\n";
  for (const MethodResult& r : results) {
    const learning::ResetMethodSummary& s = r.summary;
    cell(std::string(learning::MethodName(r.method)), 14);
    cell(s.resets.ToString(1), 17);
    cell(s.failures.ToString(1), 17);
    cell(s.episodes.ToString(1), 17);
    cell(s.total_steps.ToString(0), 19);
    std::ostringstream greedy;
    if (s.greedy_reaches_goal_runs == 0) {
      greedy << "none (shortest " << s.shortest_path_length << ")";
    } else {
      greedy << std::fixed << std::setprecision(1) << s.greedy_path_length.mean << " (shortest "
             << s.shortest_path_length << ")";
    }
    cell(greedy.str(), 20);
    out << s.converged_runs << "/" << s.runs << "\n";
  }
}

void WriteRunsCsv(std::span<const MethodResult> results, std::uint64_t seed,
                  const std::filesystem::path& path) {
  CsvTable table({"method", "run", "run_seed", "resets", "failures", "recovered_failures",
                  "episodes", "converged", "total_steps", "recovery_steps", "goals", "timeouts",
                  "stuck", "dead_ends", "aborts", "reset_policy_steps", "greedy_path_length"});
  for (const MethodResult& r : results) {
    for (std::size_t i = 0; i < r.runs.size(); ++i) {
      const learning::RunCounts& c = r.runs[i];
      table.AddRow({std::string(learning::MethodName(r.method)), std::to_string(i),
                    std::to_string(learning::StreamSeed(seed, i)), std::to_string(c.resets),
                    std::to_string(c.failures), std::to_string(c.recovered_failures),
                    std::to_string(c.episodes), c.converged ? "1" : "0",
                    std::to_string(c.total_steps), std::to_string(c.recovery_steps),
                    std::to_string(c.goals), std::to_string(c.timeouts), std::to_string(c.stuck),
                    std::to_string(c.dead_ends), std::to_string(c.aborts),
                    std::to_string(c.reset_policy_steps), std::to_string(c.greedy_path_length)});
    }
  }
  table.Write(path);
}

}  // namespace sera::toolbox
