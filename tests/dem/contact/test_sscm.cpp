// SSCM contact law (dem/contact/sscm.hpp, eqs. 1-6 of Mehranpour et al. 2021) driven directly with
// ContactGeometry values, no engine. Reference numbers are the worked numbers of
// dem/contact/README.md ("The SSCM law") and the hand calculations above each test: a pair of
// 100 um radius grains with the 21.5 % porosity row of Table 1 (E_g 90 GPa, R_r 0.16,
// C_el 7 -> 0.007 m, delta_c 0.55 um, k_r 2.5, gamma 0.06, T_c 5.2 um, K_IC 1 MPa sqrt(m),
// kappa 0.11, mu 0.30).
// Tolerances: closed forms evaluated by the law and by the test in a different order agree to a
// few ulps (1e-14 relative); the clay root is solved to a force balance of 1e-15 relative, so
// quantities that depend on it get 1e-12 relative; rounded figures (the README's, the hand
// calculations') get half a unit of their last printed digit.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/contact/correlations.hpp"
#include "dem/contact/sscm.hpp"

namespace dem::test {
namespace {

constexpr double kRadius = 1e-4;  // m, both grains of the worked pair
constexpr double kPi = std::numbers::pi;

// Table 1, 21.5 % row, every field named.
constexpr contact::PaperParams kTable1_215{.E_g_GPa = 90.0,
                                           .R_r = 0.16,
                                           .C_el_table = 7.0,
                                           .delta_c_um = 0.55,
                                           .k_r = 2.5,
                                           .gamma = 0.06,
                                           .T_c_um = 5.2,
                                           .K_IC_MPa_sqrt_m = 1.0,
                                           .kappa = 0.11,
                                           .mu = 0.30};

SscmParams table1_215() { return SscmParams::from_paper_units(kTable1_215); }

SscmParams elastic_only() {
  SscmParams p = table1_215();
  p.T_c = 0.0;
  return p;
}

ContactGeometry pair_geometry(double overlap, Vec3 relative_velocity = {}, double dt = 1e-8,
                              double radius_i = kRadius, double radius_j = kRadius) {
  ContactGeometry g;
  g.normal = {1.0, 0.0, 0.0};
  g.overlap = overlap;
  g.relative_velocity = relative_velocity;
  g.radius_i = radius_i;
  g.radius_j = radius_j;
  g.effective_mass = 1e-8;
  g.dt = dt;
  return g;
}

using Result = ContactResult<SscmHistory>;

// One evaluation that advances the history, as the engine does.
Result step(const SscmParams& p, double overlap, SscmHistory& h) {
  const Result r = SscmLaw::evaluate(p, pair_geometry(overlap), h);
  h = r.history;
  return r;
}

// A_ini and L of the worked pair.
const double kArea = kPi * (0.16 * kRadius) * (0.16 * kRadius);
constexpr double kLength = 2.0 * kRadius;

// ---------------------------------------------------------------------------------------------
// Eq. 1, linear branch. A_ini = pi (0.16 * 100 um)^2 = pi * 2.56e-10 = 8.0425e-10 m^2;
// k_el = 8.0425e-10 * 9e10 / 2e-4 = 3.6191e5 N/m; F(delta_c) = 3.6191e5 * 0.55e-6 = 0.19905 N.
TEST(SscmElastic, WorkedNumbersOnTheLinearBranch) {
  const SscmParams p = elastic_only();
  const double area = SscmLaw::contact_area(p, kRadius, kRadius);
  EXPECT_NEAR(area, 8.04e-10, 0.005e-10);  // dem/contact/README.md, 3 figures
  EXPECT_NEAR(area, 8.04247719318987e-10, 1e-14 * 8.04e-10);
  EXPECT_NEAR(SscmLaw::contact_length(kRadius, kRadius), 2e-4, 1e-14 * 2e-4);

  const Result at_half = SscmLaw::evaluate(p, pair_geometry(0.3e-6), SscmHistory{});
  EXPECT_NEAR(at_half.normal_stiffness, 3.6e5, 0.05e5);  // dem/contact/README.md, 2 figures
  EXPECT_NEAR(at_half.normal_stiffness, 361911.47369354416, 1e-14 * 3.6e5);
  EXPECT_NEAR(at_half.normal_force, 361911.47369354416 * 0.3e-6, 1e-14 * 0.11);

  const Result at_switch = SscmLaw::evaluate(p, pair_geometry(0.55e-6), SscmHistory{});
  EXPECT_NEAR(at_switch.normal_force, 0.20, 0.005);  // "F_n ~ 0.20 N"
  EXPECT_NEAR(at_switch.normal_force, 0.1990513105314493, 1e-14 * 0.2);
}

// Eq. 1 beyond delta_c: slope C_el E_g / L = 0.007 * 9e10 / 2e-4 = 3.15e12 N/m^2;
// 0.5 um beyond: k_el = 3.6191e5 + 3.15e12 * 0.5e-6 = 1.9369e6 N/m; the force is the exact
// integral: 3.6191e5 * 1.05e-6 + 3.15e12/2 * (0.5e-6)^2 = 0.38001 + 0.39375 = 0.77376 N.
TEST(SscmElastic, SecondBranchAndTheSwitchAtDeltaC) {
  const SscmParams p = elastic_only();
  const double dc = p.delta_c;
  const Result beyond = SscmLaw::evaluate(p, pair_geometry(dc + 0.5e-6), SscmHistory{});
  EXPECT_NEAR(beyond.normal_stiffness, 1.9e6, 0.05e6);  // the hand calculation above, 2 figures
  EXPECT_NEAR(beyond.normal_stiffness, 1936911.473693544, 1e-14 * 1.9e6);
  EXPECT_NEAR(beyond.normal_force, 0.7737570473782214, 1e-14 * 0.77);

  const double k_at = SscmLaw::elastic_stiffness(p, kArea, kLength, dc);
  const double k_beyond = SscmLaw::elastic_stiffness(p, kArea, kLength, dc + 0.5e-6);
  EXPECT_NEAR((k_beyond - k_at) / 0.5e-6, 3.15e12, 1e-9 * 3.15e12);  // difference of O(1e6) numbers

  // Continuity at delta_c: the area term starts from zero, so force and stiffness agree on both
  // sides to the change over 1e-15 m (k * 1e-15 = 4e-10 N; C_el E/L * 1e-15 = 3e-3 N/m).
  const double below = dc - 1e-15, above = dc + 1e-15;
  EXPECT_NEAR(SscmLaw::elastic_force(p, kArea, kLength, below),
              SscmLaw::elastic_force(p, kArea, kLength, above), 1e-9);
  EXPECT_NEAR(SscmLaw::elastic_stiffness(p, kArea, kLength, below),
              SscmLaw::elastic_stiffness(p, kArea, kLength, above), 1e-2);

  // The reported stiffness is the derivative of the force: F is piecewise quadratic, so a central
  // difference has no truncation error, only round-off eps F / h = 2e-16 * 0.8 / 1e-11 = 2e-5 N/m.
  for (double d : {0.3e-6, dc + 0.2e-6, dc + 0.5e-6}) {
    const double h = 1e-11;
    const double fp = SscmLaw::evaluate(p, pair_geometry(d + h), SscmHistory{}).normal_force;
    const double fm = SscmLaw::evaluate(p, pair_geometry(d - h), SscmHistory{}).normal_force;
    const double k = SscmLaw::evaluate(p, pair_geometry(d), SscmHistory{}).normal_stiffness;
    EXPECT_NEAR((fp - fm) / (2 * h), k, 1e-3);
  }
}

// Wall convention: radius_j = 0 -> A_ini = pi (R_r R1)^2, L = R1: the wall is the mirror plane of a
// grain of the same size, so on the linear branch F_wall(d) = F_pair(2 d) and k_wall = 2 k_pair.
// Unequal pair: A_ini uses the smaller radius, L the sum.
TEST(SscmElastic, WallIsHalfOfTheMirroredPairAndAreaUsesTheSmallerGrain) {
  const SscmParams p = elastic_only();
  const double d = 0.2e-6;  // 2 d = 0.4 um < delta_c: linear branch for both
  const Result wall = SscmLaw::evaluate(p, pair_geometry(d, {}, 1e-8, kRadius, 0.0), SscmHistory{});
  const Result pair = SscmLaw::evaluate(p, pair_geometry(2 * d), SscmHistory{});
  EXPECT_NEAR(wall.normal_force, pair.normal_force, 1e-14 * pair.normal_force);
  EXPECT_NEAR(wall.normal_stiffness, 2 * pair.normal_stiffness, 1e-14 * wall.normal_stiffness);
  EXPECT_NEAR(SscmLaw::contact_length(kRadius, 0.0), kRadius, 0.0);

  // R1 = 150 um, R2 = 100 um: A = pi (0.16e-4)^2 (same as the worked pair), L = 2.5e-4 m,
  // k = 8.0425e-10 * 9e10 / 2.5e-4 = 2.8953e5 N/m.
  const Result uneven = SscmLaw::evaluate(p, pair_geometry(d, {}, 1e-8, 1.5e-4, kRadius), SscmHistory{});
  EXPECT_NEAR(uneven.normal_stiffness, kArea * p.E_g / 2.5e-4, 1e-14 * 2.9e5);
}

// ---------------------------------------------------------------------------------------------
// Virgin curve (eqs. 3-5): after loading to delta from a fresh contact, the film has compacted to
// dT with A_ini * 1 MPa * (exp(dT/(gamma T_c)) - 1) = F_n = F_el(delta - dT) (series springs carry
// the same force), and F_n_max = F_n. Written out here rather than through the law's helpers.
TEST(SscmClay, VirginCurveForceIsTheClayLawAndTheElasticForce) {
  const SscmParams p = table1_215();
  const double gt = 0.06 * 5.2e-6;
  for (double delta : {0.5e-6, 1.5e-6, 2.5e-6, 3.5e-6}) {
    const Result r = SscmLaw::evaluate(p, pair_geometry(delta), SscmHistory{});
    const double dT = r.history.clay_thickness_change;
    const double d_el = delta - dT;
    ASSERT_GT(dT, 0.0);
    ASSERT_GT(d_el, 0.0);
    const double clay = kArea * 1e6 * (std::exp(dT / gt) - 1.0);
    const double beyond = std::max(0.0, d_el - 0.55e-6);
    const double elastic = 9e10 / kLength * (kArea * d_el + 0.5 * 0.007 * beyond * beyond);
    EXPECT_NEAR(r.normal_force, clay, 1e-12 * r.normal_force);
    EXPECT_NEAR(r.normal_force, elastic, 1e-12 * r.normal_force);
    // The film force the history keeps and F_el(delta - dT), which loses digits to the cancellation
    // delta - dT when the film takes most of the overlap: 1e-12, as above.
    EXPECT_NEAR(r.history.max_normal_force, r.normal_force, 1e-12 * r.normal_force);
  }
}

// First loading is clay dominated: at dT = 0, k_inel = 1e6 * 8.0425e-10 / (0.06 * 5.2e-6)
// = 2.5777e3 N/m against k_el = 3.6e5 N/m, so the series stiffness of the first touch is
// 1 / (1/2577.7 + 1/361911) = 2559.5 N/m.
TEST(SscmClay, ClaySpringAtFirstTouch) {
  const SscmParams p = table1_215();
  EXPECT_NEAR(SscmLaw::clay_stiffness(p, kArea, 0.0), 2.6e3, 0.05e3);  // dem/contact/README.md
  EXPECT_NEAR(SscmLaw::clay_stiffness(p, kArea, 0.0), 2577.717049099317, 1e-14 * 2.6e3);
  const Result r = SscmLaw::evaluate(p, pair_geometry(1e-15), SscmHistory{});
  const double series = 1.0 / (1.0 / 2577.717049099317 + 1.0 / 361911.47369354416);
  // At 1e-15 m the film has compacted dT ~ 1e-15 m, so k_inel has grown by dT/gT = 3.2e-9 relative.
  EXPECT_NEAR(r.normal_stiffness, series, 1e-8 * series);
}

// Eq. 4 integrates to eq. 3 times the area: Simpson's rule with N = 1000 intervals of k_inel over
// [0, dT] equals A_ini sigma_ref (exp(dT/gT) - 1). Simpson's error is (dT/gT) (h/gT)^4 / 180 times
// the integrand scale: dT/gT ~ 6.5, h/gT = 6.5e-3 -> 6.5 * 1.8e-9 / 180 ~ 7e-11 relative.
TEST(SscmClay, SimpsonIntegralOfClayStiffnessIsTheClayForce) {
  const SscmParams p = table1_215();
  const Result loaded = SscmLaw::evaluate(p, pair_geometry(3e-6), SscmHistory{});
  const double dT = loaded.history.clay_thickness_change;
  const int n = 1000;
  const double h = dT / n;
  double sum = SscmLaw::clay_stiffness(p, kArea, 0.0) + SscmLaw::clay_stiffness(p, kArea, dT);
  for (int k = 1; k < n; ++k) sum += (k % 2 ? 4.0 : 2.0) * SscmLaw::clay_stiffness(p, kArea, k * h);
  const double integral = sum * h / 3.0;
  EXPECT_NEAR(integral, SscmLaw::clay_force(p, kArea, dT), 1e-9 * integral);
  EXPECT_NEAR(integral, loaded.normal_force, 1e-9 * integral);
}

// Series stiffness k_el k_inel / (k_el + k_inel) only while compressing with F_n >= F_n_max;
// k_el while unloading and while reloading below F_n_max. On the virgin curve the series
// stiffness is dF_n/d(delta): central difference with h = 1e-11 m, truncation (h/gT)^2 ~ 1e-9,
// solver noise 1e-15 F / h ~ 1e-4 N/m, against k ~ 1e5 N/m -> 1e-6 relative.
TEST(SscmClay, SeriesStiffnessOnlyWhenCompressingBeyondTheMaximumForce) {
  const SscmParams p = table1_215();
  SscmHistory h;
  double last_dT = 0.0;
  for (int k = 1; k <= 30; ++k) {  // virgin loading to 3 um
    const double delta = 0.1e-6 * k;
    const Result r = step(p, delta, h);
    const double dT = h.clay_thickness_change, d_el = delta - dT;
    const double k_el = SscmLaw::elastic_stiffness(p, kArea, kLength, d_el);
    const double k_inel = SscmLaw::clay_stiffness(p, kArea, dT);
    EXPECT_GT(dT, last_dT);
    EXPECT_NEAR(r.normal_stiffness, k_el * k_inel / (k_el + k_inel), 1e-13 * r.normal_stiffness);
    EXPECT_LT(r.normal_stiffness, k_el);
    last_dT = dT;
  }
  const SscmHistory at_peak = h;
  {
    // Both difference points must be virgin: evaluate them from a history loaded to d - 2 dh.
    const double d = 3e-6, dh = 1e-11;
    const SscmHistory before = SscmLaw::evaluate(p, pair_geometry(d - 2 * dh), SscmHistory{}).history;
    const double fp = SscmLaw::evaluate(p, pair_geometry(d + dh), before).normal_force;
    const double fm = SscmLaw::evaluate(p, pair_geometry(d - dh), before).normal_force;
    const double k = SscmLaw::evaluate(p, pair_geometry(d), before).normal_stiffness;
    EXPECT_NEAR((fp - fm) / (2 * dh), k, 1e-6 * k);
  }
  for (double delta : {2.8e-6, 2.5e-6, 2.7e-6, 2.95e-6}) {  // unload, reload below F_n_max
    const Result r = step(p, delta, h);
    const double d_el = delta - at_peak.clay_thickness_change;
    EXPECT_EQ(h.clay_thickness_change, at_peak.clay_thickness_change);  // copied, not recomputed
    EXPECT_NEAR(r.normal_stiffness, SscmLaw::elastic_stiffness(p, kArea, kLength, d_el),
                1e-14 * r.normal_stiffness);
  }
  const Result beyond = step(p, 3.2e-6, h);  // past the old peak: the film moves again
  EXPECT_GT(h.clay_thickness_change, at_peak.clay_thickness_change);
  const double d_el = 3.2e-6 - h.clay_thickness_change;
  const double k_el = SscmLaw::elastic_stiffness(p, kArea, kLength, d_el);
  const double k_inel = SscmLaw::clay_stiffness(p, kArea, h.clay_thickness_change);
  EXPECT_NEAR(beyond.normal_stiffness, k_el * k_inel / (k_el + k_inel), 1e-13 * beyond.normal_stiffness);
}

// Unloading and reloading below F_n_max are purely elastic: dT is frozen, F = F_el(delta - dT),
// and reloading to the peak overlap returns exactly the peak force (same expression, same inputs).
TEST(SscmClay, UnloadReloadBelowMaximumIsElasticAndReturnsToTheSameForce) {
  const SscmParams p = table1_215();
  SscmHistory h;
  for (int k = 1; k <= 30; ++k) step(p, 0.1e-6 * k, h);
  const double peak_force = h.max_normal_force, dT = h.clay_thickness_change;
  for (int k = 29; k >= 20; --k) {  // unload to 2 um
    const double delta = 0.1e-6 * k;
    const Result r = step(p, delta, h);
    EXPECT_EQ(h.clay_thickness_change, dT);
    EXPECT_EQ(h.max_normal_force, peak_force);
    EXPECT_NEAR(r.normal_force, SscmLaw::elastic_force(p, kArea, kLength, delta - dT), 1e-14 * peak_force);
    EXPECT_LT(r.normal_force, peak_force);
  }
  Result r;
  for (int k = 21; k <= 30; ++k) r = step(p, 0.1e-6 * k, h);  // reload to 3 um
  EXPECT_EQ(h.clay_thickness_change, dT);
  EXPECT_NEAR(r.normal_force, peak_force, 1e-14 * peak_force);
}

// The clay is solved exactly, so one jump to delta and 1000 small steps give the same state
// (root tolerance 1e-15 in force -> 1e-12 relative).
TEST(SscmClay, ResultDoesNotDependOnTheLoadingStep) {
  const SscmParams p = table1_215();
  const Result jump = SscmLaw::evaluate(p, pair_geometry(3e-6), SscmHistory{});
  SscmHistory h;
  Result r;
  for (int k = 1; k <= 1000; ++k) r = step(p, 3e-9 * k, h);
  EXPECT_NEAR(r.normal_force, jump.normal_force, 1e-12 * jump.normal_force);
  EXPECT_NEAR(h.clay_thickness_change, jump.history.clay_thickness_change,
              1e-12 * jump.history.clay_thickness_change);
}

// Quasi-static steps are far smaller: a grain pair in the RVE moves ~1e-12 m per time step, so the
// film solve sees relative force increments of ~1e-6 (the short log1p series of the solver). 10^5
// steps of 1e-11 m from 2 um to 3 um must end where one jump does, with F = F_clay(dT) = F_el(d_el)
// still holding: the anchored increments do not drift (1e-12 relative, as above).
TEST(SscmClay, ManyQuasiStaticStepsDoNotDriftFromTheClayLaw) {
  const SscmParams p = table1_215();
  const double gt = 0.06 * 5.2e-6;
  SscmHistory h = SscmLaw::evaluate(p, pair_geometry(2e-6), SscmHistory{}).history;
  Result r;
  for (int k = 1; k <= 100000; ++k) r = step(p, 2e-6 + 1e-11 * k, h);
  const Result jump = SscmLaw::evaluate(p, pair_geometry(3e-6), SscmHistory{});
  const double dT = h.clay_thickness_change;
  EXPECT_NEAR(r.normal_force, jump.normal_force, 1e-12 * jump.normal_force);
  EXPECT_NEAR(dT, jump.history.clay_thickness_change, 1e-12 * dT);
  EXPECT_NEAR(r.normal_force, kArea * 1e6 * std::expm1(dT / gt), 1e-12 * r.normal_force);
  const double k_el = SscmLaw::elastic_stiffness(p, kArea, kLength, 3e-6 - dT);
  const double k_inel = SscmLaw::clay_stiffness(p, kArea, dT);
  EXPECT_NEAR(r.normal_stiffness, k_el * k_inel / (k_el + k_inel), 1e-12 * r.normal_stiffness);
}

// gamma and T_c enter only as gamma * T_c: (0.06, 5.2 um) and (0.12, 2.6 um) give the same
// load-unload-reload history. 0.12 * 2.6e-6 and 0.06 * 5.2e-6 may differ by an ulp, which
// moves exp(dT/gT) by (dT/gT) eps ~ 7 eps: 1e-13 relative covers it.
TEST(SscmClay, OnlyTheProductGammaTcMatters) {
  const SscmParams a = table1_215();
  contact::PaperParams doubled_gamma = kTable1_215;
  doubled_gamma.gamma = 0.12;
  doubled_gamma.T_c_um = 2.6;
  const SscmParams b = SscmParams::from_paper_units(doubled_gamma);
  SscmHistory ha, hb;
  const std::vector<double> path = {1e-6, 2e-6, 3e-6, 2.2e-6, 1.4e-6, 2.6e-6, 3.4e-6, 2e-6};
  for (double delta : path) {
    const Result ra = step(a, delta, ha), rb = step(b, delta, hb);
    EXPECT_NEAR(ra.normal_force, rb.normal_force, 1e-13 * ra.normal_force);
    EXPECT_NEAR(ra.normal_stiffness, rb.normal_stiffness, 1e-13 * ra.normal_stiffness);
    EXPECT_NEAR(ha.clay_thickness_change, hb.clay_thickness_change, 1e-13 * ha.clay_thickness_change);
  }
}

// T_c = 0 switches the film off: F_n = F_el(delta) on loading and unloading, dT stays 0.
TEST(SscmClay, NoClayIsPurelyElastic) {
  const SscmParams p = elastic_only();
  SscmHistory h;
  for (double delta : {0.2e-6, 0.6e-6, 1.2e-6, 0.8e-6, 0.3e-6, 1.0e-6}) {
    const Result r = step(p, delta, h);
    EXPECT_EQ(h.clay_thickness_change, 0.0);
    EXPECT_NEAR(r.normal_force, SscmLaw::elastic_force(p, kArea, kLength, delta), 1e-15 * r.normal_force);
    EXPECT_NEAR(r.normal_stiffness, SscmLaw::elastic_stiffness(p, kArea, kLength, delta),
                1e-15 * r.normal_stiffness);
  }
}

// ---------------------------------------------------------------------------------------------
// No tension: backing off below the compacted film (delta < dT, so d_el < 0) leaves no force,
// normal or shear, and no stiffness; the film stays compacted and the shear spring restarts.
TEST(SscmContact, SeparatingContactCarriesNoForce) {
  const SscmParams p = table1_215();
  SscmHistory h;
  for (int k = 1; k <= 30; ++k) {  // load to 3 um with a tangential drift
    const Result r = SscmLaw::evaluate(p, pair_geometry(0.1e-6 * k, {0.0, 1e-3, 0.0}, 1e-8), h);
    h = r.history;
  }
  ASSERT_GT(norm(h.shear_displacement), 0.0);
  const SscmHistory loaded = h;
  const double delta = 0.5 * loaded.clay_thickness_change;
  const Result r = SscmLaw::evaluate(p, pair_geometry(delta, {0.0, 1e-3, 0.0}, 1e-8), loaded);
  EXPECT_NEAR(r.normal_force, 0.0, 0.0);
  EXPECT_NEAR(norm(r.tangential_force), 0.0, 0.0);
  EXPECT_NEAR(r.normal_stiffness, 0.0, 0.0);
  EXPECT_NEAR(norm(r.history.shear_displacement), 0.0, 0.0);
  EXPECT_EQ(r.history.clay_thickness_change, loaded.clay_thickness_change);
  EXPECT_EQ(r.history.max_normal_force, loaded.max_normal_force);
  EXPECT_EQ(SscmLaw::crack_length(p, r.history), SscmLaw::crack_length(p, loaded));
}

// Shear spring k_s = k_el / k_r and Coulomb cap. Fixed overlap 1 um, clay off:
// k_el = 3.6191e5 + 3.15e12 * 0.45e-6 = 1.7794e6 N/m, k_s = 7.1177e5 N/m,
// F_n = 3.6191e5 * 1e-6 + 3.15e12/2 * (0.45e-6)^2 = 0.68085 N, cap mu F_n = 0.20425 N.
// One stick step of v dt = 1e-3 * 1e-9 = 1e-12 m gives |F_t| = k_s 1e-12; sliding holds
// |F_t| = mu F_n to round-off; reversing from the cone unloads by k_s v dt at once.
TEST(SscmContact, ShearSpringAndCoulombCap) {
  const SscmParams p = elastic_only();
  const double delta = 1e-6;
  const double k_s = SscmLaw::elastic_stiffness(p, kArea, kLength, delta) / 2.5;
  const double f_n = SscmLaw::elastic_force(p, kArea, kLength, delta);
  EXPECT_NEAR(k_s, 1.7794e6 / 2.5, 0.0001e6 / 2.5);
  EXPECT_NEAR(f_n, 0.68085, 0.00001);

  const Vec3 v{0.0, 1e-3, 0.0};
  const Result stick = SscmLaw::evaluate(p, pair_geometry(delta, v, 1e-9), SscmHistory{});
  EXPECT_NEAR(stick.tangential_force.y, -k_s * 1e-12, 1e-14 * k_s * 1e-12);
  EXPECT_NEAR(stick.tangential_force.x, 0.0, 0.0);  // no component along the normal

  SscmHistory h;
  Result r;
  for (int k = 0; k < 100; ++k) {  // 100 steps of 1e-8 m: 1e-6 m > mu F_n / k_s = 2.9e-7 m
    r = SscmLaw::evaluate(p, pair_geometry(delta, v, 1e-5), h);
    h = r.history;
    EXPECT_LE(norm(r.tangential_force), 0.3 * r.normal_force * (1 + 1e-15));
  }
  EXPECT_NEAR(norm(r.tangential_force), 0.3 * f_n, 1e-14 * f_n);
  EXPECT_LT(r.tangential_force.y, 0.0);  // opposes the slip

  const Result back = SscmLaw::evaluate(p, pair_geometry(delta, -1.0 * v, 1e-9), h);
  EXPECT_NEAR(back.tangential_force.y, -0.3 * f_n + k_s * 1e-12, 1e-13 * f_n);
}

// ---------------------------------------------------------------------------------------------
// Shear forms (shear_spring.hpp, ShearForm). Clay off, overlap 1 um as above:
// k_s = 7.1177e5 N/m, mu F_n = 0.20425 N.

SscmParams with_shear(ShearForm form) {
  SscmParams p = elastic_only();
  p.shear_form = form;
  return p;
}

// The incremental force turns with the contact plane. A stored force F0 = -k_s s0 e_y (s0 = 1e-8 m,
// one stick step) and a normal turned by 1 degree per step about z with no relative motion:
// projecting F onto the new plane and restoring its length is an exact rotation when F is
// perpendicular to the rotation axis, so after step k, F = -k_s s0 (-sin t, cos t, 0), t = k deg,
// to round-off (90 steps: 1e-12 relative). The total form only projects its elongation each step
// and keeps cos(1 deg)^90 = 0.98639 of it after a quarter turn.
TEST(SscmShear, IncrementalForceRotatesWithTheContactPlane) {
  const double delta = 1e-6, s0 = 1e-8, dt = 1e-9;
  const double k_s = SscmLaw::elastic_stiffness(elastic_only(), kArea, kLength, delta) / 2.5;
  const double f0 = k_s * s0;
  for (ShearForm form : {ShearForm::incremental, ShearForm::incremental_scaled, ShearForm::total}) {
    const SscmParams p = with_shear(form);
    Result r = SscmLaw::evaluate(p, pair_geometry(delta, {0.0, s0 / dt, 0.0}, dt), SscmHistory{});
    ASSERT_NEAR(r.tangential_force.y, -f0, 1e-14 * f0);
    SscmHistory h = r.history;
    double theta = 0.0;
    for (int k = 1; k <= 90; ++k) {
      theta = k * kPi / 180.0;
      ContactGeometry g = pair_geometry(delta, {}, dt);
      g.normal = {std::cos(theta), std::sin(theta), 0.0};
      r = SscmLaw::evaluate(p, g, h);
      h = r.history;
      EXPECT_NEAR(dot(r.tangential_force, g.normal), 0.0, 1e-14 * f0);  // stays in the contact plane
    }
    if (form == ShearForm::total) {
      EXPECT_NEAR(norm(r.tangential_force), f0 * std::pow(std::cos(kPi / 180.0), 90), 1e-12 * f0);
      continue;
    }
    EXPECT_NEAR(r.tangential_force.x, f0 * std::sin(theta), 1e-12 * f0);
    EXPECT_NEAR(r.tangential_force.y, -f0 * std::cos(theta), 1e-12 * f0);
    EXPECT_NEAR(norm(r.tangential_force), f0, 1e-12 * f0);
  }
}

// Coulomb cap of the incremental forms: sliding holds |F_t| = mu F_n, opposite to the slip; when the
// normal force then drops (overlap 1 -> 0.5 um, linear branch: F_n = 3.6191e5 * 0.5e-6 = 0.18096 N)
// with no further slip: PFC's form keeps the force, which the new cone cuts to mu F_n = 0.054287 N;
// the scaled form first scales it with the softer spring, k_s(0.5 um) / k_s(1 um) = 3.6191e5 /
// 1.7794e6, to 0.041543 N, inside the cone. It stays within the cone while the contact plane turns.
TEST(SscmShear, IncrementalForceIsCappedByMuFn) {
  for (ShearForm form : {ShearForm::incremental, ShearForm::incremental_scaled}) {
    const SscmParams p = with_shear(form);
    const double f_n = SscmLaw::elastic_force(p, kArea, kLength, 1e-6);
    SscmHistory h;
    Result r;
    for (int k = 0; k < 100; ++k) {  // 100 steps of 1e-8 m, well past mu F_n / k_s = 2.9e-7 m
      r = SscmLaw::evaluate(p, pair_geometry(1e-6, {0.0, 1e-3, 0.0}, 1e-5), h);
      h = r.history;
      EXPECT_LE(norm(r.tangential_force), 0.3 * r.normal_force * (1 + 1e-15));
    }
    EXPECT_NEAR(norm(r.tangential_force), 0.3 * f_n, 1e-14 * f_n);
    EXPECT_LT(r.tangential_force.y, 0.0);
    r = SscmLaw::evaluate(p, pair_geometry(0.5e-6), h);
    h = r.history;
    EXPECT_NEAR(r.normal_force, 0.18096, 0.00001);
    const double softening = SscmLaw::elastic_stiffness(p, kArea, kLength, 0.5e-6) /
                             SscmLaw::elastic_stiffness(p, kArea, kLength, 1e-6);
    const double expected = form == ShearForm::incremental
                                ? 0.3 * r.normal_force
                                : std::min(0.3 * r.normal_force, 0.3 * f_n * softening);
    EXPECT_NEAR(norm(r.tangential_force), expected, 1e-14 * r.normal_force);
    if (form == ShearForm::incremental_scaled) {
      EXPECT_NEAR(expected, 0.041543, 0.000001);
    }
    EXPECT_LT(r.tangential_force.y, 0.0);
    for (int k = 1; k <= 30; ++k) {
      ContactGeometry g = pair_geometry(0.5e-6);
      g.normal = {std::cos(k * 0.01), 0.0, std::sin(k * 0.01)};
      r = SscmLaw::evaluate(p, g, h);
      h = r.history;
      EXPECT_LE(norm(r.tangential_force), 0.3 * r.normal_force * (1 + 1e-14));
    }
  }
}

// Energy of a closed loop of tangential motion under a changing normal force. The loop: shear out
// by a = 1e-8 m at overlap d1, move the overlap to d2 with no tangential motion, shear back by a at
// d2, return the overlap to d1 (200 steps per leg, no slip: k_s a << mu F_n). Clay off, so the
// normal force is a function of the overlap and does no net work over the loop. Energy created =
// work the tangential force does on the grains (trapezoid rule, exact for a linear spring at fixed
// k_s) + the spring energy F_t^2 / (2 k_s) left at the end (none at the start). With
// k_lo = k_s(1 um) = 7.1177e5 and k_hi = k_s(3 um) = (3.6191e5 + 3.15e12 * 2.45e-6) / 2.5 = 3.2318e6 N/m, dk
// = k_hi - k_lo:
//   total:       out at k_lo, back at k_hi returns to s = 0 and hands out +dk a^2 / 2 (the reverse
//                loop takes the same in): energy created with no slip at all;
//   incremental: a change of k_s keeps F_t, so the spring left at the end carries
//                F = dk a and energy F^2 / (2 k_end): forward -dk a^2/2 + dk^2 a^2 / (2 k_lo) > 0,
//                reverse +dk a^2/2 + dk^2 a^2 / (2 k_hi) > 0: PFC's form creates energy both ways;
//   incremental_scaled: the spring's energy never rises without work (it falls when k_s rises at
//                fixed F, and when k_s falls with F scaled by k_new/k_old), so every loop gives <= 0:
//                forward -dk a^2/2 + dk^2 a^2 k_lo / (2 k_hi^2), reverse -dk a^2/2.
// Tolerance 1e-10 of dk a^2: 800 evaluations, each exact to a few ulps.
double loop_energy_created(ShearForm form, double first_overlap, double second_overlap, int cycles) {
  const SscmParams p = with_shear(form);
  constexpr int steps = 200;
  constexpr double amplitude = 1e-8, dt = 1e-9;
  const double speed = amplitude / steps / dt;
  SscmHistory h = SscmLaw::evaluate(p, pair_geometry(first_overlap), SscmHistory{}).history;
  Vec3 force{};
  double work = 0.0;
  const auto leg = [&](double from, double to, double v) {
    for (int k = 1; k <= steps; ++k) {
      const double overlap = from + (to - from) * k / steps;
      const Result r = SscmLaw::evaluate(p, pair_geometry(overlap, {0.0, v, 0.0}, dt), h);
      h = r.history;
      work += 0.5 * (force.y + r.tangential_force.y) * v * dt;
      force = r.tangential_force;
    }
  };
  for (int c = 0; c < cycles; ++c) {
    leg(first_overlap, first_overlap, speed);
    leg(first_overlap, second_overlap, 0.0);
    leg(second_overlap, second_overlap, -speed);
    leg(second_overlap, first_overlap, 0.0);
  }
  const double k_end = SscmLaw::elastic_stiffness(p, kArea, kLength, first_overlap) / p.k_r;
  return work + norm2(force) / (2.0 * k_end);
}

TEST(SscmShear, ClosedLoopUnderChangingNormalForceCreatesNoEnergyWithTheScaledIncrementalForm) {
  const double lo = 1e-6, hi = 3e-6, a = 1e-8;
  const SscmParams p = elastic_only();
  const double k_lo = SscmLaw::elastic_stiffness(p, kArea, kLength, lo) / 2.5;
  const double k_hi = SscmLaw::elastic_stiffness(p, kArea, kLength, hi) / 2.5;
  EXPECT_NEAR(k_hi, 3.2318e6, 0.0001e6);
  const double dk = k_hi - k_lo, unit = dk * a * a, tol = 1e-10 * unit;
  // total: creates dk a^2 / 2 on the forward loop, with no slip
  EXPECT_NEAR(loop_energy_created(ShearForm::total, lo, hi, 1), 0.5 * unit, tol);
  EXPECT_NEAR(loop_energy_created(ShearForm::total, hi, lo, 1), -0.5 * unit, tol);
  // PFC's incremental form: creates energy in both directions
  EXPECT_NEAR(loop_energy_created(ShearForm::incremental, lo, hi, 1), -0.5 * unit + unit * dk / (2 * k_lo),
              tol);
  EXPECT_NEAR(loop_energy_created(ShearForm::incremental, hi, lo, 1), 0.5 * unit + unit * dk / (2 * k_hi),
              tol);
  // scaled: never
  EXPECT_NEAR(loop_energy_created(ShearForm::incremental_scaled, lo, hi, 1),
              -0.5 * unit + unit * dk * k_lo / (2 * k_hi * k_hi), tol);
  EXPECT_NEAR(loop_energy_created(ShearForm::incremental_scaled, hi, lo, 1), -0.5 * unit, tol);
  for (int cycles : {2, 5}) {
    EXPECT_LE(loop_energy_created(ShearForm::incremental_scaled, lo, hi, cycles), tol);
    EXPECT_LE(loop_energy_created(ShearForm::incremental_scaled, hi, lo, cycles), tol);
  }
}

// What survives an opening within the retention distance (engine.hpp): film, F_max (so the crack)
// and the indented grain; the shear spring restarts. Whether a reset erases a film: dT > 0.
TEST(SscmContact, OpenedKeepsTheFilmAndResetsTheShearSpring) {
  const SscmParams p = table1_215();
  SscmHistory h = SscmLaw::fresh_history(std::uint64_t{1} << 63);
  EXPECT_FALSE(SscmLaw::carries_film(h));
  for (int k = 1; k <= 30; ++k)
    h = SscmLaw::evaluate(p, pair_geometry(0.1e-6 * k, {0.0, 1e-3, 0.0}, 1e-8), h).history;
  ASSERT_GT(norm(h.shear_displacement), 0.0);
  ASSERT_GT(h.clay_thickness_change, 0.0);
  const SscmHistory kept = SscmLaw::opened(h);
  EXPECT_TRUE(SscmLaw::carries_film(kept));
  EXPECT_EQ(kept.clay_thickness_change, h.clay_thickness_change);
  EXPECT_EQ(kept.max_normal_force, h.max_normal_force);
  EXPECT_EQ(kept.i_is_indented, h.i_is_indented);
  EXPECT_NEAR(norm(kept.shear_displacement), 0.0, 0.0);
  EXPECT_NEAR(kept.shear_stiffness, 0.0, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Eq. 6: C = (kappa F_n^2 / K_IC^2)^(1/3), kept as the maximum over the contact's life.
TEST(SscmFailure, CrackLengthNeverDecreasesOverALoadUnloadCycle) {
  const SscmParams p = table1_215();
  SscmHistory h;
  double last = 0.0;
  const std::vector<double> path = {1e-6, 2e-6, 3e-6, 2e-6, 1e-6, 0.5e-6, 2.5e-6, 3e-6, 2e-6};
  double peak_force = 0.0;
  for (double delta : path) {
    const Result r = step(p, delta, h);
    peak_force = std::max(peak_force, r.normal_force);
    EXPECT_GE(SscmLaw::crack_length(p, h), last);
    last = SscmLaw::crack_length(p, h);
  }
  const double expected = std::cbrt(0.11 * peak_force * peak_force / (1e6 * 1e6));
  EXPECT_NEAR(SscmLaw::crack_length(p, h), expected, 1e-14 * expected);
  SscmParams no_failure = p;
  no_failure.K_IC = std::numeric_limits<double>::infinity();
  const SscmHistory loaded = SscmLaw::evaluate(no_failure, pair_geometry(3e-6), SscmHistory{}).history;
  EXPECT_NEAR(SscmLaw::crack_length(no_failure, loaded), 0.0, 0.0);
  EXPECT_FALSE(SscmLaw::crack_is_critical(no_failure, loaded, 1e-12));
}

// Worked failure force: a crack as long as the radius r = 110 um needs
// F_c = K_IC sqrt(r^3 / kappa) = 1e6 sqrt(1.331e-12 / 0.11) = 1e6 * 3.4785e-6 = 3.4785 N.
// The law driven (clay off) to the overlap where F_el = F_c reports C = r. Solving eq. 1 for the
// overlap, u = d - delta_c: C_el/2 u^2 + A u + (A delta_c - F_c L / E_g) = 0.
// Unit bug: K_IC left as the number 1 gives F_c = 3.4785e-6 N, and at that force the correct law
// gives C = r (1e6)^(-2/3) = 1e-4 r.
TEST(SscmFailure, WorkedFailureForceAndTheUnitBug) {
  const double r = 110e-6;
  SscmParams p = elastic_only();
  EXPECT_NEAR(p.K_IC, 1e6, 0.0);  // from_paper_units converted MPa sqrt(m)
  const double f_c = SscmLaw::failure_force(p, r);
  EXPECT_NEAR(f_c, 3.5, 0.05);  // dem/contact/README.md "about 3.5 N"
  EXPECT_NEAR(f_c, 3.4785054261852175, 1e-14 * 3.5);

  const double area = kPi * (0.16 * r) * (0.16 * r), length = 2 * r;
  const double c = 0.5 * p.C_el, b = area, a0 = area * p.delta_c - f_c * length / p.E_g;
  const double u = (-b + std::sqrt(b * b - 4 * c * a0)) / (2 * c);
  const Result at_failure = SscmLaw::evaluate(p, pair_geometry(p.delta_c + u, {}, 1e-8, r, r), SscmHistory{});
  // Root of the quadratic to ~1e-15, times dF/dd * d / F ~ 2 -> 1e-12 relative on force and C.
  EXPECT_NEAR(at_failure.normal_force, f_c, 1e-12 * f_c);
  EXPECT_NEAR(SscmLaw::crack_length(p, at_failure.history), r, 1e-12 * r);
  // The critical test agrees with C >= r on both sides of the worked force (0.1 % away).
  SscmHistory below = at_failure.history, above = at_failure.history;
  below.max_normal_force = 0.999 * f_c;
  above.max_normal_force = 1.001 * f_c;
  EXPECT_FALSE(SscmLaw::crack_is_critical(p, below, r));
  EXPECT_TRUE(SscmLaw::crack_is_critical(p, above, r));

  SscmParams unit_bug = p;
  unit_bug.K_IC = 1.0;
  const double f_bug = SscmLaw::failure_force(unit_bug, r);
  EXPECT_NEAR(f_bug, 3e-6, 0.5e-6);  // "~3e-6 N"
  EXPECT_NEAR(f_bug, 3.4785054261852175e-6, 1e-14 * 3.5e-6);
  EXPECT_NEAR(SscmLaw::crack_length_at_force(unit_bug, f_bug), r, 1e-14 * r);
  EXPECT_NEAR(SscmLaw::crack_length_at_force(p, f_bug), 1e-4 * r, 1e-13 * r);
}

// ---------------------------------------------------------------------------------------------
// Table 1 units -> SI, and validation with physical messages.
TEST(SscmParameters, PaperUnitsConvertToSi) {
  const SscmParams p = table1_215();
  EXPECT_NEAR(p.E_g, 9e10, 0.0);
  EXPECT_NEAR(p.C_el, 0.007, 1e-16);
  EXPECT_NEAR(p.delta_c, 0.55e-6, 1e-22);
  EXPECT_NEAR(p.T_c, 5.2e-6, 1e-21);
  EXPECT_NEAR(p.K_IC, 1e6, 0.0);
  EXPECT_NEAR(p.clay_reference_stress, 1e6, 0.0);
  EXPECT_NEAR(p.R_r + p.k_r + p.gamma + p.kappa + p.mu, 0.16 + 2.5 + 0.06 + 0.11 + 0.30, 1e-15);
}

std::string validation_message(const SscmParams& p) {
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(SscmParameters, ValidationNamesTheParameterAndTheValue) {
  SscmParams p = table1_215();
  EXPECT_FALSE(p.check().has_value());
  EXPECT_EQ(validation_message(p), "");
  p.T_c = -1e-6;
  // The violation as data: the SI field, its value, the interval it must lie in.
  const std::optional<RangeViolation> film = p.check();
  ASSERT_TRUE(film.has_value());
  EXPECT_STREQ(film->parameter, "T_c");
  EXPECT_EQ(film->value, -1e-6);
  EXPECT_EQ(film->range.lo, 0.0);
  EXPECT_FALSE(film->range.lo_open);
  EXPECT_EQ(validation_message(p), "SSCM: T_c must be >= 0 m; got -1e-6");
  p = table1_215();
  p.gamma = 0.0;
  ASSERT_TRUE(p.check().has_value());
  EXPECT_STREQ(p.check()->parameter, "gamma");
  EXPECT_NE(validation_message(p).find("gamma must be > 0 when the clay film is on"), std::string::npos);
  p.T_c = 0.0;  // clay off: gamma is not used
  EXPECT_EQ(validation_message(p), "");
  p = table1_215();
  p.K_IC = std::numeric_limits<double>::infinity();  // no failure is allowed
  EXPECT_EQ(validation_message(p), "");
  p.K_IC = 0.0;
  EXPECT_NE(validation_message(p).find("K_IC must be > 0"), std::string::npos);
  p = table1_215();
  p.R_r = 1.5;
  ASSERT_TRUE(p.check().has_value());
  EXPECT_STREQ(p.check()->parameter, "R_r");
  EXPECT_EQ(p.check()->range.hi, 1.0);
}

// What from_paper_units refuses `paper` for; nullopt when it converts.
std::optional<RangeViolation> paper_violation(const contact::PaperParams& paper) {
  try {
    (void)SscmParams::from_paper_units(paper);
  } catch (const ParameterError& e) {
    return e.violation();
  }
  return std::nullopt;
}

// from_paper_units names the Table 1 parameter (the case key, the FMU variable) with the value
// as given, and the interval of contact::sscm_parameter: a caller reads the data, not the text.
TEST(SscmParameters, PaperUnitsViolationIsDataInTable1Terms) {
  contact::PaperParams paper = kTable1_215;
  paper.k_r = 0.0;
  const std::optional<RangeViolation> stiffness = paper_violation(paper);
  ASSERT_TRUE(stiffness.has_value());
  EXPECT_STREQ(stiffness->parameter, "k_r");
  EXPECT_EQ(stiffness->value, 0.0);
  EXPECT_EQ(stiffness->range.lo, contact::sscm_parameter::k_r.range.lo);
  EXPECT_TRUE(stiffness->range.lo_open);
  paper = kTable1_215;
  paper.gamma = 0.0;  // with the film on
  const std::optional<RangeViolation> gamma = paper_violation(paper);
  ASSERT_TRUE(gamma.has_value());
  EXPECT_STREQ(gamma->parameter, "gamma");
  EXPECT_STRNE(gamma->condition, "");
  paper.T_c_um = 0.0;  // film off: gamma = 0 is fine
  EXPECT_FALSE(paper_violation(paper).has_value());
  // In range in GPa, infinite in Pa: still named as the Table 1 parameter.
  paper = kTable1_215;
  paper.E_g_GPa = 1e300;
  const std::optional<RangeViolation> overflow = paper_violation(paper);
  ASSERT_TRUE(overflow.has_value());
  EXPECT_STREQ(overflow->parameter, "E_g_GPa");
  EXPECT_EQ(overflow->value, 1e300);
  // A valid set converts to one that validates, bitwise as the unit factors give it.
  const SscmParams si = SscmParams::from_paper_units(kTable1_215);
  EXPECT_FALSE(si.check().has_value());
  EXPECT_EQ(si.E_g, 90.0 * 1e9);
  EXPECT_EQ(si.C_el, 7.0 * 1e-3);
  EXPECT_EQ(si.T_c, 5.2 * 1e-6);
  EXPECT_EQ(si.K_IC, 1.0 * 1e6);
}

// The engine's pair loop calls SscmLaw::evaluate_block, which must give every contact exactly
// evaluate's result: the same IEEE operations in the same order, whether its film solve ran in a
// lane of solve_clay_pair or in the scalar solver (dem/contact/README.md, "Cost"). An
// invariant, so the comparison is exact. Random load paths cover both and the fallbacks: quasi-
// static loading (relative force increments of 1e-9 to 1e-4: the two-lane path), jumps (std::log1p
// beyond the series), virgin solves beyond delta_c (counted), unloading, parting (no force), walls, a sliding
// and a rotating contact plane, the three shear forms (the incremental ones in two lanes, sliding and
// sticking: both counted), and blocks of odd and full size.
TEST(SscmBlock, EvaluateBlockIsEvaluateBitwise) {
  constexpr std::size_t block = SscmLaw::block_size;
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (ShearForm form : {ShearForm::incremental, ShearForm::incremental_scaled, ShearForm::total}) {
    SscmParams p = table1_215();
    p.shear_form = form;
    for (std::size_t n : {std::size_t{37}, block}) {
      std::array<ContactGeometry, block> g;
      std::array<SscmHistory, block> h_scalar, h_block;
      std::array<const SscmHistory*, block> h_pointer;
      std::array<Result, block> r_block;
      std::array<double, block> angle{};
      int virgin_beyond_delta_c = 0;
      int sliding = 0, sticking = 0;  // evaluations with the shear spring on the Coulomb cone, and off it
      for (std::size_t k = 0; k < n; ++k) {
        g[k] = pair_geometry(0.0, {}, 1e-8, (0.6 + 0.8 * unit(rng)) * kRadius,
                             k % 5 == 0 ? 0.0 : (0.6 + 0.8 * unit(rng)) * kRadius);
        h_scalar[k] = h_block[k] = SscmLaw::fresh_history(rng());
      }
      for (int step = 0; step < 3000; ++step) {
        for (std::size_t k = 0; k < n; ++k) {
          const double draw = unit(rng);
          double increment = 1e-12 * std::pow(1e3, unit(rng));  // m, loading, 1e-12 to 1e-9
          if (draw < 0.02)
            increment = 2e-7 * unit(rng);  // a jump
          else if (draw < 0.12)
            increment = -3e-9 * unit(rng);  // unloading
          g[k].overlap = std::clamp(g[k].overlap + increment, -1e-7, 4e-6);
          angle[k] += 1e-3 * (unit(rng) - 0.5);
          g[k].normal = {std::cos(angle[k]), std::sin(angle[k]), 0.0};
          g[k].relative_velocity = {1e-3 * (unit(rng) - 0.5), 1e-2 * (unit(rng) - 0.5),
                                    1e-2 * (unit(rng) - 0.5)};
          h_pointer[k] = &h_block[k];
        }
        // A contact whose overlap is not positive is open: the engine does not call the law.
        std::array<ContactGeometry, block> touching;
        std::array<std::size_t, block> index;
        std::size_t m = 0;
        for (std::size_t k = 0; k < n; ++k)
          if (g[k].overlap > 0.0) {
            touching[m] = g[k];
            h_pointer[m] = &h_block[k];
            index[m++] = k;
          }
        SscmLaw::evaluate_block(p, std::span(touching.data(), m), std::span(h_pointer.data(), m),
                                std::span(r_block.data(), m));
        for (std::size_t c = 0; c < m; ++c) {
          const std::size_t k = index[c];
          const Result r = SscmLaw::evaluate(p, g[k], h_scalar[k]);
          ASSERT_EQ(r_block[c].normal_force, r.normal_force) << "step " << step << ", contact " << k;
          ASSERT_EQ(r_block[c].normal_stiffness, r.normal_stiffness);
          ASSERT_EQ(r_block[c].tangential_force.x, r.tangential_force.x);
          ASSERT_EQ(r_block[c].tangential_force.y, r.tangential_force.y);
          ASSERT_EQ(r_block[c].tangential_force.z, r.tangential_force.z);
          ASSERT_EQ(r_block[c].history.clay_thickness_change, r.history.clay_thickness_change);
          ASSERT_EQ(r_block[c].history.max_normal_force, r.history.max_normal_force);
          ASSERT_EQ(r_block[c].history.shear_stiffness, r.history.shear_stiffness);
          ASSERT_EQ(r_block[c].history.shear_displacement.x, r.history.shear_displacement.x);
          ASSERT_EQ(r_block[c].history.shear_displacement.y, r.history.shear_displacement.y);
          ASSERT_EQ(r_block[c].history.shear_displacement.z, r.history.shear_displacement.z);
          ASSERT_EQ(r_block[c].history.i_is_indented, r.history.i_is_indented);
          // A virgin solve (the film compacted further) whose root lies beyond delta_c: the
          // stiffening branch of the solvers was taken.
          if (r.history.clay_thickness_change > h_scalar[k].clay_thickness_change &&
              g[k].overlap - r.history.clay_thickness_change > p.delta_c)
            ++virgin_beyond_delta_c;
          // On the cone |F_t| = mu F_n to a few roundings; |F_t| below it by more is sticking.
          const double cap = p.mu * r.normal_force, shear = norm(r.tangential_force);
          if (cap > 0.0 && std::abs(shear - cap) <= 1e-12 * cap)
            ++sliding;
          else if (shear < cap)
            ++sticking;
          h_scalar[k] = r.history;
          h_block[k] = r_block[c].history;
        }
      }
      // The paths did load the film: the solves were exercised, not only the elastic branch, and
      // on both branches of eq. 1.
      for (std::size_t k = 0; k < n; ++k)
        EXPECT_GT(h_scalar[k].clay_thickness_change, 0.0) << "contact " << k;
      EXPECT_GT(virgin_beyond_delta_c, 100);
      // Both sides of the Coulomb cap (a select in the two lanes of the incremental forms); sliding
      // counts only contacts with a normal force (measured 543-996 per form).
      EXPECT_GT(sliding, 300);
      EXPECT_GT(sticking, 1000);
    }
  }
}

// The defaults are Table 1's 21.5 % row, as the correlations' calibration table prints it.
TEST(SscmParameters, DefaultsAreTable1Row215) {
  const contact::PaperParams defaults;
  const contact::CalibrationPoint row = contact::table1()[1];
  ASSERT_EQ(row.porosity, 0.215);
  EXPECT_EQ(defaults.C_el_table, row.C_el_table);
  EXPECT_EQ(defaults.T_c_um, row.T_c_um);
  EXPECT_EQ(defaults.kappa, row.kappa);
  EXPECT_EQ(defaults.delta_c_um, row.delta_c_um);
  EXPECT_EQ(defaults.mu, row.mu);
  EXPECT_EQ(defaults.E_g_GPa, kTable1_215.E_g_GPa);
  EXPECT_EQ(defaults.R_r, kTable1_215.R_r);
  EXPECT_EQ(defaults.k_r, kTable1_215.k_r);
  EXPECT_EQ(defaults.gamma, kTable1_215.gamma);
  EXPECT_EQ(defaults.K_IC_MPa_sqrt_m, kTable1_215.K_IC_MPa_sqrt_m);
  EXPECT_EQ(defaults.clay_reference_stress_MPa, 1.0);
}

}  // namespace
}  // namespace dem::test
