// The step driver of the column: the schedule's steps, each solved with cuts, committed,
// recorded and checkpointed; the equations are in solver.hpp and reservoir/README.md.
#include "reservoir/solver.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

#include "coupling/points/factory.hpp"
#include "coupling/points/point_set.hpp"
#include "dem/io/case_error.hpp"
#include "reservoir/checkpoint.hpp"
#include "reservoir/column_output.hpp"
#include "reservoir/column_problem.hpp"
#include "reservoir/content_hash.hpp"
#include "reservoir/exchange.hpp"
#include "reservoir/petsc_error.hpp"
#include "reservoir/petsc_options.hpp"
#include "reservoir/step_solver.hpp"

namespace sscm::reservoir {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string date_of(double day) { return format_date(static_cast<std::int64_t>(std::floor(day))); }

// A step that converged, on its way to being committed and recorded.
struct ConvergedStep {
  double day = 0.0;  // its end
  StepOutcome outcome;
  int cuts = 0;                           // cuts of its planned step so far
  bool landed = false;                    // on the planned step's date
  bool output = false;                    // ... and that date is an output date
  double accepted_residual_Pa = 0.0;      // ||F||_2 of the committed state
  double accepted_stress_error_Pa = 0.0;  // its largest block stress error (the solvers' test)
};

}  // namespace

struct ColumnSolver::Impl {
  ColumnCase cs;
  RunOptions options;
  MPI_Comm comm;
  int rank = 0, size = 1;
  PressureHistory history;
  std::vector<InputFile> inputs;  // the files the case names, with their checksums at the start
  ColumnGeometry geometry;
  std::vector<PointClass> classes;
  std::vector<PlannedStep> plan;
  coupling::PointFactory factory;
  PointMaker make;
  PointRestorer restore_point;
  ScopedPetscErrorHandler petsc_errors;  // PETSc's errors as one line, not a traceback
  ScopedPetscOptions petsc_options;      // before the solver: cleared after it is gone
  std::unique_ptr<ColumnProblem> problem;
  std::unique_ptr<StepSolver> solver;

  ColumnState state;
  std::vector<StepRecord> records;
  int cuts = 0;                    // of the planned step being taken
  int stopped_class = -1;          // the class that stopped the run
  long trials_before_restart = 0;  // material-point steps of the runs before a restart
  bool points_created = false;
  double consolidation_seconds = 0.0;
  Clock::time_point started = Clock::now();
  Clock::time_point last_checkpoint = Clock::now();  // or the run's start
  int checkpointed_steps = 0;                        // state.steps_done of the last checkpoint

  Impl(ColumnCase c, MPI_Comm comm_, RunOptions o, PointMaker m, PointRestorer rp)
      : cs(std::move(c)),
        options(std::move(o)),
        comm(comm_),
        history(PressureHistory::read(cs.history_path)),
        inputs(case_input_files(cs)),
        make(std::move(m)),
        restore_point(std::move(rp)) {
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    geometry = build_column(cs, history);
    classes = group_cells(cs, geometry, size);
    try {
      plan = plan_steps(history, cs.start_day, cs.end_day, cs.max_step_Pa, cs.output_days, cs.max_step_days);
    } catch (const TooManySteps& e) {
      throw dem::config::CaseError(cs.file, e.by_days ? "pressure.max_step_days" : "pressure.max_step_bar",
                                   e.what());
    }
    if (cs.method == SolverMethod::newton) check_rank_count();
    problem = std::make_unique<ColumnProblem>(geometry, classes, comm, point_threads());
    if (!make) make = [this](const coupling::PointSpec& s) { return factory.make(s); };
    if (!restore_point)
      restore_point = [this](const coupling::PointSpec& s, std::span<const std::byte> b) {
        return factory.restore(s, b);
      };
    if (!cs.petsc_options.empty()) petsc_options.insert_case_options(cs.petsc_options, cs.file);
    solver = cs.method == SolverMethod::decoupled ? make_decoupled_solver(cs, *problem)
                                                  : make_newton_solver(cs, *problem, comm, petsc_options);
  }

  // The DMDA of the Newton solver gives every rank at least one node: refused here, in one line,
  // rather than as PETSc's "More processors than points" deep in its set-up.
  void check_rank_count() const {
    if (static_cast<std::size_t>(size) > nodes())
      throw std::runtime_error(fmt::format(
          "{} MPI ranks for a column of {} block{} ({} nodes): every rank needs at least one node; run "
          "with at most {} ranks",
          size, geometry.cells.size(), geometry.cells.size() == 1 ? "" : "s", nodes(), nodes()));
  }

