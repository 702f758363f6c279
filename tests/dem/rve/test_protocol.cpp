// The uniaxial-strain depletion protocol's compaction rate (dem/rve/protocol.cpp; Mehranpour et
// al. 2021, section 5): axial strain per bar of the *measured* axial effective-stress change
// between the in-situ equilibrium and the last one. Each equilibrium is within the stress
// tolerance tol of its target, so with end errors e_0, e_n (|e| <= tol sigma_target)
//   rate_target / rate_measured = (Delta sigma_target + e_n - e_0) / Delta sigma_target,
//   |rate_measured / rate_target - 1| <= tol (sigma_0 + sigma_n) / (Delta sigma_target - tol (sigma_0 +
//   sigma_n)),
// which goes to zero with tol: the measured-stress rate equals the target-stress rate in the
// limit of zero tolerance (tolerance 0 itself is no equilibrium a servo can reach).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <variant>
#include <vector>

#include "dem/rve/protocol.hpp"
#include "dem/rve/rve.hpp"
#include "small_case.hpp"

namespace dem::rve {
namespace {

struct Rates {
  double measured = 0.0, target = 0.0, largest_error = 0.0;  // per bar, per bar, MPa
  std::vector<double> sigma, sigma_target, strain;           // MPa, MPa, 1
};

Rates depletion(double tolerance) {
  RunCase rc = small_case(3, 1.0);
  rc.particle_law.K_IC = INFINITY;  // compaction only: no removals to perturb the comparison
  rc.numerics.equilibrium_stress_tolerance = tolerance;
  rc.protocol.type = ProtocolType::uniaxial_depletion;
  rc.protocol.initial_axial = 10e6;
  rc.protocol.initial_lateral = 6e6;
  rc.protocol.final_axial = 20e6;
  rc.protocol.increment = 5e6;
  Rve rve(rc);
  const ProtocolResult res = run_protocol(rve);
  EXPECT_EQ(res.status, Status::ok) << res.failed_stage;
  Rates r;
  const auto* d = std::get_if<DepletionResult>(&res.results);
  if (d == nullptr || !d->rates) {
    ADD_FAILURE() << "no depletion rates";
    return r;
  }
  r.measured = d->rates->per_bar;
  r.target = d->rates->per_bar_target_stress;
  r.largest_error = d->largest_axial_stress_error_MPa;
  r.sigma = d->sigma1_MPa;
  r.sigma_target = d->sigma1_target_MPa;
  r.strain = d->axial_strain_from_in_situ;
  EXPECT_EQ(r.sigma.size(), 3u);
  EXPECT_EQ(r.sigma_target.size(), r.sigma.size());
  std::printf("tolerance %g: rate %.9e (measured) %.9e (target), largest error %.3e MPa, %lld steps\n",
              tolerance, r.measured, r.target, r.largest_error, static_cast<long long>(rve.state().steps));
  return r;
}

void expect_consistent(const Rates& r, double tolerance) {
  // The rate is the measured-stress one, computed from the same numbers: equal bitwise.
  const double by_measured = r.strain.back() / ((r.sigma.back() - r.sigma.front()) * 10.0);
  EXPECT_EQ(r.measured, by_measured);
  // The reported largest error is that of the equilibria, each within the tolerance.
  double largest = 0.0;
  for (std::size_t k = 0; k < r.sigma.size(); ++k)
    largest = std::max(largest, std::abs(r.sigma[k] - r.sigma_target[k]));
  EXPECT_NEAR(r.largest_error, largest, 1e-9);
  EXPECT_LE(largest, tolerance * r.sigma_target.back() * (1 + 1e-9));
  // The bound of the header.
  const double ends = tolerance * (r.sigma_target.front() + r.sigma_target.back());
  const double bound = ends / (r.sigma_target.back() - r.sigma_target.front() - ends);
  EXPECT_NEAR(r.measured / r.target, 1.0, bound);
}

TEST(UniaxialDepletion, MeasuredStressRateTendsToTargetStressRate) {
  const Rates loose = depletion(1e-2);
  expect_consistent(loose, 1e-2);
  EXPECT_GT(loose.largest_error, 0.0);  // the stresses are measured, not copied from the targets
  const Rates tight = depletion(1e-4);
  expect_consistent(tight, 1e-4);
  // In the limit the two rates agree: within 3e-4 (the bound at tol 1e-4: 1e-4 (10 + 20) / 10).
  EXPECT_NEAR(tight.measured / tight.target, 1.0, 3.1e-4);
}

}  // namespace
}  // namespace dem::rve

