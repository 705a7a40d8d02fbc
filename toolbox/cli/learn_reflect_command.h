#pragma once
// `sera learn reflect`: the self-reflective strategy of seed ch. 2
// (toolbox/cli/learn_reflect_command.cc).

#include <CLI/CLI.hpp>

namespace sera::toolbox {

void AddReflectCommand(CLI::App* learn);

}  // namespace sera::toolbox
