// The RVE as a strain-driven material point (coupling/rve_fmu/rve_point.hpp), on a small sample
// (the 21.5 % sample at 0.3x size, ~150 grains, consolidated to a low in-situ state so each test
// takes seconds):
// - uniaxial strain: the lateral walls stay where the in-situ state left them (eps_xx = 0 to
//   round-off), the vertical stress rises with eps_zz, the step's secant tangent is positive;
// - save / restore: a restored state repeats a step bitwise;
// - the consolidated-state cache: a second point of the same case loads the file and is bitwise
//   the one that consolidated; a different seed does not hit it; a flipped byte in the file is
//   named as damage in a warning, and the point consolidates again to the same state;
// - lateral stress servo: sigma_xx, sigma_yy end within the equilibrium tolerance of the target;
// - bad settings: one clear error naming the key; fast walls-only strain steps a warning naming
//   step_affine_flow and step_max_inertial_number;
// - in-situ stresses within the point's tolerance (0.1 %);
// - strain steps are quasi-static: the same 2e-4 in one step and in 40 steps gives the same stress
//   change within 1 %, where the walls alone at the lab's consolidation control
//   (max_inertial_number 3e-4) come out more than 2 % low in one step (the rate effect the flow
//   removes; measured -5 % on this sample, cases/study/point, walls unramped); with the affine
//   flow for the strain steps, one step at that control is within 2 % of the 40 slow ones (-1.0 %
//   measured);
// - a step does not read the size of the one before it (the wall ramp against the step effect,
//   cases/study/point/README.md);
// - the first step from the consolidated state is not stiff with the default consolidation (the
//   affine flow), and is walls-only unless conditioned.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "coupling/rve_fmu/rve_point.hpp"
#include "dem/io/case_error.hpp"
#include "dem/rve/microstate.hpp"

