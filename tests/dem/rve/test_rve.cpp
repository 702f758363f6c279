// The RVE's quasi-static control and its failure reports, on a small sample (~100 grains of the
// 26.4 % porosity group, Table 1 parameters of Mehranpour et al. 2021):
// - an equilibrium the RVE reports meets the stated criteria (stress within tolerance, unbalanced
//   force ratio below threshold);
// - a fixed time step above the critical one is reported (unstable_time_step), never NaN;
// - loading too fast is flagged (not_quasi_static) once the sample carries load;
// - grain failure removes the grain and its contacts only after two critical cracks; porosity and
//   stresses follow the removal;
// - with hold_after_removal the axial walls stand still after a removal until equilibrium;
// - with wall_ramp_steps a strain-controlled wall starts from rest, changes speed by no more than
//   its ramp's acceleration allows, and comes to rest on its target (without: full speed at once);
// - with mass_scaling_max = c the grains with the shortest critical steps move with masses scaled
//   by at most c, and the time step is sqrt(c) longer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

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

TEST(RveControl, MassScalingLengthensTheTimeStepBySqrtOfItsCap) {
  const auto consolidate = [](double cap) {
    RunCase rc = small_case(3, 1.0);
    rc.numerics.mass_scaling_max = cap;
    auto rve = std::make_unique<Rve>(rc);
    EXPECT_EQ(rve->drive(hydrostatic(10e6), "to 10 MPa"), Status::ok);
    return rve;
  };
  const auto plain = consolidate(1.0), scaled = consolidate(2.0);
  EXPECT_EQ(plain->mass_scaled_grains(), 0);
  const std::vector<double>& s = scaled->engine().particles().mass_scale;
  EXPECT_GT(scaled->mass_scaled_grains(), 0);
  EXPECT_LT(scaled->mass_scaled_grains(), static_cast<std::int64_t>(s.size()));  // the shortest steps only
  for (double x : s) {
    EXPECT_GE(x, 1.0);
    EXPECT_LE(x, 2.0);
  }
  // The same stress state, so nearly the same contact stiffnesses: the time step is sqrt(2) longer
  // up to the difference of the two states (measured 1.41), and fewer steps reach it.
  const double ratio = scaled->state().time_step / plain->state().time_step;
  std::printf("time step ratio %.4f, steps %lld / %lld, scaled grains %lld of %zu\n", ratio,
              static_cast<long long>(scaled->state().steps), static_cast<long long>(plain->state().steps),
              static_cast<long long>(scaled->mass_scaled_grains()), s.size());
  EXPECT_NEAR(ratio, std::sqrt(2.0), 0.01 * std::sqrt(2.0));  // 1 % of the ratio, 3 % of the 41 % it resolves
  EXPECT_LT(scaled->state().steps, plain->state().steps);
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

TEST(RveSscm, ClayFilmLeavesPermanentStrain) { EXPECT_GT(permanent_strain(true), 0.2); }

}  // namespace
}  // namespace dem::rve

