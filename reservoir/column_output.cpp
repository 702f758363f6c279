// The outputs of a column run; see column_output.hpp.
#include "reservoir/column_output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "coupling/points/factory.hpp"
#include "dem/io/cpu.hpp"
#include "dem/io/csv.hpp"
#include "dem/io/h5.hpp"
#include "dem/io/json.hpp"
#include "dem/io/plot_script.hpp"
#include "dem/io/series.hpp"
#include "sscm_version.hpp"  // SSCM_VERSION

namespace sscm::reservoir {
namespace {

std::string last_date(const StepRecord& r) {
  return format_date(static_cast<std::int64_t>(std::floor(r.day)));
}

std::string solver_name(const ColumnCase& c) {
  if (c.method == SolverMethod::decoupled) return "decoupled";
  switch (c.jacobian) {
    case JacobianKind::fd:
      return "newton_fd";
    case JacobianKind::qn:
      return "quasi_newton";
    case JacobianKind::tangent:
      break;
  }
  return "newton_tangent";
}

}  // namespace

ColumnOutput::ColumnOutput(const ColumnCase& c, const ColumnGeometry& geometry,
                           const std::vector<PointClass>& classes, const std::vector<StepRecord>& records,
                           std::filesystem::path folder)
    : case_(c), geometry_(geometry), classes_(classes), records_(records), folder_(std::move(folder)) {}

const StepRecord* ColumnOutput::record_at(std::int64_t day) const {
  for (const auto& r : records_)
    if (r.day == static_cast<double>(day)) return &r;
  return nullptr;
}

std::vector<std::string> ColumnOutput::compaction_log_comments(const RunFacts& run, bool window_complete,
                                                               int blocks_without_dp) const {
  const RunSummary& s = run.summary;
  std::vector<std::string> lines{
      fmt::format("sscm-column {} case {}", SSCM_VERSION, case_.file),
      fmt::format("status {}{}", s.status, s.message.empty() ? "" : ": " + s.message),
      "cumulative_strain: vertical strain of the block from the start date to the last converged step "
      "(shortening +)",
      fmt::format(
          "strain_per_bar: strain change over {} to {} divided by the block's pore-pressure drop (1/bar){}",
          format_date(case_.rate_start_day), format_date(case_.rate_end_day),
          window_complete ? "" : " (window not reached: over the steps taken)"),
      "strain_per_bar_uncertainty: the solver's part only, a bound: each end state's block stress within "
      "residual_atol of equilibrium, so its strain within residual_atol / tangent; 2 residual_atol / tangent "
      "/ dp. Not the material point's scatter",
      "broken_grains: of the block's material point (shared by every block of its class; NaN: not a DEM "
      "point)",
      "status: 1 for the blocks of the material point that stopped the run, else 0",
      "point: the material point (class) of the block, 1-based; sample_porosity: the porosity its sample "
      "or law is built for (the block's, held in [0.10, 0.30] for a correlated DEM sample); "
      "sample_porosity_in_situ: the point's porosity after consolidation to its in-situ state; "
      "strain_at_window_end: the cumulative strain at the end of the rate window",
      fmt::format("porosity from {}", case_.porosity_source)};
  if (blocks_without_dp > 0) {
    const auto blocks = geometry_.cells.size();
    lines.insert(
        lines.begin() + 4,
        fmt::format("warning: strain_per_bar is NaN for {} of {} blocks: their pore pressure does not "
                    "change over the rate window {} to {}",
                    blocks_without_dp == static_cast<int>(blocks) ? "all" : std::to_string(blocks_without_dp),
                    blocks, format_date(case_.rate_start_day), format_date(case_.rate_end_day)));
  }
  return lines;
}

// Strain per bar over the rate window: the records at its two dates (both are planned
// breakpoints); when the run stopped before the window's end, over what was reached.
void ColumnOutput::write_compaction_log(const RunFacts& run) const {
  const StepRecord& last = records_.back();
  const StepRecord* w0 = record_at(case_.rate_start_day);
  const StepRecord* w1 = record_at(case_.rate_end_day);
  const bool window_complete = w0 && w1;
  if (!w0) w0 = &records_.front();
  if (!w1) w1 = &last;
  const bool failed = run.summary.status != "ok" && run.summary.status != "stopped";
  dem::io::Series log;
  for (const char* name : {"block", "depth_top_m", "depth_bottom_m", "porosity", "cumulative_strain",
                           "strain_per_bar", "strain_per_bar_uncertainty", "broken_grains", "status", "point",
                           "sample_porosity", "sample_porosity_in_situ", "strain_at_window_end"})
    log.add_column(name, "");
  int blocks_without_dp = 0;
  for (std::size_t i = 0; i < geometry_.cells.size(); ++i) {
    const Cell& c = geometry_.cells[i];
    const auto k = static_cast<std::size_t>(c.point_class);
    const double dp_bar = (w0->pore_pressure_Pa[i] - w1->pore_pressure_Pa[i]) * 1e-5;
    if (dp_bar == 0.0) ++blocks_without_dp;
    const double rate = dp_bar != 0.0 ? (w1->eps[i] - w0->eps[i]) / dp_bar : std::nan("");
    // The solver's part, a bound: each end state's block stress is within residual_atol of
    // equilibrium (the solvers' test), i.e. its strain within atol / T; two ends. Not the
    // material point's own scatter.
    const double unc = dp_bar != 0.0 ? 2.0 * case_.residual_atol_Pa * c.compliance_scale /
                                           run.class_tangent_Pa[k] / std::abs(dp_bar)
                                     : std::nan("");
    const double status = failed && run.stopped_class == static_cast<int>(k) ? 1.0 : 0.0;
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
                          classes_[k].sample_porosity,
                          records_.front().point_porosity[k],
                          w1->eps[i]};
    log.append_row(row);
  }
  dem::io::write_csv(folder_ / "compaction_log.csv", log,
                     compaction_log_comments(run, window_complete, blocks_without_dp), 17);
}