namespace sscm::rve_fmu {
namespace {

PointSettings small() {
  PointSettings s;
  s.size_factor = 0.3;
  s.sigma_v0_MPa = 10.0;
  s.sigma_h0_MPa = 6.0;
  s.use_cache = false;
  return s;
}

bool same(const PointOutputs& a, const PointOutputs& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(RvePoint, UniaxialStrainKeepsLateralWallsAndStiffens) {
  RvePoint p(small());
  ASSERT_TRUE(p.initialize()) << p.reason();
  const PointOutputs o0 = p.outputs();
  EXPECT_NEAR(to_MPa(o0.sigma_Pa[2]), 10.0, 0.01 * 10.0);  // equilibrium_stress_tolerance 1 %
  EXPECT_NEAR(to_MPa(o0.sigma_Pa[0]), 6.0, 0.01 * 6.0);
  EXPECT_DOUBLE_EQ(o0.eps[2], 0.0);
  EXPECT_GT(o0.secant_zz_MPa, 0.0);
  PointTargets t;
  t.eps[2] = 5e-4;
  ASSERT_TRUE(p.step(t)) << p.reason();
  const PointOutputs o1 = p.outputs();
  EXPECT_NEAR(o1.eps[2], 5e-4, 1e-12);  // the last step lands the wall on the target
  EXPECT_NEAR(o1.eps[0], 0.0, 1e-12);
  EXPECT_NEAR(o1.eps[1], 0.0, 1e-12);
  EXPECT_GT(to_MPa(o1.sigma_Pa[2]), to_MPa(o0.sigma_Pa[2]));
  EXPECT_GT(to_MPa(o1.sigma_Pa[0]), to_MPa(o0.sigma_Pa[0]));  // lateral stress rises under uniaxial strain
  EXPECT_GT(o1.secant_zz_MPa, 0.0);
  EXPECT_NEAR(o1.secant_zz_MPa, (to_MPa(o1.sigma_Pa[2]) - to_MPa(o0.sigma_Pa[2])) / (o1.eps[2] - o0.eps[2]),
              1e-9 * o1.secant_zz_MPa);
  // Uniaxial strain, both measured from the in-situ box: (V_is - V) / V_is = (L_is - L) / L_is.
  EXPECT_NEAR(o1.eps_vol, o1.eps[2], 1e-12);
}

TEST(RvePoint, RestoredStateRepeatsAStepBitwise) {
  RvePoint p(small());
  ASSERT_TRUE(p.initialize()) << p.reason();
  PointTargets t;
  t.eps[2] = 3e-4;
  ASSERT_TRUE(p.step(t));
  const auto saved = p.save();
  t.eps[2] = 8e-4;
  ASSERT_TRUE(p.step(t));
  const PointOutputs a = p.outputs();
  p.restore(saved);
  ASSERT_TRUE(p.step(t));
  EXPECT_TRUE(same(a, p.outputs())) << to_MPa(a.sigma_Pa[2]) << " vs " << to_MPa(p.outputs().sigma_Pa[2]);
  // And into another point built from the same settings (as a freshly instantiated FMU).
  RvePoint q(small());
  q.restore(saved);
  ASSERT_TRUE(q.step(t));
  EXPECT_TRUE(same(a, q.outputs()));
}

TEST(RvePoint, ConsolidatedStateIsCachedAndReused) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("sscm_rve_cache_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  ::setenv("SSCM_RVE_CACHE_DIR", dir.c_str(), 1);
  PointSettings s = small();
  s.use_cache = true;
  RvePoint a(s);
  ASSERT_TRUE(a.initialize());
  EXPECT_FALSE(a.loaded_from_cache());
  EXPECT_TRUE(std::filesystem::exists(a.cache_file()));
  RvePoint b(s);
  ASSERT_TRUE(b.initialize());
  EXPECT_TRUE(b.loaded_from_cache());
  EXPECT_EQ(a.cache_file(), b.cache_file());
  EXPECT_TRUE(same(a.outputs(), b.outputs()));
  PointTargets t;
  t.eps[2] = 4e-4;
  ASSERT_TRUE(a.step(t));
  ASSERT_TRUE(b.step(t));
  EXPECT_TRUE(same(a.outputs(), b.outputs()));
  PointSettings other = s;
  other.seed = 2;
  EXPECT_NE(RvePoint(other).cache_file(), a.cache_file());
  // A flipped byte in the file: refused as damage with the file named in a warning (not read as a
  // sample), consolidated again, the same in-situ state bitwise, and the file replaced.
  {
    std::fstream f(a.cache_file(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(std::filesystem::file_size(a.cache_file()) / 2));
    char c = 0;
    f.read(&c, 1);
    c = static_cast<char>(c ^ 0x20);
    f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(a.cache_file()) / 2));
    f.write(&c, 1);
  }
  std::vector<std::string> warnings;
  PointLog log;
  log.warning = [&](const std::string& w) { warnings.push_back(w); };
  RvePoint c(s, log);
  ASSERT_TRUE(c.initialize()) << c.reason();
  EXPECT_FALSE(c.loaded_from_cache());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find(a.cache_file().string()), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("damaged (checksum mismatch)"), std::string::npos) << warnings[0];
  RvePoint fresh(small());  // no cache
  ASSERT_TRUE(fresh.initialize());
  EXPECT_TRUE(same(c.outputs(), fresh.outputs()));
  RvePoint d(s);
  ASSERT_TRUE(d.initialize());
  EXPECT_TRUE(d.loaded_from_cache()) << "the damaged file was replaced";
  std::filesystem::remove_all(dir);
  ::unsetenv("SSCM_RVE_CACHE_DIR");
}

TEST(RvePoint, LateralStressServoHoldsTheTarget) {
  PointSettings s = small();
  s.lateral = Lateral::stress_servo;
  RvePoint p(s);
  ASSERT_TRUE(p.initialize());
  PointTargets t;
  t.eps[2] = 6e-4;
  t.lateral_Pa = {6e6, 6e6};
  ASSERT_TRUE(p.step(t)) << p.reason();
  EXPECT_NEAR(to_MPa(p.outputs().sigma_Pa[0]), 6.0, 0.01 * 6.0);
  EXPECT_NEAR(to_MPa(p.outputs().sigma_Pa[1]), 6.0, 0.01 * 6.0);
  EXPECT_GT(p.outputs().eps[0], -1e-2);  // the sample may bulge laterally (negative strain)
}

TEST(RvePoint, BadSettingsNameTheKey) {
  PointSettings s = small();
  s.porosity = 0.9;
  try {
    RvePoint p(s);
    FAIL() << "porosity 0.9 accepted";
  } catch (const dem::config::CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("porosity"), std::string::npos) << e.what();
  }
  s = small();
  s.material.mu = -1.0;
  EXPECT_THROW(RvePoint{s}, std::exception);
}

