// Benchmark B1 (shared/peers/B1.md): isotropic compression of a shared packing by six walls
// moving inward at constant speed, linear spring-dashpot contacts, no local damping.
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>

#include "dem/contact/linear.hpp"
#include "dem/core/engine.hpp"

namespace dem::bench {

struct B1Settings {
  std::int64_t steps = 20000;
  int threads = 1;
  double skin = 11e-6;         // m, Verlet skin (0.2 r_min of the packing)
  double box_scale = 1.0;      // box sides relative to 2.5 x 2.5 x 6.25 mm (larger packings)
  std::int64_t output_every = 1000;
};

/// B1's physics: k_n = 3.6e5 N/m, k_t = k_n / 2.5, gamma_n = 0.01 N s/m, mu = 0.3 between
/// particles, frictionless walls, density 2650 kg/m^3, dt = 5e-8 s, each box side shrinking by
/// 0.5 % over 20,000 steps.
struct B1Physics {
  static constexpr double density = 2650.0;
  static constexpr double time_step = 5e-8;
  static constexpr double box_x = 2.5e-3, box_y = 2.5e-3, box_z = 6.25e-3;
  static LinearParams particle_params() { return {3.6e5, 3.6e5 / 2.5, 0.01, 0.3}; }
  static LinearParams wall_params() { return {3.6e5, 3.6e5 / 2.5, 0.01, 0.0}; }
};

/// Builds the B1 engine on `particles` (box [0, L] per axis, L scaled by box_scale).
Engine<LinearSpringDashpot> make_b1_engine(Particles particles, const B1Settings& s);

}  // namespace dem::bench
