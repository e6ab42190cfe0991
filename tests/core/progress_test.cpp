// The progress line's format with a fake clock: no test waits or asserts a timing.
#include "granflow/core/progress.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace granflow {
namespace {

struct FakeClock {
  double now = 100.0;
  ProgressReporter::Clock fn() {
    return [this] { return now; };
  }
};

std::size_t count(const std::string& s, char c) {
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), c));
}

TEST(Progress, PlainLinesEveryIntervalWhenNotATerminal) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter p(1.0, 10.0, out, false, clock.fn());
  p.update(0.0, 0);
  clock.now = 105.0;
  p.update(0.05, 50);
  EXPECT_EQ(out.str(), "");  // the interval has not passed
  clock.now = 110.0;
  p.update(0.1, 100);
  // 100 steps in 10 s; 0.1 s simulated in 10 s, 0.9 s left → 90 s.
  EXPECT_EQ(out.str(), "t = 0.1 s / 1 s (10.0%)  step 100  10 steps/s  elapsed 10s  ETA 1m30s\n");
  clock.now = 115.0;
  p.update(0.15, 150);
  EXPECT_EQ(count(out.str(), '\n'), 1u);
  clock.now = 120.0;
  p.update(0.2, 200);
  EXPECT_EQ(count(out.str(), '\n'), 2u);
  EXPECT_EQ(count(out.str(), '\r'), 0u);
}

TEST(Progress, FinishPrintsTheFinalLineOnce) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter p(0.5, 10.0, out, false, clock.fn());
  p.update(0.0, 0);
  clock.now = 104.0;
  p.update(0.5, 2000);
  p.finish();
  p.finish();
  EXPECT_EQ(out.str(),
            "t = 0.5 s / 0.5 s (100.0%)  step 2000  500 steps/s  elapsed 4.0s  ETA 0s\n");
}

TEST(Progress, RatesCountFromTheFirstUpdateSoRestartsAreFair) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter p(2.0, 1.0, out, false, clock.fn());
  p.update(1.0, 5000);  // a restarted run begins half way
  clock.now = 102.0;
  p.update(1.5, 5200);
  EXPECT_EQ(out.str(), "t = 1.5 s / 2 s (75.0%)  step 5200  100 steps/s  elapsed 2.0s  ETA 2.0s\n");
}

TEST(Progress, UnknownEtaBeforeTimeAdvances) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter p(1.0, 1.0, out, false, clock.fn());
  p.update(0.0, 0);
  clock.now = 101.0;
  p.update(0.0, 0);
  EXPECT_NE(out.str().find("ETA ?"), std::string::npos) << out.str();
}

TEST(Progress, TerminalRewritesOneLiveLineAtMostFiveTimesASecond) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter p(1.0, 10.0, out, true, clock.fn());
  p.update(0.0, 0);
  for (int i = 1; i <= 10; ++i) {  // ten updates within one second of fake time
    clock.now = 100.0 + 0.1 * i;
    p.update(0.01 * i, i);
  }
  const std::string live = out.str();
  EXPECT_EQ(count(live, '\n'), 0u);  // a live line is never ended before finish()
  EXPECT_GE(count(live, '\r'), 4u);
  EXPECT_LE(count(live, '\r'), 5u);
  p.finish();
  EXPECT_EQ(out.str().back(), '\n');
  EXPECT_EQ(count(out.str(), '\n'), 1u);
}

TEST(Progress, ShorterLiveLinePadsOverTheLongerOne) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter p(100.0, 10.0, out, true, clock.fn());
  p.update(0.0, 0);
  clock.now = 101.0;
  p.update(1.0, 123456789);  // long steps/s figure
  const std::size_t first = out.str().size();
  clock.now = 3700.0;
  p.update(2.0, 123456790);  // far fewer steps/s: a shorter line
  const std::string second = out.str().substr(first);
  EXPECT_EQ(second.size(), first);  // same width: the old text is blanked out
}

// A preparation in phases (the DEM packing): each phase is labelled, its rates count from its
// own first update, its ETA is an upper bound where the phase may end early and unknown where
// its end is not known, and it ends with its final line when the next phase begins.
TEST(Progress, PhasesAreLabelledWithTheirOwnRatesAndEta) {
  FakeClock clock;
  std::ostringstream out;
  ProgressReporter p(std::nan(""), 10.0, out, false, clock.fn());
  p.begin_phase("packing settle", 1.0, true);
  p.set_detail("v_max 0.5 m/s");
  p.update(0.0, 0);
  clock.now = 110.0;
  p.update(0.1, 1000);
  EXPECT_EQ(out.str(),
            "packing settle: t = 0.1 s / ≤ 1 s (10.0%)  step 1000  100 steps/s  v_max 0.5 m/s  "
            "elapsed 10s  ETA ≤ 1m30s\n");
  clock.now = 112.0;
  p.update(0.12, 1200);
  p.begin_phase("packing compress", std::nan(""));  // ends settle with its final line
  EXPECT_EQ(count(out.str(), '\n'), 2u);
  p.update(0.0, 0);
  clock.now = 122.0;
  p.update(0.05, 400);
  const std::string last = out.str().substr(out.str().rfind('\n', out.str().size() - 2) + 1);
  EXPECT_EQ(last, "packing compress: t = 0.05 s  step 400  40 steps/s  elapsed 10s  ETA ?\n");
  p.begin_phase("packing trim", 0.0);
  p.set_detail("N 6600");
  p.update(0.0, 0);
  p.finish();
  EXPECT_NE(out.str().find("packing trim: N 6600\n"), std::string::npos) << out.str();
}

TEST(Progress, DurationFormat) {
  EXPECT_EQ(format_duration(0.42), "0.4s");
  EXPECT_EQ(format_duration(12.4), "12s");
  EXPECT_EQ(format_duration(185.0), "3m05s");
  EXPECT_EQ(format_duration(3720.0), "1h02m");
  EXPECT_EQ(format_duration(-1.0), "?");
}

}  // namespace
}  // namespace granflow
