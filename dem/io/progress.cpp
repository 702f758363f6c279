// Progress: terminal progress line on stderr; see progress.hpp.
#include "dem/io/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace dem::io {

namespace {

using namespace std::chrono_literals;

constexpr auto print_period = 250ms;  // ~4 refreshes per second
// The clock is read about every 10-40 ms: often enough to honour print_period,
// rarely enough to cost nothing per step.
constexpr auto check_period_min = 10ms;
constexpr auto check_period_max = 40ms;
constexpr std::uint32_t check_interval_max = 1u << 20;

std::string clock_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) {
    return "-:--:--";
  }
  const auto whole = static_cast<long long>(std::llround(seconds));
  return fmt::format("{}:{:02d}:{:02d}", whole / 3600, (whole / 60) % 60, whole % 60);
}

}  // namespace

Progress::Progress(std::string stage, double total, bool quiet)
    : stage_(std::move(stage)),
      total_(total),
      enabled_(enabled(quiet)),
      start_(Clock::now()),
      last_check_(start_),
      last_print_(start_) {}

Progress::~Progress() {
  if (printed_ && !finished_) {
    std::fputc('\n', stderr);
  }
}

bool Progress::enabled(bool quiet) {
  return !quiet && std::getenv("SSCM_QUIET") == nullptr && isatty(STDERR_FILENO) == 1;
}

std::string Progress::format_line(std::string_view stage, double done, double total, double elapsed_s) {
  const double percent = total > 0.0 ? std::clamp(100.0 * done / total, 0.0, 100.0) : 0.0;
  const double rate_per_s = elapsed_s > 0.0 ? done / elapsed_s : 0.0;
  const double left_s = total - done <= 0.0 ? 0.0
                        : rate_per_s > 0.0  ? (total - done) / rate_per_s
                                            : std::nan("");
  return fmt::format("[{}] {:.1f} %  {:.2e} /s  elapsed {}  left {}", stage, percent, rate_per_s,
                     clock_text(elapsed_s), clock_text(left_s));
}

void Progress::update(double done) {
  done_ = done;
  if (!enabled_ || finished_ || --calls_until_check_ != 0) {
    return;
  }
  const auto now = Clock::now();
  // Adapt the stride so the clock is read every check_period_min..max.
  const auto since_check = now - last_check_;
  if (since_check < check_period_min && check_interval_ < check_interval_max) {
    check_interval_ *= 2;
  } else if (since_check > check_period_max && check_interval_ > 1) {
    check_interval_ /= 2;
  }
  calls_until_check_ = check_interval_;
  last_check_ = now;
  if (!printed_ || now - last_print_ >= print_period) {
    last_print_ = now;
    print(false);
  }
}

void Progress::finish() {
  if (finished_) {
    return;
  }
  if (enabled_) {
    print(true);
  }
  finished_ = true;
}

void Progress::print(bool final_line) {
  const double elapsed_s = std::chrono::duration<double>(Clock::now() - start_).count();
  std::string line = format_line(stage_, done_, total_, elapsed_s);
  const std::size_t length = line.size();
  // Blank out what is left of a longer previous line.
  if (length < last_line_length_) {
    line.append(last_line_length_ - length, ' ');
  }
  last_line_length_ = length;
  std::fprintf(stderr, "\r%s%s", line.c_str(), final_line ? "\n" : "");
  std::fflush(stderr);
  printed_ = true;
}

}  // namespace dem::io
