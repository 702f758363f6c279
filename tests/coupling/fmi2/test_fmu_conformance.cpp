// Conformance of the shared FMI 2.0 Co-Simulation glue, exercised through the linear surrogate
// FMU exactly as an importer sees it: dlopen the packaged .so, resolve the 34 functions by
// name, read guid and value references from the generated modelDescription.xml. Checks the
// closed form of the linear law, every misuse path (status code and a logged message, never a
// crash), and bitwise rollback / serialization into a fresh instance.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "coupling/schema/point_variables.hpp"
#include "fmu_api.hpp"

namespace {

using sscm::schema::PointStatus;
using sscm_test::FmuApi;

const std::string so_path = SSCM_LINEAR_SO;
const std::string fmu_dir = SSCM_LINEAR_FMU_DIR;

class Fmi2Linear : public sscm_test::FmuTest {
 protected:
  Fmi2Linear() : FmuTest(so_path, fmu_dir) {}

  /// Every Real output, in table order.
  std::vector<double> outputs(fmi2Component c) {
    return get_reals(
        c, {"sigma_zz_MPa", "sigma_xx_MPa", "sigma_yy_MPa", "eps_vol", "porosity_current", "tangent_zz_MPa"});
  }
};

TEST_F(Fmi2Linear, ExportsAll34FunctionsByName) {
  EXPECT_EQ(api.resolved, 34);
  EXPECT_STREQ(api.GetVersion(), "2.0");
  EXPECT_STREQ(api.GetTypesPlatform(), "default");
}

// The closed form: sigma_zz = sigma_v0 + eps / C_m, sigma_h = sigma_h0 + nu/(1-nu)(sigma_zz -
// sigma_v0), porosity = 1 - (1 - phi0)/(1 - eps). The FMU evaluates the same expressions in
// the same order, so the results are equal to the last bit (EXPECT_DOUBLE_EQ allows 4 ulp).
TEST_F(Fmi2Linear, TypicalMasterSequenceGivesTheClosedForm) {
  fmi2Component c = instantiate();
  ASSERT_NE(c, nullptr);
  ASSERT_EQ(api.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, 1.0), fmi2OK);
  ASSERT_EQ(api.EnterInitializationMode(c), fmi2OK);
  EXPECT_DOUBLE_EQ(get(c, "C_m_per_MPa"), 1e-4);
  ASSERT_EQ(api.ExitInitializationMode(c), fmi2OK);
  EXPECT_DOUBLE_EQ(get(c, "sigma_zz_MPa"), 35.0);  // eps_zz starts at 0: the in-situ state
  EXPECT_DOUBLE_EQ(get(c, "sigma_xx_MPa"), 22.0);