  // Threads over this rank's points: the options', else the case's, else the cores this rank
  // may run on over the ranks on its node; never more than its points.
  int point_threads() const {
    int local = 0;
    for (const auto& pc : classes) local += pc.rank == rank ? 1 : 0;
    const int threads = options.threads > 0 ? options.threads
                        : cs.threads > 0
                            ? cs.threads
                            : coupling::default_threads(coupling::usable_cores(), ranks_on_node(comm));
    return std::max(1, std::min(threads, std::max(1, local)));
  }

  std::size_t nodes() const { return geometry.cells.size() + 1; }
  bool progress_on() const { return rank == 0 && !options.quiet && isatty(STDERR_FILENO); }

  // --- start: new points at the in-situ state, or a checkpoint's ---------------------------
  // A made or restored point takes the case's settings that are not point state.
  std::unique_ptr<coupling::MaterialPoint> with_case_settings(
      std::unique_ptr<coupling::MaterialPoint> p) const {
    p->set_continue_trials(cs.continue_trials);
    return p;
  }

  void create_points() {
    points_created = true;
    const auto t0 = Clock::now();
    // On the rank's point threads (each RVE sample consolidates on its own); the first failing
    // point in class order is named.
    const std::vector<int>& local = problem->local_classes();
    std::vector<double> cost;
    for (int k : local) cost.push_back(classes[static_cast<std::size_t>(k)].cost);
    problem->points().add_made(
        local.size(),
        [&](std::size_t m) {
          const PointClass& pc = classes[static_cast<std::size_t>(local[m])];
          if (progress_on())
            std::fprintf(stderr, "creating %s (%s)\n", pc.spec.name.c_str(),
                         std::string(to_string(pc.spec.kind)).c_str());
          try {
            return with_case_settings(make(pc.spec));
          } catch (const std::exception& e) {
            throw std::runtime_error(
                fmt::format("{}: the material point could not be created: {}", pc.spec.name, e.what()));
          }
        },
        cost);
    consolidation_seconds = max_over_ranks(seconds_since(t0), comm);
    problem->gather_committed();
  }

  // The state at the in-situ start as the first record (no step): trial(0, 0) of every point is
  // its committed state.
  void record_start() {
    state.u_m.assign(nodes(), 0.0);
    state.day = static_cast<double>(cs.start_day);
    problem->set_step(0.0, history.pressure_Pa(state.day));
    const Evaluation e = problem->evaluate(state.u_m);
    records.push_back(make_record(e, state.day, 0, 0, 0, true, problem->residual_norm(e),
                                  problem->largest_stress_error(e)));
  }

  void restore(const std::filesystem::path& path) {
    // Every rank reads its own points' bytes: a damaged blob stops every rank with the same line.
    Checkpoint k;
    run_on_every_rank(
        [&] {
          k = read_checkpoint(path, cs, inputs, geometry.cells.size(), classes.size(),
                              problem->local_classes());
        },
        comm);
    state = std::move(k.state);
    problem->class_states() = std::move(k.classes);
    records = std::move(k.records);
    trials_before_restart = records.back().trials;
    checkpointed_steps = state.steps_done;
    points_created = true;
    for (std::size_t m = 0; m < k.point_bytes.size(); ++m) {
      const auto cls = static_cast<std::size_t>(problem->local_classes()[m]);
      problem->points().add(with_case_settings(restore_point(classes[cls].spec, k.point_bytes[m])),
                            classes[cls].cost);
    }
    problem->gather_committed();
    // The committed state's trials, as at the in-situ start (the points' memos then match).
    problem->set_step(0.0, history.pressure_Pa(state.day));
    (void)problem->evaluate(state.u_m);
  }

