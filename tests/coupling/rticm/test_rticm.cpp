// Tests of the RTiCM class (coupling/surrogates/rticm/rticm.hpp; Pruiksma et al. 2015, NAM 2021
// parameters): against an independent long-double RK4 integration, the instantaneous (elastic)
// limit, the constant-rate isotach asymptote, the reference isotach, exact rollback, the domain
// guard and parameter validation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "coupling/surrogates/rticm/rticm.hpp"

namespace {

using sscm::rticm::Parameters;
using sscm::rticm::Rticm;
using sscm::rticm::seconds_per_year;
using sscm::rticm::State;

constexpr double year = seconds_per_year;

bool bitwise_equal(const State& a, const State& b) { return std::memcmp(&a, &b, sizeof(State)) == 0; }

// ---- independent reference --------------------------------------------------------------------
// Written from the paper's equations with the STRESS as the unknown (the class integrates eps_i),
// in long double, fixed-step classical RK4:
//   d sigma/dt = (deps/dt - deps_i/dt) / c_md,
//   deps_i/dt  = sigmadot_ref (c_m - c_md) (c_m/c_mref)^(-1/b),  c_m = (eps + c_mref sigma_ref)/sigma,
// with eps(t) piecewise linear between the step ends, as the class assumes.
struct Reference {
  long double c_md, c_mref, sigma_ref, rate, b;
  long double sigma, eps;

  explicit Reference(const Parameters& p)
      : c_md(p.c_md()),
        c_mref(p.c_mref()),
        sigma_ref(p.sigma_ref_MPa),
        rate(p.sigma_ref_rate_MPa_per_yr),
        b(p.b),
        sigma(p.sigma_ref_MPa),
        eps(0) {}

