// The compaction column: a vertical stack of blocks (cells) under uniaxial strain, loaded by
// its own weight and a constant overburden at the top, fixed at the base, with the pore
// pressure of a depletion schedule. This file holds what needs no solver: the geometry, each
// cell's density, pore pressure and in-situ effective stress, and the grouping of cells into
// material-point classes with their distribution over MPI ranks.
//
// Depth z is true vertical, positive down. Stresses are compression positive (Pa), Terzaghi
// effective stress with a Biot coefficient: sigma' = sigma - alpha p.
//
//   pore pressure   p_i(t) = p_ref(t) + rho_f(t) g (z_i - z_p),  rho_f(t) = rho_f0 p_ref(t) / p_ref(t0)
//                   for a gas (ideal, isothermal), rho_f0 for a liquid
//   bulk density    rho_i = (1 - phi_i) rho_grain + phi_i rho_f0   (or one given value)
//   total stress    at the top of the column sigma_top, constant in time (the overburden); at the
//                   middle of cell i: sigma_top + g sum_{k<i} rho_k h_k + g rho_i h_i / 2
//   in-situ state   sigma_v0'_i = sigma_i - alpha p_i(t0); sigma_h0'_i = sigma_h' at z_ref +
//                   K (sigma_v0'_i - sigma_v' at z_ref), K the horizontal-stress ratio
//   sigma_top       chosen so that sigma_v0' at the stress reference depth z_ref is the case's
//                   value (the weight between the top and z_ref is integrated through the cells,
//                   with the nearest cell's density beyond the column)
//
// The weight of the reservoir's own fluid is taken at the start: the change of bulk density as
// gas is produced (a few kg/m3) is neglected, so the total vertical stress of each cell stays
// constant and every cell's effective stress rises by alpha times its own pressure drop.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "coupling/points/factory.hpp"
#include "reservoir/column_case.hpp"
#include "reservoir/schedule.hpp"

namespace sscm::reservoir {

inline constexpr double gravity_m_s2 = 9.81;

struct Cell {
  int block = 0;  // the block's id
  double top_m = 0.0, bottom_m = 0.0, thickness_m = 0.0, mid_m = 0.0;
  double porosity = 0.0;  // block porosity (fraction)
  double bulk_density_kg_m3 = 0.0;
  double sigma_v_total_Pa = 0.0;  // total vertical stress at mid-cell (constant in time)
  double sigma_v0_eff_Pa = 0.0;   // in-situ effective stresses at mid-cell
  double sigma_h0_eff_Pa = 0.0;
  int point_class = -1;           // which material point it uses
  double compliance_scale = 1.0;  // s = C_m(porosity) / C_m(its class's sample porosity) from the
                                  // case's class_scaling_table (1 without): the cell strains s times
                                  // its class point's strain (solver.hpp)
};

struct ColumnGeometry {
  std::vector<Cell> cells;    // top to bottom
  double sigma_top_Pa = 0.0;  // total vertical stress on the top (overburden), constant
  double biot = 1.0;
  double start_pressure_ref_Pa = 0.0;
  double pressure_reference_depth_m = 0.0;
  double fluid_density0_kg_m3 = 0.0;
  bool gas = true;

  /// Pore pressure at mid-cell i for the reservoir pressure p_ref (at the reference depth).
  double pore_pressure_Pa(std::size_t i, double p_ref_Pa) const;
};

/// Builds the geometry and in-situ state; throws dem::config::CaseError when a cell's in-situ
/// effective stress is not positive (naming the block and depth).
ColumnGeometry build_column(const ColumnCase& c, const PressureHistory& history);

/// A group of cells sharing one material point: same porosity class, in-situ stresses within
/// the tolerance of the class's first cell. Each cell i of the class has the stress of the
/// point at the class strain plus its own offsets (see solver.hpp).
struct PointClass {
  std::vector<int> cells;        // cell indices, top to bottom
  std::vector<double> weights;   // thickness weights of the class strain (sum 1)
  double porosity = 0.0;         // thickness-weighted mean of the cells'
  double sample_porosity = 0.0;  // the porosity the point is built for: `porosity`, except that a
                                 // DEM sample with correlated parameters is held inside the
                                 // correlations' range [0.10, 0.30] (Fig. 9 of the paper)
  double sigma_v0_eff_Pa = 0.0;  // thickness-weighted means: the point's in-situ state
  double sigma_h0_eff_Pa = 0.0;
  coupling::PointSpec spec;  // what to build
  double cost = 1.0;         // relative cost of a trial (coupling::point_cost; distribution over ranks)
  int rank = 0;              // the MPI rank that owns the point
};

/// Groups the cells (sets Cell::point_class) and spreads the classes over `ranks` by cost
/// (largest first onto the least loaded rank; deterministic).
std::vector<PointClass> group_cells(const ColumnCase& c, ColumnGeometry& g, int ranks);

/// A name for messages: "block 7 (2982.0-2989.0 m)".
std::string describe_cell(const Cell& cell);

}  // namespace sscm::reservoir
