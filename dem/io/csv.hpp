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
#include <vector>

#include "dem/io/series.hpp"

namespace dem::io {

// Writes `series` to `path`, replacing any existing file and creating missing parent
// directories. Each entry of `comment_lines` becomes one "# " line (an entry holding
// '\n' becomes several). Throws std::invalid_argument if a column name holds ',' or a
// line break or the columns differ in length, std::runtime_error if the file cannot
// be written.
void write_csv(const std::filesystem::path& path, const Series& series,
               const std::vector<std::string>& comment_lines = {});

}  // namespace dem::io
