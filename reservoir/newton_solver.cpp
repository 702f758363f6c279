// The SNES Newton solver of a depletion step, in the idiom of PETSc's SNES tutorials
// (src/snes/tutorials/ex2.c) in RAII form: a DMDA over the N+1 nodes, the residual and Jacobian
// callbacks below, SNESSetFromOptions so every solver choice stays a run-time option. Each
// callback gathers u to every rank and evaluates the whole column (column_problem.hpp); a
// refused trial raises SNESSetFunctionDomainError, so SNES stops and the driver cuts the step.
#include <fmt/format.h>
#include <petscdmda.h>
#include <petscsnes.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "reservoir/petsc_error.hpp"
#include "reservoir/step_solver.hpp"

namespace sscm::reservoir {
namespace {

// PETSc error codes inside C++: throw with PETSc's message (the callbacks turn exceptions back into
// codes with the exception's message).
void check(PetscErrorCode ierr, const char* what) { check_petsc(ierr, what); }

class NewtonSolver final : public StepSolver {
 public:
  NewtonSolver(const ColumnCase& c, ColumnProblem& problem, MPI_Comm comm, ScopedPetscOptions& options)
      : problem_(problem) {
    create_objects(comm);
    int size = 1;
    MPI_Comm_size(comm, &size);
    options.set_default("-ksp_type", "preonly");
    options.set_default("-pc_type", size == 1 ? "lu" : "redundant");
    if (size > 1) options.set_default("-redundant_pc_type", "lu");
    create_snes(c, comm, options);
  }
  ~NewtonSolver() override {
    if (to_all_) VecScatterDestroy(&to_all_);
    if (x_all_) VecDestroy(&x_all_);
    if (x_) VecDestroy(&x_);
    if (r_) VecDestroy(&r_);
    if (J_) MatDestroy(&J_);
    if (snes_) SNESDestroy(&snes_);
    if (da_) DMDestroy(&da_);
  }

  StepOutcome solve(std::span<const double> u_start) override {
    set_local(x_, u_start);
    last_ = ClassResponses{};
    check(SNESSolve(snes_, nullptr, x_), "SNESSolve");
    SNESConvergedReason reason = SNES_CONVERGED_ITERATING;
    PetscInt its = 0;
    check(SNESGetConvergedReason(snes_, &reason), "SNESGetConvergedReason");
    check(SNESGetIterationNumber(snes_, &its), "SNESGetIterationNumber");
    StepOutcome out;
    out.iterations = its;
    if (reason > 0) {
      out.converged = true;
      out.u_m = gather(x_);
      return out;
    }
    out.refused = last_;
    out.failure = fmt::format("SNES did not converge ({})", SNESConvergedReasons[reason]);
    return out;
  }

 private:
  void create_objects(MPI_Comm comm) {
    check(DMDACreate1d(comm, DM_BOUNDARY_NONE, static_cast<PetscInt>(problem_.nodes()), 1, 1, nullptr, &da_),
          "DMDACreate1d");
    check(DMSetFromOptions(da_), "DMSetFromOptions");
    check(DMSetUp(da_), "DMSetUp");
    check(DMCreateGlobalVector(da_, &x_), "DMCreateGlobalVector");
    check(VecDuplicate(x_, &r_), "VecDuplicate");
    check(DMCreateMatrix(da_, &J_), "DMCreateMatrix");
    check(VecScatterCreateToAll(x_, &to_all_, &x_all_), "VecScatterCreateToAll");
  }

  void create_snes(const ColumnCase& c, MPI_Comm comm, ScopedPetscOptions& options) {
    check(SNESCreate(comm, &snes_), "SNESCreate");
    check(SNESSetDM(snes_, da_), "SNESSetDM");
    check(SNESSetFunction(snes_, r_, &NewtonSolver::form_function, this), "SNESSetFunction");
    switch (c.jacobian) {
      case JacobianKind::tangent:
        check(SNESSetJacobian(snes_, J_, J_, &NewtonSolver::form_jacobian, this), "SNESSetJacobian");
        break;
      case JacobianKind::fd:
        // Finite differences through trials, coloured by the DMDA's stencil (three residuals).
        check(SNESSetJacobian(snes_, J_, J_, SNESComputeJacobianDefaultColor, nullptr), "SNESSetJacobian");
        break;
      case JacobianKind::qn:
        // L-BFGS scaled by the trial-tangent Jacobian at its start: with the identity the first
        // step would be -F in metres per pascal (1e5 m for a 1 bar residual).
        check(SNESSetType(snes_, SNESQN), "SNESSetType");
        options.set_default("-snes_qn_scale_type", "jacobian");
        check(SNESSetJacobian(snes_, J_, J_, &NewtonSolver::form_jacobian, this), "SNESSetJacobian");
        break;
    }
    // The absolute test is ColumnProblem::largest_stress_error (converged_test); SNES's own tests
    // (rtol, the step length, the iteration limit, a NaN) stay, with no absolute tolerance of its own.
    atol_Pa_ = c.residual_atol_Pa;
    check(SNESSetTolerances(snes_, 0.0, c.rtol, PETSC_DEFAULT, c.max_newton_iterations, PETSC_DEFAULT),
          "SNESSetTolerances");
    check(SNESSetConvergenceTest(snes_, &NewtonSolver::converged_test, this, nullptr),
          "SNESSetConvergenceTest");
    check(SNESSetFromOptions(snes_), "SNESSetFromOptions");
  }

