// Benchmark B1 (cases/bench/b1/README.md, "The problem"): isotropic compression of a given packing
// by six walls moving inward at constant speed, linear spring-dashpot contacts, no local damping.
//
// B1-SSCM (the two laws' throughput ratio): the same packing, walls, schedule, time step and skin
// with the SSCM law in place of the linear one, so that the two laws' particle-steps per second can
// be set side by side on one machine. Its parameters are Table 1's 21.5 % row (the defaults of
// sscm_parameters.hpp) between particles; the walls take that law's elastic part, frictionless as
// B1's (mu = 0, no clay film, no failure). Its stiffness on the linear branch, E_g A_ini / L, is
// about 2e5 N/m for the smallest pair, below B1's 3.6e5 N/m, so B1's 5e-8 s step is stable for it.
// Not a peer benchmark: no other code has this law; the figure of merit is the ratio.
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <utility>

#include "dem/contact/linear.hpp"
#include "dem/contact/sscm.hpp"
#include "dem/core/engine.hpp"

namespace dem::bench {

struct B1Settings {
  std::int64_t steps = 20000;
  int threads = 1;
  bool adapt_threads = true;  // run the slices on fewer threads while a core is held (engine.hpp)
  double skin = 11e-6;        // m, Verlet skin (0.2 r_min of the packing)
  double box_scale = 1.0;     // box sides relative to 2.5 x 2.5 x 6.25 mm (larger packings)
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

/// B1-SSCM's laws: Table 1's 21.5 % row between particles; its elastic part on the walls.
struct B1SscmPhysics {
  static SscmParams particle_params() { return SscmParams::from_paper_units(contact::PaperParams{}); }
  static SscmParams wall_params() {
    SscmParams w = particle_params();
    w.mu = 0.0;
    w.T_c = 0.0;
    w.K_IC = std::numeric_limits<double>::infinity();
    return w;
  }
};

/// Builds the B1 engine on `particles` (box [0, L] per axis, L scaled by box_scale) with law Law
/// and its particle and wall parameters.
template <class Law>
Engine<Law> make_b1_engine(Particles particles, const B1Settings& s, const typename Law::Params& particle_law,
                           const typename Law::Params& wall_law) {
  Box box;
  const double lengths[3] = {B1Physics::box_x * s.box_scale, B1Physics::box_y * s.box_scale,
                             B1Physics::box_z * s.box_scale};
  for (int k = 0; k < 3; ++k) {
    box.lo[k] = 0.0;
    box.hi[k] = lengths[k];
  }
  EngineSettings es;
  es.time_step = B1Physics::time_step;
  es.skin = s.skin;
  es.threads = s.threads;
  es.adapt_threads = s.adapt_threads;
  Engine<Law> engine(std::move(particles), box, particle_law, wall_law, es);
  // Each wall travels 0.25 % of its box side over 20,000 steps (the reference schedule).
  const double duration = 20000 * B1Physics::time_step;
  for (int k = 0; k < 3; ++k) {
    AxisControl c;
    c.mode = WallControl::velocity;
    c.inward_velocity = 0.0025 * lengths[k] / duration;
    engine.set_axis_control(k, c);
  }
  return engine;
}

/// B1 itself (the linear law).
Engine<LinearSpringDashpot> make_b1_engine(Particles particles, const B1Settings& s);

}  // namespace dem::bench
