// `sera select`: choose a row of a `sera tune` front by specification and
// write it as selected.yaml, a configuration `sera simulate --config` flies.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/jobs/front_selection.h"
#include "sera/toolbox/jobs/study_case_front.h"
#include "sera/toolbox/config/resolved_config.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/config/simulation_config.h"

namespace sera::toolbox {
namespace {

struct SelectArgs {
  std::string run_dir;
  std::vector<std::string> requirements;
  std::string minimise;
  bool knee = false;
  std::string out;
  bool overwrite = false;
  bool accept_modified = false;
};

std::vector<std::string> ObjectiveColumns(const std::filesystem::path& dir) {
  const auto path = dir / "summary.json";
  if (!std::filesystem::exists(path)) throw std::invalid_argument("--run: '" + path.string() + "' does not exist");
  const nlohmann::json summary = ReadJsonFile(path);
  if (!summary.contains("objectives") || !summary["objectives"].is_array())
    throw std::invalid_argument("--run: '" + path.string() + "' has no list 'objectives'");
  std::vector<std::string> names;
  for (const auto& o : summary["objectives"]) {
    if (!o.is_string()) throw std::invalid_argument("--run: '" + path.string() + "': 'objectives' holds a non-string");
    names.push_back(o.get<std::string>());
  }
  return names;
}

// The chosen row's actuator feasibility and hard-goal misses, as pareto.csv
// holds them (folders written before these columns say nothing).
void PrintRowFeasibility(const FrontTable& front, int row, const SimulationConfig& config) {
  auto cell = [&](const char* name) { return front.Column(name) >= 0 ? front.Cell(row, name) : std::string(); };
  if (front.Column("within_rotor_limits") < 0) return;
  std::cout << "  rotor forces demanded " << cell("min_demanded_rotor_force_n") << " ... "
            << cell("max_demanded_rotor_force_n") << " N (within the rotor band: " << cell("within_rotor_limits")
            << "), saturated " << cell("saturation_time_s") << " s, lowest altitude " << cell("min_altitude_m") << " m\n";
  const std::string missed = cell("hard_goals_missed");
  std::cout << "  hard goals: " << (missed.empty() ? "all met" : "missed: " + missed) << "\n";
  if (cell("within_rotor_limits") == "false") {
    const models::RotorBand band = tuning::AirframeRotorBand(config.plant, config.plant_options);
    std::cerr << "sera select: warning: row " << row << " demands rotor forces " << cell("min_demanded_rotor_force_n")
              << " ... " << cell("max_demanded_rotor_force_n") << " N, outside the band [" << FormatDouble(band.min_n)
              << ", " << FormatDouble(band.max_n) << "] N"
              << (config.plant_options.rotor_limits.enabled ? "" : ": the plant's rotors are idealised, a real airframe cannot fly these gains")
              << "\n";
  }
}

// What a --run folder offers to choose from: a tune folder's pareto.csv with
// summary.json's objectives, or a study case's front.csv with result.json's.
struct SelectSource {
  FrontTable front;
  std::vector<std::string> objectives;
  std::filesystem::path config_path;
};

SelectSource ReadSelectSource(const std::filesystem::path& dir, bool accept_modified) {
  if (IsStudyCaseFolder(dir)) {
    CaseFront c = ReadCaseFront(dir, accept_modified, std::cerr);
    return {std::move(c.front), std::move(c.objectives), c.config_path};
  }
  if (!std::filesystem::exists(dir / "config.yaml"))
    throw std::invalid_argument("--run: '" + (dir / "config.yaml").string() +
                                "' does not exist (expected a sera tune folder or a study's case folder)");
  CheckRunFolderDigests(dir, accept_modified, "--accept-modified", std::cerr);
  return {ReadFrontTable((dir / "pareto.csv").string()), ObjectiveColumns(dir), dir / "config.yaml"};
}

void RunSelect(const SelectArgs& a) {
  if (!a.minimise.empty() && a.knee) throw std::invalid_argument("--minimise and --knee: choose one");
  const std::filesystem::path dir = a.run_dir;
  const SelectSource source = ReadSelectSource(dir, a.accept_modified);
  const FrontTable& front = source.front;
  const std::vector<std::string>& objectives = source.objectives;
  std::vector<Requirement> requirements;
  for (const auto& text : a.requirements) requirements.push_back(ParseRequirement(text));
  const FrontSelection s = SelectFrontRow(front, requirements, a.minimise, objectives);
  if (s.unrankable_rows > 0)
    std::cerr << "warning: " << s.unrankable_rows << " flying row(s) of " << front.path
              << " were passed over: an objective" << (a.minimise.empty() ? "" : " or " + a.minimise)
              << " is not a finite number\n";
  if (s.row < 0) {
    std::ostringstream why;
    why << "no flying row of " << front.path << " meets every requirement";
    if (s.nearest_row >= 0) {
      why << "; the nearest is row " << s.nearest_row << ", which misses";
      for (const auto& m : s.nearest_misses)
        why << " " << m.requirement.text << " (it has " << (m.value ? std::to_string(*m.value) : "no value") << ")";
    }
    throw std::runtime_error(why.str());
  }
  SimulationConfig config = LoadResolvedConfig(source.config_path.string());
  config.gains = tuning::PidGains::FromVector(front.Gains(config.plant.num_links()).col(s.row));
  config.gains_name = "config";
  config.controller = ControllerType::kCascadedPid;
  const std::filesystem::path out = a.out.empty() ? dir / "selected.yaml" : std::filesystem::path(a.out);
  CheckNewFile(out, "--out", a.overwrite);
  ReplaceFileAtomically(out, "# sera select: row " + std::to_string(s.row) + " of " + front.path + "\n" +
                                 ResolvedConfigYaml(config));
  std::cout << "row " << s.row << " (" << s.qualifying_rows.size() << " of " << front.num_rows()
            << " rows meet the requirements; chosen by " << (a.minimise.empty() ? "the knee of the objectives" : "least " + a.minimise)
            << ")\n";
  for (const auto& c : objectives) std::cout << "  " << c << " = " << front.Cell(s.row, c) << "\n";
  for (const auto& r : requirements) std::cout << "  " << r.column << " = " << front.Cell(s.row, r.column) << "  (" << r.text << ")\n";
  PrintRowFeasibility(front, s.row, config);
  std::cout << "wrote " << out.string() << "; fly it with: " << InvokedAs() << " simulate --config " << ShellWord(out.string()) << "\n";
}

}  // namespace

void AddSelectCommand(CLI::App& app) {
  auto a = std::make_shared<SelectArgs>();
  CLI::App* cmd = app.add_subcommand("select", "Choose a front row of a sera tune folder by requirements");
  cmd->add_option("--run", a->run_dir, "a sera tune output folder or a study's case folder (runs/STUDY/cases/ID)")->required();
  cmd->add_option("--require", a->requirements, "COLUMN<=VALUE (or >=, <, >) on pareto.csv columns; repeatable");
  cmd->add_option("--minimise", a->minimise, "among the rows that qualify, the least value of this column")
      ->check(NonEmpty());
  cmd->add_flag("--knee", a->knee, "among the rows that qualify, the knee of the objectives (the default)");
  cmd->add_option("--out", a->out, "where to write the selection (default: the run's selected.yaml)")
      ->check(NonEmpty());
  cmd->add_flag("--accept-modified", a->accept_modified,
                "choose from a folder whose config.yaml or pareto.csv changed after sera tune wrote them (warns)");
  cmd->add_flag("--overwrite", a->overwrite, "replace an existing selection file (without it, it is refused)");
  cmd->callback([a]() { RunSelect(*a); });
}

}  // namespace sera::toolbox
