#pragma once
// Clean interruption: SIGINT/SIGTERM only raise a flag; the run loop polls it between steps,
// finishes the step, writes a checkpoint and the outputs, and exits.
namespace granflow {

/// Installs the SIGINT and SIGTERM handlers (idempotent). A second signal while the first is
/// still pending restores the default action and re-raises it, so a stuck run can still be
/// killed with a second Ctrl-C.
void install_interrupt_handlers();
/// Restores the default actions of SIGINT and SIGTERM.
void restore_interrupt_handlers();
/// True once a handled signal arrived (until clear_interrupt()).
bool interrupt_requested();
/// The number of the signal received (SIGINT, SIGTERM), or 0 if none.
int interrupt_signal();
/// "SIGINT", "SIGTERM", "a signal" or "no signal", for messages.
const char* interrupt_signal_name();
/// Forgets a received signal (e.g. after it was handled, or between tests).
void clear_interrupt();

}  // namespace granflow
