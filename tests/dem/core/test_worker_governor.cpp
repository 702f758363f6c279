// The worker governor's decision (dem/core/worker_governor.hpp) on given windows: a worker that
// gets less than min_share of a window's wall time lacks its core and the count drops by one; the
// full count is tried again after first_probe_s; a probe that finds the machine still busy doubles
// the wait (capped at max_probe_s); one that finds every worker on its core keeps the count.
#include <gtest/gtest.h>

#include "dem/core/worker_governor.hpp"

namespace dem::test {
namespace {

GovernorTuning tuning() {
  GovernorTuning t;
  t.window_s = 0.05;
  t.min_share = 0.75;
  t.first_probe_s = 0.5;
  t.max_probe_s = 2.0;
  return t;
}

TEST(WorkerGovernor, KeepsEveryWorkerWhileEachHasItsCore) {
  WorkerGovernor g(2, true, tuning());
  EXPECT_EQ(g.decide(0.05, 0.05, {0.0500, 0.0490}), 2);
  EXPECT_EQ(g.decide(0.10, 0.05, {0.0400, 0.0380}), 2);  // share 0.76: above 0.75
  EXPECT_EQ(g.drops(), 0);
}

TEST(WorkerGovernor, DropsAWorkerThatSharesItsCore) {
  WorkerGovernor g(2, true, tuning());
  // Three runnable threads on two cores: each of ours gets about two thirds of the wall time.
  EXPECT_EQ(g.decide(0.05, 0.05, {0.034, 0.033}), 1);
  EXPECT_EQ(g.drops(), 1);
}

TEST(WorkerGovernor, ProbesAgainAfterAnIntervalThatDoublesWhileBusy) {
  WorkerGovernor g(2, true, tuning());
  double now = 0.05;
  ASSERT_EQ(g.decide(now, 0.05, {0.03, 0.05}), 1);  // drop at t = 0.05
  // One worker: no probe before first_probe_s has passed...
  EXPECT_EQ(g.decide(0.50, 0.05, {0.05}), 1);
  // ...and a probe once it has.
  now = 0.55;
  ASSERT_EQ(g.decide(now, 0.05, {0.05}), 2);
  // The probe finds the core still held: back to one, and the next probe waits 2 x 0.5 s.
  ASSERT_EQ(g.decide(now + 0.05, 0.05, {0.05, 0.02}), 1);
  EXPECT_EQ(g.decide(now + 0.05 + 0.99, 0.05, {0.05}), 1);
  ASSERT_EQ(g.decide(now + 0.05 + 1.0, 0.05, {0.05}), 2);
  // Still busy: the wait doubles again to 2 s, the cap; a third failure keeps it at the cap.
  now += 1.1;
  ASSERT_EQ(g.decide(now, 0.05, {0.05, 0.01}), 1);
  EXPECT_EQ(g.decide(now + 1.99, 0.05, {0.05}), 1);
  ASSERT_EQ(g.decide(now + 2.0, 0.05, {0.05}), 2);
  now += 2.05;
  ASSERT_EQ(g.decide(now, 0.05, {0.05, 0.01}), 1);
  EXPECT_EQ(g.decide(now + 1.99, 0.05, {0.05}), 1);
  ASSERT_EQ(g.decide(now + 2.0, 0.05, {0.05}), 2);
  // The core is free again: the probe passes and the count stays.
  now += 2.05;
  EXPECT_EQ(g.decide(now, 0.05, {0.05, 0.049}), 2);
  EXPECT_EQ(g.decide(now + 10.0, 0.05, {0.05, 0.049}), 2);
  // A later drop waits only the first interval again.
  now += 10.05;
  ASSERT_EQ(g.decide(now, 0.05, {0.05, 0.02}), 1);
  EXPECT_EQ(g.decide(now + 0.5, 0.05, {0.05}), 2);
}

TEST(WorkerGovernor, StepsDownOneWorkerAtATime) {
  WorkerGovernor g(4, true, tuning());
  EXPECT_EQ(g.decide(0.05, 0.05, {0.05, 0.05, 0.02, 0.05}), 3);
}

TEST(WorkerGovernor, OneSliceOrNoAdaptationNeverSamples) {
  WorkerGovernor one(1, true, tuning());
  EXPECT_FALSE(one.sample_due());
  WorkerGovernor fixed(2, false, tuning());
  EXPECT_FALSE(fixed.sample_due());
  EXPECT_EQ(fixed.workers(), 2);
  WorkerGovernor pinned(3, true, tuning());
  pinned.pin(7);
  EXPECT_EQ(pinned.workers(), 3);
  EXPECT_FALSE(pinned.sample_due());
}

TEST(WorkerGovernor, RefusesBadTuning) {
  GovernorTuning t = tuning();
  t.min_share = 1.5;
  EXPECT_THROW(WorkerGovernor(2, true, t), std::invalid_argument);
  EXPECT_THROW(WorkerGovernor(0, true, tuning()), std::invalid_argument);
}

}  // namespace
}  // namespace dem::test
