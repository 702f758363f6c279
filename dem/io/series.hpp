// Series: a column-oriented time series of doubles, the in-memory form of every
// scalar history the DEM records (wall stresses, porosity, energies, ...). Written
// to disk by write_csv (csv.hpp) and H5File::write_series (h5.hpp).
//
// Column names carry their unit as a suffix (`mean_wall_stress_MPa`), and the unit is
// also stored on its own in `units` so HDF5 writers need not parse names.
#pragma once

#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace dem::io {

struct Series {
  std::vector<std::string> names;            // column names, unique, unit suffix included
  std::vector<std::string> units;            // unit of each column ("MPa", "s", "1")
  std::vector<std::vector<double>> columns;  // columns[c][row]

  // Adds an empty column. Precondition: no row appended yet and `name` not used yet;
  // throws std::logic_error / std::invalid_argument otherwise.
  void add_column(std::string name, std::string unit) {
    if (rows() != 0) {
      throw std::logic_error("Series: cannot add column '" + name + "' after " + std::to_string(rows()) +
                             " rows were appended");
    }
    if (name.empty()) {
      throw std::invalid_argument("Series: column name must not be empty");
    }
    for (const auto& existing : names) {
      if (existing == name) {
        throw std::invalid_argument("Series: duplicate column name '" + name + "'");
      }
    }
    names.push_back(std::move(name));
    units.push_back(std::move(unit));
    columns.emplace_back();
  }

  // Appends one row, one value per column in column order.
  // Throws std::invalid_argument if values.size() differs from the column count.
  void append_row(std::span<const double> values) {
    if (values.size() != columns.size()) {
      throw std::invalid_argument("Series: row has " + std::to_string(values.size()) +
                                  " values but the series has " + std::to_string(columns.size()) +
                                  " columns");
    }
    for (std::size_t c = 0; c < columns.size(); ++c) {
      columns[c].push_back(values[c]);
    }
  }

  // Number of rows appended so far (0 for a series without columns).
  [[nodiscard]] std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }

  // The values of the column called `name`; throws std::out_of_range if there is none.
  [[nodiscard]] const std::vector<double>& column(std::string_view name) const {
    for (std::size_t c = 0; c < names.size(); ++c) {
      if (names[c] == name) {
        return columns[c];
      }
    }
    throw std::out_of_range("Series: no column named '" + std::string(name) + "'");
  }
};

}  // namespace dem::io
