// The small RVE sample of the RVE tests: ~100 grains of the 26.4 % porosity group, Table 1
// parameters of Mehranpour et al. 2021 (26.4 %): E_g 90 GPa, R_r 0.16, C_el 6, delta_c 0.70 um,
// k_r 2.5, gamma 0.06, T_c 9.5 um, K_IC 1 MPa m^0.5, kappa 0.12, mu 0.30. A test may pick the
// packing seed and a lower toughness K_IC (in MPa m^0.5), so that grains fail in its loading.
// The walls are frictionless, cohesionless and unbreakable.
#pragma once

#include <cmath>
#include <cstdint>

#include "dem/rve/rve.hpp"

namespace dem::rve {

inline RunCase small_case(std::uint64_t seed, double K_IC_MPa_sqrt_m) {
  RunCase rc;
  rc.name = "small";
  rc.sample.name = "small";
  rc.sample.porosity = 0.264;
  rc.sample.d_min_m = 150e-6;
  rc.sample.d_max_m = 390e-6;
  rc.sample.box_m = {1.2e-3, 1.2e-3, 1.2e-3};
  rc.sample.seed = seed;
  rc.sample.density_kg_m3 = 2650.0;
  rc.sample.relax_tolerance = 1e-2;
  rc.sample.relax_max_steps = 20000;
  // Table 1, 26.4 % row: the porosity-dependent columns; E_g, R_r, k_r, gamma and mu as the
  // defaults (the 21.5 % row) have them.
  rc.particle_law = SscmParams::from_paper_units({.C_el_table = 6,
                                                  .delta_c_um = 0.70,
                                                  .T_c_um = 9.5,
                                                  .K_IC_MPa_sqrt_m = K_IC_MPa_sqrt_m,
                                                  .kappa = 0.12});
  rc.wall_law = rc.particle_law;
  rc.wall_law.mu = 0.0;
  rc.wall_law.T_c = 0.0;
  rc.wall_law.K_IC = INFINITY;
  rc.numerics.max_steps_per_stage = 200000;
  return rc;
}

}  // namespace dem::rve
