// The parameters of the Slochteren Sandstone Contact Model (Mehranpour et al. 2021, Table 1 and
// eqs. 1-6), defined once: each one's case-file key and FMU variable name (the same, with the
// Table 1 unit in it), its default, the interval it must lie in, and its SI form. The case reader
// ([material] of dem/config/run_case.cpp), the sscm_rve FMU's variable table
// (coupling/rve_fmu/rve_fmu.cpp) and the RVE point (coupling/rve_fmu/rve_point.hpp) read them
// from here; SscmParams::validate() checks the SI values against the same intervals.
//
// Defaults: Table 1's 21.5 % sample, the paper's reference sample (E_g, R_r, k_r, gamma and K_IC
// are the same in every row but R_r, see correlations.hpp).
//
// Why each interval (a value outside is not a weaker or stronger rock but no rock):
//   E_g > 0, k_r > 0     stiffnesses; k_s = k_el / k_r must be finite and positive
//   R_r in (0, 1]        the contact radius is a fraction of the smaller grain's radius: 0 would
//                        be no contact area, more than 1 a contact wider than the grain
//   C_el, delta_c >= 0   the contact area grows with elastic overlap beyond delta_c; 0: constant
//   T_c >= 0             clay-film thickness; 0: no clay film (a purely elastic normal law)
//   gamma >= 0           and > 0 while the film is on: the compaction scale gamma T_c divides
//   K_IC in (0, +inf]    fracture toughness; +inf: grains never crack
//   kappa, mu >= 0       crack-length prefactor (0: no cracks) and friction (0: frictionless)
//   clay reference > 0   the stress unit of eq. 3 (1 MPa in the paper)
// All finite, except K_IC, which may be +inf.
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <optional>

#include "dem/common/parameter.hpp"
#include "dem/contact/shear_spring.hpp"

