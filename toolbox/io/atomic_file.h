#pragma once
// Crash-safe file replacement and whole-file reading, for checkpoints and
// result files.

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace sera::toolbox {

/// Replaces the file at path with bytes so that, whatever happens (SIGKILL,
/// power loss after the call returns), the path holds either its old content
/// or all of the new one: the bytes go to "<path>.tmp" in the same folder,
/// which is fsync'ed, renamed over path (atomic on POSIX), and the folder is
/// fsync'ed so that the rename itself is durable. Throws std::runtime_error
/// naming the file and the system error when any step fails.
///
///   ReplaceFileAtomically("run/checkpoint.bin", state.Serialize());
void ReplaceFileAtomically(const std::filesystem::path& path, std::string_view bytes);

/// The most bytes ReadWholeFile reads by default (configs, gains, front
/// tables, JSON results); a checkpoint may be larger (kMaxCheckpointBytes).
inline constexpr std::size_t kMaxInputFileBytes = std::size_t{64} << 20;
inline constexpr std::size_t kMaxCheckpointBytes = std::size_t{4} << 30;

/// The whole content of a regular file of at most `max_bytes`. Throws
/// std::invalid_argument naming the file when it is not a regular file (a
/// FIFO would block forever, /dev/zero never ends) or is larger, and
/// std::runtime_error naming it when it cannot be opened or read.
std::string ReadWholeFile(const std::filesystem::path& path, std::size_t max_bytes = kMaxInputFileBytes);

/// ReadWholeFile for a file the user named: every failure (missing,
/// unreadable, not a regular file, too large) is bad input, thrown as
/// std::invalid_argument "<option>: <why>" (no prefix when `option` is empty).
///
///   const std::string text = ReadInputFile(path, "--gains");
std::string ReadInputFile(const std::filesystem::path& path, const std::string& option,
                          std::size_t max_bytes = kMaxInputFileBytes);

/// A JSON file read with ReadWholeFile; throws std::invalid_argument
/// "'<path>': not valid JSON (...)" naming the file and the place.
nlohmann::json ReadJsonFile(const std::filesystem::path& path);

}  // namespace sera::toolbox