  const double c_m = 1e-4, sigma_v0 = 35.0, sigma_h0 = 22.0, nu = 0.2, phi0 = 0.215;
  double t = 0.0;
  for (int k = 0; k < 10; ++k) {
    const double eps = 1e-4 * (k + 1);
    ASSERT_EQ(set(c, "eps_zz", eps), fmi2OK);
    // Jittery communication points, as a master summing 0.1 produces (0.09999999999999998...).
    const double t_master = k == 1 ? 0.09999999999999998 : t;
    ASSERT_EQ(api.DoStep(c, t_master, 0.1, fmi2True), fmi2OK) << "step " << k;
    t = 0.1 * (k + 1);
    const double sigma_zz = sigma_v0 + eps / c_m;
    EXPECT_DOUBLE_EQ(get(c, "sigma_zz_MPa"), sigma_zz);
    EXPECT_DOUBLE_EQ(get(c, "sigma_xx_MPa"), sigma_h0 + nu / (1.0 - nu) * (sigma_zz - sigma_v0));
    EXPECT_DOUBLE_EQ(get(c, "sigma_yy_MPa"), sigma_h0 + nu / (1.0 - nu) * (sigma_zz - sigma_v0));
    EXPECT_DOUBLE_EQ(get(c, "eps_vol"), eps);
    EXPECT_DOUBLE_EQ(get(c, "porosity_current"), 1.0 - (1.0 - phi0) / (1.0 - eps));
    EXPECT_DOUBLE_EQ(get(c, "tangent_zz_MPa"), 1.0 / c_m);
  }
  const fmi2ValueReference ints[] = {md["status"], md["tangent_is_exact"]};
  fmi2Integer iv[2] = {-1, -1};
  EXPECT_EQ(api.GetInteger(c, ints, 2, iv), fmi2OK);
  EXPECT_EQ(iv[0], static_cast<fmi2Integer>(PointStatus::ok));
  EXPECT_EQ(iv[1], 1);  // 1/C_m is the exact derivative
  // A continuum law reports no DEM quantities (zeros would read as measurements).
  for (const char* dem_only : {"broken_grains", "contacts", "unbalanced_ratio", "inertial_number"})
    EXPECT_EQ(md.vr.count(dem_only), 0u) << dem_only;
  fmi2Real last = -1.0;
  EXPECT_EQ(api.GetRealStatus(c, fmi2LastSuccessfulTime, &last), fmi2OK);
  EXPECT_NEAR(last, 1.0, 1e-12);  // t + h of the last step
  fmi2Status st = fmi2Error;
  EXPECT_EQ(api.GetStatus(c, fmi2DoStepStatus, &st), fmi2OK);
  EXPECT_EQ(st, fmi2OK);
  fmi2Boolean terminated = fmi2True;
  EXPECT_EQ(api.GetBooleanStatus(c, fmi2Terminated, &terminated), fmi2OK);
  EXPECT_EQ(terminated, fmi2False);
  EXPECT_EQ(api.Terminate(c), fmi2OK);
  EXPECT_EQ(api.GetBooleanStatus(c, fmi2Terminated, &terminated), fmi2OK);
  EXPECT_EQ(terminated, fmi2True);
  EXPECT_DOUBLE_EQ(get(c, "sigma_zz_MPa"), sigma_v0 + 1e-3 / c_m);  // outputs readable after Terminate
}

TEST_F(Fmi2Linear, WrongGuidOrModelExchangeGiveNull) {
  EXPECT_EQ(api.Instantiate("x", fmi2CoSimulation, "{00000000-0000-0000-0000-000000000000}",
                            resource_uri.c_str(), &callbacks, fmi2False, fmi2False),
            nullptr);
  EXPECT_TRUE(logged("guid"));
  log.clear();
  EXPECT_EQ(api.Instantiate("x", fmi2ModelExchange, md.guid.c_str(), resource_uri.c_str(), &callbacks,
                            fmi2False, fmi2False),
            nullptr);
  EXPECT_TRUE(logged("Co-Simulation"));
  EXPECT_EQ(api.Instantiate("x", fmi2CoSimulation, nullptr, nullptr, &callbacks, fmi2False, fmi2False),
            nullptr);
  EXPECT_EQ(api.Instantiate("x", fmi2CoSimulation, md.guid.c_str(), nullptr, nullptr, fmi2False, fmi2False),
            nullptr);
}

TEST_F(Fmi2Linear, NullComponentIsAnErrorNotACrash) {
  fmi2Real x = 0;
  fmi2ValueReference vr = md["eps_zz"];
  fmi2FMUstate s = nullptr;
  fmi2Status st;
  EXPECT_EQ(api.SetupExperiment(nullptr, fmi2False, 0, 0, fmi2False, 0), fmi2Error);
  EXPECT_EQ(api.EnterInitializationMode(nullptr), fmi2Error);
  EXPECT_EQ(api.ExitInitializationMode(nullptr), fmi2Error);
  EXPECT_EQ(api.DoStep(nullptr, 0, 0.1, fmi2True), fmi2Error);
  EXPECT_EQ(api.GetReal(nullptr, &vr, 1, &x), fmi2Error);
  EXPECT_EQ(api.SetReal(nullptr, &vr, 1, &x), fmi2Error);
  EXPECT_EQ(api.GetFMUstate(nullptr, &s), fmi2Error);
  EXPECT_EQ(api.SetFMUstate(nullptr, s), fmi2Error);
  EXPECT_EQ(api.GetStatus(nullptr, fmi2DoStepStatus, &st), fmi2Error);
  EXPECT_EQ(api.Terminate(nullptr), fmi2Error);
  EXPECT_EQ(api.Reset(nullptr), fmi2Error);
  EXPECT_EQ(api.SetDebugLogging(nullptr, fmi2True, 0, nullptr), fmi2Error);
  api.FreeInstance(nullptr);  // allowed, no effect
}

