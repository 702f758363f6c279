// End to end against the linear surrogate FMU (coupling/surrogates/linear): unzip, load, drive
// it through FmuMaterialPoint and Instance. The law is closed-form (linear_model.cpp):
//   sigma_zz = sigma_v0 + eps_zz / C_m,  sigma_xx = sigma_h0 + nu/(1-nu) (sigma_zz - sigma_v0),
//   porosity_current = 1 - (1 - porosity) / (1 - eps_zz),  tangent = 1 / C_m,
// with the defaults sigma_v0 = 35, sigma_h0 = 22 MPa, nu = 0.2, porosity = 0.215. The FMU
// evaluates the same expressions in double, so the comparisons are exact (EXPECT_EQ).
#include <gtest/gtest.h>

#include <bit>
#include <regex>

#include "coupling/importer/fmu.hpp"
#include "coupling/importer/zip.hpp"
#include "coupling/material_point.hpp"
#include "helpers.hpp"

namespace sscm::importer::test {
namespace {

namespace fs = std::filesystem;
using coupling::FmuMaterialPoint;
using coupling::PointOutputs;

constexpr double c_m = 2e-4;  // 1/MPa

std::shared_ptr<Fmu> linear_fmu() { return Fmu::open(SSCM_LINEAR_FMU); }

void expect_bitwise_equal(const PointOutputs& a, const PointOutputs& b) {
  const double av[] = {a.sigma_xx_MPa,   a.sigma_yy_MPa, a.sigma_zz_MPa,
                       a.tangent_zz_MPa, a.eps_vol,      a.porosity};
  const double bv[] = {b.sigma_xx_MPa,   b.sigma_yy_MPa, b.sigma_zz_MPa,
                       b.tangent_zz_MPa, b.eps_vol,      b.porosity};
  for (int i = 0; i < 6; ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(av[i]), std::bit_cast<std::uint64_t>(bv[i])) << i;
  EXPECT_EQ(a.broken_grains, b.broken_grains);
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
    EXPECT_EQ(md.variable("broken_grains").type, VariableType::integer);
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
  // The FMU accepts the escaped URI.
  FmuMaterialPoint mp(fmu, "escaped", {{"C_m_per_MPa", c_m}});
  EXPECT_EQ(mp.outputs().sigma_zz_MPa, 35.0);
}

TEST(LinearFmu, StepGivesClosedFormStress) {
  FmuMaterialPoint mp(linear_fmu(), "point", {{"C_m_per_MPa", c_m}});
  // In-situ state after initialisation.
  EXPECT_EQ(mp.outputs().sigma_zz_MPa, 35.0);
  EXPECT_EQ(mp.outputs().sigma_xx_MPa, 22.0);
  EXPECT_EQ(mp.time(), 0.0);
  const double eps = 1e-3;
  mp.set_eps_zz(eps);
  const auto r = mp.step(3600.0);
  ASSERT_TRUE(r.ok) << r.reason;
  const PointOutputs out = mp.outputs();
  const double sigma_zz = 35.0 + eps / c_m;  // = 40 MPa
  EXPECT_EQ(out.sigma_zz_MPa, sigma_zz);
  EXPECT_NEAR(out.sigma_zz_MPa, 40.0, 1e-12);
  EXPECT_EQ(out.tangent_zz_MPa, 1.0 / c_m);  // 5000 MPa
  EXPECT_NEAR(out.tangent_zz_MPa, 5000.0, 1e-9);
  EXPECT_EQ(out.sigma_xx_MPa, 22.0 + 0.2 / (1.0 - 0.2) * (sigma_zz - 35.0));
  EXPECT_EQ(out.sigma_yy_MPa, out.sigma_xx_MPa);
  EXPECT_EQ(out.eps_vol, eps);
  EXPECT_EQ(out.porosity, 1.0 - (1.0 - 0.215) / (1.0 - eps));
  EXPECT_EQ(out.broken_grains, 0);
  EXPECT_EQ(mp.time(), 3600.0);
  EXPECT_EQ(mp.instance().last_successful_time(), 3600.0);
  EXPECT_FALSE(mp.instance().terminated());
}

TEST(LinearFmu, SaveRestoreIsBitwise) {
  FmuMaterialPoint mp(linear_fmu(), "point", {{"C_m_per_MPa", c_m}, {"poisson_ratio", 0.3}});
  mp.set_eps_zz(1e-3);
  ASSERT_TRUE(mp.step(1.0).ok);
  const PointOutputs before = mp.outputs();
  const auto saved = mp.save();
  mp.set_eps_zz(2.5e-3);
  ASSERT_TRUE(mp.step(0.5).ok);
  const PointOutputs first = mp.outputs();
  mp.set_eps_zz(7e-3);
  ASSERT_TRUE(mp.step(2.0).ok);
  mp.restore(*saved);
  EXPECT_EQ(mp.time(), 1.0);
  expect_bitwise_equal(mp.outputs(), before);
  mp.set_eps_zz(2.5e-3);
  ASSERT_TRUE(mp.step(0.5).ok);
  expect_bitwise_equal(mp.outputs(), first);
  EXPECT_EQ(mp.time(), 1.5);
}

TEST(LinearFmu, DiscardIsAFailedStepWithTheFmuReason) {
  FmuMaterialPoint mp(linear_fmu(), "point", {{"C_m_per_MPa", c_m}});
  mp.set_eps_zz(1e-3);
  ASSERT_TRUE(mp.step(1.0).ok);
  const auto saved = mp.save();
  mp.set_eps_zz(1.5);  // no volume left: the law discards
  const auto r = mp.step(1.0);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("leaves no volume"), std::string::npos) << r.reason;
  EXPECT_EQ(mp.instance().last_successful_time(), 1.0);
  EXPECT_EQ(mp.time(), 1.0);
  EXPECT_THROW(mp.step(1.0), std::logic_error);
  mp.restore(*saved);
  mp.set_eps_zz(2e-3);
  ASSERT_TRUE(mp.step(1.0).ok);
  EXPECT_EQ(mp.outputs().sigma_zz_MPa, 35.0 + 2e-3 / c_m);
}

TEST(LinearFmu, SerializedStateContinuesInASecondInstance) {
  const auto fmu = linear_fmu();
  FmuMaterialPoint first(fmu, "first", {{"C_m_per_MPa", c_m}});
  first.set_eps_zz(1e-3);
  ASSERT_TRUE(first.step(1.0).ok);
  const std::vector<std::byte> bytes = first.serialize();
  // Another instance, same or separately loaded FMU: instantiate, deserialize, set; no
  // initialisation (shared/FMI_NOTES.md).
  const auto second = FmuMaterialPoint::from_serialized(linear_fmu(), "second", bytes);
  EXPECT_EQ(second->time(), 1.0);
  expect_bitwise_equal(second->outputs(), first.outputs());
  for (const double eps : {3e-3, 4e-3}) {
    first.set_eps_zz(eps);
    second->set_eps_zz(eps);
    ASSERT_TRUE(first.step(0.5).ok);
    ASSERT_TRUE(second->step(0.5).ok);
    expect_bitwise_equal(second->outputs(), first.outputs());
  }
  // The parameter travelled in the state: 1/C_m, not the default C_m's.
  EXPECT_EQ(second->outputs().tangent_zz_MPa, 1.0 / c_m);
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
  EXPECT_EQ(moved.get_integer("broken_grains"), 0);
  EXPECT_THROW(moved.get_real("broken_grains"), FmuError) << "Integer variable read as Real";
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
  mp->set_eps_zz(1e-3);
  EXPECT_TRUE(mp->step(1.0).ok);
  mp.reset();
  EXPECT_FALSE(fs::exists(unpacked));
}

}  // namespace
}  // namespace sscm::importer::test
