// The column solver against closed forms and invariants (reservoir/solver.hpp):
//   - linear point, uniform depletion: total compaction = sum_i C_m alpha dp h_i, to round-off
//     (the law is linear and the column statically determinate: Newton's first iterate is exact);
//   - gravity alone: the solved total stress of every cell is the lithostatic stress at
//     mid-cell, sigma_top + g sum_{k<i} rho_k h_k + g rho_i h_i / 2, and nothing moves;
//   - a gas gradient: each cell follows its own pressure drop, eps_i = C_m alpha dp_i;
//   - RTiCM: the column against an independent stress-driven integration of the same law;
//   - the residual is a pure function of u (evaluated twice: bitwise equal);
//   - a refused trial cuts the step and the run completes; a material failure stops the run and
//     names the cell; a restart from a checkpoint equals the uninterrupted run.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <petscsys.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "coupling/points/in_process.hpp"
#include "coupling/rve_fmu/point_fields.hpp"
#include "coupling/surrogates/rticm/rticm.hpp"
#include "dem/contact/sscm_parameters.hpp"
#include "dem/io/case_error.hpp"
#include "dem/packing/parameters.hpp"
#include "dem/rve/parameters.hpp"
#include "helpers.hpp"
#include "reservoir/column_case.hpp"
#include "reservoir/solver.hpp"

