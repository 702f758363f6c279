// The decoupled update of a depletion step (method = decoupled). The column is statically
// determinate: whatever the strains, equilibrium fixes every cell's total stress (lithostatic at
// mid-cell), so its effective stress at the step's end is known, S_i = sigma_i - alpha p_i(t).
// With the offsets of solver.hpp, the thickness-weighted mean over a class gives one scalar
// equation per point,
//   sigma'_c(eps_c) = sum_i w_i (S_i - sigma_v0'_i) + sigma'_c(0),
// solved by a secant iteration on eps_c, each class on its own (a class that has converged keeps
// its strain, so its trial is a memo hit); the cells then take
//   eps_i = s_i (eps_c + (S_i - sigma_v0'_i + sigma'_c(0) - sigma'_c*) / T_c0),
// whose weighted mean of eps_i / s_i is eps_c exactly, and u follows from the base up. Every cell
// of a class then carries its class's stress error, so the solver's test (every block's stress
// within residual_atol of equilibrium, ColumnProblem::largest_stress_error, the Newton solver's
// too) holds once every class is within it: a class within it is not trialled again.
//
// A class's iteration depends on its own trials only, so each rank first drives its own points to
// their targets, each point on one of the rank's threads and none waiting for another (a batch
// per iteration would hold every rank to the slowest point of each iteration). One collective
// evaluation at the strains found, every trial a memo hit, then tests the column as a whole; in
// the rare case it does not pass (a rounding at the edge of the test), Newton updates with the
// trials' tangents go on as batches. The strains, and so the answer, do not depend on the ranks
// or threads.
//
// The iteration's slope: a point's first trial is aimed with the predictor (and the committed
// tangent), every later one with the slope through the trial before it and this one (the
// secant iteration), since a DEM sample's own trial tangent is a chord from the committed state:
// on a sample whose stress bends over the step (the first step from the consolidated state
// stiffens, a depletion softens), a Newton update with the chord closes the residual by a
// constant factor a trial, the secant superlinearly. On the main job's case with full-size
// samples to 1990 it took 9 to 12 trials for the first step with the chord, 3 or 4 with the
// secant, and 9 % less DEM work over the run (cases/column/README.md).
//
// With continued trials (coupling/material_point.hpp, [solver] continue_trials) a point's
// correction that goes on the way its trial went costs a tenth of a trial, so its trials aim
// short of the target (aim_short), and only trials from the committed state bracket its root. A
// step that turns the load back (ColumnProblem::step_reverses) aims its first trial a part of
// the predicted way (kReversalStiffening).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "reservoir/exchange.hpp"
#include "reservoir/step_solver.hpp"

namespace sscm::reservoir {
namespace {

// How much stiffer a DEM sample is where its load turns back than along its last step: on the
// main job's case at full size, the unloading steps' secants were 1.3 to 1.8 times the committed
// tangents of the depletion before them. A first trial aimed with the tangent overshoots and
// must start again; one aimed short of it by this factor is continued.
constexpr double kReversalStiffening = 2.0;

class DecoupledSolver final : public StepSolver {
  struct Sample {
    bool set = false;
    double eps = 0.0, res = 0.0;  // a trial's strain and residual (Pa)
  };

 public:
  DecoupledSolver(const ColumnCase& c, ColumnProblem& problem)
      : problem_(problem), atol_Pa_(c.residual_atol_Pa), max_iterations_(c.max_newton_iterations) {}

  StepOutcome solve(std::span<const double> u_start) override {
    set_targets();
    const std::size_t nk = problem_.classes().size();
    std::vector<double> eps_c = problem_.strains(u_start).point_class;  // the predictor's
    // Brackets of each class's root from the residual signs seen (the stress rises with the
    // strain): a Newton update that leaves them is replaced by their midpoint, and the tangent is
    // held at no less than half the committed one, so that one soft trial (a secant across a
    // rearrangement) cannot send the next trial far past the root, where a fragile sample may
    // break down on a path the converged step never takes.
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> lo(nk, -inf), hi(nk, inf);
    const int first = drive_local_points(eps_c, lo, hi);
    StepOutcome out;
    for (int it = first; it <= max_iterations_; ++it) {
      const Evaluation e = problem_.evaluate(displacements(eps_c), eps_c);
      if (e.responses.refusal != coupling::Refusal::none) {
        out.iterations = max_iterations_;
        out.refused = e.responses;
        return out;
      }
      if (problem_.largest_stress_error(e) <= atol_Pa_) {
        out.converged = true;
        out.iterations = it;
        out.u_m = e.u_m;
        out.class_strains = eps_c;
        return out;
      }
      update(e.responses, eps_c, lo, hi);
    }
    out.iterations = max_iterations_;
    out.failure = fmt::format("the decoupled update did not converge in {} iterations", max_iterations_);
    return out;
  }

