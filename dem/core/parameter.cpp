// Messages about parameters; see parameter.hpp.
#include "dem/core/parameter.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

namespace dem {

std::string format_number(double value) {
  // fmt's "{}" is the shortest round-trip form; only its exponent is padded ("1e-07").
  std::string text = fmt::format("{}", value);
  const std::size_t e = text.find('e');
  if (e == std::string::npos) return text;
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
    return fmt::format("in {}{}, {}{}", range.lo_open ? '(' : '[', format_number(range.lo),
                       format_number(range.hi), range.hi_open ? ')' : ']');
  }
  if (lo_bounded) return fmt::format("{} {}", range.lo_open ? ">" : ">=", format_number(range.lo));
  if (hi_bounded) return fmt::format("{} {}", range.hi_open ? "<" : "<=", format_number(range.hi));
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
