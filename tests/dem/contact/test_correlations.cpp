// The Fig. 9 porosity correlations (Mehranpour et al. 2021, section 4.2) against Table 1
// (cases/lab/sscm_table1.csv) and the trends the paper states for Fig. 9:
// - the embedded table is Table 1 as printed;
// - the Eigen least-squares coefficients equal the closed-form line fit;
// - each relation, and the full chain porosity -> parameters, returns Table 1 at the three
//   calibrated porosities within bounds derived from the fits' rms residuals;
// - the stated monotonic trends hold over 10-30 % porosity;
// - out-of-range porosity throws, naming the value; the grain-size groups of section 5.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/contact/correlations.hpp"

namespace dem::contact {
namespace {

// Round-off slack for comparisons whose exact bound is attained (e.g. a line through 2 points has
// zero residual): values are O(1-20), so 1e-12 is far below any physical difference.
constexpr double kRoundOff = 1e-12;

// For n residuals r_i, max|r_i| <= ||r||_2 = sqrt(n) * rms, so every table point lies within
// sqrt(n) * rms of its fit: the smallest multiple of the rms that holds for any data.
double residual_bound(const FitReport& f, std::size_t n) {
  return std::sqrt(static_cast<double>(n)) * f.rms_residual + kRoundOff;
}

// Closed-form least-squares line y = a + b x: b = S_xy / S_xx, a = ybar - b xbar.
struct Line {
  double a, b;
};
Line closed_form_line(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double xbar = 0.0, ybar = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) xbar += x[i] / n, ybar += y[i] / n;
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - xbar) * (y[i] - ybar);
    sxx += (x[i] - xbar) * (x[i] - xbar);
  }
  const double b = sxy / sxx;
  return {ybar - b * xbar, b};
}

std::vector<double> column(double CalibrationPoint::*field) {
  std::vector<double> out;
  for (const CalibrationPoint& p : table1()) out.push_back(p.*field);
  return out;
}

std::vector<double> logs(std::vector<double> v) {
  for (double& x : v) x = std::log(x);
  return v;
}

TEST(Correlations, EmbeddedTableIsTable1AsPrinted) {
  // Transcribed from sscm_table1.csv: porosity, C_el, T_c, kappa, delta_c, mu.
  const double printed[3][6] = {{0.134, 18, 3.9, 0.06, 0.45, 0.35},
                                {0.215, 7, 5.2, 0.11, 0.55, 0.30},
                                {0.264, 6, 9.5, 0.12, 0.70, 0.30}};
  ASSERT_EQ(table1().size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const CalibrationPoint& p = table1()[i];
    EXPECT_EQ(p.porosity, printed[i][0]);
    EXPECT_EQ(p.C_el_table, printed[i][1]);
    EXPECT_EQ(p.T_c_um, printed[i][2]);
    EXPECT_EQ(p.kappa, printed[i][3]);
    EXPECT_EQ(p.delta_c_um, printed[i][4]);
    EXPECT_EQ(p.mu, printed[i][5]);
  }
}

TEST(Correlations, FitFormsAndCoefficientsAreTheLeastSquaresLines) {
  const auto fits = correlation_fits();
  ASSERT_EQ(fits.size(), 5u);
  EXPECT_EQ(fits[0].quantity, "C_el_table");
  EXPECT_EQ(fits[1].quantity, "T_c_um");
  EXPECT_EQ(fits[2].quantity, "kappa");
  EXPECT_EQ(fits[3].quantity, "delta_c_um");
  EXPECT_EQ(fits[4].quantity, "mu");
  // Exponential fits are lines in (x, ln y): ln a and b from the closed form.
  const auto phi = column(&CalibrationPoint::porosity);
  const auto C_el = column(&CalibrationPoint::C_el_table);
  const auto T_c = column(&CalibrationPoint::T_c_um);
  const Line lc = closed_form_line(phi, logs(C_el));
  EXPECT_NEAR(std::log(fits[0].a), lc.a, 1e-10);
  EXPECT_NEAR(fits[0].b, lc.b, 1e-10);
  const Line lt = closed_form_line(phi, logs(T_c));
  EXPECT_NEAR(std::log(fits[1].a), lt.a, 1e-10);
  EXPECT_NEAR(fits[1].b, lt.b, 1e-10);
  // kappa: the exponential leaves the smaller residual on Table 1 (see correlations.cpp).
  EXPECT_NE(fits[2].form.find("exp"), std::string::npos);
  const Line lk = closed_form_line(C_el, logs(column(&CalibrationPoint::kappa)));
  EXPECT_NEAR(std::log(fits[2].a), lk.a, 1e-10);
  EXPECT_NEAR(fits[2].b, lk.b, 1e-10);
  const Line ld = closed_form_line(T_c, column(&CalibrationPoint::delta_c_um));
  EXPECT_NEAR(fits[3].a, ld.a, 1e-12);
  EXPECT_NEAR(fits[3].b, ld.b, 1e-12);
  // mu: the line through (3.9, 0.35) and (5.2, 0.30), slope -0.05/1.3.
  EXPECT_NEAR(fits[4].b, -0.05 / 1.3, 1e-12);
  EXPECT_NEAR(fits[4].a, 0.35 + 0.05 / 1.3 * 3.9, 1e-12);
  EXPECT_NEAR(fits[4].rms_residual, 0.0, kRoundOff);  // exact on all three points, plateau included
}

