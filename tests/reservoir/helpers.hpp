// What the column tests share: run options without progress or plot, and the numeric rows of a
// CSV the solver wrote (compaction_log.csv, time_series.csv), read with dem::io::read_csv.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "dem/io/csv.hpp"
#include "reservoir/solver.hpp"

namespace sscm::reservoir::test {

inline RunOptions quiet(const std::filesystem::path& out, int threads = 1) {
  RunOptions o;
  o.out = out;
  o.quiet = true;
  o.plot = false;
  o.threads = threads;
  return o;
}

/// Every row of a CSV as numbers, in file order (comment lines and the header skipped).
inline std::vector<std::vector<double>> csv_rows(const std::filesystem::path& p) {
  const dem::io::CsvTable t = dem::io::read_csv(p);
  std::vector<std::vector<double>> rows;
  for (const auto& r : t.rows) {
    std::vector<double> v;
    for (const auto& f : r.fields) v.push_back(std::stod(f));
    rows.push_back(v);
  }
  return rows;
}

}  // namespace sscm::reservoir::test