// The triaxial peak rule (PeakWatch) on synthetic q(eps) paths, in MPa-sized numbers at
// P_c = 20 MPa, sampled every 1e-5 of axial strain as a servoed loading would be.
namespace peak_rule {

using dem::rve::PeakWatch;

constexpr double kPc = 20e6, kStep = 1e-5;

template <class Q>
PeakWatch run_path(Q q, double eps_end) {
  PeakWatch w;
  w.confining = kPc;
  for (double e = 0.0; e <= eps_end && !w.past_peak; e += kStep) w.observe(q(e), e);
  return w;
}

TEST(PeakRule, AGradualSofteningIsAPeakAfterTheStrainBeyondIt) {
  // q rises to 50 MPa at eps 0.008 and softens 10 MPa per 1 % after it: 5 % below the maximum
  // from eps 0.0105, 0.2 % beyond it from 0.010. The run ends at 0.0108, where q is still 44 MPa,
  // far above half the maximum: only the gradual rule can have fired.
  const auto q = [](double e) { return e < 0.008 ? 50e6 * e / 0.008 : 50e6 - 1e9 * (e - 0.008); };
  const PeakWatch w = run_path(q, 0.0108);
  ASSERT_TRUE(w.past_peak);
  EXPECT_FALSE(run_path(q, 0.0104).past_peak) << "not yet 5 % below the maximum";
  EXPECT_NEAR(w.q_max, 50e6, 1e3);
  EXPECT_NEAR(w.strain_at_max, 0.008, kStep);
}

TEST(PeakRule, AStartUpTransientAndARecoveredDipAreNoPeak) {
  // A servo overshoot to 22 MPa within the first 0.05 % that settles to 20 MPa (and is passed
  // within 0.2 % of strain), then a 10 % dip lasting 0.1 % of strain during the rise.
  const auto q = [](double e) {
    if (e < 5e-4) return 22e6;
    double v = 20e6 + 4e9 * (e - 5e-4);
    if (e > 0.006 && e < 0.007) v *= 0.9;
    return v;
  };
  EXPECT_FALSE(run_path(q, 0.02).past_peak);
  // The overshoot alone, falling to a third and staying there: the maximum is inside the start-up.
  EXPECT_FALSE(run_path([](double e) { return e < 5e-4 ? 30e6 : 10e6; }, 0.0015).past_peak);
}

TEST(PeakRule, ACollapseFasterThanTheStrainBeyondIsAPeak) {
  // q rises to 52 MPa at eps 0.006, then grain failures halve it within 0.05 % of strain and the
  // run ends (a breakdown) 0.1 % after the maximum: the gradual rule alone would not see it.
  const auto q = [](double e) { return e < 0.006 ? 52e6 * e / 0.006 : 52e6 - 6e10 * (e - 0.006); };
  const PeakWatch w = run_path(q, 0.007);
  ASSERT_TRUE(w.past_peak);
  EXPECT_NEAR(w.q_max, 52e6, 1e3);
  // A fall to 60 % of the maximum within that strain is not yet a collapse.
  EXPECT_FALSE(run_path([](double e) { return e < 0.006 ? 52e6 * e / 0.006 : 31.2e6; }, 0.007).past_peak);
}

TEST(PeakRule, ALargeDropFractionIsNotOverriddenByTheCollapseRule) {
  // drop_fraction 0.8: the gradual rule waits for q below 20 % of its maximum, so a fall to 40 %
  // within 0.1 % of strain (a "collapse" at the default) is no peak yet; below 20 % it is.
  const auto q = [](double e) { return e < 0.006 ? 52e6 * e / 0.006 : 20.8e6; };
  PeakWatch w;
  w.confining = kPc;
  w.drop_fraction = 0.8;
  for (double e = 0.0; e <= 0.007; e += kStep) w.observe(q(e), e);
  EXPECT_FALSE(w.past_peak);
  w.observe(10e6, 0.0071);
  EXPECT_TRUE(w.past_peak);
}

TEST(PeakRule, ReloadingAfterAnUnloadIsNoPeak) {
  // Cyclic loading: to 40 MPa at eps 0.005, unloaded (not watched) to 2 MPa at a permanent strain
  // of 0.003, reloaded stiffer: the reload starts far below half the maximum, short of its strain.
  PeakWatch w;
  w.confining = kPc;
  for (double e = 0.0; e <= 0.005; e += kStep) w.observe(40e6 * e / 0.005, e);
  for (double e = 0.003; e <= 0.0055; e += kStep) w.observe(2e6 + 38e6 * (e - 0.003) / 0.002, e);
  EXPECT_FALSE(w.past_peak);
  EXPECT_NEAR(w.q_max, 40e6 + 38e6 * 0.0005 / 0.002, 2e5);
}

}  // namespace peak_rule
