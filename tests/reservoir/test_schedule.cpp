// The calendar of the depletion schedule (reservoir/schedule.hpp) against an independent count:
// every day from 1600-01-01 to 2400-12-31 walked one by one with the Gregorian rule (a leap year
// is divisible by 4, except centuries not divisible by 400: 1700, 1800, 1900, 2100 are common,
// 1600, 2000, 2400 leap), numbered from 1970-01-01 = 0. parse_date and format_date must give that
// number and its text back for every day; decimal_year is exactly the year on January 1st and
// the year + 1/2 half a year later (182.5 of 365 days, 183 of 366).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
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

}  // namespace
}  // namespace sscm::reservoir
