#include "sera/toolbox/jobs/study_case_front.h"

#include <algorithm>
#include <stdexcept>

#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/io/solver_json.h"

namespace sera::toolbox {
namespace {

// The files of a case folder against the digests its result.json records.
void CheckCaseDigests(const std::filesystem::path& dir, const nlohmann::json& digests, bool accept,
                      std::ostream& warnings) {
  for (const char* name : {"config.yaml", "front.csv"}) {
    const std::filesystem::path file = dir / name;
    std::string why;
    if (!digests.contains(name) || !digests[name].is_string()) why = "result.json records no digest of it";
    else if (!std::filesystem::exists(file)) why = "it does not exist";
    else if (FileDigest(ReadWholeFile(file)) != digests[name].get<std::string>())
      why = "it was changed after sera wrote it (its digest differs from result.json's)";
    if (why.empty()) continue;
    if (!accept) throw std::invalid_argument("--run: '" + file.string() + "': " + why + "; pass --accept-modified to use it anyway");
    warnings << "warning: --run: '" << file.string() << "': " << why << " (used as it is: --accept-modified)\n";
  }
}

// A finished case's result.json, its files checked against the digests it records.
nlohmann::json CheckedCaseResult(const std::filesystem::path& dir, bool accept_modified, std::ostream& warnings) {
  if (!std::filesystem::exists(dir / "done"))
    throw std::invalid_argument("--run: '" + dir.string() +
                                "' is a study case that has not finished (no 'done'); run or --resume its study first");
  const nlohmann::json result = ReadJsonFile(dir / "result.json");
  if (!result.is_object() || !result.contains("digests") || !result["digests"].is_object())
    throw std::invalid_argument("--run: '" + (dir / "result.json").string() +
                                "' records no digests: the case was written by an older sera, whose front.csv keeps no "
                                "gains; move the case folder away and --resume its study to rerun it");
  CheckCaseDigests(dir, result["digests"], accept_modified, warnings);
  return result;
}

// The objectives' names of a case that keeps gains; throws for one that keeps none.
std::vector<std::string> CaseObjectives(const std::filesystem::path& dir, const nlohmann::json& result) {
  const nlohmann::json gains = result.value("gains", nlohmann::json::array());
  if (!gains.is_array() || gains.empty())
    throw std::invalid_argument("--run: '" + (dir / "front.csv").string() + "' has no gain columns: case '" +
                                dir.filename().string() +
                                "' keeps no PID gains (an MPC case, or a failed one), so it has nothing to fly");
  const nlohmann::json objectives = result.value("objectives", nlohmann::json::array());
  if (!objectives.is_array() || !std::all_of(objectives.begin(), objectives.end(), [](const auto& o) { return o.is_string(); }))
    throw std::invalid_argument("--run: '" + (dir / "result.json").string() + "': 'objectives' is not a list of names");
  return objectives.get<std::vector<std::string>>();
}

}  // namespace

bool IsStudyCaseFolder(const std::filesystem::path& dir) {
  return std::filesystem::exists(dir / "case.json") && !std::filesystem::exists(dir / "pareto.csv");
}

CaseFront ReadCaseFront(const std::filesystem::path& dir, bool accept_modified, std::ostream& warnings) {
  CaseFront c;
  c.result = CheckedCaseResult(dir, accept_modified, warnings);
  c.objectives = CaseObjectives(dir, c.result);
  c.front = ReadFrontTable((dir / "front.csv").string());
  if (c.front.num_rows() == 0)
    throw std::invalid_argument("--run: '" + c.front.path +
                                "' has no rows: the case kept no point that flies and meets every hard goal");
  c.config_path = dir / "config.yaml";
  return c;
}

}  // namespace sera::toolbox
