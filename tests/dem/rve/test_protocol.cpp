// The uniaxial-strain depletion protocol's compaction rate (dem/rve/protocol.cpp; Mehranpour et
// al. 2021, section 5): axial strain per bar of the *measured* axial effective-stress change
// between the in-situ equilibrium and the last one. Each equilibrium is within the stress
// tolerance tol of its target, so with end errors e_0, e_n (|e| <= tol sigma_target)
//   rate_target / rate_measured = (Delta sigma_target + e_n - e_0) / Delta sigma_target,
//   |rate_measured / rate_target - 1| <= tol (sigma_0 + sigma_n) / (Delta sigma_target - tol (sigma_0 + sigma_n)),
// which goes to zero with tol: the measured-stress rate equals the target-stress rate in the
// limit of zero tolerance (tolerance 0 itself is no equilibrium a servo can reach).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "dem/rve/protocol.hpp"
#include "dem/rve/rve.hpp"
#include "small_case.hpp"

namespace dem::rve {
namespace {

// The value of `key` in a JsonObject (a number or an array of numbers); empty when absent.
std::vector<double> json_numbers(const io::JsonObject& o, const std::string& key) {
  const auto it = o.json().find(key);
  if (it == o.json().end()) return {};
  if (!it->is_array()) return {it->get<double>()};
  return it->get<std::vector<double>>();
}

struct Rates {
  double measured = 0.0, target = 0.0, largest_error = 0.0;  // per bar, per bar, MPa
  std::vector<double> sigma, sigma_target, strain;            // MPa, MPa, 1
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
  r.measured = json_numbers(res.results, "compaction_rate_per_bar").at(0);
  r.target = json_numbers(res.results, "compaction_rate_per_bar_target_stress").at(0);
  r.largest_error = json_numbers(res.results, "largest_axial_stress_error_MPa").at(0);
  r.sigma = json_numbers(res.results, "sigma1_MPa");
  r.sigma_target = json_numbers(res.results, "sigma1_target_MPa");
  r.strain = json_numbers(res.results, "axial_strain_from_in_situ");
  EXPECT_EQ(r.sigma.size(), 3u);
  EXPECT_EQ(r.sigma_target.size(), r.sigma.size());
  std::printf("tolerance %g: rate %.9e (measured) %.9e (target), largest error %.3e MPa, %lld steps\n", tolerance,
              r.measured, r.target, r.largest_error, static_cast<long long>(rve.state().steps));
  return r;
}

void expect_consistent(const Rates& r, double tolerance) {
  // The rate is the measured-stress one: 12 printed digits bound the round trip.
  const double by_measured = r.strain.back() / ((r.sigma.back() - r.sigma.front()) * 10.0);
  EXPECT_NEAR(r.measured, by_measured, 1e-10 * std::abs(by_measured));
  // The reported largest error is that of the equilibria, each within the tolerance.
  double largest = 0.0;
  for (std::size_t k = 0; k < r.sigma.size(); ++k) largest = std::max(largest, std::abs(r.sigma[k] - r.sigma_target[k]));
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
