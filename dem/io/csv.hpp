// CSV output of a Series (series.hpp): the plain-text form of a run's scalar
// histories, for spreadsheets, gnuplot and the case plot.py scripts.
//
// Layout: optional comment lines starting with "# ", one header row holding the
// column names exactly (they carry their unit, e.g. `mean_wall_stress_MPa`), then one
// row per sample, values printed with "%.10g" (10 significant digits, so a round trip
// is exact to a relative 5e-11), comma separated, '\n' line ends.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "dem/io/series.hpp"

namespace dem::io {

// Writes `series` to `path`, replacing any existing file and creating missing parent
// directories. Each entry of `comment_lines` becomes one "# " line (an entry holding
// '\n' becomes several). Throws std::invalid_argument if a column name holds ',' or a
// line break or the columns differ in length, std::runtime_error naming the file and the
// reason if it cannot be written. The file is replaced atomically (atomic_file.hpp): a reader
// sees the old file or the whole new one.
// `significant_digits` (1..17) replaces the default 10; 17 makes every double round-trip.
void write_csv(const std::filesystem::path& path, const Series& series,
               const std::vector<std::string>& comment_lines = {}, int significant_digits = 10);

// A CSV table as text: a UTF-8 byte order mark at the start of the file is skipped (as
// spreadsheets write it), comment lines ('#' first) and blank lines skipped, the first other line
// is the header, every row has the header's number of fields. Fields may be quoted with '"'
// (a quoted field may hold commas; "" is a literal quote). `line` is the 1-based line number
// in the file, for messages.
struct CsvTable {
  std::vector<std::string> header;
  struct Row {
    int line;
    std::vector<std::string> fields;
  };
  std::vector<Row> rows;
  // Index of column `name`, or -1.
  [[nodiscard]] int column(std::string_view name) const;
};
// Field `col` of `row` as a finite number (the whole field, no trailing text); throws
// dem::config::CaseError "<file>: line L: <name>: not a number: '<field>'" otherwise.
[[nodiscard]] double number_field(const CsvTable::Row& row, int col, const std::string& file,
                                  const char* name);
// Reads `path`; throws std::runtime_error "<path>: line L: ..." for an unreadable file, an
// unterminated quote or a row with the wrong number of fields, "<path>: the file is UTF-16 ..."
// for a file that starts with a UTF-16 byte order mark.
[[nodiscard]] CsvTable read_csv(const std::filesystem::path& path);

}  // namespace dem::io
