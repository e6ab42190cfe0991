#include "granflow/core/interrupt.hpp"

#include <atomic>
#include <csignal>

namespace granflow {
namespace {

// Lock-free atomics are async-signal-safe; the handler touches nothing else but signal calls.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void on_interrupt(int sig) {
  int none = 0;
  if (!g_signal.compare_exchange_strong(none, sig)) {
    // Already asked once and still running: let the default action end the process.
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}

void set_action(int sig, void (*handler)(int)) {
  struct sigaction sa {};
  sa.sa_handler = handler;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // file writes in progress are not cut short with EINTR
  sigaction(sig, &sa, nullptr);
}

}  // namespace

void install_interrupt_handlers() {
  set_action(SIGINT, on_interrupt);
  set_action(SIGTERM, on_interrupt);
}

void restore_interrupt_handlers() {
  set_action(SIGINT, SIG_DFL);
  set_action(SIGTERM, SIG_DFL);
}

bool interrupt_requested() {
  return g_signal.load() != 0;
}

int interrupt_signal() {
  return g_signal.load();
}

const char* interrupt_signal_name() {
  switch (g_signal.load()) {
    case 0:
      return "no signal";
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "a signal";
  }
}

void clear_interrupt() {
  g_signal.store(0);
}

}  // namespace granflow
