#pragma once
// Progress display of long optimisation runs on the terminal.

#include <chrono>
#include <functional>
#include <ostream>
#include <string>

#include "sera/solvers/nsga2.h"
#include "sera/solvers/solver.h"

namespace sera::toolbox {

/// True when standard error is a terminal (progress is shown only then, so
/// logs and pipes stay clean).
bool StderrIsTerminal();

/// One progress line, e.g.
///   "generation 12/50  evaluations 780  failed 3  hypervolume 0.8123  ETA 4 s"
/// hypervolume is left out when NaN, ETA when eta_s < 0; extra (if not
/// empty) is appended after two spaces.
std::string FormatProgressLine(const solvers::IterationSummary& iteration, int total_iterations,
                               double eta_s, const std::string& extra = "");

/// The population's feasibility for the progress line of a constrained
/// problem: "feasible K/N", and while no individual is feasible, the least
/// constraint violation ("feasible 0/60, least violation 3.2"), so that a
/// run that has not met its hard goals yet shows whether it is getting
/// closer; empty without constraints.
std::string FeasibilityText(const solvers::Nsga2State& state);

/// Nsga2ProgressObserver redraws one progress line (carriage return, no
/// newline) after each generation, at most ten times a second and always
/// for the last generation. The ETA extrapolates the time per generation
/// measured in this session. extra, when set, adds problem-specific text
/// (`sera tune` adds its diverged count). Call Finish() after the run to end
/// the line. Create it only when StderrIsTerminal().
///
///   Nsga2ProgressObserver progress(std::cerr, options.generations);
///   options.observers.push_back(&progress);
///   ... solver.Solve(problem) ...; progress.Finish();
class Nsga2ProgressObserver final : public solvers::Nsga2Observer {
 public:
  Nsga2ProgressObserver(std::ostream& out, int total_generations,
                        std::function<std::string(const solvers::Nsga2State&)> extra = {});
  solvers::ObserverAction OnGeneration(const solvers::Nsga2State& state) override;
  /// Ends the progress line with a newline if one was drawn.
  void Finish();

 private:
  std::ostream& out_;
  int total_generations_;
  std::function<std::string(const solvers::Nsga2State&)> extra_;
  bool started_ = false;
  bool drawn_ = false;
  int first_generation_ = 0;
  std::chrono::steady_clock::time_point first_time_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace sera::toolbox