namespace sscm::reservoir {
namespace {

namespace fs = std::filesystem;
using test::csv_rows;
using test::quiet;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(SSCM_TEST_OUT) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

// The body of a CSV without its comment lines (they hold the status line and the version).
std::string body(const fs::path& p) {
  std::ifstream f(p);
  std::string line, out;
  while (std::getline(f, line))
    if (line.empty() || line[0] != '#') out += line + "\n";
  return out;
}

// A column case: `blocks` blocks of 7 m from 2940 m, the given [pressure] and [material] text.
ColumnCase make_case(const fs::path& dir, const std::string& history, const std::string& pressure,
                     const std::string& material, int blocks = 4, const std::string& extra = "") {
  write(dir / "history.csv", history);
  const std::string text = "[column]\ntop_depth_m = 2940.0\nblocks = " + std::to_string(blocks) +
                           "\nblock_thickness_m = 7.0\nporosity = 0.2\n\n[stress]\nsigma_v_eff_MPa = 35.0\n"
                           "sigma_h_eff_MPa = 22.0\n\n[pressure]\nhistory = \"history.csv\"\n" +
                           pressure + "\n\n[material]\n" + material + "\n" + extra;
  return parse_column_case(text, (dir / "column.toml").string(), dir);
}

// Each block's cumulative strain from a run's compaction_log.csv (column 5, 17 digits).
std::vector<double> logged_strains(const fs::path& out) {
  std::vector<double> eps;
  for (const auto& row : csv_rows(out / "compaction_log.csv")) eps.push_back(row[4]);
  return eps;
}

const char* kLinearHistory = "date,pressure_bar\n1965-01-01,350\n2015-01-01,100\n";

// The column's [material.rve] takes every setting of the RVE point but its in-situ state
// (coupling/rve_fmu/point_fields.hpp, the FMU's parameters): absent, the FMU's default (the
// column's correlated_material: true); given inside its range, that value.
TEST(ColumnCase, RveKeysAreThePointTable) {
  const auto dir = scratch("rve_keys");
  using sscm::rve_fmu::PointRole;
  const ColumnCase plain = make_case(dir, kLinearHistory, "", "kind = \"rve\"");
  for (const auto& f : sscm::rve_fmu::kPointFields) {
    const dem::Parameter& p = *f.field.parameter;
    SCOPED_TRACE(p.name);
    if (!f.column || f.role == PointRole::in_situ) continue;
    EXPECT_EQ(f.field.get(plain.material.rve), sscm::rve_fmu::column_default(f));
    // A derived default's sentinel lies outside the range: from 1 then.
    const double d = std::isnan(f.derived) ? sscm::rve_fmu::column_default(f) : 1.0;
    double v = f.field.type() == dem::ValueType::boolean   ? 1.0 - d
               : f.field.type() == dem::ValueType::integer ? d + 1.0
                                                           : d * 0.9;
    if (!p.range.contains(v)) v = f.field.type() == dem::ValueType::integer ? d - 1.0 : d * 0.99;
    ASSERT_TRUE(p.range.contains(v));
    std::string text =
        fmt::format("kind = \"rve\"\n{} = {}", p.name,
                    f.field.type() == dem::ValueType::boolean   ? (v != 0.0 ? "true" : "false")
                    : f.field.type() == dem::ValueType::integer ? fmt::format("{}", static_cast<long long>(v))
                                                                : fmt::format("{:.17g}", v));
    const bool table1 =
        std::any_of(dem::contact::kSscmParameters.begin(), dem::contact::kSscmParameters.end(),
                    [&](const auto& e) { return e.table1 && e.paper == &p; });
    if (table1) text += "\ncorrelated_material = false";
    const ColumnCase c = make_case(dir, kLinearHistory, "", text);
    EXPECT_EQ(f.field.get(c.material.rve), v);
  }
}

TEST(ColumnLinear, UniformDepletionGivesTheClosedFormCompaction) {
  const auto dir = scratch("linear_uniform");
  ColumnCase c = make_case(dir, kLinearHistory, "fluid = \"liquid\"\nmax_step_bar = 30",
                           "kind = \"linear\"\nC_m_per_MPa = 2e-4");
  ColumnSolver s(c, PETSC_COMM_WORLD, quiet(dir / "out"));
  const RunSummary r = s.run();
  ASSERT_EQ(r.status, "ok") << r.message;
  // sum C_m alpha dp h = 2e-4 /MPa * 25 MPa * 28 m; round-off of a few hundred additions of
  // numbers of order 1e-2: 1e-12 relative.
  const double expected = 2e-4 * 25.0 * 28.0;
  EXPECT_NEAR(r.total_compaction_m, expected, 1e-12 * expected);
  EXPECT_EQ(r.steps, 9);  // ceil(250 bar / 30 bar)
  EXPECT_EQ(r.cuts, 0);
}

// The keys of an RVE point take the ranges that case files and the sscm_rve FMU have (one
// definition each: dem/packing/parameters.hpp, dem/rve/parameters.hpp).
TEST(ColumnCase, RveKeysTakeTheCaseFilesRanges) {
  const auto dir = scratch("rve_ranges");
  struct Bad {
    const char* key;
    const char* value;
    const dem::Parameter& definition;
  };
  const Bad bad[] = {
      {"threads", "257", dem::rve::parameter::threads},
      {"size_factor", "0", dem::packing::parameter::size_factor},
      {"seed", "-1", dem::packing::parameter::seed},
      {"step_equilibrium_unbalanced_ratio", "1", dem::rve::parameter::equilibrium_unbalanced_ratio},
      {"shear_form", "3", dem::contact::sscm_parameter::shear_form},
      // Derived defaults: a given value other than the sentinel within the lab's range.
      {"time_step_s", "-1", sscm::rve_fmu::parameter::time_step_s},
      {"auto_rate_stress_floor_MPa", "-2", sscm::rve_fmu::parameter::auto_rate_stress_floor_MPa},
      {"history_retention_um", "-0.5", sscm::rve_fmu::parameter::history_retention_um}};
  for (const Bad& b : bad) {
    try {
      (void)make_case(dir, kLinearHistory, "", std::string("kind = \"rve\"\n") + b.key + " = " + b.value);
      ADD_FAILURE() << b.key << " = " << b.value << " accepted";
    } catch (const dem::config::CaseError& e) {
      const std::string expected = std::string("material.") + b.key + ": must be " +
                                   dem::describe(b.definition.range) + "; got " + b.value;
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
          << e.what() << "\n  expected " << expected;
    }
  }
  EXPECT_NO_THROW((void)make_case(dir, kLinearHistory, "", "kind = \"rve\"\nthreads = 256\nseed = 0"));
  EXPECT_NO_THROW((void)make_case(
      dir, kLinearHistory, "", "kind = \"rve\"\nhistory_retention_um = 0\nauto_rate_stress_floor_MPa = 3"));
}

TEST(ColumnLinear, EveryJacobianChoiceReachesTheClosedForm) {
  // The trial tangents, finite differences through trials (coloured) and quasi-Newton are three
  // routes to the same equilibrium: each must land on sum C_m alpha dp h within the residual
  // tolerance (1e-6 kPa over a tangent of 1e10 Pa: a strain of 1e-13; 1e-9 relative is ample).
  // The decoupled update (no global system) is the fourth route.
  for (const std::string jacobian : {"tangent", "fd", "qn", "decoupled"}) {
    const auto dir = scratch(std::string("jacobian_") + jacobian);
    const std::string solver =
        jacobian == "decoupled" ? "method = \"decoupled\"\n" : "jacobian = \"" + jacobian + "\"\n";
    ColumnCase c = make_case(dir, kLinearHistory, "fluid = \"liquid\"\nmax_step_bar = 50",
                             "kind = \"linear\"\nC_m_per_MPa = 1e-4", 4,
                             "[solver]\nresidual_atol_kPa = 1e-6\n" + solver);
    ColumnSolver s(c, PETSC_COMM_WORLD, quiet(dir / "out"));
    const RunSummary r = s.run();
    ASSERT_EQ(r.status, "ok") << jacobian << ": " << r.message;
    const double expected = 1e-4 * 25.0 * 28.0;
    EXPECT_NEAR(r.total_compaction_m, expected, 1e-9 * expected) << jacobian;
  }
}

TEST(ColumnLinear, TheFmuPathGivesTheInProcessColumnBitwise) {
  // kind = "fmu" on build/fmu/sscm_linear.fmu runs the same law through fmi2DoStep with a state
  // restore per trial; the column must not see the packaging: the same log, bit for bit.
  const auto dir = scratch("fmu_path");
  ColumnCase in_process =
      make_case(dir, kLinearHistory, "fluid = \"gas\"\nfluid_density_kg_m3 = 200\nmax_step_bar = 40",
                "kind = \"linear\"\nC_m_per_MPa = 2e-4\npoisson_ratio = 0.2", 4);
  ColumnCase fmu =
      make_case(dir, kLinearHistory, "fluid = \"gas\"\nfluid_density_kg_m3 = 200\nmax_step_bar = 40",
                std::string("kind = \"fmu\"\nfmu_file = \"") + SSCM_LINEAR_FMU +
                    "\"\n[material.parameters]\nC_m_per_MPa = 2e-4\npoisson_ratio = 0.2",
                4);
  ColumnSolver a(in_process, PETSC_COMM_WORLD, quiet(dir / "in_process"));
  ColumnSolver b(fmu, PETSC_COMM_WORLD, quiet(dir / "fmu"));
  ASSERT_EQ(a.run().status, "ok");
  ASSERT_EQ(b.run().status, "ok");
  EXPECT_EQ(body(dir / "in_process" / "compaction_log.csv"), body(dir / "fmu" / "compaction_log.csv"));
  EXPECT_EQ(body(dir / "in_process" / "time_series.csv"), body(dir / "fmu" / "time_series.csv"));
}

TEST(ColumnLinear, GravityAloneGivesTheLithostaticProfile) {
  const auto dir = scratch("gravity");
  ColumnCase c =
      make_case(dir, "date,pressure_bar\n1965-01-01,350\n1975-01-01,350\n",
                "fluid = \"gas\"\nfluid_density_kg_m3 = 250", "kind = \"linear\"\nC_m_per_MPa = 1e-4", 5);
  ColumnSolver s(c, PETSC_COMM_WORLD, quiet(dir / "out"));
  const ColumnGeometry& g = s.geometry();
  // Lithostatic: integrate rho g down from the top, independently of build_column.
  double sigma = g.sigma_top_Pa;
  for (std::size_t i = 0; i < g.cells.size(); ++i) {
    const Cell& cell = g.cells[i];
    const double rho = (1.0 - 0.2) * 2650.0 + 0.2 * 250.0;
    EXPECT_NEAR(cell.bulk_density_kg_m3, rho, 1e-9);
    EXPECT_NEAR(cell.sigma_v_total_Pa, sigma + 0.5 * rho * gravity_m_s2 * 7.0, 1e-6) << i;  // 1e-6 Pa of 7e7
    sigma += rho * gravity_m_s2 * 7.0;
  }
  // The reference depth (mid-column, 2957.5 m = mid of cell 2) has sigma_v' = 35 MPa.
  EXPECT_NEAR(g.cells[2].sigma_v0_eff_Pa, 35e6, 1e-6);
  // At u = 0 the residual vanishes: equilibrium holds before any depletion.
  const std::vector<double> u(g.cells.size() + 1, 0.0);
  const auto F = s.residual(u, static_cast<double>(c.start_day) + 365.0);
  for (double f : F) EXPECT_NEAR(f, 0.0, 1e-6);  // Pa, against stresses of 7e7 Pa
  const RunSummary r = s.run();
  ASSERT_EQ(r.status, "ok") << r.message;
  EXPECT_NEAR(r.total_compaction_m, 0.0, 1e-15);
}

TEST(ColumnLinear, EachCellFollowsItsOwnPressureDrop) {
  // A gas whose density scales with pressure: dp_i = dp_ref (1 + rho_f0 g (z_i - z_p) / p0), so
  // the deeper cells lose more pressure. With C_m linear, eps_i = C_m alpha dp_i exactly.
  const auto dir = scratch("gas_gradient");
  ColumnCase c =
      make_case(dir, kLinearHistory, "fluid = \"gas\"\nfluid_density_kg_m3 = 250\nmax_step_bar = 50",
                "kind = \"linear\"\nC_m_per_MPa = 1e-4", 6, "[solver]\nresidual_atol_kPa = 1e-6\n");
  c.biot = 0.9;
  ColumnSolver s(c, PETSC_COMM_WORLD, quiet(dir / "out"));
  const RunSummary r = s.run();
  ASSERT_EQ(r.status, "ok") << r.message;
  const ColumnGeometry& g = s.geometry();
  // From the written log (17 significant digits), against the closed form per cell.
  const std::vector<double> eps = logged_strains(dir / "out");
  ASSERT_EQ(eps.size(), g.cells.size());
  double previous = 0.0;
  for (std::size_t i = 0; i < g.cells.size(); ++i) {
    const double dp = g.pore_pressure_Pa(i, 350e5) - g.pore_pressure_Pa(i, 100e5);
    const double expected = 1e-4 * 1e-6 * 0.9 * dp;
    EXPECT_NEAR(eps[i], expected, 1e-12 * expected) << i;
    EXPECT_GT(eps[i], previous) << "deeper cells lose more pressure";
    previous = eps[i];
  }
}

TEST(ColumnRticm, ConvergesToAStressDrivenIntegrationOfTheSameLawAtSecondOrder) {
  // One RTiCM cell loaded by the column's stress path, sigma(t) = sigma_0 + alpha (p0 - p(t))
  // (20 MPa over 40 years, linear in time), against an independent integration: RK4 in 2e5
  // steps of d eps_i/dt = sigmadot_ref (c_m - c_md)(c_m / c_mref)^(-1/b), c_m = (eps + c_mref
  // sigma_ref) / sigma, eps = c_md (sigma - sigma_ref) + eps_i. The column is strain-driven
  // with the strain linear in time inside each step, so it differs by O(dt^2): halving the step
  // (4 -> 2 bar) must divide the difference by 4 (measured 8.4e-6 -> 2.1e-6 -> 5.3e-7 for 4, 2,
  // 1 bar: ratios 4.00; accepted 3.5-4.5), and at 2 bar it is below 1e-5 relative.
  rticm::Parameters p;
  p.compressibility_per_MPa = 1e-4;
  p.sigma_ref_MPa = 35.0;
  const double T = 14610.0 * 86400.0;  // 1970-01-01 to 2010-01-01
  const double dsig = 20.0;            // MPa
  auto rate = [&](double t, double e_i) {
    const double sigma = 35.0 + dsig * t / T;
    const double eps = p.c_md() * (sigma - 35.0) + e_i;
    const double cm = (eps + p.c_mref() * p.sigma_ref_MPa) / sigma;
    return p.sigma_ref_rate_MPa_per_yr / rticm::seconds_per_year * (cm - p.c_md()) *
           std::pow(cm / p.c_mref(), -1.0 / p.b);
  };
  const int n = 200000;
  const double h = T / n;
  double ei = 0.0;
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    const double k1 = rate(t, ei), k2 = rate(t + h / 2, ei + h / 2 * k1),
                 k3 = rate(t + h / 2, ei + h / 2 * k2), k4 = rate(t + h, ei + h * k3);
    ei += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  const double eps_ref = p.c_md() * dsig + ei;
  std::vector<double> error;
  for (const char* step : {"4", "2"}) {
    const auto dir = scratch(std::string("rticm_") + step);
    ColumnCase c =
        make_case(dir, "date,pressure_bar\n1970-01-01,350\n2010-01-01,150\n",
                  std::string("fluid = \"liquid\"\nmax_step_bar = ") + step,
                  "kind = \"rticm\"\nC_m_per_MPa = 1e-4", 1, "[solver]\nresidual_atol_kPa = 1e-4\n");
    ColumnSolver s(c, PETSC_COMM_WORLD, quiet(dir / "out"));
    const RunSummary r = s.run();
    ASSERT_EQ(r.status, "ok") << r.message;
    error.push_back(std::abs(r.total_compaction_m / 7.0 - eps_ref) / eps_ref);
  }
  EXPECT_LT(error[1], 1e-5);
  EXPECT_NEAR(error[0] / error[1], 4.0, 0.5) << error[0] << " " << error[1];
}

TEST(ColumnSolver, ResidualIsAPureFunctionOfTheDisplacements) {
  const auto dir = scratch("residual_twice");
  ColumnCase c =
      make_case(dir, kLinearHistory, "fluid = \"liquid\"", "kind = \"rticm\"\nC_m_per_MPa = 1e-4", 4);
  ColumnSolver s(c, PETSC_COMM_WORLD, quiet(dir / "out"));
  std::vector<double> u = {3e-3, 2.5e-3, 1.2e-3, 4e-4, 0.0};
  const double day = static_cast<double>(c.start_day) + 400.0;
  const auto a = s.residual(u, day);
  const auto other = s.residual(std::vector<double>{1e-3, 1e-3, 1e-3, 1e-3, 0.0}, day);
  const auto b = s.residual(u, day);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t j = 0; j < a.size(); ++j)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a[j]), std::bit_cast<std::uint64_t>(b[j]));
  EXPECT_NE(a[1], other[1]);
}