void ColumnOutput::write_time_series() const {
  dem::io::Series ts;
  for (const char* name :
       {"day", "decimal_year", "reservoir_pressure_bar", "total_compaction_m", "newton_iterations",
        "final_residual_kPa", "cuts", "material_point_steps", "output_date", "largest_stress_error_kPa"})
    ts.add_column(name, "");
  for (const auto& r : records_) {
    const double row[] = {r.day,
                          decimal_year(r.day),
                          r.pressure_ref_Pa * 1e-5,
                          r.total_compaction_m,
                          static_cast<double>(r.newton_iterations),
                          r.residual_norm_Pa * 1e-3,
                          static_cast<double>(r.cuts),
                          static_cast<double>(r.trials),
                          r.output ? 1.0 : 0.0,
                          r.stress_error_Pa * 1e-3};
    ts.append_row(row);
  }
  // Dates as text beside the numbers: a second file keeps the numeric CSV plain.
  dem::io::write_csv(
      folder_ / "time_series.csv", ts,
      {fmt::format("sscm-column {} case {}", SSCM_VERSION, case_.file),
       "day: days from 1970-01-01; reservoir pressure at the reference depth; total compaction = top "
       "displacement (base fixed)",
       "final_residual_kPa: ||F||_2 of the equilibrium equations at the converged state",
       fmt::format("largest_stress_error_kPa: the largest error of a block's vertical stress against "
                   "equilibrium at the converged state (the sum of the residual's rows above its middle), "
                   "which the solvers' test holds within residual_atol = {:g} kPa",
                   case_.residual_atol_Pa * 1e-3),
       fmt::format("dates: {} to {}", format_date(static_cast<std::int64_t>(records_.front().day)),
                   last_date(records_.back()))},
      17);
}

