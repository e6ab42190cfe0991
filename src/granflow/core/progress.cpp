#include "granflow/core/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace granflow {
namespace {
constexpr double kTerminalRefresh = 0.2;  // s: at most five live redraws a second
}

double monotonic_seconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

bool stderr_is_terminal() {
  return ::isatty(STDERR_FILENO) == 1;
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 10) return fmt::format("{:.1f}s", s);
  const auto total = static_cast<long long>(std::llround(s));
  const long long h = total / 3600, m = (total / 60) % 60, sec = total % 60;
  if (h > 0) return fmt::format("{}h{:02d}m", h, m);
  if (m > 0) return fmt::format("{}m{:02d}s", m, sec);
  return fmt::format("{}s", sec);
}

ProgressReporter::ProgressReporter(double end_time, double interval_wall_s, std::ostream& out,
                                   bool is_terminal, Clock clock)
    : end_time_(end_time),
      interval_(interval_wall_s),
      out_(out),
      terminal_(is_terminal),
      clock_(std::move(clock)) {}

std::string ProgressReporter::line(double sim_time, std::int64_t step, double now) const {
  const double elapsed = now - start_wall_;
  const double steps_per_s = elapsed > 0 ? static_cast<double>(step - start_step_) / elapsed : 0.0;
  // ETA from the simulated-time rate of this session (a restart starts its own clock).
  const double sim_rate = elapsed > 0 ? (sim_time - start_sim_) / elapsed : 0.0;
  const bool known = std::isfinite(end_time_);
  const std::string bound = end_is_bound_ ? "≤ " : "";
  const std::string eta = !known                  ? "?"
                          : sim_time >= end_time_ ? "0s"
                          : sim_rate > 0
                              ? bound + format_duration((end_time_ - sim_time) / sim_rate)
                              : "?";
  const std::string prefix = label_.empty() ? "" : label_ + ": ";
  if (known && end_time_ == 0.0 && step == start_step_)  // an instant phase: what it did
    return fmt::format("{}{}", prefix, detail_);
  const std::string detail = detail_.empty() ? "" : "  " + detail_;
  if (!known)
    return fmt::format("{}t = {:.4g} s  step {}  {:.0f} steps/s{}  elapsed {}  ETA {}", prefix,
                       sim_time, step, steps_per_s, detail, format_duration(elapsed), eta);
  const double percent =
      end_time_ > 0 ? std::clamp(100.0 * sim_time / end_time_, 0.0, 100.0) : 100.0;
  return fmt::format(
      "{}t = {:.4g} s / {}{:.4g} s ({:.1f}%)  step {}  {:.0f} steps/s{}  elapsed {}  ETA {}",
      prefix, sim_time, bound, end_time_, percent, step, steps_per_s, detail,
      format_duration(elapsed), eta);
}

void ProgressReporter::begin_phase(std::string label, double end_time, bool end_is_bound) {
  if (started_ && !finished_) print(last_sim_, last_step_, clock_(), true);
  label_ = std::move(label);
  end_time_ = end_time;
  end_is_bound_ = end_is_bound;
  detail_.clear();
  started_ = false;
  finished_ = false;
}

void ProgressReporter::update(double sim_time, std::int64_t step) {
  const double now = clock_();
  if (!started_) {
    // The first update sets the origin of the rates; nothing is known yet to print.
    started_ = true;
    start_wall_ = now;
    start_sim_ = sim_time;
    start_step_ = step;
    last_print_ = now;
  }
  last_sim_ = sim_time;
  last_step_ = step;
  const double every = terminal_ ? kTerminalRefresh : interval_;
  if (now - last_print_ >= every) print(sim_time, step, now, false);
}

void ProgressReporter::print(double sim_time, std::int64_t step, double now, bool final) {
  last_print_ = now;
  std::string text = line(sim_time, step, now);
  if (terminal_) {
    // Pad over the previous, possibly longer, live line instead of relying on ANSI codes.
    const std::size_t width = text.size();
    if (width < live_width_) text.append(live_width_ - width, ' ');
    live_width_ = width;
    out_ << '\r' << text;
    if (final) {
      out_ << '\n';
      live_width_ = 0;  // the next line starts afresh
    }
  } else {
    out_ << text << '\n';
  }
  out_.flush();
}

void ProgressReporter::finish() {
  if (finished_) return;
  finished_ = true;
  if (!started_) return;  // no step was taken: nothing to report
  print(last_sim_, last_step_, clock_(), true);
}

}  // namespace granflow