// A mock linear law (eps = C (sigma - sigma0)) that refuses any increment above max_increment
// (cut_increment), and fails (material_failure) beyond fail_strain.
PointMaker mock_maker(double compliance_per_Pa, double max_increment, double fail_strain,
                      int failing_class_cells = -1) {
  return [=](const coupling::PointSpec& spec) -> std::unique_ptr<coupling::MaterialPoint> {
    coupling::Response in_situ;
    in_situ.sigma_v_Pa = spec.in_situ.sigma_v0_MPa * 1e6;
    in_situ.sigma_h_Pa = spec.in_situ.sigma_h0_MPa * 1e6;
    in_situ.tangent_Pa = 1.0 / compliance_per_Pa;
    in_situ.tangent_exact = true;
    const bool can_fail =
        failing_class_cells < 0 || spec.name.find("block " + std::to_string(failing_class_cells) + " ") == 0;
    auto law = [=](double eps, double, double committed_eps, const coupling::Trial& committed) {
      coupling::Trial t;
      t.response = committed.response;
      if (std::abs(eps - committed_eps) > max_increment) {
        t.refusal = coupling::Refusal::cut_increment;
        t.reason = "mock: increment too large";
        return t;
      }
      if (can_fail && eps > fail_strain) {
        t.refusal = coupling::Refusal::material_failure;
        t.reason = "mock: breakdown";
        return t;
      }
      t.response.sigma_v_Pa = in_situ.sigma_v_Pa + eps / compliance_per_Pa;
      return t;
    };
    return std::make_unique<coupling::MockMaterialPoint>(law, in_situ);
  };
}

