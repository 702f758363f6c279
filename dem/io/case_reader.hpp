// Typed reading of one TOML table of a case file.
//
// The case-file layer is the one place where user input is checked: a
// TableReader hands out values of the expected type, turns every wrong type, missing key or
// out-of-range value into a one-line CaseError ("<file>: <table.key>: <message>"), and records
// which keys were asked for, so that finish() can reject keys the code does not know. A key
// with the wrong unit suffix is the common mistake in these files (d_min_mm for d_min_um), so
// an unknown key whose stem matches a known key gets a "did you mean" hint naming the unit.
//
// In dem/io (namespace dem::config) so that every layer that reads a case file can: the lab's
// dem/config, the column (reservoir/) and the point kinds (coupling/points).
//
// Units live in key names (d_min_um, box_mm, density_kg_m3); converting to SI is the caller's
// job, right after reading.
#pragma once

#include <toml++/toml.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dem/common/parameter.hpp"
#include "dem/io/case_error.hpp"

namespace dem::config {

class TableReader {
 public:
  // Reads `table`, which must outlive the reader. `file` names the case file in messages;
  // `prefix` is the dotted path of the table ("sample", "" for the root).
  TableReader(const toml::table& table, std::string file, std::string prefix);

  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] const std::string& prefix() const noexcept { return prefix_; }
  // "prefix.key", or "key" at the root.
  [[nodiscard]] std::string full_key(std::string_view key) const;

  // Required number; TOML integers are accepted. `unit` (e.g. "MPa") is only used in the
  // "missing required key (units: MPa)" message.
  double number(std::string_view key, std::string_view unit = {});
  // Optional number: `def` when the key is absent; a present key must still be a number.
  double number_or(std::string_view key, double def, std::string_view unit = {});
  // Required / optional integer; a floating-point value is rejected.
  std::int64_t integer(std::string_view key, std::string_view unit = {});
  std::int64_t integer_or(std::string_view key, std::int64_t def, std::string_view unit = {});
  std::string string_or(std::string_view key, std::string def);
  bool boolean_or(std::string_view key, bool def);
  // Optional array of strings: `def` when absent.
  std::vector<std::string> strings_or(std::string_view key, std::vector<std::string> def = {});
  // Required array of exactly `expected_len` numbers (integers accepted).
  std::vector<double> numbers(std::string_view key, std::size_t expected_len, std::string_view unit = {});
  // The same for a parameter defined once (dem/common/parameter.hpp): its name is the key, its unit
  // (or, for a dimensionless one, its description) the hint of "missing" messages, and the _or
  // forms default to its default_value unless given `def`.
  double number(const Parameter& p);
  double number_or(const Parameter& p);
  double number_or(const Parameter& p, double def);
  std::int64_t integer_or(const Parameter& p);
  std::int64_t integer_or(const Parameter& p, std::int64_t def);
  // number_or / integer_or, then check_range at once: for tables that need no unknown-key check
  // before their ranges.
  double checked_number_or(const Parameter& p, double def);
  std::int64_t checked_integer_or(const Parameter& p, std::int64_t def);
  // A parameter by its field's type (dem::Field): a number, an integer or a boolean (0, 1), as a
  // double in p's unit; `def` when absent. No range check.
  double value_or(const Parameter& p, ValueType type, double def);
  // Whether the table holds `key` (asking does not make the key known to finish()).
  [[nodiscard]] bool has(std::string_view key) const { return table_->contains(key); }
  // The raw node of `key` (nullptr when absent), for values no accessor reads (a table of
  // name = number); the caller makes the key known with subtable() or an accessor.
  [[nodiscard]] const toml::node* node(std::string_view key) const { return table_->get(key); }
  // Reader for the sub-table `key`, or nullopt when absent; a present non-table is an error.
  // The sub-reader's keys are checked by calling finish() on it, not on this reader.
  std::optional<TableReader> subtable(std::string_view key);

  // Throws "<key>: must be in (lo, hi); got value" unless value lies in the interval; lo = -inf
  // or hi = +inf give "must be > lo" / "must be < hi". NaN is always rejected.
  void check_range(std::string_view key, double value, double lo, double hi, bool lo_open,
                   bool hi_open) const;
  void check_range(std::string_view key, double value, const Interval& range) const;
  // p.range, under the key p.name.
  void check_range(const Parameter& p, double value) const;
  // Throws "<key>: must be <range> [condition]; got value" for a violation found elsewhere
  // (dem::check, contact::check), under `key`.
  [[noreturn]] void fail(std::string_view key, const RangeViolation& violation) const;
  // Throws CaseError(file, full_key(key), message): for cross-key checks by the caller.
  [[noreturn]] void fail(std::string_view key, std::string message) const;

  // Throws CaseError on the first key (in file order) that no accessor asked for.
  void finish() const;

 private:
  struct KnownKey {
    std::string key;
    std::string unit;  // unit hint given by the caller, may be empty
    bool is_table;
  };
  // Records `key` as known and returns its node, or nullptr when absent.
  const toml::node* find(std::string_view key, std::string_view unit, bool is_table = false);
  [[noreturn]] void missing(std::string_view key, std::string_view unit) const;
  [[nodiscard]] bool is_known(std::string_view key) const;
  [[nodiscard]] std::string unknown_message(std::string_view key, const toml::node& node) const;

  const toml::table* table_;
  std::string file_;
  std::string prefix_;
  std::vector<KnownKey> known_;
};

// Shortest text that reads back as `value` (0.62, -5, 1e-7), for messages: dem::format_number.
using dem::format_number;

// Parses TOML text; a syntax error becomes CaseError "<file>: line L, column C: ...".
[[nodiscard]] toml::table parse_case_text(std::string_view text, const std::string& file);
// Reads and parses a case file; unreadable files and syntax errors become CaseError.
[[nodiscard]] toml::table load_case_file(const std::filesystem::path& path);

// The text of a case file; CaseError if it is missing, not a regular file or unreadable.
[[nodiscard]] std::string read_case_text(const std::filesystem::path& path);

/// A path a case file names: as given when absolute, else relative to `directory` (the case
/// file's folder).
inline std::filesystem::path case_path(const std::filesystem::path& directory, const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? p : directory / p;
}

}  // namespace dem::config
