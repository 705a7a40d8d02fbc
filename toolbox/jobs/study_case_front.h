#pragma once
// A finished study case folder (runs/STUDY/cases/ID) read as a front to fly
// or choose from: its front.csv (gains and objectives), the objectives'
// names from result.json and its config.yaml, both files checked against
// the digests result.json records. `sera simulate --run` and `sera select
// --run` take such a folder where they take a `sera tune` folder.

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/toolbox/io/front_table.h"

namespace sera::toolbox {

// A study's case folder: it holds case.json and no pareto.csv of its own.
bool IsStudyCaseFolder(const std::filesystem::path& dir);

struct CaseFront {
  nlohmann::json result;                // result.json
  std::vector<std::string> objectives;  // the front's objective columns
  FrontTable front;                     // front.csv, at least one row
  std::filesystem::path config_path;    // the case's resolved config.yaml
};

// Throws std::invalid_argument, naming --run, for a case that has not
// finished, records no digests, was modified (unless accept_modified, which
// warns), keeps no PID gains or kept no point.
CaseFront ReadCaseFront(const std::filesystem::path& dir, bool accept_modified, std::ostream& warnings);

}  // namespace sera::toolbox