namespace dem {
namespace contact::sscm_parameter {

inline constexpr Parameter E_g_GPa{"E_g_GPa", "GPa", 90.0, kPositive, "grain Young's modulus (Table 1)"};
inline constexpr Parameter R_r{
    "R_r", "1", 0.16, {0.0, 1.0, true, false}, "initial contact radius over the smaller grain radius"};
inline constexpr Parameter C_el{"C_el", "1", 7.0, kNonNegative,
                                "elastic stiffening coefficient, Table 1 printed value (x 1e-3 m)"};
inline constexpr Parameter delta_c_um{"delta_c_um", "um", 0.55, kNonNegative,
                                      "elastic overlap where stiffening starts"};
inline constexpr Parameter k_r{"k_r", "1", 2.5, kPositive, "normal over shear stiffness ratio"};
inline constexpr Parameter gamma{"gamma", "1", 0.06, kNonNegative, "clay-film compaction exponent"};
inline constexpr Parameter T_c_um{"T_c_um", "um", 5.2, kNonNegative, "clay-film thickness (0: no clay)"};
// (0, +inf]: +inf is a grain that never cracks.
inline constexpr Interval kToughness{0.0, std::numeric_limits<double>::infinity(), true, false};
inline constexpr Parameter K_IC_MPa_sqrt_m{"K_IC_MPa_sqrt_m", "MPa.m0.5", 1.0, kToughness,
                                           "grain fracture toughness"};
inline constexpr Parameter kappa{"kappa", "1", 0.11, kNonNegative, "crack-growth geometry factor (eq. 6)"};
inline constexpr Parameter mu{"mu", "1", 0.30, kNonNegative, "inter-granular friction coefficient"};
inline constexpr Parameter clay_reference_stress_MPa{
    "clay_reference_stress_MPa", "MPa", 1.0, kPositive,
    "stress unit of the clay law (eq. 3; 1 MPa in the paper)"};
// The shear spring's form (ShearForm, shear_spring.hpp). Default 1, incremental (PFC's): the total
// form keeps some samples vibrating at fixed strain (no equilibrium in 40,000 steps where the
// incremental forms need 500), and incremental_scaled makes the stress depend on the number of
// steps a strain is applied in (-1.3 % from 1 to 40 steps); cases/lab/README.md,
// "Interpretation choices", 2. Case files name it (`shear`), the FMU and column points number it.
inline constexpr Parameter shear_form{"shear_form", "", 1.0, Interval{0.0, 2.0, false, false},
                                      "shear spring: 0 total, 1 incremental (PFC), 2 incremental_scaled"};

}  // namespace contact::sscm_parameter

namespace contact {

/// One SSCM parameter set in Table 1's units, as case files and the FMU give it. Designated
/// initialisers name the fields: PaperParams{.E_g_GPa = 90, .R_r = 0.16, ...}; a field left out
/// keeps its default (the 21.5 % sample).
struct PaperParams {
  double E_g_GPa = sscm_parameter::E_g_GPa.default_value;        // grain Young's modulus, GPa
  double R_r = sscm_parameter::R_r.default_value;                // contact radius / smaller grain radius, -
  double C_el_table = sscm_parameter::C_el.default_value;        // as printed; SI value = x 1e-3 m
  double delta_c_um = sscm_parameter::delta_c_um.default_value;  // stiffening onset overlap, um
  double k_r = sscm_parameter::k_r.default_value;                // normal-to-shear stiffness ratio, -
  double gamma = sscm_parameter::gamma.default_value;            // clay-film compaction exponent scale, -
  double T_c_um = sscm_parameter::T_c_um.default_value;          // clay-film thickness, um (0: no clay)
  double K_IC_MPa_sqrt_m = sscm_parameter::K_IC_MPa_sqrt_m.default_value;  // MPa sqrt(m) (+inf: no failure)
  double kappa = sscm_parameter::kappa.default_value;  // crack-growth geometry factor (eq. 6), -
  double mu = sscm_parameter::mu.default_value;        // inter-granular friction coefficient, -
  double clay_reference_stress_MPa = sscm_parameter::clay_reference_stress_MPa.default_value;  // MPa
};

}  // namespace contact

/// SSCM micromechanical parameters, SI (Table 1 of the paper converts through from_paper_units).
/// Ranges: those of contact::sscm_parameter, in SI.
struct SscmParams {
  double E_g = 0.0;      // Pa, grain Young's modulus, > 0
  double R_r = 0.0;      // -, contact radius over the smaller grain radius, in (0, 1]
  double C_el = 0.0;     // m (m^2 of contact area per m of elastic overlap beyond delta_c), >= 0;
                         //   Table 1 value x 1e-3 (18 -> 0.018 m)
  double delta_c = 0.0;  // m, elastic overlap where the contact area starts to grow, >= 0
  double k_r = 0.0;      // -, normal over shear stiffness ratio, > 0
  double gamma = 0.0;    // -, clay compaction exponent, > 0 when the clay film is on
  double T_c = 0.0;      // m, clay film thickness, >= 0 (0: no clay, purely elastic normal law)
  // Pa sqrt(m), > 0, grain fracture toughness (+inf: grains never crack)
  double K_IC = std::numeric_limits<double>::infinity();
  double kappa = 0.0;  // -, crack-length prefactor of eq. 6, >= 0
  double mu = 0.0;     // -, contact friction coefficient, >= 0
  /// Pa, > 0. The stress unit of the clay law (eq. 3 gives the clay stress in MPa, i.e. an implicit
  /// 1 MPa reference). Exposed only as a sensitivity parameter; the paper's value is the default.
  double clay_reference_stress = 1e6;
  ShearForm shear_form =  // how the shear spring carries its force (shear_spring.hpp)
      static_cast<ShearForm>(static_cast<std::int64_t>(contact::sscm_parameter::shear_form.default_value));

  /// Table 1 units to SI (GPa, -, Table 1 C_el (x 1e-3 m), um, -, -, um, MPa sqrt(m), -, -, MPa).
  /// Throws ParameterError when a parameter is out of range; its violation() names the Table 1
  /// parameter (the case key, the FMU variable) with the value as given.
  static SscmParams from_paper_units(const contact::PaperParams& paper);

