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
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "coupling/importer/fmu.hpp"
#include "coupling/material_point.hpp"
#include "coupling/points/in_process.hpp"
#include "dem/io/case_reader.hpp"

namespace sscm::coupling {

enum class PointKind { linear, rticm, rve, fmu };
std::string_view to_string(PointKind k);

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