TEST(ColumnSolver, RefusedTrialsCutTheStepAndTheRunCompletes) {
  const auto dir = scratch("cuts");
  // One planned step of 250 bar = 25 MPa: strain 2.5e-3 at C = 1e-10 /Pa; the mock accepts at
  // most 1e-3 per trial from the committed state. The whole step (2.5e-3) and its half (1.25e-3)
  // are refused, the quarter (6.25e-4) converges; the remaining three quarters (1.875e-3) are
  // tried whole again, refused, and taken in two halves (9.375e-4): three cuts, three steps.
  // The same with the decoupled update, whose points are driven one by one (its refusal is the
  // batches' refusal).
  for (const std::string method : {"newton", "decoupled"}) {
    ColumnCase c = make_case(dir, kLinearHistory, "fluid = \"liquid\"\nmax_step_bar = 1000",
                             "kind = \"linear\"", 3, "[solver]\nmethod = \"" + method + "\"\n");
    ColumnSolver s(c, PETSC_COMM_WORLD, quiet(dir / method), mock_maker(1e-10, 1e-3, 1.0));
    const RunSummary r = s.run();
    ASSERT_EQ(r.status, "ok") << method << ": " << r.message;
    EXPECT_EQ(r.cuts, 3) << method;
    EXPECT_EQ(r.steps, 3) << method;
    const double expected = 1e-10 * 25e6 * 21.0;
    EXPECT_NEAR(r.total_compaction_m, expected, 1e-12 * expected) << method;
  }
}

