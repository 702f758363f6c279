// End to end against the linear surrogate FMU (coupling/surrogates/linear): unzip, load, drive
// it through FmuMaterialPoint (coupling/points/fmu_point.hpp) and Instance. The law is
// closed-form (linear_model.cpp):
//   sigma_zz = sigma_v0 + eps_zz / C_m,  sigma_xx = sigma_h0 + nu/(1-nu) (sigma_zz - sigma_v0),
//   porosity_current = 1 - (1 - porosity) / (1 - eps_zz),  tangent = 1 / C_m,
// with the defaults sigma_v0 = 35, sigma_h0 = 22 MPa, nu = 0.2, porosity = 0.215. The FMU
// evaluates the same expressions in double (in MPa) and FmuMaterialPoint multiplies by 1e6 for
// the Pa of Response, so computing the same expressions here gives the same bits (EXPECT_EQ);
// the EXPECT_NEARs against the decimal values allow a few roundings of 4e7 Pa (1e-6 Pa).
// The FMU is being changed (DEM outputs removed, Integer `status` and `tangent_is_exact`
// added): these tests hold with or without those variables.
#include <gtest/gtest.h>

#include <regex>

#include "../points/bitwise.hpp"
#include "coupling/importer/fmu.hpp"
#include "coupling/importer/zip.hpp"
#include "coupling/points/fmu_point.hpp"
#include "helpers.hpp"

