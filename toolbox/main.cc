// `sera`: the command-line front of the toolbox.
#include <exception>
#include <iostream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "toolbox/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"sera: robot autonomy as optimization problems (PID auto-tuning, "
               "self-recoverable Q-learning, value of learning)"};
  app.set_version_flag("--version", "sera " SERA_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);

  sera::toolbox::AddTuneCommand(app);
  sera::toolbox::AddSimulateCommand(app);
  sera::toolbox::AddSelectCommand(app);
  sera::toolbox::AddCompareCommand(app);
  sera::toolbox::AddOptimizeCommand(app);
  sera::toolbox::AddLearnCommand(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version arrive here as "errors" with exit code 0.
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "sera: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "sera: failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
