// The DEM digital sample as a MaterialPoint two ways: FmuMaterialPoint on build/fmu/sscm_rve.fmu
// and RveMaterialPoint in process, with the same settings: the small sample of
// tests/coupling/rve_fmu/ (the 21.5 % sample at size_factor 0.3, ~150 grains, consolidated to
// sigma_v0' = 10, sigma_h0' = 6 MPa) so each test takes seconds. The consolidated state is cached
// in $SSCM_RVE_CACHE_DIR (a folder of the test build, set by CMakeLists.txt), so the sample is
// consolidated once per build and both paths start from the same in-situ state.
//
// Both paths run the same object code (the FMU's .so links the same static sscm_rve_point
// library), single-threaded, from the same in-situ state, so their answers are bitwise equal;
// the only extra arithmetic (MPa -> Pa, x 1e6, and the mean of sigma_xx and sigma_yy) is the same
// on both sides. Checked here: the in-situ state and a trial are bitwise equal; a repeated trial
// is answered from the memo (no DEM step); Newton-like trials then commit equal a direct commit
// (the FMU path rolls back with fmi2SetFMUstate, the in-process one by copying its committed
// sample in memory); the
// DEM diagnostics are there; a checkpoint restored by PointFactory::restore continues bitwise;
// checkpoints keep their size from step to step, and a flipped byte or an older format of the
// checkpoint or of the point state inside it is refused with a one-line message. Continued
// trials (in process only): a correction that goes on from a trial costs a fraction of one,
// lands beside a fresh trial to the same strain, reports the secant from the committed state, and
// a commit that runs it again gives the state it had.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <vector>

#include "bitwise.hpp"
#include "coupling/points/factory.hpp"
#include "dem/common/binary.hpp"

