// The outputs of a column run, one function per file, written by rank 0 at the end of a run
// (also after a stop: up to the last converged step):
//   compaction_log.csv  per block: cumulative strain, strain per bar over the rate window and
//                       its solver resolution, the point's broken grains, status, porosities
//   time_series.csv     per converged step: date, pressure, total compaction, Newton
//                       iterations, accepted residual, cuts, material-point steps
//   column.h5           the cells and every step record (reservoir/step_record.hpp)
//   summary.json        status, counts, timings and the time split
// Every file carries the version and the case (the case text in column.h5). Each is written
// atomically (dem/io/atomic_file.hpp): a reader sees the previous file or the whole new one, and
// a write error (a full disk) is one std::runtime_error naming the file, with no temporary left.
// The run writes summary.json last (solver.cpp), after removing an earlier run's set at its start.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "reservoir/column.hpp"
#include "reservoir/column_case.hpp"
#include "reservoir/solver.hpp"
#include "reservoir/step_record.hpp"

namespace sscm::reservoir {

/// What the files say beyond the records: the summary, where it stopped, the run's layout.
struct RunFacts {
  RunSummary summary;
  int stopped_class = -1;                // the class that stopped the run (-1: none)
  std::vector<double> class_tangent_Pa;  // the committed tangents (the rate's resolution)
  int ranks = 1, threads_per_rank = 1;
};

class ColumnOutput {
 public:
  /// All references must outlive the object; `records` holds at least the start.
  ColumnOutput(const ColumnCase& c, const ColumnGeometry& geometry, const std::vector<PointClass>& classes,
               const std::vector<StepRecord>& records, std::filesystem::path folder);

  void write_compaction_log(const RunFacts& run) const;
  void write_time_series() const;
  void write_column_h5(const RunFacts& run) const;
  void write_summary_json(const RunFacts& run) const;
  /// Runs plot_column.py on the folder; a line on stderr (unless `quiet`) when it cannot.
  void plot(bool quiet) const;

 private:
  std::vector<std::string> compaction_log_comments(const RunFacts& run, bool window_complete,
                                                   int blocks_without_dp) const;
  const StepRecord* record_at(std::int64_t day) const;

  const ColumnCase& case_;
  const ColumnGeometry& geometry_;
  const std::vector<PointClass>& classes_;
  const std::vector<StepRecord>& records_;
  std::filesystem::path folder_;
};

}  // namespace sscm::reservoir
