#pragma once
// The command-line options of `sera study` and sera-study-mpi (a command
// header: it includes CLI11).

#include <CLI/CLI.hpp>

#include "sera/toolbox/study/study_session.h"

namespace sera::toolbox {

/// Adds the study options to a CLI11 app or subcommand, filling args.
void AddStudyOptions(CLI::App& cmd, StudyArgs& args);

}  // namespace sera::toolbox
