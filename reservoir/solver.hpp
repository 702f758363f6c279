// The column solver: the nodal vertical displacements of the column solved step by step through
// a depletion schedule, with the material points as the constitutive law (PETSc SNES over a
// DMDA, or the decoupled update). reservoir/README.md has the equations and the design.
//
// Unknowns: u_j, the downward displacement of node j (node 0 the top, node N the base, u_N = 0).
// Cell i spans nodes i and i+1; its strain (shortening positive) is eps_i = (u_i - u_{i+1}) / h_i.
// Residual (Pa), node j < N, cell-constant total stresses sigma_i = sigma'_i(eps_i) + alpha p_i(t):
//   F_0 = sigma_0 - sigma_top - g rho_0 h_0 / 2
//   F_j = sigma_j - sigma_{j-1} - g (rho_{j-1} h_{j-1} + rho_j h_j) / 2,   0 < j < N
//   F_N = k_N u_N  (the fixed base; k_N = T_{N-1} / h_{N-1} keeps the row scaled like the others)
// which is vertical equilibrium with the weight of each cell lumped half onto each of its nodes;
// its solution has at every cell the lithostatic total stress at mid-cell.
//
// A cell's effective stress comes from its class's material point at the class strain
// eps_c = sum_i w_i eps_i / s_i (thickness weights; s_i = 1 unless the case has a
// class_scaling_table, then C_m(phi_i) / C_m(phi_c): a cell strains s_i times its point), with
// the cell's own offsets:
//   sigma'_i = sigma'_c(eps_c) + (sigma_v0'_i - sigma'_c(0)) + T_c0 (eps_i / s_i - eps_c)
// The first offset makes each cell start exactly at its own in-situ stress (a DEM sample is
// consolidated only to within its equilibrium tolerance, and a shared point to the class mean);
// the second lets cells of one class differ to first order in the point's in-situ tangent T_c0,
// held fixed for the run: a tangent that moved from step to step (a DEM secant scatters by 10 %)
// would move every cell's offset strain (sigma_i - sigma_c) / T by far more than a window's
// strain. With one cell per point both are zero beyond the consolidation mismatch. Jacobian:
// dF/du from d sigma'_i / d eps_i = T_c / s_i (the trial's tangent), a tridiagonal matrix.
//
// In four parts: ColumnProblem (column_problem.hpp: displacements -> trials -> residual and
// Jacobian), the step solvers behind one interface (step_solver.hpp: SNES Newton and the
// decoupled update), the step driver here, and ColumnOutput (column_output.hpp), with the MPI
// packing (exchange.hpp) and the checkpoint (checkpoint.hpp) in files of their own. The driver's
// loop: for each step, solve_with_cuts (from the last converged increment scaled by the step's
// pressure change; a refused trial or a failed solve halves the step, up to max_cuts times);
// commit; record; checkpoint. Every residual is one batch of trials from the committed states
// (coupling's PointSet, threads over the points of a rank), so a failed try needs no rollback;
// a material failure stops the run naming the cell.
#pragma once
#include <mpi.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "coupling/material_point.hpp"
#include "reservoir/column.hpp"
#include "reservoir/column_case.hpp"
#include "reservoir/schedule.hpp"

namespace sscm::reservoir {

struct RunOptions {
  std::filesystem::path out;                     // output folder (created)
  std::optional<std::filesystem::path> restart;  // folder with a checkpoint.h5 to continue from
  int stop_after_steps = -1;                     // stop cleanly after this many converged steps (-1: no)
  bool quiet = false;                            // no progress lines
  int threads = 0;                               // threads per rank (0: the case's, else cores / ranks)
  bool plot = true;                              // run the plot script at the end
};

struct RunSummary {
  std::string status;   // ok, stopped, material_failure, too_many_cuts
  std::string message;  // the stop line when not ok
  double wall_seconds = 0.0;
  double consolidation_seconds = 0.0;             // creating the points (max over ranks)
  double trial_seconds = 0.0;                     // computing trials: the largest per rank (wall time)
  double trial_cpu_seconds = 0.0;                 // computing trials: summed over every point of every rank
  std::vector<double> rank_trial_seconds;         // each rank's trial wall time, in rank order
  std::vector<double> rank_meeting_wait_seconds;  // each rank's wait for the others (decoupled update)
  std::vector<double> point_consolidation_seconds, point_trial_seconds, point_trials;  // by class
  std::vector<double> point_trials_continued;      // by class: of point_trials, the continued ones
  std::vector<double> point_trial_particle_steps;  // by class: the trials' DEM time steps x grains
  double total_compaction_m = 0.0;
  int steps = 0, cuts = 0;
  long newton_iterations = 0;
  long material_point_steps = 0;                  // trials actually computed (memo misses), all points
  std::vector<std::string> unused_petsc_options;  // "-name value" of options nothing read
};

/// Builds a material point from a spec; the default is coupling::PointFactory::make. Tests pass
/// mocks. Called on the rank's point threads, several at once: it must be thread-safe. `restore`
/// the same from checkpoint bytes.
using PointMaker = std::function<std::unique_ptr<coupling::MaterialPoint>(const coupling::PointSpec&)>;
using PointRestorer = std::function<std::unique_ptr<coupling::MaterialPoint>(const coupling::PointSpec&,
                                                                             std::span<const std::byte>)>;

class ColumnSolver {
 public:
  /// PETSc must be initialised. Builds the geometry and the classes and creates this rank's
  /// material points (consolidating DEM samples, one at a time). Collective on `comm`.
  ColumnSolver(ColumnCase c, MPI_Comm comm, RunOptions options, PointMaker make = {},
               PointRestorer restore = {});
  ~ColumnSolver();
  ColumnSolver(const ColumnSolver&) = delete;
  ColumnSolver& operator=(const ColumnSolver&) = delete;

  /// Runs the schedule (or what is left of it after a restart) and writes the outputs.
  RunSummary run();

  const ColumnGeometry& geometry() const;
  const std::vector<PointClass>& classes() const;
  /// The residual F(u) (size N+1) of the step ending at `day` from the committed state, for
  /// tests; u is the full nodal vector. Collective.
  std::vector<double> residual(std::span<const double> u, double day);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sscm::reservoir
