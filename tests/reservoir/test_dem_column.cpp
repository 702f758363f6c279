// A three-block DEM column end to end: the RVE (reduced sample, size_factor 0.3, in-situ state
// 10 / 6 MPa as in tests/coupling/rve_fmu/) as the material point of one class shared by the
// three blocks, stepped through 20 bar of uniform depletion in two steps.
//
// What must hold: the run completes; every block of the class has the same strain to
// round-off, since the pressure drop is uniform and the cells differ only by in-situ offsets
// (sigma'_i = sigma'_c(eps_c) + offset_i + T_c (eps_i - eps_c), and equilibrium makes every
// Delta sigma'_i = alpha dp); the compaction is the sum of eps_i h_i; the strain per bar is
// positive and of the order of the lab samples' (1e-6 to 1e-4 per bar); DEM diagnostics reach
// the log (broken grains a count, not NaN). And the same sample, with correlated parameters at
// the Zeerijp column's 35 / 22 MPa, through 50 bar in 5 bar steps with the decoupled update,
// with and without continued trials: the same log within the solver's stated bound, for fewer
// trials from the committed state. (At 10 / 6 MPa the small sample stiffens so fast that every
// first trial overshoots, and no correction goes on the way of the trial before it.)
#include <gtest/gtest.h>
#include <petscsys.h>

#include <filesystem>
#include <fstream>

#include "helpers.hpp"
#include "reservoir/column_case.hpp"
#include "reservoir/solver.hpp"

namespace sscm::reservoir {
namespace {

namespace fs = std::filesystem;

TEST(ColumnDem, ThreeBlocksShareOneSampleEndToEnd) {
  const fs::path dir = fs::path(SSCM_TEST_OUT) / "dem_column";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "history.csv") << "date,pressure_bar\n2000-01-01,350\n2001-01-01,330\n";
  const std::string text = R"([column]
top_depth_m = 2940.0
blocks = 3
block_thickness_m = 7.0
porosity = 0.215

[stress]
sigma_v_eff_MPa = 10.0
sigma_h_eff_MPa = 6.0

[pressure]
history = "history.csv"
fluid = "liquid"
max_step_bar = 10

[material]
kind = "rve"
size_factor = 0.3
correlated_material = false
class_porosity_width = 0.05
class_stress_tolerance_MPa = 1.0

[solver]
residual_atol_kPa = 1.0
)";
  ColumnCase c = parse_column_case(text, (dir / "column.toml").string(), dir);
  ColumnSolver s(c, PETSC_COMM_WORLD, test::quiet(dir / "out", 0));
  ASSERT_EQ(s.classes().size(), 1u) << "the three blocks share one sample";
  const RunSummary r = s.run();
  ASSERT_EQ(r.status, "ok") << r.message;
  EXPECT_EQ(r.steps, 2);
  // Read the log back (17 digits).
  std::vector<double> eps, rate, broken;
  for (const auto& row : test::csv_rows(dir / "out" / "compaction_log.csv")) {
    eps.push_back(row[4]);
    rate.push_back(row[5]);
    broken.push_back(row[7]);
  }
  ASSERT_EQ(eps.size(), 3u);
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    // Same strain: the offsets cancel at equilibrium up to the solver's residual (1 kPa over a
    // tangent of order 1e9-1e10 Pa: 1e-6 of a strain of 1e-4 is ample).
    EXPECT_NEAR(eps[i], eps[0], 1e-3 * std::abs(eps[0])) << i;
    EXPECT_GT(rate[i], 1e-6);
    EXPECT_LT(rate[i], 1e-4);
    EXPECT_GE(broken[i], 0.0);
    sum += eps[i] * 7.0;
  }
  EXPECT_NEAR(r.total_compaction_m, sum, 1e-12);
}

// Continued trials (coupling/material_point.hpp, [solver] continue_trials) change the converged
// strains by what a continued part's extra stiffness moves the stress at a strain (a fraction of
// a kPa) over the tangent: each block's window rate stays within its stated solver bound
// (strain_per_bar_uncertainty, what a 1 kPa stress error at each end allows) of the run without
// them, and the cumulative strain within 1e-3 of itself. The continued run takes fewer trials
// from the committed state than the other takes in all, continues some, and spends fewer DEM
// particle-steps on its trials.
TEST(ColumnDem, ContinuedTrialsGiveTheLogWithinTheSolversBound) {
  const fs::path dir = fs::path(SSCM_TEST_OUT) / "dem_column_continued";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "history.csv") << "date,pressure_bar\n2000-01-01,350\n2005-01-01,300\n";
  const auto run = [&](bool on) {
    const std::string text = std::string(R"([column]
top_depth_m = 2940.0
blocks = 2
block_thickness_m = 7.0
porosity = 0.215

[stress]
sigma_v_eff_MPa = 35.0
sigma_h_eff_MPa = 22.0

[pressure]
history = "history.csv"
fluid = "liquid"
max_step_bar = 5
rate_window = ["2002-01-01", "2004-01-01"]

[material]
kind = "rve"
size_factor = 0.3
correlated_material = true
class_porosity_width = 0.05
class_stress_tolerance_MPa = 1.0

[solver]
method = "decoupled"
residual_atol_kPa = 1.0
continue_trials = )") + (on ? "true" : "false") +
                             "\n";
    const fs::path out = dir / (on ? "continued" : "fresh");
    ColumnCase c = parse_column_case(text, (dir / "column.toml").string(), dir);
    ColumnSolver s(c, PETSC_COMM_WORLD, test::quiet(out, 0));
    const RunSummary r = s.run();
    EXPECT_EQ(r.status, "ok") << r.message;
    return std::make_pair(r, test::csv_rows(out / "compaction_log.csv"));
  };
  const auto [fresh, fresh_log] = run(false);
  const auto [continued, continued_log] = run(true);
  ASSERT_EQ(fresh.point_trials.size(), 1u);
  ASSERT_EQ(continued.point_trials.size(), 1u);
  EXPECT_EQ(fresh.point_trials_continued[0], 0.0);
  EXPECT_GT(continued.point_trials_continued[0], 0.0);
  EXPECT_LT(continued.point_trials[0] - continued.point_trials_continued[0], fresh.point_trials[0]);
  EXPECT_LT(continued.point_trial_particle_steps[0], fresh.point_trial_particle_steps[0]);
  ASSERT_EQ(fresh_log.size(), 2u);
  ASSERT_EQ(continued_log.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(continued_log[i][4], fresh_log[i][4], 1e-3 * fresh_log[i][4])
        << "cumulative strain, block " << i;
    EXPECT_GT(fresh_log[i][6], 0.0);
    EXPECT_NEAR(continued_log[i][5], fresh_log[i][5], fresh_log[i][6]) << "strain per bar, block " << i;
  }
}

}  // namespace
}  // namespace sscm::reservoir
