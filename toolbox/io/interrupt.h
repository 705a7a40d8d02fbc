#pragma once
// SIGINT / SIGTERM as a stop request that solvers check between iterations.
//
// Exit status of an interrupted run: a command stopped by SIGINT or SIGTERM
// writes its checkpoint and results like a finished one and then `sera`
// exits with 128 + the signal number (130 for SIGINT, 143 for SIGTERM, the
// shell's convention), so that scripts never mistake it for a finished run.

#include <atomic>

namespace sera::toolbox {

/// InterruptFlag installs, for its lifetime, handlers for SIGINT and SIGTERM
/// that only set an atomic flag; pass flag() to a solver (e.g.
/// Nsga2Options::stop_requested), which stops cleanly after the current
/// generation, so checkpoint and outputs are written. A second signal while
/// the flag is set restores the default action and re-raises it: Ctrl-C twice
/// quits at once. The previous handlers come back on destruction. One
/// instance at a time (a process has one set of handlers).
///
///   sera::toolbox::InterruptFlag interrupt;
///   options.stop_requested = interrupt.flag();
///   Summary summary = sera::solvers::Nsga2(options).Solve(problem);
///   if (interrupt.requested()) std::cout << "interrupted; resume with --resume\n";
class InterruptFlag {
 public:
  InterruptFlag();
  ~InterruptFlag();
  InterruptFlag(const InterruptFlag&) = delete;
  InterruptFlag& operator=(const InterruptFlag&) = delete;

  const std::atomic<bool>* flag() const;
  bool requested() const;
  /// The signal that requested the stop (SIGINT or SIGTERM), 0 when none.
  int signal_number() const;
};

/// 128 + the signal that stopped the last interrupted run of this process
/// (see above), 0 when no run was interrupted; main() returns it.
int InterruptedExitStatus();

}  // namespace sera::toolbox
