// Wall stress and the Love-Weber average stress.
// (1) A wall's stress is the sum of the normal contact forces on it divided by its current
//     area; with no damping and no motion each force is k_n * overlap, recomputed here from
//     the positions alone.
// (2) In equilibrium (zero net force on every sphere) the Love-Weber sum
//     sigma = (1/V) sum_p sum_c (x_p - x_c) (x) f_c reduces to the wall contacts only
//     (internal contributions cancel pairwise), and for axis a that is F_a L_a / V = F_a / A_a:
//     the average stress equals the wall stress. A settled sample must show it. All nine
//     components must equal the boundary sum -(1/V) sum_walls x_c (x) f_c (off-diagonal terms
//     are the first moments of the wall forces: not zero in a small sample, but equal).
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"

namespace dem::test {
namespace {

TEST(WallStress, EqualsSummedContactForcesOverArea) {
  const double r_min = 8e-5, r_max = 1.2e-4, k = 2e5;
  Particles p = lattice_particles(5, r_min, r_max, 0.98, 0.0, 3);
  const double side = 5 * 2.0 * r_max * 0.98;
  LinearParams law{k, k / 2.5, 0.0, 0.3};
  // Walls pushed in by 30 % of r_min so that many spheres touch them.
  Box box = cube_box(0.3 * r_min, side - 0.3 * r_min);
  box.hi[2] -= 0.1 * r_min;  // unequal sides: the areas differ by axis
  LinearEngine e(std::move(p), box, law, law, settings(1e-8, 0.3 * r_min));
  const auto& q = e.particles();
  for (int w = 0; w < 6; ++w) {
    const int axis = w / 2;
    double force = 0.0;
    int touching = 0;
    for (std::size_t a = 0; a < q.size(); ++a) {
      const double gap =
          w % 2 == 0 ? q.position[a][axis] - e.box().lo[axis] : e.box().hi[axis] - q.position[a][axis];
      const double overlap = q.radius[a] - gap;
      if (overlap > 0.0) {
        force += k * overlap;
        ++touching;
      }
    }
    ASSERT_GT(touching, 5) << "wall " << w;
    const double area = e.box().area(axis);
    EXPECT_NEAR(e.wall_stress(w), force / area, 1e-12 * force / area) << "wall " << w;
  }
}

TEST(LoveWeberStress, AgreesWithWallStressesInSettledSample) {
  const double r_min = 8e-5, r_max = 1.2e-4, k = 2e5, target = 2e6;
  Particles p = lattice_particles(6, r_min, r_max, 1.05, 0.0, 11);
  const double side = 6 * 2.0 * r_max * 1.05;
  const double m_min = p.mass[0] * std::pow(r_min / p.radius[0], 3);
  LinearParams pp{k, k / 2.5, 0.0, 0.3};
  LinearParams pw{k, 0.0, 0.0, 0.0};
  Box box = cube_box(0.0, side);
  box.hi[2] = 1.2 * side;
  LinearEngine e(std::move(p), box, pp, pw, settings(0.2 * std::sqrt(m_min / k), 0.3 * r_min, 1, 0.7));
  for (int axis = 0; axis < 3; ++axis) {
    AxisControl c;
    c.mode = WallControl::stress;
    c.target_stress = target;
    c.servo_relaxation = 0.2;
    c.max_velocity = 0.5;
    e.set_axis_control(axis, c);
  }
  for (int s = 0; s < 400 && !(s > 20 && e.unbalanced_force_ratio() < 1e-5); ++s) e.run(500);
  ASSERT_LT(e.unbalanced_force_ratio(), 1e-4);
  const Eigen::Matrix3d sigma = e.love_weber_stress();
  for (int axis = 0; axis < 3; ++axis) {
    const double wall = 0.5 * (e.wall_stress(2 * axis) + e.wall_stress(2 * axis + 1));
    // The servo has brought each wall to the target,
    EXPECT_NEAR(wall, target, 0.01 * target) << "axis " << axis;
    // and the average stress equals it to the residual imbalance (ratio < 1e-4): 0.5 %.
    EXPECT_NEAR(sigma(axis, axis), wall, 5e-3 * wall) << "axis " << axis;
  }
  Eigen::Matrix3d boundary = Eigen::Matrix3d::Zero();
  const auto& q = e.particles();
  for (int w = 0; w < 6; ++w)
    for (const auto& c : e.wall_contacts(w)) {
      Vec3 xc = q.position[c.i];
      xc[w / 2] = w % 2 == 0 ? e.box().lo[w / 2] : e.box().hi[w / 2];
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) boundary(a, b) -= xc[a] * c.force[b];
    }
  boundary /= e.box().volume();
  boundary = 0.5 * (boundary + boundary.transpose()).eval();
  double largest_shear = 0.0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      EXPECT_NEAR(sigma(a, b), boundary(a, b), 5e-3 * target) << a << "," << b;
      if (a != b) largest_shear = std::max(largest_shear, std::abs(boundary(a, b)));
    }
  EXPECT_GT(largest_shear, 1e-2 * target);  // the identity is checked on non-trivial values
}

}  // namespace
}  // namespace dem::test
