// Least-squares fits of the Fig. 9 porosity correlations (Mehranpour et al. 2021, section 4.2)
// through Table 1. All fits are linear least squares on two coefficients, solved with Eigen's
// column-pivoting Householder QR (no normal equations, so no squaring of the condition number;
// plain householderQr() gives the same numbers but trips a GCC 12 -Wmaybe-uninitialized false
// positive inside Eigen 3.4, and the build is warning-free).
#include "dem/contact/correlations.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace dem::contact {

namespace {

// Table 1 of Mehranpour et al. (2021), JGR Solid Earth, porosity-dependent columns, as printed
// (same numbers as cases/lab/sscm_table1.csv): porosity, C_el (x 1e-3 m), T_c (um), kappa,
// delta_c (um), mu. Embedded so that the correlations do not depend on a file at run time.
constexpr std::array<CalibrationPoint, 3> kTable1{{
    {0.134, 18.0, 3.9, 0.06, 0.45, 0.35},
    {0.215, 7.0, 5.2, 0.11, 0.55, 0.30},
    {0.264, 6.0, 9.5, 0.12, 0.70, 0.30},
}};

struct Line {
  double intercept, slope;
};

// y ~ intercept + slope x in the least-squares sense. Needs two distinct x (else the design
// matrix is rank-deficient and the fit meaningless).
Line least_squares_line(const std::vector<double>& x, const std::vector<double>& y, const char* quantity) {
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  if (x.size() < 2 || !(*hi > *lo))
    throw std::invalid_argument(std::string("fitting ") + quantity +
                                " needs at least 2 calibration points with distinct abscissae");
  const Eigen::Index n = static_cast<Eigen::Index>(x.size());
  Eigen::Matrix<double, Eigen::Dynamic, 2> design(n, 2);
  Eigen::VectorXd rhs(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    design(i, 0) = 1.0;
    design(i, 1) = x[static_cast<std::size_t>(i)];
    rhs(i) = y[static_cast<std::size_t>(i)];
  }
  const Eigen::Vector2d c = design.colPivHouseholderQr().solve(rhs);
  return {c(0), c(1)};
}

template <class Model>
double rms_residual(const std::vector<double>& x, const std::vector<double>& y, Model model) {
  double sum = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) sum += std::pow(y[i] - model(x[i]), 2);
  return std::sqrt(sum / static_cast<double>(x.size()));
}

FitReport fit_linear(const std::vector<double>& x, const std::vector<double>& y, std::string quantity,
                     std::string form) {
  const Line l = least_squares_line(x, y, quantity.c_str());
  FitReport r{std::move(quantity), std::move(form), l.intercept, l.slope, 0.0};
  r.rms_residual = rms_residual(x, y, [&](double v) { return r.a + r.b * v; });
  return r;
}

// y = a exp(b x), fitted as ln y = ln a + b x: the relative scatter of Table 1 is similar at
// large and small values, so equal weights in log space are the natural choice (and the form the
// brief asks for). The reported residual is in y, for comparison with the linear fits.
FitReport fit_exponential(const std::vector<double>& x, const std::vector<double>& y, std::string quantity,
                          std::string form) {
  std::vector<double> log_y(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (!(y[i] > 0.0))
      throw std::invalid_argument("fitting " + quantity + " exponentially needs positive values");
    log_y[i] = std::log(y[i]);
  }
  const Line l = least_squares_line(x, log_y, quantity.c_str());
  FitReport r{std::move(quantity), std::move(form), std::exp(l.intercept), l.slope, 0.0};
  r.rms_residual = rms_residual(x, y, [&](double v) { return r.a * std::exp(r.b * v); });
  return r;
}

std::string format_number(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

void check_porosity(double porosity) {
  // Written so that NaN fails too.
  if (!(porosity >= kCorrelationPorosityMin && porosity <= kCorrelationPorosityMax))
    throw std::invalid_argument("porosity must be in [0.10, 0.30] for the Fig. 9 correlations; got " +
                                format_number("%g", porosity));
}

}  // namespace

std::span<const CalibrationPoint> table1() { return kTable1; }