TEST_F(Fmi2Linear, DoStepBeforeInitialisationIsAnError) {
  fmi2Component c = instantiate();
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(api.DoStep(c, 0.0, 0.1, fmi2True), fmi2Error);
  EXPECT_TRUE(logged("fmi2DoStep called in state instantiated"));
  ASSERT_EQ(api.EnterInitializationMode(c), fmi2OK);
  EXPECT_EQ(api.DoStep(c, 0.0, 0.1, fmi2True), fmi2Error);
  EXPECT_TRUE(logged("fmi2DoStep called in state initializationMode"));
  // Other out-of-order calls.
  EXPECT_EQ(api.SetupExperiment(c, fmi2False, 0, 0, fmi2False, 0), fmi2Error);
  EXPECT_EQ(api.EnterInitializationMode(c), fmi2Error);
  EXPECT_EQ(api.Terminate(c), fmi2Error);
  ASSERT_EQ(api.ExitInitializationMode(c), fmi2OK);
  EXPECT_EQ(api.ExitInitializationMode(c), fmi2Error);
  EXPECT_TRUE(logged("fmi2ExitInitializationMode called in state stepComplete"));
  EXPECT_EQ(api.DoStep(c, 0.0, 0.1, fmi2True), fmi2OK);  // the misuse left the instance usable
}

TEST_F(Fmi2Linear, GetBeforeInitializationModeIsAnError) {
  fmi2Component c = instantiate();
  ASSERT_NE(c, nullptr);
  const fmi2ValueReference vr = md["sigma_zz_MPa"];
  double x = 0;
  EXPECT_EQ(api.GetReal(c, &vr, 1, &x), fmi2Error);
  EXPECT_TRUE(logged("fmi2GetReal called in state instantiated"));
}

TEST_F(Fmi2Linear, FixedParameterAfterInitialisationIsAnError) {
  fmi2Component c = instantiate();
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(set(c, "C_m_per_MPa", 2e-4), fmi2OK);  // allowed in instantiated
  ASSERT_EQ(api.EnterInitializationMode(c), fmi2OK);
  EXPECT_EQ(set(c, "C_m_per_MPa", 1e-4), fmi2OK);  // and in Initialization Mode
  ASSERT_EQ(api.ExitInitializationMode(c), fmi2OK);
  EXPECT_EQ(set(c, "C_m_per_MPa", 3e-4), fmi2Error);
  EXPECT_TRUE(logged("C_m_per_MPa is a fixed parameter"));
  EXPECT_DOUBLE_EQ(get(c, "C_m_per_MPa"), 1e-4);
  EXPECT_EQ(set(c, "sigma_zz_MPa", 1.0), fmi2Error);  // an output is never set
  EXPECT_TRUE(logged("sigma_zz_MPa is not a parameter or an input"));
  EXPECT_EQ(set(c, "eps_zz", 1e-3), fmi2OK);  // inputs stay settable
}

TEST_F(Fmi2Linear, UnknownValueReferenceAndWrongTypeAreErrors) {
  fmi2Component c = initialised();
  const fmi2ValueReference bad[] = {md["eps_zz"], 987654};
  double x[2] = {0, 0};
  EXPECT_EQ(api.GetReal(c, bad, 2, x), fmi2Error);
  EXPECT_TRUE(logged("unknown value reference 987654"));
  const double in[2] = {1e-3, 1e-3};
  EXPECT_EQ(api.SetReal(c, bad, 2, in), fmi2Error);
  EXPECT_DOUBLE_EQ(get(c, "eps_zz"), 0.0);  // all or nothing: eps_zz untouched
  const fmi2ValueReference eps = md["eps_zz"];
  const fmi2Integer one = 1;
  EXPECT_EQ(api.SetInteger(c, &eps, 1, &one), fmi2Error);
  EXPECT_TRUE(logged("has another type"));
  EXPECT_EQ(api.SetBoolean(c, &eps, 1, &one), fmi2Error);
  fmi2Integer iv;
  EXPECT_EQ(api.GetInteger(c, &eps, 1, &iv), fmi2Error);
  const fmi2ValueReference status = md["status"];
  EXPECT_EQ(api.GetReal(c, &status, 1, x), fmi2Error);
  fmi2String sv;
  EXPECT_EQ(api.GetString(c, &eps, 1, &sv), fmi2Error);
  EXPECT_EQ(api.GetString(c, nullptr, 0, nullptr), fmi2OK);
}

