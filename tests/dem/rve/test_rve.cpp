// The RVE's quasi-static control and its failure reports, on a small sample (~100 grains of the
// 26.4 % porosity group, Table 1 parameters of Mehranpour et al. 2021):
// - an equilibrium the RVE reports meets the stated criteria (stress within tolerance, unbalanced
//   force ratio below threshold);
// - a fixed time step above the critical one is reported (unstable_time_step), never NaN;
// - loading too fast is flagged (not_quasi_static) once the sample carries load;
// - grain failure removes the grain and its contacts only after two critical cracks; porosity and
//   stresses follow the removal.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "dem/rve/protocol.hpp"
#include "dem/rve/rve.hpp"
#include "small_case.hpp"

namespace dem::rve {
namespace {

TargetStage hydrostatic(double p) {
  TargetStage t;
  for (auto& a : t.axis) a = {AxisTarget::Kind::stress, p};
  return t;
}

TEST(RveControl, EquilibriumMeetsTheStatedCriteria) {
  RunCase rc = small_case(3, 1.0);
  Rve rve(rc);
  ASSERT_EQ(rve.drive(hydrostatic(10e6), "to 10 MPa"), Status::ok);
  const RveState s = rve.state();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.stress[k], 10e6, rc.numerics.equilibrium_stress_tolerance * 10e6);
  EXPECT_LT(s.unbalanced_force_ratio, rc.numerics.equilibrium_unbalanced_ratio);
  EXPECT_GT(s.volumetric_strain, 0.0);  // it compacted
  EXPECT_LT(s.inertial_number, rc.numerics.max_inertial_number);
}

TEST(RveControl, TimeStepAboveCriticalIsReported) {
  RunCase rc = small_case(3, 1.0);
  // Critical step for these grains with density scaling 100 is ~1e-7 s: 1e-5 s is far above.
  rc.numerics.time_step = 1e-5;
  Rve rve(rc);
  const Status st = rve.drive(hydrostatic(10e6), "to 10 MPa");
  EXPECT_EQ(st, Status::unstable_time_step);
  const RveState s = rve.state();
  EXPECT_TRUE(std::isfinite(s.mean_stress));
  EXPECT_TRUE(std::isfinite(s.strain[2]));
}

TEST(RveControl, LoadingTooFastIsFlagged) {
  RunCase rc = small_case(3, 1.0);
  rc.numerics.strain_rate = 200.0;  // fixed 200 /s: I ~ 5e-3 at 20 MPa, above 1e-3
  rc.numerics.auto_rate = false;
  Rve rve(rc);
  EXPECT_EQ(rve.drive(hydrostatic(20e6), "to 20 MPa"), Status::not_quasi_static);
  RunCase slow = small_case(3, 1.0);
  Rve ok(slow);
  EXPECT_EQ(ok.drive(hydrostatic(20e6), "to 20 MPa"), Status::ok);
}

TEST(RveFailure, GrainsFailWithTwoCriticalCracksAndAreRemoved) {
  RunCase rc = small_case(3, 1.0);
  // A toughness 20x lower than Table 1's makes failure happen at a few MPa:
  // F_c = K_IC sqrt(r^3 / kappa) ~ 0.05 MPa m^0.5 * sqrt((1e-4 m)^3 / 0.12) = 0.14 N.
  rc.particle_law.K_IC = 0.05e6;
  rc.numerics.breakdown_removed_fraction = 0.5;
  Rve rve(rc);
  const double porosity0 = rve.state().porosity;
  rve.drive(hydrostatic(20e6), "to 20 MPa");
  const auto& failed = rve.failed_grains();
  ASSERT_GT(failed.size(), 0u);
  const RveState s = rve.state();
  EXPECT_EQ(s.grains, rve.initial_grains() - static_cast<std::int64_t>(failed.size()));
  // Each failed grain had two distinct critical crack directions, unit vectors.
  for (const auto& f : failed) {
    EXPECT_NEAR(norm(f.crack_a), 1.0, 1e-12);
    EXPECT_NEAR(norm(f.crack_b), 1.0, 1e-12);
    EXPECT_LT(dot(f.crack_a, f.crack_b), 1.0 - 1e-9);
  }
  // No remaining grain is a failed one, and no contact refers to a removed grain.
  const auto& p = rve.engine().particles();
  for (std::size_t a = 0; a < p.size(); ++a)
    for (const auto& f : failed) ASSERT_NE(p.id[a], f.id);
  for (const auto& c : rve.engine().contacts()) {
    ASSERT_LT(static_cast<std::size_t>(c.i), p.size());
    ASSERT_LT(static_cast<std::size_t>(c.j), p.size());
  }
  // Porosity follows the removal: 1 - V_grains / V_box with the remaining grains.
  EXPECT_NEAR(s.porosity, 1.0 - p.total_volume() / rve.engine().box().volume(), 1e-12);
  EXPECT_GT(s.porosity, porosity0 - 0.2);  // and is still a porosity
}

TEST(RveFailure, NoFailureWithInfiniteToughness) {
  RunCase rc = small_case(3, 1.0);
  rc.particle_law.K_IC = INFINITY;
  Rve rve(rc);
  ASSERT_EQ(rve.drive(hydrostatic(20e6), "to 20 MPa"), Status::ok);
  EXPECT_EQ(rve.failed_grains().size(), 0u);
  EXPECT_EQ(rve.state().grains, rve.initial_grains());
}

TEST(RveFailure, PervasiveFailureStopsWithBreakdown) {
  RunCase rc = small_case(3, 1.0);
  rc.particle_law.K_IC = 0.02e6;  // grains fail at ~0.05 N: the sample cannot carry 20 MPa
  rc.numerics.breakdown_removed_fraction = 0.05;
  Rve rve(rc);
  EXPECT_EQ(rve.drive(hydrostatic(20e6), "to 20 MPa"), Status::breakdown);
}

}  // namespace
}  // namespace dem::rve

