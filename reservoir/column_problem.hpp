// The column's equilibrium problem: nodal displacements -> cell and class strains -> a batch of
// material-point trials -> residual and Jacobian. The equations are in reservoir/solver.hpp and
// reservoir/README.md.
//
// Unknowns u_j: the downward displacement of node j (node 0 the top, node N the fixed base).
// Cell i spans nodes i and i+1, eps_i = (u_i - u_{i+1}) / h_i (shortening positive); class c's
// strain is eps_c = sum_i w_i eps_i / s_i. One evaluation computes these strains once and trials
// every point once from its committed state (the point's own memo answers a repeated trial), so
// an evaluation is a pure function of u and the step; nothing here is rolled back.
#pragma once
#include <mpi.h>

#include <cstddef>
#include <span>
#include <vector>

#include "coupling/points/point_set.hpp"
#include "reservoir/column.hpp"
#include "reservoir/exchange.hpp"

namespace sscm::reservoir {

/// The strains of one nodal vector: per cell and per class (1, shortening positive).
struct ColumnStrains {
  std::vector<double> cell;
  std::vector<double> point_class;
};

/// One evaluation: the displacements, their strains, and the points' responses at the class
/// strains that were trialled (those of u, or the decoupled update's own class strains).
struct Evaluation {
  std::vector<double> u_m;               // nodal displacements, N+1 (m)
  ColumnStrains strains;                 // of u_m
  std::vector<double> trialled_strains;  // class strains the points were trialled at
  ClassResponses responses;
};

/// Per-class numbers of the cells' offsets and the fallback tangent (Pa), one entry per class.
struct ClassStates {
  std::vector<double> sigma0_Pa;          // sigma'_c(0): the point's vertical stress in situ
  std::vector<double> sigma_h0_Pa;        // its horizontal stress in situ
  std::vector<double> offset_tangent_Pa;  // T_c0 of the cells' offsets: the in-situ tangent, fixed
  std::vector<double> tangent_Pa;         // the committed tangent (a bad trial tangent's fallback)
};

class ColumnProblem {
 public:
  /// `geometry` and `classes` must outlive the problem. `threads` run this rank's trials.
  ColumnProblem(const ColumnGeometry& geometry, const std::vector<PointClass>& classes, MPI_Comm comm,
                int threads);

  std::size_t cells() const { return geometry_.cells.size(); }
  std::size_t nodes() const { return geometry_.cells.size() + 1; }
  const ColumnGeometry& geometry() const { return geometry_; }
  const std::vector<PointClass>& classes() const { return classes_; }
  const std::vector<int>& local_classes() const { return local_classes_; }  // this rank's, in order
  coupling::PointSet& points() { return points_; }
  const coupling::PointSet& points() const { return points_; }
  ClassStates& class_states() { return states_; }
  const ClassStates& class_states() const { return states_; }

  /// Reads the points' committed responses into class_states(): the committed tangents, and on
  /// the first call (empty sigma0_Pa) the in-situ stresses and offset tangents. Collective.
  void gather_committed();
  /// The step being solved: its length (s) and the reservoir pressure at its end (Pa); and
  /// whether its pressure change turns back the last converged step's (a depletion after an
  /// injection, or the reverse: the points reverse their load).
  void set_step(double dt_s, double pressure_ref_end_Pa, bool reverses = false);
  double pressure_ref_end_Pa() const { return pressure_ref_end_Pa_; }
  bool step_reverses() const { return reverses_; }
  double step_seconds() const { return dt_s_; }
  MPI_Comm comm() const { return comm_; }
  /// Wall seconds this rank waited for the others where the decoupled update's ranks meet after
  /// driving their own points (that of the rank with the most trial time is a part of the
  /// solver-and-I/O time). Not state.
  double meeting_wait_seconds() const { return meeting_wait_s_; }
  void add_meeting_wait(double s) { meeting_wait_s_ += s; }

  ColumnStrains strains(std::span<const double> u) const;
  /// Trials at the class strains of u. Collective.
  Evaluation evaluate(std::span<const double> u);
  /// Trials at the given class strains (all classes), with u's own strains beside. Collective.
  Evaluation evaluate(std::span<const double> u, std::vector<double> class_strains);
  /// Commits every point of this rank at the evaluation's trialled strains, then
  /// gather_committed(). The evaluation must not be refused. Collective.
  void commit(const Evaluation& e);

  /// Effective stresses of every cell (Pa): sigma'_i = sigma'_c + (sigma_v0'_i - sigma'_c(0)) +
  /// T_c0 (eps_i / s_i - eps_c); the horizontal one without the tangent term.
  std::vector<double> cell_sigma_v(const Evaluation& e) const;
  std::vector<double> cell_sigma_h(const Evaluation& e) const;
  /// The residual F (Pa, N+1 rows) of solver.hpp, and its 2-norm summed in node order.
  std::vector<double> residual(const Evaluation& e) const;
  double residual_norm(const Evaluation& e) const;
  /// The solvers' convergence test (Pa): the largest error of a block's vertical stress against
  /// equilibrium, with the base row beside. Block i's error is F_0 + ... + F_i, its total stress
  /// less the overburden and the weight above its middle; the base row's is |F_N|.
  double largest_stress_error(const Evaluation& e) const;
  static double largest_stress_error(std::span<const double> F);
  /// d sigma_i / d u_i = T_c / (h_i s_i) per cell (Pa/m): the Jacobian's entries.
  std::vector<double> cell_stiffness(const Evaluation& e) const;
  /// k_N = T_{N-1} / (h_{N-1} s_{N-1}) of the fixed base's row, from the committed tangent (Pa/m).
  double base_stiffness() const;
  /// The Jacobian's tangent of class k: the trial's when positive and finite, else the committed.
  double class_tangent(const ClassResponses& r, std::size_t k) const;
  /// The same from a trial's tangent of class k (Pa).
  double class_tangent(double trial_tangent_Pa, std::size_t k) const;

 private:
  Evaluation run_trials(std::span<const double> u, ColumnStrains s, std::vector<double> class_strains);
  std::vector<double> local_strains(const std::vector<double>& class_strains) const;

  const ColumnGeometry& geometry_;
  const std::vector<PointClass>& classes_;
  MPI_Comm comm_;
  std::vector<int> local_classes_;
  coupling::PointSet points_;
  ClassStates states_;
  double dt_s_ = 0.0;
  double meeting_wait_s_ = 0.0;
  double pressure_ref_end_Pa_ = 0.0;
  bool reverses_ = false;
};

}  // namespace sscm::reservoir
