// `sera validate --run DIR [--scenarios FILE] [--rows all|LIST of knee,A,B,K] --out DIR`:
// flies front rows of a `sera tune` folder on held-out maneuvers (the
// built-in set, or a scenarios file) and prints, per row and scenario,
// whether every hard goal holds; writes validation.csv and validation.png.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>

#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/front_table.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/jobs/validate_front.h"

namespace sera::toolbox {
namespace {

struct ValidateArgs {
  std::string run_dir;
  std::string scenarios_path;
  std::string rows = "all";
  std::string out;
  bool overwrite = false;
  bool accept_modified = false;
  int threads = 0;
  std::optional<int> realisations;
  std::string statistic;
};

// For the table (validation.csv keeps every digit): a missed goal's value
// (> 1: times its limit) in 3 significant digits, more where those would
// round it down to the limit ("x1.0003", not "x1").
std::string ShortNumber(double v) {
  char b[32];
  for (int digits = 3;; ++digits) {
    std::snprintf(b, sizeof b, "%.*g", digits, v);
    if (!(v > 1.0) || std::strtod(b, nullptr) > 1.0 || digits == 9) return b;
  }
}

// One line per row: the scenarios it passes, and for the others the hard goals it misses.
void PrintValidation(const ValidationResult& v) {
  std::printf("%-5s %-22s %s\n", "row", "scenario", "hard goals (a miss shows its goal value: x its limit)");
  for (size_t k = 0; k < v.rows.size(); ++k) {
    for (size_t s = 0; s < v.scenario_names.size(); ++s) {
      const ValidationCell& c = v.cell(static_cast<int>(k), static_cast<int>(s));
      std::ostringstream what;
      if (c.diverged) {
        what << "diverged";
      } else if (c.meets_hard_goals) {
        what << "met";
      } else {
        what << "missed:";
        for (size_t j = 0; j < v.goal_names.size(); ++j)
          if (v.goal_hard[j] && c.goal_values[static_cast<Eigen::Index>(j)] > 1.0)
            what << " " << v.goal_names[j] << " x" << ShortNumber(c.goal_values[static_cast<Eigen::Index>(j)]);
      }
      if (!c.diverged && !c.within_rotor_limits) what << " (demands rotor forces outside the band)";
      std::printf("%-5d %-22s %s\n", c.row, v.scenario_names[s].c_str(), what.str().c_str());
    }
  }
  std::printf("%d of %zu rows meet every hard goal on all %zu held-out scenarios\n", v.rows_holding_up, v.rows.size(),
              v.scenario_names.size());
}

void RunValidate(const ValidateArgs& a) {
  const std::filesystem::path dir = a.run_dir;
  if (!std::filesystem::exists(dir / "config.yaml"))
    throw std::invalid_argument("--run: '" + (dir / "config.yaml").string() + "' does not exist (expected a sera tune folder)");
  CheckRunFolderDigests(dir, a.accept_modified, "--accept-modified", std::cerr);
  SimulationConfig config = LoadResolvedConfig((dir / "config.yaml").string());
  if (a.realisations) config.tuning.noise_realisations = *a.realisations;
  if (!a.statistic.empty()) config.tuning.noise_statistic = tuning::ParseNoiseStatistic(a.statistic, "--noise-statistic");
  const FrontTable front = ReadFrontTable((dir / "pareto.csv").string());
  const std::vector<int> rows = ValidationRows(a.rows, front.num_rows(), dir);
  const std::vector<tuning::Scenario> scenarios =
      a.scenarios_path.empty() ? HeldOutScenarios(config) : LoadScenarioFile(a.scenarios_path, config);
  const RunFolder folder = ClaimRunFolder(a.out, "validate", "--out", ExistingOutputFor(a.overwrite));
  ValidationResult v = ValidateFront(config, front.Gains(config.plant.num_links()), rows, scenarios, a.threads);
  v.row_names = NamedRows(dir);
  PrintValidation(v);
  std::string why;
  const bool plotted = WriteValidation(v, folder.path(), &why);
  std::cout << "wrote " << folder.path().string() << "/validation.csv, validation.dat" << (plotted ? ", validation.png, validation.gp" : "") << "\n";
  if (!plotted) std::cout << "plot skipped: " << why << "\n";
}

}  // namespace

void AddValidateCommand(CLI::App& app) {
  auto a = std::make_shared<ValidateArgs>();
  CLI::App* cmd = app.add_subcommand("validate", "Fly a tuned front's rows on held-out maneuvers and score every goal");
  cmd->add_option("--run", a->run_dir, "a sera tune output folder")->required();
  cmd->add_option("--scenarios", a->scenarios_path,
                  "YAML file with `scenarios:`, named scenario blocks over the run's base scenario (default: the built-in held-out set)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--rows", a->rows, "all (default), or a comma list of knee, A, B and row numbers K of the run's pareto.csv (knee,A,12)")->check(NonEmpty());
  cmd->add_option("--threads", a->threads, "OpenMP threads (0: all cores; results do not depend on it)")
      ->check(ThreadCount());
  cmd->add_option("--noise-realisations", a->realisations,
                  "noise realisations per scenario (1..100; default: the run's tuning.noise_realisations)")
      ->check(IntegerWithin(1, tuning::kMaxNoiseRealisations));
  cmd->add_option("--noise-statistic", a->statistic, "mean|p90|max over the realisations (default: the run's)")
      ->check(CLI::IsMember({"mean", "p90", "max"}));
  AddOutputOptions(cmd, &a->out, &a->overwrite, "write validation.csv and validation.png here (runs/validate-<timestamp>)");
  cmd->add_flag("--accept-modified", a->accept_modified,
                "validate a folder whose config.yaml or pareto.csv changed after sera tune wrote them (warns)");
  cmd->callback([a]() { RunValidate(*a); });
}

}  // namespace sera::toolbox
