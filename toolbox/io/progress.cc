#include "sera/toolbox/io/progress.h"

#include <unistd.h>

#include <algorithm>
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

std::string FeasibilityText(const solvers::Nsga2State& state) {
  const Eigen::VectorXd& cv = state.constraint_violation;
  if (state.num_constraints == 0 || cv.size() == 0) return "";
  const long feasible = (cv.array() == 0.0).count();
  char buffer[96];
  std::snprintf(buffer, sizeof(buffer), "feasible %ld/%ld", feasible, static_cast<long>(cv.size()));
  std::string text = buffer;
  if (feasible == 0) {
    double least = INFINITY;
    for (Eigen::Index k = 0; k < cv.size(); ++k)
      if (std::isfinite(cv[k])) least = std::min(least, cv[k]);
    if (std::isfinite(least)) {
      std::snprintf(buffer, sizeof(buffer), ", least violation %.3g", least);
      text += buffer;
    }
  }
  return text;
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
  std::string extra = FeasibilityText(state);
  if (extra_) extra += (extra.empty() ? "" : "  ") + extra_(state);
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
