// Closed forms the one-dimensional surrogate FMUs (linear/, rticm/) share to fill the outputs that
// the RVE measures: the lateral stress of an elastic medium held at zero lateral strain, and the
// porosity after a volumetric strain with the solid volume conserved. Compression positive.
#pragma once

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

}  // namespace sscm::surrogates