  // The outputs of an earlier run in the output folder go before this run starts, so that the
  // folder never holds a finished-looking set (a summary.json, CSVs saying "status ok") of
  // another run; the checkpoint goes too unless this run restarts from it.
  void remove_earlier_outputs() const {
    namespace fs = std::filesystem;
    const bool restarting_here =
        options.restart && fs::exists(*options.restart) && fs::equivalent(*options.restart, options.out);
    std::vector<fs::path> stale;
    for (const char* name :
         {"summary.json", "compaction_log.csv", "time_series.csv", "column.h5", "column.png"})
      stale.push_back(options.out / name);
    if (!restarting_here) stale.push_back(options.out / "checkpoint.h5");
    // Temporaries of an earlier build's checkpoint writer (checkpoint.h5.tmpPID).
    for (const auto& entry : fs::directory_iterator(options.out))
      if (entry.path().filename().string().rfind("checkpoint.h5.tmp", 0) == 0) stale.push_back(entry.path());
    for (const fs::path& p : stale) {
      std::error_code ec;
      fs::remove(p, ec);
      if (ec)
        throw std::runtime_error(
            fmt::format("cannot remove {} of an earlier run: {}", p.string(), ec.message()));
    }
  }

  // A rate window over which the pressure does not change has no strain per bar (NaN in the log).
  void warn_about_rate_window() const {
    const double p0 = history.pressure_Pa(static_cast<double>(cs.rate_start_day));
    const double p1 = history.pressure_Pa(static_cast<double>(cs.rate_end_day));
    if (rank == 0 && p0 == p1)
      std::fprintf(stderr,
                   "sscm-column: warning: the rate window %s to %s has no pressure change (%.6g bar at both "
                   "ends): strain_per_bar is NaN\n",
                   format_date(cs.rate_start_day).c_str(), format_date(cs.rate_end_day).c_str(), p0 * 1e-5);
  }

  void start() {
    run_on_every_rank([&] { std::filesystem::create_directories(options.out); }, comm);
    warn_about_rate_window();
    // A restart is checked first: one that is refused leaves the folder as it was.
    if (options.restart) restore(*options.restart / "checkpoint.h5");
    run_on_every_rank(
        [&] {
          if (rank == 0) remove_earlier_outputs();
        },
        comm);
    if (!options.restart && !points_created) {
      create_points();
      record_start();
    }
  }

  // --- one step ------------------------------------------------------------------------------
  // Solves the step from the committed state to `day`, from the predictor (predict). Saves
  // iterations of costly points; the answer is the same equilibrium.
  StepOutcome try_step(double day) {
    const double p_end = history.pressure_Pa(day), dp = p_end - history.pressure_Pa(state.day);
    problem->set_step((day - state.day) * 86400.0, p_end, dp * state.last_dp_Pa < 0.0);
    StepOutcome out = solver->solve(predict(dp));
    state.newton_iterations += out.iterations;
    return out;
  }

  // The predictor of a step whose reservoir pressure changes by dp. First order: the last
  // converged increment of u scaled by dp / last_dp (exact for a linear law). Second order, per
  // cell: each cell's strain per pascal s1 of the last step and s2 of the one before give its
  // trend along the history (a DEM sample stiffens by some 0.3 % a step), and the cell strains
  // s1 + (s1 - s2) (dp + last_dp) / (last_dp + prev_dp) per pascal, unless s1 and s2 differ by
  // more than kTrendLimit of s1 (a rearrangement, grains breaking: no trend to follow) or by a
  // rounding only (1e-9 of s1), or the three pressure changes differ in sign. u then follows
  // from the base up. On the full-size 21.5 % sample the trend leaves 0.05 % of a step's secant
  // unpredicted, against 0.37 % for the first order (medians): 0.2 against 1.8 kPa of a 5 bar
  // step, inside or outside the 1 kPa test (cases/study/point/predictor.csv).
  std::vector<double> predict(double dp) const {
    constexpr double kTrendLimit = 0.02;
    const std::size_t n = geometry.cells.size();
    std::vector<double> u(nodes());
    const bool first = state.last_dp_Pa != 0.0 && !state.du_last_m.empty();
    const double scale = first ? dp / state.last_dp_Pa : 0.0;
    for (std::size_t j = 0; j < nodes(); ++j)
      u[j] = state.u_m[j] + (first ? scale * state.du_last_m[j] : 0.0);
    // A trend in the strain per pascal needs three pressure changes of one sign.
    if (!first || state.du_prev_m.empty() || !(state.prev_dp_Pa * state.last_dp_Pa > 0.0) ||
        !(dp * state.last_dp_Pa > 0.0))
      return u;
    const double lever = (dp + state.last_dp_Pa) / (state.last_dp_Pa + state.prev_dp_Pa);
    std::vector<double> eps(n);
    bool trend = false;
    for (std::size_t i = 0; i < n; ++i) {
      const double h = geometry.cells[i].thickness_m;
      const double s1 = (state.du_last_m[i] - state.du_last_m[i + 1]) / h / state.last_dp_Pa;
      const double s2 = (state.du_prev_m[i] - state.du_prev_m[i + 1]) / h / state.prev_dp_Pa;
      const double change = std::abs(s1 - s2);
      const bool follows = change <= kTrendLimit * std::abs(s1) && change > 1e-9 * std::abs(s1);
      trend = trend || follows;
      eps[i] = (state.u_m[i] - state.u_m[i + 1]) / h + dp * (follows ? s1 + (s1 - s2) * lever : s1);
    }
    if (!trend) return u;
    for (std::size_t i = n; i-- > 0;) u[i] = u[i + 1] + eps[i] * geometry.cells[i].thickness_m;
    return u;
  }

