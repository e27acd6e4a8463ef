// The progress line's ETA: per stage, what is left times that stage's median wall time.
#include "engine/run/progress.hpp"

#include <gtest/gtest.h>

namespace dpiflow::run {
namespace {

TEST(Progress, EtaWeighsWhatIsLeftByItsOwnStage) {
  // A resumed campaign: quick tasks finished first, slow ones are left. The ETA must not price the slow ones
  // at the quick ones' median (the old rule: 2 s x 10 left / 2 jobs = 10 s).
  Progress p(ProgressMode::Quiet, 2);
  for (int k = 0; k < 12; ++k) p.expect("impact");
  for (int k = 0; k < 4; ++k) p.expect("surface");
  p.prior("impact", 100.0);  // earlier attempts in the store
  for (int k = 0; k < 4; ++k) {
    p.task_wall("surface", 2.0);
    p.settled("surface");
  }
  ProgressCounts c;
  c.total = 16;
  c.done = 4;
  EXPECT_EQ(p.eta(c), "ETA 10m00s");  // 12 x 100 s / 2 jobs
  // once the run has finished tasks of the stage, their median replaces the prior
  p.task_wall("impact", 60.0);
  p.settled("impact");
  p.task_wall("impact", 80.0);
  p.settled("impact");
  p.task_wall("impact", 70.0);
  p.settled("impact");
  c.done = 7;
  EXPECT_EQ(p.eta(c), "ETA 5m15s");  // 9 x 70 s / 2
}

TEST(Progress, EtaOfAStageWithoutPriorUsesTheRunsMedianOrSaysNothing) {
  Progress p(ProgressMode::Quiet, 1);
  p.expect("a");
  p.expect("b");
  ProgressCounts c;
  c.total = 2;
  EXPECT_EQ(p.eta(c), "");  // nothing finished, no prior: unknown, not "0 ms"
  p.task_wall("a", 3.0);
  p.settled("a");
  c.done = 1;
  EXPECT_EQ(p.eta(c), "ETA 3.0 s");  // b priced at the run's median
  p.settled("b");                    // b failed or was skipped: nothing left
  c.failed = 1;
  EXPECT_EQ(p.eta(c), "");
}

TEST(Progress, WithoutStagesTheEtaIsTheMedianTimesWhatIsLeft) {
  Progress p(ProgressMode::Quiet, 2);
  ProgressCounts c;
  c.total = 10;
  c.done = 2;
  p.task_wall("x", 4.0);
  p.settled("x");  // settled without expect: no per-stage accounting
  p.task_wall("x", 6.0);
  EXPECT_EQ(p.eta(c), "ETA 24.0 s");  // median 6 s (upper of two) x 8 left / 2 jobs
}

}  // namespace
}  // namespace dpiflow::run
