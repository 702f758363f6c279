// A sphere launched sliding (v0, no spin) on a frictional floor under gravity: friction
// mu m g decelerates the centre (dv/dt = -mu g) and spins it up (dw/dt = 5 mu g / (2 r)),
// until v = w r; from v0 - mu g t = 5 mu g t / 2 the slip stops at t = 2 v0 / (7 mu g) with
// v = 5 v0 / 7, and the sphere then rolls at that speed (no rolling resistance).
#include <gtest/gtest.h>

#include "helpers.hpp"

namespace dem::test {
namespace {

TEST(SlidingToRolling, SettlesAtFiveSeventhsOfInitialSpeed) {
  const double r = 1e-3, density = 2650.0, k = 1e4, g = 9.81, mu = 0.3, v0 = 0.5;
  Particles p;
  p.add({0.0, 0.0, 0.0}, r, density);
  const double m = p.mass[0];
  // Start in vertical equilibrium: overlap m g / k.
  p.position[0].z = r - m * g / k;
  p.velocity[0].x = v0;
  const double period = M_PI * std::sqrt(m / k);
  const double gamma = 0.5 * 2.0 * std::sqrt(k * m);  // damp the vertical bounce (zeta = 0.5)
  LinearParams wall{k, k / 2.5, gamma, mu};
  Box box;
  box.lo = {-10.0, -1.0, 0.0};
  box.hi = {10.0, 1.0, 1.0};
  EngineSettings s = settings(period / 50.0, 0.2 * r);
  s.gravity = {0.0, 0.0, -g};
  LinearEngine e(std::move(p), box, wall, wall, s);
  const double t_roll = 2.0 * v0 / (7.0 * mu * g);
  const auto steps = static_cast<std::int64_t>(2.0 * t_roll / e.time_step());
  e.run(steps);
  // Average over a further 20 % of t_roll: the stick spring rings at omega ~ sqrt(k_t / m).
  double v_sum = 0.0, slip_sum = 0.0;
  const int samples = 2000;
  const auto stride =
      std::max<std::int64_t>(1, static_cast<std::int64_t>(0.2 * t_roll / e.time_step()) / samples);
  for (int k2 = 0; k2 < samples; ++k2) {
    e.run(stride);
    const auto& q = e.particles();
    v_sum += q.velocity[0].x;
    slip_sum += q.velocity[0].x - q.angular_velocity[0].y * r;
  }
  // 0.5 % of v0: the spring's elastic ringing averages out; the slip phase error is O(dt).
  EXPECT_NEAR(v_sum / samples, 5.0 * v0 / 7.0, 5e-3 * v0);
  EXPECT_NEAR(slip_sum / samples, 0.0, 5e-3 * v0);
}

}  // namespace
}  // namespace dem::test