  // The step to the next planned date; a refused or failed try is cut in half, up to max_cuts
  // times per planned step. Empty when the run stops (status and message in `summary`).
  std::optional<ConvergedStep> solve_with_cuts(RunSummary& summary) {
    const PlannedStep& target = plan[state.next_planned];
    double day = target.day;
    while (true) {
      StepOutcome out = try_step(day);
      if (out.converged) {
        const bool landed = day == target.day;
        return ConvergedStep{day, std::move(out), cuts, landed, landed && target.output, 0.0};
      }
      stopped_class = out.refused.refused_class;
      if (out.refused.refusal == coupling::Refusal::material_failure) {
        summary.status = "material_failure";
        summary.message = stop_line("material failure", day, broadcast_reason(out.refused, classes, comm));
        return std::nullopt;
      }
      const std::string why = out.refused.refusal == coupling::Refusal::cut_increment
                                  ? broadcast_reason(out.refused, classes, comm)
                                  : out.failure;
      if (++cuts > cs.max_cuts) {
        summary.status = "too_many_cuts";
        summary.message = stop_line(fmt::format("no convergence after {} cuts", cs.max_cuts), day, why);
        return std::nullopt;
      }
      ++summary.cuts;
      if (rank == 0 && !options.quiet)
        std::fprintf(stderr, "step to %s refused (%s); cutting it in half\n", date_of(day).c_str(),
                     why.c_str());
      day = state.day + 0.5 * (day - state.day);
    }
  }

  // Commits the points at the converged strains (the last evaluation was at them: memo hits;
  // the decoupled update keeps its class strains exactly, not as differences of u), then the
  // column's state. Returns the evaluation the record is made of.
  Evaluation commit(ConvergedStep& step) {
    const std::vector<double>& u = step.outcome.u_m;
    Evaluation e =
        step.outcome.class_strains ? problem->evaluate(u, *step.outcome.class_strains) : problem->evaluate(u);
    step.accepted_residual_Pa = problem->residual_norm(e);
    step.accepted_stress_error_Pa = problem->largest_stress_error(e);
    problem->commit(e);
    return e;
  }

  void advance(const ConvergedStep& step) {
    const std::vector<double>& u = step.outcome.u_m;
    state.du_prev_m = state.du_last_m;
    state.prev_dp_Pa = state.last_dp_Pa;
    state.du_last_m.resize(nodes());
    for (std::size_t j = 0; j < nodes(); ++j) state.du_last_m[j] = u[j] - state.u_m[j];
    state.last_dp_Pa = problem->pressure_ref_end_Pa() - history.pressure_Pa(state.day);
    state.u_m = u;
    state.day = step.day;
    ++state.steps_done;
    if (step.landed) {
      ++state.next_planned;
      cuts = 0;
    }
  }

  void record(const Evaluation& e, const ConvergedStep& step) {
    const long trials = trials_before_restart + total_trials(problem->points(), comm);
    records.push_back(make_record(e, step.day, static_cast<int>(step.outcome.iterations), step.cuts, trials,
                                  step.output, step.accepted_residual_Pa, step.accepted_stress_error_Pa));
  }

