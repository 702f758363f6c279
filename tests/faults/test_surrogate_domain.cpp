// The surrogate FMUs (sscm_linear, sscm_rticm) refuse the same strains, the same way: a step
// outside the domain they share (coupling/surrogates/uniaxial.hpp: no volume left, no pore space
// left, a tensile vertical or lateral effective stress, a strain that is not finite) is
// fmi2Discard, with status 6 (outside_domain) readable in stepFailed, the reason in the
// logStatusDiscard message, and the stresses still those of the last accepted step. And the
// glue refuses an fmi2Boolean that is neither fmi2True nor fmi2False (through the RVE FMU, the
// one with Boolean parameters; nothing is initialised, so no sample is made).
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "coupling/schema/point_variables.hpp"
#include "fmu_api.hpp"

namespace {

struct Surrogate {
  const char* name;
  const char* so;
  const char* dir;
};
// Test names and failure messages show the FMU's name, not the struct's bytes.
void PrintTo(const Surrogate& s, std::ostream* os) { *os << s.name; }

const Surrogate linear{"linear", SSCM_LINEAR_SO, SSCM_LINEAR_FMU_DIR};
const Surrogate rticm{"rticm", SSCM_RTICM_SO, SSCM_RTICM_FMU_DIR};

// One strain outside the domain and what the reason must say.
struct Case {
  const char* what;
  double eps_zz;
  const char* reason;
};

// Defaults of both FMUs: porosity 0.215, sigma_v0 35 MPa, sigma_h0 22 MPa, nu 0.2, C_m 1e-4 /MPa
// (RTiCM's direct part c_md = 0.4 C_m). eps = -0.01 extends by 1 %: sigma_zz = 35 - 0.01 / 1e-4
// = -65 MPa for the linear law, 35 - 0.01 / 4e-5 = -215 MPa for RTiCM's (elastic) direct part.
const Case cases[] = {
    {"no volume left", 1.0, "leaves no volume"},         {"far beyond the law", 1e300, "leaves no volume"},
    {"pore space closed", 0.5, "closes the pore space"}, {"extension to tension", -0.01, "stress"},
    {"not finite", HUGE_VAL, "not a finite strain"},
};

class SurrogateDomain : public sscm_test::FmuTest, public ::testing::WithParamInterface<Surrogate> {
 protected:
  SurrogateDomain() : FmuTest(GetParam().so, GetParam().dir) {}
};

TEST_P(SurrogateDomain, StrainOutsideTheDomainIsDiscardedWithTheReason) {
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    log.clear();
    fmi2Component fmu = initialised();
    ASSERT_EQ(set(fmu, "eps_zz", 1e-4), fmi2OK);
    ASSERT_EQ(api.DoStep(fmu, 0.0, 1.0, fmi2True), fmi2OK);
    const double accepted = get(fmu, "sigma_zz_MPa");
    ASSERT_EQ(set(fmu, "eps_zz", c.eps_zz), fmi2OK);
    EXPECT_EQ(api.DoStep(fmu, 1.0, 1.0, fmi2True), fmi2Discard);
    EXPECT_EQ(get_integer(fmu, "status"),
              static_cast<fmi2Integer>(sscm::schema::PointStatus::outside_domain));
    EXPECT_EQ(get(fmu, "sigma_zz_MPa"), accepted) << "the outputs describe the last accepted step";
    ASSERT_FALSE(log.empty());
    EXPECT_EQ(log.back().category, "logStatusDiscard");
    EXPECT_NE(log.back().message.find(c.reason), std::string::npos) << log.back().message;
    free(fmu);
  }
}

// sigma_h0 = 5 MPa: the lateral stress 5 + 0.25 (sigma_zz - 35) turns tensile below
// sigma_zz = 15 MPa while the vertical one is still compressive. A 1 s step to eps = -2.5e-3
// (linear: sigma_zz = 35 - 25 = 10 MPa) or -1e-3 (RTiCM, elastic in 1 s: 35 - 1e-3 / 4e-5 = 10 MPa)
// is refused for the lateral stress, by both.
TEST_P(SurrogateDomain, TensileLateralStressIsDiscarded) {
  fmi2Component fmu = instantiate();
  ASSERT_EQ(api.SetupExperiment(fmu, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
  ASSERT_EQ(api.EnterInitializationMode(fmu), fmi2OK);
  ASSERT_EQ(set(fmu, "sigma_h0_MPa", 5.0), fmi2OK);
  ASSERT_EQ(api.ExitInitializationMode(fmu), fmi2OK);
  const double eps = std::string(GetParam().name) == "linear" ? -2.5e-3 : -1e-3;
  ASSERT_EQ(set(fmu, "eps_zz", eps), fmi2OK);
  EXPECT_EQ(api.DoStep(fmu, 0.0, 1.0, fmi2True), fmi2Discard);
  EXPECT_EQ(get_integer(fmu, "status"), static_cast<fmi2Integer>(sscm::schema::PointStatus::outside_domain));
  EXPECT_EQ(get(fmu, "sigma_xx_MPa"), 5.0);
  EXPECT_TRUE(logged("lateral stress")) << (log.empty() ? "" : log.back().message);
}

// Inside the domain, next to its edge: a compaction to eps = porosity is accepted by both (no
// false refusal), with porosity_current 1 - (1 - 0.215) / (1 - 0.215) = 0 to rounding.
TEST_P(SurrogateDomain, EdgeOfThePoreSpaceIsAccepted) {
  fmi2Component fmu = initialised();
  ASSERT_EQ(set(fmu, "eps_zz", 0.215), fmi2OK);
  ASSERT_EQ(api.DoStep(fmu, 0.0, 1.0, fmi2True), fmi2OK);
  EXPECT_NEAR(get(fmu, "porosity_current"), 0.0, 1e-15);
  EXPECT_EQ(get_integer(fmu, "status"), 0);
}

INSTANTIATE_TEST_SUITE_P(BothSurrogates, SurrogateDomain, ::testing::Values(linear, rticm),
                         [](const auto& info) { return std::string(info.param.name); });

#ifdef SSCM_RVE_SO
class GlueBooleans : public sscm_test::FmuTest {
 protected:
  GlueBooleans() : FmuTest(SSCM_RVE_SO, SSCM_RVE_FMU_DIR) {}
};

TEST_F(GlueBooleans, OnlyTrueOrFalseIsABoolean) {
  fmi2Component fmu = instantiate();
  ASSERT_NE(fmu, nullptr);
  const fmi2ValueReference vr = md["use_cache"];
  const fmi2Boolean two = 2;
  EXPECT_EQ(api.SetBoolean(fmu, &vr, 1, &two), fmi2Error);
  EXPECT_TRUE(logged("use_cache = 2 is not a Boolean")) << (log.empty() ? "" : log.back().message);
  fmi2Boolean value = fmi2True;
  ASSERT_EQ(api.EnterInitializationMode(fmu), fmi2OK);  // Get* needs Initialization Mode
  ASSERT_EQ(api.GetBoolean(fmu, &vr, 1, &value), fmi2OK);
  EXPECT_EQ(value, fmi2True) << "the refused value changed nothing (start = true)";
  const fmi2Boolean no = fmi2False;
  EXPECT_EQ(api.SetBoolean(fmu, &vr, 1, &no), fmi2OK);
  ASSERT_EQ(api.GetBoolean(fmu, &vr, 1, &value), fmi2OK);
  EXPECT_EQ(value, fmi2False);
}
#endif

}  // namespace
