// Energy bookkeeping of the engine with the linear law.
// Without damping or friction the system is Hamiltonian:
//   E = sum_i (m v^2/2 + I w^2/2) + sum_contacts k_n delta^2 / 2 (pairs and walls)
// and velocity Verlet keeps E within O((omega dt)^2) of E0 with no drift. With Coulomb
// friction, the tangential spring stores |F_t|^2 / (2 k_t) and slip can only dissipate, so
// E (including that stored energy) never rises above E0 beyond the same integration error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "helpers.hpp"

namespace dem::test {
namespace {

template <class E>
double total_energy(const E& e) {
  const auto& p = e.particles();
  const LinearParams& pp = e.particle_params();
  const LinearParams& pw = e.wall_params();
  double energy = e.kinetic_energy();
  for (const auto& c : e.contacts()) {
    const double overlap = p.radius[c.i] + p.radius[c.j] - norm(p.position[c.i] - p.position[c.j]);
    if (overlap <= 0.0) continue;
    energy += 0.5 * pp.normal_stiffness * overlap * overlap;
    if (pp.tangential_stiffness > 0.0) {
      const Vec3 n = (1.0 / norm(p.position[c.i] - p.position[c.j])) * (p.position[c.i] - p.position[c.j]);
      const Vec3 ft = c.force - dot(c.force, n) * n;
      energy += 0.5 * norm2(ft) / pp.tangential_stiffness;
    }
  }
  const Box& b = e.box();
  for (int w = 0; w < 6; ++w)
    for (const auto& c : e.wall_contacts(w)) {
      const int axis = w / 2;
      const double gap = w % 2 == 0 ? p.position[c.i][axis] - b.lo[axis] : b.hi[axis] - p.position[c.i][axis];
      const double overlap = p.radius[c.i] - gap;
      if (overlap > 0.0) energy += 0.5 * pw.normal_stiffness * overlap * overlap;
    }
  return energy;
}

struct Drift {
  double max_rel_excess;  // max (E - E0) / E0
  double max_rel_error;   // max |E - E0| / E0
  double mean_rel_error;  // mean |E - E0| / E0 over the samples
  double final_rel;       // (E_end - E0) / E0
};

// scale: every other sphere moves with this factor on its mass and inertia (Engine::set_mass_scale).
Drift run(double friction, double dt_fraction, int steps, double scale = 1.0) {
  const double r_min = 8e-5, r_max = 1.2e-4, k = 1e5;
  Particles p = lattice_particles(6, r_min, r_max, 1.02, 0.5, 7);
  const double side = 6 * 2.0 * r_max * 1.02;
  const double m_min = p.mass[0] * std::pow(r_min / p.radius[0], 3);
  const double dt = dt_fraction * std::sqrt(m_min / k);
  LinearParams pp{k, k / 2.5, 0.0, friction};
  LinearParams pw{k, 0.0, 0.0, 0.0};
  LinearEngine e(std::move(p), cube_box(0.0, side), pp, pw, settings(dt, 0.3 * r_min));
  if (scale != 1.0) {
    std::vector<double> s(e.particles().size(), 1.0);
    for (std::size_t a = 0; a < s.size(); a += 2) s[a] = scale;
    e.set_mass_scale(s);
  }
  const double e0 = total_energy(e);
  Drift d{0.0, 0.0, 0.0, 0.0};
  int samples = 0;
  for (int s = 0; s < steps; s += 10) {
    e.run(10);
    const double rel = (total_energy(e) - e0) / e0;
    d.max_rel_excess = std::max(d.max_rel_excess, rel);
    d.max_rel_error = std::max(d.max_rel_error, std::abs(rel));
    d.mean_rel_error += std::abs(rel);
    ++samples;
    d.final_rel = rel;
  }
  d.mean_rel_error /= samples;
  return d;
}

TEST(EnergyBalance, ConservedWithoutDampingOrFriction) {
  // dt = 0.05 sqrt(m_min/k): (omega dt)^2 ~ 5e-3 for the stiffest, lightest pair, and only a
  // small part of the energy sits in contacts at any time; the Verlet error does not grow:
  // 2e-4 bounds it (measured ~2e-5).
  const Drift d = run(0.0, 0.05, 20000);
  EXPECT_NEAR(d.max_rel_error, 0.0, 2e-4);
}

// With every other sphere moving with 3x its mass and inertia, the energy of the spheres as they
// move (kinetic energy with the scaled masses) is conserved as well as without scaling.
TEST(EnergyBalance, ConservedWithScaledMasses) {
  const Drift d = run(0.0, 0.05, 20000, 3.0);
  std::printf("scaled masses: largest relative energy error %.3g\n", d.max_rel_error);
  EXPECT_NEAR(d.max_rel_error, 0.0, 2e-4);
}

// Second order: during one head-on collision (not chaotic, unlike the gas above) the largest
// energy error of velocity Verlet scales as (omega dt)^2; halving dt must divide it by ~4.
// The error depends on where inside a step the contact begins, so it is averaged over eight
// initial gaps spread across one step of approach.
double collision_energy_error(double dt_fraction, double phase) {
  const double r = 1e-4, k = 1e5, v0 = 0.1;
  const double m = 2650.0 * 4.0 / 3.0 * M_PI * r * r * r;
  const double half_gap = 0.5 * v0 * dt_fraction * M_PI * std::sqrt(0.5 * m / k) * (1.0 + phase) * 0.5;
  Particles p;
  p.add({-r - half_gap, 0.0, 0.0}, r, 2650.0);
  p.add({r + half_gap, 0.0, 0.0}, r, 2650.0);
  p.velocity[0].x = 0.5 * v0;
  p.velocity[1].x = -0.5 * v0;
  const double period = M_PI * std::sqrt(0.5 * p.mass[0] / k);
  LinearParams law{k, 0.0, 0.0, 0.0};
  LinearEngine e(std::move(p), cube_box(-1e-2, 1e-2), law, law, settings(dt_fraction * period, 0.2 * r));
  const double e0 = total_energy(e);
  double worst = 0.0;
  const auto steps = static_cast<int>(2.0 / dt_fraction);
  for (int s = 0; s < steps; ++s) {
    e.step();
    worst = std::max(worst, std::abs(total_energy(e) - e0) / e0);
  }
  return worst;
}

TEST(EnergyBalance, VerletErrorIsSecondOrder) {
  double coarse = 0.0, fine = 0.0;
  for (int k = 0; k < 8; ++k) {
    coarse += collision_energy_error(1.0 / 40.0, k / 8.0) / 8.0;
    fine += collision_energy_error(1.0 / 80.0, k / 8.0) / 8.0;
  }
  EXPECT_GT(coarse, 1e-6);               // measurable, not round-off
  EXPECT_NEAR(coarse / fine, 4.0, 1.0);  // order 2 within +-0.4 in the exponent
}

TEST(EnergyBalance, FrictionNeverCreatesEnergy) {
  const Drift d = run(0.5, 0.05, 20000);
  EXPECT_LT(d.max_rel_excess, 2e-3);
  // and it dissipates something: many collisions slip.
  EXPECT_LT(d.final_rel, -1e-2);
}

}  // namespace
}  // namespace dem::test
