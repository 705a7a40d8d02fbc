#include "sera/toolbox/cli/study_options.h"

#include "sera/toolbox/cli/cli_checks.h"

namespace sera::toolbox {

void AddStudyOptions(CLI::App& cmd, StudyArgs& a) {
  cmd.add_option("study", a.study_path, "study file (YAML)")->required();
  cmd.add_option("--out", a.out, "study folder (runs/<study name>)")->check(NonEmpty());
  cmd.add_flag("--resume", a.resume, "skip finished cases, resume unfinished ones from their checkpoints");
  cmd.add_option("--threads", a.threads, "OpenMP threads per case (0: all cores; results do not depend on it)")
      ->check(ThreadCount());
  cmd.add_flag("--progress", a.progress, "one line per finished case even when stderr is not a terminal");
  cmd.add_flag("--quiet", a.quiet, "no progress lines");
}

}  // namespace sera::toolbox
