#include "granflow/run/run_driver.hpp"

#include <limits>

#include "granflow/core/interrupt.hpp"
#include "granflow/run/run_session.hpp"

namespace granflow {

RunResult run_case(const Config& cfg, const RunOptions& options, std::ostream& console) {
  RunSession session(cfg, options, console);
  // SIGINT/SIGTERM only raise a flag; the loop polls it between steps and stops with a
  // checkpoint.
  install_interrupt_handlers();
  const RunStatus status =
      session.advance(session.end_time(), std::numeric_limits<std::int64_t>::max(),
                      [] { return interrupt_requested(); });
  session.finish_progress();
  RunResult result;
  result.out_dir = options.out_dir;
  result.status = status;
  result.time = session.simulation().time();
  result.steps = session.simulation().step_index();
  if (status == RunStatus::Interrupted) return result;
  session.finish();
  return result;
}

}  // namespace granflow
