#pragma once
// A study's cases run by a test's own CaseRunner (scripted outcomes, no
// flights) into a fresh folder under the temporary directory.
#include <filesystem>
#include <string>

#include "sera/toolbox/study/study_runner.h"

namespace sera::toolbox::test_fixtures {

/// Runs every case of `study` with `runner` into temp/<folder> (emptied
/// first) and returns that folder.
inline std::filesystem::path RunStudyWith(const Study& study, const std::string& folder, CaseRunner& runner) {
  const std::filesystem::path out = std::filesystem::temp_directory_path() / folder;
  std::filesystem::remove_all(out);
  PrepareStudyFolder(study, out, false);
  StudyRunOptions options;
  options.out = out;
  options.runner = &runner;
  RunStudyCases(study, options);
  return out;
}

}  // namespace sera::toolbox::test_fixtures
