// `sera tune`: NSGA-II auto-tuning of the 3 (6 + n) PID gains (seed §5.4–5.5),
// a thin wrapper over TuneCase (toolbox/jobs/tune_case.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>

#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/io/interrupt.h"
#include "sera/toolbox/io/progress.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/jobs/tune_case.h"

namespace sera::toolbox {
namespace {

struct TuneArgs {
  std::string config_path;
  std::optional<int> population, generations, threads, lanes;
  std::optional<std::string> objectives, payloads, initial_population;
  std::optional<double> link_length_m, link_mass_kg, payload_kg;
  std::optional<std::uint64_t> seed;
  std::string checkpoint;
  bool resume = false;
  bool overwrite = false;
  bool quiet = false;
  bool strict = false;
  std::string out;
};

std::string Rounded3(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

// "meets every hard goal", or the goals missed in words on the next lines.
void PrintVerdict(const ScoredGains& s, const std::vector<std::string>& misses) {
  if (s.meets_hard_goals() || misses.empty()) {
    std::printf(" %s\n", s.meets_hard_goals() ? "meets every hard goal" : "misses a hard goal");
    return;
  }
  std::printf(" misses %zu hard goal%s:\n", misses.size(), misses.size() == 1 ? "" : "s");
  for (const std::string& m : misses) std::printf("      - %s\n", m.c_str());
}

// The row's actuator feasibility in one line (worst case over the plants).
void PrintFeasibility(const ScoredGains& s, const models::RotorBand& band) {
  if (!s.flies()) return;
  const tuning::Metrics m = WorstMetrics(s.evaluation.runs);
  if (!m.min_demanded_rotor_force_n || !m.max_demanded_rotor_force_n || !m.min_altitude_m) return;
  std::printf("      rotors %.2f ... %.2f N in [%.3g, %.3g] N%s, outside for %.2f s; lowest z %.2f m\n",
              *m.min_demanded_rotor_force_n, *m.max_demanded_rotor_force_n, band.min_n, band.max_n,
              m.within_rotor_limits && !*m.within_rotor_limits ? " (LEAVES the band)" : "", m.saturation_time_s,
              *m.min_altitude_m);
}

// The linearised loop's stability in one line (sera analyze has the rest).
void PrintStability(const TuneCaseResult& r, const ScoredGains& s, int row) {
  if (!s.spectral_radius) return;
  const double rho = *s.spectral_radius, ts = r.problem->simulator().scenario().sample_time_s;
  if (rho < 1.0) {
    std::printf("      linearised loop stable: spectral radius %.6f (slowest time constant %.3g s)\n", rho,
                -ts / std::log(rho));
    return;
  }
  std::printf("      linearised loop UNSTABLE: spectral radius %.6f, grows %s; it meets the goals on this task "
              "only; %s analyze --run %s --row %d\n",
              rho, rho > 1.0 ? ("x2 every " + Rounded3(ts * std::log(2.0) / std::log(rho)) + " s").c_str() : "not",
              InvokedAs().c_str(), ShellWord(r.out_dir).c_str(), row);
}

// How many front rows are unstable as linearised, and the remedy.
void PrintUnstableRows(const TuneCaseResult& r) {
  std::string rows;
  int unstable = 0;
  for (size_t k = 0; k < r.front.size(); ++k)
    if (r.front[k].linearly_unstable()) rows += (unstable++ ? ", " : "") + std::to_string(k);
  if (unstable == 0) return;
  std::printf("linearised loop: %d of %zu front rows are UNSTABLE (rows %s): they meet the goals on this task but "
              "grow in a longer flight; the default goals' {type: poles, hard: true, max_spectral_radius: 0.999999} "
              "keeps them off the front (docs/analysis.md)\n",
              unstable, r.front.size(), rows.c_str());
}

void PrintPoint(const char* label, const TuneCaseResult& r, int row, const models::RotorBand& band) {
  if (row < 0) return;
  const ScoredGains& s = r.front[row];
  std::printf("  %-12s row %-3d", label, row);
  for (size_t i = 0; i < r.objective_names.size(); ++i)
    std::printf(" %s %-11.5g", r.objective_names[i].c_str(), s.objectives[i]);
  PrintVerdict(s, r.front_misses[row]);
  PrintFeasibility(s, band);
  PrintStability(r, s, row);
}

void PrintScored(const TuneCaseResult& r, const ScoredGains& s, const std::string& label,
                 const std::vector<std::string>& misses) {
  std::printf("  %-19s", label.c_str());
  if (!s.flies()) {
    std::printf(" diverged\n");
    return;
  }
  for (size_t i = 0; i < r.objective_names.size(); ++i)
    std::printf(" %s %-11.5g", r.objective_names[i].c_str(), s.objectives[i]);
  PrintVerdict(s, misses);
}

void PrintBindingGoals(const TuneCaseResult& r) {
  if (r.binding_goals.empty()) return;
  std::printf("  binding hard goals (flying front rows that miss each):");
  for (const auto& [goal, rows] : r.binding_goals) std::printf(" %s %d/%zu", goal.c_str(), rows, r.front.size());
  std::printf("\n  remedies (docs/tuning.md, \"When no row meets every hard goal\"): tell the controller a known "
              "payload (tuning.plants: payload_known), relax a limit (tuning.goals), or run more generations "
              "(--generations)\n");
}

// The configuration with the command line's overrides over it.
SimulationConfig TuneConfig(const TuneArgs& a) {
  SimulationConfig config = a.config_path.empty() ? DefaultSimulationConfig() : LoadSimulationConfig(a.config_path);
  if (a.strict) config.strict = true;
  if (a.lanes) config.simulation.lanes = *a.lanes;
  if (a.payloads && a.payload_kg)
    throw std::invalid_argument("--payload: --payloads already sets one payload per plant; give one of them");
  ApplyArmOverrides(config, a.link_length_m, a.link_mass_kg, a.payload_kg);
  ApplyTuneOverrides(config, {a.population, a.generations, a.seed, a.objectives, a.payloads, a.initial_population},
                     "--");
  PrintInertiaWarning(ValidateSimulationConfig(config), std::cerr);
  return config;
}

void PrintFlightCount(const TuningSettings& t, bool resume) {
  // Flight cases: plants x scenarios x noise realisations (MakePlantCases).
  const long long plants = std::max<long long>(1, static_cast<long long>(t.plants.size())) *
                           std::max<long long>(1, static_cast<long long>(t.scenarios.size())) * t.noise_realisations;
  const bool cases = !t.scenarios.empty() || t.noise_realisations > 1;
  std::fprintf(stderr, "sera tune: %lld flights %s (population %d x %d generations x %lld %s)%s\n",
               static_cast<long long>(t.nsga2.population_size) * (t.nsga2.generations + 1) * plants,
               resume ? "in the whole run" : "to fly", t.nsga2.population_size, t.nsga2.generations + 1, plants,
               cases ? "flight case(s): plants x scenarios x noise realisations" : "plant(s)",
               resume ? "; the resumed run flies those of the generations left" : "");
}

// The front, A, B, the knee and the gain sets it is measured against.
void PrintTuneResult(const SimulationConfig& config, const TuneCaseResult& r) {
  const bool cases = !config.tuning.scenarios.empty() || config.tuning.noise_realisations > 1;
  std::printf("NSGA-II on %d gains over %zu %s: %zu rows on the front after %d generations, %lld evaluations "
              "(%lld with a diverged %s), %.2f s\n",
              static_cast<int>(r.front.empty() ? 0 : r.front[0].gains.size()), r.front.empty() ? 0 : r.front[0].evaluation.runs.size(),
              cases ? "flight case(s) (plants x scenarios x noise realisations)" : "plant(s)", r.front.size(), r.summary.iterations, static_cast<long long>(r.summary.evaluations),
              static_cast<long long>(r.diverged_evaluations), cases ? "flight" : "plant", r.summary.wall_time_s);
  if (r.resumed_from_generation)
    std::printf("  resumed from generation %d of the checkpoint; the counts are the whole run's\n",
                *r.resumed_from_generation);
  if (r.knee < 0) {
    std::printf("  no front row flies: every gain set diverged; widen the gain bounds or change the goals\n");
  } else {
    if (!r.chosen_among_feasible)
      std::printf("  no front row meets every hard goal; A, B and the knee are chosen among the rows that fly\n");
    PrintBindingGoals(r);
    const models::RotorBand band = tuning::AirframeRotorBand(config.plant, config.plant_options);
    PrintPoint("A", r, r.point_a, band);
    PrintPoint("B", r, r.point_b, band);
    PrintPoint("knee", r, r.knee, band);
  }
  // What tuning gained over the gains it started from, then the seed's sets.
  if (r.config_gains) PrintScored(r, *r.config_gains, "config gains", r.config_misses);
  for (size_t k = 0; k < r.manual.size(); ++k) PrintScored(r, r.manual[k], "manual " + r.manual[k].name, r.manual_misses[k]);
  for (const std::string& w : r.warnings) std::fprintf(stderr, "sera tune: warning: %s\n", w.c_str());
}

// "; 40 miss the noisy circle, 10 more the pick-up 0.05 kg": the rows the
// held-out check dropped at each maneuver, in the order it flew them.
std::string HeldOutMisses(const HoldingUp& h) {
  std::string text;
  for (const auto& [maneuver, rows] : h.missed_first) {
    if (rows == 0) continue;
    const char* verb = !text.empty() ? " more the " : rows == 1 ? " misses the " : " miss the ";
    text += (text.empty() ? "; " : ", ") + std::to_string(rows) + verb + maneuver;
  }
  return text;
}

void PrintWhatNext(const TuneCaseResult& r, const TuneArgs& a, bool interrupted, int generations) {
  PrintUnstableRows(r);
  if (r.held_out)
    std::printf("held out: %d of %d front rows meet every hard goal on all %d built-in held-out maneuvers%s "
                "(%s validate --run %s shows each)\n",
                r.held_out->rows, r.held_out->columns, r.held_out->scenarios, HeldOutMisses(*r.held_out).c_str(),
                InvokedAs().c_str(), ShellWord(r.out_dir).c_str());
  if (r.knee >= 0)
    std::printf("fly the knee with: %s simulate --run %s --row knee\n", InvokedAs().c_str(), ShellWord(r.out_dir).c_str());
  // The folder is named: without --out a resumed run would pick a new one.
  if (interrupted)
    std::printf("interrupted after generation %d of %d%s\n", r.summary.iterations, generations,
                a.checkpoint.empty() ? ""
                                     : ("; continue with the same options, --resume and --out " +
                                        ShellWord(r.out_dir.string()))
                                           .c_str());
  if (!r.plotted) std::printf("plots skipped: %s\n", r.plot_note.c_str());
  std::printf("wrote %s/{config.yaml,pareto.csv,summary.json%s}\n", r.out_dir.c_str(),
              r.plotted ? ",pareto.png,responses.png,pareto.gp,responses.gp" : "");
  std::fflush(stdout);
}

void RunTune(const TuneArgs& a) {
  const SimulationConfig config = TuneConfig(a);
  const TuningSettings& t = config.tuning;
  TuneCaseSettings settings;
  // Once the folder is claimed: a refused --out says so without a count first.
  if (!a.quiet) settings.started = [&] { PrintFlightCount(t, a.resume); };
  settings.threads = a.threads.value_or(0);
  settings.checkpoint = a.checkpoint;
  settings.resume = a.resume;
  settings.overwrite = a.overwrite;
  settings.config_path = a.config_path;
  settings.validate_held_out = true;
  InterruptFlag interrupt;
  settings.stop_requested = interrupt.flag();
  std::unique_ptr<Nsga2ProgressObserver> progress;
  if (!a.quiet && StderrIsTerminal()) {
    settings.make_observers = [&](const tuning::PidTuningProblem& problem) {
      progress = std::make_unique<Nsga2ProgressObserver>(std::cerr, t.nsga2.generations, [&problem](const solvers::Nsga2State&) {
        return "diverged " + std::to_string(problem.diverged_evaluations());
      });
      return std::vector<solvers::Nsga2Observer*>{progress.get()};
    };
  }
  const TuneCaseResult r = TuneCase(config, settings, a.out);
  if (progress) progress->Finish();
  PrintTuneResult(config, r);
  PrintWhatNext(r, a, interrupt.requested(), t.nsga2.generations);
  if (!r.checkpoint_error.empty()) throw std::runtime_error(r.checkpoint_error);
}

}  // namespace

void AddTuneCommand(CLI::App& app) {
  auto a = std::make_shared<TuneArgs>();
  CLI::App* cmd = app.add_subcommand(
      "tune", "Auto-tune the PID gains with NSGA-II against tuning goals (seed ch. 5); no arguments: the embedded default (the x500 airframe with rotor limits; the seed's: --config examples/configs/seed_case.yaml)");
  cmd->add_option("--config", a->config_path, "YAML configuration (plant, scenario, tuning: goals, plants, ...)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--population", a->population, "individuals per generation (60)");
  cmd->add_option("--generations", a->generations, "generations (50)");
  cmd->add_option("--objectives", a->objectives,
                  "soft goals: tracking,smoothness (default, with the default hard goals) or the seed's g1,g2 "
                  "[,overshoot1] (no hard goals)");
  cmd->add_option("--payloads", a->payloads, "robust tuning: one plant per payload (kg), unknown to the controller, "
                                             "e.g. 0,0.1,0.2");
  cmd->add_option("--initial-population", a->initial_population,
                  "warm start: a gains CSV (e.g. a pareto.csv), set names (set4,set5) or none "
                  "(default: config, the config's own gains)");
  cmd->add_option("--link-length", a->link_length_m, "every link's length (m)")->check(Positive());
  cmd->add_option("--link-mass", a->link_mass_kg, "every link's mass (kg)")->check(Positive());
  cmd->add_option("--payload", a->payload_kg, "payload at the end effector, plant only (kg)")
      ->check(NonNegative());
  cmd->add_option("--threads", a->threads, "OpenMP threads (0: all cores; results do not depend on it)")
      ->check(ThreadCount());
  cmd->add_option("--lanes", a->lanes,
                  "flights side by side in SIMD lanes (default: two batches of this CPU's widest set, three from 2 "
                  "flights a lane per thread; 0: one at a time; results do not depend on it)")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--seed", a->seed, "seed of every random choice (1)")->check(SeedValue());
  cmd->add_option("--checkpoint", a->checkpoint, "write the whole state here after each generation");
  cmd->add_flag("--resume", a->resume, "continue from --checkpoint FILE (same problem and settings)");
  cmd->add_flag("--overwrite", a->overwrite, "replace an existing --checkpoint FILE and write into a non-empty --out");
  cmd->add_flag("--quiet", a->quiet, "no progress line");
  cmd->add_flag("--strict", a->strict, "refuse inertias that break the triangle inequality");
  cmd->add_option("--out", a->out, "output folder (runs/tune-<timestamp>)")->check(NonEmpty());
  cmd->callback([a]() { RunTune(*a); });
}

}  // namespace sera::toolbox
