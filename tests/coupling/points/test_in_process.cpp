// The in-process continuum points (coupling/points/in_process.hpp: LinearPoint, RticmPoint)
// against their closed forms, and against the same laws packaged as FMUs (FmuMaterialPoint on
// build/fmu/sscm_linear.fmu and sscm_rticm.fmu with the same parameters):
// - linear: sigma_v' = sigma_v0' + eps / C_m, tangent 1/C_m (Geertsma 1973), lateral stress and
//   porosity from coupling/surrogates/uniaxial.hpp;
// - RTiCM (Pruiksma et al. 2015): a step short against the creep time is elastic with the direct
//   compressibility, d sigma = d eps / c_md, and its consistent tangent is 1/c_md;
// - in process and through the FMU the numbers are bitwise equal: both run the same object code
//   (the FMU's .so links the same static library, the linear law is the same three lines) and the
//   only extra arithmetic, MPa -> Pa (x 1e6) and the mean of two equal lateral stresses, is the
//   same on both sides or exact;
// - checkpoint() -> PointFactory::restore in a fresh point continues bitwise;
// - PointSet on two threads gives bitwise the trials of one thread, and its default thread count
//   follows the process's affinity mask;
// - a trial that makes the RTiCM stress tensile is refused (cut_increment), nothing committed.
// - in process and through the FMU the same strains are refused, with the same reason, at the
//   edges of the domain both share (coupling/surrogates/uniaxial.hpp);
// - an FMU point takes an Integer or Boolean parameter exactly or refuses it.
// The FMU comparisons hold whether or not an FMU declares `status` and `tangent_is_exact`.
#include <gtest/gtest.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bitwise.hpp"
#include "coupling/points/factory.hpp"
#include "coupling/points/fmu_point.hpp"
#include "coupling/points/in_process.hpp"
#include "coupling/points/point_set.hpp"
#include "coupling/surrogates/parameters.hpp"
#include "coupling/surrogates/rticm/rticm.hpp"