// Cells that share one point differ from it by T_c0 (eps_i - eps_c), T_c0 the point's in-situ
// tangent held for the run. A linear law whose reported trial tangent scatters by +-20 % (as a
// DEM secant does) must still give every cell its own closed form eps_i = C alpha dp_i: the
// scatter may slow Newton (it is in the Jacobian) but not move the answer. With the trial's
// tangent in the offsets, the offset strains (sigma_i - sigma_c) / T would scatter with it.
TEST(ColumnSolver, SharedClassOffsetsDoNotFollowANoisyTangent) {
  const auto dir = scratch("shared_noisy_tangent");
  const double compliance = 1e-10;  // 1/Pa
  PointMaker noisy = [=](const coupling::PointSpec& spec) -> std::unique_ptr<coupling::MaterialPoint> {
    coupling::Response in_situ;
    in_situ.sigma_v_Pa = spec.in_situ.sigma_v0_MPa * 1e6;
    in_situ.sigma_h_Pa = spec.in_situ.sigma_h0_MPa * 1e6;
    in_situ.tangent_Pa = 1.0 / compliance;
    auto law = [=](double eps, double, double, const coupling::Trial& committed) {
      coupling::Trial t;
      t.response = committed.response;
      t.response.sigma_v_Pa = in_situ.sigma_v_Pa + eps / compliance;
      t.response.tangent_Pa = (1.0 + 0.2 * std::sin(3.1e6 * eps)) / compliance;
      return t;
    };
    return std::make_unique<coupling::MockMaterialPoint>(law, in_situ);
  };
  // Newton and the decoupled update (whose scalar iteration uses the same noisy tangent).
  for (const std::string method : {"newton", "decoupled"}) {
    ColumnCase c =
        make_case(dir, kLinearHistory, "fluid = \"gas\"\nfluid_density_kg_m3 = 250\nmax_step_bar = 50",
                  "kind = \"linear\"\nclass_porosity_width = 0.05\nclass_stress_tolerance_MPa = 10", 6,
                  "[solver]\nresidual_atol_kPa = 1e-6\nmethod = \"" + method + "\"\n");
    ColumnSolver s(c, PETSC_COMM_WORLD, quiet(dir / method), noisy);
    ASSERT_EQ(s.classes().size(), 1u) << "the six blocks share one point";
    const RunSummary r = s.run();
    ASSERT_EQ(r.status, "ok") << method << ": " << r.message;
    const ColumnGeometry& g = s.geometry();
    const std::vector<double> eps = logged_strains(dir / method);
    ASSERT_EQ(eps.size(), g.cells.size());
    for (std::size_t i = 0; i < g.cells.size(); ++i) {
      const double expected = compliance * (g.pore_pressure_Pa(i, 350e5) - g.pore_pressure_Pa(i, 100e5));
      // 1e-6 kPa of residual over 1e10 Pa is a strain of 1e-13 (4e-11 relative): 1e-9 is ample.
      EXPECT_NEAR(eps[i], expected, 1e-9 * expected) << method << " cell " << i;
    }
  }
}