TEST_F(Fmi2Linear, OutOfRangeValueIsAnError) {
  fmi2Component c = instantiate();
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(set(c, "poisson_ratio", 0.7), fmi2Error);
  EXPECT_TRUE(logged("variable poisson_ratio = 0.7 outside [0, 0.5]"));
  EXPECT_EQ(set(c, "porosity", -0.1), fmi2Error);
  EXPECT_EQ(set(c, "C_m_per_MPa", -1.0), fmi2Error);
  ASSERT_EQ(api.EnterInitializationMode(c), fmi2OK);
  EXPECT_DOUBLE_EQ(get(c, "poisson_ratio"), 0.2);
}

// A value inside the declared [min, max] that the model rejects (porosity = 1 is outside the
// open interval): Exit fails, the instance stays in Initialization Mode, a corrected value
// lets the next Exit succeed.
TEST_F(Fmi2Linear, FailedInitialisationCanBeRetried) {
  fmi2Component c = instantiate();
  ASSERT_NE(c, nullptr);
  ASSERT_EQ(api.EnterInitializationMode(c), fmi2OK);
  ASSERT_EQ(set(c, "porosity", 1.0), fmi2OK);
  EXPECT_EQ(api.ExitInitializationMode(c), fmi2Error);
  EXPECT_TRUE(logged("porosity must be in (0, 1)"));
  EXPECT_EQ(api.DoStep(c, 0.0, 0.1, fmi2True), fmi2Error);
  ASSERT_EQ(set(c, "porosity", 0.3), fmi2OK);
  ASSERT_EQ(api.ExitInitializationMode(c), fmi2OK);
  EXPECT_DOUBLE_EQ(get(c, "porosity_current"), 0.3);
}

TEST_F(Fmi2Linear, NonPositiveStepAndTimeMismatchAreErrors) {
  fmi2Component c = initialised();
  EXPECT_EQ(api.DoStep(c, 0.0, 0.0, fmi2True), fmi2Error);
  EXPECT_TRUE(logged("must be > 0"));
  EXPECT_EQ(api.DoStep(c, 0.0, -0.1, fmi2True), fmi2Error);
  EXPECT_EQ(api.DoStep(c, 0.5, 0.1, fmi2True), fmi2Error);
  EXPECT_TRUE(logged("differs from the FMU time"));
  EXPECT_EQ(api.DoStep(c, 1e-15, 0.1, fmi2True), fmi2OK);  // within the tolerance
  EXPECT_EQ(api.DoStep(c, 0.1 + 1e-6, 0.1, fmi2True), fmi2Error);
  EXPECT_EQ(api.DoStep(c, 0.1, 0.1, fmi2True), fmi2OK);
}

TEST_F(Fmi2Linear, UnsupportedFunctionsLogAndReturnError) {
  fmi2Component c = initialised();
  const fmi2ValueReference vr = md["sigma_zz_MPa"], vk = md["eps_zz"];
  double dv = 1, out = 0;
  fmi2Integer order = 1;
  EXPECT_EQ(api.GetDirectionalDerivative(c, &vr, 1, &vk, 1, &dv, &out), fmi2Error);
  EXPECT_TRUE(logged("providesDirectionalDerivative"));
  EXPECT_EQ(api.SetRealInputDerivatives(c, &vk, 1, &order, &dv), fmi2Error);
  EXPECT_EQ(api.GetRealOutputDerivatives(c, &vr, 1, &order, &out), fmi2Error);
  EXPECT_EQ(api.CancelStep(c), fmi2Error);
  fmi2Integer iv;
  fmi2String sv;
  EXPECT_EQ(api.GetIntegerStatus(c, fmi2DoStepStatus, &iv), fmi2Discard);
  EXPECT_EQ(api.GetStringStatus(c, fmi2PendingStatus, &sv), fmi2Discard);
  fmi2Status st;
  EXPECT_EQ(api.GetStatus(c, fmi2PendingStatus, &st), fmi2Discard);
}

