// The case file of a column run (column.toml), read once into typed values:
// every key is checked here, with one-line errors naming the file, the key, the value and the
// allowed range; nothing downstream re-validates. Units are in the key names; values are
// converted to SI right after reading.
//
//   [column]    blocks (top_depth_m, blocks, block_thickness_m, porosity | porosity_log),
//               grain_density_kg_m3 or bulk_density_kg_m3, biot
//   [stress]    reference_depth_m, sigma_v_eff_MPa, sigma_h_eff_MPa, horizontal_ratio
//   [pressure]  history (CSV), reference_depth_m, fluid, fluid_density_kg_m3, start_date,
//               end_date, max_step_bar, output_dates, rate_window
//   [material]  kind = linear | rticm | rve | fmu and its parameters (each kind's own table,
//               [material.<kind>], read by the point factory); class_porosity_width,
//               class_stress_tolerance_MPa (cells sharing one material point)
//   [solver]    method = newton | decoupled, jacobian = tangent | fd | qn, residual_atol_kPa, rtol,
//               max_newton_iterations, max_cuts, threads, continue_trials,
//               checkpoint_interval_s, petsc_options
//
// See cases/column/README.md for every key with its default and meaning.
#pragma once
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "coupling/points/factory.hpp"

namespace sscm::reservoir {

/// One block (cell) of the column, depths true vertical, positive down.
struct Block {
  int id = 0;             // 1-based, top to bottom (the log's block number when given)
  double top_m = 0.0;     // depth of the top, m
  double bottom_m = 0.0;  // depth of the bottom, m (> top)
  double porosity = 0.0;  // fraction
};

enum class JacobianKind { tangent, fd, qn };
/// newton: PETSc SNES on the nodal displacements (the Jacobian by `jacobian`); decoupled: no global
/// system, each point driven to its cells' known effective stress (exact for this statically
/// determinate column: solver.hpp).
enum class SolverMethod { newton, decoupled };

/// One row of a parameter table by porosity (coupling/points/factory.hpp).
using SurrogateRow = coupling::ParameterRow;

struct ColumnCase {
  std::string file;                 // as the user named it
  std::string text;                 // the whole case file, copied into every output
  std::filesystem::path directory;  // relative paths in the case are relative to this

  // [column]
  std::vector<Block> blocks;    // top to bottom, contiguous
  std::string porosity_source;  // "uniform" or the log file
  double grain_density_kg_m3 = coupling::grain_density().default_value;
  std::optional<double> bulk_density_kg_m3;  // overrides (1 - phi) rho_grain + phi rho_fluid
  double biot = 1.0;                         // alpha in sigma' = sigma - alpha p

  // [stress] effective stresses at the reference depth at the start date
  double stress_reference_depth_m = 0.0;
  double sigma_v_eff_ref_Pa = 0.0;
  double sigma_h_eff_ref_Pa = 0.0;
  double horizontal_ratio = 0.0;  // d sigma_h' / d sigma_v' with depth

  // [pressure]
  std::filesystem::path history_path;
  double pressure_reference_depth_m = 0.0;
  bool gas = true;                   // fluid density proportional to the reservoir pressure
  double fluid_density_kg_m3 = 0.0;  // at the start date's pressure
  std::int64_t start_day = 0, end_day = 0;
  double max_step_Pa = 0.0;
  double max_step_days =
      std::numeric_limits<double>::infinity();  // [pressure] max_step_days (none: no limit)
  std::vector<std::int64_t> output_days;
  std::int64_t rate_start_day = 0, rate_end_day = 0;  // window of strain_per_bar

  // [material]
  coupling::PointSpec material;  // kind and parameters; in-situ values are set per point
  double class_porosity_width =
      0.0;  // cells whose porosity rounds to one class share a point (0: none share)
  double class_stress_tolerance_Pa = 0.0;  // ... and whose in-situ stresses lie within this
  // [material] class_scaling_table: C_m by porosity (a parameter table's porosity and C_m_per_MPa
  // columns); a cell that shares a point strains C_m(its porosity) / C_m(the point's) times as much
  // (solver.hpp). Empty: every cell of a class strains as its point.
  std::vector<SurrogateRow> class_scaling_table;
  std::string class_scaling_file;

  // [solver]
  SolverMethod method = SolverMethod::newton;
  JacobianKind jacobian = JacobianKind::tangent;
  double residual_atol_Pa = 100.0;
  double rtol = 1e-12;
  int max_newton_iterations = 25;
  int max_cuts = 8;
  int threads = 0;  // 0: cores over ranks
  // A corrective trial goes on from the trial before it when it continues its way and the point
  // allows it (the DEM point; coupling/material_point.hpp), and the decoupled update's first
  // trial then aims short of its target (decoupled_solver.cpp).
  bool continue_trials = true;
  // A checkpoint after a converged step once this many wall seconds have passed since the last
  // (and after the last step a run takes); 0: after every step.
  double checkpoint_interval_s = 60.0;
  std::string petsc_options;
};

/// Reads and checks `path`; throws dem::config::CaseError ("<file>: <key>: <message>").
/// `overrides` are "dotted.key=TOML value" pairs (`material.kind="linear"`, `pressure.max_step_bar=2`)
/// applied to the file's text before it is checked; the text copied into the outputs is the
/// overridden one, with the overrides listed in a comment.
ColumnCase read_column_case(const std::filesystem::path& path,
                            const std::vector<std::string>& overrides = {});
/// The case text with `overrides` applied (see read_column_case); CaseError for a bad one.
std::string apply_overrides(const std::string& text, const std::string& file,
                            const std::vector<std::string>& overrides);
/// The same from text (`file` names it in messages, `directory` resolves relative paths).
ColumnCase parse_column_case(const std::string& text, const std::string& file,
                             const std::filesystem::path& directory);

}  // namespace sscm::reservoir
