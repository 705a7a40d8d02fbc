// `sera`: the command-line front of the toolbox.
//
// Exit status: 0 done; 2 bad input (an option, a config, a gains file, a
// damaged or mismatched checkpoint, an output folder that cannot be written
// or is in use by another run); 1 a failure while running (e.g. a checkpoint
// write failed: the results are written all the same); 128 + signal after
// SIGINT (130) or SIGTERM (143): the run stopped early, its checkpoint and
// results are written.
#include <cstring>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "sera/version.h"
#include "sera/toolbox/cli/cli_checks.h"
#include "sera/toolbox/cli/commands.h"
#include "sera/toolbox/io/interrupt.h"

namespace {

// CLI11 reports a misspelt subcommand as "A subcommand is required" or as an
// unexpected argument; name it instead, with the choices.
bool CheckSubcommandNames(CLI::App& app, int argc, char** argv) {
  CLI::App* level = &app;
  for (int k = 1; k < argc; ++k) {
    const std::string word = argv[k];
    if (word.empty() || word[0] == '-') return true;
    const auto subcommands = level->get_subcommands([](CLI::App*) { return true; });
    if (subcommands.empty()) return true;
    CLI::App* next = nullptr;
    std::string names;
    for (CLI::App* s : subcommands) {
      names += (names.empty() ? "" : ", ") + s->get_name();
      if (s->check_name(word)) next = s;
    }
    if (next == nullptr) {
      const std::string where = level == &app ? "sera" : "sera " + level->get_name();
      std::cerr << where << ": error: unknown subcommand '" << word << "' (expected one of " << names
                << "; see " << where << " --help)\n";
      return false;
    }
    level = next;
  }
  return true;
}

// The subcommands parsed, as typed after sera: " tune", " learn vol" (or "").
std::string Below(const CLI::App& app) {
  std::string below;
  for (const CLI::App* level = &app; !level->get_subcommands().empty();) {
    level = level->get_subcommands().front();
    below += " " + level->get_name();
  }
  return below;
}

// Who speaks in an error line: "sera tune", or "sera" before any subcommand.
std::string Where(const CLI::App& app) { return "sera" + Below(app); }

// The deepest subcommand parsed (app itself before any).
const CLI::App& Deepest(const CLI::App& app) {
  const CLI::App* level = &app;
  while (!level->get_subcommands().empty()) level = level->get_subcommands().front();
  return *level;
}

// CLI11's "Could not convert: --generations = abc" as what the option
// takes: "--generations: expected an integer, got 'abc'" (its bounds, where
// a check knows them, follow). Other errors as CLI11 words them.
std::string Worded(const CLI::App& app, const CLI::ParseError& e) {
  const std::string message = e.what(), prefix = "Could not convert: ";
  const size_t eq = message.find(" = ");
  if (message.rfind(prefix, 0) != 0 || eq == std::string::npos) return message;
  const std::string name = message.substr(prefix.size(), eq - prefix.size()), value = message.substr(eq + 3);
  const CLI::Option* option = Deepest(app).get_option_no_throw(name);
  if (option == nullptr) return message;
  const std::string type = option->get_type_name();
  const std::string base = type.substr(0, type.find_first_of(": "));
  const std::string what = base == "INT"    ? "an integer"
                           : base == "UINT" ? "a non-negative integer"
                           : base == "FLOAT" ? "a number"
                                             : "a value of type " + base;
  const size_t bounds = type.find(':');
  return name + ": expected " + what + (bounds == std::string::npos ? "" : " " + type.substr(bounds + 1)) +
         ", got '" + value + "'";
}

}  // namespace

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
  sera::toolbox::AddStudyCommand(app);
  sera::toolbox::AddAnalyzeCommand(app);
  sera::toolbox::AddValidateCommand(app);
  sera::toolbox::AddReportCommand(app);

  sera::toolbox::SetInvokedAs(argc > 0 ? argv[0] : nullptr);
  if (!CheckSubcommandNames(app, argc, argv)) return 2;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version arrive here as "errors" with exit code 0.
    if (e.get_exit_code() == 0) return app.exit(e);
    // The others in sera's own form: "sera tune: error: ..." (exit 2).
    std::cerr << Where(app) << ": error: " << Worded(app, e) << " (" << sera::toolbox::InvokedAs() << Below(app)
              << " --help lists the options)\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << Where(app) << ": error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    const int interrupted = sera::toolbox::InterruptedExitStatus();
    std::cerr << "sera: " << (interrupted ? "stopped: " : "failed: ") << e.what() << "\n";
    return interrupted ? interrupted : 1;
  }
  return sera::toolbox::InterruptedExitStatus();
}
