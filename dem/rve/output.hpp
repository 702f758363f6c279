// The output folder of one RVE run, as sscm-rve run writes it (write_run_outputs below;
// tests/dem/rve/test_output.cpp checks it on the small sample):
//   curves.csv          Rve::curves(): one row per record (every output_every steps, and every
//                       equilibrium, flag 1), the unit in each column name (MPa, s, 1); comment
//                       lines: the command and code version, the sign conventions, where the
//                       stage names are
//   results.h5          /curves: the same series (a "unit" attribute per column) with the
//                       attribute stage_names (one per line, stage index = line); /failed_grains:
//                       id, crack_a, crack_b (unit vectors, N x 3), position (m, N x 3), radius
//                       (m), time (s), axial_strain at failure; /final_contacts: the touching
//                       grain pairs at the end, id_i, id_j, normal_force (N, compressive
//                       positive), max_normal_force (N), clay_thickness_change (m),
//                       crack_length (m, eq. 6 at the largest force), indented_radius (m),
//                       contact_point (m, N x 3), attribute clay_thickness_T_c_m; /final_box: lo,
//                       hi (m); root attributes case_file, case_text, sscm_version, status
//   final_particles.h5  the final particle snapshot (+ .xdmf for ParaView; dem/io/snapshot.hpp),
//                       with the largest contact force on each grain as its force magnitude (N)
//   summary.json        the case, status, cost, final state and the protocol's results
//                       (dem/rve/protocol.hpp), units in the key names (README.md, "Conventions")
// Every file carries the case file and the code version (README.md, "Conventions").
// Every file is written atomically and durably (dem/io/atomic_file.hpp), and summary.json last:
// a folder that holds a summary.json holds the whole set, and a reader never sees part of a file.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dem/core/particles.hpp"
#include "dem/io/json.hpp"
#include "dem/io/snapshot.hpp"
#include "dem/rve/protocol.hpp"
#include "dem/rve/rve.hpp"

namespace dem::rve {

/// File names of a run's output folder (the plot script cases/lab/plot_run.py reads the same).
namespace run_files {
inline constexpr const char* curves_csv = "curves.csv";
inline constexpr const char* results_h5 = "results.h5";
inline constexpr const char* final_particles_h5 = "final_particles.h5";
inline constexpr const char* summary_json = "summary.json";
inline constexpr const char* final_particles_xdmf = "final_particles.xdmf";  // the snapshot's sidecar
inline constexpr const char* curves_png = "curves.png";                      // the plot script's figure
}  // namespace run_files

/// How a run was made, for its outputs: `command` heads curves.csv ("sscm-rve run CASE"; the code
/// version is added), `wall_seconds` is the run's wall-clock time (s), for its cost figures.
/// A run that started from a cached consolidated state (dem/rve/consolidation_cache.hpp) says so
/// and gives the particle-steps that state had cost: they belong to the run's path (the RVE's
/// counters include them) but were not computed in this process, so summary.json's speed is
/// taken over the rest.
struct RunInfo {
  std::string command;
  double wall_seconds = 0.0;
  bool consolidation_from_cache = false;
  std::int64_t restored_particle_steps = 0;
};

/// Removes the files of an earlier run from `out` (summary.json first), so that a run that fails
/// leaves no finished-looking set of another run behind. Other files in `out` stay.
void remove_run_outputs(const std::filesystem::path& out);

/// Writes the four files above into `out` (created if missing), from the RVE after its protocol
/// and the protocol's result, summary.json last. Throws std::runtime_error naming the file and
/// the reason when a file cannot be written.
void write_run_outputs(const std::filesystem::path& out, const Rve& rve, const ProtocolResult& result,
                       const RunInfo& info);

/// The single files of write_run_outputs, for writers that want only some of them.
void write_curves_csv(const std::filesystem::path& file, const Rve& rve, const std::string& command);
void write_results_h5(const std::filesystem::path& file, const Rve& rve, Status status);
void write_final_particles(const std::filesystem::path& file, const Rve& rve);
/// summary.json: particle_steps is the whole path's (restored consolidation included),
/// particle_steps_computed what this process computed, particle_steps_per_second the latter over
/// wall_seconds.
io::JsonObject run_summary(const Rve& rve, const ProtocolResult& result, const RunInfo& info);
/// The protocol's typed results as summary.json's "results" object: one key per field, with the
/// unit in its name; optional parts (a peak, a breakdown, the rates) only when present.
io::JsonObject protocol_results_json(const ProtocolResult& result);

/// The snapshot (SI) of particles `p` at time `time_s` (s), with `force_N` (N, one per particle)
/// as the force magnitude.
io::ParticleSnapshot particle_snapshot(const Particles& p, double time_s, std::vector<double> force_N);

}  // namespace dem::rve
