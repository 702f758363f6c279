// SSCM parameters for any porosity in 10-30 %: the porosity correlations of Mehranpour et al.
// (2021), section 4.2 and Fig. 9, refitted here by least squares through their Table 1 (the three
// calibrated samples at 13.4, 21.5 and 26.4 % porosity).
//   C_el  = a exp(b phi)             falls with porosity   (linear LS on ln C_el)
//   T_c   = a exp(b phi)             rises with porosity   (linear LS on ln T_c)
//   kappa = a exp(b C_el)            falls with C_el       (exponential beats linear on Table 1,
//                                                          see correlations.cpp)
//   delta_c = a + b T_c              rises with T_c
//   mu    = max(mu_floor, a + b T_c) 0.30 above T_c ~ 5 um (porosity ~ 19 %), larger below
// gamma, R_r, E_g, k_r and K_IC do not depend on porosity (section 4.2) and are constants.
// The parameters leave here in the units Table 1 prints (dem/contact/README.md gives the SI forms);
// converting them is the configuration layer's job.
#pragma once
#include <span>
#include <string>
#include <vector>

#include "dem/contact/sscm_parameters.hpp"  // PaperParams and the parameters' defaults

namespace dem::contact {

/// Parameters that section 4.2 treats as independent of porosity.
/// R_r: Table 1 prints 0.17 at 13.4 % and 0.16 at 21.5 and 26.4 %; the paper treats R_r as one
/// constant, and we take 0.16 (two of three samples, and within the table's two-digit rounding
/// of the mean 0.163) rather than the unprinted mean.
/// Each is the parameter's default (sscm_parameters.hpp), which is Table 1's 21.5 % row.
inline constexpr double kGrainModulusGPa = sscm_parameter::E_g_GPa.default_value;
inline constexpr double kRadiusRatio = sscm_parameter::R_r.default_value;
inline constexpr double kNormalToShearStiffnessRatio = sscm_parameter::k_r.default_value;
inline constexpr double kClayGamma = sscm_parameter::gamma.default_value;
inline constexpr double kFractureToughnessMPaSqrtM = sscm_parameter::K_IC_MPa_sqrt_m.default_value;

/// Porosity range over which the paper states the Fig. 9 correlations are valid (fractions).
inline constexpr double kCorrelationPorosityMin = 0.10;
inline constexpr double kCorrelationPorosityMax = 0.30;

/// The porosity-dependent columns of one calibrated sample, in Table 1's units.
struct CalibrationPoint {
  double porosity = 0.0;    // fraction
  double C_el_table = 0.0;  // x 1e-3 m
  double T_c_um = 0.0;      // um
  double kappa = 0.0;       // -
  double delta_c_um = 0.0;  // um
  double mu = 0.0;          // -
};

/// Table 1 of Mehranpour et al. (2021), porosity-dependent columns (embedded; not read from CSV).
std::span<const CalibrationPoint> table1();

/// One fitted relation. `a`, `b` are the coefficients of `form`; rms_residual is the root mean
/// square of (table value - fitted value) over the points used, in the fitted quantity's own
/// units (for exponential fits too: back-transformed, not in log space).
struct FitReport {
  std::string quantity, form;
  double a = 0.0, b = 0.0;
  double rms_residual = 0.0;
};

/// The five Fig. 9 relations fitted through a calibration table; the fit is done once, in the
/// constructor. Precondition of every evaluation: the argument lies in the table's physical range
/// (the relations are not clipped); `params` checks the porosity range.
class Fig9Correlations {
 public:
  /// Fits through `table` (copied; at least 2 points with distinct porosities, all C_el, T_c and
  /// kappa > 0). Throws std::invalid_argument otherwise. Default: Table 1.
  explicit Fig9Correlations(std::span<const CalibrationPoint> table = table1());

  double C_el_table(double porosity) const;  // x 1e-3 m
  double T_c_um(double porosity) const;      // um
  double kappa(double C_el_table) const;     // from C_el as printed (x 1e-3 m)
  double delta_c_um(double T_c_um) const;    // um, from T_c in um
  double mu(double T_c_um) const;            // from T_c in um

  /// Full parameter set at `porosity` (fraction). Throws std::invalid_argument outside
  /// [0.10, 0.30], naming the value.
  PaperParams params(double porosity) const;

  /// In order: C_el(phi), T_c(phi), kappa(C_el), delta_c(T_c), mu(T_c).
  std::vector<FitReport> fits() const;

 private:
  FitReport C_el_fit_, T_c_fit_, kappa_fit_, delta_c_fit_, mu_fit_;
  double mu_floor_ = 0.0;          // smallest friction in the table: the plateau at large T_c
  bool kappa_exponential_ = true;  // kappa form chosen by residual (exponential on Table 1)
};

/// Table 1 correlations at `porosity` (fraction in [0.10, 0.30]; throws std::invalid_argument
/// "porosity must be in [0.10, 0.30] for the Fig. 9 correlations; got 0.35" otherwise).
PaperParams correlated_params(double porosity);

/// The Table 1 fits, as Fig9Correlations{}.fits().
std::vector<FitReport> correlation_fits();

/// Particle-size range of a digital sample (uniform by number between the two diameters).
struct GrainSizeGroup {
  std::string name;  // "high", "intermediate" or "low" porosity group
  double d_min_um = 0.0, d_max_um = 0.0;
};

/// Grain sizes for a sample of `porosity` in section 5 (uniaxial-strain depletion). The paper says
/// only that the seven tests use grain-size groups high (> 23.5 %), intermediate (19-23.5 %) and
/// low (< 19 %); our reading is that each group takes the sizes of the calibrated sample inside
/// it: high the 26.4 % sample's (150-390 um), intermediate the 21.5 % sample's (110-300 um), low
/// the 13.4 % sample's (130-330 um). Boundaries 0.19 and 0.235 belong to "intermediate".
/// Throws std::invalid_argument outside [0.10, 0.30] (the correlations' range).
GrainSizeGroup grain_size_group(double porosity);

}  // namespace dem::contact
