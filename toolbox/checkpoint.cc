#include "toolbox/checkpoint.h"

#include <stdexcept>
#include <string>

#include "toolbox/atomic_file.h"

namespace sera::toolbox {

solvers::ObserverAction Nsga2CheckpointWriter::OnGeneration(const solvers::Nsga2State& state) {
  ReplaceFileAtomically(path_, state.Serialize());
  return solvers::ObserverAction::kContinue;
}

solvers::Nsga2State ReadNsga2Checkpoint(const std::filesystem::path& path) {
  const std::string bytes = ReadWholeFile(path);
  try {
    return solvers::Nsga2State::Deserialize(bytes);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("checkpoint '" + path.string() + "': " + e.what());
  }
}

}  // namespace sera::toolbox
