// CSV output of a Series; see csv.hpp for the layout.
#include "dem/io/csv.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string_view>

#include "dem/io/atomic_file.hpp"
#include "dem/io/case_error.hpp"

namespace dem::io {

namespace {

void append_comment(fmt::memory_buffer& out, std::string_view comment) {
  // One "# " line per physical line, so a multi-line note cannot break the CSV.
  std::size_t start = 0;
  while (true) {
    const std::size_t end = comment.find('\n', start);
    std::string_view line = comment.substr(start, end == std::string_view::npos ? end : end - start);
    if (!line.empty() && line.back() == '\r') {
      line.remove_suffix(1);
    }
    fmt::format_to(std::back_inserter(out), "# {}\n", line);
    if (end == std::string_view::npos) {
      break;
    }
    start = end + 1;
  }
}

void validate(const Series& series) {
  if (series.units.size() != series.names.size() || series.columns.size() != series.names.size()) {
    throw std::invalid_argument(
        fmt::format("write_csv: series has {} names, {} units and {} columns; they must match",
                    series.names.size(), series.units.size(), series.columns.size()));
  }
  for (std::size_t c = 0; c < series.names.size(); ++c) {
    if (series.names[c].find_first_of(",\r\n") != std::string::npos) {
      throw std::invalid_argument(
          fmt::format("write_csv: column name '{}' holds a comma or line break", series.names[c]));
    }
    if (series.columns[c].size() != series.rows()) {
      throw std::invalid_argument(
          fmt::format("write_csv: column '{}' has {} values but the first column has {}", series.names[c],
                      series.columns[c].size(), series.rows()));
    }
  }
}

}  // namespace

void write_csv(const std::filesystem::path& path, const Series& series,
               const std::vector<std::string>& comment_lines, int significant_digits) {
  validate(series);

  fmt::memory_buffer out;
  for (const auto& comment : comment_lines) {
    append_comment(out, comment);
  }
  for (std::size_t c = 0; c < series.names.size(); ++c) {
    if (c != 0) {
      out.push_back(',');
    }
    out.append(std::string_view(series.names[c]));
  }
  out.push_back('\n');

  char number[64];
  const std::size_t rows = series.rows();
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < series.columns.size(); ++c) {
      if (c != 0) {
        out.push_back(',');
      }
      // printf's %.Ng exactly, as csv.hpp promises.
      const int length =
          std::snprintf(number, sizeof number, "%.*g", significant_digits, series.columns[c][r]);
      out.append(number, number + length);
    }
    out.push_back('\n');
  }

  write_file_atomically(path, std::string_view(out.data(), out.size()));
}

}  // namespace dem::io

namespace dem::io {

namespace {
constexpr std::string_view utf8_byte_order_mark = "\xEF\xBB\xBF";
}  // namespace

int CsvTable::column(std::string_view name) const {
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (header[c] == name) {
      return static_cast<int>(c);
    }
  }
  return -1;
}

CsvTable read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error(fmt::format("{}: cannot be read", path.string()));
  }
  CsvTable table;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    // A UTF-8 byte order mark (spreadsheets write one) is not part of the first field.
    if (number == 1 && line.rfind(utf8_byte_order_mark, 0) == 0) {
      line.erase(0, utf8_byte_order_mark.size());
    }
    if (number == 1 && (line.rfind("\xFF\xFE", 0) == 0 || line.rfind("\xFE\xFF", 0) == 0)) {
      throw std::runtime_error(
          fmt::format("{}: the file is UTF-16 (it starts with a UTF-16 byte order mark); save it as UTF-8",
                      path.string()));
    }
    if (!line.empty() && line.back() == '\r') {
      line.pop_back();
    }
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') {
      continue;
    }
    std::vector<std::string> fields(1);
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quoted) {
        if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
          fields.back() += '"';
          ++i;
        } else if (c == '"') {
          quoted = false;
        } else {
          fields.back() += c;
        }
      } else if (c == '"') {
        quoted = true;
      } else if (c == ',') {
        fields.emplace_back();
      } else {
        fields.back() += c;
      }
    }
    if (quoted) {
      throw std::runtime_error(fmt::format("{}: line {}: unterminated quote", path.string(), number));
    }
    for (auto& f : fields) {  // trim blanks around unquoted content
      const auto b = f.find_first_not_of(" \t");
      const auto e = f.find_last_not_of(" \t");
      f = b == std::string::npos ? std::string() : f.substr(b, e - b + 1);
    }
    if (table.header.empty()) {
      table.header = std::move(fields);
      continue;
    }
    if (fields.size() != table.header.size()) {
      throw std::runtime_error(fmt::format("{}: line {}: {} fields, the header has {}", path.string(), number,
                                           fields.size(), table.header.size()));
    }
    table.rows.push_back({number, std::move(fields)});
  }
  if (table.header.empty()) {
    throw std::runtime_error(fmt::format("{}: no header line", path.string()));
  }
  return table;
}

double number_field(const CsvTable::Row& row, int col, const std::string& file, const char* name) {
  const std::string& f = row.fields[static_cast<std::size_t>(col)];
  double v = 0.0;
  const auto r = std::from_chars(f.data(), f.data() + f.size(), v);
  if (r.ec != std::errc() || r.ptr != f.data() + f.size() || !std::isfinite(v))
    throw config::CaseError(file, fmt::format("line {}: {}", row.line, name),
                            fmt::format("not a number: '{}'", f));
  return v;
}

}  // namespace dem::io
