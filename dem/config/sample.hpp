// The [sample] table of a case file, read into the packing layer's SampleSpec
// (dem/packing/sample_spec.hpp): what the packing generator builds.
//
// Mehranpour et al. (2021), section 3.1: spheres with a uniform size distribution by number
// between d_min and d_max fill a box (2.5 x 2.5 x 6.25 mm for the paper's samples, H:L = 2.5)
// to a target porosity, defined as 1 - (sum of sphere volumes) / (box volume). The case file
// gives sizes in the units of the paper (micrometres, millimetres) with the unit in the key
// name; SampleSpec holds SI values, checked once here so that the generator can assume them.
//
// Case file layout (cases/lab/<name>/sample.toml):
//   [sample]
//   name = "phi215"           # optional; default: the case folder's name
//   porosity = 0.215          # fraction, in (0, 0.476)
//   d_min_um = 110.0          # micrometres, in [1, 10000]
//   d_max_um = 300.0          # micrometres, in [1, 10000], >= d_min_um
//   box_mm = [2.5, 2.5, 6.25] # millimetres, each side >= 2 d_max (after size_factor)
//   size_factor = 1.0         # optional, scales every box side, in (0, 10]
//   seed = 1                  # optional integer in [0, 2147483647]
//   density_kg_m3 = 2650.0    # optional grain density, in [500, 25000]
//   [generation]              # optional
//   relax_tolerance = 1e-2    # optional, in (0, 1): unbalanced-force ratio that ends relaxation
//   relax_max_steps = 30000   # optional integer >= 1
// The keys porosity, d_min_um, d_max_um, size_factor, seed and density_kg_m3 are read from
// packing::kSampleFields (dem/packing/parameters.hpp), which gives their ranges and defaults, and
// why (the sscm_rve FMU and the column read the same parameters).
#pragma once

#include <toml++/toml.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

#include "dem/io/case_error.hpp"
#include "dem/packing/sample_spec.hpp"

namespace dem::config {

using packing::SampleSpec;  // dem/packing/sample_spec.hpp

// Builds and validates a SampleSpec from a parsed case file. `file` names the case file in
// error messages and gives the default name (its folder's name). Throws CaseError on any
// missing, mistyped, out-of-range or unknown key, or unknown top-level table.
[[nodiscard]] SampleSpec parse_sample(const toml::table& root, const std::string& file);

// Reads, parses and validates a case file. Throws CaseError, also for unreadable files and
// TOML syntax errors (with line and column).
[[nodiscard]] SampleSpec load_sample(const std::filesystem::path& path);

}  // namespace dem::config
