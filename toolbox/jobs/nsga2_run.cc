#include "sera/toolbox/jobs/nsga2_run.h"

#include <stdexcept>
#include <utility>

namespace sera::toolbox {

Nsga2Run::Nsga2Run(Nsga2RunSpec spec)
    : spec_(std::move(spec)), checkpoint_(spec_.checkpoint, spec_.resume, spec_.overwrite, spec_.fingerprint) {
  // The checkpoint first, then the folder: both before any work, so a result
  // is never lost to a path found unusable afterwards.
  if (!spec_.out.empty() || !spec_.out_prefix.empty()) {
    folder_ = ClaimRunFolder(spec_.out, spec_.out_prefix, "--out", ExistingOutputFor(spec_.overwrite, spec_.resume));
    out_dir_ = folder_->path();
    // A resume continues its own run's folder, never another's.
    if (!spec_.checkpoint.empty()) MarkCheckpointRun(out_dir_, spec_.checkpoint, spec_.resume);
  }
  spec_.options.resume_from = checkpoint_.resume_state();
  if (checkpoint_.writer() != nullptr) spec_.options.observers.push_back(checkpoint_.writer());
}

solvers::Summary Nsga2Run::Solve(const solvers::Problem& problem, const std::vector<solvers::Nsga2Observer*>& observers) {
  solvers::Nsga2Options options = spec_.options;
  options.observers.insert(options.observers.end(), observers.begin(), observers.end());
  solvers::Summary summary = solvers::Nsga2(options).Solve(problem);
  if (summary.termination == solvers::TerminationType::kInvalidInput)
    throw std::invalid_argument(summary.message + (spec_.resume ? " (resume with the options of the interrupted run)" : ""));
  if (summary.termination == solvers::TerminationType::kUserRequested && summary.solutions.empty())
    throw std::runtime_error("interrupted during generation 0, before any result" +
                             (out_dir_.empty() ? std::string() : ": nothing written to " + out_dir_.string()));
  if (!summary.IsSolutionUsable()) throw std::runtime_error(summary.BriefReport());
  return summary;
}

std::optional<int> Nsga2Run::resumed_from_generation() const {
  if (const solvers::Nsga2State* state = checkpoint_.resume_state()) return state->generation;
  return std::nullopt;
}

std::string Nsga2Run::CheckpointError() const {
  try {
    checkpoint_.ThrowIfWriteFailed(out_dir_);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

void Nsga2Run::ThrowIfCheckpointFailed() const {
  const std::string error = CheckpointError();
  if (!error.empty()) throw std::runtime_error(error);
}

}  // namespace sera::toolbox
