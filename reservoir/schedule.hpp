// The depletion schedule of a column run: the reservoir pressure history (a CSV of dates and
// pressures at a reference depth, linear in time between measurements) and the plan of steps
// the column solver takes through it.
//
// Dates are civil dates (yyyy-mm-dd, proleptic Gregorian: std::chrono's calendar) counted in days
// from 1970-01-01 (std::chrono::sys_days); time in the solver is seconds from the run's start
// date (one day = 86400 s). Pressures are in bar in files and Pa inside.
//
// The plan: every measurement date and every requested output date inside (start, end] is a
// breakpoint; between two breakpoints the pressure is linear in time, and the interval is cut
// into n equal-time steps, n = ceil(|dp| / max_step), so that no step changes the pressure by
// more than max_step and every breakpoint is landed on exactly. A plan is at most
// kMaxPlannedSteps steps long, so that every run ends in a bounded number of steps: a smaller
// max_step is refused before any step is made, with the count it would give.
#pragma once
#include <cstdint>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sscm::reservoir {

/// Days from 1970-01-01 of a yyyy-mm-dd date; throws std::invalid_argument naming the text.
std::int64_t parse_date(std::string_view text);
/// yyyy-mm-dd of a day count.
std::string format_date(std::int64_t days);
/// Decimal year of a day count (for plots): year + (day of year) / (days in year).
double decimal_year(double days);

class PressureHistory {
 public:
  /// Reads a CSV with columns `date` (yyyy-mm-dd) and `pressure_bar` (others ignored; '#'
  /// comment lines allowed). Throws std::runtime_error "<file>: line L: ..." for a bad date or
  /// pressure, dates not strictly increasing, or fewer than two rows.
  static PressureHistory read(const std::filesystem::path& path);
  PressureHistory(std::vector<std::int64_t> days, std::vector<double> pressures_Pa, std::string source);

  /// Pressure at a (fractional) day, linear between measurements; throws std::out_of_range
  /// outside [first_day, last_day].
  double pressure_Pa(double day) const;
  std::int64_t first_day() const { return days_.front(); }
  std::int64_t last_day() const { return days_.back(); }
  const std::vector<std::int64_t>& days() const { return days_; }
  const std::string& source() const { return source_; }

 private:
  std::vector<std::int64_t> days_;
  std::vector<double> pressures_Pa_;
  std::string source_;
};

struct PlannedStep {
  double day = 0.0;          // end of the step (days from 1970-01-01)
  double pressure_Pa = 0.0;  // reservoir pressure at the reference depth there
  bool output = false;       // a requested output date
};

/// The longest plan a run takes (each planned step may be cut up to max_cuts times on top).
inline constexpr std::int64_t kMaxPlannedSteps = 100000;

/// What plan_steps throws for a plan longer than kMaxPlannedSteps; the message gives the count,
/// the dates and the smallest max_step that keeps the plan within the limit.
struct TooManySteps : std::invalid_argument {
  TooManySteps(const std::string& message, std::int64_t count, double least_max_step_Pa, bool by_days = false)
      : std::invalid_argument(message),
        steps(count),
        least_max_step_Pa(least_max_step_Pa),
        by_days(by_days) {}
  std::int64_t steps;        // the plan's length (saturated at INT64_MAX)
  double least_max_step_Pa;  // a max_step that gives at most kMaxPlannedSteps (+inf: none does)
  bool by_days;              // max_step_days alone plans more than kMaxPlannedSteps (the message
                             // then names a max_step_days that fits; least_max_step_Pa is +inf)
};

/// The number of steps plan_steps gives for these arguments, counted without making them
/// (saturated at INT64_MAX, so any max_step_Pa > 0 has an answer).
std::int64_t planned_step_count(const PressureHistory& h, std::int64_t start_day, std::int64_t end_day,
                                double max_step_Pa, const std::vector<std::int64_t>& output_days,
                                double max_step_days = std::numeric_limits<double>::infinity());

/// The steps from start_day to end_day (both inside the history; start < end) with at most
/// max_step_Pa (> 0) of pressure change and max_step_days (> 0; infinity: no limit) each,
/// landing on every measurement and output date (an interval's steps share it equally in time).
/// Throws TooManySteps, before making any, when that is more than kMaxPlannedSteps steps.
std::vector<PlannedStep> plan_steps(const PressureHistory& h, std::int64_t start_day, std::int64_t end_day,
                                    double max_step_Pa, const std::vector<std::int64_t>& output_days,
                                    double max_step_days = std::numeric_limits<double>::infinity());

}  // namespace sscm::reservoir