// The walls-only strain steps at a speed that reads the wall speed are allowed, with a warning
// that names both keys; the default control and a slow walls-only one warn of nothing.
// log_microstate: one info line per strain step, none without it. The summary it prints obeys the
// law's invariants: every decile is at least the one below it; a loaded contact sits at or below
// the largest force it carried (F_max / F_n >= 1, to the film solve's rounding, 1e-10); the film
// compacts but not through (0 <= dT / T_c < 1); no crack reaches its grain's radius while no grain
// has broken; and the contacts counted are the engine's touching pairs.
TEST(RvePoint, MicrostateLineObeysTheLaw) {
  for (bool on : {false, true}) {
    PointSettings s = small();
    s.log_microstate = on;
    std::vector<std::string> lines;
    PointLog log;
    log.info = [&](const std::string& m) {
      if (m.rfind("microstate:", 0) == 0) lines.push_back(m);
    };
    RvePoint p(s, log);
    ASSERT_TRUE(p.initialize()) << p.reason();
    PointTargets t;
    for (double eps : {2e-4, 5e-4}) {
      t.eps[2] = eps;
      ASSERT_TRUE(p.step(t)) << p.reason();
    }
    ASSERT_EQ(lines.size(), on ? 2u : 0u);
    if (!on) continue;
    const dem::rve::Microstate m = dem::rve::microstate(p.rve());
    EXPECT_EQ(lines.back(), dem::rve::to_line(m));
    EXPECT_EQ(m.contacts, p.rve().engine().touching_pairs());
    EXPECT_EQ(m.broken_grains, 0);
    for (int k = 0; k < dem::rve::Microstate::kDeciles; ++k) {
      EXPECT_GE(m.fmax_over_fn[k], 1.0 - 1e-10) << k;
      EXPECT_GE(m.thickness_change_over_T_c[k], 0.0) << k;
      EXPECT_LT(m.thickness_change_over_T_c[k], 1.0) << k;
      EXPECT_GE(m.crack_over_radius[k], 0.0) << k;
      EXPECT_LT(m.crack_over_radius[k], 1.0) << k;
      EXPECT_TRUE(std::isnan(m.broken_wall_distance[k])) << k;
      EXPECT_GT(m.grain_wall_distance[k], 0.0) << k;  // every centre inside the box
      if (k > 0) {
        EXPECT_GE(m.fmax_over_fn[k], m.fmax_over_fn[k - 1]) << k;
        EXPECT_GE(m.thickness_change_over_T_c[k], m.thickness_change_over_T_c[k - 1]) << k;
        EXPECT_GE(m.crack_over_radius[k], m.crack_over_radius[k - 1]) << k;
        EXPECT_GE(m.grain_wall_distance[k], m.grain_wall_distance[k - 1]) << k;
      }
    }
    EXPECT_GE(m.reloading_share, 0.0);
    EXPECT_LE(m.reloading_share, 1.0);
  }
}

TEST(RvePoint, WallsOnlyFastStepsWarn) {
  const auto warnings = [](const PointSettings& s) {
    std::vector<std::string> w;
    PointLog log;
    log.warning = [&](const std::string& m) { w.push_back(m); };
    RvePoint p(s, log);
    return w;
  };
  EXPECT_TRUE(warnings(small()).empty());
  PointSettings s = small();
  s.step_affine_flow = false;
  const std::vector<std::string> w = warnings(s);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("step_affine_flow"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("step_max_inertial_number = 0.0003"), std::string::npos) << w[0];
  s.step_max_inertial_number = 1e-5;
  EXPECT_TRUE(warnings(s).empty());
}

TEST(RvePoint, InSituStressesWithinTheTolerance) {
  RvePoint p(small());
  ASSERT_TRUE(p.initialize()) << p.reason();
  const double tol = PointSettings{}.equilibrium_stress_tolerance;
  ASSERT_LE(tol, 1e-3);
  EXPECT_NEAR(to_MPa(p.outputs().sigma_Pa[2]), 10.0, tol * 10.0);
  EXPECT_NEAR(to_MPa(p.outputs().sigma_Pa[0]), 6.0, tol * 6.0);
  EXPECT_NEAR(to_MPa(p.outputs().sigma_Pa[1]), 6.0, tol * 6.0);
}

