// `sera analyze`: a gain set's sampled closed loop linearised, its
// eigenvalues and every loop's margins printed, analysis.json, analysis.png
// and the hover loops written (--out). The gains: --gains (a set or a CSV,
// over --config) or --run DIR --row K|knee|A|B (a tune folder's front row on
// its own config.yaml), as for sera simulate.
#include <iostream>
#include <optional>

#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/jobs/analyze_loop.h"

namespace sera::toolbox {
namespace {

struct AnalyzeArgs {
  FlightRequest request;
  std::string out_dir;
  bool overwrite = false;
};

void RunAnalyze(const AnalyzeArgs& a) {
  const Flight flight = ResolveFlight(a.request, std::cerr);
  std::optional<RunFolder> folder;  // claimed before the work: no result lost
  if (!a.out_dir.empty()) folder = ClaimRunFolder(a.out_dir, "analyze", "--out", ExistingOutputFor(a.overwrite));
  const LoopAnalysisResult result = AnalyzeLoop(flight);
  std::cout << FormatAnalysisTable(result);
  if (!folder) return;
  std::string why;
  const bool plotted = WriteAnalysis(result, folder->path(), &why);
  std::cout << "wrote " << a.out_dir << "/analysis.json, loops/" << (plotted ? ", analysis.png, analysis.gp" : "") << "\n";
  if (!plotted) std::cout << "plot skipped: " << why << "\n";
}

}  // namespace

void AddAnalyzeCommand(CLI::App& app) {
  auto args = std::make_shared<AnalyzeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "analyze",
      "Linearise the sampled closed loop at hover and at 3 points of the path: eigenvalues, and the gain, phase, "
      "delay and disk margins of every loop broken in turn (f_z, mu_x, mu_y, mu_z, tau_i, phi_d, theta_d); an "
      "unstable loop is reported (exit 0), bad input exits 2 (docs/analysis.md)");
  cmd->add_option("--config", args->request.config_path, "YAML configuration, read over the embedded default")
      ->check(CLI::ExistingFile);
  cmd->add_option("--gains", args->request.gains,
                  "set1|set2|set3|set4|set5|set6 or a gains CSV file (default: the config's controller.gains)");
  cmd->add_option("--run", args->request.run_dir, "a sera tune folder or a study's case folder: analyse its --row on its own config.yaml");
  cmd->add_option("--row", args->request.row, "row of the gains CSV or of --run's pareto.csv (0-based), or knee, A, B");
  cmd->add_option("--plant", args->request.plant, "which of the config's tuning.plants (0-based, default 0)")
      ->check(NonNegative());
  cmd->add_option("--payload", args->request.payload_kg, "payload at the end effector, plant only (kg)")
      ->check(NonNegative());
  AddOutputOptions(cmd, &args->out_dir, &args->overwrite, "write analysis.json, analysis.png and loops/ here");
  cmd->add_flag("--accept-modified", args->request.accept_modified,
                "with --run: analyse a folder whose config.yaml or pareto.csv changed after sera tune wrote them (warns)");
  cmd->add_flag("--strict", args->request.strict, "refuse inertias that break the triangle inequality");
  cmd->callback([args]() { RunAnalyze(*args); });
}

}  // namespace sera::toolbox
