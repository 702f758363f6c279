// The column solver; the equations are in solver.hpp and cases/column/README.md.
#include "reservoir/solver.hpp"

#include <fmt/format.h>
#include <petscdmda.h>
#include <petscsnes.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "coupling/points/factory.hpp"
#include "coupling/points/point_set.hpp"
#include "dem/io/case_error.hpp"
#include "dem/io/cpu.hpp"
#include "dem/io/csv.hpp"
#include "dem/io/h5.hpp"
#include "dem/io/json.hpp"
#include "dem/io/plot_script.hpp"
#include "dem/io/series.hpp"
#include "sscm_version.hpp"  // SSCM_VERSION

namespace sscm::reservoir {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// PETSc error codes inside C++: throw with the code (the callbacks turn exceptions back into codes).
void check(PetscErrorCode ierr, const char* what) {
  if (ierr) throw std::runtime_error(fmt::format("PETSc error {} in {}", static_cast<int>(ierr), what));
}

// Per-class numbers exchanged between ranks after every batch of trials (one MPI_Allreduce:
// each class is filled by its owner only, the others contribute zeros, so the sum is exact).
enum Field : int {
  f_sigma_v,
  f_sigma_h,
  f_tangent,
  f_tangent_exact,
  f_porosity,
  f_eps_vol,
  f_refusal,
  f_has_dem,
  f_broken,
  f_contacts,
  f_unbalanced,
  f_inertial,
  f_particle_steps,
  f_count
};

// One converged step, for the outputs.
struct StepRecord {
  double day = 0.0, pressure_ref_Pa = 0.0, total_compaction_m = 0.0;
  double residual_norm_Pa = std::nan("");  // ||F||_2 at the converged state (NaN: a restart file without it)
  int newton_iterations = 0, cuts = 0;
  long trials = 0;
  bool output = false;
  std::vector<double> eps, sigma_v_eff_Pa, sigma_h_eff_Pa, pore_pressure_Pa;      // per cell
  std::vector<double> point_porosity, broken_grains, unbalanced, particle_steps;  // per class (NaN: no DEM)
};

}  // namespace

struct ColumnSolver::Impl {
  // --- the problem (units in the names) -----------------------------------------------------
  ColumnCase cs;
  RunOptions options;
  MPI_Comm comm;
  int rank = 0, size = 1;
  PressureHistory history;
  ColumnGeometry geometry;
  std::vector<PointClass> classes;
  std::vector<int> local_classes;  // classes this rank owns, in class order
  std::vector<PlannedStep> plan;
  coupling::PointFactory factory;
  coupling::PointSet points{1};
  PointMaker make;
  PointRestorer restore_point;

  // --- committed state ----------------------------------------------------------------------
  std::vector<double> u_committed;      // nodal displacements (m), N+1
  std::vector<double> du_last;          // the last converged step's increment of u (m), predictor
  double last_dp_Pa = 0.0;              // its change of the reservoir pressure
  double day_committed = 0.0;           // days from 1970-01-01
  std::vector<double> class_sigma0_Pa;  // sigma'_c(0): each point's stress at the in-situ state
  std::vector<double> class_sigma_h0_Pa;
  std::vector<double> class_tangent_Pa;         // the committed tangents (fallback for a bad trial tangent)
  std::vector<double> class_offset_tangent_Pa;  // T_c of the cells' offsets: the in-situ tangent, fixed
  std::vector<StepRecord> records;
  std::size_t next_planned = 0;  // index into plan of the next target
  int steps_done = 0;            // converged steps, all runs (restart included)

  // --- the step being solved ----------------------------------------------------------------
  double day_end = 0.0, dt_s = 0.0, pressure_ref_end_Pa = 0.0;
  std::vector<double> class_data;  // classes x f_count, of the last residual
  std::vector<double> x_last;      // where the last residual was evaluated
  int refused_class = -1;
  coupling::Refusal refusal = coupling::Refusal::none;
  std::string refusal_reason;  // on the owner rank
  long newton_iterations_total = 0;

  // --- PETSc objects (RAII by the destructor) -----------------------------------------------
  DM da = nullptr;
  SNES snes = nullptr;
  Vec x = nullptr, r = nullptr, x_all = nullptr;
  Mat J = nullptr;
  VecScatter to_all = nullptr;

  double consolidation_seconds = 0.0;
  Clock::time_point started = Clock::now();

  Impl(ColumnCase c, MPI_Comm comm_, RunOptions o, PointMaker m, PointRestorer rp)
      : cs(std::move(c)),
        options(std::move(o)),
        comm(comm_),
        history(PressureHistory::read(cs.history_path)),
        make(std::move(m)),
        restore_point(std::move(rp)) {
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    geometry = build_column(cs, history);
    classes = group_cells(cs, geometry, size);
    for (std::size_t k = 0; k < classes.size(); ++k)
      if (classes[k].rank == rank) local_classes.push_back(static_cast<int>(k));
    plan = plan_steps(history, cs.start_day, cs.end_day, cs.max_step_Pa, cs.output_days);
    int threads = options.threads > 0 ? options.threads
                  : cs.threads > 0    ? cs.threads
                                      : default_point_threads();
    threads =
        std::max(1, std::min<int>(threads, static_cast<int>(std::max<std::size_t>(1, local_classes.size()))));
    points = coupling::PointSet(threads);
    if (!make) make = [this](const coupling::PointSpec& s) { return factory.make(s); };
    if (!restore_point)
      restore_point = [this](const coupling::PointSpec& s, std::span<const std::byte> b) {
        return factory.restore(s, b);
      };
    setup_petsc();
  }