namespace sscm::importer::test {
namespace {

namespace fs = std::filesystem;
using coupling::CommitRefused;
using coupling::FmuMaterialPoint;
using coupling::Refusal;
using coupling::Trial;
using coupling::test::bits;
using coupling::test::expect_bitwise_equal;

constexpr double c_m = 2e-4;  // 1/MPa

std::shared_ptr<Fmu> linear_fmu() { return Fmu::open(SSCM_LINEAR_FMU); }

// An Integer output the FMU has: `status` in the new table, `broken_grains` in the old one.
std::string some_integer_output(const ModelDescription& md) {
  for (const char* name : {"status", "broken_grains"})
    if (const ScalarVariable* v = md.find(name); v && v->type == VariableType::integer) return name;
  return {};
}

TEST(LinearFmu, OpensDescribesAndCleansUp) {
  fs::path unpacked;
  {
    const auto fmu = linear_fmu();
    unpacked = fmu->directory();
    EXPECT_TRUE(fs::is_regular_file(unpacked / "modelDescription.xml"));
    const ModelDescription& md = fmu->model_description();
    EXPECT_EQ(md.model_name, "sscm_linear");
    EXPECT_EQ(fmu->co_simulation().model_identifier, "sscm_linear");
    EXPECT_TRUE(fmu->co_simulation().can_handle_variable_communication_step_size);
    EXPECT_TRUE(fmu->co_simulation().can_get_and_set_fmu_state);
    EXPECT_TRUE(fmu->co_simulation().can_serialize_fmu_state);
    EXPECT_EQ(md.variable("eps_zz").causality, Causality::input);
    EXPECT_EQ(md.variable("sigma_zz_MPa").type, VariableType::real);
    EXPECT_FALSE(some_integer_output(md).empty()) << "an Integer output (status, or the old broken_grains)";
    EXPECT_EQ(fmu->resource_uri(), "file://" + unpacked.string() + "/resources/");
  }
  EXPECT_FALSE(fs::exists(unpacked)) << "the temporary directory must go with the Fmu";
}

TEST(LinearFmu, ResourceUriEscapesSpaces) {
  ScratchDir dir;
  const fs::path unpacked = dir / "with space%";
  extract_zip(SSCM_LINEAR_FMU, unpacked);
  const auto fmu = Fmu::open(unpacked);
  EXPECT_EQ(fmu->resource_uri(), "file://" + dir.path().string() + "/with%20space%25/resources/");
  // The FMU accepts the escaped URI: it initialises to the in-situ 35 MPa.
  FmuMaterialPoint mp(fmu, "escaped", {{"C_m_per_MPa", c_m}});
  EXPECT_EQ(mp.committed().response.sigma_v_Pa, 35.0 * 1e6);
}

// The in-situ state after initialisation, then one step to eps = 1e-3 against the closed form
// (see the file comment for why EXPECT_EQ is right and what the EXPECT_NEARs allow).
TEST(LinearFmu, StepGivesClosedFormStress) {
  FmuMaterialPoint mp(linear_fmu(), "point", {{"C_m_per_MPa", c_m}});
  EXPECT_EQ(mp.committed().response.sigma_v_Pa, 35.0 * 1e6);
  EXPECT_EQ(mp.committed().response.sigma_h_Pa, 22.0 * 1e6);
  EXPECT_EQ(mp.committed_time(), 0.0);
  const double eps = 1e-3;
  const Trial& r = mp.trial(eps, 3600.0);
  ASSERT_TRUE(r.ok()) << r.reason;
  const double sigma_zz = 35.0 + eps / c_m;  // = 40 MPa
  EXPECT_EQ(r.response.sigma_v_Pa, sigma_zz * 1e6);
  EXPECT_NEAR(r.response.sigma_v_Pa, 40e6, 1e-6);
  EXPECT_EQ(r.response.tangent_Pa, 1.0 / c_m * 1e6);  // 5000 MPa
  EXPECT_NEAR(r.response.tangent_Pa, 5e9, 1e-3);
  EXPECT_EQ(r.response.sigma_h_Pa, (22.0 + 0.2 / (1.0 - 0.2) * (sigma_zz - 35.0)) * 1e6);
  EXPECT_EQ(r.response.eps_vol, eps);
  EXPECT_EQ(r.response.porosity, 1.0 - (1.0 - 0.215) / (1.0 - eps));
  EXPECT_FALSE(r.dem.has_value()) << "a continuum law has no DEM diagnostics";
  EXPECT_EQ(mp.committed_time(), 0.0) << "a trial commits nothing";
  mp.commit(eps, 3600.0);
  EXPECT_EQ(mp.committed_time(), 3600.0);
  expect_bitwise_equal(mp.committed(), r);
  EXPECT_EQ(mp.instance().last_successful_time(), 3600.0);
  EXPECT_FALSE(mp.instance().terminated());
}

// Rollback through trials: every trial starts from the committed FMU state (fmi2SetFMUstate), so
// a trial repeated after others that went elsewhere gives the same bits. More trials than the
// memo holds in between, so the repeat is computed again by the FMU, not answered from the memo
// (trials_computed counts it). A commit of that trial then gives the committed state bitwise, as
// a direct commit on a second point does.
TEST(LinearFmu, RollbackThroughTrialsIsBitwise) {
  const FmuMaterialPoint::Parameters parameters{{"C_m_per_MPa", c_m}, {"poisson_ratio", 0.3}};
  FmuMaterialPoint mp(linear_fmu(), "point", parameters);
  mp.commit(1e-3, 1.0);
  const Trial before = mp.committed();
  const Trial first = mp.trial(2.5e-3, 0.5);
  ASSERT_TRUE(first.ok()) << first.reason;
  for (const double eps : {7e-3, -1e-3, 4e-3, 5e-3, 6e-3, 8e-3}) ASSERT_TRUE(mp.trial(eps, 2.0).ok());
  const std::int64_t computed = mp.trials_computed();
  expect_bitwise_equal(mp.trial(2.5e-3, 0.5), first);
  EXPECT_EQ(mp.trials_computed(), computed + 1) << "recomputed by the FMU after a rollback";
  expect_bitwise_equal(mp.committed(), before);
  EXPECT_EQ(mp.committed_time(), 1.0);
  ASSERT_TRUE(mp.trial(9e-3, 2.0).ok());  // the live state goes elsewhere again
  mp.commit(2.5e-3, 0.5);
  expect_bitwise_equal(mp.committed(), first);
  EXPECT_EQ(mp.committed_time(), 1.5);

  FmuMaterialPoint direct(linear_fmu(), "direct", parameters);
  direct.commit(1e-3, 1.0);
  direct.commit(2.5e-3, 0.5);
  expect_bitwise_equal(direct.committed(), mp.committed());
  expect_bitwise_equal(direct.trial(3e-3, 1.0), mp.trial(3e-3, 1.0));
}

// eps_zz >= 1 leaves no volume: the FMU returns fmi2Discard with the reason in its log, which
// becomes a cut_increment refusal carrying that reason; the committed state stays, committing
// the refused trial throws CommitRefused, and the next trial (which restores the committed FMU
// state out of stepFailed) follows the closed form. A checkpoint taken after the refusal is the
// committed state and continues in a second instance.
TEST(LinearFmu, DiscardIsARefusalWithTheFmuReason) {
  FmuMaterialPoint mp(linear_fmu(), "point", {{"C_m_per_MPa", c_m}});
  mp.commit(1e-3, 1.0);
  const Trial before = mp.committed();
  const Trial& r = mp.trial(1.5, 1.0);
  EXPECT_EQ(r.refusal, Refusal::cut_increment);
  EXPECT_NE(r.reason.find("leaves no volume"), std::string::npos) << r.reason;
  EXPECT_EQ(mp.instance().last_successful_time(), 1.0);
  if (mp.fmu().model_description().find("status")) {
    EXPECT_EQ(mp.instance().get_integer("status"), 6) << "outside_domain, readable in stepFailed";
  }
  expect_bitwise_equal(mp.committed(), before);
  EXPECT_EQ(mp.committed_time(), 1.0);
  EXPECT_THROW(mp.commit(1.5, 1.0), CommitRefused);

  const auto bytes = mp.checkpoint();
  const auto second = FmuMaterialPoint::from_checkpoint(linear_fmu(), "second", bytes);
  expect_bitwise_equal(second->committed(), before);

  const Trial& next = mp.trial(2e-3, 1.0);
  ASSERT_TRUE(next.ok()) << next.reason;
  EXPECT_EQ(next.response.sigma_v_Pa, (35.0 + 2e-3 / c_m) * 1e6);
  expect_bitwise_equal(second->trial(2e-3, 1.0), next);
}

// checkpoint() bytes (the serialized FMU state inside the material-point framing) continue in
// another instance of a separately loaded FMU that was only instantiated, deserialized and set
// (no initialisation, shared/FMI_NOTES.md): the same committed state, then bitwise the same
// steps; the parameter travelled in the state (tangent 1/C_m, not the default C_m's).
TEST(LinearFmu, CheckpointContinuesInASecondInstance) {
  const auto fmu = linear_fmu();
  FmuMaterialPoint first(fmu, "first", {{"C_m_per_MPa", c_m}});
  first.commit(1e-3, 1.0);
  const std::vector<std::byte> bytes = first.checkpoint();
  const auto second = FmuMaterialPoint::from_checkpoint(linear_fmu(), "second", bytes);
  EXPECT_EQ(second->committed_time(), 1.0);
  EXPECT_EQ(second->committed_eps(), 1e-3);
  expect_bitwise_equal(second->committed(), first.committed());
  for (const double eps : {3e-3, 4e-3}) {
    const Trial a = first.trial(eps, 0.5);
    ASSERT_TRUE(a.ok()) << a.reason;
    expect_bitwise_equal(second->trial(eps, 0.5), a);
    first.commit(eps, 0.5);
    second->commit(eps, 0.5);
  }
  EXPECT_EQ(second->committed().response.tangent_Pa, 1.0 / c_m * 1e6);
  EXPECT_EQ(bits(second->committed_time()), bits(first.committed_time()));
  EXPECT_THROW(FmuMaterialPoint::from_checkpoint(linear_fmu(), "third", std::vector<std::byte>(8)),
               std::runtime_error);
}

TEST(LinearFmu, InstanceLevelStatesAndSerialization) {
  const auto fmu = linear_fmu();
  Instance a(fmu, "a");
  a.set_real("C_m_per_MPa", c_m);
  a.setup_experiment(0.0);
  a.enter_initialization_mode();
  a.exit_initialization_mode();
  a.set_real("eps_zz", 1e-3);
  ASSERT_EQ(a.do_step(0.0, 1.0), StepStatus::ok);
  Instance::State s = a.get_state();
  const std::vector<std::byte> bytes = a.serialize(s);
  EXPECT_FALSE(bytes.empty());

  Instance b(fmu, "b");
  Instance::State t = b.deserialize(bytes);
  b.set_state(t);
  EXPECT_EQ(b.get_real("sigma_zz_MPa"), a.get_real("sigma_zz_MPa"));
  EXPECT_THROW(b.set_state(s), FmuError) << "a state of another instance";
  // A moved instance keeps working; its states still belong to it.
  Instance moved = std::move(a);
  moved.set_state(s);
  const std::uint32_t vrs[] = {moved.value_reference("sigma_zz_MPa", VariableType::real),
                               moved.value_reference("tangent_zz_MPa", VariableType::real)};
  double values[2] = {};
  moved.get_real(vrs, values);
  EXPECT_EQ(values[0], 35.0 + 1e-3 / c_m);
  EXPECT_EQ(values[1], 1.0 / c_m);
  const std::string integer_output = some_integer_output(fmu->model_description());
  ASSERT_FALSE(integer_output.empty());
  EXPECT_EQ(moved.get_integer(integer_output), 0);  // status ok (or no broken grains)
  EXPECT_THROW(moved.get_real(integer_output), FmuError) << "Integer variable read as Real";
  EXPECT_THROW(moved.get_real("no_such_variable"), FmuError);
  moved.terminate();
}

TEST(LinearFmu, UnknownParameterIsNamedWithTheKnownOnes) {
  try {
    FmuMaterialPoint mp(linear_fmu(), "point", {{"C_m", 1e-4}});
    FAIL() << "no error";
  } catch (const FmuError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("unknown parameter 'C_m'"), std::string::npos) << what;
    for (const char* p : {"porosity", "C_m_per_MPa", "sigma_v0_MPa", "sigma_h0_MPa", "poisson_ratio"})
      EXPECT_NE(what.find(p), std::string::npos) << what;
  }
  EXPECT_THROW(FmuMaterialPoint(linear_fmu(), "point", {{"sigma_zz_MPa", 1.0}}), FmuError) << "an output";
}

// A value outside the declared [min, max] is refused by fmi2SetReal; one inside the bounds but
// invalid for the law (C_m = 0) by initialisation. Both throw with the FMU's reason in the log.
TEST(LinearFmu, InvalidParameterValueIsAnErrorWithTheLog) {
  for (const double bad : {-1.0, 0.0}) {
    try {
      FmuMaterialPoint mp(linear_fmu(), "point", {{"C_m_per_MPa", bad}});
      ADD_FAILURE() << "no error for C_m_per_MPa = " << bad;
    } catch (const FmuError& e) {
      ASSERT_FALSE(e.log().empty());
      EXPECT_NE(e.log().back().find("C_m_per_MPa"), std::string::npos) << e.what();
    }
  }
}

TEST(LinearFmu, WrongGuidMakesInstantiateFail) {
  ScratchDir dir;
  extract_zip(SSCM_LINEAR_FMU, dir / "fmu");
  const fs::path xml = dir / "fmu/modelDescription.xml";
  const std::string original = read_text(xml);
  const std::string tampered = std::regex_replace(original, std::regex("guid=\"[^\"]*\""),
                                                  "guid=\"{00000000-0000-0000-0000-000000000000}\"");
  ASSERT_NE(tampered, original);
  write_text(xml, tampered);
  const auto fmu = Fmu::open(dir / "fmu");
  try {
    Instance instance(fmu, "tampered");
    FAIL() << "fmi2Instantiate accepted a wrong guid";
  } catch (const FmuError& e) {
    EXPECT_NE(e.message().find("fmi2Instantiate returned NULL"), std::string::npos) << e.what();
    EXPECT_FALSE(e.log().empty()) << "the FMU should say why";
  }
  EXPECT_THROW(FmuMaterialPoint(fmu, "tampered", {}), FmuError);
}

TEST(LinearFmu, InstanceKeepsTheFmuAlive) {
  auto fmu = linear_fmu();
  const fs::path unpacked = fmu->directory();
  auto mp =
      std::make_unique<FmuMaterialPoint>(fmu, "point", FmuMaterialPoint::Parameters{{"C_m_per_MPa", c_m}});
  fmu.reset();  // the material point's instance holds the last reference
  EXPECT_TRUE(fs::exists(unpacked));
  EXPECT_TRUE(mp->trial(1e-3, 1.0).ok());
  mp.reset();
  EXPECT_FALSE(fs::exists(unpacked));
}

}  // namespace
}  // namespace sscm::importer::test