Fig9Correlations::Fig9Correlations(std::span<const CalibrationPoint> table) {
  std::vector<double> phi, C_el, T_c, kappa, delta_c, mu;
  for (const CalibrationPoint& p : table) {
    phi.push_back(p.porosity);
    C_el.push_back(p.C_el_table);
    T_c.push_back(p.T_c_um);
    kappa.push_back(p.kappa);
    delta_c.push_back(p.delta_c_um);
    mu.push_back(p.mu);
  }
  C_el_fit_ = fit_exponential(phi, C_el, "C_el_table", "C_el = a exp(b phi)  [x 1e-3 m; phi fraction]");
  T_c_fit_ = fit_exponential(phi, T_c, "T_c_um", "T_c = a exp(b phi)  [um; phi fraction]");

  // kappa vs C_el: the paper allows linear or exponential; take whichever leaves the smaller rms
  // residual. On Table 1 the exponential wins (rms 1.4e-3 against 2.1e-3), and it also stays
  // positive at the large C_el of 10 % porosity, where the line would head towards zero.
  const FitReport kappa_lin =
      fit_linear(C_el, kappa, "kappa", "kappa = a + b C_el  [C_el as printed, x 1e-3 m]");
  const FitReport kappa_exp =
      fit_exponential(C_el, kappa, "kappa", "kappa = a exp(b C_el)  [C_el as printed, x 1e-3 m]");
  kappa_exponential_ = kappa_exp.rms_residual <= kappa_lin.rms_residual;
  kappa_fit_ = kappa_exponential_ ? kappa_exp : kappa_lin;

  delta_c_fit_ = fit_linear(T_c, delta_c, "delta_c_um", "delta_c = a + b T_c  [um; T_c in um]");

  // mu vs T_c: Fig. 9 shows a plateau at the table's smallest friction (0.30) for T_c >~ 5 um
  // and a larger friction for thinner clay films. Table 1 has one point below the plateau, so we
  // fit a line through the points up to and including the first plateau point (the thinnest film
  // that reaches it) and cap it from below with the plateau:
  //   mu = max(mu_floor, a + b T_c).
  // With Table 1 this is the line through (3.9, 0.35) and (5.2, 0.30), continuous at the knee.
  mu_floor_ = *std::min_element(mu.begin(), mu.end());
  double knee_T_c = HUGE_VAL;
  for (std::size_t i = 0; i < mu.size(); ++i)
    if (mu[i] <= mu_floor_) knee_T_c = std::min(knee_T_c, T_c[i]);
  std::vector<double> T_c_below, mu_below;
  for (std::size_t i = 0; i < mu.size(); ++i)
    if (T_c[i] <= knee_T_c) {
      T_c_below.push_back(T_c[i]);
      mu_below.push_back(mu[i]);
    }
  const std::string mu_form =
      "mu = max(" + format_number("%.4g", mu_floor_) +
      ", a + b T_c)  [T_c in um; line through points with T_c <= " + format_number("%.4g", knee_T_c) + " um]";
  if (T_c_below.size() >= 2) {
    mu_fit_ = fit_linear(T_c_below, mu_below, "mu", mu_form);
  } else {
    // No point below the plateau: friction is constant.
    mu_fit_ = FitReport{"mu", mu_form, mu_floor_, 0.0, 0.0};
  }
  // Residual over every table point, with the plateau in place (the line alone is exact on
  // its two points and says nothing about the plateau points).
  mu_fit_.rms_residual = rms_residual(T_c, mu, [&](double t) { return this->mu(t); });
}

double Fig9Correlations::C_el_table(double porosity) const {
  return C_el_fit_.a * std::exp(C_el_fit_.b * porosity);
}

double Fig9Correlations::T_c_um(double porosity) const {
  return T_c_fit_.a * std::exp(T_c_fit_.b * porosity);
}

double Fig9Correlations::kappa(double C_el_table) const {
  return kappa_exponential_ ? kappa_fit_.a * std::exp(kappa_fit_.b * C_el_table)
                            : kappa_fit_.a + kappa_fit_.b * C_el_table;
}

double Fig9Correlations::delta_c_um(double T_c_um) const { return delta_c_fit_.a + delta_c_fit_.b * T_c_um; }

double Fig9Correlations::mu(double T_c_um) const {
  return std::max(mu_floor_, mu_fit_.a + mu_fit_.b * T_c_um);
}

PaperParams Fig9Correlations::params(double porosity) const {
  check_porosity(porosity);
  PaperParams p;
  p.E_g_GPa = kGrainModulusGPa;
  p.R_r = kRadiusRatio;
  p.k_r = kNormalToShearStiffnessRatio;
  p.gamma = kClayGamma;
  p.K_IC_MPa_sqrt_m = kFractureToughnessMPaSqrtM;
  // Chain as in Fig. 9: porosity -> C_el, T_c; C_el -> kappa; T_c -> delta_c, mu.
  p.C_el_table = C_el_table(porosity);
  p.T_c_um = T_c_um(porosity);
  p.kappa = kappa(p.C_el_table);
  p.delta_c_um = delta_c_um(p.T_c_um);
  p.mu = mu(p.T_c_um);
  return p;
}

std::vector<FitReport> Fig9Correlations::fits() const {
  return {C_el_fit_, T_c_fit_, kappa_fit_, delta_c_fit_, mu_fit_};
}

namespace {
const Fig9Correlations& table1_correlations() {
  static const Fig9Correlations correlations{};  // fitted once, thread-safe initialisation
  return correlations;
}
}  // namespace

PaperParams correlated_params(double porosity) { return table1_correlations().params(porosity); }

std::vector<FitReport> correlation_fits() { return table1_correlations().fits(); }

GrainSizeGroup grain_size_group(double porosity) {
  check_porosity(porosity);
  // Sizes of the calibrated sample inside each group (Table 1 / cases/lab/paper_samples.csv).
  if (porosity > 0.235) return {"high", 150.0, 390.0};          // 26.4 % sample
  if (porosity >= 0.19) return {"intermediate", 110.0, 300.0};  // 21.5 % sample
  return {"low", 130.0, 330.0};                                 // 13.4 % sample
}

}  // namespace dem::contact
