// How many OS threads run an engine's force slices. The engine's `threads` setting fixes the
// slices its force sums are split into and added in (so it fixes the results, bitwise); the
// governor only chooses how many threads execute them. A barrier-bound step loses half its speed
// when one of its threads shares a core with another process (each barrier waits for the thread
// that is off its core). The governor measures windows of wall time: each worker's CPU time and
// the steps taken.
//   - A worker with less than `min_share` of the wall time in `low_windows` windows running
//     lacks its core: one worker fewer. If the next window runs slower than `keep_ratio` of the
//     last (the stall passed: a hypervisor's steal, a short job), the worker comes back.
//   - After a drop kept, the worker is tried again after `first_probe_s`. A probe that runs
//     faster than `gain_ratio` of the window before it stays; otherwise the count drops again
//     and the wait doubles, up to `max_probe_s`.
//
// Call sequence, from the thread that steps the engine: each step, sample_due(); when it says
// so, the parallel region's workers call record(worker, team) at its start, and observe() follows
// the region. The decision itself (decide) is a function of the window's wall time, steps and
// the workers' CPU times only, so it is tested without a loaded machine.
#pragma once
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

namespace dem {

struct GovernorTuning {
  double window_s = 0.02;      // s of wall time per measurement window
  double min_share = 0.75;     // a worker with less CPU time / wall time than this lacks a core
  int low_windows = 2;         // windows in a row with a worker below min_share before a drop
  double keep_ratio = 0.95;    // a drop is kept unless the next window's rate is below this share
  double gain_ratio = 1.05;    // a probe stays if its rate is above this multiple of the one before
  double first_probe_s = 1.0;  // s after a drop before the full count is tried again
  double max_probe_s = 16.0;   // s, cap of the doubling probe interval
};

class WorkerGovernor {
 public:
  /// `slices` >= 1 (the engine's threads); `adapt` false keeps the worker count at `slices`.
  explicit WorkerGovernor(int slices = 1, bool adapt = true, GovernorTuning tuning = {});

  /// Fixes the worker count at `workers` (clamped to [1, slices]) and stops adapting.
  void pin(int workers);

  int slices() const { return slices_; }
  int workers() const { return workers_; }
  bool adapts() const { return adapt_; }

  /// Whether this step's parallel region should record the workers' CPU clocks (cheap: one read
  /// of a steady clock, and nothing at all with one slice or without adaptation).
  bool sample_due();
  /// From inside the region, by worker `worker` of a team of `team` threads.
  void record(int worker, int team);
  /// After a region that recorded: closes the window if one has elapsed, and decides.
  void observe();

  /// The decision on one completed window: `wall_s` its length (s), `steps` the steps (force
  /// evaluations) in it, `cpu_s` each worker's CPU time in it (s; one entry per worker of the
  /// current count), `now_s` the wall clock at its end (s, any origin). Sets and returns the
  /// worker count for the next window.
  int decide(double now_s, double wall_s, std::int64_t steps, const std::vector<double>& cpu_s);

  /// Steps stepped (observed) with fewer workers than slices, and the drops taken.
  std::int64_t steps_below_slices() const { return steps_below_; }
  std::int64_t drops() const { return drops_; }
  void count_step() {
    if (workers_ < slices_) ++steps_below_;
  }

 private:
  static double wall_seconds();
  static double thread_cpu_seconds();
  void restart_window();

  int slices_ = 1;
  bool adapt_ = true;
  GovernorTuning tuning_;
  int workers_ = 1;

  // the current window: its start, and each worker's CPU clock and thread then and now
  bool have_start_ = false;
  bool sampling_ = false;
  double window_start_s_ = 0.0;
  int team_ = 0;
  std::vector<double> cpu_start_, cpu_now_;
  std::vector<std::thread::id> thread_start_, thread_now_;

  std::int64_t regions_ = 0, regions_at_start_ = 0;  // force evaluations seen, and at the window's start

  // a change on trial: its first window is measured against rate_before_ (steps / s)
  enum class Trial { none, down, up };
  Trial trial_ = Trial::none;
  double rate_before_ = 0.0;
  int low_windows_ = 0;
  double last_change_s_ = 0.0;
  double probe_interval_s_ = 0.0;

  std::int64_t steps_below_ = 0, drops_ = 0;
};

}  // namespace dem
