// SIGINT/SIGTERM only raise a flag (the run loop stops between steps); a second signal while
// the first is pending ends the process the default way.
#include "granflow/core/interrupt.hpp"

#include <gtest/gtest.h>

#include <csignal>

namespace granflow {
namespace {

TEST(Interrupt, SigintSetsTheFlag) {
  install_interrupt_handlers();
  clear_interrupt();
  EXPECT_FALSE(interrupt_requested());
  EXPECT_EQ(interrupt_signal(), 0);
  std::raise(SIGINT);
  EXPECT_TRUE(interrupt_requested());
  EXPECT_EQ(interrupt_signal(), SIGINT);
  EXPECT_STREQ(interrupt_signal_name(), "SIGINT");
  clear_interrupt();
  EXPECT_FALSE(interrupt_requested());
  restore_interrupt_handlers();
}

TEST(Interrupt, SigtermSetsTheFlag) {
  install_interrupt_handlers();
  clear_interrupt();
  std::raise(SIGTERM);
  EXPECT_TRUE(interrupt_requested());
  EXPECT_EQ(interrupt_signal(), SIGTERM);
  EXPECT_STREQ(interrupt_signal_name(), "SIGTERM");
  clear_interrupt();
  restore_interrupt_handlers();
}

TEST(InterruptDeathTest, SecondSignalEndsTheProcess) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        install_interrupt_handlers();
        clear_interrupt();
        std::raise(SIGINT);
        std::raise(SIGINT);
        std::exit(0);  // not reached
      },
      ::testing::KilledBySignal(SIGINT), "");
}

}  // namespace
}  // namespace granflow
