#include "sera/toolbox/jobs/learn_reset.h"

#include <nlohmann/json.hpp>

#include "sera/models/discrete_environment.h"
#include "sera/toolbox/io/atomic_file.h"

namespace sera::toolbox {

ResetComparison PrepareResetComparison(const LearnEnvironment& e, const learning::ResetExperimentSettings& settings,
                                       const std::string& method, int runs, std::uint64_t seed, int threads) {
  ResetComparison c;
  c.settings = settings;
  c.runs = runs;
  c.seed = seed;
  c.threads = threads;
  if (method == "all") {
    for (learning::ResetMethod m : learning::kAllResetMethods) {
      if (m == learning::ResetMethod::kResetPolicy && !learning::StartReachableFromEverywhere(*e.env)) {
        c.skipped = "reset-policy skipped: " + e.env->name() +
                    " has no action that brings the robot back to the start";
        continue;
      }
      c.methods.push_back(m);
    }
  } else {
    c.methods.push_back(*learning::ParseResetMethod(method));
  }
  c.shortest_path_length = models::ShortestPathLength(*e.env);
  return c;
}

void ComputeResetComparison(const LearnEnvironment& e, ResetComparison& c) {
  for (learning::ResetMethod m : c.methods) {
    MethodResult r{m, learning::RunResetMethodRepeated(*e.env, m, c.settings, c.runs, c.seed, c.threads), {}};
    r.summary = learning::SummarizeRuns(m, r.runs, c.shortest_path_length);
    c.results.push_back(std::move(r));
  }
}

void WriteResetComparison(const ResetComparison& c, const LearnEnvironment& e, const std::string& boundary,
                          const std::filesystem::path& out_dir) {
  nlohmann::json json = {{"command", "learn reset"},
                         {"env", {{"spec", e.spec},
                                  {"description", e.description},
                                  {"states", e.env->num_states()},
                                  {"actions", e.env->num_actions()},
                                  {"shortest_path_length", c.shortest_path_length}}},
                         {"boundary", e.is_maze ? boundary : "n/a"},
                         {"convergence",
                          "greedy policy on a shortest path, unique argmax in every state on "
                          "the way, at the end of converge_window consecutive episodes"},
                         {"methods", nlohmann::json::object()}};
  for (const MethodResult& r : c.results) {
    json["methods"][std::string(learning::MethodName(r.method))] = MethodJson(r, c.settings, c.runs, c.seed);
  }
  ReplaceFileAtomically(out_dir / "results.json", json.dump(2) + "\n");
  WriteRunsCsv(c.results, c.seed, out_dir / "runs.csv");
}

}  // namespace sera::toolbox