// Stress change of a 2e-4 axial strain applied in `n` equal steps from the in-situ state.
double stress_change(const PointSettings& s, int n) {
  RvePoint p(s);
  EXPECT_TRUE(p.initialize()) << p.reason();
  const double s0 = to_MPa(p.outputs().sigma_Pa[2]);
  PointTargets t;
  for (int i = 1; i <= n; ++i) {
    t.eps[2] = 2e-4 * i / n;
    EXPECT_TRUE(p.step(t)) << p.reason();
  }
  return to_MPa(p.outputs().sigma_Pa[2]) - s0;
}

TEST(RvePoint, StrainStepsAreQuasiStaticWhateverTheirNumber) {
  const PointSettings s = small();
  const double fine = stress_change(s, 40);
  ASSERT_GT(fine, 0.0);
  EXPECT_NEAR(stress_change(s, 1) / fine, 1.0, 0.01);
  PointSettings fast = small();
  fast.step_affine_flow = false;  // the walls alone strain the sample
  fast.step_max_inertial_number = dem::rve::parameter::max_inertial_number.default_value;  // the lab's 3e-4
  fast.wall_ramp_steps = 0;  // walls at full speed from the start (with the default ramp: within 0.1 % here)
  EXPECT_LT(stress_change(fast, 1) / fine, 0.98);
}

// With the affine background flow (step_affine_flow) every grain follows the walls' strain from
// the first time step, so the sample-scale lag of a wall-driven step goes: at the lab's
// consolidation control (3e-4, up to 10 /s), walls unramped, where the wall-driven step above comes out more
// than 2 % low (-5.0 % on this sample), one step with the flow is within 2 % of the slow control's 40 steps
// (-1.0 % measured: what is left is the grains' own inertia at that speed, which the default wall ramp
// removes, -0.04 %). On the full-size sample the flow at that speed is within 0.06 % in 1,359
// time steps, against 7,858 for the walls alone at 1e-5 (cases/study/point/README.md).
TEST(RvePoint, StrainStepsWithTheAffineFlowAreQuasiStaticAtTheLabsConsolidationSpeed) {
  const double fine = stress_change(small(), 40);
  ASSERT_GT(fine, 0.0);
  PointSettings flow = small();
  flow.step_affine_flow = true;
  flow.step_max_inertial_number = dem::rve::parameter::max_inertial_number.default_value;  // 3e-4
  flow.wall_ramp_steps = 0;
  EXPECT_NEAR(stress_change(flow, 1) / fine, 1.0, 0.02);
}

// The secant modulus d sigma_zz / d eps_zz (MPa) of each of `increments`, applied one after
// another from the in-situ state.
std::vector<double> step_moduli(const PointSettings& s, const std::vector<double>& increments) {
  RvePoint p(s);
  EXPECT_TRUE(p.initialize()) << p.reason();
  std::vector<double> m;
  PointTargets t;
  for (double d : increments) {
    const PointOutputs a = p.outputs();
    t.eps[2] += d;
    EXPECT_TRUE(p.step(t)) << p.reason();
    m.push_back((to_MPa(p.outputs().sigma_Pa[2]) - to_MPa(a.sigma_Pa[2])) / (p.outputs().eps[2] - a.eps[2]));
  }
  return m;
}

