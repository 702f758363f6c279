// The continuum surrogates' parameters, each defined once (a dem/common/parameter.hpp Parameter)
// for the linear and RTiCM FMU variable tables (coupling/surrogates/*/), the RTiCM class's own
// validation (rticm.cpp), the in-process points (coupling/points/in_process.cpp) and the column's
// [material] reader (reservoir/column_case.cpp). Values in the units their names carry.
#pragma once
#include <string>

#include "dem/common/parameter.hpp"

namespace sscm::surrogates::parameter {

using dem::Interval;
using dem::Parameter;

/// Uniaxial compaction coefficient C_m = d eps_zz / d sigma_zz' (1/MPa), both surrogates. Default
/// 1e-4 /MPa, the order of the Slochteren sandstone's (NAM's linear compaction model uses C_m in
/// the 1e-5 to 1e-4 /MPa range). The bound 1e-2 /MPa (1 % strain per MPa) lies far above any
/// consolidated sandstone and catches a coefficient given per bar or per Pa.
inline constexpr Parameter C_m_per_MPa{
    "C_m_per_MPa", "1/MPa", 1e-4, {0.0, 1e-2, true, false}, "uniaxial compaction coefficient C_m"};

/// Drained Poisson ratio of the lateral response under uniaxial strain, both surrogates:
/// sigma_h' changes by nu / (1 - nu) of sigma_v'. [0, 0.5): 0.5 would be an incompressible solid.
inline constexpr Parameter poisson_ratio{
    "poisson_ratio", "1", 0.2, {0.0, 0.5, false, true}, "drained Poisson ratio of the lateral response"};

// RTiCM (de Waal 1986; Pruiksma et al. 2015): the direct and the reference-isotach
// compressibilities as fractions of C_m, the rate exponent and the reference loading rate.
inline constexpr Parameter cmd_factor{
    "cmd_factor", "1", 0.4, {0.0, 10.0, true, false}, "direct compressibility c_md / C_m"};
/// Also above cmd_factor (c_mref > c_md, else the reference isotach has no creep); that
/// condition is checked with the value of cmd_factor.
inline constexpr Parameter cmref_factor{
    "cmref_factor", "1", 0.8, {0.0, 10.0, true, false}, "reference isotach c_mref / C_m (> cmd_factor)"};
inline constexpr Parameter b{
    "b", "1", 0.021, {1e-3, 0.5, false, false}, "rate exponent b of the isotach law"};
inline constexpr Parameter sigma_ref_rate_MPa_per_yr{"sigma_ref_rate_MPa_per_yr",
                                                     "MPa/yr",
                                                     3.16e-5,
                                                     {0.0, 1e3, true, false},
                                                     "reference loading rate sigmadot_ref"};
/// The RTiCM reference stress is the in-situ sigma_v0' (MPa).
inline constexpr Interval kReferenceStressMPa{0.0, 1e3, true, false};

// CVODE's tolerances for the RTiCM integration (numerics, not physics).
inline constexpr Parameter rtol{"rtol", "1", 1e-10, {1e-14, 1e-3, false, false}, "CVODE relative tolerance"};
inline constexpr Parameter atol_strain{"atol_strain",
                                       "1",
                                       1e-14,
                                       {1e-20, 1e-6, false, false},
                                       "CVODE absolute tolerance on the inelastic strain"};

/// "" when `value` lies in p's range; else one line, "C_m_per_MPa must be in (0, 0.01]; got 0.02"
/// (the unit is in the name), for the models' InvalidValue and InvalidParameter messages.
inline std::string out_of_range(const Parameter& p, double value) {
  const auto violation = dem::check(p, value);
  return violation ? std::string(p.name) + " " + dem::requirement(*violation, false) : std::string();
}

}  // namespace sscm::surrogates::parameter