namespace dem::rve {
namespace {

// Hydrostatic load-unload: with the clay film off (T_c = 0) and no failure the SSCM normal law is
// elastic (a force that depends on the overlap alone) and friction does not slip under isotropic
// load (paper, section 4.1.1), so unloading returns the strain it took: the permanent volumetric
// strain is zero to the equilibrium tolerance. With the clay film on, the film's compaction is
// locked on unloading (eq. 5): a permanent strain remains, a sizeable fraction of the total.
double permanent_strain(bool clay) {
  RunCase rc = small_case(3, 1.0);
  if (!clay) rc.particle_law.T_c = 0.0;
  rc.particle_law.K_IC = INFINITY;
  rc.numerics.equilibrium_unbalanced_ratio = 2e-4;
  Rve rve(rc);
  EXPECT_EQ(rve.drive(hydrostatic(2e6), "start"), Status::ok);
  const double start = rve.state().volumetric_strain;
  EXPECT_EQ(rve.drive(hydrostatic(20e6), "load"), Status::ok);
  const double loaded = rve.state().volumetric_strain - start;
  EXPECT_EQ(rve.drive(hydrostatic(2e6), "unload"), Status::ok);
  const double permanent = rve.state().volumetric_strain - start;
  EXPECT_GT(loaded, 0.0);
  std::printf("clay %d: loaded %.3e permanent %.3e\n", clay, loaded, permanent);
  return permanent / loaded;
}

TEST(RveSscm, ElasticHydrostaticCycleIsReversible) {
  // 1 % stress tolerance at 2 MPa on a stiffness of ~20 MPa per 1e-3 strain: 5 % of the strain
  // taken between 2 and 20 MPa bounds what the tolerance alone leaves.
  EXPECT_NEAR(permanent_strain(false), 0.0, 0.05);
}

TEST(RveSscm, ClayFilmLeavesPermanentStrain) {
  EXPECT_GT(permanent_strain(true), 0.2);
}

}  // namespace
}  // namespace dem::rve
