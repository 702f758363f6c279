// Reproducibility: the same input and thread count give bitwise-identical trajectories (the
// force reduction is ordered by slice, never by arrival), whichever threads run the slices. Also,
// one and two threads agree to round-off (different summation order, same physics).
#include <gtest/gtest.h>

#include <cstring>

#include "helpers.hpp"

namespace dem::test {
namespace {

// A damped lattice of per_side^3 spheres (radii 60-120 um, random velocities) at `spacing` of the
// largest diameter, in a cube that fits it, on `threads` slices.
LinearEngine lattice_engine(int threads, int per_side, double spacing, std::uint64_t seed) {
  const double r_min = 6e-5, r_max = 1.2e-4, k = 1e5;
  Particles p = lattice_particles(per_side, r_min, r_max, spacing, 0.3, seed);
  const double side = per_side * 2.0 * r_max * spacing;
  const double m_min = p.mass[0] * std::pow(r_min / p.radius[0], 3);
  LinearParams law{k, k / 2.5, 1e-3, 0.3};
  return LinearEngine(std::move(p), cube_box(0.0, side), law, law,
                      settings(0.1 * std::sqrt(m_min / k), 0.2 * r_min, threads, 0.3));
}

// The stress-controlled lattice of the trajectory tests below, its engine made and its walls set.
LinearEngine make_engine(int threads) {
  LinearEngine e = lattice_engine(threads, 8, 0.99, 21);
  for (int axis = 0; axis < 3; ++axis) {
    AxisControl c;
    c.mode = WallControl::stress;
    c.target_stress = 1e6;
    c.max_velocity = 0.01;
    e.set_axis_control(axis, c);
  }
  return e;
}

std::vector<Vec3> run(int threads) {
  LinearEngine e = make_engine(threads);
  e.run(3000);
  return e.particles().position;
}

TEST(Determinism, SameThreadCountIsBitwiseIdentical) {
  for (int threads : {1, 2}) {
    const auto a = run(threads), b = run(threads);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)), 0) << threads << " thread(s)";
  }
}

TEST(Determinism, OneAndTwoThreadsAgreeToRoundOff) {
  const auto a = run(1), b = run(2);
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, norm(a[k] - b[k]));
  // 3000 damped steps: round-off differences stay far below a micrometre.
  EXPECT_LT(worst, 1e-9);
}

// The thread count fixes the slices the force sums are cut into; which threads run the slices
// (the worker governor's choice under load) must change nothing: three slices on one, two or
// three threads, and switching between them during the run, give the same trajectory bitwise.
TEST(Determinism, SlicesFixTheResultWhicheverThreadsRunThem) {
  const auto reference = run(3);
  for (int workers : {1, 2, 3}) {
    LinearEngine e = make_engine(3);
    e.pin_threads(workers);
    e.run(3000);
    const auto& got = e.particles().position;
    ASSERT_EQ(got.size(), reference.size());
    EXPECT_EQ(std::memcmp(got.data(), reference.data(), got.size() * sizeof(Vec3)), 0)
        << workers << " worker(s)";
  }
  LinearEngine e = make_engine(3);
  for (int workers : {1, 3, 2, 1, 3, 2}) {
    e.pin_threads(workers);
    e.run(500);
  }
  EXPECT_EQ(e.governor().workers(), 2);
  const auto& got = e.particles().position;
  EXPECT_EQ(std::memcmp(got.data(), reference.data(), got.size() * sizeof(Vec3)), 0) << "switching workers";
}

// The engine's contact force sum (the unbalanced-force ratio's denominator) is the sum of |F| over
// the contacts that touched at the last evaluation, pairs and walls; it is taken from the
// contacts when asked for. Summed here in plain contact order, it agrees to round-off, for any
// slice count, at every check of a run that opens and closes contacts.
TEST(Determinism, ContactForceSumIsTheTouchingContactsForces) {
  for (int threads : {1, 2, 3}) {
    // A lattice packed closer than its largest diameter, with random velocities: contacts open
    // and close between the checks.
    LinearEngine e = lattice_engine(threads, 6, 0.85, 5);
    for (int check = 0; check < 6; ++check) {
      e.run(97);
      double sum = 0.0;
      std::int64_t touching = 0;
      for (const auto& c : e.contacts())
        if (c.closed) sum += norm(c.force), ++touching;
      for (int w = 0; w < 6; ++w)
        for (const auto& c : e.wall_contacts(w))
          if (c.closed) sum += norm(c.force), ++touching;
      ASSERT_EQ(touching, e.touching_pairs() + e.touching_wall_contacts());
      ASSERT_GT(touching, 0);
      // Sums of a few hundred positive terms in two orders: a few ulps of the sum apart.
      EXPECT_NEAR(e.mean_contact_force() * static_cast<double>(touching), sum, 1e-13 * sum)
          << threads << " thread(s), check " << check;
    }
  }
}

}  // namespace
}  // namespace dem::test
