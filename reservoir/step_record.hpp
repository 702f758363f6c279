// One converged step of a column run, as the outputs and the checkpoint keep it, and its
// HDF5 form: one array per quantity over the steps (per-cell and per-class ones as steps x
// cells and steps x classes), written under a group of column.h5 (/steps) and checkpoint.h5
// (/records).
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "dem/io/h5.hpp"

namespace sscm::reservoir {

struct StepRecord {
  double day = 0.0;                        // end of the step (days from 1970-01-01)
  double pressure_ref_Pa = 0.0;            // reservoir pressure at the reference depth
  double total_compaction_m = 0.0;         // top displacement (base fixed)
  double residual_norm_Pa = std::nan("");  // ||F||_2 at the converged state (NaN: not recorded)
  double stress_error_Pa = std::nan("");   // its largest block stress error (the solvers' test)
  int newton_iterations = 0, cuts = 0;     // of this step; cuts of its planned step so far
  long trials = 0;                         // material-point steps of the run so far
  bool output = false;                     // lands on a requested output date
  std::vector<double> eps, sigma_v_eff_Pa, sigma_h_eff_Pa, pore_pressure_Pa;      // per cell
  std::vector<double> point_porosity, broken_grains, unbalanced, particle_steps;  // per class (NaN: no DEM)
};

/// Writes `records` under `group`; every record has `cells` cell and `classes` class values. Each
/// array carries its checksum (content_hash.hpp).
void write_records(dem::io::H5File& f, const std::string& group, const std::vector<StepRecord>& records,
                   std::size_t cells, std::size_t classes);
/// Reads what write_records wrote; DamagedFile for an array that is missing, does not match its
/// checksum or has the wrong length.
std::vector<StepRecord> read_records(const dem::io::H5File& f, const std::string& group, std::size_t cells,
                                     std::size_t classes);

}  // namespace sscm::reservoir