namespace sscm::coupling::test {
namespace {

constexpr double dt_s = 1.0;  // quasi-static: the RVE ignores the step's duration

SurrogateInSitu small_in_situ() { return {.porosity = 0.215, .sigma_v0_MPa = 10.0, .sigma_h0_MPa = 6.0}; }

PointSpec rve_spec() {
  PointSpec s;
  s.kind = PointKind::rve;
  s.name = "rve";
  s.in_situ = small_in_situ();
  s.rve.size_factor = 0.3;
  s.rve.threads = 1;
  s.rve.use_cache = true;
  return s;
}

PointSpec rve_fmu_spec() {
  PointSpec s;
  s.kind = PointKind::fmu;
  s.name = "rve fmu";
  s.in_situ = small_in_situ();
  s.fmu_path = SSCM_RVE_FMU;
  s.fmu_parameters = {{"size_factor", 0.3}, {"threads", 1}, {"use_cache", 1}};
  return s;
}

PointFactory& factory() {
  static PointFactory f;
  return f;
}

// The in-situ state (consolidated, or the cached consolidation) and one trial at eps = 2e-4 are
// bitwise the same in process and through the FMU (same code, same state; see the file comment).
// Physics checked on the way: the in-situ vertical stress is the consolidation target within the
// 1 % equilibrium tolerance of the consolidation; the trial compresses the sample further, so the
// vertical stress rises and the secant tangent is positive; the tangent is a secant (not exact);
// the DEM diagnostics are there (contacts carry force, particle steps were spent).
TEST(RvePoints, InSituAndATrialAreTheSameInProcessAndThroughTheFmu) {
  auto in_process = factory().make(rve_spec());
  auto fmu = factory().make(rve_fmu_spec());
  EXPECT_EQ(in_process->kind(), "rve");
  EXPECT_EQ(fmu->kind(), "fmu");
  expect_bitwise_equal(in_process->committed(), fmu->committed());
  const Response& r0 = in_process->committed().response;
  EXPECT_NEAR(r0.sigma_v_Pa, 10e6, 0.01 * 10e6);
  EXPECT_NEAR(r0.sigma_h_Pa, 6e6, 0.01 * 6e6);
  EXPECT_FALSE(r0.tangent_exact);
  ASSERT_TRUE(in_process->committed().dem.has_value());
  EXPECT_GT(in_process->committed().dem->contacts, 0);

  const Trial& a = in_process->trial(2e-4, dt_s);
  const Trial& b = fmu->trial(2e-4, dt_s);
  ASSERT_TRUE(a.ok()) << a.reason;
  ASSERT_TRUE(b.ok()) << b.reason;
  expect_bitwise_equal(a, b);
  EXPECT_GT(a.response.sigma_v_Pa, r0.sigma_v_Pa);
  EXPECT_GT(a.response.tangent_Pa, 0.0);
  EXPECT_FALSE(a.response.tangent_exact);
  EXPECT_NEAR(a.response.eps_vol, 2e-4, 1e-12);  // uniaxial strain: eps_vol = eps_zz to round-off
  ASSERT_TRUE(a.dem.has_value());
  EXPECT_GT(a.dem->contacts, 0);
  EXPECT_GT(a.dem->particle_steps, in_process->committed().dem->particle_steps);
}

// The memo: trial(2e-4) twice costs one DEM step (trials_computed unchanged, the same answer),
// both ways.
TEST(RvePoints, RepeatedTrialIsMemoised) {
  for (const PointSpec& spec : {rve_spec(), rve_fmu_spec()}) {
    SCOPED_TRACE(spec.name);
    auto p = factory().make(spec);
    const Trial first = p->trial(2e-4, dt_s);
    ASSERT_TRUE(first.ok()) << first.reason;
    const std::int64_t computed = p->trials_computed();
    EXPECT_EQ(computed, 1);
    expect_bitwise_equal(p->trial(2e-4, dt_s), first);
    EXPECT_EQ(p->trials_computed(), computed);
  }
}

// A Newton-like load step: trial(2e-4), trial(3e-4), commit(2e-4). The commit is of a trial that
// is not the live one, so the point must roll back (FMU: fmi2SetFMUstate to the committed state;
// in process: copy the committed sample into the live one) and run it again; the committed state is then
// bitwise a direct commit(2e-4)'s, and so is the next trial from it (the live DEM state, not only the
// reported numbers, is the same).
TEST(RvePoints, NewtonTrialsThenCommitEqualADirectCommit) {
  for (const PointSpec& spec : {rve_fmu_spec(), rve_spec()}) {
    SCOPED_TRACE(spec.name);
    auto newton = factory().make(spec);
    auto direct = factory().make(spec);
    ASSERT_TRUE(newton->trial(2e-4, dt_s).ok());
    ASSERT_TRUE(newton->trial(3e-4, dt_s).ok());
    newton->commit(2e-4, dt_s);
    EXPECT_EQ(newton->trials_computed(), 3) << "the commit re-ran the trial";
    direct->commit(2e-4, dt_s);
    expect_bitwise_equal(newton->committed(), direct->committed());
    expect_bitwise_equal(newton->trial(4e-4, dt_s), direct->trial(4e-4, dt_s));
  }
}

// checkpoint() -> PointFactory::restore into a fresh point (FMU: an instance that was only
// instantiated, then fmi2DeSerializeFMUstate; in process: the RVE checkpoint bytes) gives the
// committed state bitwise and the next trial bitwise.
TEST(RvePoints, CheckpointRestoredThroughTheFactoryContinuesBitwise) {
  for (const PointSpec& spec : {rve_spec(), rve_fmu_spec()}) {
    SCOPED_TRACE(spec.name);
    auto original = factory().make(spec);
    original->commit(2e-4, dt_s);
    const std::vector<std::byte> bytes = original->checkpoint();
    auto restored = factory().restore(spec, bytes);
    expect_bitwise_equal(restored->committed(), original->committed());
    EXPECT_EQ(bits(restored->committed_eps()), bits(2e-4));
    EXPECT_EQ(bits(restored->committed_time()), bits(dt_s));
    expect_bitwise_equal(restored->trial(4e-4, dt_s), original->trial(4e-4, dt_s));
  }
}

// The checkpoint of the in-process point has the same size after one and after ten commits (no
// curve records, the committed trial's reason empty; steps of 1e-7 keep the contact lists).
TEST(RvePoints, CheckpointKeepsItsSize) {
  auto p = factory().make(rve_spec());
  p->commit(1e-7, dt_s);
  const std::size_t one = p->checkpoint().size();
  for (int k = 2; k <= 10; ++k) p->commit(1e-7 * k, dt_s);
  EXPECT_EQ(p->checkpoint().size(), one);
}

// A flipped byte of a checkpoint is refused with a one-line message naming what is damaged: the
// checkpoint's checksum catches it before the point's state is read. Sampled every 1/100 of
// the blob past its tag; in the tag, the blob is another kind's.
TEST(RvePoints, FlippedByteOfACheckpointIsRefused) {
  auto p = factory().make(rve_spec());
  p->commit(2e-4, dt_s);
  const std::vector<std::byte> bytes = p->checkpoint();
  const std::size_t stride = std::max<std::size_t>(1, bytes.size() / 100);
  for (std::size_t k = 0; k < bytes.size(); k += (k < 8 ? 1 : stride)) {
    auto bad = bytes;
    bad[k] ^= std::byte{0x80};
    try {
      (void)factory().restore(rve_spec(), bad);
      ADD_FAILURE() << "byte " << k << " flipped and accepted";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("material-point checkpoint: ", 0), 0u) << what;
      if (k >= 8) {
        EXPECT_NE(what.find("damaged (checksum mismatch)"), std::string::npos) << what;
      }
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

// Inside an intact checkpoint, a damaged point state (resealed checkpoint around a flipped byte
// of the RVE point's blob) is refused naming the point state; so is an older format of it.
TEST(RvePoints, DamagedOrOldPointStateInsideACheckpointIsRefused) {
  auto p = factory().make(rve_spec());
  p->commit(2e-4, dt_s);
  const std::vector<std::byte> whole = p->checkpoint();
  const CheckpointHeader h = parse_checkpoint(whole);  // h.body views `whole`
  const auto reframed = [&](std::vector<std::byte> body) {
    // The framing of material_point.cpp: tag, kind, eps, time, the committed trial, the body's
    // length and bytes, the checksum; everything up to the body's length is kept.
    dem::common::ByteWriter w;
    const std::size_t head = whole.size() - sizeof(std::uint64_t) - h.body.size() - sizeof(std::uint64_t);
    w.bytes().assign(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(head));
    w.put_bytes(body);
    return w.take_sealed();
  };
  std::vector<std::byte> body(h.body.begin(), h.body.end());
  ASSERT_NO_THROW((void)factory().restore(rve_spec(), reframed(body)));  // the reframing is right
  auto damaged = body;
  damaged[body.size() / 2] ^= std::byte{0x01};
  try {
    (void)factory().restore(rve_spec(), reframed(damaged));
    ADD_FAILURE() << "a damaged point state was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "sscm_rve point state: damaged (checksum mismatch)");
  }
  auto old = body;
  const std::uint64_t old_tag = 0x5343534d50544e31ull;  // "SCSMPTN1"
  std::memcpy(old.data(), &old_tag, sizeof old_tag);
  try {
    (void)factory().restore(rve_spec(), reframed(old));
    ADD_FAILURE() << "an old-format point state was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("an older format (version 1; this build reads version 2)"),
              std::string::npos)
        << e.what();
  }
}

// A checkpoint of the format before the checksum (tag "SSCMMPT2") is refused as an older format.
TEST(RvePoints, OlderCheckpointFormatIsRefusedAsSuch) {
  auto p = factory().make(rve_spec());
  auto bytes = p->checkpoint();
  const std::uint64_t old_tag = 0x3254504d4d435353ull;  // "SSCMMPT2", the old byte order
  std::memcpy(bytes.data(), &old_tag, sizeof old_tag);
  try {
    (void)factory().restore(rve_spec(), bytes);
    ADD_FAILURE() << "an old-format checkpoint was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("older format"), std::string::npos) << e.what();
  }
}

// A trial to 2e-4, then a correction on to 2.05e-4 (continued), against a fresh trial to 2.05e-4
// on a second point from the same in-situ state. The continued part costs a fraction of a trial
// in time steps (its walls move 2.5 % of the way); its stress lies beside the fresh trial's,
// within 0.2 % of the step's stress change (0.02 % here; a continued part is stiffer than the secant; on the
// column's samples the difference is 0.1-0.2 % of a step's); its tangent is the secant of the
// whole step, from the committed state.
TEST(RvePoints, AContinuedTrialCostsAFractionOfOneAndLandsBesideAFreshOne) {
  auto p = factory().make(rve_spec());
  auto fresh = factory().make(rve_spec());
  p->set_continue_trials(true);
  ASSERT_TRUE(p->continues_trials());
  const Trial& c0 = p->committed();
  const Trial a = p->trial(2e-4, dt_s);
  const Trial b = p->trial(2.05e-4, dt_s);
  ASSERT_TRUE(a.ok()) << a.reason;
  ASSERT_TRUE(b.ok()) << b.reason;
  EXPECT_EQ(p->trials_continued(), 1);
  const Trial f = fresh->trial(2.05e-4, dt_s);
  ASSERT_TRUE(f.ok()) << f.reason;
  const double step_cost = a.dem->particle_steps - c0.dem->particle_steps;
  const double continued_cost = b.dem->particle_steps - a.dem->particle_steps;
  EXPECT_GT(continued_cost, 0.0);
  EXPECT_LT(continued_cost, 0.3 * step_cost);
  const double change = f.response.sigma_v_Pa - c0.response.sigma_v_Pa;
  EXPECT_GT(change, 0.0);
  EXPECT_NEAR(b.response.sigma_v_Pa, f.response.sigma_v_Pa, 2e-3 * change);
  const double secant =
      (b.response.sigma_v_Pa - c0.response.sigma_v_Pa) / (b.response.eps_vol - c0.response.eps_vol);
  EXPECT_NEAR(b.response.tangent_Pa, secant, 1e-6 * secant);
}

// trial(2e-4), trial(2.05e-4) (continued), trial(1e-4) (from the committed state), then
// commit(2.05e-4): the commit runs 2e-4 and its continuation again, and the committed DEM state is
// bitwise that of a point that committed the continued trial while it was live (the next trial
// from it too).
TEST(RvePoints, ACommitOfAContinuedTrialThatIsNotLiveRunsItsPartsAgain) {
  auto p = factory().make(rve_spec());
  auto live = factory().make(rve_spec());
  p->set_continue_trials(true);
  live->set_continue_trials(true);
  ASSERT_TRUE(p->trial(2e-4, dt_s).ok());
  const Trial continued = p->trial(2.05e-4, dt_s);
  ASSERT_TRUE(p->trial(1e-4, dt_s).ok());
  p->commit(2.05e-4, dt_s);
  EXPECT_EQ(p->trials_computed(), 5);
  EXPECT_EQ(p->trials_continued(), 2);
  ASSERT_TRUE(live->trial(2e-4, dt_s).ok());
  ASSERT_TRUE(live->trial(2.05e-4, dt_s).ok());
  live->commit(2.05e-4, dt_s);
  expect_bitwise_equal(p->committed(), continued);
  expect_bitwise_equal(p->committed(), live->committed());
  expect_bitwise_equal(p->trial(3e-4, dt_s), live->trial(3e-4, dt_s));
}

}  // namespace
}  // namespace sscm::coupling::test