TEST_F(Fmi2Linear, DebugLoggingControlsInfoMessagesOnly) {
  fmi2Component c = instantiate();
  ASSERT_NE(c, nullptr);
  ASSERT_EQ(api.EnterInitializationMode(c), fmi2OK);
  ASSERT_EQ(api.ExitInitializationMode(c), fmi2OK);
  EXPECT_FALSE(logged("initialised"));  // logging off: no info
  const fmi2String bad[] = {"noSuchCategory"};
  EXPECT_EQ(api.SetDebugLogging(c, fmi2True, 1, bad), fmi2Error);
  EXPECT_TRUE(logged("unknown log category"));
  const fmi2String info[] = {"logInfo"};
  EXPECT_EQ(api.SetDebugLogging(c, fmi2True, 1, info), fmi2OK);
  ASSERT_EQ(api.Reset(c), fmi2OK);
  ASSERT_EQ(api.EnterInitializationMode(c), fmi2OK);
  ASSERT_EQ(api.ExitInitializationMode(c), fmi2OK);
  EXPECT_TRUE(logged("initialised"));
  for (const auto& r : log)
    if (r.message.find("initialised") != std::string::npos) {
      EXPECT_EQ(r.category, "logInfo");
    }
}

TEST_F(Fmi2Linear, ResourceLocationForms) {
  for (const std::string& uri :
       {"file://" + fmu_dir + "/resources", "file:" + fmu_dir + "/resources/",
        "file://localhost" + fmu_dir + "/resources/", std::string("file:///tmp/with%20space/")}) {
    log.clear();
    fmi2Component c =
        api.Instantiate("r", fmi2CoSimulation, md.guid.c_str(), uri.c_str(), &callbacks, fmi2False, fmi2True);
    ASSERT_NE(c, nullptr) << uri;
    EXPECT_FALSE(logged("not a local file URI")) << uri;
    // The decoded folder, without trailing slash, is reported by the info message.
    const std::string dir =
        uri.find("with%20space") != std::string::npos ? "/tmp/with space" : fmu_dir + "/resources";
    EXPECT_TRUE(logged("resources: \"" + dir + "\"")) << uri;
    api.FreeInstance(c);
  }
  for (const char* uri :
       {static_cast<const char*>(nullptr), "http://example.org/r/", "file://otherhost/r/"}) {
    log.clear();
    fmi2Component c =
        api.Instantiate("r", fmi2CoSimulation, md.guid.c_str(), uri, &callbacks, fmi2False, fmi2False);
    ASSERT_NE(c, nullptr);
    EXPECT_TRUE(logged("not a local file URI"));
    ASSERT_FALSE(log.empty());
    EXPECT_EQ(log.back().status, fmi2Warning);
    api.FreeInstance(c);
  }
}

