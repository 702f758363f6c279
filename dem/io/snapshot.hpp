// Particle snapshots of a DEM run: one HDF5 file holding every snapshot, plus an
// XDMF 3 sidecar (same stem, ".xdmf") that ParaView opens as a time series of
// point clouds (Temporal collection of Uniform grids, Polyvertex topology).
//
// HDF5 layout (all SI; every dataset has a string attribute "unit"):
//   /snapshots/NNNNNN/position         N x 3  m      (x, y, z of each particle)
//   /snapshots/NNNNNN/radius           N      m
//   /snapshots/NNNNNN/velocity         N x 3  m/s
//   /snapshots/NNNNNN/force_magnitude  N      N      (|total contact force|)
//   /snapshots/NNNNNN/id               N      int64  (stable particle id)
//   /snapshots/NNNNNN  attributes time_s (s), particle_count
//   /xdmf/vertex_index                 0..M-1 int64, M = largest N so far: the
//                                      Polyvertex connectivity the XDMF points at
//                                      (ParaView's Xdmf3 reader makes no cells
//                                      without one).
// N may change from one snapshot to the next (grains removed).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace dem::io {

class H5File;

// The state of every particle at one instant, as structure-of-arrays. All vectors
// have one entry per particle, in the same order.
struct ParticleSnapshot {
  double time_s = 0.0;                  // simulated time, s
  std::vector<std::int64_t> id;         // stable particle id
  std::vector<double> x, y, z;          // centre position, m
  std::vector<double> radius;           // m
  std::vector<double> vx, vy, vz;       // velocity, m/s
  std::vector<double> force_magnitude;  // magnitude of the summed contact force, N
};

// Writes ParticleSnapshots to `h5_path` and keeps the XDMF sidecar in step.
// The HDF5 file is held in memory and written to disk atomically by every append
// (H5File::create_atomic), so the file on disk is complete and readable whenever the run
// dies between appends or a write fails; the sidecar is replaced atomically too and names
// the HDF5 file by its bare file name, so the two can be moved together. Snapshots with no particle are
// stored in HDF5 but left out of the sidecar (an empty grid is not valid XDMF).
class SnapshotWriter {
 public:
  // Creates (truncates) `h5_path`, creating parent directories, and removes a stale
  // sidecar. Throws std::runtime_error on an HDF5 or file-system failure.
  explicit SnapshotWriter(std::filesystem::path h5_path);
  ~SnapshotWriter();
  SnapshotWriter(SnapshotWriter&&) noexcept;

  // Stores `snapshot` as the next /snapshots/NNNNNN group and rewrites the sidecar.
  // Throws std::invalid_argument if the vectors differ in length or time_s is not
  // finite, std::runtime_error on an I/O failure.
  void append(const ParticleSnapshot& snapshot);

  [[nodiscard]] std::size_t snapshot_count() const noexcept { return snapshots_.size(); }
  [[nodiscard]] const std::filesystem::path& h5_path() const noexcept { return h5_path_; }
  [[nodiscard]] const std::filesystem::path& xdmf_path() const noexcept { return xdmf_path_; }

 private:
  struct SnapshotEntry {
    std::string group_name;  // "NNNNNN"
    double time_s;
    std::size_t particle_count;
  };

  void write_xdmf() const;

  std::filesystem::path h5_path_;
  std::filesystem::path xdmf_path_;
  std::unique_ptr<H5File> file_;  // the whole file, in memory
  std::vector<SnapshotEntry> snapshots_;
  std::size_t vertex_index_count_ = 0;  // length of /xdmf/vertex_index
};

}  // namespace dem::io