namespace dem::rve {
namespace {

// Quasi-static removal (numerics.hold_after_removal): after a control check at which
// grains were removed, the axial (strain-controlled) walls must not move again until the state
// is an equilibrium: unbalanced-force ratio below its threshold and each stress-servoed axis
// within the stress tolerance of its target. The test watches every control check from outside
// (the stop callback sees each measured state) and counts the loading moves made while a removal
// was still unbalanced. With the hold there must be none; without it (the control run, same
// sample and load) there are some, so the observation can tell the two apart.
struct RemovalWatch {
  int removals = 0;              // control checks at which grains were removed
  int moves_before_balance = 0;  // axial moves while a removal had not yet been balanced
};

RemovalWatch watch_removals(bool hold) {
  RunCase rc = small_case(3, 1.0);
  rc.particle_law.K_IC = 0.1e6;  // grains fail under a few MPa of differential stress
  rc.numerics.breakdown_removed_fraction = 0.5;
  rc.numerics.hold_after_removal = hold;
  rc.numerics.max_steps_per_stage = 400000;  // the slow axial load at 3 MPa needs ~200,000 steps
  Rve rve(rc);
  const double confining = 3e6;
  EXPECT_EQ(rve.drive(hydrostatic(confining), "consolidate"), Status::ok);
  const std::int64_t removed_in_consolidation = rve.state().broken_grains;
  TargetStage load;
  load.axis[0] = load.axis[1] = {AxisTarget::Kind::stress, confining};
  load.axis[2] = {AxisTarget::Kind::strain, rve.state().strain[2] + 0.008};
  RemovalWatch w;
  RveState previous = rve.state();
  bool unbalanced_removal = false;
  auto balanced = [&](const RveState& s) {
    if (!(s.unbalanced_force_ratio < rc.numerics.equilibrium_unbalanced_ratio)) return false;
    for (int k = 0; k < 2; ++k)
      if (std::abs(s.stress[k] - confining) > rc.numerics.equilibrium_stress_tolerance * confining)
        return false;
    return true;
  };
  const Status status = rve.drive(load, "axial loading", [&](const RveState& s) {
    // The axial walls stand still exactly (zero velocity): any change of eps_z is a move.
    if (unbalanced_removal && s.strain[2] != previous.strain[2]) ++w.moves_before_balance;
    if (s.broken_grains > previous.broken_grains) ++w.removals, unbalanced_removal = true;
    if (unbalanced_removal && balanced(s)) unbalanced_removal = false;
    previous = s;
    return false;
  });
  EXPECT_EQ(status, Status::ok);
  EXPECT_GT(rve.state().broken_grains, removed_in_consolidation);
  // A removal during a hold prolongs that hold: at most one hold per removal check.
  if (hold) {
    EXPECT_GE(rve.removal_holds(), 1);
    EXPECT_LE(rve.removal_holds(), w.removals);
  } else {
    EXPECT_EQ(rve.removal_holds(), 0);
  }
  std::printf("hold %d: %d removal checks, %d moves before balance, %lld hold steps\n", hold, w.removals,
              w.moves_before_balance, static_cast<long long>(rve.removal_hold_steps()));
  return w;
}

TEST(RveFailure, HoldAfterRemovalReachesEquilibriumBetweenRemovals) {
  const RemovalWatch held = watch_removals(true);
  EXPECT_GE(held.removals, 2);
  EXPECT_EQ(held.moves_before_balance, 0);
  const RemovalWatch free = watch_removals(false);
  EXPECT_GE(free.removals, 2);
  EXPECT_GT(free.moves_before_balance, 0);  // the observation can fail
}

// Every equilibrium's stress error is kept: after one hydrostatic stage it is the largest
// |sigma_k - p| of the final state exactly, and within the stated tolerance.
TEST(RveControl, LargestStressErrorIsThatOfTheEquilibria) {
  RunCase rc = small_case(3, 1.0);
  Rve rve(rc);
  ASSERT_EQ(rve.drive(hydrostatic(10e6), "to 10 MPa"), Status::ok);
  const RveState s = rve.state();
  double largest = 0.0;
  for (int k = 0; k < 3; ++k) largest = std::max(largest, std::abs(s.stress[k] - 10e6));
  EXPECT_NEAR(rve.largest_stress_error(), largest, 1e-9 * largest);
  EXPECT_NEAR(rve.largest_relative_stress_error(), largest / 10e6, 1e-12);
  EXPECT_LE(rve.largest_stress_error(), rc.numerics.equilibrium_stress_tolerance * 10e6);
  EXPECT_GT(rve.largest_stress_error(), 0.0);  // a servo never lands exactly
}

// Grains holding one critical crack: recounted from the contacts now closed (a contact whose
// crack in its indented grain has reached that grain's radius, eq. 6). A grain present has at
// most one such record (two fail it); records of contacts that have since opened stay in the
// count, so the count is at least the recount. Infinite toughness: none.
TEST(RveFailure, GrainsWithOneCriticalCrackAreCounted) {
  RunCase rc = small_case(3, 1.0);
  rc.particle_law.K_IC = 0.05e6;
  rc.numerics.breakdown_removed_fraction = 0.5;
  Rve rve(rc);
  rve.drive(hydrostatic(10e6), "to 10 MPa");
  const auto& e = rve.engine();
  std::vector<int> critical(e.particles().size(), 0);
  for (const auto& c : e.contacts()) {
    if (!c.closed) continue;
    const std::int32_t grain = c.history.i_is_indented ? c.i : c.j;
    if (SscmLaw::crack_is_critical(rc.particle_law, c.history, e.particles().radius[grain]))
      ++critical[grain];
  }
  const auto recount = std::count(critical.begin(), critical.end(), 1);
  EXPECT_EQ(std::count_if(critical.begin(), critical.end(), [](int n) { return n > 1; }), 0);
  EXPECT_GT(recount, 0);
  EXPECT_GE(rve.grains_with_one_critical_crack(), recount);
  EXPECT_LE(rve.grains_with_one_critical_crack(), rve.state().grains);

  RunCase tough = small_case(3, 1.0);
  tough.particle_law.K_IC = INFINITY;
  Rve unbreakable(tough);
  ASSERT_EQ(unbreakable.drive(hydrostatic(10e6), "to 10 MPa"), Status::ok);
  EXPECT_EQ(unbreakable.grains_with_one_critical_crack(), 0);
}

// The wall speeds of a strain stage of +2e-4 on z (x, y fixed) from a hydrostatic 10 MPa state,
// sampled at every control check, with the wall's speed cap and time step at each.
struct WallSamples {
  std::vector<double> v, cap, dt;
  double final_strain = 0.0, target = 0.0;
};

WallSamples strain_stage_speeds(std::int64_t ramp_steps) {
  RunCase rc = small_case(3, 1.0);
  rc.numerics.wall_ramp_steps = ramp_steps;
  Rve rve(rc);
  EXPECT_EQ(rve.drive(hydrostatic(10e6), "to 10 MPa"), Status::ok);
  WallSamples w;
  const RveState s0 = rve.state();
  w.target = s0.strain[2] + 2e-4;
  TargetStage t;
  t.axis[0] = {AxisTarget::Kind::strain, s0.strain[0]};
  t.axis[1] = {AxisTarget::Kind::strain, s0.strain[1]};
  t.axis[2] = {AxisTarget::Kind::strain, w.target};
  const auto& e = rve.engine();
  EXPECT_EQ(rve.drive(t, "strain step",
                      [&](const RveState&) {
                        w.v.push_back(e.wall_velocity(4));
                        w.cap.push_back(e.axis_control(2).max_velocity);
                        w.dt.push_back(e.time_step());
                        return false;
                      }),
            Status::ok);
  w.final_strain = rve.state().strain[2];
  return w;
}

TEST(RveControl, WallRampStartsFromRestAndLandsOnTheTarget) {
  const std::int64_t n = 400;
  const WallSamples ramp = strain_stage_speeds(n);
  ASSERT_GT(ramp.v.size(), 20u);
  EXPECT_NEAR(ramp.final_strain, ramp.target, 1e-12);
  // The speed set at the first control check (after the first block of failure_check_every = 10
  // steps, which ran at a dt = cap/n): a t = 11 dt a, 11/n of the cap, where a wall without a
  // ramp runs at the cap.
  EXPECT_LE(std::abs(ramp.v[0]), 1.01 * 11.0 * ramp.cap[0] / static_cast<double>(n));
  EXPECT_GT(std::abs(ramp.v[0]), 0.0);
  const WallSamples abrupt = strain_stage_speeds(0);
  EXPECT_NEAR(std::abs(abrupt.v[0]), abrupt.cap[0], 1e-9 * abrupt.cap[0]);
  EXPECT_NEAR(abrupt.final_strain, abrupt.target, 1e-12);
  // Between two checks (k steps of dt apart, k <= 10) the speed changes by at most the ramp's
  // acceleration cap/(n dt) times k dt, plus the change of the cap itself (it follows the mean
  // stress); the wall reaches a speed near its cap and brakes to a small fraction of it.
  double peak = 0.0;
  for (std::size_t i = 1; i < ramp.v.size(); ++i) {
    const double dv = std::abs(std::abs(ramp.v[i]) - std::abs(ramp.v[i - 1]));
    const double allowed = 10.0 * std::max(ramp.cap[i], ramp.cap[i - 1]) / static_cast<double>(n) +
                           std::abs(ramp.cap[i] - ramp.cap[i - 1]);
    EXPECT_LE(dv, 1.01 * allowed) << "check " << i;
    peak = std::max(peak, std::abs(ramp.v[i]));
  }
  EXPECT_GT(peak, 0.5 * ramp.cap.back());
  // The last speed before the landing step: braking, well below the cap.
  std::size_t last_moving = ramp.v.size() - 1;
  while (last_moving > 0 && ramp.v[last_moving] == 0.0) --last_moving;
  EXPECT_LT(std::abs(ramp.v[last_moving - 1]), 0.2 * ramp.cap[last_moving - 1]);
}

}  // namespace
}  // namespace dem::rve

namespace dem::rve {
namespace {

// The landing predicate the RVE's strain steps end on (and the point's drift watch uses).
TEST(RveControl, StrainAxesOnTargetWithinTheLandingToleranceOnly) {
  TargetStage t;
  t.axis[0] = {AxisTarget::Kind::stress, 22e6};  // stress axes do not count
  t.axis[1] = {AxisTarget::Kind::strain, 0.0};
  t.axis[2] = {AxisTarget::Kind::strain, 2e-3};
  RveState s;
  s.strain = {0.5, 0.0, 2e-3};
  EXPECT_TRUE(Rve::strain_axes_on_target(t, s));
  s.strain[2] = 2e-3 + 0.5 * Rve::kLandingTolerance;
  EXPECT_TRUE(Rve::strain_axes_on_target(t, s));
  s.strain[2] = 2e-3 + 1e-9;  // a thousand times the tolerance: still moving
  EXPECT_FALSE(Rve::strain_axes_on_target(t, s));
  s.strain[2] = 2e-3;
  s.strain[1] = -3.0 * Rve::kLandingTolerance;
  EXPECT_FALSE(Rve::strain_axes_on_target(t, s));
}

}  // namespace
}  // namespace dem::rve
