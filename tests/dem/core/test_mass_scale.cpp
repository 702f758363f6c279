// Per-sphere mass scaling (Engine::set_mass_scale): a sphere with scale s moves with
// mass s m and moment of inertia s I, while the forces on it (contacts, and gravity on its own
// mass) are unchanged:
// - under gravity alone it accelerates at g / s (velocity Verlet is exact for a constant force);
// - the critical step bound sqrt(2 s m / K) grows as sqrt(s);
// - scale 1 leaves the inverse mass and inertia bitwise as they were, and a checkpoint, a
//   removal and a reordering (Particles::permute, as the spatial sort does) keep each sphere's
//   scale with it;
// - energy conservation with scaled spheres is in test_energy.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "dem/common/binary.hpp"
#include "helpers.hpp"

namespace dem::test {
namespace {

LinearEngine free_spheres(std::vector<double> x, double g) {
  Particles p;
  for (double xi : x) p.add({xi, 5e-3, 5e-3}, 1e-4, 2650.0);
  EngineSettings s = settings(1e-6, 2e-5);
  s.gravity = {0.0, 0.0, -g};
  const LinearParams law{1e5, 4e4, 0.0, 0.0};
  return LinearEngine(std::move(p), cube_box(0.0, 1e-2), law, law, s);
}

TEST(MassScale, SphereAcceleratesWithTheScaledMass) {
  const double g = 9.81, scale = 3.0;
  LinearEngine e = free_spheres({2e-3, 6e-3}, g);  // far apart, far from the walls: gravity only
  std::vector<double> s(2, 1.0);
  const std::size_t scaled =
      e.particles().position[0].x < e.particles().position[1].x ? 1 : 0;  // sorted order
  s[scaled] = scale;
  e.set_mass_scale(s);
  const int n = 1000;
  e.run(n);
  const double t = n * e.time_step();
  for (std::size_t a = 0; a < 2; ++a) {
    const double accel = a == scaled ? g / scale : g;
    EXPECT_NEAR(e.particles().velocity[a].z, -accel * t, 1e-12 * accel * t) << "sphere " << a;
  }
  // Kinetic energy with the mass the sphere moves with.
  const Particles& p = e.particles();
  const double expected = 0.5 * p.mass[0] * p.mass_scale[0] * norm2(p.velocity[0]) +
                          0.5 * p.mass[1] * p.mass_scale[1] * norm2(p.velocity[1]);
  EXPECT_NEAR(e.kinetic_energy(), expected, 1e-12 * expected);
}

TEST(MassScale, CriticalStepGrowsAsTheSquareRootOfTheScale) {
  Particles p = lattice_particles(4, 8e-5, 1.2e-4, 0.97, 0.0, 3);  // overlapping: every sphere in contact
  const double side = 4 * 2.0 * 1.2e-4 * 0.97;
  const LinearParams law{1e5, 4e4, 0.0, 0.0};
  LinearEngine e(std::move(p), cube_box(0.0, side), law, law, settings(1e-9, 2e-5));
  const auto k_sum =
      e.contact_stiffness_sums([](const auto&) { return 1e5; }, [](int, const auto&) { return 1e5; });
  const double before = e.critical_time_step(k_sum);
  ASSERT_TRUE(std::isfinite(before));
  e.set_mass_scale(std::vector<double>(e.particles().size(), 4.0));
  EXPECT_NEAR(e.critical_time_step(k_sum) / before, 2.0, 1e-14);
  // Scaling only the sphere that set the bound lengthens it to the next sphere's bound or to
  // twice its own, whichever is shorter.
  e.set_mass_scale(std::vector<double>(e.particles().size(), 1.0));
  EXPECT_EQ(e.critical_time_step(k_sum), before);
  std::vector<double> own(e.particles().size());
  std::size_t limiting = 0;
  for (std::size_t a = 0; a < own.size(); ++a) {
    own[a] = std::sqrt(2.0 * e.particles().mass[a] / k_sum[a]);
    if (own[a] < own[limiting]) limiting = a;
  }
  double next = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < own.size(); ++a)
    if (a != limiting) next = std::min(next, own[a]);
  std::vector<double> s(own.size(), 1.0);
  s[limiting] = 4.0;
  e.set_mass_scale(s);
  EXPECT_NEAR(e.critical_time_step(k_sum), std::min(next, 2.0 * own[limiting]), 1e-15 * next);
}

TEST(MassScale, UnitScaleIsBitwiseAndTheScaleTravelsWithItsSphere) {
  LinearEngine e = free_spheres({2e-3, 4e-3, 6e-3}, 0.0);
  const std::vector<double> inv_mass = e.particles().inv_mass, inv_inertia = e.particles().inv_inertia;
  e.set_mass_scale(std::vector<double>(3, 1.0));
  EXPECT_EQ(e.particles().inv_mass, inv_mass);
  EXPECT_EQ(e.particles().inv_inertia, inv_inertia);

  // Scale each sphere by 1 + its id, then check the scales after a checkpoint and a removal.
  std::vector<double> s(3);
  for (std::size_t a = 0; a < 3; ++a) s[a] = 1.0 + static_cast<double>(e.particles().id[a]);
  e.set_mass_scale(s);
  for (std::size_t a = 0; a < 3; ++a) {
    EXPECT_DOUBLE_EQ(e.particles().inv_mass[a], inv_mass[a] / s[a]);
    EXPECT_DOUBLE_EQ(e.particles().inv_inertia[a], inv_inertia[a] / s[a]);
  }
  common::ByteWriter w;
  e.save(w);
  const std::vector<std::byte> bytes = w.take();
  common::ByteReader r(bytes);
  LinearEngine copy = LinearEngine::load(r);
  EXPECT_EQ(copy.particles().mass_scale, e.particles().mass_scale);
  EXPECT_EQ(copy.particles().inv_mass, e.particles().inv_mass);

  std::vector<char> removed(3, 0);
  removed[0] = 1;
  copy.remove_particles(removed);
  ASSERT_EQ(copy.particles().size(), 2u);
  for (std::size_t a = 0; a < 2; ++a)
    EXPECT_EQ(copy.particles().mass_scale[a], 1.0 + static_cast<double>(copy.particles().id[a]));
}

TEST(MassScale, PermuteKeepsTheScaleWithItsSphere) {
  Particles p;
  for (int k = 0; k < 3; ++k) p.add({1e-3 * k, 0.0, 0.0}, 1e-4 * (k + 1), 2650.0);
  p.mass_scale = {1.0, 2.0, 3.0};
  p.permute({2, 0, 1});
  for (std::size_t a = 0; a < 3; ++a) EXPECT_EQ(p.mass_scale[a], 1.0 + static_cast<double>(p.id[a]));
}

TEST(MassScale, RejectsAScaleBelowOneOrOfTheWrongLength) {
  LinearEngine e = free_spheres({2e-3, 6e-3}, 0.0);
  EXPECT_THROW(e.set_mass_scale(std::vector<double>{1.0, 0.5}), std::invalid_argument);
  EXPECT_THROW(e.set_mass_scale(std::vector<double>{1.0, std::nan("")}), std::invalid_argument);
  EXPECT_THROW(e.set_mass_scale(std::vector<double>{1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace dem::test
