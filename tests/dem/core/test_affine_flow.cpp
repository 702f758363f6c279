// The affine background flow (EngineSettings::affine_flow): every sphere also moves
// with the homogeneous strain of the walls, x -> lo' + (x - lo) (hi' - lo') / (hi - lo) per axis.
// - spheres without contacts follow that map exactly, for any number of steps, and keep zero
//   (fluctuation) velocity; without the flow they stay where they are;
// - a lattice of touching spheres strains as a whole from the first step: a pair at the centre,
//   which no disturbance from the walls has reached yet, carries the force of the affine overlap,
//   where without the flow it carries none;
// - the contacts see the flow's relative motion: a touching pair at 45 degrees to the strain
//   axis builds the shear force -k_t (tangential part of the affine change of x_i - x_j), and a
//   sphere pressed on a wall that the flow carries along it builds -k_t dx in the wall contact;
//   the SSCM law's two-lane block path (its own relative-velocity code) builds a shear force
//   against the flow's tangential motion too.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "dem/contact/sscm.hpp"
#include "helpers.hpp"

namespace dem::test {
namespace {

const LinearParams kLaw{1e5, 4e4, 0.0, 10.0};  // mu = 10: the shear spring does not slip

LinearEngine engine(Particles p, const Box& box, bool affine, double dt = 1e-8) {
  EngineSettings s = settings(dt, 2e-5);
  s.affine_flow = affine;
  return LinearEngine(std::move(p), box, kLaw, kLaw, s);
}

void drive_walls(LinearEngine& e, const Vec3& inward_speed) {
  for (int k = 0; k < 3; ++k) {
    AxisControl c;
    c.mode = WallControl::velocity;
    c.inward_velocity = inward_speed[k];
    e.set_axis_control(k, c);
  }
}

TEST(AffineFlow, FreeSpheresFollowTheWallsMapExactly) {
  const Box box = cube_box(0.0, 1e-2);
  const std::vector<Vec3> x0 = {{2e-3, 3e-3, 4e-3}, {7e-3, 5e-3, 1.5e-3}, {4.5e-3, 8e-3, 6e-3}};
  const Vec3 speed{0.01, -0.005, 0.02};  // m/s inward per wall: compress x and z, extend y
  const int n = 500;
  for (const bool affine : {true, false}) {
    Particles p;
    for (const Vec3& x : x0) p.add(x, 1e-4, 2650.0);
    LinearEngine e = engine(std::move(p), box, affine, 1e-6);
    drive_walls(e, speed);
    e.run(n);
    const Box& b = e.box();
    for (std::size_t a = 0; a < e.particles().size(); ++a) {
      const Vec3& x = e.particles().position[a];
      // The engine sorts its spheres: find the start position by the unmoved or mapped value.
      for (int k = 0; k < 3; ++k) {
        bool found = false;
        for (const Vec3& s : x0) {
          const double expected =
              affine ? b.lo[k] + (s[k] - box.lo[k]) * (b.hi[k] - b.lo[k]) / (box.hi[k] - box.lo[k]) : s[k];
          if (std::abs(x[k] - expected) < 1e-15) found = true;
        }
        EXPECT_TRUE(found) << (affine ? "affine" : "plain") << " sphere " << a << " axis " << k << " at "
                           << x[k];
      }
      EXPECT_EQ(norm2(e.particles().velocity[a]), 0.0);
    }
    // The walls moved as commanded either way.
    EXPECT_NEAR(b.lo[0], n * 1e-6 * speed[0], 1e-15);
    EXPECT_NEAR(b.hi[1], 1e-2 + n * 1e-6 * 0.005, 1e-15);
  }
}

TEST(AffineFlow, ALatticeStrainsAsAWholeFromTheFirstStep) {
  const int per_side = 9;
  const double r = 1e-4, side = 2.0 * r * per_side, v = 1e-3, dt = 1e-8;
  const int n = 2;  // a disturbance from the walls travels one layer per step: the centre is 4 away
  for (const bool affine : {true, false}) {
    Particles p;
    for (int i = 0; i < per_side; ++i)
      for (int j = 0; j < per_side; ++j)
        for (int k = 0; k < per_side; ++k)
          p.add({(2 * i + 1) * r, (2 * j + 1) * r, (2 * k + 1) * r}, r, 2650.0);
    LinearEngine e = engine(std::move(p), cube_box(0.0, side), affine, dt);
    drive_walls(e, {0.0, 0.0, v});
    e.run(n);
    const double strain = 2.0 * v * n * dt / side;  // (L - L') / L
    const double overlap = 2.0 * r * strain;        // of a z-neighbour pair, 2r apart before
    // The pair of the two centre spheres (4, 4, 4) and (4, 4, 5) in lattice units.
    const Particles& q = e.particles();
    bool seen = false;
    for (const auto& c : e.contacts()) {
      const Vec3 mid = 0.5 * (q.position[c.i] + q.position[c.j]);
      const Vec3 d = q.position[c.i] - q.position[c.j];
      if (std::abs(mid.x - 9 * r) > 0.5 * r || std::abs(mid.y - 9 * r) > 0.5 * r ||
          std::abs(mid.z - 10 * r) > 0.5 * r || std::abs(d.z) < r)
        continue;
      seen = true;
      if (affine) {
        EXPECT_NEAR(norm(c.force), kLaw.normal_stiffness * overlap, 1e-6 * kLaw.normal_stiffness * overlap);
      } else {  // only the round-off overlap of the lattice positions (about 1e-20 m)
        EXPECT_LT(norm(c.force), 1e-6 * kLaw.normal_stiffness * overlap);
      }
    }
    EXPECT_TRUE(seen) << "the centre pair is in the contact list";
  }
}

TEST(AffineFlow, TheShearSpringTakesTheFlowsTangentialMotion) {
  const double r = 1e-4, v = 0.05, dt = 1e-8, side = 1e-2;
  const int n = 200;
  const Vec3 x1{5e-3, 5e-3, 5e-3};
  const Vec3 x2 =
      x1 + Vec3{2.0 * r / std::sqrt(2.0), 0.0, 2.0 * r / std::sqrt(2.0)};  // touching at 45 degrees
  for (const bool affine : {true, false}) {
    Particles p;
    p.add(x1, r, 2.65e12);  // so heavy that the contact force moves neither sphere in n steps
    p.add(x2, r, 2.65e12);
    LinearEngine e = engine(std::move(p), cube_box(0.0, side), affine, dt);
    drive_walls(e, {0.0, 0.0, v});
    e.run(n);
    ASSERT_EQ(e.contacts().size(), 1u);
    const auto& c = e.contacts().front();
    if (!affine) {
      EXPECT_EQ(norm(c.force), 0.0);
      continue;
    }
    // The flow's change of d = x_i - x_j (the contact's own order; its force acts on i): the z
    // part scaled by L' / L. The spring force on i opposes i's tangential motion relative to j,
    // F_t = -k_t (change)_t; the normal force pushes i away from j, k_n times the overlap gained.
    const double scale = (side - 2.0 * v * n * dt) / side;
    const Particles& q = e.particles();
    const Vec3 d_now = q.position[c.i] - q.position[c.j];
    const Vec3 d0{d_now.x, d_now.y, d_now.z / scale};
    const Vec3 change = d_now - d0;
    const Vec3 normal = (1.0 / norm(d0)) * d0;
    const Vec3 tangential = change - dot(change, normal) * normal;
    const Vec3 expected_shear = -kLaw.tangential_stiffness * tangential;
    const Vec3 expected_normal =
        (-kLaw.normal_stiffness * dot(change, normal)) * normal;  // change . n < 0: approach
    ASSERT_LT(dot(change, normal), 0.0);
    const Vec3 normal_force = dot(c.force, normal) * normal;
    EXPECT_LT(norm(c.force - normal_force - expected_shear), 2e-3 * norm(expected_shear));
    EXPECT_LT(norm(normal_force - expected_normal), 2e-3 * norm(expected_normal));
  }
}

// A sphere pressed against the z-lo wall while the x walls close: the flow carries it along +x
// (it sits in the lower quarter of x), the wall does not move in x, so the wall contact's shear
// spring must take the flow's x displacement, F_x = -k_t dx, with the wall's friction. Without
// the flow the sphere stays where it is and the spring takes nothing.
TEST(AffineFlow, AWallContactTakesTheFlowAlongTheWall) {
  const double r = 1e-4, side = 1e-2, v = 0.05, dt = 1e-8, indent = 1e-8;
  const int n = 200;
  const Vec3 x0{0.25 * side, 0.5 * side, r - indent};  // pressed 10 nm into the z-lo wall
  for (const bool affine : {true, false}) {
    Particles p;
    p.add(x0, r, 2.65e12);
    LinearEngine e = engine(std::move(p), cube_box(0.0, side), affine, dt);
    drive_walls(e, {v, 0.0, 0.0});
    e.run(n);
    ASSERT_EQ(e.touching_wall_contacts(), 1);
    const Vec3& x = e.particles().position[0];
    const double dx = x.x - x0.x;
    const Vec3 f = e.particles().force[0];
    if (!affine) {
      EXPECT_EQ(dx, 0.0);
      EXPECT_EQ(f.x, 0.0);
      continue;
    }
    const double lo = n * dt * v, expected_x = lo + (x0.x - 0.0) * (side - 2.0 * lo) / side;
    EXPECT_NEAR(x.x, expected_x, 1e-15);
    ASSERT_GT(dx, 0.0);
    EXPECT_NEAR(f.x, -kLaw.tangential_stiffness * dx, 2e-3 * kLaw.tangential_stiffness * dx);
    EXPECT_NEAR(f.z, kLaw.normal_stiffness * indent, 1e-6 * kLaw.normal_stiffness * indent);
  }
}

// The SSCM pair path (Engine's block evaluation, not the generic one the linear law takes): two
// heavy Table 1 grains touching at 45 degrees in x-z, the z walls closing. With the flow the pair
// compacts its clay film and its shear spring pulls i back against the flow's tangential change
// of x_i - x_j (at most mu F_n); without it nothing moves and no force builds.
TEST(AffineFlow, TheSscmBlockPathTakesTheFlowsTangentialMotion) {
  const double r = 1e-4, v = 0.05, dt = 1e-9, side = 1e-2;
  const int n = 400;
  SscmParams law = SscmParams::from_paper_units({});  // Table 1, 21.5 % row
  law.K_IC = std::numeric_limits<double>::infinity();
  const Vec3 x1{5e-3, 5e-3, 5e-3};
  const Vec3 x2 = x1 + Vec3{2.0 * r / std::sqrt(2.0), 0.0, 2.0 * r / std::sqrt(2.0)};
  for (const bool affine : {true, false}) {
    Particles p;
    p.add(x1, r, 2.65e12);
    p.add(x2, r, 2.65e12);
    EngineSettings es = settings(dt, 6e-6);
    es.history_retention = 5.2e-6;
    es.affine_flow = affine;
    Engine<SscmLaw> e(std::move(p), cube_box(0.0, side), law, law, es);
    AxisControl c;
    c.mode = WallControl::velocity;
    c.inward_velocity = v;
    e.set_axis_control(2, c);
    e.run(n);
    ASSERT_EQ(e.contacts().size(), 1u);
    const auto& k = e.contacts().front();
    const Particles& q = e.particles();
    const Vec3 d_now = q.position[k.i] - q.position[k.j];
    const Vec3 normal = (1.0 / norm(d_now)) * d_now;
    const Vec3 shear = k.force - dot(k.force, normal) * normal;
    if (!affine) {
      EXPECT_EQ(norm(k.force), 0.0);
      continue;
    }
    const double scale = (side - 2.0 * v * n * dt) / side;
    const Vec3 change = d_now - Vec3{d_now.x, d_now.y, d_now.z / scale};
    const Vec3 tangential = change - dot(change, normal) * normal;
    ASSERT_GT(dot(k.force, normal), 0.0);  // compressed: pushes i away from j
    ASSERT_GT(norm(shear), 0.0);
    EXPECT_LT(dot(shear, tangential), -0.999 * norm(shear) * norm(tangential));  // antiparallel
    EXPECT_LE(norm(shear), law.mu * dot(k.force, normal) * (1.0 + 1e-12));
  }
}

}  // namespace
}  // namespace dem::test
