// A parameter as every reader of it sees it (issue 11, "one source for every parameter"): the
// name case files and FMUs give it, its unit, its default and the interval its values must lie
// in, written once beside the code that uses it (dem/contact/sscm_parameters.hpp,
// dem/packing/parameters.hpp, dem/rve/parameters.hpp) and read by the case readers
// (config::TableReader), the FMU variable tables (start, min, max) and the validation of the
// typed parameters. A value outside its interval is reported as data (RangeViolation); each
// reader words it in its own message form, and no caller has to read a message back.
//
// Messages state numbers in one form, format_number: the shortest text that reads back as the
// same double, with the exponent unpadded (0.62, -5, 1e-7, 1.5e20).
#pragma once
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

namespace dem {

/// The values a parameter may take. An infinite bound at an open end means "finite on that
/// side": (0, +inf) admits every finite positive number, (0, +inf] admits +inf as well.
struct Interval {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true;
  bool hi_open = true;

  /// Whether `value` lies inside. Written as two "inside" tests, so that NaN never does.
  constexpr bool contains(double value) const {
    const bool above_lo = lo_open ? value > lo : value >= lo;
    const bool below_hi = hi_open ? value < hi : value <= hi;
    return above_lo && below_hi;
  }
};

/// The intervals most parameters take.
inline constexpr Interval kPositive{0.0, std::numeric_limits<double>::infinity(), true, true};  // (0, +inf)
inline constexpr Interval kNonNegative{0.0, std::numeric_limits<double>::infinity(), false,
                                       true};  // [0, +inf)

/// One parameter. The strings are literals (NUL-terminated, static), so an FMU table can take
/// them as they are.
struct Parameter {
  const char* name;         // key in case files and FMU variable name, unit in the name (d_min_um)
  const char* unit;         // FMI unit symbol: "GPa", "um", "1" (dimensionless), "" (counts, flags)
  double default_value;     // in `unit`; NaN where there is none (a required or optional key)
  Interval range;           // in `unit`
  const char* description;  // one line: the FMU's description, a case reader's unit hint
};

/// A value outside its interval, as data: which parameter, the value given, the interval it
/// must lie in, and the condition under which that interval applies ("" when always).
struct RangeViolation {
  const char* parameter;  // as the checking code names it (a Parameter's name, or an SI field)
  const char* unit;       // of value and range; "" or "1": none
  double value;
  Interval range;
  const char* condition = "";  // e.g. "when the clay film is on (T_c_um > 0)"
};

/// nullopt when `value` lies in p.range; else the violation naming p.
inline std::optional<RangeViolation> check(const Parameter& p, double value) {
  if (p.range.contains(value)) return std::nullopt;
  return RangeViolation{p.name, p.unit, value, p.range};
}

/// The shortest text that reads back as `value`, exponent unpadded: 0.62, -5, 1e-7, inf.
std::string format_number(double value);

/// What a message says the interval is, after "must be ": "in (0, 0.476)", "in [1, 256]",
/// "> 0", ">= 0", "< 1", "a finite number".
std::string describe(const Interval& range);

/// "must be >= 0 m when ...; got -1e-6": the requirement and the value, without the parameter's
/// name. with_unit: the unit follows the bound (for messages whose key does not carry it).
std::string requirement(const RangeViolation& violation, bool with_unit);

/// An exception carrying a RangeViolation, for code that cannot return one (constructors,
/// conversions). what(): "<context>: <parameter> <requirement, with unit>", one line.
class ParameterError : public std::invalid_argument {
 public:
  ParameterError(const RangeViolation& violation, const std::string& context);
  const RangeViolation& violation() const noexcept { return violation_; }

 private:
  RangeViolation violation_;
};

}  // namespace dem
