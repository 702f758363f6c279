// The checkpoint of a column run: after every converged step, rank 0 writes the column's
// committed state, every step record so far and every material point's checkpoint bytes (sent
// to it by their owners) into one HDF5 file, checkpoint.h5 in the output folder. The file is
// built in memory and replaced atomically and durably (H5File::create_atomic: a temporary beside
// it, fsync, rename), so a run killed at any moment, or a full disk, leaves the last complete
// checkpoint; a write error is one exception naming the file.
//
// Every dataset carries the checksum of its values (content_hash.hpp), the root attributes one
// checksum over all of them, and the file records the checksum of each input file the case
// names (pressure history, porosity log, parameter and class scaling tables). A restart reads it
// back into a run of the same case file and refuses, with one line naming the file and what is
// wrong, a damaged dataset, another case text, or an input file whose content has changed since;
// then it continues as if never stopped: the records, the predictor and the points' committed
// states are the uninterrupted run's, so the outputs are bitwise equal.
#pragma once
#include <cstddef>
#include <filesystem>
#include <vector>

#include "reservoir/column_case.hpp"
#include "reservoir/column_problem.hpp"
#include "reservoir/content_hash.hpp"
#include "reservoir/step_record.hpp"

namespace sscm::reservoir {

/// The committed state of the column between steps, besides the points and the class states.
struct ColumnState {
  std::vector<double> u_m;        // nodal displacements (m), N+1
  std::vector<double> du_last_m;  // the last converged step's increment of u (m): the predictor
  double last_dp_Pa = 0.0;        // that step's change of the reservoir pressure
  std::vector<double> du_prev_m;  // the increment of the step before it (m; empty: none yet)
  double prev_dp_Pa = 0.0;        // that step's change of the reservoir pressure
  double day = 0.0;               // days from 1970-01-01
  int steps_done = 0;             // converged steps, all runs (restarts included)
  std::size_t next_planned = 0;   // index into the plan of the next target
  long newton_iterations = 0;     // all runs
};

/// Writes `folder`/checkpoint.h5 (`point_bytes` by class, as gather_point_bytes gives them on
/// rank 0; `inputs` as case_input_files gave them at the start of the run). Throws
/// std::runtime_error naming the file on a write error, leaving the previous checkpoint.
void write_checkpoint(const std::filesystem::path& folder, const ColumnCase& c,
                      const std::vector<InputFile>& inputs, const ColumnState& state,
                      const ClassStates& classes, const std::vector<StepRecord>& records,
                      const std::vector<std::vector<std::byte>>& point_bytes);

struct Checkpoint {
  ColumnState state;
  ClassStates classes;
  std::vector<StepRecord> records;
  std::vector<std::vector<std::byte>> point_bytes;  // of the requested classes, in their order
};
/// Reads `path` (every rank) for a run of `c` with `cells` cells and `classes` classes, with the
/// points' bytes of `wanted_classes`; `inputs` are the case's input files as they are now. Throws
/// std::runtime_error, one line starting "--restart: PATH", for a missing or unreadable file, an
/// older format, a dataset or attribute that does not match its checksum, a file of another case,
/// or an input file whose content differs from the one the checkpoint was written with.
Checkpoint read_checkpoint(const std::filesystem::path& path, const ColumnCase& c,
                           const std::vector<InputFile>& inputs, std::size_t cells, std::size_t classes,
                           const std::vector<int>& wanted_classes);

}  // namespace sscm::reservoir