TEST(Correlations, EachRelationReturnsTable1WithinItsResidual) {
  const Fig9Correlations c;
  const auto fits = c.fits();
  const std::size_t n = table1().size();
  for (const CalibrationPoint& p : table1()) {
    EXPECT_NEAR(c.C_el_table(p.porosity), p.C_el_table, residual_bound(fits[0], n));
    EXPECT_NEAR(c.T_c_um(p.porosity), p.T_c_um, residual_bound(fits[1], n));
    EXPECT_NEAR(c.kappa(p.C_el_table), p.kappa, residual_bound(fits[2], n));
    EXPECT_NEAR(c.delta_c_um(p.T_c_um), p.delta_c_um, residual_bound(fits[3], n));
    EXPECT_NEAR(c.mu(p.T_c_um), p.mu, residual_bound(fits[4], n));
  }
}

TEST(Correlations, FullChainReturnsTable1WithinPropagatedResidual) {
  // kappa, delta_c and mu are evaluated at the *fitted* C_el or T_c, so their error at a table
  // point is their own residual plus the propagated error of the abscissa:
  //   |g(x_fit) - y_tab| <= |g(x_fit) - g(x_tab)| + |g(x_tab) - y_tab|
  //                     <= L |x_fit - x_tab| + sqrt(n) rms_g,
  // with L = sup |g'| between x_fit and x_tab: |b| for the lines and for max(0.30, a + b T_c);
  // |b| max(g(x_fit), g(x_tab)) for g = a exp(b x) (|g'| = |b| g, and g is monotone).
  // |x_fit - x_tab| itself is bounded by sqrt(n) rms_x in the previous test.
  const Fig9Correlations c;
  const auto fits = c.fits();
  const std::size_t n = table1().size();
  for (const CalibrationPoint& t : table1()) {
    const PaperParams p = correlated_params(t.porosity);
    EXPECT_NEAR(p.C_el_table, t.C_el_table, residual_bound(fits[0], n));
    EXPECT_NEAR(p.T_c_um, t.T_c_um, residual_bound(fits[1], n));
    const double dC = std::abs(p.C_el_table - t.C_el_table);
    const double dT = std::abs(p.T_c_um - t.T_c_um);
    const double L_kappa = std::abs(fits[2].b) * std::max(c.kappa(p.C_el_table), c.kappa(t.C_el_table));
    EXPECT_NEAR(p.kappa, t.kappa, L_kappa * dC + residual_bound(fits[2], n));
    EXPECT_NEAR(p.delta_c_um, t.delta_c_um, std::abs(fits[3].b) * dT + residual_bound(fits[3], n));
    EXPECT_NEAR(p.mu, t.mu, std::abs(fits[4].b) * dT + residual_bound(fits[4], n));
    // Constant parameters exactly. R_r: Table 1 prints 0.17 at 13.4 % and 0.16 elsewhere; the
    // paper treats it as constant and we use 0.16 at every porosity.
    EXPECT_EQ(p.E_g_GPa, 90.0);
    EXPECT_EQ(p.R_r, 0.16);
    EXPECT_EQ(p.k_r, 2.5);
    EXPECT_EQ(p.gamma, 0.06);
    EXPECT_EQ(p.K_IC_MPa_sqrt_m, 1.0);
  }
}

TEST(Correlations, TrendsOfFig9HoldFrom10To30Percent) {
  // The paper's section 4.2: C_el falls, kappa rises, T_c rises, delta_c rises with porosity; mu falls with
  // T_c and stays at 0.30 above porosity ~20 %.
  PaperParams prev = correlated_params(0.10);
  EXPECT_GT(prev.mu, 0.30);  // thin clay films at 10 %: friction above the plateau
  for (int i = 1; i <= 200; ++i) {
    const double phi = std::min(0.30, 0.10 + 0.001 * i);
    const PaperParams p = correlated_params(phi);
    EXPECT_LT(p.C_el_table, prev.C_el_table) << "phi " << phi;
    EXPECT_GT(p.kappa, prev.kappa) << "phi " << phi;
    EXPECT_GT(p.T_c_um, prev.T_c_um) << "phi " << phi;
    EXPECT_GT(p.delta_c_um, prev.delta_c_um) << "phi " << phi;
    EXPECT_LE(p.mu, prev.mu) << "phi " << phi;
    EXPECT_GT(p.kappa, 0.0) << "phi " << phi;
    EXPECT_GT(p.delta_c_um, 0.0) << "phi " << phi;
    if (phi >= 0.20) {
      EXPECT_EQ(p.mu, 0.30) << "phi " << phi;
    }
    prev = p;
  }
}

