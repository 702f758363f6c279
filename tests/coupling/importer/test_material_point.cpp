// MockMaterialPoint, and through it the MaterialPoint contract a column master relies on:
// save / step / restore / step is bitwise reproducible, a refused step changes nothing and is
// left through restore(), and a step-cutting master built on the interface reaches its target.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>

#include "coupling/material_point.hpp"

namespace sscm::coupling::test {
namespace {

// A path-dependent mock law: a rate- and history-dependent stress, so that a wrong restore
// (time, target or previous outputs) would show in the next step's outputs. It refuses
// increments of more than 2^-8 (about 3.9e-3) in one step (a power of two keeps the cutting
// test below exact in binary).
std::optional<PointOutputs> viscous_law(double eps_zz, double t_end, const PointOutputs& previous) {
  if (std::abs(eps_zz - previous.eps_vol) > 0x1p-8) return std::nullopt;
  PointOutputs out = previous;
  out.sigma_zz_MPa =
      35.0 + 5000.0 * eps_zz + 0.1 * std::sin(t_end) + 0.5 * (previous.sigma_zz_MPa - 35.0) * 1e-3;
  out.sigma_xx_MPa = out.sigma_yy_MPa = 0.25 * out.sigma_zz_MPa;
  out.tangent_zz_MPa = 5000.0;
  out.eps_vol = eps_zz;
  out.porosity = 1.0 - 0.785 / (1.0 - eps_zz);
  out.broken_grains = previous.broken_grains + (eps_zz > previous.eps_vol ? 1 : 0);
  return out;
}

PointOutputs in_situ() {
  PointOutputs p;
  p.sigma_zz_MPa = 35.0;
  p.sigma_xx_MPa = p.sigma_yy_MPa = 22.0;
  p.porosity = 0.215;
  return p;
}

// Bitwise equality: == would accept -0.0 for 0.0.
void expect_bitwise_equal(const PointOutputs& a, const PointOutputs& b) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.sigma_xx_MPa), std::bit_cast<std::uint64_t>(b.sigma_xx_MPa));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.sigma_yy_MPa), std::bit_cast<std::uint64_t>(b.sigma_yy_MPa));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.sigma_zz_MPa), std::bit_cast<std::uint64_t>(b.sigma_zz_MPa));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.tangent_zz_MPa), std::bit_cast<std::uint64_t>(b.tangent_zz_MPa));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.eps_vol), std::bit_cast<std::uint64_t>(b.eps_vol));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.porosity), std::bit_cast<std::uint64_t>(b.porosity));
  EXPECT_EQ(a.broken_grains, b.broken_grains);
}

TEST(MockMaterialPoint, SaveStepRestoreStepIsIdentical) {
  MockMaterialPoint mp(viscous_law, in_situ());
  mp.set_eps_zz(1e-3);
  ASSERT_TRUE(mp.step(0.5).ok);
  const auto saved = mp.save();
  mp.set_eps_zz(3e-3);
  ASSERT_TRUE(mp.step(0.25).ok);
  const PointOutputs first = mp.outputs();
  const double first_time = mp.time();
  // Wander off: more steps, another target.
  mp.set_eps_zz(6e-3);
  ASSERT_TRUE(mp.step(1.0).ok);
  mp.set_eps_zz(-1e-3);
  mp.restore(*saved);
  EXPECT_EQ(mp.time(), 0.5);
  mp.set_eps_zz(3e-3);
  ASSERT_TRUE(mp.step(0.25).ok);
  expect_bitwise_equal(mp.outputs(), first);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(mp.time()), std::bit_cast<std::uint64_t>(first_time));
}

TEST(MockMaterialPoint, RestoreAlsoRestoresTarget) {
  MockMaterialPoint mp(viscous_law, in_situ());
  mp.set_eps_zz(2e-3);
  const auto saved = mp.save();
  ASSERT_TRUE(mp.step(1.0).ok);
  const PointOutputs first = mp.outputs();
  mp.set_eps_zz(4e-3);
  mp.restore(*saved);  // the target saved with the state (2e-3) comes back
  ASSERT_TRUE(mp.step(1.0).ok);
  expect_bitwise_equal(mp.outputs(), first);
}

TEST(MockMaterialPoint, RefusedStepLeavesARestorableState) {
  MockMaterialPoint mp(viscous_law, in_situ());
  const auto saved = mp.save();
  mp.set_eps_zz(1e-2);  // too large an increment for the law
  const StepResult r = mp.step(1.0);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.reason, "mock: step refused");
  // Nothing advanced.
  EXPECT_EQ(mp.time(), 0.0);
  expect_bitwise_equal(mp.outputs(), in_situ());
  // Like an FMU in stepFailed: no step or save before restore.
  EXPECT_THROW(mp.step(1.0), std::logic_error);
  EXPECT_THROW(mp.save(), std::logic_error);
  mp.restore(*saved);
  mp.set_eps_zz(3e-3);
  EXPECT_TRUE(mp.step(1.0).ok);
  EXPECT_EQ(mp.outputs().eps_vol, 3e-3);
}

TEST(MockMaterialPoint, RejectsNonPositiveStepAndForeignState) {
  MockMaterialPoint mp(viscous_law);
  EXPECT_THROW(mp.step(0.0), std::invalid_argument);
  EXPECT_THROW(mp.step(-1.0), std::invalid_argument);
  EXPECT_THROW(mp.step(std::nan("")), std::invalid_argument);
  struct OtherState : MaterialPoint::State {};
  EXPECT_THROW(mp.restore(OtherState{}), std::invalid_argument);
  EXPECT_THROW(MockMaterialPoint(MockMaterialPoint::Law{}), std::invalid_argument);
}

// The master pattern of material_point.hpp: try the whole increment, on refusal restore and
// halve. The law accepts at most 2^-8 per step, so a target of 2^-6 in one go is refused twice
// (2^-6, 2^-7) and then reached in four steps of 2^-8, all exact in binary.
TEST(MockMaterialPoint, StepCuttingMasterReachesTarget) {
  MockMaterialPoint mp(viscous_law, in_situ());
  const double target = 0x1p-6, total_time = 4.0;
  double eps = 0.0, increment = target;
  int refusals = 0;
  while (eps < target) {
    increment = std::min(increment, target - eps);
    const auto saved = mp.save();
    mp.set_eps_zz(eps + increment);
    if (!mp.step(total_time * increment / target).ok) {
      mp.restore(*saved);
      increment *= 0.5;
      ++refusals;
      continue;
    }
    eps += increment;
  }
  EXPECT_EQ(refusals, 2);
  EXPECT_EQ(mp.outputs().eps_vol, target);
  EXPECT_EQ(mp.outputs().broken_grains, 4);  // four accepted loading steps of 2^-8
  EXPECT_NEAR(mp.time(), total_time, 1e-12);
  EXPECT_EQ(mp.law_calls(), 6);
}

}  // namespace
}  // namespace sscm::coupling::test