TEST_F(Fmi2Linear, DiscardGoesToStepFailedAndRollbackRecovers) {
  fmi2Component c = initialised();
  ASSERT_EQ(set(c, "eps_zz", 1e-3), fmi2OK);
  ASSERT_EQ(api.DoStep(c, 0.0, 0.1, fmi2True), fmi2OK);
  fmi2FMUstate s = nullptr;
  ASSERT_EQ(api.GetFMUstate(c, &s), fmi2OK);
  const auto before = outputs(c);
  ASSERT_EQ(set(c, "eps_zz", 1.0), fmi2OK);  // no volume left: the law discards
  EXPECT_EQ(api.DoStep(c, 0.1, 0.1, fmi2True), fmi2Discard);
  EXPECT_TRUE(logged("discarded"));
  // The values the model wrote before the discard are kept, and readable in stepFailed (FMI
  // 2.0 section 4.2.4): status says why; the stresses still describe the last accepted step.
  EXPECT_EQ(get_integer(c, "status"), static_cast<fmi2Integer>(PointStatus::outside_domain));
  EXPECT_TRUE(bitwise_equal(outputs(c), before));
  fmi2Boolean terminated = fmi2False;
  EXPECT_EQ(api.GetBooleanStatus(c, fmi2Terminated, &terminated), fmi2OK);
  EXPECT_EQ(terminated, fmi2True);
  fmi2Real last = 0;
  EXPECT_EQ(api.GetRealStatus(c, fmi2LastSuccessfulTime, &last), fmi2OK);
  EXPECT_NEAR(last, 0.1, 1e-15);
  fmi2Status st;
  EXPECT_EQ(api.GetStatus(c, fmi2DoStepStatus, &st), fmi2OK);
  EXPECT_EQ(st, fmi2Discard);
  EXPECT_EQ(api.DoStep(c, 0.1, 0.1, fmi2True), fmi2Error);  // stepFailed: no further step
  EXPECT_EQ(set(c, "eps_zz", 2e-3), fmi2Error);
  ASSERT_EQ(api.SetFMUstate(c, s), fmi2OK);
  EXPECT_TRUE(bitwise_equal(outputs(c), before));
  EXPECT_EQ(get_integer(c, "status"), static_cast<fmi2Integer>(PointStatus::ok));  // restored with the state
  EXPECT_EQ(api.GetBooleanStatus(c, fmi2Terminated, &terminated), fmi2OK);
  EXPECT_EQ(terminated, fmi2False);
  ASSERT_EQ(set(c, "eps_zz", 2e-3), fmi2OK);
  EXPECT_EQ(api.DoStep(c, 0.1, 0.1, fmi2True), fmi2OK);
  EXPECT_EQ(api.FreeFMUstate(c, &s), fmi2OK);
  EXPECT_EQ(s, nullptr);
  EXPECT_EQ(api.FreeFMUstate(c, &s), fmi2OK);  // freeing NULL is fine
}

// Runs `steps` strain increments (loading and partial unloading) from time t0.
void run_steps(FmuApi& api, fmi2Component c, fmi2ValueReference eps_vr, double t0, int steps, double eps0) {
  for (int k = 0; k < steps; ++k) {
    const double eps = eps0 + 3e-4 * (k + 1) * (k % 2 == 0 ? 1.0 : 0.5);
    EXPECT_EQ(api.SetReal(c, &eps_vr, 1, &eps), fmi2OK);
    EXPECT_EQ(api.DoStep(c, t0 + 0.1 * k, 0.1, fmi2True), fmi2OK);
  }
}

TEST_F(Fmi2Linear, GetSetStateRoundTripIsBitwise) {
  fmi2Component c = initialised();
  run_steps(api, c, md["eps_zz"], 0.0, 3, 0.0);
  fmi2FMUstate s1 = nullptr, s2 = nullptr;
  ASSERT_EQ(api.GetFMUstate(c, &s1), fmi2OK);
  const auto at_s1 = outputs(c);
  run_steps(api, c, md["eps_zz"], 0.3, 2, 1e-3);
  const auto after_a = outputs(c);
  ASSERT_EQ(api.GetFMUstate(c, &s2), fmi2OK);
  ASSERT_EQ(api.SetFMUstate(c, s1), fmi2OK);
  EXPECT_TRUE(bitwise_equal(outputs(c), at_s1));
  run_steps(api, c, md["eps_zz"], 0.3, 2, 1e-3);  // the same steps again
  EXPECT_TRUE(bitwise_equal(outputs(c), after_a));
  // Out of order: s2, then s1 again.
  ASSERT_EQ(api.SetFMUstate(c, s2), fmi2OK);
  EXPECT_TRUE(bitwise_equal(outputs(c), after_a));
  ASSERT_EQ(api.SetFMUstate(c, s1), fmi2OK);
  EXPECT_TRUE(bitwise_equal(outputs(c), at_s1));
  // GetFMUstate into an existing state overwrites it.
  ASSERT_EQ(api.SetFMUstate(c, s2), fmi2OK);
  ASSERT_EQ(api.GetFMUstate(c, &s1), fmi2OK);
  ASSERT_EQ(api.SetFMUstate(c, s1), fmi2OK);
  EXPECT_TRUE(bitwise_equal(outputs(c), after_a));
  EXPECT_EQ(api.FreeFMUstate(c, &s1), fmi2OK);
  EXPECT_EQ(api.FreeFMUstate(c, &s2), fmi2OK);
  int bogus = 0;
  EXPECT_EQ(api.SetFMUstate(c, &bogus), fmi2Error);  // not a state of this instance
  EXPECT_TRUE(logged("not an FMU state of this instance"));
}

