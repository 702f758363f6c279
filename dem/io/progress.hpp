// Progress: a one-line, carriage-return-refreshed progress report on stderr for long
// DEM stages (packing, consolidation, loading), e.g.
//   [consolidate] 42.0 %  1.23e+05 /s  elapsed 0:00:12  left 0:00:17
// where "/s" counts the caller's units of work (steps, particles, simulated time)
// per second of wall-clock time.
//
// Printed only when stderr is a terminal, `quiet` is false and SSCM_QUIET is unset,
// so logs and CI output stay clean. At most about 4 refreshes per second.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace dem::io {

class Progress {
 public:
  // `total`: the amount of work `done` counts up to (any unit, > 0 for a percentage).
  Progress(std::string stage, double total, bool quiet = false);
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  // Ends an unfinished line so the terminal is not left mid-line (e.g. on an exception).
  ~Progress();

  // Reports `done` units completed. Cheap enough to call every step: the clock is
  // read only every `check_interval_` calls, an interval that adapts so that it is
  // read a few dozen times per second whatever the step rate.
  void update(double done);
  // Prints the final line, ending with a newline. Later calls do nothing.
  void finish();

  // True if a Progress built with this `quiet` would print.
  [[nodiscard]] static bool enabled(bool quiet);

  // The text of one report line (no '\r' or '\n'); exposed for tests.
  [[nodiscard]] static std::string format_line(std::string_view stage, double done, double total,
                                               double elapsed_s);

 private:
  using Clock = std::chrono::steady_clock;

  void print(bool final_line);

  std::string stage_;
  double total_;
  bool enabled_;
  bool finished_ = false;
  bool printed_ = false;
  double done_ = 0.0;
  std::uint32_t calls_until_check_ = 1;
  std::uint32_t check_interval_ = 1;
  std::size_t last_line_length_ = 0;
  Clock::time_point start_;
  Clock::time_point last_check_;
  Clock::time_point last_print_;
};

}  // namespace dem::io
