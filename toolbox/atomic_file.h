#pragma once
// Crash-safe file replacement and whole-file reading, for checkpoints and
// result files.

#include <filesystem>
#include <string>
#include <string_view>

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

/// The whole content of a file. Throws std::runtime_error naming the file
/// when it cannot be read.
std::string ReadWholeFile(const std::filesystem::path& path);

}  // namespace sera::toolbox
