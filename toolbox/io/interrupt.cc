#include "sera/toolbox/io/interrupt.h"

#include <signal.h>

#include <algorithm>
#include <stdexcept>

namespace sera::toolbox {
namespace {

static_assert(std::atomic<bool>::is_always_lock_free,
              "the signal handler may only touch a lock-free atomic");

std::atomic<bool> g_stop_requested{false};
std::atomic<bool> g_installed{false};
std::atomic<int> g_signal{0};
std::atomic<int> g_last_interrupt{0};
struct sigaction g_previous_int;
struct sigaction g_previous_term;

extern "C" void HandleStopSignal(int signal_number) {
  if (g_stop_requested.load()) {
    // Second request: let the default action (termination) happen now.
    struct sigaction action {};
    action.sa_handler = SIG_DFL;
    sigemptyset(&action.sa_mask);
    sigaction(signal_number, &action, nullptr);
    raise(signal_number);
    return;
  }
  g_signal.store(signal_number);
  g_stop_requested.store(true);
}

}  // namespace

InterruptFlag::InterruptFlag() {
  if (g_installed.exchange(true)) {
    throw std::logic_error("InterruptFlag: only one instance may exist at a time");
  }
  g_stop_requested.store(false);
  g_signal.store(0);
  struct sigaction action {};
  action.sa_handler = HandleStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, &g_previous_int);
  sigaction(SIGTERM, &action, &g_previous_term);
}

InterruptFlag::~InterruptFlag() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
  if (g_signal.load() != 0) g_last_interrupt.store(g_signal.load());
  g_installed.store(false);
}

const std::atomic<bool>* InterruptFlag::flag() const { return &g_stop_requested; }

bool InterruptFlag::requested() const { return g_stop_requested.load(); }

int InterruptFlag::signal_number() const { return g_signal.load(); }

int InterruptedExitStatus() {
  const int last = std::max(g_last_interrupt.load(), g_installed.load() ? g_signal.load() : 0);
  return last == 0 ? 0 : 128 + last;
}

}  // namespace sera::toolbox
