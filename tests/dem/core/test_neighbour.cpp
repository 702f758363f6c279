// Neighbour search: the linked-cell Verlet list must hold exactly the pairs a brute-force
// O(N^2) search finds (same criterion), for any configuration, thread count and skin; during a
// run it must always contain every touching pair, and contact history must survive rebuilds.
#include <gtest/gtest.h>

#include <random>

#include "dem/core/neighbour.hpp"
#include "helpers.hpp"

namespace dem::test {
namespace {

TEST(NeighbourList, EqualsBruteForceOnRandomPackings) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<Vec3> x;
    std::vector<double> r;
    const int n = 300 + 150 * trial;
    const double side = 2e-3;
    for (int a = 0; a < n; ++a) {
      // Some spheres outside the box: they must be found too (border cells are clamped).
      x.push_back({side * (1.2 * u(rng) - 0.1), side * (1.2 * u(rng) - 0.1), side * (1.2 * u(rng) - 0.1)});
      r.push_back(4e-5 + 8e-5 * u(rng));
    }
    const Box box = cube_box(0.0, side);
    for (double skin : {1e-6, 2e-5, 1e-4}) {
      const auto ref = brute_force_pairs(x, r, skin);
      ASSERT_FALSE(ref.empty());
      for (int threads : {1, 2, 3}) {
        const auto got = build_pair_list(x, r, box, skin, threads);
        EXPECT_EQ(got, ref) << "trial " << trial << " skin " << skin << " threads " << threads;
      }
    }
  }
}

TEST(NeighbourList, HoldsEveryTouchingPairDuringARun) {
  const double r_min = 6e-5, r_max = 1.2e-4, k = 1e5;
  Particles p = lattice_particles(7, r_min, r_max, 1.05, 2.0, 9);
  const double side = 7 * 2.0 * r_max * 1.05;
  const double m_min = p.mass[0] * std::pow(r_min / p.radius[0], 3);
  LinearParams law{k, k / 2.5, 1e-3, 0.3};
  LinearEngine e(std::move(p), cube_box(0.0, side), law, law,
                 settings(0.05 * std::sqrt(m_min / k), 0.2 * r_min, 2));
  for (int check = 0; check < 40; ++check) {
    e.run(100);
    const auto& q = e.particles();
    std::int64_t touching = 0;
    const auto pairs = brute_force_pairs(q.position, q.radius, 0.0);
    std::vector<PairIndex> listed;
    for (const auto& c : e.contacts()) listed.push_back({c.i, c.j});
    for (const auto& pr : pairs) {
      EXPECT_TRUE(std::binary_search(listed.begin(), listed.end(), pr)) << pr.i << "-" << pr.j;
      ++touching;
    }
    EXPECT_EQ(e.touching_pairs(), touching);
  }
  EXPECT_GT(e.neighbour_builds(), 5);  // the run did rebuild, many times
}

// Two spheres pressed together and sheared past each other: with a tiny skin the list is
// rebuilt every few steps, with a huge skin never. If history survives rebuilds, both runs are
// bitwise identical (one contact: no summation-order differences).
TEST(NeighbourList, ContactHistorySurvivesRebuilds) {
  auto run = [](double skin) {
    const double r = 1e-4, k = 1e5;
    Particles p;
    p.add({0.0, 0.0, 0.0}, r, 2650.0);
    p.add({0.0, 0.0, 2 * r - 1e-6}, r, 2650.0);
    p.velocity[0] = {0.02, 0.0, 0.0};
    p.velocity[1] = {-0.02, 0.0, 0.0};
    LinearParams law{k, k / 2.5, 0.0, 0.5};
    LinearEngine e(std::move(p), cube_box(-1e-2, 1e-2), law, law, settings(1e-8, skin));
    e.run(3000);
    return std::make_pair(e.particles().position[0], e.neighbour_builds());
  };
  const auto [x_small, builds_small] = run(1e-9);
  const auto [x_large, builds_large] = run(1e-3);
  EXPECT_GT(builds_small, 100);
  EXPECT_EQ(builds_large, 1);
  EXPECT_EQ(x_small.x, x_large.x);
  EXPECT_EQ(x_small.y, x_large.y);
  EXPECT_EQ(x_small.z, x_large.z);
}

}  // namespace
}  // namespace dem::test
