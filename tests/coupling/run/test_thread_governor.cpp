// The thread governor's arithmetic (coupling/run/thread_governor.h): the cores the other processes
// leave free over an interval, from the mask's busy clock ticks less this process's own, and
// the team for them.
#include <gtest/gtest.h>

#include "thread_governor.h"

using lbdem::coupling::ThreadGovernor;

TEST(ThreadGovernor, FreeCoresAreTheMaskLessWhatTheOthersTook) {
  // 2 cores over 100 ticks of one core: a team of 2 beside one busy process gets 2/3 of each
  // core's time, the other process 2/3 of one: 0.67 of a core taken, 1.33 left.
  EXPECT_NEAR(ThreadGovernor::freeCores(2, 200.0, 133.3, 100.0), 1.333, 1e-3);
  // Alone: all the busy time is this process's own.
  EXPECT_DOUBLE_EQ(ThreadGovernor::freeCores(2, 200.0, 200.0, 100.0), 2.0);
  // Tick counters read a moment apart can put the own time above the busy time: nothing taken.
  EXPECT_DOUBLE_EQ(ThreadGovernor::freeCores(2, 150.0, 152.0, 100.0), 2.0);
  // More taken than there is (a counter wrapped or the mask changed): none left, not negative.
  EXPECT_DOUBLE_EQ(ThreadGovernor::freeCores(2, 500.0, 0.0, 100.0), 0.0);
  // No time elapsed: no evidence, the whole mask.
  EXPECT_DOUBLE_EQ(ThreadGovernor::freeCores(4, 10.0, 0.0, 0.0), 4.0);
}

TEST(ThreadGovernor, TeamIsTheFreeCoresRoundedDownWithinItsBounds) {
  EXPECT_EQ(ThreadGovernor::teamFor(1.333, 2), 1);  // one busy process on 2 cores
  EXPECT_EQ(ThreadGovernor::teamFor(1.8, 2), 2);    // a process at a fifth of a core
  EXPECT_EQ(ThreadGovernor::teamFor(0.0, 2), 1);    // at least one thread
  EXPECT_EQ(ThreadGovernor::teamFor(7.9, 4), 4);    // at most the run's team
  EXPECT_EQ(ThreadGovernor::teamFor(2.69, 4), 2);
  EXPECT_EQ(ThreadGovernor::teamFor(2.71, 4), 3);
}

TEST(ThreadGovernor, AnInactiveGovernorKeepsTheTeam) {
  ThreadGovernor fixed(2, false, 0.0);
  fixed.afterStep();
  EXPECT_FALSE(fixed.active());
  EXPECT_EQ(fixed.threads(), 2);
  ThreadGovernor single(1, true, 0.0);  // nothing to shrink
  EXPECT_FALSE(single.active());
}