TEST(Correlations, OutOfRangePorosityThrowsNamingTheValue) {
  try {
    correlated_params(0.35);
    FAIL() << "no exception for porosity 0.35";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "porosity must be in [0.10, 0.30] for the Fig. 9 correlations; got 0.35");
  }
  try {
    correlated_params(0.05);
    FAIL() << "no exception for porosity 0.05";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("got 0.05"), std::string::npos) << e.what();
  }
  EXPECT_THROW(correlated_params(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(grain_size_group(0.35), std::invalid_argument);
  EXPECT_NO_THROW(correlated_params(0.10));
  EXPECT_NO_THROW(correlated_params(0.30));
}

TEST(Correlations, GrainSizeGroupsOfSection5) {
  // Each group takes the sizes of the calibrated sample inside it (cases/lab/paper_samples.csv).
  const auto expect_group = [](double phi, const char* name, double d_min, double d_max) {
    const GrainSizeGroup g = grain_size_group(phi);
    EXPECT_EQ(g.name, name) << "phi " << phi;
    EXPECT_EQ(g.d_min_um, d_min) << "phi " << phi;
    EXPECT_EQ(g.d_max_um, d_max) << "phi " << phi;
  };
  expect_group(0.134, "low", 130, 330);
  expect_group(0.215, "intermediate", 110, 300);
  expect_group(0.264, "high", 150, 390);
  // Boundaries: intermediate is 19-23.5 % inclusive; low < 19 %, high > 23.5 %.
  expect_group(0.19, "intermediate", 110, 300);
  expect_group(0.235, "intermediate", 110, 300);
  expect_group(std::nextafter(0.19, 0.0), "low", 130, 330);
  expect_group(std::nextafter(0.235, 1.0), "high", 150, 390);
}

TEST(Correlations, FitFromAGivenTableRecoversExactForms) {
  // Points lying exactly on the fit forms must be returned with zero residual and the generating
  // coefficients; kappa on an exact line must pick the linear form.
  const double aC = 50, bC = -8, aT = 1.5, bT = 6.5, ak = 0.15, bk = -0.005, ad = 0.3, bd = 0.04;
  const double T_knee = aT * std::exp(bT * 0.24), mu_slope = -0.04;
  std::vector<CalibrationPoint> table;
  for (double phi : {0.12, 0.18, 0.24, 0.28}) {
    const double C = aC * std::exp(bC * phi), T = aT * std::exp(bT * phi);
    table.push_back({phi, C, T, ak + bk * C, ad + bd * T, std::max(0.30, 0.30 + mu_slope * (T - T_knee))});
  }
  const Fig9Correlations c(table);
  const auto f = c.fits();
  EXPECT_NEAR(f[0].a, aC, 1e-9);
  EXPECT_NEAR(f[0].b, bC, 1e-9);
  EXPECT_NEAR(f[1].a, aT, 1e-9);
  EXPECT_NEAR(f[1].b, bT, 1e-9);
  EXPECT_EQ(f[2].form.find("exp"), std::string::npos) << f[2].form;
  EXPECT_NEAR(f[2].a, ak, 1e-12);
  EXPECT_NEAR(f[2].b, bk, 1e-12);
  EXPECT_NEAR(f[3].a, ad, 1e-12);
  EXPECT_NEAR(f[3].b, bd, 1e-12);
  EXPECT_NEAR(f[4].b, mu_slope, 1e-12);
  EXPECT_NEAR(f[4].a, 0.30 - mu_slope * T_knee, 1e-12);
  for (const FitReport& r : f) EXPECT_NEAR(r.rms_residual, 0.0, 1e-9) << r.quantity;
}

TEST(Correlations, UnfittableTableThrows) {
  const std::vector<CalibrationPoint> one{{0.2, 7, 5, 0.1, 0.5, 0.3}};
  EXPECT_THROW(Fig9Correlations{one}, std::invalid_argument);
  const std::vector<CalibrationPoint> negative{{0.1, 7, 5, 0.1, 0.5, 0.3}, {0.2, -1, 6, 0.1, 0.6, 0.3}};
  EXPECT_THROW(Fig9Correlations{negative}, std::invalid_argument);
}

}  // namespace
}  // namespace dem::contact
