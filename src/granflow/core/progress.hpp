#pragma once
// The progress line of a long run: simulated time, percent, steps/s, ETA. A live line rewritten
// in place on a terminal; plain periodic lines when stderr goes to a file or a pipe. A run's
// preparation (the DEM packing) prints the same line in phases, each labelled, with details
// such as the fastest grain's speed.
#include <cstdint>
#include <functional>
#include <ostream>
#include <string>

namespace granflow {

/// Seconds on a monotonic clock (std::chrono::steady_clock).
double monotonic_seconds();

/// True when stderr is a terminal (a live progress line makes sense there).
bool stderr_is_terminal();

class ProgressReporter {
 public:
  using Clock = std::function<double()>;  // seconds; called once per update, not per particle

  /// `interval_wall_s`: seconds between plain lines when not on a terminal. A terminal line is
  /// refreshed at most every 0.2 s. `clock` is replaceable so tests need not wait.
  ProgressReporter(double end_time, double interval_wall_s, std::ostream& out, bool is_terminal,
                   Clock clock = monotonic_seconds);

  /// Called after each step (cheap when nothing is printed).
  void update(double sim_time, std::int64_t step);
  /// Prints the final line (and ends the live line on a terminal). Idempotent.
  void finish();

  /// Starts a labelled phase (e.g. "packing settle"): the previous phase, if any step was
  /// reported in it, gets its final line; the rates and the ETA count from the new phase's
  /// first update. `end_time`: when the phase ends in simulated time; `end_is_bound`: it may
  /// end earlier (the ETA is then an upper bound, "ETA ≤ …"); NaN: not known ("ETA ?").
  void begin_phase(std::string label, double end_time, bool end_is_bound = false);
  /// Extra fields printed after the step rate (e.g. "v_max 0.3 m/s  KE 1.2e-03 J").
  void set_detail(std::string detail) { detail_ = std::move(detail); }

  /// The text of one progress line (without '\r' or newline), for the given state.
  std::string line(double sim_time, std::int64_t step, double now) const;

 private:
  void print(double sim_time, std::int64_t step, double now, bool final);

  double end_time_;
  bool end_is_bound_ = false;
  std::string label_;
  std::string detail_;
  double interval_;
  std::ostream& out_;
  bool terminal_;
  Clock clock_;

  bool started_ = false;
  double start_wall_ = 0.0;
  double start_sim_ = 0.0;
  std::int64_t start_step_ = 0;
  double last_print_ = 0.0;
  double last_sim_ = 0.0;
  std::int64_t last_step_ = 0;
  std::size_t live_width_ = 0;
  bool finished_ = false;
};

/// A duration as "1h02m", "3m05s", "12s" or "0.4s".
std::string format_duration(double seconds);

}  // namespace granflow