  StepRecord make_record(const Evaluation& e, double day, int its, int cuts_so_far, long trials, bool output,
                         double residual_norm_Pa, double stress_error_Pa) const {
    StepRecord s;
    s.day = day;
    s.residual_norm_Pa = residual_norm_Pa;
    s.stress_error_Pa = stress_error_Pa;
    s.pressure_ref_Pa = history.pressure_Pa(day);
    s.total_compaction_m = e.u_m[0] - e.u_m[geometry.cells.size()];
    s.newton_iterations = its;
    s.cuts = cuts_so_far;
    s.trials = trials;
    s.output = output;
    s.eps = e.strains.cell;
    s.sigma_v_eff_Pa = problem->cell_sigma_v(e);
    s.sigma_h_eff_Pa = problem->cell_sigma_h(e);
    for (std::size_t i = 0; i < geometry.cells.size(); ++i)
      s.pore_pressure_Pa.push_back(geometry.pore_pressure_Pa(i, s.pressure_ref_Pa));
    const double nan = std::nan("");
    for (std::size_t k = 0; k < classes.size(); ++k) {
      const bool dem = e.responses.at(k, ClassResponses::has_dem) != 0.0;
      s.point_porosity.push_back(e.responses.at(k, ClassResponses::porosity));
      s.broken_grains.push_back(dem ? e.responses.at(k, ClassResponses::broken_grains) : nan);
      s.unbalanced.push_back(dem ? e.responses.at(k, ClassResponses::unbalanced) : nan);
      s.particle_steps.push_back(dem ? e.responses.at(k, ClassResponses::particle_steps) : nan);
    }
    return s;
  }

  // checkpoint_interval_s of wall time since the last checkpoint (rank 0's clock, for every rank).
  bool checkpoint_due() const {
    int due = cs.checkpoint_interval_s <= 0.0 || seconds_since(last_checkpoint) >= cs.checkpoint_interval_s;
    MPI_Bcast(&due, 1, MPI_INT, 0, comm);
    return due != 0;
  }

  void checkpoint() {
    last_checkpoint = Clock::now();
    checkpointed_steps = state.steps_done;
    const auto bytes = gather_point_bytes(problem->points(), problem->local_classes(), classes, comm);
    // Written by rank 0; a write error (a full disk) stops every rank with its line.
    run_on_every_rank(
        [&] {
          if (rank == 0)
            write_checkpoint(options.out, cs, inputs, state, problem->class_states(), records, bytes);
        },
        comm);
  }

  // The cells of the stopping class, with depth, date and pressure: the stop line.
  std::string stop_line(const std::string& what, double day, const std::string& reason) const {
    std::string where;
    if (stopped_class >= 0)
      for (int i : classes[static_cast<std::size_t>(stopped_class)].cells)
        where += (where.empty() ? "" : ", ") + describe_cell(geometry.cells[static_cast<std::size_t>(i)]);
    return fmt::format("{} in {} on {} at reservoir pressure {:.2f} bar (step from {}): {}", what,
                       where.empty() ? "the column" : where, date_of(day),
                       problem->pressure_ref_end_Pa() * 1e-5, date_of(state.day), reason);
  }

  // --- the run -------------------------------------------------------------------------------
  RunSummary run() {
    start();
    RunSummary summary;
    summary.status = "ok";
    Progress progress(*this);
    int steps_this_run = 0;
    while (state.next_planned < plan.size()) {
      if (cuts == 0 && stop_requested(steps_this_run, summary)) break;
      std::optional<ConvergedStep> step = solve_with_cuts(summary);
      if (!step) break;
      const Evaluation converged = commit(*step);
      record(converged, *step);
      advance(*step);
      if (checkpoint_due()) checkpoint();
      ++steps_this_run;
      progress.report();
    }
    // The last committed state is on disk whatever stopped the run (the end, a stop request, a
    // failure), so that --restart continues from it.
    if (state.steps_done > checkpointed_steps) checkpoint();
    if (progress_on()) std::fprintf(stderr, "\n");
    finish(summary);
    return summary;
  }

  bool stop_requested(int steps_this_run, RunSummary& summary) const {
    if (options.stop_after_steps < 0 || steps_this_run < options.stop_after_steps) return false;
    summary.status = "stopped";
    summary.message =
        fmt::format("stopped after {} converged steps (--stop-after-steps); continue with --restart {}",
                    steps_this_run, options.out.string());
    return true;
  }

