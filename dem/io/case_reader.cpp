// Typed reading of one TOML table of a case file; see case_reader.hpp.
#include "dem/io/case_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <tuple>
#include <utility>

namespace dem::config {
namespace {

// Unit suffixes a key name may end in ("_um", "_kg_m3"). Only used to find the stem of a key
// for "did you mean" hints and to name the unit of the suggested key. "min"/"max" are
// deliberately absent: they end d_min/d_max, which are names, not units.
struct UnitSuffix {
  std::string_view suffix;
  std::string_view unit;
  std::string_view quantity;
};
constexpr UnitSuffix kUnitSuffixes[] = {
    {"kg_m3", "kg/m^3", "densities"},
    {"g_cm3", "g/cm^3", "densities"},
    {"nm", "nanometres", "sizes"},
    {"um", "micrometres", "sizes"},
    {"mm", "millimetres", "sizes"},
    {"cm", "centimetres", "sizes"},
    {"km", "kilometres", "sizes"},
    {"m", "metres", "sizes"},
    {"m2", "square metres", "areas"},
    {"m3", "cubic metres", "volumes"},
    {"pa", "Pa", "stresses"},
    {"kpa", "kPa", "stresses"},
    {"mpa", "MPa", "stresses"},
    {"gpa", "GPa", "stresses"},
    {"s", "seconds", "times"},
    {"ms", "milliseconds", "times"},
    {"us", "microseconds", "times"},
    {"deg", "degrees", "angles"},
    {"rad", "radians", "angles"},
    {"kg", "kilograms", "masses"},
    {"g", "grams", "masses"},
    {"pct", "percent", "fractions"},
    {"percent", "percent", "fractions"},
};

bool iequal(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

// The longest unit suffix `key` ends in (after a '_' and a non-empty stem), or nullptr.
const UnitSuffix* unit_suffix(std::string_view key) {
  const UnitSuffix* best = nullptr;
  for (const auto& candidate : kUnitSuffixes) {
    const std::size_t n = candidate.suffix.size();
    if (key.size() < n + 2 || key[key.size() - n - 1] != '_') continue;
    if (!iequal(key.substr(key.size() - n), candidate.suffix)) continue;
    if (best == nullptr || n > best->suffix.size()) best = &candidate;
  }
  return best;
}

// The key without its unit: a recognised unit suffix is stripped; otherwise whatever follows
// the last '_' is taken as the unit; a key without '_' is its own stem.
std::string_view stem(std::string_view key) {
  if (const auto* suffix = unit_suffix(key)) return key.substr(0, key.size() - suffix->suffix.size() - 1);
  const auto pos = key.rfind('_');
  if (pos == std::string_view::npos || pos == 0) return key;
  return key.substr(0, pos);
}

// True when `unknown` looks like `known` with a wrong or missing unit suffix.
bool same_quantity(std::string_view unknown, std::string_view known) {
  const auto known_stem = stem(known);
  return unknown != known && (stem(unknown) == known_stem || unknown == known_stem);
}

// `text` in double quotes with quotes, backslashes and control characters escaped, so that a
// message quoting it stays on one line.
std::string quoted_for_message(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += fmt::format("\\u{:04x}", static_cast<unsigned>(static_cast<unsigned char>(c)));
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string describe(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string:
      return "a string (" + quoted_for_message(node.as_string()->get()) + ")";
    case toml::node_type::integer:
      return fmt::format("an integer ({})", node.as_integer()->get());
    case toml::node_type::floating_point:
      return "a floating-point number (" + format_number(node.as_floating_point()->get()) + ")";
    case toml::node_type::boolean:
      return node.as_boolean()->get() ? "a boolean (true)" : "a boolean (false)";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

std::string describe_array(const toml::array& array) {
  std::string out = "[";
  for (std::size_t i = 0; i < array.size(); ++i) {
    if (i > 0) out += ", ";
    const auto& element = array[i];
    if (const auto* f = element.as_floating_point()) {
      out += format_number(f->get());
    } else if (const auto* n = element.as_integer()) {
      out += fmt::format("{}", n->get());
    } else {
      // Appended piecewise: `"<" + s + ">"` trips GCC 12's false -Wrestrict positive.
      out += '<';
      out += describe(element);
      out += '>';
    }
  }
  return out + "]";
}

// The unit a "missing" message names: the parameter's unit, or what a dimensionless one is.
std::string_view unit_hint(const Parameter& p) {
  const std::string_view unit = p.unit;
  return unit.empty() || unit == "1" ? std::string_view(p.description) : unit;
}

}  // namespace

TableReader::TableReader(const toml::table& table, std::string file, std::string prefix)
    : table_(&table), file_(std::move(file)), prefix_(std::move(prefix)) {}

std::string TableReader::full_key(std::string_view key) const {
  if (prefix_.empty()) return std::string(key);
  std::string out = prefix_;
  out += '.';
  out += key;
  return out;
}

void TableReader::fail(std::string_view key, std::string message) const {
  throw CaseError(file_, full_key(key), std::move(message));
}

bool TableReader::is_known(std::string_view key) const {
  return std::any_of(known_.begin(), known_.end(), [key](const KnownKey& known) { return known.key == key; });
}

const toml::node* TableReader::find(std::string_view key, std::string_view unit, bool is_table) {
  if (!is_known(key)) known_.push_back({std::string(key), std::string(unit), is_table});
  return table_->get(key);
}

void TableReader::missing(std::string_view key, std::string_view unit) const {
  // A required key is most often "missing" because it was written with another unit
  // (d_min_mm for d_min_um); report that key instead of the absence.
  for (auto&& [other, node] : *table_) {
    if (!is_known(other.str()) && same_quantity(other.str(), key)) {
      throw CaseError(file_, full_key(other.str()), unknown_message(other.str(), node));
    }
  }
  if (unit.empty()) fail(key, "missing required key");
  fail(key, fmt::format("missing required key (units: {})", unit));
}

std::string TableReader::unknown_message(std::string_view key, const toml::node& node) const {
  std::string message = node.is_table() ? "unknown table" : "unknown key";
  for (const auto& known : known_) {
    if (known.is_table != node.is_table() || !same_quantity(key, known.key)) continue;
    message += " (did you mean " + known.key + "?";
    if (const auto* suffix = unit_suffix(known.key)) {
      message += fmt::format(" {} are in {}", suffix->quantity, suffix->unit);
    } else if (!known.unit.empty()) {
      message += " units: " + known.unit;
    }
    return message + ")";
  }
  if (node.is_table()) {
    std::string tables;
    for (const auto& known : known_) {
      if (!known.is_table) continue;
      tables += (tables.empty() ? "[" : ", [") + full_key(known.key) + "]";
    }
    if (!tables.empty()) message += " (expected " + tables + ")";
  }
  return message;
}

double TableReader::number(std::string_view key, std::string_view unit) {
  const auto* node = find(key, unit);
  if (node == nullptr) missing(key, unit);
  if (const auto* f = node->as_floating_point()) return f->get();
  if (const auto* n = node->as_integer()) return static_cast<double>(n->get());
  fail(key, "must be a number; got " + describe(*node));
}

double TableReader::number_or(std::string_view key, double def, std::string_view unit) {
  if (table_->get(key) == nullptr) {
    find(key, unit);
    return def;
  }
  return number(key, unit);
}

std::int64_t TableReader::integer(std::string_view key, std::string_view unit) {
  const auto* node = find(key, unit);
  if (node == nullptr) missing(key, unit);
  if (const auto* n = node->as_integer()) return n->get();
  fail(key, "must be an integer; got " + describe(*node));
}

std::int64_t TableReader::integer_or(std::string_view key, std::int64_t def, std::string_view unit) {
  if (table_->get(key) == nullptr) {
    find(key, unit);
    return def;
  }
  return integer(key, unit);
}

std::string TableReader::string_or(std::string_view key, std::string def) {
  const auto* node = find(key, {});
  if (node == nullptr) return def;
  if (const auto* s = node->as_string()) return s->get();
  fail(key, "must be a string; got " + describe(*node));
}

std::vector<std::string> TableReader::strings_or(std::string_view key, std::vector<std::string> def) {
  const auto* node = find(key, {});
  if (node == nullptr) return def;
  const auto* array = node->as_array();
  if (array == nullptr) fail(key, "must be an array of strings; got " + describe(*node));
  std::vector<std::string> out;
  for (const auto& item : *array) {
    if (!item.is_string()) fail(key, "must be an array of strings; got an element that is " + describe(item));
    out.push_back(item.as_string()->get());
  }
  return out;
}

bool TableReader::boolean_or(std::string_view key, bool def) {
  const auto* node = find(key, {});
  if (node == nullptr) return def;
  if (const auto* b = node->as_boolean()) return b->get();
  fail(key, "must be true or false; got " + describe(*node));
}

std::vector<double> TableReader::numbers(std::string_view key, std::size_t expected_len,
                                         std::string_view unit) {
  const auto* node = find(key, unit);
  if (node == nullptr) missing(key, unit);
  const auto* array = node->as_array();
  if (array == nullptr) {
    fail(key, fmt::format("must be an array of {} numbers; got {}", expected_len, describe(*node)));
  }
  if (array->size() != expected_len) {
    fail(key, fmt::format("must have {} entries; got {} ({})", expected_len, array->size(),
                          describe_array(*array)));
  }
  std::vector<double> values;
  values.reserve(expected_len);
  for (std::size_t i = 0; i < array->size(); ++i) {
    const auto& element = (*array)[i];
    if (const auto* f = element.as_floating_point()) {
      values.push_back(f->get());
    } else if (const auto* n = element.as_integer()) {
      values.push_back(static_cast<double>(n->get()));
    } else {
      fail(fmt::format("{}[{}]", key, i), "must be a number; got " + describe(element));
    }
  }
  return values;
}

double TableReader::value_or(const Parameter& p, ValueType type, double def) {
  switch (type) {
    case ValueType::integer:
      return static_cast<double>(integer_or(p, static_cast<std::int64_t>(def)));
    case ValueType::boolean:
      return boolean_or(p.name, def != 0.0) ? 1.0 : 0.0;
    case ValueType::real:
      break;
  }
  return number_or(p, def);
}

double TableReader::number(const Parameter& p) { return number(p.name, unit_hint(p)); }

double TableReader::number_or(const Parameter& p) { return number_or(p, p.default_value); }

double TableReader::number_or(const Parameter& p, double def) { return number_or(p.name, def, unit_hint(p)); }

std::int64_t TableReader::integer_or(const Parameter& p) {
  return integer_or(p, static_cast<std::int64_t>(p.default_value));
}

std::int64_t TableReader::integer_or(const Parameter& p, std::int64_t def) {
  return integer_or(p.name, def, unit_hint(p));
}

double TableReader::checked_number_or(const Parameter& p, double def) {
  const double value = number_or(p, def);
  check_range(p, value);
  return value;
}

std::int64_t TableReader::checked_integer_or(const Parameter& p, std::int64_t def) {
  const std::int64_t value = integer_or(p, def);
  check_range(p, static_cast<double>(value));
  return value;
}

std::optional<TableReader> TableReader::subtable(std::string_view key) {
  const auto* node = find(key, {}, /*is_table=*/true);
  if (node == nullptr) return std::nullopt;
  const auto* table = node->as_table();
  if (table == nullptr) fail(key, "must be a table; got " + describe(*node));
  return TableReader(*table, file_, full_key(key));
}

void TableReader::check_range(std::string_view key, double value, double lo, double hi, bool lo_open,
                              bool hi_open) const {
  check_range(key, value, Interval{lo, hi, lo_open, hi_open});
}

void TableReader::check_range(std::string_view key, double value, const Interval& range) const {
  if (range.contains(value)) return;
  fail(key, RangeViolation{"", "", value, range});
}

void TableReader::check_range(const Parameter& p, double value) const { check_range(p.name, value, p.range); }

void TableReader::fail(std::string_view key, const RangeViolation& violation) const {
  fail(key, requirement(violation, /*with_unit=*/false));
}

void TableReader::finish() const {
  // Report the unknown key that comes first in the file, not first in the table's key order.
  const toml::key* first_key = nullptr;
  const toml::node* first_node = nullptr;
  auto position = [](const toml::node& node) {
    return std::make_tuple(node.source().begin.line, node.source().begin.column);
  };
  for (auto&& [key, node] : *table_) {
    if (is_known(key.str())) continue;
    if (first_node == nullptr || position(node) < position(*first_node)) {
      first_key = &key;
      first_node = &node;
    }
  }
  if (first_node != nullptr) {
    throw CaseError(file_, full_key(first_key->str()), unknown_message(first_key->str(), *first_node));
  }
}

toml::table parse_case_text(std::string_view text, const std::string& file) {
#if TOML_EXCEPTIONS
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& error) {
    const auto& begin = error.source().begin;
    throw CaseError(file, "",
                    fmt::format("line {}, column {}: TOML syntax error: {}", begin.line, begin.column,
                                error.description()));
  }
#else
  auto result = toml::parse(text, file);
  if (!result) {
    const auto& begin = result.error().source().begin;
    throw CaseError(file, "",
                    fmt::format("line {}, column {}: TOML syntax error: {}", begin.line, begin.column,
                                result.error().description()));
  }
  return std::move(result).table();
#endif
}

std::string read_case_text(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw CaseError(file, "", "case file does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw CaseError(file, "", "case file is not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw CaseError(file, "", "case file could not be read");
  return text.str();
}

toml::table load_case_file(const std::filesystem::path& path) {
  return parse_case_text(read_case_text(path), path.string());
}

}  // namespace dem::config