  /// The first parameter out of its range, named by its SI field with its SI value; nullopt when
  /// every parameter is valid.
  std::optional<RangeViolation> check() const;
  /// Throws ParameterError ("SSCM: ...") carrying check()'s violation.
  void validate() const;
};

namespace contact {

/// One SSCM parameter in both forms: as case files and the FMU give it, and as SscmParams
/// holds it (SI). (No si_ prefixes: <signal.h> defines si_value as a macro.)
struct SscmParameter {
  const Parameter* paper;  // name (case key, FMU variable), Table 1 unit, default, range
  double PaperParams::*field;
  const char* law_name;  // the SscmParams field (SI)
  const char* law_unit;  // its SI unit
  double to_si;          // SI value = Table 1 value x to_si
  double SscmParams::*law_field;
  bool table1;  // one of Table 1's ten: required in a case's [material], an FMU parameter
};

inline constexpr std::array<SscmParameter, 11> kSscmParameters{{
    {&sscm_parameter::E_g_GPa, &PaperParams::E_g_GPa, "E_g", "Pa", 1e9, &SscmParams::E_g, true},
    {&sscm_parameter::R_r, &PaperParams::R_r, "R_r", "", 1.0, &SscmParams::R_r, true},
    {&sscm_parameter::C_el, &PaperParams::C_el_table, "C_el", "m", 1e-3, &SscmParams::C_el, true},
    {&sscm_parameter::delta_c_um, &PaperParams::delta_c_um, "delta_c", "m", 1e-6, &SscmParams::delta_c, true},
    {&sscm_parameter::k_r, &PaperParams::k_r, "k_r", "", 1.0, &SscmParams::k_r, true},
    {&sscm_parameter::gamma, &PaperParams::gamma, "gamma", "", 1.0, &SscmParams::gamma, true},
    {&sscm_parameter::T_c_um, &PaperParams::T_c_um, "T_c", "m", 1e-6, &SscmParams::T_c, true},
    // 1 MPa sqrt(m) = 1e6 Pa sqrt(m); forgetting it makes grains of glass
    {&sscm_parameter::K_IC_MPa_sqrt_m, &PaperParams::K_IC_MPa_sqrt_m, "K_IC", "Pa sqrt(m)", 1e6,
     &SscmParams::K_IC, true},
    {&sscm_parameter::kappa, &PaperParams::kappa, "kappa", "", 1.0, &SscmParams::kappa, true},
    {&sscm_parameter::mu, &PaperParams::mu, "mu", "", 1.0, &SscmParams::mu, true},
    {&sscm_parameter::clay_reference_stress_MPa, &PaperParams::clay_reference_stress_MPa,
     "clay_reference_stress", "Pa", 1e6, &SscmParams::clay_reference_stress, false},
}};

/// `range` in units `factor` times smaller (factor > 0): the SI interval of a Table 1 one.
constexpr Interval scaled(const Interval& range, double factor) {
  return {range.lo * factor, range.hi * factor, range.lo_open, range.hi_open};
}

/// The first parameter of `paper` out of its range, in table order, named by its case key with
/// the value as given; nullopt when all are valid.
inline std::optional<RangeViolation> check(const PaperParams& paper) {
  for (const SscmParameter& entry : kSscmParameters) {
    if (auto bad = dem::check(*entry.paper, paper.*entry.field)) return bad;
  }
  if (paper.T_c_um > 0.0 && !(paper.gamma > 0.0)) {
    return RangeViolation{sscm_parameter::gamma.name, sscm_parameter::gamma.unit, paper.gamma, kPositive,
                          "when the clay film is on (T_c_um > 0)"};
  }
  return std::nullopt;
}

}  // namespace contact

inline SscmParams SscmParams::from_paper_units(const contact::PaperParams& paper) {
  if (const auto bad = contact::check(paper)) throw ParameterError(*bad, "SSCM");
  SscmParams p;
  for (const contact::SscmParameter& entry : contact::kSscmParameters) {
    const double value = paper.*entry.field;
    const double value_si = value * entry.to_si;
    // The Table 1 value is in range, so only an overflow to infinity can put the SI one out.
    if (!contact::scaled(entry.paper->range, entry.to_si).contains(value_si)) {
      throw ParameterError(
          {entry.paper->name, entry.paper->unit, value, entry.paper->range, "and finite in SI units"},
          "SSCM");
    }
    p.*entry.law_field = value_si;
  }
  return p;
}

inline std::optional<RangeViolation> SscmParams::check() const {
  for (const contact::SscmParameter& entry : contact::kSscmParameters) {
    const Interval range = contact::scaled(entry.paper->range, entry.to_si);
    const double value = this->*entry.law_field;
    if (!range.contains(value)) return RangeViolation{entry.law_name, entry.law_unit, value, range};
  }
  if (T_c > 0.0 && !(gamma > 0.0)) {
    return RangeViolation{"gamma", "", gamma, kPositive, "when the clay film is on (T_c > 0)"};
  }
  const auto form = static_cast<std::int64_t>(shear_form);
  if (form < static_cast<std::int64_t>(ShearForm::total) ||
      form > static_cast<std::int64_t>(ShearForm::incremental_scaled)) {
    return RangeViolation{"shear_form",
                          "",
                          static_cast<double>(form),
                          {0.0, 2.0, false, false},
                          "(0: total, 1: incremental, 2: incremental_scaled)"};
  }
  return std::nullopt;
}

inline void SscmParams::validate() const {
  if (const auto bad = check()) throw ParameterError(*bad, "SSCM");
}

}  // namespace dem
