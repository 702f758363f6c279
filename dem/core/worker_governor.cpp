#include "dem/core/worker_governor.hpp"

#include <algorithm>
#include <ctime>
#include <stdexcept>

namespace dem {

WorkerGovernor::WorkerGovernor(int slices, bool adapt, GovernorTuning tuning)
    : slices_(slices), adapt_(adapt), tuning_(tuning), workers_(slices) {
  if (slices < 1) throw std::invalid_argument("WorkerGovernor: slices must be >= 1");
  if (!(tuning.window_s > 0.0) || !(tuning.min_share > 0.0 && tuning.min_share < 1.0) ||
      tuning.low_windows < 1 || !(tuning.keep_ratio > 0.0 && tuning.keep_ratio <= 1.0) ||
      !(tuning.gain_ratio >= 1.0) || !(tuning.first_probe_s > 0.0) ||
      !(tuning.max_probe_s >= tuning.first_probe_s))
    throw std::invalid_argument(
        "WorkerGovernor: window_s > 0, min_share in (0, 1), low_windows >= 1, keep_ratio in (0, 1], "
        "gain_ratio >= 1, 0 < first_probe_s <= max_probe_s");
  cpu_start_.assign(slices_, 0.0);
  cpu_now_.assign(slices_, 0.0);
  thread_start_.assign(slices_, std::thread::id{});
  thread_now_.assign(slices_, std::thread::id{});
  probe_interval_s_ = tuning_.first_probe_s;
}

void WorkerGovernor::pin(int workers) {
  workers_ = std::clamp(workers, 1, slices_);
  adapt_ = false;
  have_start_ = sampling_ = false;
}

double WorkerGovernor::wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double WorkerGovernor::thread_cpu_seconds() {
  timespec ts{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return 0.0;
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool WorkerGovernor::sample_due() {
  if (slices_ == 1 || !adapt_) return false;
  ++regions_;
  const double now = wall_seconds();
  sampling_ = !have_start_ || now - window_start_s_ >= tuning_.window_s;
  return sampling_;
}

void WorkerGovernor::record(int worker, int team) {
  if (worker < 0 || worker >= slices_) return;
  cpu_now_[worker] = thread_cpu_seconds();
  thread_now_[worker] = std::this_thread::get_id();
  if (worker == 0) team_ = team;
}

void WorkerGovernor::restart_window() {
  window_start_s_ = wall_seconds();
  cpu_start_ = cpu_now_;
  thread_start_ = thread_now_;
  regions_at_start_ = regions_;
  have_start_ = true;
}

void WorkerGovernor::observe() {
  if (!sampling_) return;
  sampling_ = false;
  const int team = std::min(team_, slices_);
  // A window is measured only on the same team, thread for thread: CPU clocks are per thread.
  bool same = have_start_ && team == workers_;
  for (int w = 0; same && w < team; ++w) same = thread_now_[w] == thread_start_[w];
  if (!same) {
    restart_window();
    return;
  }
  const double now = wall_seconds();
  std::vector<double> cpu(team);
  for (int w = 0; w < team; ++w) cpu[w] = cpu_now_[w] - cpu_start_[w];
  const int before = workers_;
  if (decide(now, now - window_start_s_, regions_ - regions_at_start_, cpu) != before) {
    have_start_ = false;  // the next region has another team: its first sample starts the window
  } else {
    restart_window();
  }
}

int WorkerGovernor::decide(double now_s, double wall_s, std::int64_t steps,
                           const std::vector<double>& cpu_s) {
  const double rate = wall_s > 0.0 ? static_cast<double>(steps) / wall_s : 0.0;  // steps / s
  if (trial_ != Trial::none) {
    // The first window after a change is measured against the window before it.
    const Trial trial = trial_;
    trial_ = Trial::none;
    last_change_s_ = now_s;
    if (trial == Trial::down) {
      if (rate < tuning_.keep_ratio * rate_before_) {
        // Fewer threads ran slower: the low share was a passing stall, not a held core.
        probe_interval_s_ = tuning_.first_probe_s;
        return ++workers_;
      }
      return workers_;
    }
    if (rate > tuning_.gain_ratio * rate_before_) {  // the probe ran faster: the core is free
      probe_interval_s_ = tuning_.first_probe_s;
      return workers_;
    }
    probe_interval_s_ = std::min(2.0 * probe_interval_s_, tuning_.max_probe_s);
    return --workers_;
  }
  if (workers_ > 1 && wall_s > 0.0 && !cpu_s.empty()) {
    const double least = *std::min_element(cpu_s.begin(), cpu_s.end()) / wall_s;
    low_windows_ = least < tuning_.min_share ? low_windows_ + 1 : 0;
    if (low_windows_ >= tuning_.low_windows) {
      low_windows_ = 0;
      rate_before_ = rate;
      trial_ = Trial::down;
      ++drops_;
      return --workers_;
    }
  }
  if (workers_ < slices_ && now_s - last_change_s_ >= probe_interval_s_) {
    rate_before_ = rate;
    trial_ = Trial::up;
    return ++workers_;
  }
  return workers_;
}

}  // namespace dem
