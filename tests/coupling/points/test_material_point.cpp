// The MaterialPoint contract (coupling/material_point.hpp) through MockMaterialPoint, whose law
// is a lambda (libcosim's mock_slave), so every check is about the base class a Newton master
// relies on, not about a law:
// - trials never touch the committed state, so many trials then commit equal one direct commit;
// - the memo: equal arguments answer without calling the law, also after other trials;
// - commit() of a trial that was answered from the memo but is not the live one runs it again;
// - a refused trial (typed cut_increment or material_failure) changes nothing, and committing it
//   throws CommitRefused;
// - a step-cutting master reaches its target (the port of the old StepCuttingMasterReachesTarget);
// - non-finite or negative arguments are errors, not trials;
// - checkpoint() bytes carry the committed state (parse_checkpoint round trip);
// - continued trials: only a trial that goes on the way the live one went continues it, never
//   with the setting off or after a refusal or a commit, and a commit that has to run a
//   continued trial again runs its parts, so its committed state is the trial's.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "bitwise.hpp"
#include "coupling/material_point.hpp"

namespace sscm::coupling::test {
namespace {

// A path-dependent mock law, so that a trial computed from a wrong committed state (eps, time or
// previous response) would show in its answer: the stress depends on the end time and on the
// committed stress, and a DEM-like counter (broken_grains) counts accepted loading steps.
// It refuses increments of more than 2^-8 (about 3.9e-3) from the committed strain with
// cut_increment (a power of two keeps the cutting test exact in binary), and total strains beyond
// 2^-5 with material_failure (the sample broke down).
constexpr double max_increment = 0x1p-8;
constexpr double breakdown_strain = 0x1p-5;

Trial viscous_law(double eps, double t_end_s, double committed_eps, const Trial& committed) {
  Trial t;
  if (std::abs(eps - committed_eps) > max_increment) {
    t = committed;
    t.refusal = Refusal::cut_increment;
    t.reason = "mock: increment too large";
    return t;
  }
  if (eps > breakdown_strain) {
    t = committed;
    t.refusal = Refusal::material_failure;
    t.reason = "mock: breakdown";
    return t;
  }
  Response& r = t.response;
  r.sigma_v_Pa = 35e6 + 5e9 * eps + 1e5 * std::sin(t_end_s) + 0.5e-3 * (committed.response.sigma_v_Pa - 35e6);
  r.sigma_h_Pa = 0.25 * r.sigma_v_Pa;
  r.tangent_Pa = 5e9;
  r.tangent_exact = true;
  r.eps_vol = eps;
  r.porosity = 1.0 - 0.785 / (1.0 - eps);
  DemDiagnostics d = committed.dem.value_or(DemDiagnostics{});
  d.broken_grains += eps > committed_eps ? 1 : 0;
  d.particle_steps += 1.0;
  t.dem = d;
  return t;
}

Response in_situ() {
  Response r;
  r.sigma_v_Pa = 35e6;
  r.sigma_h_Pa = 22e6;
  r.porosity = 0.215;
  return r;
}

// A Newton master's load step: iterates with trials from one committed state (overshooting,
// undershooting, converging), then commits the converged strain. The committed state must be
// bitwise the one a master that knew the answer and committed directly gets: the trials leave no
// trace. The second load step checks that what was committed is also what the next step starts
// from. Exact comparison: the same law on the same committed state must give the same bits.
TEST(MockMaterialPoint, NewtonTrialsThenCommitEqualADirectCommit) {
  MockMaterialPoint newton(viscous_law, in_situ()), direct(viscous_law, in_situ());
  for (const double eps : {3e-3, 1e-3, 2.5e-3, 2e-3, 2.2e-3}) ASSERT_TRUE(newton.trial(eps, 0.5).ok());
  newton.commit(2e-3, 0.5);  // answered from the memo, then run again (2.2e-3 is the live trial)
  direct.commit(2e-3, 0.5);
  expect_bitwise_equal(newton.committed(), direct.committed());
  EXPECT_EQ(bits(newton.committed_eps()), bits(direct.committed_eps()));
  EXPECT_EQ(bits(newton.committed_time()), bits(direct.committed_time()));
  EXPECT_EQ(newton.checkpoint(), direct.checkpoint());

  for (const double eps : {5e-3, 3.5e-3, 4e-3}) ASSERT_TRUE(newton.trial(eps, 0.25).ok());
  newton.commit(4e-3, 0.25);
  direct.commit(4e-3, 0.25);
  expect_bitwise_equal(newton.committed(), direct.committed());
  EXPECT_EQ(bits(newton.committed_time()), bits(0.75));  // 0.5 + 0.25, exact in binary
  EXPECT_EQ(newton.checkpoint(), direct.checkpoint());
}

// The memo: a repeated trial is the stored answer (the same object, the law not called); a trial
// repeated after another one is answered from the memo too, bitwise as the first time; another
// dt is another trial; dt = 0 at the committed strain is the committed state itself (no call).
TEST(MockMaterialPoint, MemoAnswersRepeatedTrialsWithoutTheLaw) {
  MockMaterialPoint mp(viscous_law, in_situ());
  const Trial& first = mp.trial(1e-3, 1.0);
  const Trial first_copy = first;
  EXPECT_EQ(mp.law_calls(), 1);
  const Trial& again = mp.trial(1e-3, 1.0);
  EXPECT_EQ(&again, &first) << "the same stored answer";
  EXPECT_EQ(mp.law_calls(), 1);

  ASSERT_TRUE(mp.trial(2e-3, 1.0).ok());
  EXPECT_EQ(mp.law_calls(), 2);
  expect_bitwise_equal(mp.trial(1e-3, 1.0), first_copy);
  EXPECT_EQ(mp.law_calls(), 2);
  EXPECT_EQ(mp.trials_computed(), 2);

  const Trial& later = mp.trial(1e-3, 2.0);  // the same strain at another time
  EXPECT_EQ(mp.law_calls(), 3);
  EXPECT_NE(bits(later.response.sigma_v_Pa), bits(first_copy.response.sigma_v_Pa));

  expect_bitwise_equal(mp.trial(0.0, 0.0), mp.committed());
  EXPECT_EQ(mp.law_calls(), 3);
  EXPECT_EQ(mp.committed_eps(), 0.0) << "trials commit nothing";
}

// commit() after trial(e1), trial(e2), trial(e1): the memo answered e1, but an implementation's
// live state is e2's, so commit(e1) must run e1 again (one more law call) before accepting; a
// commit right after its own trial reuses it (no call); a commit with no trial computes once.
TEST(MockMaterialPoint, CommitAfterAMemoHitOfAnEarlierTrialRunsItAgain) {
  MockMaterialPoint mp(viscous_law, in_situ());
  const Trial e1 = mp.trial(1e-3, 1.0);
  ASSERT_TRUE(mp.trial(2e-3, 1.0).ok());
  ASSERT_TRUE(mp.trial(1e-3, 1.0).ok());
  EXPECT_EQ(mp.law_calls(), 2);
  mp.commit(1e-3, 1.0);
  EXPECT_EQ(mp.law_calls(), 3);
  EXPECT_EQ(mp.trials_computed(), 3);
  expect_bitwise_equal(mp.committed(), e1);

  ASSERT_TRUE(mp.trial(3e-3, 1.0).ok());
  EXPECT_EQ(mp.law_calls(), 4);
  mp.commit(3e-3, 1.0);
  EXPECT_EQ(mp.law_calls(), 4) << "the last trial is the live one: no re-run";

  mp.commit(4e-3, 1.0);
  EXPECT_EQ(mp.law_calls(), 5);
  EXPECT_EQ(mp.committed_eps(), 4e-3);
  EXPECT_EQ(mp.committed_time(), 3.0);  // three steps of 1 s, exact
  // commit at the committed strain with dt = 0 moves nothing and calls nothing.
  const auto before = mp.checkpoint();
  mp.commit(4e-3, 0.0);
  EXPECT_EQ(mp.checkpoint(), before);
  EXPECT_EQ(mp.law_calls(), 5);
}

// A refused trial is an answer, not a state change: the committed response, strain, time and
// checkpoint bytes are what they were, commit() of it throws CommitRefused (typed, with the
// reason), and the point goes on from the committed state. Both refusals are typed as the law
// returned them: cut_increment (try smaller) and material_failure (stop).
TEST(MockMaterialPoint, RefusedTrialLeavesTheCommittedStateAlone) {
  MockMaterialPoint mp(viscous_law, in_situ());
  mp.commit(1e-3, 1.0);
  const Trial before = mp.committed();
  const auto checkpoint_before = mp.checkpoint();

  const Trial& too_far = mp.trial(1e-2, 1.0);  // an increment of 9e-3 > 2^-8
  EXPECT_EQ(too_far.refusal, Refusal::cut_increment);
  EXPECT_FALSE(too_far.ok());
  EXPECT_EQ(too_far.reason, "mock: increment too large");
  expect_bitwise_equal(mp.committed(), before);
  EXPECT_EQ(mp.committed_eps(), 1e-3);
  EXPECT_EQ(mp.committed_time(), 1.0);
  EXPECT_EQ(mp.checkpoint(), checkpoint_before);
  try {
    mp.commit(1e-2, 1.0);
    FAIL() << "commit of a refused trial";
  } catch (const CommitRefused& e) {
    EXPECT_NE(std::string(e.what()).find("mock: increment too large"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cut_increment"), std::string::npos) << e.what();
  }
  EXPECT_EQ(mp.checkpoint(), checkpoint_before);
  mp.commit(3e-3, 1.0);  // a smaller increment goes through
  EXPECT_EQ(mp.committed_eps(), 3e-3);

  // Walk to the breakdown strain in steps the law accepts, then one beyond it.
  MockMaterialPoint brittle(viscous_law, in_situ());
  for (int k = 1; k <= 8; ++k) brittle.commit(k * max_increment, 1.0);  // 8 x 2^-8 = 2^-5, exact
  const auto at_limit = brittle.checkpoint();
  const Trial& broken = brittle.trial(breakdown_strain + 0x1p-10, 1.0);
  EXPECT_EQ(broken.refusal, Refusal::material_failure);
  EXPECT_EQ(broken.reason, "mock: breakdown");
  EXPECT_THROW(brittle.commit(breakdown_strain + 0x1p-10, 1.0), CommitRefused);
  EXPECT_EQ(brittle.checkpoint(), at_limit);
}

// The master pattern of material_point.hpp with step cutting: try the whole increment; on
// cut_increment halve it (nothing to roll back: the trial did not touch the committed state).
// The law accepts at most 2^-8 per step, so a target of 2^-6 in one go is refused twice (2^-6,
// 2^-7) and then reached in four steps of 2^-8 of 1 s each, all exact in binary (hence EXPECT_EQ).
// Six law calls: two refused trials, four accepted ones, and no re-run at commit (each commit is
// of the trial just computed).
TEST(MockMaterialPoint, StepCuttingMasterReachesTarget) {
  MockMaterialPoint mp(viscous_law, in_situ());
  const double target = 0x1p-6, total_time = 4.0;
  double increment = target;
  int refusals = 0;
  while (mp.committed_eps() < target) {
    increment = std::min(increment, target - mp.committed_eps());
    const double eps = mp.committed_eps() + increment;
    const double dt = total_time * increment / target;
    const Trial& r = mp.trial(eps, dt);
    if (r.refusal == Refusal::cut_increment) {
      increment *= 0.5;
      ++refusals;
      continue;
    }
    ASSERT_TRUE(r.ok()) << r.reason;
    mp.commit(eps, dt);
  }
  EXPECT_EQ(refusals, 2);
  EXPECT_EQ(mp.committed_eps(), target);
  EXPECT_EQ(mp.committed().response.eps_vol, target);
  ASSERT_TRUE(mp.committed().dem.has_value());
  EXPECT_EQ(mp.committed().dem->broken_grains, 4);  // four accepted loading steps of 2^-8
  EXPECT_EQ(mp.committed_time(), total_time);
  EXPECT_EQ(mp.law_calls(), 6);
  EXPECT_EQ(mp.trials_computed(), 6);
}

// Arguments a trial cannot have (non-finite strain, negative or non-finite dt) are programming
// errors: std::invalid_argument from trial() and commit(), before the law is called, nothing
// memoised or committed. An empty law is refused at construction.
TEST(MockMaterialPoint, InvalidArgumentsThrow) {
  MockMaterialPoint mp(viscous_law, in_situ());
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const auto before = mp.checkpoint();
  for (const double eps : {nan, inf, -inf}) {
    EXPECT_THROW(mp.trial(eps, 1.0), std::invalid_argument) << eps;
    EXPECT_THROW(mp.commit(eps, 1.0), std::invalid_argument) << eps;
  }
  for (const double dt : {-1.0, -1e-300, nan, inf}) {
    EXPECT_THROW(mp.trial(1e-3, dt), std::invalid_argument) << dt;
    EXPECT_THROW(mp.commit(1e-3, dt), std::invalid_argument) << dt;
  }
  EXPECT_EQ(mp.law_calls(), 0);
  EXPECT_EQ(mp.trials_computed(), 0);
  EXPECT_EQ(mp.checkpoint(), before);
  EXPECT_THROW(MockMaterialPoint(MockMaterialPoint::Law{}, in_situ()), std::invalid_argument);
}

// checkpoint() frames the committed state (kind, strain, time, the whole committed trial with
// its DEM diagnostics) and the implementation's bytes (none for the mock); parse_checkpoint gives
// it back bitwise. Bytes that are not a checkpoint (truncated, wrong magic) are an error, not a
// state.
TEST(MockMaterialPoint, CheckpointHeaderRoundTrips) {
  MockMaterialPoint mp(viscous_law, in_situ());
  mp.commit(1e-3, 0.5);
  mp.commit(3e-3, 0.25);
  const std::vector<std::byte> bytes = mp.checkpoint();
  const CheckpointHeader h = parse_checkpoint(bytes);
  EXPECT_EQ(h.kind, "mock");
  EXPECT_EQ(bits(h.committed_eps), bits(3e-3));
  EXPECT_EQ(bits(h.committed_time), bits(0.75));
  ASSERT_TRUE(h.committed.dem.has_value());
  expect_bitwise_equal(h.committed, mp.committed());
  EXPECT_TRUE(h.body.empty());

  // The in-situ state has no DEM diagnostics: absent, not zeros, after the round trip.
  MockMaterialPoint fresh(viscous_law, in_situ());
  const CheckpointHeader h0 = parse_checkpoint(fresh.checkpoint());
  EXPECT_FALSE(h0.committed.dem.has_value());
  expect_bitwise_equal(h0.committed.response, in_situ());

  const std::vector<std::byte> truncated(bytes.begin(), bytes.end() - 1);
  EXPECT_THROW(parse_checkpoint(truncated), std::runtime_error);
  std::vector<std::byte> foreign = bytes;
  foreign[0] ^= std::byte{0xff};
  EXPECT_THROW(parse_checkpoint(foreign), std::runtime_error);
  EXPECT_THROW(parse_checkpoint({}), std::runtime_error);
}

// A material point with a live state (like the FMU, RVE and RTiCM points), to check that commit()
// accepts the live state of the trial it commits even when the trial computed after it threw
// half-way (an FMU error, a bad input found late): the implementation's live state may then be
// anything, so the base must not take the earlier trial for the live one.
class LiveStatePoint final : public MaterialPoint {
 public:
  LiveStatePoint() {
    Trial t;
    t.response = in_situ();
    set_committed(t, 0.0, 0.0);
  }
  std::string_view kind() const override { return "mock"; }
  double accepted_live_eps = std::numeric_limits<double>::quiet_NaN();

 private:
  Trial run_trial(double eps, double, double) override {
    live_eps_ = eps;  // the live state moves before the failure is found
    if (eps < 0.0) throw std::runtime_error("live-state point: negative strain found late");
    Trial t;
    t.response = in_situ();
    t.response.eps_vol = eps;
    return t;
  }
  void accept(double, double) override { accepted_live_eps = live_eps_; }
  std::vector<std::byte> save_committed() const override { return {}; }
  double live_eps_ = 0.0;
};

// After trial(e1) and a trial that threw, commit(e1) must run e1 again so that what it accepts
// is e1's end state, not whatever the failed trial left.
TEST(MaterialPointBase, CommitAfterATrialThatThrewRunsTheCommittedTrialAgain) {
  LiveStatePoint p;
  ASSERT_TRUE(p.trial(1e-3, 1.0).ok());
  EXPECT_THROW(p.trial(-1e-3, 1.0), std::runtime_error);
  p.commit(1e-3, 1.0);
  EXPECT_EQ(p.accepted_live_eps, 1e-3);
  EXPECT_EQ(p.committed().response.eps_vol, 1e-3);
}

// A continuing mock: a fresh trial is the viscous law; a continued one adds 1.5 x the law's
// tangent over its own part (a continued part is stiffer) and counts its parts in
// particle_steps' tenths, so a continued answer differs from a fresh one at the same strain.
Trial continued_law(double eps, double, double live_eps, const Trial& live) {
  Trial t = live;
  t.response.sigma_v_Pa += 1.5 * 5e9 * (eps - live_eps);
  t.response.eps_vol = eps;
  t.dem->particle_steps += 0.1;
  return t;
}

// Which trials continue: on from the live trial, further from the committed strain on its side
// (loading and unloading alike), with the same dt; a trial that turns back, one of another dt,
// and the first after a commit start from the committed state; with the setting off none
// continues. Continued answers are the continuation law's, fresh ones the law's.
TEST(MockMaterialPoint, OnlyATrialThatGoesOnTheWayOfTheLiveOneContinuesIt) {
  MockMaterialPoint mp(viscous_law, in_situ(), continued_law);
  EXPECT_FALSE(mp.continues_trials()) << "off until set";
  mp.set_continue_trials(true);
  EXPECT_TRUE(mp.continues_trials());
  MockMaterialPoint fresh(viscous_law, in_situ());
  const Trial a = mp.trial(1e-3, 1.0);
  const Trial b = mp.trial(1.2e-3, 1.0);  // on: continues a
  EXPECT_EQ(mp.trials_continued(), 1);
  EXPECT_DOUBLE_EQ(b.response.sigma_v_Pa, a.response.sigma_v_Pa + 1.5 * 5e9 * 0.2e-3);
  const Trial c = mp.trial(1.1e-3, 1.0);  // back: from the committed state
  EXPECT_EQ(mp.trials_continued(), 1);
  expect_bitwise_equal(c, fresh.trial(1.1e-3, 1.0));
  ASSERT_TRUE(mp.trial(1.3e-3, 2.0).ok());  // another dt: fresh
  EXPECT_EQ(mp.trials_continued(), 1);
  ASSERT_TRUE(mp.trial(1.4e-3, 2.0).ok());  // on from 1.3e-3 at dt 2: continues
  EXPECT_EQ(mp.trials_continued(), 2);
  mp.commit(1.4e-3, 2.0);
  // Unloading continues as loading does.
  ASSERT_TRUE(mp.trial(1.0e-3, 1.0).ok());  // the first trial after a commit: fresh
  EXPECT_EQ(mp.trials_continued(), 2);
  ASSERT_TRUE(mp.trial(0.9e-3, 1.0).ok());
  EXPECT_EQ(mp.trials_continued(), 3);
  EXPECT_EQ(mp.trials_computed(), 7);

  MockMaterialPoint off(viscous_law, in_situ(), continued_law);
  ASSERT_TRUE(off.trial(1e-3, 1.0).ok());
  expect_bitwise_equal(off.trial(1.2e-3, 1.0), fresh.trial(1.2e-3, 1.0));
  EXPECT_EQ(off.trials_continued(), 0);
}

// A refused trial is not continued: the next trial starts from the committed state.
TEST(MockMaterialPoint, ARefusedTrialIsNotContinued) {
  MockMaterialPoint mp(viscous_law, in_situ(), continued_law);
  mp.set_continue_trials(true);
  EXPECT_EQ(mp.trial(max_increment * 1.5, 1.0).refusal, Refusal::cut_increment);
  MockMaterialPoint fresh(viscous_law, in_situ());
  expect_bitwise_equal(mp.trial(max_increment * 1.75, 1.0), fresh.trial(max_increment * 1.75, 1.0));
  EXPECT_EQ(mp.trials_continued(), 0);
}

// trial(1e-3), trial(1.2e-3) (continued), trial(0.5e-3) (fresh), commit(1.2e-3): the memo
// answers 1.2e-3, but the live state is 0.5e-3's, so the commit runs 1.2e-3's parts again (1e-3
// fresh, then on to 1.2e-3): the committed state is the continued trial's, bitwise, as a point
// that committed it while it was live has it, and the next step's trial is the same too.
TEST(MockMaterialPoint, ACommitRunsAContinuedTrialAgainPartByPart) {
  MockMaterialPoint mp(viscous_law, in_situ(), continued_law), live(viscous_law, in_situ(), continued_law);
  mp.set_continue_trials(true);
  live.set_continue_trials(true);
  const Trial b = mp.trial(1e-3, 1.0);
  const Trial continued = mp.trial(1.2e-3, 1.0);
  ASSERT_TRUE(mp.trial(0.5e-3, 1.0).ok());
  EXPECT_EQ(mp.law_calls(), 3);
  mp.commit(1.2e-3, 1.0);
  EXPECT_EQ(mp.law_calls(), 5) << "both parts ran again";
  EXPECT_EQ(mp.trials_continued(), 2);
  ASSERT_TRUE(live.trial(1e-3, 1.0).ok());
  ASSERT_TRUE(live.trial(1.2e-3, 1.0).ok());
  live.commit(1.2e-3, 1.0);
  EXPECT_EQ(live.law_calls(), 2) << "the live trial: no re-run";
  expect_bitwise_equal(mp.committed(), continued);
  expect_bitwise_equal(mp.committed(), live.committed());
  EXPECT_EQ(mp.checkpoint(), live.checkpoint());
  expect_bitwise_equal(mp.trial(2e-3, 1.0), live.trial(2e-3, 1.0));
  EXPECT_NE(b.response.sigma_v_Pa, continued.response.sigma_v_Pa);
}

// Once a trial turns back from a continued one, the step's later trials start from the
// committed state even when they go on (a bracketing master would otherwise mix the two kinds of
// answer and could cycle); another dt, and the step after the commit, continue again.
// would_continue() says beforehand what trial() will do.
TEST(MockMaterialPoint, AfterATurnBackFromAContinuedTrialTheStepRunsFresh) {
  MockMaterialPoint mp(viscous_law, in_situ(), continued_law);
  MockMaterialPoint fresh(viscous_law, in_situ());
  mp.set_continue_trials(true);
  EXPECT_FALSE(mp.would_continue(1e-3, 1.0)) << "nothing live after the commit";
  ASSERT_TRUE(mp.trial(1e-3, 1.0).ok());
  EXPECT_TRUE(mp.would_continue(1.2e-3, 1.0));
  EXPECT_FALSE(mp.would_continue(0.9e-3, 1.0));
  ASSERT_TRUE(mp.trial(1.2e-3, 1.0).ok());  // continued
  ASSERT_TRUE(mp.trial(1.1e-3, 1.0).ok());  // turns back: fresh
  EXPECT_FALSE(mp.would_continue(1.15e-3, 1.0));
  expect_bitwise_equal(mp.trial(1.15e-3, 1.0), fresh.trial(1.15e-3, 1.0));  // goes on, yet fresh
  EXPECT_EQ(mp.trials_continued(), 1);
  ASSERT_TRUE(mp.trial(1.16e-3, 2.0).ok());  // another dt: fresh, and it may be continued
  EXPECT_TRUE(mp.would_continue(1.2e-3, 2.0));
  mp.commit(1.15e-3, 1.0);
  ASSERT_TRUE(mp.trial(2e-3, 1.0).ok());
  ASSERT_TRUE(mp.trial(2.1e-3, 1.0).ok());  // the next step continues again
  EXPECT_EQ(mp.trials_continued(), 2);
  // The work counted: each fresh trial (the commit's re-run too) 1 particle-step of the mock,
  // each continued part 0.1, each from the state it started from.
  EXPECT_EQ(mp.trials_computed(), 8);
  EXPECT_NEAR(mp.trial_particle_steps(), 6 * 1.0 + 2 * 0.1, 1e-12);
}

}  // namespace
}  // namespace sscm::coupling::test