  void finish(RunSummary& summary) {
    summary.steps = state.steps_done;
    summary.newton_iterations = state.newton_iterations;
    summary.material_point_steps = trials_before_restart + total_trials(problem->points(), comm);
    const coupling::PointSet& points = problem->points();
    const std::vector<int>& local = problem->local_classes();
    summary.rank_trial_seconds = of_every_rank(points.trial_wall_seconds(), comm);
    summary.rank_meeting_wait_seconds = of_every_rank(problem->meeting_wait_seconds(), comm);
    summary.trial_seconds =
        *std::max_element(summary.rank_trial_seconds.begin(), summary.rank_trial_seconds.end());
    summary.point_consolidation_seconds = by_class(
        local, classes.size(), [&](std::size_t m) { return points.made_seconds(m); }, comm);
    summary.point_trial_seconds = by_class(
        local, classes.size(), [&](std::size_t m) { return points[m].trial_seconds(); }, comm);
    summary.trial_cpu_seconds =
        std::accumulate(summary.point_trial_seconds.begin(), summary.point_trial_seconds.end(), 0.0);
    summary.point_trials = by_class(
        local, classes.size(),
        [&](std::size_t m) { return static_cast<double>(points[m].trials_computed()); }, comm);
    summary.point_trials_continued = by_class(
        local, classes.size(),
        [&](std::size_t m) { return static_cast<double>(points[m].trials_continued()); }, comm);
    summary.point_trial_particle_steps = by_class(
        local, classes.size(), [&](std::size_t m) { return points[m].trial_particle_steps(); }, comm);
    summary.consolidation_seconds = consolidation_seconds;
    summary.total_compaction_m = records.back().total_compaction_m;
    summary.wall_seconds = seconds_since(started);
    summary.unused_petsc_options = unused_petsc_options();
    if (rank == 0 && !summary.unused_petsc_options.empty()) {
      std::string list;
      for (const auto& o : summary.unused_petsc_options) list += (list.empty() ? "" : ", ") + o;
      std::fprintf(stderr, "sscm-column: warning: PETSc options not used: %s\n", list.c_str());
    }
    run_on_every_rank(
        [&] {
          if (rank == 0) write_outputs(summary);
        },
        comm);
  }

  // Each file atomic (a reader sees the old one or the whole new one), summary.json last: a
  // folder with a summary.json holds the whole set of this run.
  void write_outputs(const RunSummary& summary) const {
    const RunFacts facts{summary, stopped_class, problem->class_states().tangent_Pa, size,
                         problem->points().threads()};
    const ColumnOutput out(cs, geometry, classes, records, options.out);
    out.write_column_h5(facts);
    out.write_time_series();
    out.write_compaction_log(facts);
    if (options.plot) out.plot(options.quiet);
    out.write_summary_json(facts);
  }

  // Time left from the share of this run's pressure change done so far (steps when it is none).
  struct Progress {
    const Impl& run;
    std::vector<double> dp_done;  // |dp| summed by the end of each planned step
    std::size_t first_planned;    // after a restart, this run's share starts here
    Clock::time_point t0 = Clock::now();

    explicit Progress(const Impl& r) : run(r), dp_done(r.plan.size()), first_planned(r.state.next_planned) {
      double p_prev = r.history.pressure_Pa(static_cast<double>(r.cs.start_day)), sum_dp = 0.0;
      for (std::size_t k = 0; k < r.plan.size(); ++k) {
        sum_dp += std::abs(r.plan[k].pressure_Pa - p_prev);
        p_prev = r.plan[k].pressure_Pa;
        dp_done[k] = sum_dp;
      }
    }

    void report() const {
      if (!run.progress_on()) return;
      auto at = [&](std::size_t n) { return n == 0 ? 0.0 : dp_done[n - 1]; };  // |dp| of the first n steps
      const std::size_t next = run.state.next_planned, planned = run.plan.size();
      const double total = at(planned) - at(first_planned), done = at(next) - at(first_planned);
      const double frac = total > 0.0
                              ? done / total
                              : static_cast<double>(next - first_planned) /
                                    static_cast<double>(std::max<std::size_t>(1, planned - first_planned));
      const double elapsed = seconds_since(t0);
      const double left = frac > 0.0 ? elapsed * (1.0 - frac) / frac : 0.0;
      const StepRecord& s = run.records.back();
      std::fprintf(
          stderr,
          "\r%s  p = %7.2f bar  step %zu/%zu  Newton %d  point steps %ld  compaction %.4f m  ~%.0f s left   ",
          date_of(s.day).c_str(), s.pressure_ref_Pa * 1e-5, next, planned, s.newton_iterations, s.trials,
          s.total_compaction_m, left);
      std::fflush(stderr);
    }
  };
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
    s.record_start();
  }
  s.problem->set_step((day - s.state.day) * 86400.0, s.history.pressure_Pa(day));
  return s.problem->residual(s.problem->evaluate(u));
}

}  // namespace sscm::reservoir