 private:
  // Effective stress targets of the cells at the step's end: the lithostatic total stress at
  // mid-cell (the residual F = 0 row by row, Cell::sigma_v_total_Pa) less alpha p_i(t), and
  // their classes' targets.
  void set_targets() {
    const ColumnGeometry& g = problem_.geometry();
    const auto& classes = problem_.classes();
    const ClassStates& st = problem_.class_states();
    target_.resize(g.cells.size());
    for (std::size_t i = 0; i < g.cells.size(); ++i)
      target_[i] =
          g.cells[i].sigma_v_total_Pa - g.biot * g.pore_pressure_Pa(i, problem_.pressure_ref_end_Pa());
    class_target_.assign(classes.size(), 0.0);
    for (std::size_t k = 0; k < classes.size(); ++k) {
      for (std::size_t m = 0; m < classes[k].cells.size(); ++m) {
        const auto i = static_cast<std::size_t>(classes[k].cells[m]);
        class_target_[k] += classes[k].weights[m] * (target_[i] - g.cells[i].sigma_v0_eff_Pa);
      }
      class_target_[k] += st.sigma0_Pa[k];
    }
  }

  // The cells' strains for these class strains (the offsets put each cell on its target when
  // its point is on the class target), integrated from the fixed base.
  std::vector<double> displacements(const std::vector<double>& eps_c) const {
    const ColumnGeometry& g = problem_.geometry();
    const ClassStates& st = problem_.class_states();
    const std::size_t n = g.cells.size();
    std::vector<double> eps_cell(n), u(n + 1);
    for (std::size_t i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(g.cells[i].point_class);
      eps_cell[i] =
          g.cells[i].compliance_scale *
          (eps_c[k] + (target_[i] - g.cells[i].sigma_v0_eff_Pa + st.sigma0_Pa[k] - class_target_[k]) /
                          st.offset_tangent_Pa[k]);
    }
    u[n] = 0.0;
    for (std::size_t i = n; i-- > 0;) u[i] = u[i + 1] + eps_cell[i] * g.cells[i].thickness_m;
    return u;
  }

  // A hair inside the test, so that a class the test (which sums the rows) finds outside it by a
  // rounding is updated, never left as it is.
  double class_tolerance() const { return atol_Pa_ * (1.0 - 1e-9); }

  // Each of this rank's points driven to its class target on the rank's threads, up to the
  // iteration limit or a refusal; then the class strains and brackets of every rank on every
  // rank. Returns the most updates any class took: the iteration the batches go on from. When a
  // point refused, the batches would have stopped at the first iteration that met a refusal, so
  // the strains are set back to that iteration's, and its evaluation (whose trials may be run
  // again) gives the same refusal. Collective.
  int drive_local_points(std::vector<double>& eps_c, std::vector<double>& lo, std::vector<double>& hi) {
    const std::vector<int>& local = problem_.local_classes();
    const double dt_s = problem_.step_seconds(), tol = class_tolerance();
    std::vector<std::vector<double>> tried(local.size());  // each point's strains, by iteration
    std::vector<int> refused_at(local.size(), -1);
    problem_.points().for_each_point([&](std::size_t m, coupling::MaterialPoint& point) {
      const auto k = static_cast<std::size_t>(local[m]);
      const double committed_eps = point.committed_eps();
      if (point.continues_trials() &&
          (eps_c[k] - committed_eps) * (class_target_[k] - point.committed().response.sigma_v_Pa) > 0.0) {
        // A point whose load turns back is stiffer than the tangent of its last step (the
        // predictor's): its first trial goes a part of the predicted way only.
        if (problem_.step_reverses())
          eps_c[k] = committed_eps + (eps_c[k] - committed_eps) / kReversalStiffening;
        aim_short(k, committed_eps, 2.0 * atol_Pa_, eps_c);
      }
      // The last trial's and the last fresh trial's (strain, residual): the secant through the
      // trial before and this one (a continued trial goes on from the one before it, a fresh one
      // starts where the last fresh one did) is the slope of the stress at this strain, where the
      // trial's own tangent, a secant from the committed state, is the slope of a chord.
      Sample last, last_fresh;
      for (int it = 0; it < max_iterations_; ++it) {
        tried[m].push_back(eps_c[k]);
        const std::int64_t continued_before = point.trials_continued();
        const coupling::Trial& t = point.trial(eps_c[k], dt_s);
        // A continued trial's answer is not that of a trial from the committed state (it reads
        // a stiffer last part), so it does not bracket the root the step's fresh trials seek
        // once one has turned back (coupling/material_point.hpp): only fresh trials bracket.
        const bool brackets = point.trials_continued() == continued_before;
        if (!t.ok()) {
          refused_at[m] = it;
          return;
        }
        const double res = t.response.sigma_v_Pa - class_target_[k];
        if (!(std::abs(res) > tol)) return;
        const double current = eps_c[k];
        const Sample& before = brackets ? last_fresh : last;
        double tangent = t.response.tangent_Pa;
        if (before.set && current != before.eps) {
          const double slope = (res - before.res) / (current - before.eps);
          if (std::isfinite(slope) && slope > 0.0) tangent = slope;
        }
        last = {true, current, res};
        if (brackets) last_fresh = last;
        update_class(k, res, tangent, eps_c, lo, hi, brackets);
        if (point.would_continue(eps_c[k], dt_s)) aim_short(k, current, 0.5 * atol_Pa_, eps_c);
      }
      tried[m].push_back(eps_c[k]);  // the limit's strain, the batches' last evaluation
    });
    const MPI_Comm comm = problem_.comm();
    int first_refusal = std::numeric_limits<int>::max();
    for (int it : refused_at)
      if (it >= 0) first_refusal = std::min(first_refusal, it);
    // The ranks meet here: this collective waits for the rank whose points took longest.
    const auto meet = std::chrono::steady_clock::now();
    first_refusal = -static_cast<int>(max_over_ranks(-static_cast<double>(first_refusal), comm));
    problem_.add_meeting_wait(std::chrono::duration<double>(std::chrono::steady_clock::now() - meet).count());
    int most = 0;
    for (std::size_t m = 0; m < local.size(); ++m) {
      const std::vector<double>& h = tried[m];
      most = std::max(most, static_cast<int>(h.size()) - 1);
      if (first_refusal != std::numeric_limits<int>::max())
        eps_c[static_cast<std::size_t>(local[m])] =
            h[std::min(h.size() - 1, static_cast<std::size_t>(first_refusal))];
    }
    const std::size_t nk = eps_c.size();
    auto gather = [&](const std::vector<double>& v) {
      return by_class(
          local, nk, [&](std::size_t m) { return v[static_cast<std::size_t>(local[m])]; }, comm);
    };
    eps_c = gather(eps_c);
    lo = gather(lo);
    hi = gather(hi);
    if (first_refusal != std::numeric_limits<int>::max()) return first_refusal;
    return static_cast<int>(max_over_ranks(most, comm));
  }

