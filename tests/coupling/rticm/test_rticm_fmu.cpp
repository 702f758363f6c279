// The RTiCM FMU as an importer sees it (dlopen the packaged .so, value references from the
// generated modelDescription.xml): its steps equal the Rticm class's to the last bit (same code,
// same operations), the derived outputs follow their closed forms, a tensile step is discarded
// with a message and status 6 (outside_domain) readable in stepFailed, a bad parameter is an
// error with a message, and FMU states roll back and serialise into a fresh instance bitwise.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "coupling/schema/point_variables.hpp"
#include "coupling/surrogates/rticm/rticm.hpp"
#include "fmu_api.hpp"

namespace {

const std::string so_path = SSCM_RTICM_SO;
const std::string fmu_dir = SSCM_RTICM_FMU_DIR;
constexpr double year = sscm::rticm::seconds_per_year;
using sscm::schema::PointStatus;

class Fmi2Rticm : public sscm_test::FmuTest {
 protected:
  Fmi2Rticm() : FmuTest(so_path, fmu_dir) {}

  fmi2Status step(fmi2Component c, double t, double h, double eps) {
    EXPECT_EQ(set(c, "eps_zz", eps), fmi2OK);
    return api.DoStep(c, t, h, fmi2True);
  }
  std::vector<double> outputs(fmi2Component c) {
    return get_reals(c, {"sigma_zz_MPa", "sigma_xx_MPa", "sigma_yy_MPa", "eps_vol", "porosity_current",
                         "tangent_zz_MPa", "eps_inelastic", "c_m_per_MPa"});
  }
};

// Defaults of the FMU = defaults of the class (NAM 2021). Each FMU step runs Rticm::step with the
// same arguments, so stresses and strains agree exactly (EXPECT_EQ on doubles); the lateral
// stress and porosity follow sigma_h0 + nu/(1-nu)(sigma_zz - sigma_v0) and
// 1 - (1 - phi0)/(1 - eps), evaluated in the same order (EXPECT_DOUBLE_EQ).
TEST_F(Fmi2Rticm, StepsEqualTheRticmClass) {
  fmi2Component c = initialised();
  EXPECT_EQ(get(c, "sigma_zz_MPa"), 35.0);
  EXPECT_EQ(get(c, "sigma_xx_MPa"), 22.0);
  sscm::rticm::Rticm reference{sscm::rticm::Parameters{}};
  EXPECT_EQ(get(c, "tangent_zz_MPa"), reference.tangent_MPa());
  double t = 0.0;
  for (int k = 1; k <= 10; ++k) {
    const double eps = 1e-5 * k, h = k == 5 ? 1.0 : year;  // one 1-second step among years
    ASSERT_EQ(step(c, t, h, eps), fmi2OK) << "step " << k;
    t += h;
    reference.step(eps, h);
    const double sigma = reference.sigma_MPa();
    EXPECT_EQ(get(c, "sigma_zz_MPa"), sigma);
    EXPECT_EQ(get(c, "tangent_zz_MPa"), reference.tangent_MPa());
    EXPECT_EQ(get(c, "eps_inelastic"), reference.eps_inelastic());
    EXPECT_EQ(get(c, "c_m_per_MPa"), reference.c_m());
    EXPECT_DOUBLE_EQ(get(c, "sigma_xx_MPa"), 22.0 + 0.2 / 0.8 * (sigma - 35.0));
    EXPECT_DOUBLE_EQ(get(c, "sigma_yy_MPa"), 22.0 + 0.2 / 0.8 * (sigma - 35.0));
    EXPECT_EQ(get(c, "eps_vol"), eps);
    EXPECT_DOUBLE_EQ(get(c, "porosity_current"), 1.0 - (1.0 - 0.215) / (1.0 - eps));
  }
  const fmi2ValueReference ints[] = {md["status"], md["tangent_is_exact"]};
  fmi2Integer iv[2] = {-1, -1};
  ASSERT_EQ(api.GetInteger(c, ints, 2, iv), fmi2OK);
  EXPECT_EQ(iv[0], static_cast<fmi2Integer>(PointStatus::ok));
  EXPECT_EQ(iv[1], 1);  // CVODE's sensitivity tangent, not a secant
  // A continuum law reports no DEM quantities (zeros would read as measurements).
  for (const char* dem_only : {"broken_grains", "contacts", "unbalanced_ratio", "inertial_number"})
    EXPECT_EQ(md.vr.count(dem_only), 0u) << dem_only;
}

// The discard keeps what the model wrote: in stepFailed the master reads status (FMI 2.0 allows
// fmi2GetInteger there) and maps it onto a refusal; the stresses still describe the last
// accepted step, since a failed Rticm::step leaves the state unchanged.
TEST_F(Fmi2Rticm, TensileStepIsDiscardedWithAReason) {
  fmi2Component c = initialised();
  ASSERT_EQ(step(c, 0.0, year, 1e-5), fmi2OK);
  const auto accepted = outputs(c);
  fmi2FMUstate s = nullptr;
  ASSERT_EQ(api.GetFMUstate(c, &s), fmi2OK);
  EXPECT_EQ(step(c, year, year, -0.01), fmi2Discard);
  EXPECT_TRUE(logged("tensile"));
  const fmi2Integer st = get_integer(c, "status");
  EXPECT_EQ(st, static_cast<fmi2Integer>(PointStatus::outside_domain));
  EXPECT_EQ(sscm::schema::refusal_of(static_cast<PointStatus>(st)), sscm::schema::Refusal::cut_increment);
  EXPECT_TRUE(bitwise_equal(outputs(c), accepted));
  // Restoring the saved state brings status back to ok with everything else.
  ASSERT_EQ(api.SetFMUstate(c, s), fmi2OK);
  ASSERT_EQ(api.FreeFMUstate(c, &s), fmi2OK);
  EXPECT_EQ(get_integer(c, "status"), static_cast<fmi2Integer>(PointStatus::ok));
  EXPECT_EQ(step(c, year, year, 2e-5), fmi2OK);
}

TEST_F(Fmi2Rticm, BadParameterIsAnErrorNamingIt) {
  fmi2Component c = instantiate();
  ASSERT_NE(c, nullptr);
  ASSERT_EQ(api.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
  ASSERT_EQ(api.EnterInitializationMode(c), fmi2OK);
  ASSERT_EQ(set(c, "cmref_factor", 0.3), fmi2OK);  // inside [min, max], below cmd_factor = 0.4
  EXPECT_EQ(api.ExitInitializationMode(c), fmi2Error);
  EXPECT_TRUE(logged("cmref_factor must be in"));
}

TEST_F(Fmi2Rticm, StateRollsBackAndSerialisesBitwise) {
  fmi2Component a = initialised("a");
  for (int k = 1; k <= 3; ++k) ASSERT_EQ(step(a, (k - 1) * year, year, 2e-5 * k), fmi2OK);
  fmi2FMUstate s = nullptr;
  ASSERT_EQ(api.GetFMUstate(a, &s), fmi2OK);
  ASSERT_EQ(step(a, 3 * year, 2 * year, 9e-5), fmi2OK);
  const auto first = outputs(a);
  ASSERT_EQ(api.SetFMUstate(a, s), fmi2OK);
  ASSERT_EQ(step(a, 3 * year, 0.5 * year, 3e-4), fmi2OK);  // something else in between
  ASSERT_EQ(api.SetFMUstate(a, s), fmi2OK);
  ASSERT_EQ(step(a, 3 * year, 2 * year, 9e-5), fmi2OK);
  EXPECT_TRUE(bitwise_equal(outputs(a), first));

  size_t size = 0;
  ASSERT_EQ(api.SerializedFMUstateSize(a, s, &size), fmi2OK);
  std::vector<fmi2Byte> bytes(size);
  ASSERT_EQ(api.SerializeFMUstate(a, s, bytes.data(), size), fmi2OK);
  ASSERT_EQ(api.FreeFMUstate(a, &s), fmi2OK);
  fmi2Component b = instantiate("b");
  ASSERT_NE(b, nullptr);
  fmi2FMUstate sb = nullptr;
  ASSERT_EQ(api.DeSerializeFMUstate(b, bytes.data(), bytes.size(), &sb), fmi2OK);
  ASSERT_EQ(api.SetFMUstate(b, sb), fmi2OK);
  ASSERT_EQ(api.FreeFMUstate(b, &sb), fmi2OK);
  ASSERT_EQ(step(b, 3 * year, 2 * year, 9e-5), fmi2OK);
  EXPECT_TRUE(bitwise_equal(outputs(b), first));
}

}  // namespace
