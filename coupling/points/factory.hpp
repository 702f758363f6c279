// Material points by specification: what a column case names for one point (its kind and
// parameters), turned into a MaterialPoint, or restored from checkpoint() bytes in another
// process. FMU files are opened once per factory and shared by all their instances.
//
// Kinds: linear, rticm, rve (in process); fmu (any material-point FMU through the importer,
// e.g. build/fmu/sscm_rve.fmu: the same physics as `rve` with FMI 2.0 packaging).
#pragma once
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "coupling/importer/fmu.hpp"
#include "coupling/material_point.hpp"
#include "coupling/points/in_process.hpp"
#include "dem/io/case_reader.hpp"

namespace sscm::coupling {

enum class PointKind { linear, rticm, rve, fmu };
std::string_view to_string(PointKind k);

/// One row of a parameter table by porosity (`[material.linear|rticm] parameter_table`, the
/// column's class_scaling_table): the parameters at one porosity; a column not in the file keeps
/// the case's value (NaN here).
struct ParameterRow {
  double porosity = 0.0;
  double C_m_per_MPa = 0.0;
  double cmd_factor = 0.0, cmref_factor = 0.0, b = 0.0;  // rticm; NaN: the case's value
};

struct PointSpec {
  PointKind kind = PointKind::linear;
  std::string name;                // for messages and FMU instance names ("cell 12", "class 3")
  SurrogateInSitu in_situ;         // porosity and in-situ effective stresses (all kinds)
  double C_m_per_MPa = 1e-4;       // linear: eps = C_m (sigma - sigma_v0); rticm: its C_m
  rticm::Parameters rticm;         // rticm (sigma_ref_MPa is set from in_situ.sigma_v0_MPa)
  rve_fmu::PointSettings rve;      // rve (porosity, stresses set from in_situ)
  std::filesystem::path fmu_path;  // fmu
  std::vector<std::pair<std::string, double>> fmu_parameters;  // fmu: set before initialisation
  bool verbose = false;  // fmu: print its log; rve: print progress lines
  // linear, rticm: parameters by porosity (increasing), interpolated linearly at each class's
  // porosity and held at the end rows outside (fit_to_class); empty: the spec's values.
  std::vector<ParameterRow> parameter_table;
  std::string parameter_table_file;
  bool grain_sizes_by_porosity = true;  // rve: d_min, d_max from the sample porosity (the lab sweep's groups)
  std::int64_t min_grains = 0;  // rve: each class's sample holds at least this many grains (0: no floor)
};

/// Whether a spec's point is a DEM sample: the in-process RVE, or an FMU whose file name says
/// rve (the sscm_rve FMU). Used for the DEM's porosity range and for spreading points by cost.
bool is_dem(const PointSpec& spec);

class PointFactory {
 public:
  /// A point at its in-situ state (consolidating an RVE sample: minutes, or a cache hit).
  std::unique_ptr<MaterialPoint> make(const PointSpec& spec);
  /// A point at the committed state of `bytes` (checkpoint() of a point of the same spec).
  std::unique_ptr<MaterialPoint> restore(const PointSpec& spec, std::span<const std::byte> bytes);
  /// The FMU of a path, opened once (unzip, XML, dlopen). Thread-safe.
  std::shared_ptr<importer::Fmu> fmu(const std::filesystem::path& path);

 private:
  std::mutex mutex_;
  std::map<std::filesystem::path, std::shared_ptr<importer::Fmu>> fmus_;
};

/// Reads the keys of `spec.kind` from a column case's [material.<kind>] (or [material]) table `r`
/// into `spec`: linear and rticm their parameters and parameter_table, rve the point's settings
/// (read_rve_keys), min_grains and whether the grain sizes follow the porosity, fmu its file
/// (which must exist when `chosen`, the kind the case runs) and parameters. Files are relative to
/// `directory`. Throws dem::config::CaseError through `r`.
void read_point_keys(dem::config::TableReader& r, PointSpec& spec, const std::filesystem::path& directory,
                     bool chosen);

/// A parameter table, the file `file` (relative to `directory`) that key `key` of `r` names: a
/// porosity column (strictly increasing) and one or more of C_m_per_MPa, cmd_factor, cmref_factor,
/// b (the last three for rticm only), each value checked against its definition's range
/// (coupling/surrogates/parameters.hpp).
std::vector<ParameterRow> read_parameter_table(const std::filesystem::path& directory,
                                               const std::string& file, const dem::config::TableReader& r,
                                               bool rticm, std::string_view key);

/// A table's value at porosity `phi`: linear between the rows around it, the end rows outside;
/// `keep` for a column the table lacks (NaN there).
double parameter_at(const std::vector<ParameterRow>& table, double phi, double ParameterRow::*column,
                    double keep);

/// Fits `spec` to a class of cells of mean porosity `porosity`, appending what it changed to
/// spec.name: a DEM sample with correlated parameters is built inside the correlations' porosity
/// range (Fig. 9), its grain sizes follow the porosity, and its box grows to min_grains; a
/// surrogate takes its parameter_table's values. Sets spec.in_situ.porosity and returns it (the
/// porosity the point is built for).
double fit_to_class(PointSpec& spec, double porosity);

/// The grain count of the RVE sample `spec` builds at `sample_porosity`: round(expected_count) of
/// its box, the paper's times spec.rve.size_factor, as the packing generator draws it.
std::int64_t rve_sample_grains(const PointSpec& spec, double sample_porosity);

/// The relative cost of one trial of the point `spec` builds, for spreading points over ranks:
/// 1 for a linear law, 10 for RTiCM (an ODE per trial); a DEM sample its grains times a measured
/// trial time per grain (ms; about 170 for the full-size 21.5 % sample), an FMU DEM sample 1e4.
double point_cost(const PointSpec& spec);

/// The porosities the kind's points can be built for (a DEM sample: the packing generator's,
/// dem/packing/parameters.hpp); nullopt when the kind takes any.
std::optional<dem::Interval> porosity_range(const PointSpec& spec);

/// Definitions the column shares with the points (from their own headers): the grain density
/// (default and interval of a DEM sample's), the interval of in-situ effective stresses (MPa),
/// and the most threads one point may take.
const dem::Parameter& grain_density();
const dem::Interval& in_situ_stress_range();
double max_point_threads();

/// Reads the RVE point's keys from a column case's [material.rve] (or [material]) into `s`:
/// every setting of coupling/rve_fmu/point_fields.hpp but the in-situ state, with the FMU's
/// defaults and ranges (correlated_material: true, as a column spans porosities). A Table 1 key
/// given with correlated_material = true is refused. Returns whether both d_min_um and d_max_um
/// were given. Throws dem::config::CaseError through `r`.
bool read_rve_keys(dem::config::TableReader& r, rve_fmu::PointSettings& s);

/// The parameters of an FMU point: the spec's in-situ values under the schema's names, then
/// spec.fmu_parameters (which may override them).
std::vector<std::pair<std::string, double>> fmu_parameters_of(const PointSpec& spec);

}  // namespace sscm::coupling
