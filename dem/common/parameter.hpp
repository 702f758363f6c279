// A parameter as every reader of it sees it, from one source: the name case files and FMUs give
// it, its unit, its default and the interval its values must lie in, written once beside the
// code that uses it (dem/contact/sscm_parameters.hpp,
// dem/packing/parameters.hpp, dem/rve/parameters.hpp) and read by the case readers
// (config::TableReader), the FMU variable tables (start, min, max) and the validation of the
// typed parameters. A value outside its interval is reported as data (RangeViolation); each
// reader words it in its own message form, and no caller has to read a message back.
//
// Messages state numbers in one form, format_number: the shortest text that reads back as the
// same double, with the exponent unpadded (0.62, -5, 1e-7, 1.5e20).
//
// A settings struct lists its parameters once, as a table of Fields (a Parameter and the member it
// sets: dem/rve/run_spec.hpp's kNumericsFields, coupling/rve_fmu/point_fields.hpp's
// kPointFields); the case readers, the FMU's variables and cases/KEYS.md are generated from the
// tables, so that a key cannot be known to one reader and not to another.
#pragma once
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>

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

/// How a settings field holds its value: a case file's number, integer or boolean, an FMU
/// variable's Real, Integer or Boolean.
enum class ValueType { real, integer, boolean };

/// The flag interval: false (0) or true (1).
inline constexpr Interval kFlag{0.0, 1.0, false, false};

/// A field a member pointer cannot name (one inside a nested struct, an enum): its type and two
/// functions that read and write it as a double in the parameter's unit.
template <class Settings>
struct Accessor {
  ValueType type;
  double (*get)(const Settings&);
  void (*set)(Settings&, double);
};

/// One entry of a settings struct's table: the parameter (key, unit, default, range) and the
/// member that holds it. The member may hold the value in another unit (SI): member = value x
/// scale (auto_rate_stress_floor_MPa in Pa: scale 1e6). An optional member is empty when the key
/// is not given (get() returns NaN then).
template <class Settings>
struct Field {
  using Member = std::variant<double Settings::*, std::int64_t Settings::*, int Settings::*, bool Settings::*,
                              std::optional<double> Settings::*, Accessor<Settings>>;
  const Parameter* parameter;
  Member member;
  double scale = 1.0;

  constexpr ValueType type() const {
    if (std::holds_alternative<std::int64_t Settings::*>(member) ||
        std::holds_alternative<int Settings::*>(member))
      return ValueType::integer;
    if (std::holds_alternative<bool Settings::*>(member)) return ValueType::boolean;
    if (const auto* a = std::get_if<Accessor<Settings>>(&member)) return a->type;
    return ValueType::real;
  }
  constexpr bool optional() const {
    return std::holds_alternative<std::optional<double> Settings::*>(member);
  }

  /// The value of `s` in the parameter's unit (flags 0 or 1; NaN: an optional not given).
  double get(const Settings& s) const {
    return std::visit(
        [&](const auto& m) -> double {
          using M = std::decay_t<decltype(m)>;
          if constexpr (std::is_same_v<M, Accessor<Settings>>) {
            return m.get(s);
          } else if constexpr (std::is_same_v<M, std::optional<double> Settings::*>) {
            return (s.*m) ? *(s.*m) / scale : std::numeric_limits<double>::quiet_NaN();
          } else if constexpr (std::is_same_v<M, bool Settings::*>) {
            return (s.*m) ? 1.0 : 0.0;
          } else {
            return static_cast<double>(s.*m) / scale;
          }
        },
        member);
  }
  /// Sets the member of `s` from `value` in the parameter's unit (an integer's value is whole).
  void set(Settings& s, double value) const {
    std::visit(
        [&](const auto& m) {
          using M = std::decay_t<decltype(m)>;
          if constexpr (std::is_same_v<M, Accessor<Settings>>) {
            m.set(s, value);
          } else if constexpr (std::is_same_v<M, std::optional<double> Settings::*>) {
            s.*m = value * scale;
          } else if constexpr (std::is_same_v<M, bool Settings::*>) {
            s.*m = value != 0.0;
          } else if constexpr (std::is_same_v<M, double Settings::*>) {
            s.*m = value * scale;
          } else {
            using T = std::remove_reference_t<decltype(s.*m)>;
            s.*m = static_cast<T>(value);
          }
        },
        member);
  }
};

}  // namespace dem