// A softening elastic law, sigma' = sigma0' + K e0 ln(1 + eps / e0) with K e0 = 2.5 MPa, whose
// trial tangent is the chord from the committed state (as a DEM sample's secant is). Over each
// 1 MPa step the slope at the step's end is 0.81 of the chord, so an update with the trial's
// tangent closes the residual by a factor of about 0.19 a trial; the decoupled update takes the
// slope through its last two trials (a secant iteration), which converges superlinearly. (The
// slope stays above the update's floor, half the committed tangent.) With a liquid every block
// takes the same 1 MPa a step, so every block's strain is e0 (exp(n / 2.5) - 1) after n steps,
// within the residual over the slope.
TEST(ColumnSolver, DecoupledUpdateTakesTheSecantThroughItsTrials) {
  const auto dir = scratch("decoupled_secant");
  const double K = 1e10, e0 = 2.5e-4;  // Pa, 1
  auto calls = std::make_shared<std::int64_t>(0);
  PointMaker softening = [=](const coupling::PointSpec& spec) -> std::unique_ptr<coupling::MaterialPoint> {
    coupling::Response in_situ;
    in_situ.sigma_v_Pa = spec.in_situ.sigma_v0_MPa * 1e6;
    in_situ.sigma_h_Pa = spec.in_situ.sigma_h0_MPa * 1e6;
    in_situ.tangent_Pa = K;
    auto sigma = [=](double eps) { return in_situ.sigma_v_Pa + K * e0 * std::log1p(eps / e0); };
    auto law = [=](double eps, double, double committed_eps, const coupling::Trial& committed) {
      ++*calls;
      coupling::Trial t;
      t.response = committed.response;
      t.response.sigma_v_Pa = sigma(eps);
      if (eps != committed_eps)
        t.response.tangent_Pa = (sigma(eps) - sigma(committed_eps)) / (eps - committed_eps);
      return t;
    };
    return std::make_unique<coupling::MockMaterialPoint>(law, in_situ);
  };
  ColumnCase c = make_case(dir, "date,pressure_bar\n1965-01-01,350\n1970-01-01,300\n",
                           "fluid = \"liquid\"\nmax_step_bar = 10", "kind = \"linear\"", 2,
                           "[solver]\nresidual_atol_kPa = 1e-3\nmethod = \"decoupled\"\n");
  ColumnSolver s(c, PETSC_COMM_WORLD, quiet(dir / "out"), softening);
  const RunSummary r = s.run();
  ASSERT_EQ(r.status, "ok") << r.message;
  ASSERT_EQ(r.steps, 5);
  EXPECT_EQ(r.cuts, 0);
  const std::vector<double> eps = logged_strains(dir / "out");
  ASSERT_EQ(eps.size(), 2u);
  // The closed form within 2 atol over the slope at the end, K / e^2.
  for (double e : eps) EXPECT_NEAR(e, e0 * std::expm1(2.0), 2.0 * 1.0 * std::exp(2.0) / K);
  const double per_point_step =
      static_cast<double>(*calls) / (static_cast<double>(s.classes().size()) * r.steps);
  // From the predictor to 1 Pa the chord update takes 9 trials a step, the secant 5.
  EXPECT_LE(per_point_step, 6.0) << *calls << " trials";
}

// The decoupled update against Newton on a case where every part of the coupling matters: RTiCM
// (a history-dependent law whose tangent changes with the step), a gas gradient (each cell its own
// pressure drop), a porosity log of two classes of three cells each (shared points with offsets)
// and steps of several sizes. Both routes solve F(u) = 0 to the same residual_atol (1 Pa here),
// so at every converged step each cell's strain agrees within 2 atol / T (T >= 1e9 Pa for
// C_m = 1e-4 /MPa and factors below 1: 2e-9) and the total compaction within its sum over the
// column. The decoupled update trials each point only until that point has converged, so it
// needs no more material-point steps than Newton, which trials all points every iteration. Both
// record each step's accepted residual (time_series.csv, final_residual_kPa) within atol.
TEST(ColumnSolver, DecoupledUpdateGivesNewtonsColumn) {
  const auto dir = scratch("decoupled");
  write(
      dir / "porosity.csv",
      "depth_top_m,depth_bottom_m,porosity\n2940,2947,0.11\n2947,2954,0.115\n2954,2961,0.21\n2961,2968,0.22\n"
      "2968,2975,0.12\n2975,2982,0.215\n");
  std::vector<std::vector<double>> strains;
  std::vector<long> point_steps;
  for (const std::string method : {"newton", "decoupled"}) {
    write(dir / "history.csv",
          "date,pressure_bar\n1965-01-01,350\n1980-06-01,300\n2000-01-01,180\n2015-01-01,100\n");
    const std::string text =
        "[column]\nporosity_log = \"porosity.csv\"\n\n[stress]\nsigma_v_eff_MPa = 35.0\nsigma_h_eff_MPa = "
        "22.0\n\n"
        "[pressure]\nhistory = \"history.csv\"\nfluid = \"gas\"\nfluid_density_kg_m3 = 200\nmax_step_bar = "
        "7\n\n"
        "[material]\nkind = \"rticm\"\nC_m_per_MPa = 1e-4\nclass_porosity_width = "
        "0.05\nclass_stress_tolerance_MPa = 10\n\n"
        "[solver]\nresidual_atol_kPa = 1e-3\nmethod = \"" +
        method + "\"\n";
    const ColumnCase c = parse_column_case(text, (dir / "column.toml").string(), dir);
    ColumnSolver s(c, PETSC_COMM_WORLD, quiet(dir / method));
    ASSERT_EQ(s.classes().size(), 2u);
    const RunSummary r = s.run();
    ASSERT_EQ(r.status, "ok") << method << ": " << r.message;
    EXPECT_EQ(r.cuts, 0) << method;
    strains.push_back(logged_strains(dir / method));
    point_steps.push_back(r.material_point_steps);
    // time_series.csv's final_residual_kPa (column 6): every converged step's residual is the one
    // the Newton test accepted, at most residual_atol (1e-3 kPa) and not zero for this nonlinear
    // law; the first row (the in-situ start, lithostatic by construction) is below it too.
    const auto rows = csv_rows(dir / method / "time_series.csv");
    ASSERT_GT(rows.size(), 2u) << method;
    for (std::size_t s = 0; s < rows.size(); ++s) {
      EXPECT_LE(rows[s][5], 1e-3) << method << " step " << s;
      if (s > 0) {
        EXPECT_GT(rows[s][5], 0.0) << method << " step " << s;
      }
    }
  }
  ASSERT_EQ(strains[0].size(), 6u);
  for (std::size_t i = 0; i < strains[0].size(); ++i)
    EXPECT_NEAR(strains[1][i], strains[0][i], 2e-9) << "cell " << i;
  EXPECT_LE(point_steps[1], point_steps[0]);
}

