// Figure 5.4 of the seed: the NSGA-II front of the seed's own objectives G1
// (tracking error, metres and degrees added) and G2 (control rate) on its
// case, with the points A (least G1) and B (least G2) beside the seed's.
//
//   build/release/examples/example_figure_5_4 [population generations out_dir]
//   (defaults: Table 5.2's 60 and 50, a new runs/tune-<timestamp>; an
//   existing, non-empty out_dir is refused, as by sera tune)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/jobs/tune_case.h"

namespace {

int Run(int argc, char** argv) {
  using namespace sera::toolbox;
  // The seed case (examples/configs/seed_case.yaml): Table 5.1 plant with its
  // idealised rotors, §5.5 scenario, Table 5.2 settings.
  SimulationConfig config = SeedCaseConfig();
  config.tuning.objectives = "g1,g2";  // the seed's problem (5.25): no hard goals
  if (argc > 2) {
    config.tuning.nsga2.population_size = std::atoi(argv[1]);
    config.tuning.nsga2.generations = std::atoi(argv[2]);
  }
  const std::string out = argc > 3 ? argv[3] : "";
  TuneCaseSettings settings;
  settings.threads = 0;
  const TuneCaseResult r = TuneCase(config, settings, out);
  if (r.knee < 0) {
    std::printf("no front row flies\n");
    return 1;
  }
  std::printf("seed case (examples/configs/seed_case.yaml): front of %zu rows (population %d, %d generations), every row flying: %s\n", r.front.size(),
              config.tuning.nsga2.population_size, config.tuning.nsga2.generations,
              std::all_of(r.front.begin(), r.front.end(), [](const ScoredGains& s) { return s.flies(); }) ? "yes" : "no");
  std::printf("point   G1 (ours)     G2 (ours)     G1 (seed)  G2 (seed)\n");
  std::ifstream seed(SERA_SOURCE_DIR "/examples/seed_tables/figure_5_4_pareto_points.csv");
  std::string line;
  std::getline(seed, line);
  for (const auto& [name, row] : {std::pair{"A", r.point_a}, {"B", r.point_b}}) {
    std::getline(seed, line);
    const auto c1 = line.find(','), c2 = line.find(',', c1 + 1), c3 = line.find(',', c2 + 1);
    std::printf("%-6s  %-12.6g  %-12.6g  %-9s  %s\n", name, r.front[row].objectives[0], r.front[row].objectives[1],
                line.substr(c1 + 1, c2 - c1 - 1).c_str(), line.substr(c2 + 1, c3 - c2 - 1).c_str());
  }
  const ScoredGains& knee = r.front[r.knee];
  const ScoredGains& set4 = r.manual[0];
  std::printf("knee    %-12.6g  %-12.6g\nset 4   %-12.6g  %-12.6g\n", knee.objectives[0], knee.objectives[1],
              set4.objectives[0], set4.objectives[1]);
  std::printf("wrote %s (pareto.csv, summary.json, pareto.png)\n", r.out_dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "example_figure_5_4: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "example_figure_5_4: failed: %s\n", e.what());
    return 1;
  }
}
