#include "sera/toolbox/io/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace sera::toolbox {

bool StderrIsTerminal() { return ::isatty(STDERR_FILENO) == 1; }

std::string FormatProgressLine(const solvers::IterationSummary& iteration, int total_iterations,
                               double eta_s, const std::string& extra) {
  char buffer[256];
  int length = std::snprintf(buffer, sizeof(buffer), "generation %d/%d  evaluations %lld  failed %lld",
                             iteration.iteration, total_iterations,
                             static_cast<long long>(iteration.evaluations),
                             static_cast<long long>(iteration.failed_evaluations));
  std::string line(buffer, static_cast<std::size_t>(length));
  if (!std::isnan(iteration.hypervolume)) {
    length = std::snprintf(buffer, sizeof(buffer), "  hypervolume %.6g", iteration.hypervolume);
    line.append(buffer, static_cast<std::size_t>(length));
  }
  if (eta_s >= 0.0) {
    length = std::snprintf(buffer, sizeof(buffer), "  ETA %.0f s", std::ceil(eta_s));
    line.append(buffer, static_cast<std::size_t>(length));
  }
  if (!extra.empty()) line += "  " + extra;
  return line;
}

Nsga2ProgressObserver::Nsga2ProgressObserver(
    std::ostream& out, int total_generations,
    std::function<std::string(const solvers::Nsga2State&)> extra)
    : out_(out), total_generations_(total_generations), extra_(std::move(extra)) {}

solvers::ObserverAction Nsga2ProgressObserver::OnGeneration(const solvers::Nsga2State& state) {
  const auto now = std::chrono::steady_clock::now();
  if (!started_) {
    started_ = true;
    first_generation_ = state.generation;
    first_time_ = now;
  }
  const bool last = state.generation >= total_generations_;
  if (drawn_ && !last && now - last_draw_ < std::chrono::milliseconds(100)) {
    return solvers::ObserverAction::kContinue;
  }
  double eta = -1.0;
  const int done = state.generation - first_generation_;
  if (done > 0) {
    const double per_generation = std::chrono::duration<double>(now - first_time_).count() / done;
    eta = per_generation * (total_generations_ - state.generation);
  }
  const std::string extra = extra_ ? extra_(state) : std::string();
  // \033[K clears what a longer previous line left behind.
  out_ << '\r' << FormatProgressLine(state.history.back(), total_generations_, eta, extra) << "\033[K"
       << std::flush;
  drawn_ = true;
  last_draw_ = now;
  return solvers::ObserverAction::kContinue;
}

void Nsga2ProgressObserver::Finish() {
  if (drawn_) out_ << '\n' << std::flush;
  drawn_ = false;
}

}  // namespace sera::toolbox