// fmusim's restore: Instantiate -> DeSerializeFMUstate -> SetFMUstate -> FreeFMUstate, then
// read outputs and step, with no SetupExperiment / Enter / Exit in between.
TEST_F(Fmi2Linear, SerializedStateContinuesInAFreshInstance) {
  fmi2Component a = initialised("a");
  ASSERT_EQ(set(a, "eps_zz", 5e-4), fmi2OK);
  ASSERT_EQ(api.DoStep(a, 0.0, 0.1, fmi2True), fmi2OK);
  ASSERT_EQ(api.DoStep(a, 0.1, 0.1, fmi2True), fmi2OK);
  fmi2FMUstate s = nullptr;
  ASSERT_EQ(api.GetFMUstate(a, &s), fmi2OK);
  size_t size = 0;
  ASSERT_EQ(api.SerializedFMUstateSize(a, s, &size), fmi2OK);
  std::vector<fmi2Byte> bytes(size);
  EXPECT_EQ(api.SerializeFMUstate(a, s, bytes.data(), size - 1), fmi2Error);  // buffer too small
  ASSERT_EQ(api.SerializeFMUstate(a, s, bytes.data(), size), fmi2OK);
  ASSERT_EQ(std::string(bytes.data(), 8), "SSCMFMU1");
  const auto at_save = outputs(a);
  run_steps(api, a, md["eps_zz"], 0.2, 3, 1e-3);
  const auto a_after = outputs(a);
  ASSERT_EQ(api.FreeFMUstate(a, &s), fmi2OK);

  fmi2Component b = instantiate("b");
  ASSERT_NE(b, nullptr);
  fmi2FMUstate sb = nullptr;
  ASSERT_EQ(api.DeSerializeFMUstate(b, bytes.data(), bytes.size(), &sb), fmi2OK);
  ASSERT_EQ(api.SetFMUstate(b, sb), fmi2OK);
  ASSERT_EQ(api.FreeFMUstate(b, &sb), fmi2OK);
  EXPECT_TRUE(bitwise_equal(outputs(b), at_save));
  fmi2Real last = 0;
  EXPECT_EQ(api.GetRealStatus(b, fmi2LastSuccessfulTime, &last), fmi2OK);
  EXPECT_NEAR(last, 0.2, 1e-15);
  run_steps(api, b, md["eps_zz"], 0.2, 3, 1e-3);
  EXPECT_TRUE(bitwise_equal(outputs(b), a_after));
  EXPECT_EQ(set(b, "C_m_per_MPa", 2e-4), fmi2Error);  // restored phase is stepComplete
}

TEST_F(Fmi2Linear, DeserializeRejectsForeignAndTruncatedBytes) {
  fmi2Component c = initialised();
  fmi2FMUstate s = nullptr;
  ASSERT_EQ(api.GetFMUstate(c, &s), fmi2OK);
  size_t size = 0;
  ASSERT_EQ(api.SerializedFMUstateSize(c, s, &size), fmi2OK);
  std::vector<fmi2Byte> bytes(size);
  ASSERT_EQ(api.SerializeFMUstate(c, s, bytes.data(), size), fmi2OK);
  fmi2FMUstate d = nullptr;
  EXPECT_EQ(api.DeSerializeFMUstate(c, bytes.data(), size - 3, &d), fmi2Error);
  EXPECT_EQ(d, nullptr);
  auto foreign = bytes;
  foreign[8 + 8 + 2] ^= 0x1;  // a character of the guid (after magic and its length)
  EXPECT_EQ(api.DeSerializeFMUstate(c, foreign.data(), size, &d), fmi2Error);
  EXPECT_TRUE(logged("state of another FMU"));
  auto junk = bytes;
  junk[0] = 'X';
  EXPECT_EQ(api.DeSerializeFMUstate(c, junk.data(), size, &d), fmi2Error);
  EXPECT_EQ(d, nullptr);
  EXPECT_EQ(api.FreeFMUstate(c, &s), fmi2OK);
}

