#pragma once
// The default output folder of a command: runs/<prefix>-<local timestamp>,
// e.g. runs/tune-20261213-091500, so successive runs never overwrite each other.

#include <filesystem>
#include <string>

namespace sera::toolbox {

/// "YYYYmmdd-HHMMSS" in local time.
std::string Timestamp();

/// `out` when given, else runs/<prefix>-<Timestamp()>.
std::filesystem::path OutputFolder(const std::string& out, const std::string& prefix);

}  // namespace sera::toolbox