// A parameter table gives each point its C_m by linear interpolation in porosity, the end rows
// outside the table: with a liquid (every cell the same pressure drop) each block then follows
// the closed form eps_i = C_m(phi_i) alpha dp of the linear law.
TEST(ColumnLinear, AParameterTableGivesEachBlockItsInterpolatedCm) {
  const auto dir = scratch("parameter_table");
  write(dir / "table.csv", "porosity,C_m_per_MPa\n0.10,5e-5\n0.20,1e-4\n0.30,2e-4\n");
  write(dir / "porosity.csv",
        "depth_top_m,depth_bottom_m,porosity\n2940,2947,0.08\n2947,2954,0.15\n2954,2961,0.2\n2961,2968,0.27\n"
        "2968,2975,0.35\n");
  write(dir / "history.csv", kLinearHistory);
  const std::string text =
      "[column]\nporosity_log = \"porosity.csv\"\n\n[stress]\nsigma_v_eff_MPa = 35.0\nsigma_h_eff_MPa = "
      "22.0\n\n"
      "[pressure]\nhistory = \"history.csv\"\nfluid = \"liquid\"\nmax_step_bar = 50\n\n"
      "[material]\nkind = \"linear\"\nparameter_table = \"table.csv\"\n\n[solver]\nresidual_atol_kPa = "
      "1e-6\n";
  const ColumnCase c = parse_column_case(text, (dir / "column.toml").string(), dir);
  ColumnSolver s(c, PETSC_COMM_WORLD, quiet(dir / "out"));
  const RunSummary r = s.run();
  ASSERT_EQ(r.status, "ok") << r.message;
  const std::vector<double> eps = logged_strains(dir / "out");
  const double expected_cm[] = {5e-5, 7.5e-5, 1e-4, 1.7e-4,
                                2e-4};  // /MPa: held, interpolated, row, interpolated, held
  ASSERT_EQ(eps.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i)
    EXPECT_NEAR(eps[i], expected_cm[i] * 25.0, 1e-9 * expected_cm[i] * 25.0) << i;
  EXPECT_NE(s.classes()[0].spec.name.find("the table's end"), std::string::npos) << s.classes()[0].spec.name;
  // Bad tables: one line naming the file, the line and the key.
  struct Bad {
    const char* kind;
    const char* table;
    const char* message;
  };
  const Bad bad[] = {
      {"linear", "porosity,C_m_per_MPa\n0.2,1e-4\n0.1,2e-4\n",
       "line 3: porosity: must increase down the table"},
      {"linear", "porosity,C_m_per_MPa\n0.2,0.02\n", "line 2: C_m_per_MPa: must be in (0, 0.01]"},
      {"linear", "porosity,b\n0.2,0.02\n", "column b is an RTiCM parameter"},
      {"linear", "porosity,other\n0.2,0.02\n", "has no parameter column"},
      {"rticm", "porosity,cmd_factor,cmref_factor\n0.2,0.5,0.4\n",
       "line 2: cmref_factor: must be > cmd_factor (0.5)"},
  };
  for (const Bad& b : bad) {
    write(dir / "bad.csv", b.table);
    std::string t = text;
    t.replace(t.find("\"table.csv\""), 11, "\"bad.csv\"");
    t.replace(t.find("\"linear\""), 8, std::string("\"") + b.kind + "\"");
    try {
      (void)parse_column_case(t, (dir / "column.toml").string(), dir);
      ADD_FAILURE() << b.table << " accepted";
    } catch (const dem::config::CaseError& e) {
      EXPECT_NE(std::string(e.what()).find(b.message), std::string::npos)
          << e.what() << "\n  expected " << b.message;
    }
  }
}

