// The Zeerijp-3a case files (cases/zeerijp3a/): they parse, their 31 blocks are the porosity CSV's,
// the DSS window's dates are step boundaries, and over that window
//   - a linear column's strain per bar is C_m alpha exactly in every block (each block's effective
//     stress rises by alpha times its own pressure drop, whatever the gas gradient);
//   - an RTiCM column's strain per bar equals that of one RTiCM point driven on its own through the
//     block's stress path sigma'(t) = sigma_v0' + alpha (p(t0) - p(t)) over the same steps (a scalar
//     Newton on the point's exact tangent, no column, no PETSc): the column adds nothing but the
//     equilibrium, to the solver's tolerance.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <petscsys.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <utility>

#include "coupling/points/in_process.hpp"
#include "coupling/rve_fmu/rve_point.hpp"
#include "dem/io/csv.hpp"
#include "dem/packing/generator.hpp"
#include "helpers.hpp"
#include "reservoir/column.hpp"
#include "reservoir/column_case.hpp"
#include "reservoir/solver.hpp"

namespace sscm::reservoir {
namespace {

namespace fs = std::filesystem;
using test::csv_rows;
using test::quiet;
const fs::path kCase = fs::path(SSCM_SOURCE_DIR) / "cases/zeerijp3a/column.toml";

TEST(ZeerijpCase, BlocksMatchThePorosityLogAndTheWindowIsOnStepBoundaries) {
  for (const char* name : {"column.toml", "column_core_porosity.toml"}) {
    const fs::path file = kCase.parent_path() / name;
    const ColumnCase c = read_column_case(file);
    const char* log =
        std::string(name) == "column.toml" ? "porosity_log_reconstructed.csv" : "core_plug_blocks.csv";
    const dem::io::CsvTable t = dem::io::read_csv(kCase.parent_path() / log);
    ASSERT_EQ(c.blocks.size(), 31u) << name;
    ASSERT_EQ(t.rows.size(), 31u) << name;
    for (std::size_t i = 0; i < 31; ++i) {
      EXPECT_EQ(c.blocks[i].top_m,
                std::stod(t.rows[i].fields[static_cast<std::size_t>(t.column("depth_top_m"))]));
      EXPECT_EQ(c.blocks[i].porosity,
                std::stod(t.rows[i].fields[static_cast<std::size_t>(t.column("porosity"))]));
    }
    EXPECT_EQ(c.blocks.front().top_m, 2940.0);
    EXPECT_EQ(c.blocks.back().bottom_m, 3157.0);
    const PressureHistory h = PressureHistory::read(c.history_path);
    const auto plan = plan_steps(h, c.start_day, c.end_day, c.max_step_Pa, c.output_days);
    int hits = 0;
    for (const auto& s : plan)
      if (s.day == static_cast<double>(parse_date("2016-04-01")) ||
          s.day == static_cast<double>(parse_date("2016-11-01")))
        ++hits;
    EXPECT_EQ(hits, 2) << "both DSS window dates are step ends";
    EXPECT_EQ(c.rate_start_day, parse_date("2016-04-01"));
    EXPECT_EQ(c.rate_end_day, parse_date("2016-11-01"));
  }
}

// The column study's fitted surrogates (cases/study/column/fit_*.csv) are parameter tables the
// Zeerijp case accepts, and a linear column on the secant fit gives every block the C_m the table
// interpolates at its porosity as its window rate (the closed form of the linear law).
TEST(ZeerijpCase, TheStudysFittedTablesRunTheCase) {
  const fs::path study = fs::path(SSCM_SOURCE_DIR) / "cases/study/column";
  for (const char* table : {"fit_linear_secant.csv", "fit_linear_window.csv"})
    EXPECT_FALSE(read_column_case(kCase, {"material.kind=\"linear\"",
                                          std::string("material.linear.parameter_table=\"../study/column/") +
                                              table + "\""})
                     .material.parameter_table.empty())
        << table;
  for (const char* table : {"fit_rticm.csv", "fit_rticm_nam_shape.csv"})
    EXPECT_FALSE(read_column_case(
                     kCase, {"material.kind=\"rticm\"",
                             std::string("material.rticm.parameter_table=\"../study/column/") + table + "\""})
                     .material.parameter_table.empty())
        << table;
  const fs::path out = fs::path(SSCM_TEST_OUT) / "zeerijp_secant";
  fs::remove_all(out);
  const ColumnCase c = read_column_case(
      kCase, {"material.kind=\"linear\"", "material.class_porosity_width=0", "solver.residual_atol_kPa=1e-6",
              "material.linear.parameter_table=\"../study/column/fit_linear_secant.csv\""});
  ColumnSolver s(c, PETSC_COMM_WORLD, quiet(out));
  ASSERT_EQ(s.run().status, "ok");
  const auto rows = csv_rows(out / "compaction_log.csv");
  const dem::io::CsvTable t = dem::io::read_csv(study / "fit_linear_secant.csv");
  std::vector<double> phi, cm;
  for (const auto& r : t.rows) phi.push_back(std::stod(r.fields[0])), cm.push_back(std::stod(r.fields[1]));
  ASSERT_EQ(rows.size(), 31u);
  for (const auto& r : rows) {
    const double p = std::clamp(r[3], phi.front(), phi.back());
    std::size_t j = 0;
    while (j + 2 < phi.size() && phi[j + 1] < p) ++j;
    const double expected =
        0.1 * (cm[j] + (p - phi[j]) / (phi[j + 1] - phi[j]) * (cm[j + 1] - cm[j]));  // 1/bar
    EXPECT_NEAR(r[5], expected, 1e-7 * expected) << "block " << r[0];
  }
}

// RTiCM creeps over a step, so a step carries an error of its length besides the solver's. Against
// a run in steps of 0.5 bar and 10 days with a tight solver: (1) the case's run (5 bar, 1 kPa)
// with steps of at most 30 days has every block's window rate within the solver part it states,
// strain_per_bar_uncertainty; (2) with the tight solver, limiting the steps to 30 days brings the
// largest rate error down from what 5-bar steps alone leave.
TEST(ZeerijpCase, TheStatedSolverUncertaintyCoversAFinerStepRun) {
  const auto run = [](const std::string& name, std::vector<std::string> sets) {
    const fs::path out = fs::path(SSCM_TEST_OUT) / name;
    fs::remove_all(out);
    sets.insert(sets.end(), {"material.kind=\"rticm\"", "material.class_porosity_width=0"});
    ColumnSolver s(read_column_case(kCase, sets), PETSC_COMM_WORLD, quiet(out));
    EXPECT_EQ(s.run().status, "ok") << name;
    return csv_rows(out / "compaction_log.csv");
  };
  const auto fine = run("zeerijp_rticm_fine", {"pressure.max_step_bar=0.5", "pressure.max_step_days=10",
                                               "solver.residual_atol_kPa=1e-6"});
  const auto stated = run("zeerijp_rticm_30d", {"pressure.max_step_days=30"});
  const auto long_steps = run("zeerijp_rticm_tight", {"solver.residual_atol_kPa=1e-6"});
  const auto short_steps =
      run("zeerijp_rticm_tight_30d", {"solver.residual_atol_kPa=1e-6", "pressure.max_step_days=30"});
  ASSERT_EQ(fine.size(), 31u);
  double worst_long = 0.0, worst_short = 0.0;
  for (std::size_t i = 0; i < fine.size(); ++i) {
    EXPECT_LE(std::abs(stated[i][5] - fine[i][5]), stated[i][6]) << "block " << fine[i][0];
    worst_long = std::max(worst_long, std::abs(long_steps[i][5] / fine[i][5] - 1.0));
    worst_short = std::max(worst_short, std::abs(short_steps[i][5] / fine[i][5] - 1.0));
  }
  EXPECT_LT(worst_short, worst_long);
  EXPECT_GT(worst_long, 0.0);
}

// The continuous estimate of the pressure history is one --set away: the same dates up to the
// last Zeerijp value (2013-02-05), then about 13 bar above the joined series at the DSS window
// (about 100 bar in 2016 against about 87), and a linear column on it runs.
TEST(ZeerijpCase, TheContinuousPressureHistoryIsOneSetAway) {
  const ColumnCase joined = read_column_case(kCase, {"material.kind=\"linear\""});
  const ColumnCase continuous = read_column_case(
      kCase, {"material.kind=\"linear\"", "pressure.history=\"pressure_history_continuous.csv\""});
  const PressureHistory a = PressureHistory::read(joined.history_path);
  const PressureHistory b = PressureHistory::read(continuous.history_path);
  const double before = static_cast<double>(parse_date("2013-02-05"));
  EXPECT_EQ(a.pressure_Pa(before), b.pressure_Pa(before));
  const double window = static_cast<double>(joined.rate_start_day);
  EXPECT_NEAR(a.pressure_Pa(window) * 1e-5, 87.0, 1.5);
  EXPECT_NEAR(b.pressure_Pa(window) * 1e-5, 100.0, 1.5);
  const fs::path out = fs::path(SSCM_TEST_OUT) / "zeerijp_continuous";
  fs::remove_all(out);
  ColumnSolver s(continuous, PETSC_COMM_WORLD, quiet(out));
  EXPECT_EQ(s.run().status, "ok");
}

TEST(ZeerijpCase, LinearWindowRateIsTheCompactionCoefficient) {
  const fs::path out = fs::path(SSCM_TEST_OUT) / "zeerijp_linear";
  fs::remove_all(out);
  // Every block its own point, as run.sh runs the continuum kinds (the case's classes would give each block
  // its class's point, scaled by class_scaling_table).
  ColumnSolver s(read_column_case(kCase, {"material.kind=\"linear\"", "material.class_porosity_width=0",
                                          "solver.residual_atol_kPa=1e-6"}),
                 PETSC_COMM_WORLD, quiet(out));
  ASSERT_EQ(s.run().status, "ok");
  const auto rows = csv_rows(out / "compaction_log.csv");
  ASSERT_EQ(rows.size(), 31u);
  // C_m = 1e-4 /MPa = 1e-5 /bar, alpha = 1. The window change of a block's strain is 1.4e-5; a
  // residual of 1e-3 Pa moves it by 1e-3 / 1e10 = 1e-13: 1e-7 relative is what the rate resolves.
  for (const auto& r : rows) EXPECT_NEAR(r[5], 1e-5, 1e-7 * 1e-5) << "block " << r[0];
}

TEST(ZeerijpCase, RticmWindowRateEqualsASinglePointAlongTheBlockStressPath) {
  const fs::path out = fs::path(SSCM_TEST_OUT) / "zeerijp_rticm";
  fs::remove_all(out);
  // Every block its own point: with the case's classes, blocks share a point and differ from it to
  // first order only (measured: up to 1 % in the window rate, blocks 16 and 31).
  const ColumnCase c = read_column_case(
      kCase, {"material.kind=\"rticm\"", "solver.residual_atol_kPa=1e-6", "material.class_porosity_width=0"});
  ColumnSolver s(c, PETSC_COMM_WORLD, quiet(out));
  const RunSummary r = s.run();
  ASSERT_EQ(r.status, "ok");
  ASSERT_EQ(r.cuts, 0);
  const auto rows = csv_rows(out / "compaction_log.csv");
  const ColumnGeometry& g = s.geometry();
  const PressureHistory h = PressureHistory::read(c.history_path);
  const auto plan = plan_steps(h, c.start_day, c.end_day, c.max_step_Pa, c.output_days);
  for (const std::size_t i : {std::size_t{0}, std::size_t{15}, std::size_t{30}}) {
    const Cell& cell = g.cells[i];
    coupling::SurrogateInSitu in_situ;
    in_situ.porosity = cell.porosity;
    in_situ.sigma_v0_MPa = cell.sigma_v0_eff_Pa * 1e-6;
    in_situ.sigma_h0_MPa = cell.sigma_h0_eff_Pa * 1e-6;
    rticm::Parameters p = c.material.rticm;
    p.compressibility_per_MPa = c.material.C_m_per_MPa;
    p.sigma_ref_MPa = in_situ.sigma_v0_MPa;
    coupling::RticmPoint point(p, in_situ);
    const double p0 = g.pore_pressure_Pa(i, h.pressure_Pa(static_cast<double>(c.start_day)));
    double day = static_cast<double>(c.start_day), eps = 0.0, eps_w0 = 0.0, eps_w1 = 0.0;
    for (const auto& step : plan) {
      const double dt = (step.day - day) * 86400.0;
      const double target = cell.sigma_v0_eff_Pa + c.biot * (p0 - g.pore_pressure_Pa(i, step.pressure_Pa));
      for (int it = 0; it < 50; ++it) {
        const coupling::Trial& t = point.trial(eps, dt);
        ASSERT_TRUE(t.ok()) << t.reason;
        const double res = t.response.sigma_v_Pa - target;
        if (std::abs(res) < 1e-6) break;
        eps -= res / t.response.tangent_Pa;
      }
      point.commit(eps, dt);
      day = step.day;
      if (day == static_cast<double>(c.rate_start_day)) eps_w0 = eps;
      if (day == static_cast<double>(c.rate_end_day)) eps_w1 = eps;
    }
    const double dp_bar = (g.pore_pressure_Pa(i, h.pressure_Pa(static_cast<double>(c.rate_start_day))) -
                           g.pore_pressure_Pa(i, h.pressure_Pa(static_cast<double>(c.rate_end_day)))) *
                          1e-5;
    const double single = (eps_w1 - eps_w0) / dp_bar;
    // Both solve the same equilibria to residuals below 1e-3 Pa (1e-13 in strain over a window
    // change of 1.2e-5): 1e-6 relative.
    EXPECT_NEAR(rows[i][5], single, 1e-6 * single) << "block " << cell.block;
  }
}

// The full-size reference (column_reference.toml): the main job's case with one size-1.0 DEM
// sample per block, so 31 points, each of one block at its own porosity, none scaled; the rest of
// its point settings are the main job's.
TEST(ZeerijpCase, TheReferenceHasOneFullSizeSamplePerBlock) {
  const ColumnCase ref = read_column_case(kCase.parent_path() / "column_reference.toml");
  const ColumnCase main_job = read_column_case(kCase);
  ASSERT_EQ(ref.material.kind, coupling::PointKind::rve);
  ColumnGeometry g = build_column(ref, PressureHistory::read(ref.history_path));
  const std::vector<PointClass> points = group_cells(ref, g, 2);
  ASSERT_EQ(ref.blocks.size(), 31u);
  ASSERT_EQ(points.size(), ref.blocks.size());
  EXPECT_TRUE(ref.class_scaling_table.empty());
  for (std::size_t k = 0; k < points.size(); ++k) {
    SCOPED_TRACE(points[k].spec.name);
    ASSERT_EQ(points[k].cells.size(), 1u);
    EXPECT_EQ(points[k].cells.front(), static_cast<int>(k));
    EXPECT_EQ(points[k].spec.rve.size_factor, 1.0);
    EXPECT_EQ(points[k].porosity, ref.blocks[k].porosity);
  }
  EXPECT_EQ(ref.material.rve.seed, main_job.material.rve.seed);
  EXPECT_EQ(ref.material.rve.step_affine_flow, main_job.material.rve.step_affine_flow);
  EXPECT_EQ(ref.material.rve.step_max_inertial_number, main_job.material.rve.step_max_inertial_number);
  EXPECT_EQ(ref.residual_atol_Pa, main_job.residual_atol_Pa);
  EXPECT_EQ(ref.method, main_job.method);
}

// [material.rve] step_affine_flow reaches every class's point; a value that is not a boolean is
// refused naming the key.
TEST(ZeerijpCase, StepAffineFlowKeyReachesEveryClass) {
  const auto flows = [](const std::vector<std::string>& overrides) {
    const ColumnCase c = read_column_case(kCase, overrides);
    ColumnGeometry g = build_column(c, PressureHistory::read(c.history_path));
    std::vector<bool> f;
    for (const PointClass& pc : group_cells(c, g, 2)) f.push_back(pc.spec.rve.step_affine_flow);
    return f;
  };
  for (const bool on : {false, true}) {
    const std::vector<bool> f =
        flows({"material.kind=\"rve\"", fmt::format("material.rve.step_affine_flow={}", on)});
    ASSERT_FALSE(f.empty());
    for (const bool x : f) EXPECT_EQ(x, on);
  }
  try {
    (void)read_column_case(kCase, {"material.kind=\"rve\"", "material.rve.step_affine_flow=3"});
    ADD_FAILURE() << "step_affine_flow = 3 accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("step_affine_flow"), std::string::npos) << e.what();
  }
}

// The per-class grain-count floor ([material.rve] min_grains): with the case's 0.6 size factor the
// 26.4 % class holds 502 grains and the others 926-1,233 (the case README). A floor of 900 raises
// only the classes below it, each to at least 900 grains by the generator's own count (round of
// expected_count, dem/packing/generator.cpp), and leaves the others' factor as it was; 0 (the
// default) changes nothing. The box is the paper's, as in the RVE FMU's default case.
TEST(ZeerijpCase, MinGrainsRaisesOnlyTheClassesBelowIt) {
  const auto classes_of = [](const std::vector<std::string>& overrides) {
    const ColumnCase c = read_column_case(kCase, overrides);
    ColumnGeometry g = build_column(c, PressureHistory::read(c.history_path));
    return std::pair{c, group_cells(c, g, 2)};
  };
  const auto grains = [](const PointClass& pc) {
    return sscm::coupling::rve_sample_grains(pc.spec, pc.sample_porosity);
  };
  const auto [plain_case, plain] = classes_of({"material.kind=\"rve\""});
  EXPECT_EQ(plain_case.material.min_grains, 0);
  const auto [floor_case, floored] = classes_of({"material.kind=\"rve\"", "material.rve.min_grains=900"});
  EXPECT_EQ(floor_case.material.min_grains, 900);
  ASSERT_EQ(plain.size(), floored.size());
  int raised = 0;
  for (std::size_t k = 0; k < plain.size(); ++k) {
    const std::int64_t before = grains(plain[k]);
    SCOPED_TRACE(plain[k].spec.name);
    if (before >= 900) {
      EXPECT_EQ(floored[k].spec.rve.size_factor, plain[k].spec.rve.size_factor);
    } else {
      ++raised;
      EXPECT_GT(floored[k].spec.rve.size_factor, plain[k].spec.rve.size_factor);
      EXPECT_GE(grains(floored[k]), 900);
      EXPECT_LE(grains(floored[k]), 902);  // raised to the floor, not past it
    }
  }
  EXPECT_GE(raised, 1) << "the 26.4 % class (502 grains) is below 900";
  // The paper's box is the RVE FMU's default case's.
  const toml::table def = toml::parse(sscm::rve_fmu::default_case_text());
  const toml::array& box = *def["sample"]["box_mm"].as_array();
  for (int a = 0; a < 3; ++a)
    EXPECT_EQ(box[static_cast<std::size_t>(a)].value<double>().value() * 1e-3, dem::packing::kPaperBoxM[a]);
}

}  // namespace
}  // namespace sscm::reservoir
