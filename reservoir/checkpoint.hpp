// The checkpoint of a column run: after every converged step, rank 0 writes the column's
// committed state, every step record so far and every material point's checkpoint bytes (sent
// to it by their owners) into one HDF5 file, checkpoint.h5 in the output folder, replaced
// atomically (written to a temporary name, then renamed), so a run killed at any moment leaves
// the last complete checkpoint. A restart reads it back into a run of the same case file (the
// case text is compared) and continues as if never stopped: the records, the predictor and the
// points' committed states are the uninterrupted run's, so the outputs are bitwise equal.
#pragma once
#include <cstddef>
#include <filesystem>
#include <vector>

#include "reservoir/column_case.hpp"
#include "reservoir/column_problem.hpp"
#include "reservoir/step_record.hpp"

namespace sscm::reservoir {

/// The committed state of the column between steps, besides the points and the class states.
struct ColumnState {
  std::vector<double> u_m;        // nodal displacements (m), N+1
  std::vector<double> du_last_m;  // the last converged step's increment of u (m): the predictor
  double last_dp_Pa = 0.0;        // that step's change of the reservoir pressure
  double day = 0.0;               // days from 1970-01-01
  int steps_done = 0;             // converged steps, all runs (restarts included)
  std::size_t next_planned = 0;   // index into the plan of the next target
  long newton_iterations = 0;     // all runs
};

/// Writes `folder`/checkpoint.h5 from rank 0 (`point_bytes` by class, as gather_point_bytes
/// gives them); other ranks return at once.
void write_checkpoint(const std::filesystem::path& folder, int rank, const ColumnCase& c,
                      const ColumnState& state, const ClassStates& classes,
                      const std::vector<StepRecord>& records,
                      const std::vector<std::vector<std::byte>>& point_bytes);

struct Checkpoint {
  ColumnState state;
  ClassStates classes;
  std::vector<StepRecord> records;
  std::vector<std::vector<std::byte>> point_bytes;  // of the requested classes, in their order
};
/// Reads `path` (every rank) for a run of `c` with `cells` cells and `classes` classes, with the
/// points' bytes of `wanted_classes`. Throws std::runtime_error ("--restart: ...") for a missing
/// file, a file of another case, or an older format.
Checkpoint read_checkpoint(const std::filesystem::path& path, const ColumnCase& c, std::size_t cells,
                           std::size_t classes, const std::vector<int>& wanted_classes);

}  // namespace sscm::reservoir
