// The progress figures of a run: MLUPS and the ETA count the steps this run took, not the steps
// since step 0, so a run restarted from a checkpoint at step 900 of 1000 that took 100 steps in
// one second of stepping runs at nodes x 100 / 1 s (it printed nodes x 1000 / 1 s, ten times too
// fast), and its ETA is the time left at that rate.
#include <gtest/gtest.h>

#include "progress.h"

using lbdem::coupling::formatDuration;
using lbdem::coupling::Progress;

TEST(Progress, MlupsCountTheStepsSinceTheRunStarted) {
  const double nodes = 2.0e6;
  Progress fresh(nodes, 1000, 0.1, 1.0, false);
  fresh.stepping(0.5);
  EXPECT_DOUBLE_EQ(fresh.mlups(100), nodes * 100 / 0.5 / 1e6);  // 400 MLUPS
  Progress restarted(nodes, 1000, 0.1, 1.0, false, 900);
  restarted.stepping(1.0);
  EXPECT_DOUBLE_EQ(restarted.mlups(1000), nodes * 100 / 1.0 / 1e6);  // 200, not 2000
  EXPECT_EQ(restarted.mlups(900), 0.0);
}

TEST(Progress, EtaIsTheTimeLeftAtTheRateOfTheStepsTaken) {
  // 50 steps since the restart at 900 in 50 s: 1 s a step, 50 steps left to 1000.
  Progress restarted(1.0e6, 1000, 0.1, 1.0, false, 900);
  EXPECT_DOUBLE_EQ(restarted.etaSeconds(950, 50.0), 50.0);
  EXPECT_EQ(formatDuration(restarted.etaSeconds(950, 50.0)), "0:00:50");
  // No step taken yet: unknown.
  EXPECT_EQ(formatDuration(restarted.etaSeconds(900, 3.0)), "?");
  Progress fresh(1.0e6, 1000, 0.1, 1.0, false);
  EXPECT_DOUBLE_EQ(fresh.etaSeconds(250, 25.0), 75.0);
}
