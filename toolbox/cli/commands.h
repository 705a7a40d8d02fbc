#pragma once
// The subcommands of the `sera` executable. Each lives in its own
// `<name>_command.cc`, adds itself to the CLI11 app and sets its callback.
//
// Exit-code contract (main.cc): a callback throws std::invalid_argument for bad
// usage or bad input (exit 2, the message names the option or field and what is
// allowed) and any other std::exception for a failure while running (exit 1).

#include <CLI/CLI.hpp>

namespace sera::toolbox {

void AddSimulateCommand(CLI::App& app);
void AddTuneCommand(CLI::App& app);
void AddSelectCommand(CLI::App& app);
void AddCompareCommand(CLI::App& app);
void AddOptimizeCommand(CLI::App& app);
void AddLearnCommand(CLI::App& app);
void AddStudyCommand(CLI::App& app);
void AddAnalyzeCommand(CLI::App& app);
void AddValidateCommand(CLI::App& app);
void AddReportCommand(CLI::App& app);

}  // namespace sera::toolbox
