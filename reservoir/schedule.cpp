#include "reservoir/schedule.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "dem/io/csv.hpp"

namespace sscm::reservoir {
namespace {

namespace chr = std::chrono;

// The civil date of a day count (proleptic Gregorian, as std::chrono's calendar).
chr::year_month_day civil(std::int64_t days) { return chr::year_month_day{chr::sys_days{chr::days{days}}}; }

// The breakpoints of a plan in (start, end]: measurement and output dates inside, and the end.
std::vector<std::int64_t> breakpoints(const PressureHistory& h, std::int64_t start_day, std::int64_t end_day,
                                      const std::vector<std::int64_t>& output_days) {
  std::vector<std::int64_t> breaks;
  for (const auto d : h.days())
    if (d > start_day && d < end_day) breaks.push_back(d);
  for (const auto d : output_days)
    if (d > start_day && d < end_day) breaks.push_back(d);
  breaks.push_back(end_day);
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
  return breaks;
}

// Steps of one interval of `days` with |dp| of pressure change: ceil(|dp| / max_step) and
// ceil(days / max_step_days), at least 1, as a double (a tiny max_step gives more than any
// integer holds).
double interval_steps(double dp_Pa, double max_step_Pa, double days, double max_step_days) {
  return std::max({1.0, std::ceil(std::abs(dp_Pa) / max_step_Pa), std::ceil(days / max_step_days)});
}

void check_arguments(double max_step_Pa, double max_step_days, std::int64_t start_day, std::int64_t end_day) {
  if (!(max_step_Pa > 0.0)) throw std::invalid_argument("plan_steps: max_step must be > 0");
  if (!(max_step_days > 0.0)) throw std::invalid_argument("plan_steps: max_step_days must be > 0");
  if (!(start_day < end_day)) throw std::invalid_argument("plan_steps: start must be before end");
}

// The plan's length as a double, the pressure change summed over its intervals, and the steps
// max_step_days alone gives them.
struct PlanSize {
  double steps = 0.0, total_dp_Pa = 0.0, day_steps = 0.0;
  std::size_t intervals = 0;
};
PlanSize plan_size(const PressureHistory& h, std::int64_t start_day, std::int64_t end_day, double max_step_Pa,
                   const std::vector<std::int64_t>& output_days, double max_step_days) {
  PlanSize size;
  double p0 = h.pressure_Pa(static_cast<double>(start_day));
  std::int64_t d0 = start_day;
  for (const auto b : breakpoints(h, start_day, end_day, output_days)) {
    const double p1 = h.pressure_Pa(static_cast<double>(b));
    size.steps += interval_steps(p1 - p0, max_step_Pa, static_cast<double>(b - d0), max_step_days);
    size.total_dp_Pa += std::abs(p1 - p0);
    size.day_steps += interval_steps(0.0, max_step_Pa, static_cast<double>(b - d0), max_step_days);
    ++size.intervals;
    p0 = p1;
    d0 = b;
  }
  return size;
}

std::int64_t saturated(double steps) {
  return steps >= 9.2e18 ? std::numeric_limits<std::int64_t>::max() : static_cast<std::int64_t>(steps);
}

// A max_step (Pa, rounded up to 3 significant digits) with at most `limit` steps: each interval
// takes at most |dp_k| / m + 1 steps, so m = total |dp| / (limit - intervals) is enough.
double least_max_step(const PlanSize& size, std::int64_t limit) {
  const double room = static_cast<double>(limit) - static_cast<double>(size.intervals);
  if (room <= 0.0) return std::numeric_limits<double>::infinity();
  const double m = size.total_dp_Pa / room;
  const double unit = std::pow(10.0, std::floor(std::log10(m)) - 2.0);
  return std::ceil(m / unit) * unit;
}

}  // namespace

std::int64_t parse_date(std::string_view text) {
  auto bad = [&] { return std::invalid_argument(fmt::format("'{}' is not a date yyyy-mm-dd", text)); };
  if (text.size() != 10 || text[4] != '-' || text[7] != '-') throw bad();
  int y = 0, m = 0, d = 0;
  auto num = [&](std::size_t at, std::size_t len, int& out) {
    const auto r = std::from_chars(text.data() + at, text.data() + at + len, out);
    if (r.ec != std::errc() || r.ptr != text.data() + at + len) throw bad();
  };
  num(0, 4, y);
  num(5, 2, m);
  num(8, 2, d);
  const chr::year_month_day date{chr::year{y}, chr::month{static_cast<unsigned>(m)},
                                 chr::day{static_cast<unsigned>(d)}};
  if (!date.ok()) throw bad();  // month 13, April 31st, February 29th of a common year, ...
  return chr::sys_days{date}.time_since_epoch().count();
}

std::string format_date(std::int64_t days) {
  const chr::year_month_day date = civil(days);
  return fmt::format("{:04d}-{:02d}-{:02d}", static_cast<int>(date.year()),
                     static_cast<unsigned>(date.month()), static_cast<unsigned>(date.day()));
}

double decimal_year(double days) {
  const chr::year y = civil(static_cast<std::int64_t>(std::floor(days))).year();
  const double jan1 = static_cast<double>(chr::sys_days{y / chr::January / 1}.time_since_epoch().count());
  return static_cast<double>(static_cast<int>(y)) + (days - jan1) / (y.is_leap() ? 366.0 : 365.0);
}

PressureHistory::PressureHistory(std::vector<std::int64_t> days, std::vector<double> pressures_Pa,
                                 std::string source)
    : days_(std::move(days)), pressures_Pa_(std::move(pressures_Pa)), source_(std::move(source)) {
  if (days_.size() != pressures_Pa_.size() || days_.size() < 2)
    throw std::invalid_argument(source_ + ": a pressure history needs at least two dated pressures");
  for (std::size_t i = 1; i < days_.size(); ++i)
    if (days_[i] <= days_[i - 1])
      throw std::invalid_argument(fmt::format("{}: dates must increase strictly; {} follows {}", source_,
                                              format_date(days_[i]), format_date(days_[i - 1])));
}

PressureHistory PressureHistory::read(const std::filesystem::path& path) {
  const dem::io::CsvTable t = dem::io::read_csv(path);
  const int dc = t.column("date"), pc = t.column("pressure_bar");
  if (dc < 0 || pc < 0)
    throw std::runtime_error(fmt::format("{}: needs the columns date and pressure_bar", path.string()));
  std::vector<std::int64_t> days;
  std::vector<double> p;
  for (const auto& row : t.rows) {
    std::int64_t day;
    try {
      day = parse_date(row.fields[dc]);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(fmt::format("{}: line {}: date: {}", path.string(), row.line, e.what()));
    }
    double bar = 0.0;
    const auto& f = row.fields[pc];
    const auto r = std::from_chars(f.data(), f.data() + f.size(), bar);
    if (r.ec != std::errc() || r.ptr != f.data() + f.size() || !std::isfinite(bar) || bar < 0.0)
      throw std::runtime_error(fmt::format("{}: line {}: pressure_bar: must be a number >= 0; got '{}'",
                                           path.string(), row.line, f));
    if (!days.empty() && day <= days.back())
      throw std::runtime_error(fmt::format("{}: line {}: dates must increase strictly; {} follows {}",
                                           path.string(), row.line, format_date(day),
                                           format_date(days.back())));
    days.push_back(day);
    p.push_back(bar * 1e5);
  }
  if (days.size() < 2)
    throw std::runtime_error(fmt::format("{}: fewer than two dated pressures", path.string()));
  return PressureHistory(std::move(days), std::move(p), path.string());
}

double PressureHistory::pressure_Pa(double day) const {
  if (!(day >= static_cast<double>(days_.front()) && day <= static_cast<double>(days_.back())))
    throw std::out_of_range(fmt::format("{}: no pressure at day {} (history covers {} to {})", source_, day,
                                        format_date(days_.front()), format_date(days_.back())));
  const auto it =
      std::upper_bound(days_.begin(), days_.end(), day, [](double x, std::int64_t d) { return x < d; });
  if (it == days_.end()) return pressures_Pa_.back();
  const std::size_t i = static_cast<std::size_t>(it - days_.begin());  // days_[i-1] <= day < days_[i]
  const double d0 = static_cast<double>(days_[i - 1]), d1 = static_cast<double>(days_[i]);
  const double w = (day - d0) / (d1 - d0);
  return pressures_Pa_[i - 1] + w * (pressures_Pa_[i] - pressures_Pa_[i - 1]);
}

std::int64_t planned_step_count(const PressureHistory& h, std::int64_t start_day, std::int64_t end_day,
                                double max_step_Pa, const std::vector<std::int64_t>& output_days,
                                double max_step_days) {
  check_arguments(max_step_Pa, max_step_days, start_day, end_day);
  return saturated(plan_size(h, start_day, end_day, max_step_Pa, output_days, max_step_days).steps);
}

std::vector<PlannedStep> plan_steps(const PressureHistory& h, std::int64_t start_day, std::int64_t end_day,
                                    double max_step_Pa, const std::vector<std::int64_t>& output_days,
                                    double max_step_days) {
  check_arguments(max_step_Pa, max_step_days, start_day, end_day);
  const PlanSize size = plan_size(h, start_day, end_day, max_step_Pa, output_days, max_step_days);
  if (size.day_steps > static_cast<double>(kMaxPlannedSteps)) {
    // Each interval takes at most days / m + 1 steps: m = total days / (limit - intervals), rounded
    // up to 3 significant digits, fits.
    const double room = static_cast<double>(kMaxPlannedSteps) - static_cast<double>(size.intervals);
    const double m = static_cast<double>(end_day - start_day) / room;
    const double unit = std::pow(10.0, std::floor(std::log10(m)) - 2.0);
    throw TooManySteps(fmt::format("max_step_days {:g} plans {} steps from {} to {}, more than {}; a "
                                   "max_step_days of at least {:g} keeps it within that",
                                   max_step_days, saturated(size.day_steps), format_date(start_day),
                                   format_date(end_day), kMaxPlannedSteps, std::ceil(m / unit) * unit),
                       saturated(size.steps), std::numeric_limits<double>::infinity(), true);
  }
  if (size.steps > static_cast<double>(kMaxPlannedSteps)) {
    const double least = least_max_step(size, kMaxPlannedSteps);
    const std::string remedy =
        std::isfinite(least)
            ? fmt::format("a max_step of at least {:g} bar keeps it within that", least * 1e-5)
            : fmt::format("the history and output dates alone give {} breakpoints", size.intervals);
    throw TooManySteps(fmt::format("max_step {:g} bar plans {} steps from {} to {}, more than {}; {}",
                                   max_step_Pa * 1e-5, saturated(size.steps), format_date(start_day),
                                   format_date(end_day), kMaxPlannedSteps, remedy),
                       saturated(size.steps), least);
  }
  const std::vector<std::int64_t> breaks = breakpoints(h, start_day, end_day, output_days);
  std::vector<PlannedStep> steps;
  double day0 = static_cast<double>(start_day);
  double p0 = h.pressure_Pa(day0);
  for (const auto b : breaks) {
    const double day1 = static_cast<double>(b);
    const double p1 = h.pressure_Pa(day1);
    const auto n =
        static_cast<std::int64_t>(interval_steps(p1 - p0, max_step_Pa, day1 - day0, max_step_days));
    for (std::int64_t k = 1; k <= n; ++k) {
      PlannedStep s;
      s.day = k == n ? day1 : day0 + (day1 - day0) * static_cast<double>(k) / static_cast<double>(n);
      s.pressure_Pa = k == n ? p1 : h.pressure_Pa(s.day);
      steps.push_back(s);
    }
    steps.back().output =
        std::find(output_days.begin(), output_days.end(), b) != output_days.end() || b == end_day;
    day0 = day1;
    p0 = p1;
  }
  return steps;
}

}  // namespace sscm::reservoir
