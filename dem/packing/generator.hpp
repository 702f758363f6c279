// Packing generator after Mehranpour et al. (2021), section 3.1: diameters uniform by number
// between d_min and d_max, porosity defined as 1 - (sum of sphere volumes) / (box volume),
// spheres placed at random and relaxed so that the overlaps which a low porosity forces are
// spread evenly, then every overlap present is cancelled by a per-pair reference gap so the
// sample starts force-free. Deterministic for a seed.
#pragma once
#include <array>
#include <cstdint>
#include <functional>

#include "dem/contact/linear.hpp"
#include "dem/core/engine.hpp"
#include "dem/packing/parameters.hpp"

namespace dem::packing {

/// The paper's sample box (section 3.1: 2.5 x 2.5 x 6.25 mm, H:L = 2.5), before a size factor; the
/// RVE FMU's default case (coupling/rve_fmu/default_case.toml) has the same (tested).
inline constexpr std::array<double, 3> kPaperBoxM{2.5e-3, 2.5e-3, 6.25e-3};

struct PackingSpec {
  double porosity = 0.2;                   // fraction, (0, 0.476)
  double d_min = 110e-6, d_max = 300e-6;   // m, 0 < d_min <= d_max
  std::array<double, 3> box = kPaperBoxM;  // m
  std::uint64_t seed = 1;
  double density = parameter::kQuartzDensityKgM3;  // kg/m^3
  double relax_tolerance = 1e-2;                   // unbalanced-force ratio that ends the relaxation
  std::int64_t relax_max_steps = 30000;
};

/// Expected sphere count N = (1 - porosity) V_box / E[pi d^3 / 6] for diameters uniform in
/// [d_min, d_max]: E[d^3] = (d_max^4 - d_min^4) / (4 (d_max - d_min)).
double expected_count(const PackingSpec& s);

/// Sphere radii: N = round(expected_count) stratified uniform draws (one per 1/N quantile,
/// jittered, shuffled), then scaled by a common factor (within ~1e-3 of 1) so that the
/// porosity equals the target exactly.
std::vector<double> draw_radii(const PackingSpec& s, double* scale_factor = nullptr);

struct Packing {
  Particles particles;  // positions after relaxation
  Box box;
  std::vector<PairIndex> pairs;             // pairs that overlap at generation (i < j, engine order)
  std::vector<double> pair_overlap;         // m, their overlaps = reference gaps
  std::vector<std::int32_t> wall_particle;  // sphere-wall overlaps at generation
  std::vector<int> wall_id;
  std::vector<double> wall_overlap;  // m
  std::int64_t relax_steps = 0;
  double relax_unbalanced_ratio = 0.0;
  bool relax_converged = false;
  double scale_factor = 1.0;  // radius scaling applied to hit the porosity exactly
};

/// Generates the packing. Progress (stage "relax") is reported through the callback
/// (steps done, max steps) when given.
Packing generate(const PackingSpec& s, const std::function<void(std::int64_t, std::int64_t)>& progress = {});

/// Relaxation contact law parameters (frictionless linear springs; only the geometry of the
/// result matters, so the stiffness just sets the time scale).
LinearParams relaxation_params(const PackingSpec& s);

}  // namespace dem::packing