  // The global vector on every rank, in node order.
  std::vector<double> gather(Vec global) {
    check(VecScatterBegin(to_all_, global, x_all_, INSERT_VALUES, SCATTER_FORWARD), "VecScatterBegin");
    check(VecScatterEnd(to_all_, global, x_all_, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
    const PetscScalar* a = nullptr;
    check(VecGetArrayRead(x_all_, &a), "VecGetArrayRead");
    std::vector<double> u(a, a + problem_.nodes());
    check(VecRestoreArrayRead(x_all_, &a), "VecRestoreArrayRead");
    return u;
  }

  // This rank's rows of `v` from the full vector `values`.
  void set_local(Vec v, std::span<const double> values) {
    PetscInt xs = 0, xm = 0;
    check(DMDAGetCorners(da_, &xs, nullptr, nullptr, &xm, nullptr, nullptr), "DMDAGetCorners");
    PetscScalar* a = nullptr;
    check(DMDAVecGetArray(da_, v, &a), "DMDAVecGetArray");
    for (PetscInt j = xs; j < xs + xm; ++j) a[j] = values[static_cast<std::size_t>(j)];
    check(DMDAVecRestoreArray(da_, v, &a), "DMDAVecRestoreArray");
  }

  // F(u): one evaluation of the column; a refusal is a domain error (SNES stops, the step is cut).
  static PetscErrorCode form_function(SNES snes, Vec X, Vec F, void* ctx) {
    auto* self = static_cast<NewtonSolver*>(ctx);
    try {
      const Evaluation e = self->problem_.evaluate(self->gather(X));
      self->last_ = e.responses;
      if (e.responses.refusal != coupling::Refusal::none) {
        PetscCall(SNESSetFunctionDomainError(snes));
        return 0;
      }
      self->set_local(F, self->problem_.residual(e));
    } catch (const std::exception& e) {
      return petsc_callback_error("form_function", e.what());
    }
    return 0;
  }

  // Converged when every block's stress is within residual_atol of equilibrium (the decoupled
  // solver's test); otherwise SNES's default test decides (rtol, step length, limits, NaN).
  static PetscErrorCode converged_test(SNES snes, PetscInt it, PetscReal xnorm, PetscReal snorm,
                                       PetscReal fnorm, SNESConvergedReason* reason, void* ctx) {
    auto* self = static_cast<NewtonSolver*>(ctx);
    try {
      Vec F = nullptr;
      PetscCall(SNESGetFunction(snes, &F, nullptr, nullptr));
      if (std::isfinite(fnorm) && ColumnProblem::largest_stress_error(self->gather(F)) <= self->atol_Pa_) {
        *reason = SNES_CONVERGED_FNORM_ABS;
        return 0;
      }
    } catch (const std::exception& e) {
      return petsc_callback_error("converged_test", e.what());
    }
    return SNESConvergedDefault(snes, it, xnorm, snorm, fnorm, reason, nullptr);
  }

  // J = dF/du: row j of F_j = sigma_j - sigma_{j-1} - ..., with d sigma_i / d u_i = k_i and
  // d sigma_i / d u_{i+1} = -k_i (ColumnProblem::cell_stiffness), and k_N on the base's row. The
  // evaluation at the residual's point is answered by the points' memos.
  static PetscErrorCode form_jacobian(SNES, Vec X, Mat A, Mat P, void* ctx) {
    auto* self = static_cast<NewtonSolver*>(ctx);
    try {
      const Evaluation e = self->problem_.evaluate(self->gather(X));
      self->last_ = e.responses;
      const std::vector<double> k = self->problem_.cell_stiffness(e);
      PetscCall(self->assemble(P, k));
      if (A != P) {
        PetscCall(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
        PetscCall(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
      }
    } catch (const std::exception& e) {
      return petsc_callback_error("form_jacobian", e.what());
    }
    return 0;
  }

  PetscErrorCode assemble(Mat P, const std::vector<double>& k) {
    const std::size_t n = problem_.cells();
    PetscInt xs = 0, xm = 0;
    PetscCall(DMDAGetCorners(da_, &xs, nullptr, nullptr, &xm, nullptr, nullptr));
    for (PetscInt j = xs; j < xs + xm; ++j) {
      const auto jj = static_cast<std::size_t>(j);
      if (jj == n) {
        PetscCall(MatSetValue(P, j, j, problem_.base_stiffness(), INSERT_VALUES));
        continue;
      }
      PetscInt cols[3];
      PetscScalar vals[3];
      PetscInt m = 0;
      if (jj > 0) cols[m] = j - 1, vals[m++] = -k[jj - 1];
      cols[m] = j, vals[m++] = k[jj] + (jj > 0 ? k[jj - 1] : 0.0);
      cols[m] = j + 1, vals[m++] = -k[jj];
      PetscCall(MatSetValues(P, 1, &j, m, cols, vals, INSERT_VALUES));
    }
    PetscCall(MatAssemblyBegin(P, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(P, MAT_FINAL_ASSEMBLY));
    return 0;
  }

  ColumnProblem& problem_;
  double atol_Pa_ = 0.0;  // every block's stress within this of equilibrium (converged_test)
  ClassResponses last_;   // of the last evaluation: its refusal stops a failed solve
  DM da_ = nullptr;
  SNES snes_ = nullptr;
  Vec x_ = nullptr, r_ = nullptr, x_all_ = nullptr;
  Mat J_ = nullptr;
  VecScatter to_all_ = nullptr;
};

}  // namespace

std::unique_ptr<StepSolver> make_newton_solver(const ColumnCase& c, ColumnProblem& problem, MPI_Comm comm,
                                               ScopedPetscOptions& options) {
  return std::make_unique<NewtonSolver>(c, problem, comm, options);
}

}  // namespace sscm::reservoir