namespace sscm::coupling::test {
namespace {

constexpr double year_s = rticm::seconds_per_year;
constexpr double linear_c_m = 2e-4;  // 1/MPa: 1e-3 strain is 5 MPa
constexpr double rticm_c_m = 1e-4;   // 1/MPa, NAM 2021: c_md = 0.4 C_m = 4e-5 1/MPa

// Not the FMUs' defaults (0.215, 35, 22 MPa, nu = 0.2), so that a parameter that does not reach
// the FMU shows as a difference.
SurrogateInSitu in_situ() {
  return {.porosity = 0.25, .sigma_v0_MPa = 30.0, .sigma_h0_MPa = 20.0, .poisson_ratio = 0.25};
}

PointSpec linear_spec() {
  PointSpec s;
  s.kind = PointKind::linear;
  s.name = "linear";
  s.in_situ = in_situ();
  s.C_m_per_MPa = linear_c_m;
  return s;
}

PointSpec linear_fmu_spec() {
  PointSpec s = linear_spec();
  s.kind = PointKind::fmu;
  s.name = "linear fmu";
  s.fmu_path = SSCM_LINEAR_FMU;
  s.fmu_parameters = {{"C_m_per_MPa", linear_c_m}, {"poisson_ratio", in_situ().poisson_ratio}};
  return s;
}

PointSpec rticm_spec() {
  PointSpec s;
  s.kind = PointKind::rticm;
  s.name = "rticm";
  s.in_situ = in_situ();
  s.C_m_per_MPa = rticm_c_m;  // the rest of s.rticm: NAM 2021 defaults, as the FMU's
  return s;
}

PointSpec rticm_fmu_spec() {
  PointSpec s = rticm_spec();
  s.kind = PointKind::fmu;
  s.name = "rticm fmu";
  s.fmu_path = SSCM_RTICM_FMU;
  s.fmu_parameters = {{"C_m_per_MPa", rticm_c_m}, {"poisson_ratio", in_situ().poisson_ratio}};
  return s;
}

PointFactory& factory() {
  static PointFactory f;  // each FMU unzipped and loaded once for the whole test binary
  return f;
}

// What the FMU can say about its tangent: exact when it declares tangent_is_exact (and sets it
// to 1, as both surrogates do), false (not known to be exact) when it has no such output.
bool fmu_declares_exact_tangent(const PointSpec& fmu_spec) {
  return factory().fmu(fmu_spec.fmu_path)->model_description().find("tangent_is_exact") != nullptr;
}

// Closed form of the linear law, eps = C_m (sigma_v' - sigma_v0'), at eps = 1e-3 from the in-situ
// state of in_situ(): sigma_v' = 30 + 1e-3 / 2e-4 = 35 MPa; uniaxial strain gives
// sigma_h' = 20 + 0.25/0.75 * 5 = 21.666... MPa; solid volume conserved gives porosity
// 1 - 0.75 / 0.999; tangent 1/C_m = 5000 MPa, exact. Tolerances: a few roundings of numbers of
// order 3.5e7 Pa (one ulp is 7.5e-9 Pa), so 1e-6 Pa; 1e-3 Pa on the 5e9 Pa tangent (ulp 1e-6 Pa);
// 1e-15 on the porosity (ulp 5.6e-17).
TEST(LinearPoint, ClosedFormStressesAndExactTangent) {
  auto p = factory().make(linear_spec());
  EXPECT_EQ(p->kind(), "linear");
  const Response& r0 = p->committed().response;
  EXPECT_NEAR(r0.sigma_v_Pa, 30e6, 1e-6);
  EXPECT_NEAR(r0.sigma_h_Pa, 20e6, 1e-6);
  EXPECT_NEAR(r0.tangent_Pa, 5e9, 1e-3);
  EXPECT_NEAR(r0.porosity, 0.25, 1e-15);

  const Trial& t = p->trial(1e-3, 3600.0);
  ASSERT_TRUE(t.ok()) << t.reason;
  EXPECT_NEAR(t.response.sigma_v_Pa, 35e6, 1e-6);
  EXPECT_NEAR(t.response.sigma_h_Pa, 20e6 + 0.25 / 0.75 * 5e6, 1e-6);
  EXPECT_NEAR(t.response.tangent_Pa, 5e9, 1e-3);
  EXPECT_TRUE(t.response.tangent_exact);
  EXPECT_NEAR(t.response.eps_vol, 1e-3, 1e-18);
  EXPECT_NEAR(t.response.porosity, 1.0 - 0.75 / 0.999, 1e-15);
  EXPECT_FALSE(t.dem.has_value()) << "a continuum law has no DEM diagnostics";

  // No volume left (eps >= 1): the law has no answer; the master must cut.
  const Trial& none = p->trial(1.5, 1.0);
  EXPECT_EQ(none.refusal, Refusal::cut_increment);
  EXPECT_NE(none.reason.find("leaves no volume"), std::string::npos) << none.reason;
}

// The linear law in process and through sscm_linear.fmu: bitwise the same stresses, tangent,
// porosity and strain through a sequence of trials and commits (the same double arithmetic,
// see the file comment); the same refusal for eps >= 1.
TEST(LinearPoint, SameAnswersAsTheFmu) {
  auto in_process = factory().make(linear_spec());
  auto fmu = factory().make(linear_fmu_spec());
  EXPECT_EQ(fmu->kind(), "fmu");
  expect_same_numbers(in_process->committed().response, fmu->committed().response);
  for (const double eps : {1e-3, 2.5e-3, -5e-4, 4e-3}) {
    for (const double trial_eps : {eps + 1e-4, eps}) {
      const Trial& a = in_process->trial(trial_eps, 1.0);
      const Trial& b = fmu->trial(trial_eps, 1.0);
      ASSERT_TRUE(a.ok()) << a.reason;
      ASSERT_TRUE(b.ok()) << b.reason;
      expect_same_numbers(a.response, b.response);
      EXPECT_TRUE(a.response.tangent_exact);
      EXPECT_EQ(b.response.tangent_exact, fmu_declares_exact_tangent(linear_fmu_spec()));
      EXPECT_FALSE(a.dem.has_value());
      EXPECT_FALSE(b.dem.has_value()) << "the surrogate FMU has no (complete) DEM outputs";
    }
    in_process->commit(eps, 1.0);
    fmu->commit(eps, 1.0);
  }
  EXPECT_EQ(in_process->committed_time(), fmu->committed_time());
  const Trial& a = in_process->trial(1.5, 1.0);
  const Trial& b = fmu->trial(1.5, 1.0);
  EXPECT_EQ(a.refusal, Refusal::cut_increment);
  EXPECT_EQ(b.refusal, Refusal::cut_increment);
  EXPECT_NE(b.reason.find("leaves no volume"), std::string::npos) << b.reason;
}

// RTiCM's instantaneous limit: at the reference state the secular rate is
// sigmadot_ref (c_mref - c_md) = 3.16e-5 MPa/yr * 4e-5 /MPa ~ 4e-17 /s, and after +1e-4 strain
// (c_m = 7.7e-5 < c_mref, rate x (c_m/c_mref)^(-1/b) ~ 7) still below 1e-15 /s, so in a 1 s step
// the inelastic strain is below 1e-15 and the stress is the elastic
// 30 + 1e-4 / c_md = 30 + 1e-4 / 4e-5 = 32.5 MPa to within 1e-15 / 4e-5 MPa = 2.5e-5 Pa (plus
// CVODE's tolerance on eps_i, 1e-14 absolute, another 2.5e-4 Pa): tolerance 1e-3 Pa. The
// consistent tangent (1 - d eps_i/d eps_end) / c_md is 1/c_md = 2.5e10 Pa to the same relative
// order: tolerance 1e-3 relative is generous, 1e3 Pa. Lateral stress and porosity follow from
// sigma_v' by the uniaxial closed forms (a few roundings: 1e-6 Pa, 1e-15).
TEST(RticmPoint, ShortStepIsElasticWithTheDirectCompressibility) {
  auto p = factory().make(rticm_spec());
  EXPECT_EQ(p->kind(), "rticm");
  EXPECT_NEAR(p->committed().response.sigma_v_Pa, 30e6, 1e-6);
  EXPECT_NEAR(p->committed().response.tangent_Pa, 2.5e10, 1.0);
  const Trial& t = p->trial(1e-4, 1.0);
  ASSERT_TRUE(t.ok()) << t.reason;
  const Response& r = t.response;
  EXPECT_NEAR(r.sigma_v_Pa, 32.5e6, 1e-3);
  EXPECT_NEAR(r.tangent_Pa, 2.5e10, 1e3);
  EXPECT_TRUE(r.tangent_exact);
  EXPECT_NEAR(r.sigma_h_Pa, 20e6 + 0.25 / 0.75 * (r.sigma_v_Pa - 30e6), 1e-6);
  EXPECT_NEAR(r.eps_vol, 1e-4, 1e-19);
  EXPECT_NEAR(r.porosity, 1.0 - 0.75 / (1.0 - 1e-4), 1e-15);
  EXPECT_FALSE(t.dem.has_value()) << "a continuum law has no DEM diagnostics";

  // Over ten years the same strain relaxes: creep adds inelastic strain, so the stress is below
  // the elastic value (the sign of the secular term, not a magnitude).
  const Trial& slow = p->trial(1e-4, 10 * year_s);
  ASSERT_TRUE(slow.ok()) << slow.reason;
  EXPECT_LT(slow.response.sigma_v_Pa, r.sigma_v_Pa);
}

// RTiCM in process and through sscm_rticm.fmu, loading over years (creep matters, CVODE works):
// bitwise the same numbers through trials and commits, the FMU's .so running the same
// sscm_rticm_core object code from the same plain state (CVODE re-initialised every step, so no
// integrator history differs between the paths).
TEST(RticmPoint, SameAnswersAsTheFmu) {
  auto in_process = factory().make(rticm_spec());
  auto fmu = factory().make(rticm_fmu_spec());
  expect_same_numbers(in_process->committed().response, fmu->committed().response);
  for (const double eps : {2e-4, 5e-4, 4e-4, 9e-4}) {
    for (const double trial_eps : {eps * 1.5, eps * 0.9, eps}) {  // a Newton-like overshoot, undershoot
      const Trial& a = in_process->trial(trial_eps, year_s);
      const Trial& b = fmu->trial(trial_eps, year_s);
      ASSERT_TRUE(a.ok()) << a.reason;
      ASSERT_TRUE(b.ok()) << b.reason;
      expect_same_numbers(a.response, b.response);
      EXPECT_TRUE(a.response.tangent_exact);
      EXPECT_EQ(b.response.tangent_exact, fmu_declares_exact_tangent(rticm_fmu_spec()));
      EXPECT_FALSE(a.dem.has_value());
      EXPECT_FALSE(b.dem.has_value());
    }
    in_process->commit(eps, year_s);
    fmu->commit(eps, year_s);
  }
  EXPECT_EQ(bits(in_process->committed_time()), bits(fmu->committed_time()));
}

// A target that makes the effective stress tensile (sigma = 30 + eps / c_md < 0 for eps below
// -30 * 4e-5 = -1.2e-3) is outside RTiCM's domain: refused with cut_increment (the master cuts),
// in process and through the FMU (status 6 outside_domain, or no status: cut_increment either
// way). The committed state (response, strain, time, RTiCM plain state, checkpoint) is untouched,
// and the next trial is bitwise a fresh point's.
TEST(RticmPoint, TensileTrialIsRefusedAndLeavesTheCommittedState) {
  for (const PointSpec& spec : {rticm_spec(), rticm_fmu_spec()}) {
    SCOPED_TRACE(spec.name);
    auto p = factory().make(spec);
    p->commit(1e-4, year_s);
    const Trial before = p->committed();
    const auto checkpoint_before = p->checkpoint();
    const Trial& r = p->trial(-2e-3, year_s);
    EXPECT_EQ(r.refusal, Refusal::cut_increment);
    EXPECT_FALSE(r.reason.empty());
    expect_bitwise_equal(p->committed(), before);
    EXPECT_EQ(p->committed_eps(), 1e-4);
    EXPECT_EQ(p->committed_time(), year_s);
    EXPECT_EQ(p->checkpoint(), checkpoint_before);
    if (auto* rt = dynamic_cast<RticmPoint*>(p.get())) {
      EXPECT_EQ(rt->committed_state().eps, 1e-4);
    }
    EXPECT_THROW(p->commit(-2e-3, year_s), CommitRefused);

    auto fresh = factory().make(spec);
    fresh->commit(1e-4, year_s);
    const Trial& next = p->trial(3e-4, year_s);
    ASSERT_TRUE(next.ok()) << next.reason;
    expect_bitwise_equal(next, fresh->trial(3e-4, year_s));
  }
}

// The domain the surrogate FMUs share (coupling/surrogates/uniaxial.hpp) is the in-process
// points' too: on both sides of each of its edges the in-process point and the FMU point accept
// or refuse alike, a refusal is cut_increment in both, and the in-process reason (after its
// "linear point: " or "RTiCM point: ") is in the FMU's. With sigma_h0 = 5 MPa, nu = 0.25 and
// sigma_v0 = 30 MPa the lateral stress 5 + (sigma_v - 30) / 3 turns tensile at sigma_v = 15 MPa
// while the vertical stress is still compressive: at eps = -15 C (linear, C = C_m = 2e-4; RTiCM
// in a 1 s step, elastic with C = c_md = 4e-5); the vertical stress turns tensile at
// eps = -30 C. The pore space closes at eps = porosity = 0.25, no volume is left at eps = 1.
TEST(SurrogatePoints, RefuseTheSameStrainsAsTheirFmus) {
  const double inf = HUGE_VAL;
  struct Pair {
    PointSpec in_process, fmu;
    double C;  // the elastic compressibility of a 1 s step, 1/MPa
  };
  for (Pair pair : {Pair{linear_spec(), linear_fmu_spec(), linear_c_m},
                    Pair{rticm_spec(), rticm_fmu_spec(), 0.4 * rticm_c_m}}) {
    for (double sigma_h0 : {20.0, 5.0}) {
      pair.in_process.in_situ.sigma_h0_MPa = sigma_h0;
      pair.fmu.in_situ.sigma_h0_MPa = sigma_h0;
      SCOPED_TRACE(pair.in_process.name + ", sigma_h0 = " + std::to_string(sigma_h0));
      auto a = factory().make(pair.in_process);
      auto b = factory().make(pair.fmu);
      struct Strain {
        double eps;
        bool refused;
      };
      std::vector<Strain> strains = {{0.25, false},  {std::nextafter(0.25, 1.0), true},
                                     {0.9999, true}, {1.0, true},
                                     {1e300, true},  {-30.0 * pair.C * 1.01, true}};
      if (sigma_h0 == 5.0) {
        strains.push_back({-15.0 * pair.C * 0.99, false});
        strains.push_back({-15.0 * pair.C * 1.01, true});
      } else {
        strains.push_back({-30.0 * pair.C * 0.99, false});
      }
      for (const Strain& s : strains) {
        SCOPED_TRACE("eps = " + std::to_string(s.eps));
        const Trial& ta = a->trial(s.eps, 1.0);
        const Trial& tb = b->trial(s.eps, 1.0);
        EXPECT_EQ(ta.ok(), !s.refused) << ta.reason;
        EXPECT_EQ(tb.ok(), !s.refused) << tb.reason;
        if (!s.refused) continue;
        EXPECT_EQ(ta.refusal, Refusal::cut_increment);
        EXPECT_EQ(tb.refusal, Refusal::cut_increment);
        const std::size_t colon = ta.reason.find(": ");
        ASSERT_NE(colon, std::string::npos) << ta.reason;
        const std::string why = ta.reason.substr(colon + 2);
        EXPECT_FALSE(why.empty());
        EXPECT_NE(tb.reason.find(why), std::string::npos)
            << "in process: " << ta.reason << "\nFMU: " << tb.reason;
        expect_bitwise_equal(ta.response, a->committed().response);
      }
      // A strain that is not a number is a caller's error before any law sees it (the
      // MaterialPoint contract), for both alike.
      for (const double eps : {inf, -inf, std::nan("")}) {
        EXPECT_THROW(a->trial(eps, 1.0), std::invalid_argument);
        EXPECT_THROW(b->trial(eps, 1.0), std::invalid_argument);
      }
    }
  }
}

// An FMU point takes an Integer parameter only as an integer in the 32-bit range and a Boolean
// one only as 0 or 1: anything else is refused with a line naming the parameter, before the
// instance is initialised (no sample is made). sscm_rve's seed is an Integer, use_cache a Boolean.
TEST(FmuMaterialPoint, IntegerAndBooleanParametersAreExact) {
  const auto fmu = factory().fmu(SSCM_RVE_FMU);
  ASSERT_EQ(fmu->model_description().variable("seed").type, importer::VariableType::integer);
  ASSERT_EQ(fmu->model_description().variable("use_cache").type, importer::VariableType::boolean);
  const auto message = [&](const char* name, double value) {
    try {
      FmuMaterialPoint p(fmu, "exact", {{name, value}});
    } catch (const importer::FmuError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string model = "FMU '" + fmu->model_description().model_name + "': ";
  EXPECT_EQ(message("seed", 1.5), model + "seed is an Integer parameter; 1.5 is not a 32-bit integer");
  EXPECT_EQ(message("seed", 3e9), model + "seed is an Integer parameter; 3000000000 is not a 32-bit integer");
  EXPECT_EQ(message("seed", std::nan("")),
            model + "seed is an Integer parameter; nan is not a 32-bit integer");
  EXPECT_EQ(message("use_cache", 2.0), model + "use_cache is a Boolean parameter; 2 is not 0 or 1");
  EXPECT_EQ(message("use_cache", 0.5), model + "use_cache is a Boolean parameter; 0.5 is not 0 or 1");
}

// checkpoint() bytes restored by PointFactory::restore into a fresh point (a new FMU instance
// that was only instantiated, for the FMU kind) continue bitwise: the same committed state, then
// the same trials and commits. In-process points also give byte-identical checkpoints after the
// same history. A checkpoint of another kind is refused with a message naming both.
// One definition per surrogate parameter (coupling/surrogates/parameters.hpp): each FMU declares
// its default as start and its range as [min, max]; the in-process points and the RTiCM class
// refuse a value outside it with the definition's range (the column reader: tests/reservoir,
// column_bad_case_c_m_far_too_large).
TEST(SurrogateParameters, FmuTablesAndPointsUseOneDefinition) {
  namespace def = sscm::surrogates::parameter;
  const std::vector<const dem::Parameter*> linear{&def::C_m_per_MPa, &def::poisson_ratio};
  const std::vector<const dem::Parameter*> rticm_defs{&def::C_m_per_MPa, &def::poisson_ratio,
                                                      &def::cmd_factor,  &def::cmref_factor,
                                                      &def::b,           &def::sigma_ref_rate_MPa_per_yr,
                                                      &def::rtol,        &def::atol_strain};
  for (const auto& [path, defs] :
       {std::pair{SSCM_LINEAR_FMU, linear}, std::pair{SSCM_RTICM_FMU, rticm_defs}}) {
    const auto& md = factory().fmu(path)->model_description();
    for (const dem::Parameter* p : defs) {
      SCOPED_TRACE(std::string(path) + ": " + p->name);
      const auto& v = md.variable(p->name);
      EXPECT_EQ(v.start_value(), p->default_value);
      ASSERT_TRUE(v.min.has_value() && v.max.has_value());
      EXPECT_EQ(*v.min, p->range.lo);
      EXPECT_EQ(*v.max, p->range.hi);
    }
  }
  const auto message = [](auto&& make) {
    try {
      make();
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  // A C_m above 1 % strain per MPa (far above any sandstone) is refused by every reader.
  EXPECT_EQ(message([] { LinearPoint p(0.02, in_situ()); }),
            "linear point: C_m_per_MPa must be in (0, 0.01]; got 0.02");
  SurrogateInSitu incompressible = in_situ();
  incompressible.poisson_ratio = 0.5;
  EXPECT_EQ(message([&] { LinearPoint p(linear_c_m, incompressible); }),
            "linear point: poisson_ratio must be in [0, 0.5); got 0.5");
  rticm::Parameters bad;
  bad.compressibility_per_MPa = 0.02;
  EXPECT_EQ(message([&] { rticm::Rticm model(bad); }),
            "RTiCM parameter C_m_per_MPa must be in (0, 0.01]; got 0.02");
  rticm::Parameters slow;
  slow.b = 0.6;
  EXPECT_EQ(message([&] { rticm::Rticm model(slow); }), "RTiCM parameter b must be in [0.001, 0.5]; got 0.6");
}

TEST(PointFactory, CheckpointRestoredInAFreshPointContinuesBitwise) {
  for (const PointSpec& spec : {linear_spec(), linear_fmu_spec(), rticm_spec(), rticm_fmu_spec()}) {
    SCOPED_TRACE(spec.name);
    auto original = factory().make(spec);
    original->commit(1e-4, year_s);
    original->commit(2e-4, 0.5 * year_s);
    ASSERT_TRUE(original->trial(5e-4, year_s).ok());  // a trial after the commit is not checkpointed
    const std::vector<std::byte> bytes = original->checkpoint();
    auto restored = factory().restore(spec, bytes);
    EXPECT_EQ(restored->kind(), original->kind());
    expect_bitwise_equal(restored->committed(), original->committed());
    EXPECT_EQ(bits(restored->committed_eps()), bits(original->committed_eps()));
    EXPECT_EQ(bits(restored->committed_time()), bits(original->committed_time()));
    for (const double eps : {3e-4, 6e-4}) {
      expect_bitwise_equal(restored->trial(eps, year_s), original->trial(eps, year_s));
      original->commit(eps, year_s);
      restored->commit(eps, year_s);
    }
    expect_bitwise_equal(restored->committed(), original->committed());
    if (spec.kind != PointKind::fmu) {
      EXPECT_EQ(restored->checkpoint(), original->checkpoint());
    }
  }
  auto linear = factory().make(linear_spec());
  try {
    factory().restore(rticm_spec(), linear->checkpoint());
    FAIL() << "a linear checkpoint restored as an RTiCM point";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'linear'"), std::string::npos) << what;
    EXPECT_NE(what.find("'rticm'"), std::string::npos) << what;
  }
}

// PointSet::add_made: the points made on two threads are added in the order of their index
// (each its own in-situ stress here), and when two of them fail every other is still made, none
// is added, and the error rethrown is the lowest index's, whichever thread failed first.
TEST(PointSet, AddMadeKeepsTheOrderAndRethrowsTheLowestFailure) {
  PointSet set(2);
  set.add_made(6, [](std::size_t i) {
    PointSpec spec = rticm_spec();
    spec.in_situ.sigma_v0_MPa = 20.0 + static_cast<double>(i);
    return factory().make(spec);
  });
  ASSERT_EQ(set.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_EQ(set[i].committed().response.sigma_v_Pa, (20.0 + static_cast<double>(i)) * 1e6) << i;
  std::atomic<int> made{0};
  PointSet failing(2);
  try {
    failing.add_made(6, [&](std::size_t i) -> std::unique_ptr<MaterialPoint> {
      ++made;
      if (i == 4 || i == 2) throw std::runtime_error("point " + std::to_string(i));
      return factory().make(rticm_spec());
    });
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "point 2");
  }
  EXPECT_EQ(made.load(), 6);
  EXPECT_EQ(failing.size(), 0u);
}

// PointSet's work order: the costliest first, by the costs add_made is given, then by each point's
// wall time in its trials over the last committed step; ties in index order. On one thread the
// points then run in that order.
TEST(PointSet, ThreadsTakeTheCostliestPointFirst) {
  PointSet set(1);
  set.add_made(
      4, [](std::size_t) { return factory().make(rticm_spec()); }, std::vector<double>{1.0, 3.0, 2.0, 3.0});
  EXPECT_EQ(set.work_order(), (std::vector<std::size_t>{1, 3, 2, 0}));
  std::vector<std::size_t> ran;
  set.for_each_point([&](std::size_t i, MaterialPoint&) {
    ran.push_back(i);
    if (i == 2) std::this_thread::sleep_for(std::chrono::milliseconds(30));
  });
  EXPECT_EQ(ran, (std::vector<std::size_t>{1, 3, 2, 0}));
  // Until a commit the costs still order the work; after it, point 2's 30 ms lead.
  EXPECT_EQ(set.work_order(), (std::vector<std::size_t>{1, 3, 2, 0}));
  set.commit(std::vector<double>(4, 0.0), 0.0);
  EXPECT_EQ(set.work_order().front(), 2u);
  EXPECT_THROW(set.add_made(
                   2, [](std::size_t) { return factory().make(rticm_spec()); }, std::vector<double>{1.0}),
               std::invalid_argument);
}

// PointSet: a point's trial depends only on its own committed state and arguments, so running
// eight RTiCM points on two threads gives bitwise the trials of one thread, refusals included
// (one strain is tensile), and the same again after a commit.
TEST(PointSet, TwoThreadsGiveTheTrialsOfOne) {
  PointSet serial(1), threaded(2);
  EXPECT_EQ(threaded.threads(), 2);
  for (int i = 0; i < 8; ++i) {
    PointSpec spec = rticm_spec();
    spec.name = "rticm " + std::to_string(i);
    spec.in_situ.sigma_v0_MPa = 25.0 + i;  // different points, different states
    serial.add(factory().make(spec));
    threaded.add(factory().make(spec));
  }
  std::vector<double> eps(8);
  for (int i = 0; i < 8; ++i) eps[i] = 1e-4 * (i + 1) * (i % 2 ? 1.0 : 0.5);
  std::vector<double> with_tensile = eps;
  with_tensile[3] = -5e-3;
  for (int step = 0; step < 2; ++step) {
    for (const auto* strains : {&with_tensile, &eps}) {
      const std::vector<Trial> a = serial.trials(*strains, 5 * year_s);
      const std::vector<Trial> b = threaded.trials(*strains, 5 * year_s);
      ASSERT_EQ(a.size(), 8u);
      ASSERT_EQ(b.size(), 8u);
      for (int i = 0; i < 8; ++i) expect_bitwise_equal(a[i], b[i]);
      EXPECT_EQ(a[3].ok(), strains == &eps);
    }
    serial.commit(eps, 5 * year_s);
    threaded.commit(eps, 5 * year_s);
    for (double& e : eps) e *= 2.0;
    with_tensile = eps;
    with_tensile[3] = -5e-3;
  }
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(serial[i].checkpoint(), threaded[i].checkpoint());
  EXPECT_THROW(serial.trials(std::vector<double>(7, 0.0), 1.0), std::invalid_argument);
}

// The default thread count follows the CPUs this process may run on, not the machine's count: a
// process bound to one CPU (here by its own affinity mask, as taskset, a cpuset or an MPI
// launcher's binding would set it) gets one point thread, where hardware_concurrency would have
// given every core of the machine onto that one CPU. Ranks on a node share what they see.
TEST(PointSet, DefaultThreadsFollowTheAffinityMask) {
  cpu_set_t saved;
  ASSERT_EQ(sched_getaffinity(0, sizeof(saved), &saved), 0);
  EXPECT_EQ(usable_cores(), CPU_COUNT(&saved));
  int first = 0;
  while (!CPU_ISSET(first, &saved)) ++first;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(first, &one);
  ASSERT_EQ(sched_setaffinity(0, sizeof(one), &one), 0);
  const int bound = usable_cores();
  ASSERT_EQ(sched_setaffinity(0, sizeof(saved), &saved), 0);  // restore before any expectation
  EXPECT_EQ(bound, 1);
  EXPECT_EQ(default_threads(bound, 1), 1);
  EXPECT_EQ(default_threads(8, 2), 4);  // two unbound ranks share a node's 8 cores
  EXPECT_EQ(default_threads(1, 2), 1);  // bound to one core each: one thread each, never 0
  EXPECT_EQ(default_threads(7, 0), 7);  // a bad rank count counts as one
}

}  // namespace
}  // namespace sscm::coupling::test
