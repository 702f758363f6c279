// Head-on collision of two equal spheres with the linear spring-dashpot law.
// Overlap delta(t) obeys m* delta'' + gamma delta' + k delta = 0 with delta(0) = 0,
// delta'(0) = v0 (m* = m/2). With omega_n = sqrt(k/m*), zeta = gamma / (2 sqrt(k m*)),
// omega_d = omega_n sqrt(1 - zeta^2):
//   delta(t) = v0/omega_d exp(-zeta omega_n t) sin(omega_d t).
// The law clips the total normal force at zero (no attraction), so the force ends at t* where
// k delta + gamma delta' = 0, i.e. tan(omega_d t*) = -2 zeta sqrt(1-zeta^2) / (1 - 2 zeta^2);
// the spheres then fly apart freely with the velocity delta'(t*): restitution
// e = -delta'(t*)/v0, and geometric contact ends at t* + delta(t*)/|delta'(t*)|.
// For zeta = 0 this is the classic duration pi sqrt(m*/k) and e = 1.
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"

namespace dem::test {
namespace {

struct Collision {
  double duration;     // s, time with positive overlap
  double restitution;  // separation speed / approach speed
};

Collision simulate(double k, double gamma, double v0, double dt_fraction) {
  const double r = 1e-4, density = 2650.0;
  Particles p;
  p.add({-r - 1e-7, 0.0, 0.0}, r, density);
  p.add({r + 1e-7, 0.0, 0.0}, r, density);
  p.velocity[0] = {0.5 * v0, 0.0, 0.0};
  p.velocity[1] = {-0.5 * v0, 0.0, 0.0};
  const double m_eff = 0.5 * p.mass[0];
  const double period = M_PI * std::sqrt(m_eff / k);
  LinearParams law{k, 0.0, gamma, 0.0};
  LinearEngine e(std::move(p), cube_box(-1e-2, 1e-2), law, law, settings(period * dt_fraction, 0.5 * r));
  // Approach: 1e-7 m gap each side at v0/2.
  std::int64_t first = -1, last = -1;
  for (int s = 0; s < 400000; ++s) {
    e.step();
    if (e.touching_pairs() > 0 && first < 0) first = e.steps();
    if (first >= 0 && e.touching_pairs() == 0) {
      last = e.steps();
      break;
    }
  }
  EXPECT_GT(first, 0);
  EXPECT_GT(last, first);
  const auto& q = e.particles();
  const double v_sep = q.velocity[q.id[0] == 0 ? 1 : 0].x - q.velocity[q.id[0] == 0 ? 0 : 1].x;
  // Overlap starts within the step before `first` and ends within the step before `last`.
  return {(last - first) * e.time_step(), v_sep / v0};
}

Collision closed_form(double k, double gamma, double v0, double m_eff) {
  const double wn = std::sqrt(k / m_eff), zeta = gamma / (2.0 * std::sqrt(k * m_eff));
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  const double phase = M_PI - std::atan2(2.0 * zeta * std::sqrt(1.0 - zeta * zeta), 1.0 - 2.0 * zeta * zeta);
  const double t_star = phase / wd;
  const double decay = std::exp(-zeta * wn * t_star);
  const double overlap = v0 / wd * decay * std::sin(phase);
  const double rate = v0 * decay * (std::cos(phase) - zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(phase));
  return {t_star + overlap / std::abs(rate), -rate / v0};
}

TEST(LinearCollision, UndampedDurationIsPiSqrtMOverK) {
  const double k = 1e5, v0 = 0.1;
  const double m = 2650.0 * 4.0 / 3.0 * M_PI * 1e-12;
  const double dt_fraction = 1.0 / 2000.0;
  const Collision c = simulate(k, 0.0, v0, dt_fraction);
  const double expected = M_PI * std::sqrt(0.5 * m / k);
  // Contact start and end are each resolved to one step: |error| <= 2 dt.
  EXPECT_NEAR(c.duration, expected, 2.0 * dt_fraction * expected);
  // Velocity Verlet on a linear spring returns the speed to O((omega dt)^2) ~ 1e-6, plus the
  // O(dt) entry/exit step: 1e-3.
  EXPECT_NEAR(c.restitution, 1.0, 1e-3);
}

TEST(LinearCollision, DashpotGivesClosedFormRestitutionAndDuration) {
  const double k = 1e5, v0 = 0.1;
  const double m = 2650.0 * 4.0 / 3.0 * M_PI * 1e-12;
  const double m_eff = 0.5 * m;
  for (double zeta : {0.05, 0.2, 0.4}) {
    const double gamma = 2.0 * zeta * std::sqrt(k * m_eff);
    const double dt_fraction = 1.0 / 2000.0;
    const Collision c = simulate(k, gamma, v0, dt_fraction);
    const Collision ref = closed_form(k, gamma, v0, m_eff);
    const double period = M_PI * std::sqrt(m_eff / k);
    EXPECT_NEAR(c.restitution, ref.restitution, 2e-3) << "zeta = " << zeta;
    // The restitution must differ clearly from the undamped value.
    EXPECT_LT(c.restitution, 1.0 - zeta);
    EXPECT_NEAR(c.duration, ref.duration, 3.0 * dt_fraction * period) << "zeta = " << zeta;
  }
}

// Critical time step. Two equal spheres on one linear spring: omega^2 = k / m* = 2 k / m, and
// velocity Verlet is stable for dt < 2 / omega = sqrt(2 m / k), exactly the engine's Gershgorin
// estimate sqrt(2 m_i / K_i) with K_i = k. A sphere squeezed between two fixed walls (springs k
// each): omega^2 = 2 k / m, limit sqrt(2 m / k), while the estimate (K_i = 2 k) gives sqrt(m / k):
// conservative by sqrt(2), as a Gershgorin bound is when the partner cannot move. Just below the
// true limit the oscillation stays bounded; just above, Verlet amplifies it every step.
TEST(LinearCollision, CriticalTimeStepEstimateAndVerletLimit) {
  const double r = 1e-4, k = 1e5, density = 2650.0;
  const double m = density * 4.0 / 3.0 * M_PI * r * r * r;
  const LinearParams law{k, 0.0, 0.0, 0.0};
  {
    Particles p;
    p.add({-r + 1e-7, 0.0, 0.0}, r, density);
    p.add({r - 1e-7, 0.0, 0.0}, r, density);
    LinearEngine e(std::move(p), cube_box(-1e-2, 1e-2), law, law, settings(1e-9, 0.5 * r));
    EXPECT_NEAR(e.critical_time_step(), std::sqrt(2.0 * m / k), 1e-12 * std::sqrt(2.0 * m / k));
  }
  auto squeezed = [&](double dt) {
    Particles p;
    p.add({0.0, 0.0, 0.0}, r, density);
    p.velocity[0].x = 1e-3;  // small kick: amplitude 1e-3 / omega ~ 0.5 nm << 1 um precompression
    Box box = cube_box(-1e-2, 1e-2);
    box.lo[0] = -r + 1e-6;
    box.hi[0] = r - 1e-6;
    return LinearEngine(std::move(p), box, law, law, settings(dt, 0.5 * r));
  };
  const double limit = std::sqrt(2.0 * m / k);
  EXPECT_NEAR(squeezed(1e-9).critical_time_step(), limit / std::sqrt(2.0), 1e-12 * limit);
  auto largest_speed = [&](double dt) {
    LinearEngine e = squeezed(dt);
    double v = 0.0;
    for (int s = 0; s < 400; ++s) {
      e.step();
      v = std::max(v, std::abs(e.particles().velocity[0].x));
    }
    return v;
  };
  // Below the limit the speed stays near the kick (Verlet's modified energy is bounded).
  EXPECT_LT(largest_speed(0.95 * limit), 5e-3);
  // Above it the amplification per step is > 1: after 400 steps the speed has grown by orders.
  EXPECT_GT(largest_speed(1.05 * limit), 1.0);
}

}  // namespace
}  // namespace dem::test
