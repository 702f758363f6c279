// Messages about parameters; see parameter.hpp.
#include "dem/common/parameter.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace dem {

namespace {

std::string shortest(double value, std::chars_format form) {
  char buffer[64];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value, form);
  return ec == std::errc() ? std::string(buffer, end) : std::string("?");
}

}  // namespace

std::string format_number(double value) {
  // The shortest round-trip digits (std::to_chars), written like printf's %g does with them:
  // fixed while the decimal exponent X is in [-4, 16), scientific beyond (what fmt's "{}" writes,
  // with the exponent unpadded: 1e-7, not 1e-07). This library depends on nothing (the FMUs link it).
  if (!std::isfinite(value)) return shortest(value, std::chars_format::general);
  std::string text = shortest(value, std::chars_format::scientific);
  const std::size_t e = text.find('e');
  const int exponent = std::atoi(text.c_str() + e + 1);
  if (exponent >= -4 && exponent < 16) return shortest(value, std::chars_format::fixed);
  std::size_t digits = e + 1;
  if (digits < text.size() && text[digits] == '+') text.erase(digits, 1);
  if (digits < text.size() && text[digits] == '-') ++digits;
  std::size_t first = digits;
  while (first + 1 < text.size() && text[first] == '0') ++first;
  text.erase(digits, first - digits);
  return text;
}

std::string describe(const Interval& range) {
  const bool lo_bounded = std::isfinite(range.lo);
  const bool hi_bounded = std::isfinite(range.hi);
  if (lo_bounded && hi_bounded) {
    return std::string("in ") + (range.lo_open ? '(' : '[') + format_number(range.lo) + ", " +
           format_number(range.hi) + (range.hi_open ? ')' : ']');
  }
  if (lo_bounded) return std::string(range.lo_open ? "> " : ">= ") + format_number(range.lo);
  if (hi_bounded) return std::string(range.hi_open ? "< " : "<= ") + format_number(range.hi);
  return "a finite number";
}

std::string requirement(const RangeViolation& violation, bool with_unit) {
  std::string text = "must be " + describe(violation.range);
  const char* unit = violation.unit;
  if (with_unit && unit != nullptr && *unit != '\0' && std::strcmp(unit, "1") != 0) {
    text += ' ';
    text += unit;
  }
  if (violation.condition != nullptr && *violation.condition != '\0') {
    text += ' ';
    text += violation.condition;
  }
  return text + "; got " + format_number(violation.value);
}

ParameterError::ParameterError(const RangeViolation& violation, const std::string& context)
    : std::invalid_argument(context + ": " + violation.parameter + " " + requirement(violation, true)),
      violation_(violation) {}

}  // namespace dem