void ColumnOutput::write_column_h5(const RunFacts& run) const {
  // Built in memory and written in one atomic write by close(): a full disk is one exception.
  auto f = dem::io::H5File::create_atomic(folder_ / "column.h5");
  f.write_attribute("/", "case_text", case_.text);
  f.write_attribute("/", "version", std::string_view(SSCM_VERSION));
  f.write_attribute("/", "status", run.summary.status);
  std::vector<double> top, bottom, phi, rho, s0, h0, cls;
  for (const Cell& c : geometry_.cells) {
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
  f.write_attribute("/cells", "sigma_top_Pa", geometry_.sigma_top_Pa);
  write_records(f, "/steps", records_, geometry_.cells.size(), classes_.size());
  f.close();
}

void ColumnOutput::write_summary_json(const RunFacts& run) const {
  const RunSummary& s = run.summary;
  dem::io::JsonObject time_split;
  time_split.add("consolidation_s", s.consolidation_seconds)
      .add("trials_s", s.trial_seconds)
      .add("trials_all_points_s", s.trial_cpu_seconds)
      .add("solver_and_io_s", std::max(0.0, s.wall_seconds - s.consolidation_seconds - s.trial_seconds))
      .add("rank_trials_s", s.rank_trial_seconds)
      .add("rank_meeting_wait_s", s.rank_meeting_wait_seconds);
  // Per material point (class order; this run's, not those of a run before a restart): what the
  // ranks' load and a cost model are made of.
  std::vector<double> rank, cost, grains;
  for (const PointClass& pc : classes_) {
    rank.push_back(static_cast<double>(pc.rank));
    cost.push_back(pc.cost);
    grains.push_back(pc.spec.kind == coupling::PointKind::rve
                         ? static_cast<double>(coupling::rve_sample_grains(pc.spec, pc.spec.in_situ.porosity))
                         : 0.0);  // a DEM sample's grains (0: a continuum point)
  }
  dem::io::JsonObject points;
  points.add("rank", rank)
      .add("grains", grains)
      .add("cost", cost)
      .add("consolidation_s", s.point_consolidation_seconds)
      .add("trials", s.point_trials)
      .add("trials_continued", s.point_trials_continued)
      .add("trial_particle_steps", s.point_trial_particle_steps)
      .add("trial_s", s.point_trial_seconds);
  dem::io::JsonObject j;
  j.add("status", s.status)
      .add("message", s.message)
      .add("version", std::string(SSCM_VERSION))
      .add("case", case_.file)
      .add("wall_seconds", s.wall_seconds)
      .add("cpu", dem::io::cpu_model())
      .add("ranks", run.ranks)
      .add("threads_per_rank", run.threads_per_rank)
      .add("total_compaction_m", s.total_compaction_m)
      .add("blocks", static_cast<std::int64_t>(geometry_.cells.size()))
      .add("material_points", static_cast<std::int64_t>(classes_.size()))
      .add("material_kind", std::string(to_string(case_.material.kind)))
      .add("steps", s.steps)
      .add("cuts", s.cuts)
      .add("solver", solver_name(case_))
      .add("newton_iterations", static_cast<std::int64_t>(s.newton_iterations))
      .add("material_point_steps", static_cast<std::int64_t>(s.material_point_steps))
      .add("last_date", last_date(records_.back()))
      .add("time_split", time_split)
      .add("points", points);
  j.write(folder_ / "summary.json");
}

void ColumnOutput::plot(bool quiet) const {
  // The script beside the executable (bin/../share/sscm), not in the source tree.
  const std::string why_not =
      dem::io::run_plot_script("plot_column.py", {folder_.string()}, dem::io::ScriptOutput::silenced);
  if (!why_not.empty() && !quiet)
    std::fprintf(stderr, "sscm-column: %s; the data files are written\n", why_not.c_str());
}

}  // namespace sscm::reservoir
