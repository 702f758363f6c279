// The solvers of one depletion step, behind one interface: from a predictor, find the nodal
// displacements where every block's stress is within residual_atol of equilibrium
// (ColumnProblem::largest_stress_error).
//   newton     PETSc SNES on the nodal displacements over a DMDA (newton_solver.cpp), the
//              Jacobian from the trials' tangents, finite differences or quasi-Newton;
//   decoupled  no global system: each point driven to its cells' known effective stress, which
//              the statically determinate column fixes (decoupled_solver.cpp).
// Both leave the committed states alone (every evaluation is a batch of trials), so a step that
// fails needs no rollback: the driver cuts it and tries again.
#pragma once
#include <mpi.h>

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "reservoir/column_case.hpp"
#include "reservoir/column_problem.hpp"
#include "reservoir/petsc_options.hpp"

namespace sscm::reservoir {

struct StepOutcome {
  bool converged = false;
  long iterations = 0;      // updates after the evaluation at the predictor, as SNES counts them
  std::vector<double> u_m;  // converged: the nodal displacements (every rank)
  std::optional<std::vector<double>>
      class_strains;  // converged: exact class strains, when the solver has them
  // Not converged: the last evaluation's responses, whose refusal (none: the iteration itself
  // failed), refused_class and (on the owner rank) reason say why ...
  ClassResponses refused;
  std::string failure;  // ... and, without a refusal, why the iteration failed
};

class StepSolver {
 public:
  virtual ~StepSolver() = default;
  /// Solves the step the problem is set to (ColumnProblem::set_step) from `u_start` (N+1 values,
  /// the same on every rank). Collective.
  virtual StepOutcome solve(std::span<const double> u_start) = 0;
};

/// SNES Newton; sets its PETSc defaults in `options` (a direct solve of the whole tridiagonal
/// system on every rank, so the answer does not depend on the rank count).
std::unique_ptr<StepSolver> make_newton_solver(const ColumnCase& c, ColumnProblem& problem, MPI_Comm comm,
                                               ScopedPetscOptions& options);
std::unique_ptr<StepSolver> make_decoupled_solver(const ColumnCase& c, ColumnProblem& problem);

}  // namespace sscm::reservoir
