// Small builders shared by the engine tests.
#pragma once
#include <random>

#include "dem/contact/linear.hpp"
#include "dem/core/engine.hpp"

namespace dem::test {

using LinearEngine = Engine<LinearSpringDashpot>;

inline Box cube_box(double lo, double hi) {
  Box b;
  for (int k = 0; k < 3; ++k) {
    b.lo[k] = lo;
    b.hi[k] = hi;
  }
  return b;
}

inline EngineSettings settings(double dt, double skin, int threads = 1, double damping = 0.0) {
  EngineSettings s;
  s.time_step = dt;
  s.skin = skin;
  s.threads = threads;
  s.local_damping = damping;
  return s;
}

/// Spheres on a jittered cubic lattice inside [0, L]^3, radii uniform in [r_min, r_max],
/// lattice pitch 2 r_max * spacing (spacing < 1 gives overlaps), random velocities up to v.
inline Particles lattice_particles(int per_side, double r_min, double r_max, double spacing, double v,
                                   std::uint64_t seed, double density = 2650.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  const double pitch = 2.0 * r_max * spacing;
  for (int i = 0; i < per_side; ++i)
    for (int j = 0; j < per_side; ++j)
      for (int k = 0; k < per_side; ++k) {
        const double r = r_min + (r_max - r_min) * u(rng);
        Vec3 x{(i + 0.5) * pitch, (j + 0.5) * pitch, (k + 0.5) * pitch};
        for (int a = 0; a < 3; ++a) x[a] += 0.1 * r_min * (u(rng) - 0.5);
        p.add(x, r, density);
        const std::size_t last = p.size() - 1;
        p.velocity[last] = {v * (2 * u(rng) - 1), v * (2 * u(rng) - 1), v * (2 * u(rng) - 1)};
      }
  return p;
}

}  // namespace dem::test
