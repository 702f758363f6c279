// The worker governor's decision (dem/core/worker_governor.hpp) on given windows of 0.05 s: a
// worker that gets less than min_share of the wall time in two windows running lacks its core
// and the count drops by one; the drop is undone if the next window runs slower; the full count
// is tried again after first_probe_s, and a probe that does not run faster drops back and
// doubles the wait (capped at max_probe_s).
#include <gtest/gtest.h>

#include "dem/core/worker_governor.hpp"

namespace dem::test {
namespace {

GovernorTuning tuning() {
  GovernorTuning t;
  t.window_s = 0.05;
  t.min_share = 0.75;
  t.low_windows = 2;
  t.keep_ratio = 0.95;
  t.gain_ratio = 1.05;
  t.first_probe_s = 0.5;
  t.max_probe_s = 2.0;
  return t;
}

constexpr double kWindow = 0.05;
// Three runnable threads on two cores: each of ours gets about two thirds of the wall time.
const std::vector<double> kShared{0.034, 0.033}, kOwn{0.050, 0.049}, kOne{0.050};

// Drives `g` at 2 workers into a kept drop at time `now` (two shared windows, then a one-worker
// window faster than the shared ones); returns the time after it.
double drop(WorkerGovernor& g, double now) {
  EXPECT_EQ(g.decide(now, kWindow, 50, kShared), 2);
  EXPECT_EQ(g.decide(now + kWindow, kWindow, 50, kShared), 1);
  EXPECT_EQ(g.decide(now + 2 * kWindow, kWindow, 95, kOne), 1);  // 1900 against 1000 steps/s: kept
  return now + 2 * kWindow;
}

TEST(WorkerGovernor, KeepsEveryWorkerWhileEachHasItsCore) {
  WorkerGovernor g(2, true, tuning());
  EXPECT_EQ(g.decide(0.05, kWindow, 100, kOwn), 2);
  EXPECT_EQ(g.decide(0.10, kWindow, 100, {0.0400, 0.0380}), 2);  // share 0.76: above 0.75
  EXPECT_EQ(g.drops(), 0);
}

TEST(WorkerGovernor, DropsAWorkerThatSharesItsCoreTwoWindowsRunning) {
  WorkerGovernor g(2, true, tuning());
  EXPECT_EQ(g.decide(0.05, kWindow, 50, kShared), 2);  // one short window: a passing stall
  EXPECT_EQ(g.decide(0.10, kWindow, 100, kOwn), 2);
  EXPECT_EQ(g.decide(0.15, kWindow, 50, kShared), 2);
  EXPECT_EQ(g.decide(0.20, kWindow, 50, kShared), 1);
  EXPECT_EQ(g.drops(), 1);
}

TEST(WorkerGovernor, UndoesADropThatRunsSlower) {
  WorkerGovernor g(2, true, tuning());
  g.decide(0.05, kWindow, 80, kShared);
  ASSERT_EQ(g.decide(0.10, kWindow, 80, kShared), 1);
  // One worker: 1200 steps/s against the shared windows' 1600: below 0.95 of it, back to two.
  EXPECT_EQ(g.decide(0.15, kWindow, 60, kOne), 2);
}

TEST(WorkerGovernor, ProbesAgainAfterAnIntervalThatDoublesWhileBusy) {
  WorkerGovernor g(2, true, tuning());
  double now = drop(g, 0.05);
  // One worker: no probe before first_probe_s has passed since the kept drop...
  EXPECT_EQ(g.decide(now + 0.49, kWindow, 95, kOne), 1);
  // ...and a probe once it has.
  now += 0.5;
  ASSERT_EQ(g.decide(now, kWindow, 95, kOne), 2);
  // The probe runs no faster (the core is still held): back to one, the next probe after 1 s.
  ASSERT_EQ(g.decide(now + kWindow, kWindow, 50, kShared), 1);
  now += kWindow;
  EXPECT_EQ(g.decide(now + 0.99, kWindow, 95, kOne), 1);
  ASSERT_EQ(g.decide(now + 1.0, kWindow, 95, kOne), 2);
  // Still busy: 2 s, the cap; a third failure keeps it at the cap.
  now += 1.0 + kWindow;
  ASSERT_EQ(g.decide(now, kWindow, 50, kShared), 1);
  EXPECT_EQ(g.decide(now + 1.99, kWindow, 95, kOne), 1);
  ASSERT_EQ(g.decide(now + 2.0, kWindow, 95, kOne), 2);
  now += 2.0 + kWindow;
  ASSERT_EQ(g.decide(now, kWindow, 50, kShared), 1);
  EXPECT_EQ(g.decide(now + 1.99, kWindow, 95, kOne), 1);
  ASSERT_EQ(g.decide(now + 2.0, kWindow, 95, kOne), 2);
  // The core is free again: the probe runs faster (3600 against 1900 steps/s) and stays.
  now += 2.0 + kWindow;
  EXPECT_EQ(g.decide(now, kWindow, 180, kOwn), 2);
  EXPECT_EQ(g.decide(now + 10.0, kWindow, 180, kOwn), 2);
  // A later drop waits only the first interval again.
  now = drop(g, now + 10.0 + kWindow);
  EXPECT_EQ(g.decide(now + 0.5, kWindow, 95, kOne), 2);
}

TEST(WorkerGovernor, StepsDownOneWorkerAtATime) {
  WorkerGovernor g(4, true, tuning());
  const std::vector<double> one_short{0.05, 0.05, 0.02, 0.05};
  EXPECT_EQ(g.decide(0.05, kWindow, 50, one_short), 4);
  EXPECT_EQ(g.decide(0.10, kWindow, 50, one_short), 3);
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
  t = tuning();
  t.keep_ratio = 1.2;
  EXPECT_THROW(WorkerGovernor(2, true, t), std::invalid_argument);
  EXPECT_THROW(WorkerGovernor(0, true, tuning()), std::invalid_argument);
}

}  // namespace
}  // namespace dem::test