  // The points' threads when neither the options nor the case set them: the cores this rank may
  // run on over the ranks on its node (coupling::default_threads).
  int default_point_threads() const {
    MPI_Comm node = MPI_COMM_NULL;
    int ranks_on_node = size;
    if (MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, rank, MPI_INFO_NULL, &node) == MPI_SUCCESS &&
        node != MPI_COMM_NULL) {
      MPI_Comm_size(node, &ranks_on_node);
      MPI_Comm_free(&node);
    }
    return coupling::default_threads(coupling::usable_cores(), ranks_on_node);
  }

  ~Impl() {
    if (to_all) VecScatterDestroy(&to_all);
    if (x_all) VecDestroy(&x_all);
    if (x) VecDestroy(&x);
    if (r) VecDestroy(&r);
    if (J) MatDestroy(&J);
    if (snes) SNESDestroy(&snes);
    if (da) DMDestroy(&da);
  }

  std::size_t cells() const { return geometry.cells.size(); }
  std::size_t nodes() const { return geometry.cells.size() + 1; }
  bool progress_on() const { return rank == 0 && !options.quiet && isatty(STDERR_FILENO); }

  // ------------------------------------------------------------------------------------------
  void setup_petsc() {
    const auto n = static_cast<PetscInt>(nodes());
    check(DMDACreate1d(comm, DM_BOUNDARY_NONE, n, 1, 1, nullptr, &da), "DMDACreate1d");
    check(DMSetFromOptions(da), "DMSetFromOptions");
    check(DMSetUp(da), "DMSetUp");
    check(DMCreateGlobalVector(da, &x), "DMCreateGlobalVector");
    check(VecDuplicate(x, &r), "VecDuplicate");
    check(DMCreateMatrix(da, &J), "DMCreateMatrix");
    check(VecScatterCreateToAll(x, &to_all, &x_all), "VecScatterCreateToAll");
    // Defaults that keep the answer independent of the rank count (a direct solve of the whole
    // tridiagonal system on every rank); the case's petsc_options, then the command line, win.
    auto set_default = [](const char* name, const char* value) {
      PetscBool has = PETSC_FALSE;
      check(PetscOptionsHasName(nullptr, nullptr, name, &has), "PetscOptionsHasName");
      if (!has) check(PetscOptionsSetValue(nullptr, name, value), "PetscOptionsSetValue");
    };
    if (!cs.petsc_options.empty()) {
      // Case options first; command-line options given at start-up take precedence.
      std::vector<std::string> words;
      std::string w;
      for (char ch : cs.petsc_options + " ") {
        if (ch == ' ' || ch == '\t') {
          if (!w.empty()) words.push_back(w), w.clear();
        } else {
          w += ch;
        }
      }
      for (std::size_t i = 0; i < words.size(); ++i) {
        if (words[i].empty() || words[i][0] != '-')
          throw dem::config::CaseError(cs.file, "solver.petsc_options",
                                       fmt::format("'{}' is not an option (options start with -)", words[i]));
        const bool has_value = i + 1 < words.size() && words[i + 1][0] != '-';
        set_default(words[i].c_str(), has_value ? words[i + 1].c_str() : nullptr);
        if (has_value) ++i;
      }
    }
    set_default("-ksp_type", "preonly");
    set_default("-pc_type", size == 1 ? "lu" : "redundant");
    if (size > 1) set_default("-redundant_pc_type", "lu");
    check(SNESCreate(comm, &snes), "SNESCreate");
    check(SNESSetDM(snes, da), "SNESSetDM");
    check(SNESSetFunction(snes, r, &Impl::form_function, this), "SNESSetFunction");
    switch (cs.jacobian) {
      case JacobianKind::tangent:
        check(SNESSetJacobian(snes, J, J, &Impl::form_jacobian, this), "SNESSetJacobian");
        break;
      case JacobianKind::fd:
        // Finite differences through trials, coloured by the DMDA's stencil (three residuals).
        check(SNESSetJacobian(snes, J, J, SNESComputeJacobianDefaultColor, nullptr), "SNESSetJacobian");
        break;
      case JacobianKind::qn:
        // L-BFGS scaled by the trial-tangent Jacobian at its start: with the identity the first
        // step would be -F in metres per pascal (1e5 m for a 1 bar residual).
        check(SNESSetType(snes, SNESQN), "SNESSetType");
        set_default("-snes_qn_scale_type", "jacobian");
        check(SNESSetJacobian(snes, J, J, &Impl::form_jacobian, this), "SNESSetJacobian");
        break;
    }
    check(SNESSetTolerances(snes, cs.residual_atol_Pa, cs.rtol, PETSC_DEFAULT, cs.max_newton_iterations,
                            PETSC_DEFAULT),
          "SNESSetTolerances");
    check(SNESSetFromOptions(snes), "SNESSetFromOptions");
  }

  // ------------------------------------------------------------------------------------------
  // The strains of the cells and of the classes for a full nodal vector.
  void strains(const double* u, std::vector<double>& eps_cell, std::vector<double>& eps_class) const {
    eps_cell.resize(cells());
    for (std::size_t i = 0; i < cells(); ++i) eps_cell[i] = (u[i] - u[i + 1]) / geometry.cells[i].thickness_m;
    eps_class.assign(classes.size(), 0.0);
    for (std::size_t k = 0; k < classes.size(); ++k)
      for (std::size_t m = 0; m < classes[k].cells.size(); ++m) {
        const auto i = static_cast<std::size_t>(classes[k].cells[m]);
        eps_class[k] += classes[k].weights[m] * eps_cell[i] / geometry.cells[i].compliance_scale;
      }
  }

  // Trials of this rank's points at the class strains of `u`, exchanged: fills class_data.
  void evaluate_points(const double* u) {
    std::vector<double> eps_cell, eps_class;
    strains(u, eps_cell, eps_class);
    evaluate_classes(eps_class);
  }

  // The same at given class strains (all classes; this rank's are computed).
  void evaluate_classes(const std::vector<double>& eps_class) {
    std::vector<double> eps_local;
    for (int k : local_classes) eps_local.push_back(eps_class[static_cast<std::size_t>(k)]);
    const std::vector<coupling::Trial> trials = points.trials(eps_local, dt_s);
    std::vector<double> mine(classes.size() * f_count, 0.0);
    refusal_reason.clear();
    for (std::size_t m = 0; m < local_classes.size(); ++m) {
      const coupling::Trial& t = trials[m];
      double* d = &mine[static_cast<std::size_t>(local_classes[m]) * f_count];
      d[f_sigma_v] = t.response.sigma_v_Pa;
      d[f_sigma_h] = t.response.sigma_h_Pa;
      d[f_tangent] = t.response.tangent_Pa;
      d[f_tangent_exact] = t.response.tangent_exact ? 1.0 : 0.0;
      d[f_porosity] = t.response.porosity;
      d[f_eps_vol] = t.response.eps_vol;
      d[f_refusal] = static_cast<double>(t.refusal);
      if (!t.ok() && refusal_reason.empty())
        refusal_reason = classes[static_cast<std::size_t>(local_classes[m])].spec.name + ": " + t.reason;
      if (t.dem) {
        d[f_has_dem] = 1.0;
        d[f_broken] = static_cast<double>(t.dem->broken_grains);
        d[f_contacts] = static_cast<double>(t.dem->contacts);
        d[f_unbalanced] = t.dem->unbalanced_ratio;
        d[f_inertial] = t.dem->inertial_number;
        d[f_particle_steps] = t.dem->particle_steps;
      }
    }
    class_data.assign(mine.size(), 0.0);
    MPI_Allreduce(mine.data(), class_data.data(), static_cast<int>(mine.size()), MPI_DOUBLE, MPI_SUM, comm);
    refused_class = -1;
    refusal = coupling::Refusal::none;
    for (std::size_t k = 0; k < classes.size(); ++k) {
      const auto code = static_cast<coupling::Refusal>(static_cast<int>(class_data[k * f_count + f_refusal]));
      if (code == coupling::Refusal::none) continue;
      // A material failure anywhere outranks a cut request.
      if (refused_class < 0 || code == coupling::Refusal::material_failure) {
        if (refusal != coupling::Refusal::material_failure) refused_class = static_cast<int>(k);
        refusal = std::max(refusal, code);
      }
    }
  }

  // The tangent the Jacobian uses for class k: the trial's when it is a positive finite number,
  // else the committed one (a DEM secant of a tiny step can be noise). The cells' offsets use
  // the fixed class_offset_tangent_Pa instead; the Jacobian's diagonal is then approximate
  // (exact: w_i T_c + (1 - w_i) T_c0), which Newton tolerates.
  double class_tangent(std::size_t k) const {
    const double t = class_data[k * f_count + f_tangent];
    return std::isfinite(t) && t > 0.0 ? t : class_tangent_Pa[k];
  }

  // Effective vertical stress of every cell from the last evaluation at nodal vector u.
  void cell_stresses(const double* u, std::vector<double>& sigma_eff,
                     std::vector<double>* sigma_h = nullptr) const {
    std::vector<double> eps_cell, eps_class;
    strains(u, eps_cell, eps_class);
    sigma_eff.resize(cells());
    if (sigma_h) sigma_h->resize(cells());
    for (std::size_t i = 0; i < cells(); ++i) {
      const Cell& cell = geometry.cells[i];
      const auto k = static_cast<std::size_t>(cell.point_class);
      sigma_eff[i] = class_data[k * f_count + f_sigma_v] + (cell.sigma_v0_eff_Pa - class_sigma0_Pa[k]) +
                     class_offset_tangent_Pa[k] * (eps_cell[i] / cell.compliance_scale - eps_class[k]);
      if (sigma_h)
        (*sigma_h)[i] = class_data[k * f_count + f_sigma_h] + (cell.sigma_h0_eff_Pa - class_sigma_h0_Pa[k]);
    }
  }

  // Gathers the global vector to every rank (x_all).
  const double* gather(Vec global) {
    check(VecScatterBegin(to_all, global, x_all, INSERT_VALUES, SCATTER_FORWARD), "VecScatterBegin");
    check(VecScatterEnd(to_all, global, x_all, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
    const PetscScalar* a = nullptr;
    check(VecGetArrayRead(x_all, &a), "VecGetArrayRead");
    x_last.assign(a, a + nodes());
    check(VecRestoreArrayRead(x_all, &a), "VecRestoreArrayRead");
    return x_last.data();
  }

  // F(u) for all nodes, from class_data evaluated at u.
  void residual_values(const double* u, std::vector<double>& F) const {
    std::vector<double> sigma_eff;
    cell_stresses(u, sigma_eff);
    const std::size_t n = cells();
    std::vector<double> sigma(n);
    for (std::size_t i = 0; i < n; ++i)
      sigma[i] = sigma_eff[i] + geometry.biot * geometry.pore_pressure_Pa(i, pressure_ref_end_Pa);
    auto half_weight = [&](std::size_t i) {
      const Cell& c = geometry.cells[i];
      return 0.5 * gravity_m_s2 * c.bulk_density_kg_m3 * c.thickness_m;
    };
    F.assign(n + 1, 0.0);
    F[0] = sigma[0] - geometry.sigma_top_Pa - half_weight(0);
    for (std::size_t j = 1; j < n; ++j) F[j] = sigma[j] - sigma[j - 1] - half_weight(j - 1) - half_weight(j);
    F[n] = base_stiffness() * u[n];
  }

  // ||F(u)||_2 (Pa) from the class data evaluated at u, summed in node order on every rank (the
  // same on every rank layout, unlike a parallel VecNorm): at a converged step, the residual the
  // Newton test accepted.
  double residual_norm(const double* u) const {
    std::vector<double> F;
    residual_values(u, F);
    double norm2 = 0.0;
    for (double f : F) norm2 += f * f;
    return std::sqrt(norm2);
  }

  double base_stiffness() const {
    const Cell& base = geometry.cells.back();
    return class_tangent_Pa[static_cast<std::size_t>(base.point_class)] /
           (base.thickness_m * base.compliance_scale);
  }

  static PetscErrorCode form_function(SNES snes, Vec X, Vec F, void* ctx) {
    auto* self = static_cast<Impl*>(ctx);
    try {
      const double* u = self->gather(X);
      self->evaluate_points(u);
      if (self->refusal != coupling::Refusal::none) {
        PetscCall(SNESSetFunctionDomainError(snes));
        return 0;
      }
      std::vector<double> values;
      self->residual_values(u, values);
      PetscInt xs = 0, xm = 0;
      PetscCall(DMDAGetCorners(self->da, &xs, nullptr, nullptr, &xm, nullptr, nullptr));
      PetscScalar* f = nullptr;
      PetscCall(DMDAVecGetArray(self->da, F, &f));
      for (PetscInt j = xs; j < xs + xm; ++j) f[j] = values[static_cast<std::size_t>(j)];
      PetscCall(DMDAVecRestoreArray(self->da, F, &f));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "sscm-column: %s\n", e.what());
      return PETSC_ERR_LIB;
    }
    return 0;
  }

  // J = dF/du: row j of F_j = sigma_j - sigma_{j-1} - ..., with d sigma_i / d u_i = T_i / h_i and
  // d sigma_i / d u_{i+1} = -T_i / h_i.
  static PetscErrorCode form_jacobian(SNES, Vec X, Mat A, Mat P, void* ctx) {
    auto* self = static_cast<Impl*>(ctx);
    try {
      // The Jacobian comes after a residual at the same point (then this is a memo hit), but
      // check: a line search may have moved on.
      std::vector<double> before = self->x_last;
      const double* u = self->gather(X);
      if (!std::equal(before.begin(), before.end(), self->x_last.begin()) || self->class_data.empty())
        self->evaluate_points(u);
      const std::size_t n = self->cells();
      std::vector<double> k(n);
      for (std::size_t i = 0; i < n; ++i)
        k[i] = self->class_tangent(static_cast<std::size_t>(self->geometry.cells[i].point_class)) /
               (self->geometry.cells[i].thickness_m * self->geometry.cells[i].compliance_scale);
      PetscInt xs = 0, xm = 0;
      PetscCall(DMDAGetCorners(self->da, &xs, nullptr, nullptr, &xm, nullptr, nullptr));
      for (PetscInt j = xs; j < xs + xm; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        if (jj == n) {
          const PetscScalar v = self->base_stiffness();
          PetscCall(MatSetValue(P, j, j, v, INSERT_VALUES));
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
      if (A != P) {
        PetscCall(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
        PetscCall(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "sscm-column: %s\n", e.what());
      return PETSC_ERR_LIB;
    }
    return 0;
  }

  // ------------------------------------------------------------------------------------------
  // The decoupled update (method = decoupled). The column is statically determinate: whatever
  // the strains, equilibrium fixes every cell's total stress (lithostatic at mid-cell), so its
  // effective stress at the step's end is known, S_i = sigma_i - alpha p_i(t). With the offsets of
  // solver.hpp, the thickness-weighted mean over a class gives one scalar equation per point,
  //   sigma'_c(eps_c) = sum_i w_i (S_i - sigma_v0'_i) + sigma'_c(0),
  // solved by a Newton iteration on eps_c with the trial's tangent, each class on its own (a
  // class that has converged is not trialled again); the cells then take
  //   eps_i = s_i (eps_c + (S_i - sigma_v0'_i + sigma'_c(0) - sigma'_c*) / T_c0),
  // whose weighted mean of eps_i / s_i is eps_c exactly, and u follows from the base up. It stops when the
  // residual of the coupled equations, ||F(u)||_2, is below residual_atol (the Newton test), for
  // which every class within atol / (2 sqrt(N + 1)) suffices. Fills x; `solved_eps_class` keeps
  // the exact class strains for the commit. Returns the iterations (updates after the first
  // evaluation at the predictor, as SNES counts them), or -1 when the iteration did not converge
  // (the step is cut); a refusal sets `refusal`.
  std::vector<double> solved_eps_class;
  int solve_decoupled(const double* u_start) {
    const std::size_t n = cells(), nk = classes.size();
    // Effective stress targets of the cells at the step's end: the lithostatic total stress at
    // mid-cell (the residual F = 0 row by row, Cell::sigma_v_total_Pa) less alpha p_i(t).
    std::vector<double> target(n);
    for (std::size_t i = 0; i < n; ++i)
      target[i] = geometry.cells[i].sigma_v_total_Pa -
                  geometry.biot * geometry.pore_pressure_Pa(i, pressure_ref_end_Pa);
    std::vector<double> class_target(nk, 0.0);
    for (std::size_t k = 0; k < nk; ++k) {
      for (std::size_t m = 0; m < classes[k].cells.size(); ++m) {
        const auto i = static_cast<std::size_t>(classes[k].cells[m]);
        class_target[k] += classes[k].weights[m] * (target[i] - geometry.cells[i].sigma_v0_eff_Pa);
      }
      class_target[k] += class_sigma0_Pa[k];
    }
    std::vector<double> eps_cell, eps_c;
    strains(u_start, eps_cell, eps_c);  // the predictor's class strains
    const double class_tol = cs.residual_atol_Pa / (2.0 * std::sqrt(static_cast<double>(nodes())));
    // Brackets of each class's root from the residual signs seen (the stress rises with the
    // strain): a Newton update that leaves them is replaced by their midpoint, and the tangent is
    // held at no less than half the committed one, so that one soft trial (a secant across a
    // rearrangement) cannot send the next trial far past the root, where a fragile sample may
    // break down on a path the converged step never takes.
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> lo(nk, -inf), hi(nk, inf);
    std::vector<double> u(nodes());
    for (int it = 0; it <= cs.max_newton_iterations; ++it) {
      evaluate_classes(eps_c);
      if (refusal != coupling::Refusal::none) return -1;
      // The cells' strains for these class strains (the offsets put each cell on its target
      // when its point is on the class target), integrated from the fixed base.
      for (std::size_t i = 0; i < n; ++i) {
        const auto k = static_cast<std::size_t>(geometry.cells[i].point_class);
        eps_cell[i] =
            geometry.cells[i].compliance_scale * (eps_c[k] + (target[i] - geometry.cells[i].sigma_v0_eff_Pa +
                                                              class_sigma0_Pa[k] - class_target[k]) /
                                                                 class_offset_tangent_Pa[k]);
      }
      u[n] = 0.0;
      for (std::size_t i = n; i-- > 0;) u[i] = u[i + 1] + eps_cell[i] * geometry.cells[i].thickness_m;
      x_last = u;
      if (residual_norm(u.data()) <= cs.residual_atol_Pa) {
        solved_eps_class = eps_c;
        PetscInt xs = 0, xm = 0;
        check(DMDAGetCorners(da, &xs, nullptr, nullptr, &xm, nullptr, nullptr), "DMDAGetCorners");
        PetscScalar* a = nullptr;
        check(DMDAVecGetArray(da, x, &a), "DMDAVecGetArray");
        for (PetscInt j = xs; j < xs + xm; ++j) a[j] = u[static_cast<std::size_t>(j)];
        check(DMDAVecRestoreArray(da, x, &a), "DMDAVecRestoreArray");
        return it;
      }
      for (std::size_t k = 0; k < nk; ++k) {
        const double r = class_data[k * f_count + f_sigma_v] - class_target[k];
        if (!(std::abs(r) > class_tol)) continue;
        (r > 0.0 ? hi[k] : lo[k]) = eps_c[k];
        double next = eps_c[k] - r / std::max(class_tangent(k), 0.5 * class_tangent_Pa[k]);
        if (std::isfinite(lo[k]) && std::isfinite(hi[k]) && !(next > lo[k] && next < hi[k]))
          next = 0.5 * (lo[k] + hi[k]);
        eps_c[k] = next;
      }
    }
    return -1;
  }

  // ------------------------------------------------------------------------------------------
  bool points_created = false;
  void create_points() {
    points_created = true;
    const auto t0 = Clock::now();
    for (int k : local_classes) {
      const PointClass& pc = classes[static_cast<std::size_t>(k)];
      if (progress_on())
        std::fprintf(stderr, "creating %s (%s)\n", pc.spec.name.c_str(),
                     std::string(to_string(pc.spec.kind)).c_str());
      try {
        points.add(make(pc.spec));
      } catch (const std::exception& e) {
        throw std::runtime_error(
            fmt::format("{}: the material point could not be created: {}", pc.spec.name, e.what()));
      }
    }
    double secs = seconds_since(t0);
    MPI_Allreduce(&secs, &consolidation_seconds, 1, MPI_DOUBLE, MPI_MAX, comm);
  }

  // The committed responses of every class (after creation or restore), exchanged.
  void gather_committed() {
    std::vector<double> mine(classes.size() * 3, 0.0), all(classes.size() * 3, 0.0);
    for (std::size_t m = 0; m < local_classes.size(); ++m) {
      const auto& resp = points[m].committed().response;
      const auto k = static_cast<std::size_t>(local_classes[m]);
      mine[3 * k] = resp.sigma_v_Pa;
      mine[3 * k + 1] = resp.sigma_h_Pa;
      mine[3 * k + 2] = resp.tangent_Pa;
    }
    MPI_Allreduce(mine.data(), all.data(), static_cast<int>(all.size()), MPI_DOUBLE, MPI_SUM, comm);
    class_tangent_Pa.resize(classes.size());
    for (std::size_t k = 0; k < classes.size(); ++k) {
      const double t = all[3 * k + 2];
      class_tangent_Pa[k] =
          std::isfinite(t) && t > 0.0 ? t : (class_tangent_Pa[k] > 0.0 ? class_tangent_Pa[k] : 1e10);
    }
    if (class_sigma0_Pa.empty()) {
      class_sigma0_Pa.resize(classes.size());
      class_sigma_h0_Pa.resize(classes.size());
      for (std::size_t k = 0; k < classes.size(); ++k) {
        class_sigma0_Pa[k] = all[3 * k];
        class_sigma_h0_Pa[k] = all[3 * k + 1];
      }
      class_offset_tangent_Pa = class_tangent_Pa;  // the in-situ tangents, held for the run
    }
  }

  void start_step(double day) {
    day_end = day;
    dt_s = (day - day_committed) * 86400.0;
    pressure_ref_end_Pa = history.pressure_Pa(day);
  }

  StepRecord record(const double* u, double day, int its, int cuts, long trials, bool output,
                    double residual_norm_Pa) {
    StepRecord s;
    s.day = day;
    s.residual_norm_Pa = residual_norm_Pa;
    s.pressure_ref_Pa = history.pressure_Pa(day);
    s.total_compaction_m = u[0] - u[cells()];
    s.newton_iterations = its;
    s.cuts = cuts;
    s.trials = trials;
    s.output = output;
    std::vector<double> eps_class;
    strains(u, s.eps, eps_class);
    cell_stresses(u, s.sigma_v_eff_Pa, &s.sigma_h_eff_Pa);
    for (std::size_t i = 0; i < cells(); ++i)
      s.pore_pressure_Pa.push_back(geometry.pore_pressure_Pa(i, s.pressure_ref_Pa));
    const double nan = std::nan("");
    for (std::size_t k = 0; k < classes.size(); ++k) {
      const double* d = &class_data[k * f_count];
      s.point_porosity.push_back(d[f_porosity]);
      const bool dem = d[f_has_dem] != 0.0;
      s.broken_grains.push_back(dem ? d[f_broken] : nan);
      s.unbalanced.push_back(dem ? d[f_unbalanced] : nan);
      s.particle_steps.push_back(dem ? d[f_particle_steps] : nan);
    }
    return s;
  }

  // The state at the in-situ start as the first record (no step).
  void record_start() {
    u_committed.assign(nodes(), 0.0);
    day_committed = static_cast<double>(cs.start_day);
    start_step(day_committed);
    dt_s = 0.0;
    evaluate_points(u_committed.data());  // trial(0, 0): the committed states themselves
    records.push_back(
        record(u_committed.data(), day_committed, 0, 0, 0, true, residual_norm(u_committed.data())));
  }

  long trials_before_restart = 0;  // material-point steps of the runs before a restart
  long total_trials() const {
    long mine = 0, all = 0;
    for (std::size_t m = 0; m < points.size(); ++m) mine += points[m].trials_computed();
    MPI_Allreduce(&mine, &all, 1, MPI_LONG, MPI_SUM, comm);
    return trials_before_restart + all;
  }
  // Seconds computing trials: summed over every point and rank (CPU time of the points), and the
  // largest per rank (the wall time the trials took, the figure of the time split).
  double total_trial_seconds(MPI_Op op = MPI_SUM) const {
    double mine = 0.0, all = 0.0;
    for (std::size_t m = 0; m < points.size(); ++m) mine += points[m].trial_seconds();
    MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE, op, comm);
    return all;
  }

  // The reason of the refused class, from its owner rank to everyone.
  std::string shared_reason() {
    const int owner = refused_class >= 0 ? classes[static_cast<std::size_t>(refused_class)].rank : 0;
    int len = rank == owner ? static_cast<int>(refusal_reason.size()) : 0;
    MPI_Bcast(&len, 1, MPI_INT, owner, comm);
    std::string s(static_cast<std::size_t>(len), ' ');
    if (rank == owner) s = refusal_reason;
    if (len > 0) MPI_Bcast(s.data(), len, MPI_CHAR, owner, comm);
    return s;
  }

  // The cells of the refused class, with depth, date and pressure: the stop line.
  std::string stop_line(const char* what, const std::string& reason) {
    std::string where;
    if (refused_class >= 0) {
      for (int i : classes[static_cast<std::size_t>(refused_class)].cells)
        where += (where.empty() ? "" : ", ") + describe_cell(geometry.cells[static_cast<std::size_t>(i)]);
    }
    return fmt::format("{} in {} on {} at reservoir pressure {:.2f} bar (step from {}): {}", what,
                       where.empty() ? "the column" : where,
                       format_date(static_cast<std::int64_t>(std::floor(day_end))),
                       pressure_ref_end_Pa * 1e-5,
                       format_date(static_cast<std::int64_t>(std::floor(day_committed))), reason);
  }

  // ------------------------------------------------------------------------------------------
  RunSummary run() {
    RunSummary summary;
    std::filesystem::create_directories(options.out);
    if (options.restart) {
      load_checkpoint(*options.restart / "checkpoint.h5");
    } else if (!points_created) {
      create_points();
      gather_committed();
      record_start();
    }
    // Pressure change done by the end of each planned step (|dp| summed): the progress measure.
    std::vector<double> dp_done(plan.size());
    double p_prev = history.pressure_Pa(static_cast<double>(cs.start_day)), sum_dp = 0.0;
    for (std::size_t k = 0; k < plan.size(); ++k) {
      sum_dp += std::abs(plan[k].pressure_Pa - p_prev);
      p_prev = plan[k].pressure_Pa;
      dp_done[k] = sum_dp;
    }
    const std::size_t first_planned = next_planned;  // after a restart, this run's share starts here
    int steps_this_run = 0;
    summary.status = "ok";
    const auto run_started = Clock::now();
    while (next_planned < plan.size()) {
      if (options.stop_after_steps >= 0 && steps_this_run >= options.stop_after_steps) {
        summary.status = "stopped";
        summary.message =
            fmt::format("stopped after {} converged steps (--stop-after-steps); continue with --restart {}",
                        steps_this_run, options.out.string());
        break;
      }
      const PlannedStep& target = plan[next_planned];
      double day_try = target.day;
      int cuts = 0;
      bool done = false;
      while (!done) {
        start_step(day_try);
        {
          PetscInt xs = 0, xm = 0;
          check(DMDAGetCorners(da, &xs, nullptr, nullptr, &xm, nullptr, nullptr), "DMDAGetCorners");
          PetscScalar* a = nullptr;
          check(DMDAVecGetArray(da, x, &a), "DMDAVecGetArray");
          // Predictor: the last converged increment scaled by this step's pressure change (the
          // response changes slowly along a history); Newton starts from there, not from the
          // committed state. Saves iterations of costly points; the answer is the same equilibrium.
          const double dp = pressure_ref_end_Pa - history.pressure_Pa(day_committed);
          const double scale = last_dp_Pa != 0.0 && !du_last.empty() ? dp / last_dp_Pa : 0.0;
          for (PetscInt j = xs; j < xs + xm; ++j) {
            const auto jj = static_cast<std::size_t>(j);
            a[j] = u_committed[jj] + (scale != 0.0 ? scale * du_last[jj] : 0.0);
          }
          check(DMDAVecRestoreArray(da, x, &a), "DMDAVecRestoreArray");
        }
        refusal = coupling::Refusal::none;
        refused_class = -1;
        SNESConvergedReason reason = SNES_CONVERGED_ITERATING;
        PetscInt its = 0;
        const bool decoupled = cs.method == SolverMethod::decoupled;
        if (decoupled) {
          const int n_its = solve_decoupled(gather(x));
          its = n_its >= 0 ? n_its : cs.max_newton_iterations;
          reason = n_its >= 0                           ? SNES_CONVERGED_FNORM_ABS
                   : refusal != coupling::Refusal::none ? SNES_DIVERGED_FUNCTION_DOMAIN
                                                        : SNES_DIVERGED_MAX_IT;
        } else {
          check(SNESSolve(snes, nullptr, x), "SNESSolve");
          check(SNESGetConvergedReason(snes, &reason), "SNESGetConvergedReason");
          check(SNESGetIterationNumber(snes, &its), "SNESGetIterationNumber");
        }
        newton_iterations_total += its;
        if (reason > 0) {
          const double* u = gather(x);
          // Commit at the converged strains; the last residual was at them, so these are memo
          // hits (the decoupled update keeps its class strains exactly, not as differences of u).
          std::vector<double> eps_cell, eps_class, eps_local;
          strains(u, eps_cell, eps_class);
          if (decoupled) eps_class = solved_eps_class;
          evaluate_classes(eps_class);
          const double accepted_residual = residual_norm(u);
          for (int k : local_classes) eps_local.push_back(eps_class[static_cast<std::size_t>(k)]);
          points.commit(eps_local, dt_s);
          gather_committed();
          const bool landed = day_try == target.day;
          records.push_back(record(u, day_try, static_cast<int>(its), cuts, total_trials(),
                                   landed && target.output, accepted_residual));
          du_last.resize(nodes());
          for (std::size_t j = 0; j < nodes(); ++j) du_last[j] = u[j] - u_committed[j];
          last_dp_Pa = pressure_ref_end_Pa - history.pressure_Pa(day_committed);
          u_committed.assign(u, u + nodes());
          day_committed = day_try;
          ++steps_done;
          ++steps_this_run;
          if (landed) {
            ++next_planned;
            done = true;
          } else {
            day_try = target.day;  // the rest of the planned step, whole again
          }
          write_checkpoint();
          report_progress(run_started, dp_done, first_planned);
          continue;
        }
        if (refusal == coupling::Refusal::material_failure) {
          summary.status = "material_failure";
          summary.message = stop_line("material failure", shared_reason());
          break;
        }
        const std::string why = refusal == coupling::Refusal::cut_increment ? shared_reason()
                                : cs.method == SolverMethod::decoupled
                                    ? fmt::format("the decoupled update did not converge in {} iterations",
                                                  cs.max_newton_iterations)
                                    : fmt::format("SNES did not converge ({})", SNESConvergedReasons[reason]);
        if (++cuts > cs.max_cuts) {
          summary.status = "too_many_cuts";
          summary.message = stop_line(fmt::format("no convergence after {} cuts", cs.max_cuts).c_str(), why);
          break;
        }
        ++summary.cuts;
        if (rank == 0 && !options.quiet)
          std::fprintf(stderr, "step to %s refused (%s); cutting it in half\n",
                       format_date(static_cast<std::int64_t>(std::floor(day_try))).c_str(), why.c_str());
        day_try = day_committed + 0.5 * (day_try - day_committed);
      }
      if (summary.status != "ok") break;
    }
    if (progress_on()) std::fprintf(stderr, "\n");
    summary.steps = steps_done;
    summary.newton_iterations = newton_iterations_total;
    summary.material_point_steps = total_trials();
    summary.trial_seconds = total_trial_seconds(MPI_MAX);
    summary.trial_cpu_seconds = total_trial_seconds(MPI_SUM);
    summary.consolidation_seconds = consolidation_seconds;
    summary.total_compaction_m = records.back().total_compaction_m;
    summary.wall_seconds = seconds_since(started);
    if (rank == 0) write_outputs(summary);
    return summary;
  }

  // Time left from the share of this run's pressure change done so far (steps when it is none).
  void report_progress(Clock::time_point run_started, const std::vector<double>& dp_done,
                       std::size_t first_planned) {
    if (!progress_on()) return;
    auto at = [&](std::size_t n) { return n == 0 ? 0.0 : dp_done[n - 1]; };  // |dp| of the first n steps
    const double total = at(plan.size()) - at(first_planned), done = at(next_planned) - at(first_planned);
    const double frac = total > 0.0
                            ? done / total
                            : static_cast<double>(next_planned - first_planned) /
                                  static_cast<double>(std::max<std::size_t>(1, plan.size() - first_planned));
    const double elapsed = seconds_since(run_started);
    const double left = frac > 0.0 ? elapsed * (1.0 - frac) / frac : 0.0;
    const StepRecord& s = records.back();
    std::fprintf(
        stderr,
        "\r%s  p = %7.2f bar  step %zu/%zu  Newton %d  point steps %ld  compaction %.4f m  ~%.0f s left   ",
        format_date(static_cast<std::int64_t>(std::floor(s.day))).c_str(), s.pressure_ref_Pa * 1e-5,
        next_planned, plan.size(), s.newton_iterations, s.trials, s.total_compaction_m, left);
    std::fflush(stderr);
  }

  // ------------------------------------------------------------------------------------------
  // Checkpoint: the column state, every record so far and every point's checkpoint bytes, in
  // one HDF5 file written by rank 0 (points' bytes are sent to it), replaced atomically.
  std::vector<std::vector<std::byte>> gather_point_bytes() {
    std::vector<std::vector<std::byte>> all(classes.size());
    for (std::size_t k = 0; k < classes.size(); ++k) {
      const int owner = classes[k].rank;
      std::vector<std::byte> bytes;
      if (rank == owner) {
        const auto m = static_cast<std::size_t>(
            std::find(local_classes.begin(), local_classes.end(), static_cast<int>(k)) -
            local_classes.begin());
        bytes = points[m].checkpoint();
      }
      if (owner != 0) {
        long n = static_cast<long>(bytes.size());
        if (rank == owner) {
          MPI_Send(&n, 1, MPI_LONG, 0, 1, comm);
          MPI_Send(bytes.data(), static_cast<int>(n), MPI_BYTE, 0, 2, comm);
        } else if (rank == 0) {
          MPI_Recv(&n, 1, MPI_LONG, owner, 1, comm, MPI_STATUS_IGNORE);
          bytes.resize(static_cast<std::size_t>(n));
          MPI_Recv(bytes.data(), static_cast<int>(n), MPI_BYTE, owner, 2, comm, MPI_STATUS_IGNORE);
        }
      }
      if (rank == 0) all[k] = std::move(bytes);
    }
    return all;
  }

  void write_records(dem::io::H5File& f, const std::string& group) const {
    const std::size_t ns = records.size(), nc = cells(), nk = classes.size();
    std::vector<double> day, p, comp, res, its, cuts, trials, output;
    std::vector<double> eps, sv, sh, pp, por, broken, unb, psteps;
    for (const auto& s : records) {
      day.push_back(s.day);
      p.push_back(s.pressure_ref_Pa);
      comp.push_back(s.total_compaction_m);
      res.push_back(s.residual_norm_Pa);
      its.push_back(s.newton_iterations);
      cuts.push_back(s.cuts);
      trials.push_back(static_cast<double>(s.trials));
      output.push_back(s.output ? 1.0 : 0.0);
      eps.insert(eps.end(), s.eps.begin(), s.eps.end());
      sv.insert(sv.end(), s.sigma_v_eff_Pa.begin(), s.sigma_v_eff_Pa.end());
      sh.insert(sh.end(), s.sigma_h_eff_Pa.begin(), s.sigma_h_eff_Pa.end());
      pp.insert(pp.end(), s.pore_pressure_Pa.begin(), s.pore_pressure_Pa.end());
      por.insert(por.end(), s.point_porosity.begin(), s.point_porosity.end());
      broken.insert(broken.end(), s.broken_grains.begin(), s.broken_grains.end());
      unb.insert(unb.end(), s.unbalanced.begin(), s.unbalanced.end());
      psteps.insert(psteps.end(), s.particle_steps.begin(), s.particle_steps.end());
    }
    f.write_array(group, "day", day, {}, "d (days from 1970-01-01)");
    f.write_array(group, "reservoir_pressure", p, {}, "Pa");
    f.write_array(group, "total_compaction", comp, {}, "m");
    f.write_array(group, "residual_norm", res, {}, "Pa (||F||_2 at the converged state)");
    f.write_array(group, "newton_iterations", its, {}, "");
    f.write_array(group, "cuts", cuts, {}, "");
    f.write_array(group, "material_point_steps", trials, {}, "");
    f.write_array(group, "output_date", output, {}, "");
    f.write_array(group, "strain", eps, {ns, nc}, "1 (shortening positive)");
    f.write_array(group, "sigma_v_eff", sv, {ns, nc}, "Pa");
    f.write_array(group, "sigma_h_eff", sh, {ns, nc}, "Pa");
    f.write_array(group, "pore_pressure", pp, {ns, nc}, "Pa");
    f.write_array(group, "point_porosity", por, {ns, nk}, "1");
    f.write_array(group, "point_broken_grains", broken, {ns, nk}, "(NaN: not a DEM point)");
    f.write_array(group, "point_unbalanced_ratio", unb, {ns, nk}, "1");
    f.write_array(group, "point_particle_steps", psteps, {ns, nk}, "");
  }

  void write_checkpoint() {
    const auto bytes = gather_point_bytes();
    if (rank != 0) return;
    const auto path = options.out / "checkpoint.h5";
    const auto tmp = options.out / fmt::format("checkpoint.h5.tmp{}", ::getpid());
    {
      dem::io::H5File f(tmp);
      f.write_attribute("/", "case_text", cs.text);
      f.write_attribute("/", "version", std::string_view(SSCM_VERSION));
      f.write_attribute("/", "steps_done", static_cast<std::int64_t>(steps_done));
      f.write_attribute("/", "next_planned", static_cast<std::int64_t>(next_planned));
      f.write_attribute("/", "day_committed", day_committed);
      f.write_attribute("/", "newton_iterations", static_cast<std::int64_t>(newton_iterations_total));
      f.write_array("/", "u", u_committed, {}, "m");
      f.write_array("/", "du_last", du_last.empty() ? std::vector<double>(nodes(), 0.0) : du_last, {}, "m");
      f.write_attribute("/", "last_dp_Pa", last_dp_Pa);
      f.write_array("/", "class_sigma0", class_sigma0_Pa, {}, "Pa");
      f.write_array("/", "class_sigma_h0", class_sigma_h0_Pa, {}, "Pa");
      f.write_array("/", "class_tangent", class_tangent_Pa, {}, "Pa");
      f.write_array("/", "class_offset_tangent", class_offset_tangent_Pa, {}, "Pa");
      write_records(f, "/records");
      for (std::size_t k = 0; k < classes.size(); ++k)
        f.write_bytes("/points", fmt::format("{:06d}", k), bytes[k]);
      f.close();
    }
    std::filesystem::rename(tmp, path);
  }

  void load_checkpoint(const std::filesystem::path& path) {
    if (!std::filesystem::is_regular_file(path))
      throw std::runtime_error(fmt::format("--restart: no checkpoint at {}", path.string()));
    const auto f = dem::io::H5File::open_read(path);
    if (f.read_string_attribute("/", "case_text") != cs.text)
      throw std::runtime_error(fmt::format("--restart: {} was written for another case file", path.string()));
    steps_done = static_cast<int>(f.read_int64_attribute("/", "steps_done"));
    next_planned = static_cast<std::size_t>(f.read_int64_attribute("/", "next_planned"));
    day_committed = f.read_double_attribute("/", "day_committed");
    newton_iterations_total = static_cast<long>(f.read_int64_attribute("/", "newton_iterations"));
    u_committed = f.read_doubles("/u");
    du_last = f.read_doubles("/du_last");
    last_dp_Pa = f.read_double_attribute("/", "last_dp_Pa");
    class_sigma0_Pa = f.read_doubles("/class_sigma0");
    class_sigma_h0_Pa = f.read_doubles("/class_sigma_h0");
    class_tangent_Pa = f.read_doubles("/class_tangent");
    if (!f.exists("/class_offset_tangent"))
      throw std::runtime_error(
          fmt::format("--restart: {} was written by an older sscm-column (no /class_offset_tangent, "
                      "the fixed tangent of a class's offsets); run the case from its start",
                      path.string()));
    class_offset_tangent_Pa = f.read_doubles("/class_offset_tangent");
    // Records.
    const auto day = f.read_doubles("/records/day");
    const auto p = f.read_doubles("/records/reservoir_pressure");
    const auto comp = f.read_doubles("/records/total_compaction");
    const auto its = f.read_doubles("/records/newton_iterations");
    // Written since session 13; a restart file from before has none (NaN for its steps).
    const auto res = f.exists("/records/residual_norm") ? f.read_doubles("/records/residual_norm")
                                                        : std::vector<double>(day.size(), std::nan(""));
    const auto cuts = f.read_doubles("/records/cuts");
    const auto trials = f.read_doubles("/records/material_point_steps");
    const auto output = f.read_doubles("/records/output_date");
    auto per = [&](const char* name) { return f.read_doubles(std::string("/records/") + name); };
    const auto eps = per("strain"), sv = per("sigma_v_eff"), sh = per("sigma_h_eff"),
               pp = per("pore_pressure");
    const auto por = per("point_porosity"), broken = per("point_broken_grains"),
               unb = per("point_unbalanced_ratio"), psteps = per("point_particle_steps");
    const std::size_t nc = cells(), nk = classes.size();
    for (std::size_t s = 0; s < day.size(); ++s) {
      StepRecord r;
      r.day = day[s];
      r.pressure_ref_Pa = p[s];
      r.total_compaction_m = comp[s];
      r.residual_norm_Pa = res[s];
      r.newton_iterations = static_cast<int>(its[s]);
      r.cuts = static_cast<int>(cuts[s]);
      r.trials = static_cast<long>(trials[s]);
      r.output = output[s] != 0.0;
      auto slice = [&](const std::vector<double>& v, std::size_t n) {
        return std::vector<double>(v.begin() + static_cast<long>(s * n),
                                   v.begin() + static_cast<long>((s + 1) * n));
      };
      r.eps = slice(eps, nc);
      r.sigma_v_eff_Pa = slice(sv, nc);
      r.sigma_h_eff_Pa = slice(sh, nc);
      r.pore_pressure_Pa = slice(pp, nc);
      r.point_porosity = slice(por, nk);
      r.broken_grains = slice(broken, nk);
      r.unbalanced = slice(unb, nk);
      r.particle_steps = slice(psteps, nk);
      records.push_back(std::move(r));
    }
    trials_before_restart = records.back().trials;
    points_created = true;
    for (int k : local_classes) {
      const auto bytes = f.read_bytes(fmt::format("/points/{:06d}", k));
      points.add(restore_point(classes[static_cast<std::size_t>(k)].spec, bytes));
    }
    gather_committed();
    // class_data for the committed state (the first residual recomputes it anyway).
    start_step(day_committed);
    dt_s = 0.0;
    evaluate_points(u_committed.data());
  }

  // ------------------------------------------------------------------------------------------
  void write_outputs(const RunSummary& summary) {
    const auto& last = records.back();
    // Strain per bar over the rate window: the records at its two dates (both are planned
    // breakpoints); when the run stopped before the window's end, over what was reached.
    auto find_record = [&](std::int64_t day) -> const StepRecord* {
      for (const auto& r : records)
        if (r.day == static_cast<double>(day)) return &r;
      return nullptr;
    };
    const StepRecord* w0 = find_record(cs.rate_start_day);
    const StepRecord* w1 = find_record(cs.rate_end_day);
    const bool window_complete = w0 && w1;
    if (!w0) w0 = &records.front();
    if (!w1) w1 = &last;
    dem::io::Series log;
    for (const char* name : {"block", "depth_top_m", "depth_bottom_m", "porosity", "cumulative_strain",
                             "strain_per_bar", "strain_per_bar_uncertainty", "broken_grains", "status",
                             "point", "sample_porosity", "sample_porosity_in_situ", "strain_at_window_end"})
      log.add_column(name, "");
    for (std::size_t i = 0; i < cells(); ++i) {
      const Cell& c = geometry.cells[i];
      const auto k = static_cast<std::size_t>(c.point_class);
      const double dp_bar = (w0->pore_pressure_Pa[i] - w1->pore_pressure_Pa[i]) * 1e-5;
      const double rate = dp_bar != 0.0 ? (w1->eps[i] - w0->eps[i]) / dp_bar : std::nan("");
      // The solver's resolution only: each end state's stress residual is below residual_atol,
      // i.e. its strain within atol / T; two ends. Not the material point's own scatter.
      const double unc = dp_bar != 0.0 ? 2.0 * cs.residual_atol_Pa * c.compliance_scale /
                                             class_tangent_Pa[k] / std::abs(dp_bar)
                                       : std::nan("");
      const double status =
          refused_class == static_cast<int>(k) && summary.status != "ok" && summary.status != "stopped" ? 1.0
                                                                                                        : 0.0;
      const double row[] = {static_cast<double>(c.block),
                            c.top_m,
                            c.bottom_m,
                            c.porosity,
                            last.eps[i],
                            rate,
                            unc,
                            last.broken_grains[k],
                            status,
                            static_cast<double>(k + 1),
                            classes[k].sample_porosity,
                            records.front().point_porosity[k],
                            w1->eps[i]};
      log.append_row(row);
    }
    std::vector<std::string> comments = {
        fmt::format("sscm-column {} case {}", SSCM_VERSION, cs.file),
        fmt::format("status {}{}", summary.status, summary.message.empty() ? "" : ": " + summary.message),
        "cumulative_strain: vertical strain of the block from the start date to the last converged step "
        "(shortening +)",
        fmt::format(
            "strain_per_bar: strain change over {} to {} divided by the block's pore-pressure drop (1/bar){}",
            format_date(cs.rate_start_day), format_date(cs.rate_end_day),
            window_complete ? "" : " (window not reached: over the steps taken)"),
        "strain_per_bar_uncertainty: the solver's resolution only (2 residual_atol / tangent / dp), not the "
        "material "
        "point's scatter",
        "broken_grains: of the block's material point (shared by every block of its class; NaN: not a DEM "
        "point)",
        "status: 1 for the blocks of the material point that stopped the run, else 0",
        "point: the material point (class) of the block, 1-based; sample_porosity: the porosity its sample "
        "or law is "
        "built for (the block's, held in [0.10, 0.30] for a correlated DEM sample); sample_porosity_in_situ: "
        "the "
        "point's porosity after consolidation to its in-situ state; strain_at_window_end: the cumulative "
        "strain at "
        "the end of the rate window",
        fmt::format("porosity from {}", cs.porosity_source)};
    dem::io::write_csv(options.out / "compaction_log.csv", log, comments, 17);

    dem::io::Series ts;
    for (const char* name :
         {"day", "decimal_year", "reservoir_pressure_bar", "total_compaction_m", "newton_iterations",
          "final_residual_kPa", "cuts", "material_point_steps", "output_date"})
      ts.add_column(name, "");
    for (const auto& r : records) {
      const double row[] = {r.day,
                            decimal_year(r.day),
                            r.pressure_ref_Pa * 1e-5,
                            r.total_compaction_m,
                            static_cast<double>(r.newton_iterations),
                            r.residual_norm_Pa * 1e-3,
                            static_cast<double>(r.cuts),
                            static_cast<double>(r.trials),
                            r.output ? 1.0 : 0.0};
      ts.append_row(row);
    }
    // Dates as text beside the numbers: a second file keeps the numeric CSV plain.
    dem::io::write_csv(
        options.out / "time_series.csv", ts,
        {fmt::format("sscm-column {} case {}", SSCM_VERSION, cs.file),
         "day: days from 1970-01-01; reservoir pressure at the reference depth; total compaction = "
         "top displacement (base fixed)",
         fmt::format("final_residual_kPa: ||F||_2 of the equilibrium equations at the converged state, "
                     "which the Newton test holds below residual_atol = {:g} kPa",
                     cs.residual_atol_Pa * 1e-3),
         fmt::format("dates: {} to {}", format_date(static_cast<std::int64_t>(records.front().day)),
                     format_date(static_cast<std::int64_t>(std::floor(last.day))))},
        17);
    {
      dem::io::H5File f(options.out / "column.h5");
      f.write_attribute("/", "case_text", cs.text);
      f.write_attribute("/", "version", std::string_view(SSCM_VERSION));
      f.write_attribute("/", "status", summary.status);
      std::vector<double> top, bottom, phi, rho, s0, h0, cls;
      for (const Cell& c : geometry.cells) {
        top.push_back(c.top_m);
        bottom.push_back(c.bottom_m);
        phi.push_back(c.porosity);
        rho.push_back(c.bulk_density_kg_m3);
        s0.push_back(c.sigma_v0_eff_Pa);
        h0.push_back(c.sigma_h0_eff_Pa);
        cls.push_back(c.point_class);
      }
      f.write_array("/cells", "depth_top", top, {}, "m");
      f.write_array("/cells", "depth_bottom", bottom, {}, "m");
      f.write_array("/cells", "porosity", phi, {}, "1");
      f.write_array("/cells", "bulk_density", rho, {}, "kg/m3");
      f.write_array("/cells", "sigma_v0_eff", s0, {}, "Pa");
      f.write_array("/cells", "sigma_h0_eff", h0, {}, "Pa");
      f.write_array("/cells", "point_class", cls, {}, "");
      f.write_attribute("/cells", "sigma_top_Pa", geometry.sigma_top_Pa);
      write_records(f, "/steps");
      f.close();
    }
    dem::io::JsonObject time_split;
    time_split.add("consolidation_s", summary.consolidation_seconds)
        .add("trials_s", summary.trial_seconds)
        .add("trials_all_points_s", summary.trial_cpu_seconds)
        .add("solver_and_io_s",
             std::max(0.0, summary.wall_seconds - summary.consolidation_seconds - summary.trial_seconds));
    dem::io::JsonObject j;
    j.add("status", summary.status)
        .add("message", summary.message)
        .add("version", std::string(SSCM_VERSION))
        .add("case", cs.file)
        .add("wall_seconds", summary.wall_seconds)
        .add("cpu", dem::io::cpu_model())
        .add("ranks", size)
        .add("threads_per_rank", points.threads())
        .add("total_compaction_m", summary.total_compaction_m)
        .add("blocks", static_cast<std::int64_t>(cells()))
        .add("material_points", static_cast<std::int64_t>(classes.size()))
        .add("material_kind", std::string(to_string(cs.material.kind)))
        .add("steps", summary.steps)
        .add("cuts", summary.cuts)
        .add("solver", cs.method == SolverMethod::decoupled ? std::string("decoupled")
                       : cs.jacobian == JacobianKind::fd    ? std::string("newton_fd")
                       : cs.jacobian == JacobianKind::qn    ? std::string("quasi_newton")
                                                            : std::string("newton_tangent"))
        .add("newton_iterations", static_cast<std::int64_t>(summary.newton_iterations))
        .add("material_point_steps", static_cast<std::int64_t>(summary.material_point_steps))
        .add("last_date", format_date(static_cast<std::int64_t>(std::floor(last.day))))
        .add("time_split", time_split);
    j.write(options.out / "summary.json");
    if (options.plot) {
      // The script beside the executable (bin/../share/sscm), not in the source tree.
      const std::string why_not =
          dem::io::run_plot_script("plot_column.py", {options.out.string()}, dem::io::ScriptOutput::silenced);
      if (!why_not.empty() && !options.quiet)
        std::fprintf(stderr, "sscm-column: %s; the data files are written\n", why_not.c_str());
    }
  }
};

ColumnSolver::ColumnSolver(ColumnCase c, MPI_Comm comm, RunOptions options, PointMaker make,
                           PointRestorer restore)
    : impl_(std::make_unique<Impl>(std::move(c), comm, std::move(options), std::move(make),
                                   std::move(restore))) {}
ColumnSolver::~ColumnSolver() = default;
RunSummary ColumnSolver::run() { return impl_->run(); }
const ColumnGeometry& ColumnSolver::geometry() const { return impl_->geometry; }
const std::vector<PointClass>& ColumnSolver::classes() const { return impl_->classes; }

std::vector<double> ColumnSolver::residual(std::span<const double> u, double day) {
  Impl& s = *impl_;
  if (!s.points_created) {
    s.create_points();
    s.gather_committed();
    s.record_start();
  }
  s.start_step(day);
  std::vector<double> uu(u.begin(), u.end());
  s.evaluate_points(uu.data());
  std::vector<double> F;
  s.residual_values(uu.data(), F);
  return F;
}

}  // namespace sscm::reservoir