  long double sigma_rate(long double s, long double e, long double edot) const {
    const long double c_m = (e + c_mref * sigma_ref) / s;
    const long double creep = rate * (c_m - c_md) * std::pow(c_m / c_mref, -1.0L / b);
    return (edot - creep) / c_md;
  }
  // One strain-driven step of h years to eps_end, with n RK4 sub-steps.
  void step(long double eps_end, long double h, int n) {
    const long double edot = (eps_end - eps) / h, dt = h / n, e0 = eps;
    for (int k = 0; k < n; ++k) {
      const long double t = k * dt;
      const long double k1 = sigma_rate(sigma, e0 + edot * t, edot);
      const long double k2 = sigma_rate(sigma + 0.5L * dt * k1, e0 + edot * (t + 0.5L * dt), edot);
      const long double k3 = sigma_rate(sigma + 0.5L * dt * k2, e0 + edot * (t + 0.5L * dt), edot);
      const long double k4 = sigma_rate(sigma + dt * k3, e0 + edot * (t + dt), edot);
      sigma += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    eps = eps_end;
  }
  long double eps_inelastic() const { return eps - c_md * (sigma - sigma_ref); }
};

// The strain path (h in years, eps at the end): ~0.1 MPa/yr loading for a decade, a 10-year hold
// (relaxation), a fast 2e-4 strain step over one day (+5 MPa, creep accelerated ~20x), 31 years of
// hold, an unloading year, and 20 more years of loading: 72 years, short and long steps.
struct Segment {
  double h_yr, eps_end;
};
std::vector<Segment> strain_path() {
  std::vector<Segment> path;
  double eps = 0;
  for (int i = 0; i < 10; ++i) path.push_back({1.0, eps += 5e-6});
  for (int i = 0; i < 2; ++i) path.push_back({5.0, eps});
  path.push_back({1.0 / 365.25, eps += 2e-4});
  path.push_back({0.1, eps});
  path.push_back({0.9, eps});
  for (int i = 0; i < 3; ++i) path.push_back({10.0, eps});
  path.push_back({1.0, eps -= 5e-5});
  for (int i = 0; i < 20; ++i) path.push_back({1.0, eps += 5e-6});
  return path;
}

TEST(Rticm, MatchesIndependentRk4OverSevenDecades) {
  const Parameters p;
  Rticm model(p);
  Reference ref(p);
  double max_sigma_err = 0, max_eps_i_err = 0, bound_eps_i = 0;
  long cvode_steps = 0;
  double last_sigma = p.sigma_ref_MPa;
  for (const Segment& s : strain_path()) {
    model.step(s.eps_end, s.h_yr * year);
    // RK4 error per unit time ~ (lambda dt)^4 lambda / 120 with the stiffest rate here
    // lambda <~ 2/yr (after the fast strain step): dt <= 10 yr / 20000 gives < 1e-13 relative,
    // far below what is tested.
    ref.step(s.eps_end, s.h_yr, 20000);
    max_sigma_err = std::max(max_sigma_err, std::abs(model.sigma_MPa() - static_cast<double>(ref.sigma)));
    max_eps_i_err =
        std::max(max_eps_i_err, std::abs(model.eps_inelastic() - static_cast<double>(ref.eps_inelastic())));
    // CVODE keeps each internal step's local error estimate below rtol |eps_i| + atol (WRMS <= 1).
    // The ODE is contractive (d f/d eps_i < 0 on the isotachs used), so local errors do not grow:
    // the global error is at most their sum; a factor 10 covers the error estimate's own
    // inaccuracy (tolerance proportionality is not exact).
    cvode_steps += model.last_step_stats().internal_steps;
    bound_eps_i += 10.0 * model.last_step_stats().internal_steps *
                   (p.rtol * std::abs(model.eps_inelastic()) + p.atol_strain);
    last_sigma = model.sigma_MPa();
  }
  std::cout << "[ RTiCM vs RK4 ] max |d sigma| = " << max_sigma_err
            << " MPa, max |d eps_i| = " << max_eps_i_err << ", error bound on eps_i " << bound_eps_i << " ("
            << cvode_steps << " CVODE steps), final sigma " << last_sigma << " MPa, eps_i "
            << model.eps_inelastic() << "\n";
  EXPECT_LE(max_eps_i_err, bound_eps_i);
  // sigma = sigma_ref + (eps - eps_i)/c_md: its error is the eps_i error over c_md.
  EXPECT_LE(max_sigma_err, bound_eps_i / p.c_md());
  // and, in absolute terms, far below anything a column would notice (1e-6 MPa = 1 Pa).
  EXPECT_NEAR(model.sigma_MPa(), static_cast<double>(ref.sigma), 1e-6);
}

TEST(Rticm, StressRelaxesAtFixedStrainAndCreepIsPositive) {
  Rticm model{Parameters{}};
  model.step(1e-4, 1.0);  // instantaneous load: above the reference isotach, faster creep
  double sigma = model.sigma_MPa(), eps_i = model.eps_inelastic();
  for (int i = 0; i < 10; ++i) {
    model.step(1e-4, 5 * year);
    EXPECT_LT(model.sigma_MPa(), sigma);
    EXPECT_GT(model.eps_inelastic(), eps_i);
    EXPECT_GT(model.inelastic_rate_per_s(), 0.0);
    sigma = model.sigma_MPa();
    eps_i = model.eps_inelastic();
  }
}

// A strain step over 1 s: the creep it allows is sigmadot_ref (c_m - c_md)(c_m/c_mref)^(-1/b) ~
// 5 x 1.3e-9 /yr x 3e-8 yr ~ 2e-16 of strain against 1e-4 applied, so d sigma = d eps / c_md to
// ~1e-12 relative; tested to 1e-6 as the brief asks. The consistent tangent is 1/c_md there too.
TEST(Rticm, InstantaneousLimitIsElastic) {
  const Parameters p;
  Rticm model(p);
  const double d_eps = 1e-4;
  model.step(d_eps, 1.0);
  const double expected = d_eps / p.c_md();
  const double d_sigma = model.sigma_MPa() - p.sigma_ref_MPa;
  std::cout << "[ instantaneous ] relative error of d sigma " << std::abs(d_sigma - expected) / expected
            << ", of the tangent " << std::abs(model.tangent_MPa() * p.c_md() - 1.0) << "\n";
  EXPECT_NEAR(d_sigma / expected, 1.0, 1e-6);
  EXPECT_NEAR(model.tangent_MPa() * p.c_md(), 1.0, 1e-6);
}

// The consistent tangent against a central difference of two whole steps (a long, creeping one).
TEST(Rticm, TangentIsTheStepDerivative) {
  const Parameters p;
  Rticm model(p);
  model.step(2e-5, 2 * year);
  const State start = model.state();
  const double eps_end = 5e-5, h = 10 * year, de = 1e-7;
  model.step(eps_end, h);
  const double tangent = model.tangent_MPa();
  model.set_state(start);
  model.step(eps_end + de, h);
  const double up = model.sigma_MPa();
  model.set_state(start);
  model.step(eps_end - de, h);
  const double down = model.sigma_MPa();
  const double fd = (up - down) / (2 * de);
  std::cout << "[ tangent ] consistent " << tangent << " MPa, central difference " << fd << " MPa (rel "
            << std::abs(tangent / fd - 1) << "), elastic " << 1 / p.c_md() << " MPa\n";
  // The central difference has truncation error O(de^2 sigma''') (negligible: sigma is smooth on
  // the scale of 1e-7 strain) and round-off/integration noise ~ rtol-level stress errors
  // (~1e-9 MPa) over 2e-7: ~5e-3 MPa against ~2e4 MPa: 1e-6 relative. Tested to 1e-5.
  EXPECT_NEAR(tangent / fd, 1.0, 1e-5);
  EXPECT_LT(tangent, 1 / p.c_md());  // creep during the step softens it
}

// Constant-rate asymptote. With E = eps + c_mref sigma_ref = c_m sigma (definition of c_m):
//   dE/dt = deps/dt = c_md sigmadot + sigmadot_ref (c_m - c_md)(c_m/c_mref)^(-1/b).
// Steady state on an isotach (c_m constant) means deps/dt = c_m sigmadot; equating,
//   (c_m - c_md) sigmadot = sigmadot_ref (c_m - c_md)(c_m/c_mref)^(-1/b)
//   => c_m = c_mref (sigmadot/sigmadot_ref)^(-b)          (constant stress rate sigmadot).
// Under a constant STRAIN rate epsdot the same steady state has sigmadot = epsdot/c_m, so
//   c_m = c_mref (epsdot/(c_m sigmadot_ref))^(-b)  =>  c* = [c_mref (epsdot/sigmadot_ref)^(-b)]^(1/(1-b)).
// Approach: dc_m/dt = (epsdot - c_m sigmadot)/sigma with sigmadot = (epsdot - creep(c_m))/c_md
// depends on t only through sigma, so in x = ln sigma the equation is autonomous,
//   dc_m/dx = epsdot/sigmadot(c_m) - c_m,
// and the approach is set by the stress RATIO travelled, not by the time or the rate. Two phases:
// (1) while creep is negligible (c_m well above c*) sigmadot ~ epsdot/c_md and
//     c_m - c_md ~ e^(-x): from c_mref - c_md = 0.4 C_m to c* - c_md = 0.275 C_m takes
//     ln(0.4/0.275) = 0.37, i.e. sigma 35 -> ~51 MPa (150 years at ~0.1 MPa/yr);
// (2) linearising at c*: d(dc)/dx = -lambda dc, lambda = (c* - c_md)(1/b - 1)/c_md (= 32.1 here),
//     the deviation decays like sigma^(-lambda).
// Driven for 400 years (sigma 35 -> ~81 MPa; "decades" is not enough: the ratio matters), a
// deviation of ~1e-3 on entering phase (2) at ~56 MPa is left at ~1e-3 (81/56)^-32 ~ 5e-9: c_m is
// tested to 1e-7. sigmadot = epsdot/c_m is more sensitive to c_m, by
// d ln sigmadot/d ln c_m = (c* - c_md)/(b c_md) - c*/c_md = 31: tested to 4e-6. The measured
// decay exponent between years 250 and 350 (deviations ~4e-6 and ~4e-8, far above CVODE's ~1e-10)
// is tested against lambda to 1 %.
TEST(Rticm, ConstantStrainRateApproachesTheIsotachAsymptote) {
  const Parameters p;
  Rticm model(p);
  const double eps_rate_per_yr = 6.75e-6;  // -> sigmadot* ~ 0.1 MPa/yr
  const double c_star =
      std::pow(p.c_mref() * std::pow(eps_rate_per_yr / p.sigma_ref_rate_MPa_per_yr, -p.b), 1.0 / (1.0 - p.b));
  const double sigma_rate_star = eps_rate_per_yr / c_star;
  const double lambda = (c_star - p.c_md()) * (1.0 / p.b - 1.0) / p.c_md();
  double sigma_prev = 0, dev_250 = 0, dev_350 = 0, sigma_250 = 0, sigma_350 = 0;
  for (int year_index = 1; year_index <= 400; ++year_index) {
    sigma_prev = model.sigma_MPa();
    model.step(eps_rate_per_yr * year_index, year);
    if (year_index == 250) dev_250 = model.c_m() / c_star - 1, sigma_250 = model.sigma_MPa();
    if (year_index == 350) dev_350 = model.c_m() / c_star - 1, sigma_350 = model.sigma_MPa();
  }
  const double sigma_rate = model.sigma_MPa() - sigma_prev;  // MPa over the last year
  const double lambda_measured = std::log(dev_250 / dev_350) / std::log(sigma_350 / sigma_250);
  std::cout << "[ asymptote ] c* = " << c_star << " /MPa, c_m = " << model.c_m() << " (rel "
            << std::abs(model.c_m() / c_star - 1) << "); sigmadot* = " << sigma_rate_star
            << " MPa/yr, last-year rate " << sigma_rate << " (rel "
            << std::abs(sigma_rate / sigma_rate_star - 1) << "), sigma " << model.sigma_MPa()
            << " MPa; decay exponent " << lambda_measured << " (derived " << lambda << ")\n";
  EXPECT_NEAR(model.c_m() / c_star, 1.0, 1e-7);
  EXPECT_NEAR(sigma_rate / sigma_rate_star, 1.0, 4e-6);
  // The stress-rate form of the same law holds at the late state: c_m = c_mref (sigmadot/sigmadot_ref)^(-b)
  // (b x 4e-6 from the rate's error on top of c_m's).
  EXPECT_NEAR(model.c_m() / (p.c_mref() * std::pow(sigma_rate / p.sigma_ref_rate_MPa_per_yr, -p.b)), 1.0,
              1e-7);
  EXPECT_NEAR(lambda_measured / lambda, 1.0, 1e-2);
}

// Loading at the reference rate from the reference state keeps the state on the reference
// isotach: with c_m = c_mref the creep rate is sigmadot_ref (c_mref - c_md), the strain rate
// c_mref sigmadot_ref, so sigmadot = (c_mref - (c_mref - c_md)) sigmadot_ref / c_md = sigmadot_ref
// and dc_m/dt = (epsdot - c_m sigmadot)/sigma = 0 exactly. Only integration error moves c_m:
// ~rtol per step, so 1e-8 relative over 100 steps is a generous bound.
TEST(Rticm, ReferenceRateStaysOnTheReferenceIsotach) {
  const Parameters p;
  Rticm model(p);
  const double eps_rate_per_yr = p.c_mref() * p.sigma_ref_rate_MPa_per_yr;
  double max_dev = 0;
  for (int k = 1; k <= 100; ++k) {  // 1000 years
    model.step(eps_rate_per_yr * 10.0 * k, 10 * year);
    max_dev = std::max(max_dev, std::abs(model.c_m() / p.c_mref() - 1));
  }
  const double sigma_rate = (model.sigma_MPa() - p.sigma_ref_MPa) / 1000.0;
  std::cout << "[ reference isotach ] max |c_m/c_mref - 1| = " << max_dev << ", stress rate rel error "
            << std::abs(sigma_rate / p.sigma_ref_rate_MPa_per_yr - 1) << "\n";
  EXPECT_LE(max_dev, 1e-8);
  EXPECT_NEAR(sigma_rate / p.sigma_ref_rate_MPa_per_yr, 1.0, 1e-6);
}

// Rollback: the state is plain doubles and CVODE restarts from it at every step, so a restored
// state steps bitwise like the original, whatever ran in between, in this object or a fresh one.
TEST(Rticm, RollbackIsBitwise) {
  const Parameters p;
  Rticm model(p);
  for (int k = 1; k <= 5; ++k) model.step(1e-5 * k, year);
  const State saved = model.state();
  model.step(8e-5, 3 * year);
  const State first = model.state();
  model.set_state(saved);
  model.step(2e-4, 0.5 * year);  // a different step in between
  model.set_state(saved);
  model.step(8e-5, 3 * year);
  EXPECT_TRUE(bitwise_equal(model.state(), first));
  Rticm fresh(p);
  fresh.set_state(saved);
  fresh.step(8e-5, 3 * year);
  EXPECT_TRUE(bitwise_equal(fresh.state(), first));
}

// The domain: RTiCM is defined for compressive effective stress. Unloading to tension fails
// with a message, and a failed step leaves the state as it was.
TEST(Rticm, TensileStepIsRefusedAndLeavesStateUnchanged) {
  const Parameters p;
  Rticm model(p);
  model.step(1e-5, year);
  const State before = model.state();
  const double tensile = -p.c_md() * p.sigma_ref_MPa - 1e-4;
  try {
    model.step(tensile, year);
    FAIL() << "expected StepFailure";
  } catch (const sscm::rticm::StepFailure& e) {
    EXPECT_NE(std::string(e.what()).find("tensile"), std::string::npos) << e.what();
    EXPECT_EQ(e.cause, sscm::rticm::StepFailure::Cause::outside_domain);  // the law's domain, not CVODE
  }
  EXPECT_TRUE(bitwise_equal(model.state(), before));
  EXPECT_THROW(model.step(std::nan(""), year), std::invalid_argument);
  EXPECT_THROW(model.step(1e-5, 0.0), std::invalid_argument);
  State bad = before;
  bad.sigma_MPa = std::nan("");
  EXPECT_THROW(model.set_state(bad), std::invalid_argument);
}

TEST(Rticm, InvalidParametersNameTheParameterAndRange) {
  struct Case {
    const char* name;
    void (*spoil)(Parameters&);
  };
  const Case cases[] = {
      {"C_m_per_MPa", [](Parameters& p) { p.compressibility_per_MPa = -1e-4; }},
      {"cmd_factor", [](Parameters& p) { p.cmd_factor = 0.0; }},
      {"cmref_factor", [](Parameters& p) { p.cmref_factor = 0.3; }},  // below cmd_factor
      {"b", [](Parameters& p) { p.b = 0.0; }},
      {"sigma_ref_rate_MPa_per_yr", [](Parameters& p) { p.sigma_ref_rate_MPa_per_yr = -1.0; }},
      {"sigma_v0_MPa", [](Parameters& p) { p.sigma_ref_MPa = std::nan(""); }},
      {"rtol", [](Parameters& p) { p.rtol = 0.1; }},
      {"atol_strain", [](Parameters& p) { p.atol_strain = 0.0; }},
  };
  for (const Case& c : cases) {
    Parameters p;
    c.spoil(p);
    try {
      Rticm model(p);
      ADD_FAILURE() << "no exception for a bad " << c.name;
    } catch (const sscm::rticm::InvalidParameter& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(c.name), std::string::npos) << msg;
      EXPECT_NE(msg.find("must be in"), std::string::npos) << msg;
    }
  }
}

}  // namespace