// The step effect (cases/study/point/README.md): a step must not read the size of the one before
// it. At the point's step control (the affine flow at step_max_inertial_number 3e-4, walls ramped
// over 1000 time steps) and the paper's in-situ stresses, the modulus of a seventh step of 5e-6
// after six equal ones, against the same step after five equal ones and one of 1.1e-5: the two
// agree within 1 % (measured 0.9997-1.0013 over seeds 1-3 at 13.5 and 21.5 %). With the walls
// alone straining the sample (no flow, 2e-5) and walls that start and stop at full speed, the
// small step comes out 7-13 % softer (the test requires 5 %, so that it would fail without a
// remedy). With the flow and no ramp it is within 1.1 % on this sample, but 4-8 % stiffer on the
// 0.6 samples of the Zeerijp column, hence the ramp.
TEST(RvePoint, AStepDoesNotFeelTheSizeOfTheOneBefore) {
  PointSettings s = small();
  s.sigma_v0_MPa = 35.0;
  s.sigma_h0_MPa = 22.0;
  s.correlated_material = true;
  ASSERT_TRUE(s.step_affine_flow);
  ASSERT_GT(s.wall_ramp_steps, 0);
  const double d = 5e-6;
  const std::vector<double> equal{d, d, d, d, d, d, d}, after_big{d, d, d, d, d, 2.2 * d, d};
  const double ramped = step_moduli(s, after_big).back() / step_moduli(s, equal).back();
  EXPECT_NEAR(ramped, 1.0, 0.01);
  s.step_affine_flow = false;
  s.step_max_inertial_number = 2e-5;
  s.wall_ramp_steps = 0;
  const double abrupt = step_moduli(s, after_big).back() / step_moduli(s, equal).back();
  EXPECT_LT(abrupt, 0.95) << "walls alone and unramped: the effect should show (7-13 % measured)";
}

// The first step from the consolidated state (rve_point.hpp: parameter::affine_flow and
// parameter::condition_strain). Without the affine flow the consolidation's stress servo leaves
// part of the contacts a little below the largest force they carried, so a small first step
// reloads them elastically and reads stiff; a conditioning shortening of 1e-5 puts them back on
// their loading curve; with the flow (the default) the servo approaches from below and leaves
// none. Secant of a 2.5e-5 step over that of a 1e-4 step, both from the in-situ state (the 21.5 %
// sample at 35 / 22 MPa, size 0.4): well above 1 walls-only (1.10-1.20 measured at sizes 0.5-1.0),
// within 3 % of 1 with the flow (0.98-1.00 at size 0.6) or the conditioning (0.1 and 1.3 %).
struct Consolidation {
  bool flow = true;
  double condition = 0.0;
};
double first_step_ratio(Consolidation c) {
  PointSettings s;
  s.size_factor = 0.4;
  s.porosity = 0.215;
  s.sigma_v0_MPa = 35.0;
  s.sigma_h0_MPa = 22.0;
  s.correlated_material = true;
  s.use_cache = false;
  s.condition_strain = c.condition;
  if (!c.flow) {  // the lab's consolidation control: walls alone at 3e-4, up to 10 /s
    s.affine_flow = dem::rve::parameter::affine_flow.default_value != 0.0;
    s.max_inertial_number = dem::rve::parameter::max_inertial_number.default_value;
    s.strain_rate_per_s = dem::rve::parameter::strain_rate_per_s.default_value;
  }
  RvePoint p(s);
  EXPECT_TRUE(p.initialize()) << p.reason();
  const std::vector<std::byte> in_situ = p.save();
  const double s0 = p.outputs().sigma_Pa[2];
  if (c.condition == 0.0) {  // (the conditioning raises it)
    EXPECT_NEAR(s0, 35e6, 35e6 * s.equilibrium_stress_tolerance);
  }
  auto secant = [&](double de) {
    p.restore(in_situ);
    PointTargets t;
    t.eps[2] = de;
    EXPECT_TRUE(p.step(t)) << p.reason();
    return (p.outputs().sigma_Pa[2] - s0) / de;
  };
  const double small_step = secant(2.5e-5), large_step = secant(1e-4);
  std::printf("flow %d, condition_strain %g: secant 2.5e-5 %.0f MPa, 1e-4 %.0f MPa\n", c.flow ? 1 : 0,
              c.condition, small_step * 1e-6, large_step * 1e-6);
  return small_step / large_step;
}

TEST(RvePoint, FirstStepFromTheConsolidatedStateIsNotStiff) {
  EXPECT_NEAR(first_step_ratio({}), 1.0, 0.03);
  EXPECT_GT(first_step_ratio({.flow = false}), 1.08) << "walls-only: the stiff first step should show";
  EXPECT_NEAR(first_step_ratio({.flow = false, .condition = 1e-5}), 1.0, 0.03);
}

}  // namespace
}  // namespace sscm::rve_fmu
