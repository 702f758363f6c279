// Closed forms the one-dimensional surrogate FMUs (linear/, rticm/) share to fill the outputs that
// the RVE measures: the lateral stress of an elastic medium held at zero lateral strain, and the
// porosity after a volumetric strain with the solid volume conserved; and the domain both laws
// share, so that the two FMUs refuse the same steps with the same reasons. Compression positive.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

namespace sscm::surrogates {

/// sigma_h' (MPa) at zero lateral strain: sigma_h0' + nu / (1 - nu) (sigma_v' - sigma_v0');
/// nu in [0, 0.5).
inline double uniaxial_lateral_stress(double sigma_h0, double nu, double sigma_v, double sigma_v0) {
  return sigma_h0 + nu / (1.0 - nu) * (sigma_v - sigma_v0);
}

/// Porosity after volumetric strain eps_vol (shortening positive) from porosity phi0, with the
/// solid volume conserved: 1 - (1 - phi0) / (1 - eps_vol).
inline double porosity_after_strain(double phi0, double eps_vol) {
  return 1.0 - (1.0 - phi0) / (1.0 - eps_vol);
}

// The domain of the surrogate laws under uniaxial strain. Outside it the law has no answer
// and a step there is refused (fmi2Discard, status outside_domain, with the reason):
//   - eps_zz finite and below 1 (at 1 no volume is left);
//   - porosity after the strain >= 0, i.e. eps_zz <= phi0 (the solid cannot be compressed
//     further than its pore space: 1 - (1 - phi0) / (1 - eps_zz) >= 0);
//   - effective stresses compressive: sigma_zz' > 0 (the RTiCM isotachs need sigma > 0, and a
//     granular rock carries no tension) and sigma_h' >= 0, both finite.
// Each function returns the reason, or "" inside the domain.

/// The strain part, checked before a step: eps_zz from the in-situ state, phi0 the in-situ porosity.
inline std::string strain_outside_domain(double phi0, double eps_zz) {
  std::ostringstream why;
  why.precision(10);
  if (!std::isfinite(eps_zz)) {
    why << "eps_zz = " << eps_zz << " is not a finite strain";
  } else if (!(eps_zz < 1.0)) {
    why << "eps_zz = " << eps_zz << " leaves no volume (must be < 1)";
  } else if (!(eps_zz <= phi0)) {
    why << "eps_zz = " << eps_zz << " closes the pore space: porosity_current would be "
        << porosity_after_strain(phi0, eps_zz) << " (eps_zz must be <= the porosity " << phi0 << ")";
  }
  return why.str();
}

/// The stress part, checked on the state a step would end in (MPa).
inline std::string stress_outside_domain(double eps_zz, double sigma_zz, double sigma_h) {
  std::ostringstream why;
  why.precision(10);
  if (!(std::isfinite(sigma_zz) && sigma_zz > 0.0)) {
    why << "eps_zz = " << eps_zz << " makes the effective vertical stress " << sigma_zz
        << " MPa (the law is defined for compressive stress, > 0)";
  } else if (!(std::isfinite(sigma_h) && sigma_h >= 0.0)) {
    why << "eps_zz = " << eps_zz << " makes the effective lateral stress " << sigma_h
        << " MPa (the law is defined for compressive stress, >= 0)";
  }
  return why.str();
}

}  // namespace sscm::surrogates