// class_scaling_table: the cells of a shared point strain C_m(phi_i) / C_m(phi_point) times as
// much as the point. A linear point (C_m = 1e-4 /MPa) shared by three cells of porosity 0.12, 0.14
// and 0.16 (class porosity 0.14) with a table linear in porosity (C = 1e-3 phi) must give each
// cell the closed form eps_i = (phi_i / 0.14) 1e-4 alpha dp under a uniform (liquid) depletion, by
// Newton and by the decoupled update; without the table every cell strains as the point.
TEST(ColumnSolver, ClassScalingGivesEachCellItsPorositysCompliance) {
  const auto dir = scratch("class_scaling");
  write(dir / "table.csv", "porosity,C_m_per_MPa\n0.10,1e-4\n0.20,2e-4\n");
  write(dir / "porosity.csv",
        "depth_top_m,depth_bottom_m,porosity\n2940,2947,0.12\n2947,2954,0.14\n2954,2961,0.16\n");
  write(dir / "history.csv", kLinearHistory);
  for (const std::string method : {"newton", "decoupled"})
    for (const bool scaled : {true, false}) {
      const std::string text =
          "[column]\nporosity_log = \"porosity.csv\"\n\n[stress]\nsigma_v_eff_MPa = 35.0\nsigma_h_eff_MPa = "
          "22.0\n\n"
          "[pressure]\nhistory = \"history.csv\"\nfluid = \"liquid\"\nmax_step_bar = 50\n\n"
          "[material]\nkind = \"linear\"\nC_m_per_MPa = 1e-4\nclass_porosity_width = 0.2\n"
          "class_stress_tolerance_MPa = 10\n" +
          std::string(scaled ? "class_scaling_table = \"table.csv\"\n" : "") +
          "\n[solver]\nresidual_atol_kPa = 1e-6\nmethod = \"" + method + "\"\n";
      const ColumnCase c = parse_column_case(text, (dir / "column.toml").string(), dir);
      const auto out = dir / (method + (scaled ? "_scaled" : "_plain"));
      ColumnSolver s(c, PETSC_COMM_WORLD, quiet(out));
      ASSERT_EQ(s.classes().size(), 1u);
      const RunSummary r = s.run();
      ASSERT_EQ(r.status, "ok") << method << ": " << r.message;
      const std::vector<double> eps = logged_strains(out);
      const double phi[] = {0.12, 0.14, 0.16};
      for (std::size_t i = 0; i < 3; ++i) {
        const double expected = (scaled ? phi[i] / 0.14 : 1.0) * 1e-4 * 25.0;
        EXPECT_NEAR(eps[i], expected, 1e-9 * expected)
            << method << (scaled ? " scaled" : " plain") << " cell " << i;
      }
    }
}

TEST(ColumnSolver, MaterialFailureStopsTheRunNamingTheCell) {
  const auto dir = scratch("failure");
  ColumnCase c =
      make_case(dir, kLinearHistory, "fluid = \"liquid\"\nmax_step_bar = 20", "kind = \"linear\"", 3);
  // Block 2 fails past a strain of 1e-3 (10 MPa of its 25 MPa depletion).
  ColumnSolver s(c, PETSC_COMM_WORLD, quiet(dir / "out"), mock_maker(1e-10, 1.0, 1e-3, 2));
  const RunSummary r = s.run();
  EXPECT_EQ(r.status, "material_failure");
  EXPECT_NE(r.message.find("block 2 (2947.0-2954.0 m)"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("bar"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("mock: breakdown"), std::string::npos) << r.message;
  // Outputs up to the last converged step are written. Steps of 250/13 bar (max_step_bar 20):
  // five reach 9.6 MPa (strain 9.6e-4), the sixth would pass 1e-3.
  EXPECT_TRUE(fs::exists(dir / "out" / "compaction_log.csv"));
  EXPECT_EQ(r.steps, 5);
  const double expected = 1e-10 * 5.0 * 25e6 / 13.0 * 21.0;
  EXPECT_NEAR(r.total_compaction_m, expected, 1e-12 * expected);
}

// Also with the four cells sharing one RTiCM point, whose tangent changes along the path: the
// restarted run must take the class's offset tangent from the checkpoint (the in-situ one), not
// from the point's committed state at the restart.
class ColumnRestart : public ::testing::TestWithParam<const char*> {};

TEST_P(ColumnRestart, EqualsTheUninterruptedRun) {
  const auto dir = scratch(std::string("restart_") + (std::string(GetParam()).empty() ? "own" : "shared"));
  ColumnCase c =
      make_case(dir, "date,pressure_bar\n1965-01-01,350\n1980-06-01,300\n2000-01-01,180\n2015-01-01,100\n",
                "fluid = \"gas\"\nfluid_density_kg_m3 = 200\nmax_step_bar = 10",
                std::string("kind = \"rticm\"\nC_m_per_MPa = 1e-4\n") + GetParam(), 4);
  {
    ColumnSolver full(c, PETSC_COMM_WORLD, quiet(dir / "full"));
    ASSERT_EQ(full.run().status, "ok");
  }
  {
    RunOptions o = quiet(dir / "part");
    o.stop_after_steps = 7;
    ColumnSolver part(c, PETSC_COMM_WORLD, o);
    const RunSummary r = part.run();
    ASSERT_EQ(r.status, "stopped") << r.message;
    EXPECT_EQ(r.steps, 7);
  }
  {
    RunOptions o = quiet(dir / "part");
    o.restart = dir / "part";
    ColumnSolver rest(c, PETSC_COMM_WORLD, o);
    ASSERT_EQ(rest.run().status, "ok");
  }
  EXPECT_EQ(body(dir / "full" / "compaction_log.csv"), body(dir / "part" / "compaction_log.csv"));
  EXPECT_EQ(body(dir / "full" / "time_series.csv"), body(dir / "part" / "time_series.csv"));
}

INSTANTIATE_TEST_SUITE_P(ColumnSolver, ColumnRestart,
                         ::testing::Values("",
                                           "class_porosity_width = 0.05\nclass_stress_tolerance_MPa = 10"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           return std::string(info.param).empty() ? "OwnPoints" : "SharedPoint";
                         });

}  // namespace
}  // namespace sscm::reservoir
