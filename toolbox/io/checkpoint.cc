#include "sera/toolbox/io/checkpoint.h"

#include <charconv>
#include <future>
#include <stdexcept>
#include <string>

#include "sera/toolbox/io/atomic_file.h"

namespace sera::toolbox {
namespace {

constexpr std::string_view kHeader = "sera-checkpoint 1\n";
constexpr std::string_view kFingerprintTag = "fingerprint ";
constexpr std::size_t kMaxFingerprintBytes = 1 << 20;

void Differences(const nlohmann::json& a, const nlohmann::json& b, const std::string& key,
                 std::vector<std::string>* out) {
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string k = key + "/" + it.key();
      if (!b.contains(it.key())) {
        out->push_back(k + ": was " + it.value().dump() + ", now absent");
      } else {
        Differences(it.value(), b.at(it.key()), k, out);
      }
    }
    for (auto it = b.begin(); it != b.end(); ++it) {
      if (!a.contains(it.key())) out->push_back(key + "/" + it.key() + ": was absent, now " + it.value().dump());
    }
    return;
  }
  if (a.is_array() && b.is_array() && a.size() == b.size()) {
    for (std::size_t k = 0; k < a.size(); ++k) Differences(a[k], b[k], key + "/" + std::to_string(k), out);
    return;
  }
  if (a != b) out->push_back((key.empty() ? "/" : key) + ": was " + a.dump() + ", now " + b.dump());
}

}  // namespace

std::string SerializeNsga2Checkpoint(const nlohmann::json& fingerprint, const solvers::Nsga2State& state) {
  const std::string json = fingerprint.dump();
  std::string bytes(kHeader);
  bytes += std::string(kFingerprintTag) + std::to_string(json.size()) + "\n" + json + "\n";
  bytes += state.Serialize();
  return bytes;
}

Nsga2Checkpoint ParseNsga2Checkpoint(std::string_view bytes) {
  if (bytes.substr(0, kHeader.size()) != kHeader) {
    if (bytes.substr(0, 4) == std::string_view("SERA", 4) || bytes.substr(0, 5) == "sera-") {
      throw std::invalid_argument("not a checkpoint of this sera version (no problem fingerprint; written by an "
                                  "older sera?): start again with --overwrite");
    }
    throw std::invalid_argument("not a sera checkpoint (bad header)");
  }
  std::string_view rest = bytes.substr(kHeader.size());
  if (rest.substr(0, kFingerprintTag.size()) != kFingerprintTag) {
    throw std::invalid_argument("damaged checkpoint: no fingerprint line");
  }
  rest.remove_prefix(kFingerprintTag.size());
  const std::size_t newline = rest.find('\n');
  if (newline == std::string_view::npos || newline == 0 || newline > 8) {
    throw std::invalid_argument("damaged checkpoint: bad fingerprint length");
  }
  std::size_t length = 0;
  const auto [end, error] = std::from_chars(rest.data(), rest.data() + newline, length);
  if (error != std::errc() || end != rest.data() + newline || length > kMaxFingerprintBytes ||
      rest.size() < newline + 1 + length + 1 || rest[newline + 1 + length] != '\n') {
    throw std::invalid_argument("damaged checkpoint: bad fingerprint length (truncated file?)");
  }
  Nsga2Checkpoint checkpoint;
  checkpoint.fingerprint = nlohmann::json::parse(rest.substr(newline + 1, length), nullptr, false);
  if (checkpoint.fingerprint.is_discarded() || !checkpoint.fingerprint.is_object()) {
    throw std::invalid_argument("damaged checkpoint: the fingerprint is not a JSON object");
  }
  try {
    checkpoint.state = solvers::Nsga2State::Deserialize(rest.substr(newline + 1 + length + 1));
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("damaged checkpoint: ") + e.what());
  }
  return checkpoint;
}

Nsga2Checkpoint ReadNsga2Checkpoint(const std::filesystem::path& path) {
  const std::string bytes = ReadInputFile(path, "--checkpoint", kMaxCheckpointBytes);
  try {
    return ParseNsga2Checkpoint(bytes);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--checkpoint '" + path.string() + "': " + e.what());
  }
}

std::vector<std::string> FingerprintDifferences(const nlohmann::json& stored, const nlohmann::json& current) {
  std::vector<std::string> out;
  Differences(stored, current, "", &out);
  return out;
}

Nsga2CheckpointWriter::~Nsga2CheckpointWriter() { FinishWrite(); }

solvers::ObserverAction Nsga2CheckpointWriter::OnGeneration(const solvers::Nsga2State& state) {
  std::string bytes = SerializeNsga2Checkpoint(fingerprint_, state);  // the state is the solver's: read it here
  if (!FinishWrite()) return solvers::ObserverAction::kStop;
  in_flight_ = std::async(std::launch::async, [this, bytes = std::move(bytes), generation = state.generation] {
    try {
      ReplaceFileAtomically(path_, bytes);
    } catch (const std::exception& e) {
      return "checkpoint not written after generation " + std::to_string(generation) + ": " + e.what();
    }
    return std::string();
  });
  return solvers::ObserverAction::kContinue;
}

bool Nsga2CheckpointWriter::FinishWrite() const {
  if (in_flight_.valid()) {
    const std::string error = in_flight_.get();
    if (failure_.empty()) failure_ = error;
  }
  return failure_.empty();
}

const std::string& Nsga2CheckpointWriter::failure() const {
  FinishWrite();
  return failure_;
}

CheckpointGuard::CheckpointGuard(const std::string& path, bool resume, bool overwrite, nlohmann::json fingerprint) {
  if (path.empty()) {
    if (resume) throw std::invalid_argument("--resume: needs --checkpoint FILE to resume from");
    return;
  }
  if (resume && overwrite) {
    throw std::invalid_argument("--overwrite: cannot be combined with --resume (resume continues FILE)");
  }
  CheckWritableFile(path, "--checkpoint");
  lock_ = std::make_unique<FileLock>(path + ".lock", "--checkpoint '" + path + "'");
  const bool exists = std::filesystem::exists(path);
  if (resume) {
    if (!exists) throw std::invalid_argument("--resume: checkpoint file '" + path + "' does not exist");
    resume_ = ReadNsga2Checkpoint(path);
    const std::vector<std::string> changed = FingerprintDifferences(resume_->fingerprint, fingerprint);
    if (!changed.empty()) {
      std::string list;
      for (std::size_t k = 0; k < changed.size() && k < 12; ++k) list += "\n  " + changed[k];
      if (changed.size() > 12) list += "\n  ... and " + std::to_string(changed.size() - 12) + " more";
      throw std::invalid_argument("--resume: '" + path + "' was written for a different problem or settings; " +
                                  std::to_string(changed.size()) + " change(s):" + list +
                                  "\nresume with the options of the interrupted run, or start again with --overwrite");
    }
  } else if (exists && !overwrite) {
    throw std::invalid_argument("--checkpoint: '" + path + "' already exists; continue it with --resume or "
                                "replace it with --overwrite");
  }
  writer_ = std::make_unique<Nsga2CheckpointWriter>(path, std::move(fingerprint));
}

void CheckpointGuard::ThrowIfWriteFailed(const std::filesystem::path& results) const {
  if (writer_ && !writer_->failure().empty()) {
    throw std::runtime_error(writer_->failure() + "; the run stopped at the next generation (or had ended) and its "
                             "results were written to " + results.string());
  }
}

}  // namespace sera::toolbox