  // A point that continues its trials (coupling/material_point.hpp) pays a few per cent of a
  // trial for a correction that goes on the way its trial went, and a whole trial for one that
  // turns back (and after which its step's trials all start from the committed state). So a
  // trial aims short, by `margin_Pa` over the committed tangent and never by
  // more than half its way from `from`: the first (from the committed strain) by twice the
  // tolerance (on the main job's samples the first trials land within 2 kPa of their aim in four
  // cases of five), a continuing one by half of it (a continued part is stiffer than the secant
  // that aims it: aimed at the target, the main job's land 0.2 to 1.0 kPa past it).
  void aim_short(std::size_t k, double from, double margin_Pa, std::vector<double>& eps_c) const {
    const double tangent = problem_.class_states().tangent_Pa[k];
    if (!(tangent > 0.0)) return;
    const double way = eps_c[k] - from;
    eps_c[k] -= std::copysign(std::min(margin_Pa / tangent, 0.5 * std::abs(way)), way);
  }

  // One safeguarded Newton update of class k from its residual `res` (Pa) and its trial's tangent.
  void update_class(std::size_t k, double res, double trial_tangent_Pa, std::vector<double>& eps_c,
                    std::vector<double>& lo, std::vector<double>& hi, bool brackets = true) const {
    const ClassStates& st = problem_.class_states();
    if (brackets) (res > 0.0 ? hi[k] : lo[k]) = eps_c[k];
    double next =
        eps_c[k] - res / std::max(problem_.class_tangent(trial_tangent_Pa, k), 0.5 * st.tangent_Pa[k]);
    if (std::isfinite(lo[k]) && std::isfinite(hi[k]) && !(next > lo[k] && next < hi[k]))
      next = 0.5 * (lo[k] + hi[k]);
    eps_c[k] = next;
  }

  // One safeguarded Newton update of every class that is not yet within its tolerance.
  void update(const ClassResponses& r, std::vector<double>& eps_c, std::vector<double>& lo,
              std::vector<double>& hi) const {
    for (std::size_t k = 0; k < eps_c.size(); ++k) {
      const double res = r.at(k, ClassResponses::sigma_v) - class_target_[k];
      if (!(std::abs(res) > class_tolerance())) continue;
      update_class(k, res, r.at(k, ClassResponses::tangent), eps_c, lo, hi);
    }
  }

  ColumnProblem& problem_;
  double atol_Pa_;
  int max_iterations_;
  std::vector<double> target_, class_target_;
};

}  // namespace

std::unique_ptr<StepSolver> make_decoupled_solver(const ColumnCase& c, ColumnProblem& problem) {
  return std::make_unique<DecoupledSolver>(c, problem);
}

}  // namespace sscm::reservoir