TEST_F(Fmi2Linear, StateSavedBeforeInitialisationRestoresThePhase) {
  fmi2Component c = instantiate();
  ASSERT_NE(c, nullptr);
  ASSERT_EQ(set(c, "C_m_per_MPa", 2e-4), fmi2OK);
  fmi2FMUstate s = nullptr;
  ASSERT_EQ(api.GetFMUstate(c, &s), fmi2OK);
  ASSERT_EQ(api.EnterInitializationMode(c), fmi2OK);
  ASSERT_EQ(api.ExitInitializationMode(c), fmi2OK);
  ASSERT_EQ(api.SetFMUstate(c, s), fmi2OK);
  EXPECT_EQ(api.DoStep(c, 0.0, 0.1, fmi2True), fmi2Error);  // back in instantiated
  ASSERT_EQ(api.EnterInitializationMode(c), fmi2OK);
  ASSERT_EQ(api.ExitInitializationMode(c), fmi2OK);
  EXPECT_DOUBLE_EQ(get(c, "tangent_zz_MPa"), 1.0 / 2e-4);
  EXPECT_EQ(api.FreeFMUstate(c, &s), fmi2OK);
}

TEST_F(Fmi2Linear, ResetReturnsToStartValues) {
  fmi2Component c = instantiate();
  ASSERT_NE(c, nullptr);
  ASSERT_EQ(set(c, "C_m_per_MPa", 2e-4), fmi2OK);
  ASSERT_EQ(api.SetupExperiment(c, fmi2False, 0, 5.0, fmi2False, 0), fmi2OK);
  ASSERT_EQ(api.EnterInitializationMode(c), fmi2OK);
  ASSERT_EQ(api.ExitInitializationMode(c), fmi2OK);
  ASSERT_EQ(api.DoStep(c, 5.0, 0.1, fmi2True), fmi2OK);
  ASSERT_EQ(api.Reset(c), fmi2OK);
  ASSERT_EQ(api.EnterInitializationMode(c), fmi2OK);
  EXPECT_DOUBLE_EQ(get(c, "C_m_per_MPa"), 1e-4);
  ASSERT_EQ(api.ExitInitializationMode(c), fmi2OK);
  EXPECT_EQ(api.DoStep(c, 0.0, 0.1, fmi2True), fmi2OK);  // time back at 0
}

TEST_F(Fmi2Linear, TwoInterleavedInstancesEqualEachRunAlone) {
  auto drive = [&](fmi2Component c, int k) {
    EXPECT_EQ(set(c, "eps_zz", 2e-4 * (k + 1)), fmi2OK);
    EXPECT_EQ(api.DoStep(c, 0.1 * k, 0.1, fmi2True), fmi2OK);
    return outputs(c);
  };
  auto setup = [&](const char* name, double c_m) {
    fmi2Component c = instantiate(name);
    EXPECT_EQ(set(c, "C_m_per_MPa", c_m), fmi2OK);
    EXPECT_EQ(api.EnterInitializationMode(c), fmi2OK);
    EXPECT_EQ(api.ExitInitializationMode(c), fmi2OK);
    return c;
  };
  std::vector<std::vector<double>> alone_a, alone_b, inter_a, inter_b;
  {
    fmi2Component a = setup("a", 1e-4);
    for (int k = 0; k < 5; ++k) alone_a.push_back(drive(a, k));
    free(a);
    fmi2Component b = setup("b", 3e-4);
    for (int k = 0; k < 5; ++k) alone_b.push_back(drive(b, k));
    free(b);
  }
  fmi2Component a = setup("a", 1e-4);
  fmi2Component b = setup("b", 3e-4);
  for (int k = 0; k < 5; ++k) {
    inter_a.push_back(drive(a, k));
    inter_b.push_back(drive(b, k));
  }
  for (int k = 0; k < 5; ++k) {
    EXPECT_TRUE(bitwise_equal(inter_a[k], alone_a[k])) << k;
    EXPECT_TRUE(bitwise_equal(inter_b[k], alone_b[k])) << k;
  }
  EXPECT_NE(inter_a[4][0], inter_b[4][0]);
}

}  // namespace
