// The calendar of the depletion schedule (reservoir/schedule.hpp) against an independent count:
// every day from 1600-01-01 to 2400-12-31 walked one by one with the Gregorian rule (a leap year
// is divisible by 4, except centuries not divisible by 400: 1700, 1800, 1900, 2100 are common,
// 1600, 2000, 2400 leap), numbered from 1970-01-01 = 0. parse_date and format_date must give that
// number and its text back for every day; decimal_year is exactly the year on January 1st and
// the year + 1/2 half a year later (182.5 of 365 days, 183 of 366).
//
// The plan's length: a history with breakpoints of pressure changes dp_k takes
// sum_k max(1, ceil(|dp_k| / max_step)) steps; planned_step_count gives that without making
// them (for any max_step > 0), and plan_steps refuses a plan of more than kMaxPlannedSteps with
// the count and a max_step that fits, which it then accepts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "reservoir/schedule.hpp"

namespace sscm::reservoir {
namespace {

bool leap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }
int days_in_month(int y, int m) {
  static constexpr int days[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return days[m - 1] + (m == 2 && leap(y) ? 1 : 0);
}
std::string text(int y, int m, int d) {
  char s[40];
  std::snprintf(s, sizeof s, "%04d-%02d-%02d", y, m, d);
  return s;
}

TEST(Schedule, DayNumbersFollowTheGregorianCalendarFrom1600To2400) {
  std::int64_t day = 0;  // 1600-01-01 is day minus the days of 1600..1969
  for (int y = 1600; y < 1970; ++y) day -= leap(y) ? 366 : 365;
  int wrong = 0;
  for (int y = 1600; y <= 2400; ++y) {
    EXPECT_EQ(decimal_year(static_cast<double>(day)), static_cast<double>(y)) << y;
    EXPECT_EQ(decimal_year(static_cast<double>(day) + (leap(y) ? 183.0 : 182.5)), y + 0.5) << y;
    for (int m = 1; m <= 12; ++m)
      for (int d = 1; d <= days_in_month(y, m); ++d, ++day) {
        const std::string t = text(y, m, d);
        if (parse_date(t) != day || format_date(day) != t) {
          if (++wrong <= 5) ADD_FAILURE() << t << ": parse " << parse_date(t) << ", expected " << day;
        }
      }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(parse_date("1970-01-01"), 0);
  EXPECT_EQ(parse_date("2000-03-01") - parse_date("2000-02-28"), 2);  // 2000 is a leap year
  EXPECT_EQ(parse_date("1900-03-01") - parse_date("1900-02-28"), 1);  // 1900 is not
}

TEST(Schedule, ImpossibleOrMalformedDatesAreRefusedNamingTheText) {
  for (const char* bad : {"2001-02-29", "1900-02-29", "2001-04-31", "2001-13-01", "2001-00-10", "2001-01-00",
                          "2001-1-01", "20x1-01-01", "2001/01/01", "2001-01-011", ""}) {
    try {
      (void)parse_date(bad);
      ADD_FAILURE() << bad << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), std::string("'") + bad + "' is not a date yyyy-mm-dd");
    }
  }
  EXPECT_NO_THROW((void)parse_date("2000-02-29"));
  EXPECT_NO_THROW((void)parse_date("2400-02-29"));
}

// 1965-01-01 350 bar, 1980-01-01 300 bar (dp 50), 1990-01-01 300 bar (flat: one step),
// 2015-01-01 100 bar (dp 200), with an output date inside the last interval (which splits it at
// a pressure of its linear interpolation).
PressureHistory three_intervals() {
  return PressureHistory({parse_date("1965-01-01"), parse_date("1980-01-01"), parse_date("1990-01-01"),
                          parse_date("2015-01-01")},
                         {350e5, 300e5, 300e5, 100e5}, "test");
}

TEST(Schedule, TheStepCountIsTheSumOverIntervalsWithoutMakingTheSteps) {
  const PressureHistory h = three_intervals();
  const std::int64_t start = h.first_day(), end = h.last_day();
  for (const double max_bar : {8.0, 1.0, 0.25, 0.0078125}) {  // exact in binary, as their ratios
    // ceil(50 / m) + 1 + ceil(200 / m): the flat interval is one step.
    const auto expected =
        static_cast<std::int64_t>(std::ceil(50.0 / max_bar) + 1.0 + std::ceil(200.0 / max_bar));
    EXPECT_EQ(planned_step_count(h, start, end, max_bar * 1e5, {}), expected) << max_bar;
    EXPECT_EQ(static_cast<std::int64_t>(plan_steps(h, start, end, max_bar * 1e5, {}).size()), expected)
        << max_bar;
  }
  // Far beyond any plan that could be made: counted, saturated, never allocated.
  EXPECT_EQ(planned_step_count(h, start, end, 1.0 / 1024.0, {}),
            static_cast<std::int64_t>(250e5 * 1024.0) + 1);
  EXPECT_EQ(planned_step_count(h, start, end, 1e-300, {}), std::numeric_limits<std::int64_t>::max());
}

// max_step_days: each interval takes the larger of its two counts, ceil(|dp| / max_step) and
// ceil(days / max_step_days); every step is then within both, and the dates are still landed on.
TEST(Schedule, MaxStepDaysBoundsEveryStepInTime) {
  const PressureHistory h = three_intervals();
  const std::int64_t start = h.first_day(), end = h.last_day();
  const double max_days = 400.0, max_Pa = 10e5;
  const std::int64_t d1 = parse_date("1980-01-01") - start,
                     d2 = parse_date("1990-01-01") - parse_date("1980-01-01"),
                     d3 = end - parse_date("1990-01-01");
  const auto expected =
      static_cast<std::int64_t>(std::max(5.0, std::ceil(static_cast<double>(d1) / max_days)) +
                                std::max(1.0, std::ceil(static_cast<double>(d2) / max_days)) +
                                std::max(20.0, std::ceil(static_cast<double>(d3) / max_days)));
  EXPECT_EQ(planned_step_count(h, start, end, max_Pa, {}, max_days), expected);
  const auto plan = plan_steps(h, start, end, max_Pa, {}, max_days);
  ASSERT_EQ(static_cast<std::int64_t>(plan.size()), expected);
  double day = static_cast<double>(start), p = h.pressure_Pa(day);
  for (const auto& s : plan) {
    EXPECT_LE(s.day - day, max_days * (1.0 + 1e-12));
    EXPECT_LE(std::abs(s.pressure_Pa - p), max_Pa * (1.0 + 1e-12));
    day = s.day;
    p = s.pressure_Pa;
  }
  EXPECT_EQ(plan.back().day, static_cast<double>(end));
  // No limit in time: the pressure steps alone.
  EXPECT_EQ(planned_step_count(h, start, end, max_Pa, {}), 5 + 1 + 20);
}

// A max_step_days that alone plans more than the limit is refused naming max_step_days and a
// value of it that fits (a larger max_step could not help).
TEST(Schedule, TooShortAMaxStepDaysIsRefusedWithOneThatFits) {
  const PressureHistory h = three_intervals();
  const std::int64_t start = h.first_day(), end = h.last_day();
  const double tiny_days = 0.1;  // 50 years in 0.1-day steps: about 183,000 steps
  try {
    (void)plan_steps(h, start, end, 100e5, {}, tiny_days);
    ADD_FAILURE() << "a plan of 183,000 steps accepted";
  } catch (const TooManySteps& e) {
    EXPECT_TRUE(e.by_days);
    EXPECT_EQ(e.steps, planned_step_count(h, start, end, 100e5, {}, tiny_days));
    const std::string what = e.what();
    EXPECT_NE(what.find("max_step_days 0.1 plans"), std::string::npos) << what;
    const std::string tag = "max_step_days of at least ";
    const auto at = what.find(tag);
    ASSERT_NE(at, std::string::npos) << what;
    const double fits = std::stod(what.substr(at + tag.size()));
    EXPECT_LE(planned_step_count(h, start, end, 100e5, {}, fits), kMaxPlannedSteps);
    EXPECT_NEAR(fits, static_cast<double>(end - start) / (kMaxPlannedSteps - 3), 0.01 * fits);
  }
}

TEST(Schedule, APlanOfMoreThanTheLimitIsRefusedWithItsCountAndAMaxStepThatFits) {
  const PressureHistory h = three_intervals();
  const std::int64_t start = h.first_day(), end = h.last_day();
  const std::vector<std::int64_t> outputs = {parse_date("2000-01-01")};
  const double tiny_Pa = 1e-6 * 1e5;  // max_step_bar = 1e-6: 2.5e8 steps
  try {
    (void)plan_steps(h, start, end, tiny_Pa, outputs);
    ADD_FAILURE() << "a plan of 2.5e8 steps accepted";
  } catch (const TooManySteps& e) {
    EXPECT_EQ(e.steps, planned_step_count(h, start, end, tiny_Pa, outputs));
    EXPECT_GT(e.steps, 250'000'000 - 10);
    const std::string what = e.what();
    EXPECT_NE(what.find(std::to_string(e.steps) + " steps from 1965-01-01 to 2015-01-01, more than 100000"),
              std::string::npos)
        << what;
    // The max_step it names gives at most the limit, and is within 1 % of the smallest that does
    // (250 bar over 100000 steps less the 4 intervals).
    const double least = e.least_max_step_Pa;
    EXPECT_LE(planned_step_count(h, start, end, least, outputs), kMaxPlannedSteps);
    EXPECT_NO_THROW((void)plan_steps(h, start, end, least, outputs));
    EXPECT_NEAR(least, 250e5 / (kMaxPlannedSteps - 4), 0.01 * least);
  }
  // The limit itself is a plan that is made.
  EXPECT_NO_THROW((void)plan_steps(h, start, end, 250e5 / (kMaxPlannedSteps - 1 - 1), {}));
}

}  // namespace
}  // namespace sscm::reservoir
